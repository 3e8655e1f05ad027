//! The SIMD-width chunk kernel: `LANES` cars step together, lanes-outer and time-inner.
//!
//! A chunk keeps the state and parameters of its `LANES` cars in vector registers
//! ([`Wide`]) for the whole time loop and reads only the shared road samples. Every
//! operation is the same IEEE operation in every lane (no branch on a lane's value: the
//! skyhook's on/off and the health checks are selects and masks), so a car's bits do not
//! depend on its lane, its neighbours or the instruction set. The loop runs under
//! [`crate::dispatch`], so the same binary uses AVX-512 or AVX2 + FMA where the CPU has
//! them and portable code elsewhere.
//!
//! A lane that fails (non-finite state, or the air spring out of its stroke) is marked
//! dead at that step point; its arithmetic goes on harmlessly (it cannot reach other
//! lanes) and nothing is reported for it any more.

use crate::fastmath::{in_series_domain, BinomialSeries, SERIES_X_MAX, SERIES_X_MIN};
use crate::kernel::{LaneOutcome, LaneStatus};
use crate::simd::{dispatch, dispatch_on, Backend, Wide, WideOp};
use crate::{CarParams, ControlMode, DamperKind, ModelKind, RoadProfile, SpringKind};

/// Cars per chunk: one AVX-512 register of f64.
pub const LANES: usize = 8;

/// One value per lane.
pub type Lanes = [f64; LANES];

/// One step point of a chunk as plain arrays (see [`WideSample::to_arrays`]).
#[derive(Clone, Copy, Debug)]
pub struct ChunkSample {
    /// Step index k (t = k dt).
    pub step: usize,
    /// Time, s.
    pub t_s: f64,
    /// Sprung-mass displacement, m.
    pub x_s_m: Lanes,
    /// Sprung-mass velocity, m/s.
    pub v_s_m_s: Lanes,
    /// Unsprung-mass displacement, m.
    pub x_u_m: Lanes,
    /// Unsprung-mass velocity, m/s.
    pub v_u_m_s: Lanes,
    /// Sprung-mass acceleration, m/s^2.
    pub a_s_m_s2: Lanes,
    /// Road height, m (shared).
    pub z_m: f64,
    /// Dynamic tire force, N.
    pub tire_force_n: Lanes,
    /// Suspension travel `x_s - x_u`, m.
    pub travel_m: Lanes,
    /// Skyhook valve state.
    pub valve_on: [bool; LANES],
    /// Lanes still healthy (a dead lane's values are meaningless).
    pub alive: [bool; LANES],
}

/// One step point of a chunk in the kernel's registers, handed to a [`ChunkObserver`].
#[derive(Clone, Copy, Debug)]
pub struct WideSample<W: Wide> {
    /// Step index k (t = k dt).
    pub step: usize,
    /// Time, s.
    pub t_s: f64,
    /// Sprung-mass displacement, m.
    pub x_s_m: W::V,
    /// Sprung-mass velocity, m/s.
    pub v_s_m_s: W::V,
    /// Unsprung-mass displacement, m.
    pub x_u_m: W::V,
    /// Unsprung-mass velocity, m/s.
    pub v_u_m_s: W::V,
    /// Sprung-mass acceleration, m/s^2.
    pub a_s_m_s2: W::V,
    /// Road height, m (shared).
    pub z_m: f64,
    /// Dynamic tire force, N.
    pub tire_force_n: W::V,
    /// Suspension travel `x_s - x_u`, m.
    pub travel_m: W::V,
    /// Skyhook valve state.
    pub valve_on: W::M,
    /// Lanes still healthy (a dead lane's values are meaningless).
    pub alive: W::M,
    /// Whether every lane is alive (the common case, to skip per-lane checks).
    pub all_alive: bool,
}

impl<W: Wide> WideSample<W> {
    /// The sample as plain arrays.
    #[inline(always)]
    pub fn to_arrays(&self, w: W) -> ChunkSample {
        ChunkSample {
            step: self.step,
            t_s: self.t_s,
            x_s_m: w.store(self.x_s_m),
            v_s_m_s: w.store(self.v_s_m_s),
            x_u_m: w.store(self.x_u_m),
            v_u_m_s: w.store(self.v_u_m_s),
            a_s_m_s2: w.store(self.a_s_m_s2),
            z_m: self.z_m,
            tire_force_n: w.store(self.tire_force_n),
            travel_m: w.store(self.travel_m),
            valve_on: w.bools(self.valve_on),
            alive: w.bools(self.alive),
        }
    }
}

