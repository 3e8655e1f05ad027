//! Streaming metric accumulators (seed eqs. 14-16 plus peaks and step characteristics).
//!
//! Fed at every step point `t_k = k dt` by the kernel; RMS and peak metrics use only
//! `k >= warmup_steps`, i.e. `t_k` in `[warmup_s, duration_s]`:
//!
//! - `rms_acc_m_s2 = sqrt(mean(a_s^2))` (seed eq. 14), `a_s` the right-hand side at `t_k`;
//! - `rms_disp_m = sqrt(mean(x_s^2))` (seed eq. 15);
//! - `rms_tire_force_n = sqrt(mean((k_u (x_u - z))^2))` (seed eq. 16);
//! - `peak_acc_m_s2 = max |a_s|`; `rms_travel_m`, `max_travel_m = max |x_s - x_u|`;
//! - road holding, with the contact force `F_c = W - F_t` (`W = (m_s + m_u) g`):
//!   `dlc = rms_tire_force_n / W` (the dynamic load coefficient),
//!   `min_contact_force_n = min F_c`, `airborne_fraction` = the share of window samples
//!   with `F_c <= 0` (zero for a unilateral tire in the air; negative where a bilateral
//!   tire pulls the wheel down, which a road cannot), and `lift_offs` = the number of
//!   window samples with `F_c <= 0` whose previous sample (warm-up included) had
//!   `F_c > 0`.
//!
//! The window starts at `warmup_steps`, which the sweep sets from `warmup_s` for the
//! stationary roads (`sine`, `iso8608`) and to 0 for `step` and `bump` roads, whose event
//! is the signal.
//!
//! Step characteristics follow Ogata (the seed's ref. [16]) on `y = x_s / amplitude` from
//! the step time `t0` on, over the whole run (not only after warm-up), with crossings
//! interpolated linearly between step points:
//!
//! - delay time: first `y >= 0.5`; rise time: first `y >= 1` (0-100 %, for underdamped
//!   responses) and `t(y >= 0.9) - t(y >= 0.1)` (10-90 %);
//! - peak time: time of the maximum of `y` (the first peak for the responses studied
//!   here); overshoot `100 (y_max - 1)` %, 0 when `y` never exceeds 1;
//! - settling time: when `y` last enters the band `|y - 1| <= 0.02` for good; missing
//!   if it is outside the band at the end of the run.
//!
//! A metric that does not apply or was never reached is `None`, never NaN.

use crate::WkFilter;
use quarter_sweep_model::{ChunkObserver, Lanes, Observer, Sample, Wide, WideSample, LANES};

/// What the accumulator measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricConfig {
    /// Step, s (for the Wk weighting and the vibration dose value).
    pub dt_s: f64,
    /// First step index that counts for RMS and peak metrics.
    pub warmup_steps: usize,
    /// Step input to characterise, for step roads.
    pub step: Option<StepTarget>,
}

/// The step input whose response is characterised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepTarget {
    /// Time of the step, s.
    pub t0_s: f64,
    /// Final value of the response (the step amplitude), m. Must be non-zero.
    pub final_value_m: f64,
}

/// Scalar metrics of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// RMS sprung-mass acceleration, m/s^2.
    pub rms_acc_m_s2: f64,
    /// RMS sprung-mass displacement, m.
    pub rms_disp_m: f64,
    /// RMS dynamic tire force, N.
    pub rms_tire_force_n: f64,
    /// Peak |a_s|, m/s^2.
    pub peak_acc_m_s2: f64,
    /// RMS suspension travel, m.
    pub rms_travel_m: f64,
    /// Max |suspension travel|, m.
    pub max_travel_m: f64,
    /// RMS of the ISO 2631-1 Wk-weighted sprung-mass acceleration, m/s^2.
    pub rms_acc_wk_m_s2: f64,
    /// Vibration dose value of the Wk-weighted acceleration, m/s^1.75.
    pub vdv_m_s1_75: f64,
    /// Road holding.
    pub road_holding: RoadHolding,
    /// Step characteristics, for step roads.
    pub step: Option<StepCharacteristics>,
}