/// Receives every step point of a chunk, `k = 0..=n_steps`, in order.
///
/// What changes at every step (sums, filter states) can live in [`Self::Regs`], which the
/// kernel keeps beside its own state for the whole time loop, where the compiler can hold
/// it in registers: [`Self::load`] gives it at the start, [`Self::store`] takes it back at
/// the end. Observers without such state use `()`.
pub trait ChunkObserver {
    /// The per-step state kept in the kernel's time loop.
    type Regs<W: Wide>: Copy;
    /// The state at the start of the time loop.
    fn load<W: Wide>(&mut self, w: W) -> Self::Regs<W>;
    /// Called once per step point, inside the kernel's time loop: keep it
    /// `#[inline(always)]` and branch-free per lane for speed.
    fn observe_chunk<W: Wide>(&mut self, w: W, regs: &mut Self::Regs<W>, sample: &WideSample<W>);
    /// Takes the state back at the end of the time loop.
    fn store<W: Wide>(&mut self, w: W, regs: Self::Regs<W>);
}

impl<A: ChunkObserver, B: ChunkObserver> ChunkObserver for (A, B) {
    type Regs<W: Wide> = (A::Regs<W>, B::Regs<W>);
    #[inline(always)]
    fn load<W: Wide>(&mut self, w: W) -> Self::Regs<W> {
        (self.0.load(w), self.1.load(w))
    }
    #[inline(always)]
    fn observe_chunk<W: Wide>(&mut self, w: W, regs: &mut Self::Regs<W>, sample: &WideSample<W>) {
        self.0.observe_chunk(w, &mut regs.0, sample);
        self.1.observe_chunk(w, &mut regs.1, sample);
    }
    #[inline(always)]
    fn store<W: Wide>(&mut self, w: W, regs: Self::Regs<W>) {
        self.0.store(w, regs.0);
        self.1.store(w, regs.1);
    }
}

impl<O: ChunkObserver> ChunkObserver for Option<O> {
    type Regs<W: Wide> = Option<O::Regs<W>>;
    #[inline(always)]
    fn load<W: Wide>(&mut self, w: W) -> Self::Regs<W> {
        self.as_mut().map(|o| o.load(w))
    }
    #[inline(always)]
    fn observe_chunk<W: Wide>(&mut self, w: W, regs: &mut Self::Regs<W>, sample: &WideSample<W>) {
        if let (Some(o), Some(r)) = (self.as_mut(), regs.as_mut()) {
            o.observe_chunk(w, r, sample);
        }
    }
    #[inline(always)]
    fn store<W: Wide>(&mut self, w: W, regs: Self::Regs<W>) {
        if let (Some(o), Some(r)) = (self.as_mut(), regs) {
            o.store(w, r);
        }
    }
}

/// Adapts one per-lane [`crate::Observer`] per lane to a chunk (alive lanes only).
#[derive(Clone, Debug, Default)]
pub struct PerLane<O>(pub Vec<O>);

impl<O: crate::Observer> ChunkObserver for PerLane<O> {
    type Regs<W: Wide> = ();
    #[inline(always)]
    fn load<W: Wide>(&mut self, _w: W) {}
    #[inline]
    fn observe_chunk<W: Wide>(&mut self, w: W, _regs: &mut (), s: &WideSample<W>) {
        let s = s.to_arrays(w);
        for (i, o) in self.0.iter_mut().enumerate() {
            if s.alive[i] {
                o.observe(&s.lane(i));
            }
        }
    }
    #[inline(always)]
    fn store<W: Wide>(&mut self, _w: W, _regs: ()) {}
}

impl ChunkSample {
    /// The sample of lane `i`.
    #[inline]
    pub fn lane(&self, i: usize) -> crate::Sample {
        crate::Sample {
            step: self.step,
            t_s: self.t_s,
            x_s_m: self.x_s_m[i],
            v_s_m_s: self.v_s_m_s[i],
            x_u_m: self.x_u_m[i],
            v_u_m_s: self.v_u_m_s[i],
            a_s_m_s2: self.a_s_m_s2[i],
            z_m: self.z_m,
            tire_force_n: self.tire_force_n[i],
            travel_m: self.travel_m[i],
            valve_on: self.valve_on[i],
        }
    }
}

fn gather(cars: &[CarParams; LANES], f: impl Fn(&CarParams) -> f64) -> Lanes {
    std::array::from_fn(|i| f(&cars[i]))
}

/// A spring law on a chunk's lanes.
trait SpringLanes<W: Wide> {
    fn force_n(&self, w: W, travel_m: W::V) -> W::V;
    fn in_stroke(&self, w: W, travel_m: W::V) -> W::M;
}

struct LinearLanes<V> {
    k: V,
}

impl<W: Wide> SpringLanes<W> for LinearLanes<W::V> {
    #[inline(always)]
    fn force_n(&self, w: W, travel_m: W::V) -> W::V {
        w.mul(self.k, travel_m)
    }
    #[inline(always)]
    fn in_stroke(&self, w: W, _travel_m: W::V) -> W::M {
        w.mask([true; LANES])
    }
}

/// Constants of an air-spring chunk. `(V0/V)^n = (1 + x)^(-n)` with `x = V/V0 - 1`, by the
/// per-lane binomial series of [`BinomialSeries`].
struct AirLanes<W: Wide> {
    p0: W::V,
    pa: W::V,
    inv_v0: W::V,
    series: [W::V; 16],
    h0: W::V,
    reservoir: W::V,
    static_force: W::V,
    min_travel: W::V,
    max_travel: W::V,
    /// For the `powf` fallback.
    v0: Lanes,
    n: Lanes,
}

impl<W: Wide> AirLanes<W> {
    /// The lanes' constants, and which lanes have a valid stroke at all (a lane without
    /// one starts dead with `stroke_exceeded`).
    #[inline(always)]
    fn new(w: W, cars: &[CarParams; LANES]) -> (Self, [bool; LANES]) {
        let mut ok = [true; LANES];
        let mut min_travel = [0.0; LANES];
        let mut max_travel = [0.0; LANES];
        let mut series = [[0.0; LANES]; 16];
        for i in 0..LANES {
            let spring = crate::AirSpring::new(cars[i].air);
            match spring.stroke_m() {
                Some((lo, hi)) => {
                    min_travel[i] = -hi;
                    max_travel[i] = -lo;
                }
                None => ok[i] = false,
            }
            let c = BinomialSeries::new(-cars[i].air.polytropic_n).coeffs;
            for k in 0..16 {
                series[k][i] = c[k];
            }
        }
        let ae0 = crate::effective_area_m2(0.0);
        let lanes = Self {
            p0: w.load(&gather(cars, |c| c.air.p0_pa)),
            pa: w.load(&gather(cars, |c| c.air.pa_pa)),
            inv_v0: w.load(&gather(cars, |c| 1.0 / c.air.v0_m3)),
            series: series.map(|c| w.load(&c)),
            h0: w.load(&gather(cars, |c| c.air.h0_m)),
            reservoir: w.load(&gather(cars, |c| c.air.v0_m3 - ae0 * c.air.h0_m)),
            static_force: w.load(&gather(cars, |c| (c.air.p0_pa - c.air.pa_pa) * ae0)),
            min_travel: w.load(&min_travel),
            max_travel: w.load(&max_travel),
            v0: gather(cars, |c| c.air.v0_m3),
            n: gather(cars, |c| c.air.polytropic_n),
        };
        (lanes, ok)
    }