/// Road-holding metrics of one run (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadHolding {
    /// Dynamic load coefficient `rms_tire_force_n / W`.
    pub dlc: f64,
    /// Smallest contact force of the road on the tire, N (negative: a bilateral tire
    /// pulled).
    pub min_contact_force_n: f64,
    /// Share of window samples without contact (`F_c <= 0`).
    pub airborne_fraction: f64,
    /// Contact-to-air transitions in the window.
    pub lift_offs: u32,
}

impl RoadHolding {
    fn new(rms_tire_force_n: f64, static_load_n: f64, sums: [f64; 3], n: f64) -> Self {
        let [max_tire_force, airborne, lift_offs] = sums;
        Self {
            dlc: rms_tire_force_n / static_load_n,
            // W - max F_t is min (W - F_t) bit for bit: rounding is monotonic.
            min_contact_force_n: static_load_n - max_tire_force,
            airborne_fraction: airborne / n,
            lift_offs: lift_offs as u32,
        }
    }
}

/// Ogata's step-response characteristics, times measured from the step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StepCharacteristics {
    /// Time to 50 % of the final value, s.
    pub delay_time_s: Option<f64>,
    /// Time to the first crossing of 100 %, s.
    pub rise_time_s: Option<f64>,
    /// Time from 10 % to 90 %, s.
    pub rise_time_10_90_s: Option<f64>,
    /// Time of the maximum, s.
    pub peak_time_s: Option<f64>,
    /// Maximum overshoot, % of the final value.
    pub overshoot_pct: Option<f64>,
    /// 2 % settling time, s.
    pub settling_time_s: Option<f64>,
}

/// Accumulates [`Metrics`] as an [`Observer`], without storing the time series.
#[derive(Clone, Debug)]
pub struct MetricAccumulator {
    warmup_steps: usize,
    dt_s: f64,
    wk: WkFilter,
    wk_state: [[f64; 2]; 4],
    sum_wk2: f64,
    sum_wk4: f64,
    count: u64,
    sum_acc2: f64,
    sum_disp2: f64,
    sum_tire2: f64,
    sum_travel2: f64,
    peak_acc: f64,
    max_travel: f64,
    /// `max F_t`, airborne samples, lift-offs.
    road: [f64; 3],
    prev_airborne: bool,
    static_load_n: f64,
    step: Option<StepTracker>,
}

impl MetricAccumulator {
    /// A fresh accumulator.
    pub fn new(config: &MetricConfig) -> Self {
        Self {
            warmup_steps: config.warmup_steps,
            dt_s: config.dt_s,
            wk: WkFilter::new(config.dt_s),
            wk_state: [[0.0; 2]; 4],
            sum_wk2: 0.0,
            sum_wk4: 0.0,
            count: 0,
            sum_acc2: 0.0,
            sum_disp2: 0.0,
            sum_tire2: 0.0,
            sum_travel2: 0.0,
            peak_acc: 0.0,
            max_travel: 0.0,
            road: [f64::NEG_INFINITY, 0.0, 0.0],
            prev_airborne: false,
            static_load_n: f64::NAN,
            step: config.step.map(StepTracker::new),
        }
    }

    /// The metrics so far; `None` if no sample was inside the window.
    pub fn finish(&self) -> Option<Metrics> {
        if self.count == 0 {
            return None;
        }
        let n = self.count as f64;
        let rms_tire_force_n = (self.sum_tire2 / n).sqrt();
        Some(Metrics {
            rms_acc_m_s2: (self.sum_acc2 / n).sqrt(),
            rms_disp_m: (self.sum_disp2 / n).sqrt(),
            rms_tire_force_n,
            peak_acc_m_s2: self.peak_acc,
            rms_travel_m: (self.sum_travel2 / n).sqrt(),
            max_travel_m: self.max_travel,
            rms_acc_wk_m_s2: (self.sum_wk2 / n).sqrt(),
            vdv_m_s1_75: (self.sum_wk4 * self.dt_s).sqrt().sqrt(),
            road_holding: RoadHolding::new(rms_tire_force_n, self.static_load_n, self.road, n),
            step: self.step.as_ref().map(StepTracker::finish),
        })
    }
}