    /// `1 + x P(x)` in the same order as [`crate::eval_series`] (same bits as
    /// [`BinomialSeries::eval`]).
    #[inline(always)]
    fn series(&self, w: W, x: W::V) -> W::V {
        let c = &self.series;
        let x2 = w.mul(x, x);
        let x4 = w.mul(x2, x2);
        let x8 = w.mul(x4, x4);
        let p = |k: usize| w.fma(c[k + 1], x, c[k]);
        let q0 = w.fma(p(2), x2, p(0));
        let q1 = w.fma(p(6), x2, p(4));
        let q2 = w.fma(p(10), x2, p(8));
        let q3 = w.fma(p(14), x2, p(12));
        let r0 = w.fma(q1, x4, q0);
        let r1 = w.fma(q3, x4, q2);
        let poly = w.fma(r1, x8, r0);
        w.fma(x, poly, w.splat(1.0))
    }
}

/// `A_e(dh)` of seed eq. 5 in the same order as [`crate::effective_area_m2`].
#[inline(always)]
fn effective_area<W: Wide>(w: W, dh: W::V) -> W::V {
    let a = crate::air::AE_COEFFS;
    let c = [
        w.splat(a[0]),
        w.splat(a[1]),
        w.splat(a[2]),
        w.splat(a[3]),
        w.splat(a[4]),
        w.splat(a[5]),
    ];
    let x2 = w.mul(dh, dh);
    let lo = w.fma(c[4], dh, c[5]);
    let mid = w.fma(c[2], dh, c[3]);
    let hi = w.fma(c[0], dh, c[1]);
    w.fma(w.mul(x2, x2), hi, w.fma(x2, mid, lo))
}

impl<W: Wide> SpringLanes<W> for AirLanes<W> {
    /// `F_sp = F_air(0) - (P0 (V0/V)^n - Pa) A_e(dh)`, `dh = -travel` (see [`crate::AirSpring`]).
    #[inline(always)]
    fn force_n(&self, w: W, travel_m: W::V) -> W::V {
        let dh = w.neg(travel_m);
        let ae = effective_area(w, dh);
        let volume = w.fma(ae, w.add(self.h0, travel_m), self.reservoir);
        let x = w.fma(volume, self.inv_v0, w.splat(-1.0));
        let mut pow = self.series(w, x);
        // Lanes outside the series' domain (far outside the stroke, or a dead lane) take
        // f64::powf; NaN fails both comparisons.
        let inside = w.and(
            w.ge(x, w.splat(SERIES_X_MIN)),
            w.le(x, w.splat(SERIES_X_MAX)),
        );
        let outside = w.not(inside);
        if w.any(outside) {
            let (xs, vol) = (w.store(x), w.store(volume));
            let mut p = w.store(pow);
            for i in 0..LANES {
                if !in_series_domain(xs[i]) {
                    p[i] = (self.v0[i] / vol[i]).powf(self.n[i]);
                }
            }
            pow = w.load(&p);
        }
        let gauge = w.fma(self.p0, pow, w.neg(self.pa));
        w.fma(w.neg(ae), gauge, self.static_force)
    }
    #[inline(always)]
    fn in_stroke(&self, w: W, travel_m: W::V) -> W::M {
        w.and(
            w.ge(travel_m, self.min_travel),
            w.le(travel_m, self.max_travel),
        )
    }
}

/// A damper law on a chunk's lanes: the coefficient and the valve state.
trait DamperLanes<W: Wide> {
    fn coefficient(&self, w: W, v_s: W::V, v_u: W::V) -> (W::V, W::M);
}

struct PassiveLanes<V> {
    c: V,
}

impl<W: Wide> DamperLanes<W> for PassiveLanes<W::V> {
    #[inline(always)]
    fn coefficient(&self, w: W, _v_s: W::V, _v_u: W::V) -> (W::V, W::M) {
        (self.c, w.mask([false; LANES]))
    }
}

struct SkyhookLanes<V> {
    c_sky: V,
    c_min: V,
    c_max: V,
}

impl<W: Wide> DamperLanes<W> for SkyhookLanes<W::V> {
    /// On when `v_s (v_s - v_u) > 0`: `clamp(c_sky v_s / (v_s - v_u), c_min, c_max)`, else
    /// `c_min` (see the kernel module doc for the seed's sign error).
    #[inline(always)]
    fn coefficient(&self, w: W, v_s: W::V, v_u: W::V) -> (W::V, W::M) {
        let rel = w.sub(v_s, v_u);
        let on = w.gt(w.mul(v_s, rel), w.splat(0.0));
        // Computed in every lane; selected only where the valve is on (rel != 0 there).
        let commanded = w.min(
            w.max(w.div(w.mul(self.c_sky, v_s), rel), self.c_min),
            self.c_max,
        );
        (w.select(on, commanded, self.c_min), on)
    }
}

struct Masses<V> {
    inv_ms: V,
    inv_mu: V,
    ku: V,
}

/// The state `[x_s, v_s, x_u, v_u]`.
type State<W> = [<W as Wide>::V; 4];

/// Accelerations `(a_s, a_u)` and the dynamic tire force at state `y`, road height `z`.
#[inline(always)]
fn accelerations<W: Wide, S: SpringLanes<W>>(
    w: W,
    spring: &S,
    m: &Masses<W::V>,
    c: W::V,
    y: &State<W>,
    z: f64,
) -> (W::V, W::V, W::V) {
    let f_sp = spring.force_n(w, w.sub(y[0], y[2]));
    // Spring plus damper force on the body, downwards.
    let f_susp = w.fma(c, w.sub(y[1], y[3]), f_sp);
    let f_t = w.mul(m.ku, w.sub(y[2], w.splat(z)));
    let a_s = w.mul(w.neg(f_susp), m.inv_ms);
    let a_u = w.mul(w.sub(f_susp, f_t), m.inv_mu);
    (a_s, a_u, f_t)
}

/// `y + h d`, per component.
#[inline(always)]
fn stage<W: Wide>(w: W, y: &State<W>, h: f64, d: &State<W>) -> State<W> {
    let h = w.splat(h);
    std::array::from_fn(|s| w.fma(h, d[s], y[s]))
}

/// One chunk's state in the time loop.
struct Chunk<'a, W: Wide, S, D, O: ChunkObserver> {
    spring: S,
    damper: D,
    masses: Masses<W::V>,
    obs: &'a mut O,
    regs: O::Regs<W>,
    y: State<W>,
    alive: W::M,
    all_alive: bool,
    outcome: [LaneOutcome; LANES],
    running: bool,
}

impl<'a, W: Wide, S: SpringLanes<W>, D: DamperLanes<W>, O: ChunkObserver> Chunk<'a, W, S, D, O> {
    #[inline(always)]
    fn new(
        w: W,
        (spring, alive): (S, [bool; LANES]),
        damper: D,
        masses: Masses<W::V>,
        road: &RoadProfile,
        obs: &'a mut O,
    ) -> Self {
        let n = road.n_steps();
        let z0 = road.initial_height_m();
        let outcome = std::array::from_fn(|i| {
            if alive[i] {
                LaneOutcome {
                    status: LaneStatus::Ok,
                    last_step: n,
                }
            } else {
                LaneOutcome {
                    status: LaneStatus::StrokeExceeded,
                    last_step: 0,
                }
            }
        });
        let regs = obs.load(w);
        Self {
            spring,
            damper,
            masses,
            obs,
            regs,
            y: [w.splat(z0), w.splat(0.0), w.splat(z0), w.splat(0.0)],
            alive: w.mask(alive),
            all_alive: alive.iter().all(|a| *a),
            outcome,
            running: alive.iter().any(|a| *a),
        }
    }