impl Observer for MetricAccumulator {
    #[inline(always)]
    fn observe(&mut self, s: &Sample) {
        if let Some(step) = &mut self.step {
            step.observe(s.t_s, s.x_s_m);
        }
        // The weighting runs from t = 0 so that its transient is over by the window.
        let a_w = self.wk.step(s.a_s_m_s2, &mut self.wk_state);
        // No contact: `W - F_t <= 0`, i.e. `F_t >= W`.
        let airborne = s.tire_force_n >= s.static_load_n;
        let lift_off = airborne && !self.prev_airborne;
        self.prev_airborne = airborne;
        self.static_load_n = s.static_load_n;
        if s.step < self.warmup_steps {
            return;
        }
        self.count += 1;
        let [max_tire, air, lifts] = self.road;
        self.road = [
            // The lanes' max: the first operand only where it is larger.
            if s.tire_force_n > max_tire {
                s.tire_force_n
            } else {
                max_tire
            },
            air + if airborne { 1.0 } else { 0.0 },
            lifts + if lift_off { 1.0 } else { 0.0 },
        ];
        let a_w2 = a_w * a_w;
        self.sum_wk2 += a_w2;
        self.sum_wk4 = a_w2.mul_add(a_w2, self.sum_wk4);
        self.sum_acc2 = s.a_s_m_s2.mul_add(s.a_s_m_s2, self.sum_acc2);
        self.sum_disp2 = s.x_s_m.mul_add(s.x_s_m, self.sum_disp2);
        self.sum_tire2 = s.tire_force_n.mul_add(s.tire_force_n, self.sum_tire2);
        self.sum_travel2 = s.travel_m.mul_add(s.travel_m, self.sum_travel2);
        self.peak_acc = self.peak_acc.max(s.a_s_m_s2.abs());
        self.max_travel = self.max_travel.max(s.travel_m.abs());
    }
}

/// The chunk version of [`MetricAccumulator`]: the sums of [`LANES`] cars in arrays, fed
/// by the chunk kernel and vectorised with it. Lane `i` gives exactly the numbers a
/// [`MetricAccumulator`] fed with lane `i`'s samples gives (same operations, same order).
/// A dead lane goes on accumulating meaningless values; its metrics must not be used.
#[derive(Clone, Debug)]
// Whole cache lines (two, for the adjacent-line prefetcher): measured, a chunk sharing a
// line with another thread's data ran 12 % slower per batch on 2 threads (air_passive,
// 4.6 ms instead of 4.1 ms).
#[repr(align(128))]
pub struct MetricChunk {
    warmup_steps: usize,
    dt_s: f64,
    wk: WkFilter,
    /// Per section, the two states of every lane.
    wk_state: [[Lanes; 2]; 4],
    sum_wk2: Lanes,
    sum_wk4: Lanes,
    count: u64,
    sum_acc2: Lanes,
    sum_disp2: Lanes,
    sum_tire2: Lanes,
    sum_travel2: Lanes,
    peak_acc: Lanes,
    max_travel: Lanes,
    /// `max F_t`, airborne samples, lift-offs.
    road: [Lanes; 3],
    prev_airborne: [bool; LANES],
    static_load_n: Lanes,
    step: Option<Vec<StepTracker>>,
}

impl MetricChunk {
    /// A fresh chunk accumulator.
    pub fn new(config: &MetricConfig) -> Self {
        Self {
            warmup_steps: config.warmup_steps,
            dt_s: config.dt_s,
            wk: WkFilter::new(config.dt_s),
            wk_state: [[[0.0; LANES]; 2]; 4],
            sum_wk2: [0.0; LANES],
            sum_wk4: [0.0; LANES],
            count: 0,
            sum_acc2: [0.0; LANES],
            sum_disp2: [0.0; LANES],
            sum_tire2: [0.0; LANES],
            sum_travel2: [0.0; LANES],
            peak_acc: [0.0; LANES],
            max_travel: [0.0; LANES],
            road: [[f64::NEG_INFINITY; LANES], [0.0; LANES], [0.0; LANES]],
            prev_airborne: [false; LANES],
            static_load_n: [f64::NAN; LANES],
            step: config.step.map(|t| vec![StepTracker::new(t); LANES]),
        }
    }