    /// Observes step point `k` and, unless it is the last, advances the state to `k + 1`.
    #[inline(always)]
    fn step<const PER_STAGE: bool>(&mut self, w: W, k: usize, n: usize, z: &[f64], dt: f64) {
        if !self.running {
            return;
        }
        let (spring, damper, m) = (&self.spring, &self.damper, &self.masses);
        let y = self.y;
        let z_k = z[2 * k];
        let (c, valve_on) = damper.coefficient(w, y[1], y[3]);
        let (as1, au1, f_t) = accelerations(w, spring, m, c, &y, z_k);
        self.obs.observe_chunk(
            w,
            &mut self.regs,
            &WideSample {
                step: k,
                t_s: k as f64 * dt,
                x_s_m: y[0],
                v_s_m_s: y[1],
                x_u_m: y[2],
                v_u_m_s: y[3],
                a_s_m_s2: as1,
                z_m: z_k,
                tire_force_n: f_t,
                travel_m: w.sub(y[0], y[2]),
                valve_on,
                alive: self.alive,
                all_alive: self.all_alive,
            },
        );
        if k == n {
            return;
        }
        let coeff = |y: &State<W>| {
            if PER_STAGE {
                damper.coefficient(w, y[1], y[3]).0
            } else {
                c
            }
        };
        let (z_h, z_1) = (z[2 * k + 1], z[2 * k + 2]);
        // The weighted slope sum d1 + 2 d2 + 2 d3 + d4 is accumulated stage by stage, so
        // only one set of slopes is live at a time.
        let d1 = [y[1], as1, y[3], au1];
        let y2 = stage(w, &y, 0.5 * dt, &d1);
        let (as2, au2, _) = accelerations(w, spring, m, coeff(&y2), &y2, z_h);
        let d2 = [y2[1], as2, y2[3], au2];
        let sum = stage(w, &d1, 2.0, &d2);
        let y3 = stage(w, &y, 0.5 * dt, &d2);
        let (as3, au3, _) = accelerations(w, spring, m, coeff(&y3), &y3, z_h);
        let d3 = [y3[1], as3, y3[3], au3];
        let sum = stage(w, &sum, 2.0, &d3);
        let y4 = stage(w, &y, dt, &d3);
        let (as4, au4, _) = accelerations(w, spring, m, coeff(&y4), &y4, z_1);
        let sum: State<W> = std::array::from_fn(|s| w.add(sum[s], [y4[1], as4, y4[3], au4][s]));
        let next = stage(w, &y, dt / 6.0, &sum);
        self.y = next;
        // Health: one mask, and a scalar pass only on the rare step where a lane newly
        // fails.
        let finite = w.and(
            w.and(w.is_finite(next[0]), w.is_finite(next[1])),
            w.and(w.is_finite(next[2]), w.is_finite(next[3])),
        );
        let healthy = w.and(finite, spring.in_stroke(w, w.sub(next[0], next[2])));
        if w.any(w.and(self.alive, w.not(healthy))) {
            let (alive, finite, healthy) = (w.bools(self.alive), w.bools(finite), w.bools(healthy));
            let mut still = alive;
            for i in 0..LANES {
                if alive[i] && !healthy[i] {
                    still[i] = false;
                    let status = if finite[i] {
                        LaneStatus::StrokeExceeded
                    } else {
                        LaneStatus::Diverged
                    };
                    self.outcome[i] = LaneOutcome {
                        status,
                        last_step: k,
                    };
                }
            }
            self.alive = w.mask(still);
            self.all_alive = false;
            self.running = still.iter().any(|a| *a);
        }
    }
}