    /// The metrics of lane `i`; `None` if no sample was inside the window.
    pub fn finish(&self, i: usize) -> Option<Metrics> {
        if self.count == 0 {
            return None;
        }
        let n = self.count as f64;
        let rms_tire_force_n = (self.sum_tire2[i] / n).sqrt();
        Some(Metrics {
            rms_acc_m_s2: (self.sum_acc2[i] / n).sqrt(),
            rms_disp_m: (self.sum_disp2[i] / n).sqrt(),
            rms_tire_force_n,
            peak_acc_m_s2: self.peak_acc[i],
            rms_travel_m: (self.sum_travel2[i] / n).sqrt(),
            max_travel_m: self.max_travel[i],
            rms_acc_wk_m_s2: (self.sum_wk2[i] / n).sqrt(),
            vdv_m_s1_75: (self.sum_wk4[i] * self.dt_s).sqrt().sqrt(),
            road_holding: RoadHolding::new(
                rms_tire_force_n,
                self.static_load_n[i],
                self.road.map(|r| r[i]),
                n,
            ),
            step: self.step.as_ref().map(|s| s[i].finish()),
        })
    }
}

/// The per-step state of a [`MetricChunk`] in the kernel's registers.
#[derive(Clone, Copy, Debug)]
pub struct MetricRegs<W: Wide> {
    /// `sum_acc2, sum_disp2, sum_tire2, sum_travel2, peak_acc, max_travel, sum_wk2,
    /// sum_wk4`.
    sums: [W::V; 8],
    /// The Wk biquads' states.
    wk: [[W::V; 2]; 4],
    /// `max F_t`, airborne samples, lift-offs.
    road: [W::V; 3],
    /// The lanes airborne at the previous step point.
    prev_airborne: W::M,
    /// `W`: a copy kept with the sums (measured: cheaper than storing it once).
    static_load: W::V,
    /// Steps counted: kept here rather than in the (heap) accumulator, so the time loop
    /// writes no memory another thread's chunk may share a cache line with.
    count: u64,
}

impl ChunkObserver for MetricChunk {
    type Regs<W: Wide> = MetricRegs<W>;

    #[inline(always)]
    fn load<W: Wide>(&mut self, w: W) -> MetricRegs<W> {
        MetricRegs {
            sums: [
                &self.sum_acc2,
                &self.sum_disp2,
                &self.sum_tire2,
                &self.sum_travel2,
                &self.peak_acc,
                &self.max_travel,
                &self.sum_wk2,
                &self.sum_wk4,
            ]
            .map(|a| w.load(a)),
            wk: self.wk_state.map(|st| st.map(|v| w.load(&v))),
            road: [
                w.load(&self.road[0]),
                w.load(&self.road[1]),
                w.load(&self.road[2]),
            ],
            prev_airborne: w.mask(self.prev_airborne),
            static_load: w.load(&self.static_load_n),
            count: self.count,
        }
    }

    #[inline(always)]
    fn store<W: Wide>(&mut self, w: W, regs: MetricRegs<W>) {
        let [a, d, t, tr, pa, mt, w2, w4] = regs.sums.map(|v| w.store(v));
        self.sum_acc2 = a;
        self.sum_disp2 = d;
        self.sum_tire2 = t;
        self.sum_travel2 = tr;
        self.peak_acc = pa;
        self.max_travel = mt;
        self.sum_wk2 = w2;
        self.sum_wk4 = w4;
        self.wk_state = regs.wk.map(|st| st.map(|v| w.store(v)));
        self.road = regs.road.map(|v| w.store(v));
        self.prev_airborne = w.bools(regs.prev_airborne);
        self.static_load_n = w.store(regs.static_load);
        self.count = regs.count;
    }

    #[inline(always)]
    fn observe_chunk<W: Wide>(&mut self, w: W, r: &mut MetricRegs<W>, s: &WideSample<W>) {
        if let Some(step) = &mut self.step {
            let x_s = w.store(s.x_s_m);
            let alive = w.bools(s.alive);
            for (i, tracker) in step.iter_mut().enumerate() {
                if alive[i] {
                    tracker.observe(s.t_s, x_s[i]);
                }
            }
        }
        // Wk: Biquad::step lane-wise, the same operations in the same order.
        let mut a_w = s.a_s_m_s2;
        for (q, st) in self.wk.sections.iter().zip(r.wk.iter_mut()) {
            let y = w.fma(w.splat(q.b[0]), a_w, st[0]);
            let n1 = w.fma(w.splat(-q.a[0]), y, st[1]);
            st[0] = w.fma(w.splat(q.b[1]), a_w, n1);
            let fb2 = w.mul(w.splat(-q.a[1]), y);
            st[1] = w.fma(w.splat(q.b[2]), a_w, fb2);
            a_w = y;
        }
        let airborne = w.ge(s.tire_force_n, s.static_load_n);
        let prev_airborne = r.prev_airborne;
        r.prev_airborne = airborne;
        r.static_load = s.static_load_n;
        if s.step < self.warmup_steps {
            return;
        }
        r.count += 1;
        r.road[0] = w.max(s.tire_force_n, r.road[0]);
        // The wheels of a chunk are nearly always on the road: count only when one flies.
        if w.any(airborne) {
            let lift_off = w.and(airborne, w.not(prev_airborne));
            let (one, zero) = (w.splat(1.0), w.splat(0.0));
            r.road[1] = w.add(r.road[1], w.select(airborne, one, zero));
            r.road[2] = w.add(r.road[2], w.select(lift_off, one, zero));
        }
        // The same operations as MetricAccumulator::observe, lane-wise.
        let sq = |sum: W::V, x: W::V| w.fma(x, x, sum);
        let [acc2, disp2, tire2, travel2, peak, max_travel, wk2, wk4] = r.sums;
        let a_w2 = w.mul(a_w, a_w);
        r.sums = [
            sq(acc2, s.a_s_m_s2),
            sq(disp2, s.x_s_m),
            sq(tire2, s.tire_force_n),
            sq(travel2, s.travel_m),
            w.max(w.abs(s.a_s_m_s2), peak),
            w.max(w.abs(s.travel_m), max_travel),
            w.add(wk2, a_w2),
            w.fma(a_w2, a_w2, wk4),
        ];
    }
}

const LEVELS: [f64; 4] = [0.1, 0.5, 0.9, 1.0];
const BAND: f64 = 0.02;

#[derive(Clone, Debug)]
struct StepTracker {
    target: StepTarget,
    prev: Option<(f64, f64)>,
    crossings: [Option<f64>; 4],
    peak: Option<(f64, f64)>,
    entered_band_s: Option<f64>,
    outside: bool,
}

impl StepTracker {
    fn new(target: StepTarget) -> Self {
        Self {
            target,
            prev: None,
            crossings: [None; 4],
            peak: None,
            entered_band_s: None,
            outside: true,
        }
    }

    #[inline(always)]
    fn observe(&mut self, t_s: f64, x_m: f64) {
        if t_s < self.target.t0_s {
            return;
        }
        let t = t_s - self.target.t0_s;
        let y = x_m / self.target.final_value_m;
        let outside = (y - 1.0).abs() > BAND;
        match self.prev {
            None => {
                for (slot, level) in self.crossings.iter_mut().zip(LEVELS) {
                    if y >= level {
                        *slot = Some(t);
                    }
                }
                if !outside {
                    self.entered_band_s = Some(t);
                }
            }
            Some((tp, yp)) => {
                let cross = |level: f64| tp + (level - yp) / (y - yp) * (t - tp);
                for (slot, level) in self.crossings.iter_mut().zip(LEVELS) {
                    if slot.is_none() && y >= level {
                        *slot = Some(cross(level));
                    }
                }
                if self.outside && !outside {
                    let edge = if yp > 1.0 { 1.0 + BAND } else { 1.0 - BAND };
                    self.entered_band_s = Some(cross(edge));
                }
            }
        }
        if self.peak.is_none_or(|(_, yp)| y > yp) {
            self.peak = Some((t, y));
        }
        self.outside = outside;
        self.prev = Some((t, y));
    }

    fn finish(&self) -> StepCharacteristics {
        let [t10, t50, t90, t100] = self.crossings;
        StepCharacteristics {
            delay_time_s: t50,
            rise_time_s: t100,
            rise_time_10_90_s: t10.zip(t90).map(|(a, b)| b - a),
            peak_time_s: self.peak.map(|(t, _)| t),
            overshoot_pct: self.peak.map(|(_, y)| (100.0 * (y - 1.0)).max(0.0)),
            settling_time_s: if self.outside {
                None
            } else {
                self.entered_band_s
            },
        }
    }
}