/// The time loop over `K` chunks: the `K` chunks advance together step by step; their
/// computations are independent, so the CPU overlaps one chunk's dependency chain with
/// the other's.
#[inline(always)]
fn time_loop<W: Wide, S, D, O, const K: usize, const PER_STAGE: bool>(
    w: W,
    chunks: &mut [Chunk<'_, W, S, D, O>; K],
    road: &RoadProfile,
) where
    S: SpringLanes<W>,
    D: DamperLanes<W>,
    O: ChunkObserver,
{
    let n = road.n_steps();
    let z = road.half_step_m();
    assert_eq!(z.len(), 2 * n + 1, "road profile length");
    let dt = road.dt_s();
    for k in 0..=n {
        for c in chunks.iter_mut() {
            c.step::<PER_STAGE>(w, k, n, z, dt);
        }
        if chunks.iter().all(|c| !c.running) {
            break;
        }
    }
    for c in chunks.iter_mut() {
        c.obs.store(w, c.regs);
    }
}

/// The whole simulation of `K` chunks as a [`WideOp`], compiled once per back end.
struct Kernel<'c, 'o, O, const K: usize> {
    cars: [&'c [CarParams; LANES]; K],
    model: ModelKind,
    road: &'c RoadProfile,
    control: ControlMode,
    obs: [&'o mut O; K],
}

impl<O: ChunkObserver, const K: usize> WideOp for Kernel<'_, '_, O, K> {
    type Output = [[LaneOutcome; LANES]; K];

    #[inline(always)]
    fn run<W: Wide>(self, w: W) -> Self::Output {
        let Self {
            cars,
            model,
            road,
            control,
            obs,
        } = self;
        let masses = |cars: &[CarParams; LANES]| Masses {
            inv_ms: w.load(&gather(cars, |c| 1.0 / c.sprung_mass_kg)),
            inv_mu: w.load(&gather(cars, |c| 1.0 / c.unsprung_mass_kg)),
            ku: w.load(&gather(cars, |c| c.tire_stiffness_n_per_m)),
        };
        let linear = |cars: &[CarParams; LANES]| {
            let k = w.load(&gather(cars, |c| c.spring_stiffness_n_per_m));
            (LinearLanes::<W::V> { k }, [true; LANES])
        };
        let air = |cars: &[CarParams; LANES]| AirLanes::new(w, cars);
        let passive = |cars: &[CarParams; LANES]| PassiveLanes::<W::V> {
            c: w.load(&gather(cars, |c| c.damping_n_s_per_m)),
        };
        let sky = |cars: &[CarParams; LANES]| SkyhookLanes::<W::V> {
            c_sky: w.load(&gather(cars, |c| c.c_sky_n_s_per_m())),
            c_min: w.load(&gather(cars, |c| c.skyhook.c_min_n_s_per_m)),
            c_max: w.load(&gather(cars, |c| c.skyhook.c_max_n_s_per_m)),
        };
        let per_stage = control == ControlMode::PerStage;
        let mut obs = obs.into_iter();
        macro_rules! go {
            ($spring:expr, $damper:expr, $ps:literal) => {{
                let mut chunks: [_; K] = std::array::from_fn(|j| {
                    Chunk::new(
                        w,
                        $spring(cars[j]),
                        $damper(cars[j]),
                        masses(cars[j]),
                        road,
                        obs.next().expect("one observer per chunk"),
                    )
                });
                time_loop::<W, _, _, _, K, $ps>(w, &mut chunks, road);
                chunks.map(|c| c.outcome)
            }};
        }
        match (model.spring, model.damper, per_stage) {
            (SpringKind::Linear, DamperKind::Passive, _) => go!(linear, passive, false),
            (SpringKind::Linear, DamperKind::Skyhook, true) => go!(linear, sky, true),
            (SpringKind::Linear, DamperKind::Skyhook, false) => go!(linear, sky, false),
            (SpringKind::Air, DamperKind::Passive, _) => go!(air, passive, false),
            (SpringKind::Air, DamperKind::Skyhook, true) => go!(air, sky, true),
            (SpringKind::Air, DamperKind::Skyhook, false) => go!(air, sky, false),
        }
    }
}

/// Simulates `K` chunks of exactly [`LANES`] cars each (pad a short chunk with copies),
/// side by side in one time loop. Lane `i` of chunk `j`'s result depends only on
/// `cars[j][i]` and the road.
pub fn simulate_chunks_together<O: ChunkObserver, const K: usize>(
    cars: [&[CarParams; LANES]; K],
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: [&mut O; K],
) -> [[LaneOutcome; LANES]; K] {
    dispatch(Kernel {
        cars,
        model,
        road,
        control,
        obs,
    })
}

/// Simulates one chunk of exactly [`LANES`] cars (pad a short chunk with copies). Lane
/// `i`'s result depends only on `cars[i]` and the road.
pub fn simulate_chunk<O: ChunkObserver>(
    cars: &[CarParams; LANES],
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut O,
) -> [LaneOutcome; LANES] {
    let [outcome] = simulate_chunks_together([cars], model, road, control, [obs]);
    outcome
}

/// [`simulate_chunk`] on a chosen back end; `None` if this CPU cannot run it. For tests
/// and benchmarks: every back end gives the same bits.
pub fn simulate_chunk_on<O: ChunkObserver>(
    backend: Backend,
    cars: &[CarParams; LANES],
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut O,
) -> Option<[LaneOutcome; LANES]> {
    let kernel = Kernel {
        cars: [cars],
        model,
        road,
        control,
        obs: [obs],
    };
    dispatch_on(backend, kernel).ok().map(|[outcome]| outcome)
}
