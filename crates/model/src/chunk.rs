//! The SIMD-width chunk kernel: `LANES` cars step together, lanes-outer and time-inner.
//!
//! A chunk keeps the state and parameters of its `LANES` cars in `[f64; LANES]` arrays for
//! the whole time loop and reads only the shared road samples. Every operation is the
//! same plain IEEE operation in every lane (no branch on a lane's value: the skyhook's
//! on/off and the health checks are selects and masks), so the compiler vectorises the
//! lane loops and a car's bits do not depend on its lane, its neighbours or the SIMD
//! width. The loop runs under `pulp`'s runtime dispatch, so the same binary uses AVX-512
//! or AVX2 where the CPU has them and plain SSE2 elsewhere.
//!
//! A lane that fails (non-finite state, or the air spring out of its stroke) is marked
//! dead at that step point; its arithmetic goes on harmlessly (it cannot reach other
//! lanes) and nothing is reported for it any more.

use crate::fastmath::{in_pow_domain_ratio, pow_ratio};
use crate::kernel::{LaneOutcome, LaneStatus};
use crate::{
    effective_area_m2, CarParams, ControlMode, DamperKind, ModelKind, RoadProfile, SpringKind,
};

/// Cars per chunk: one AVX-512 register of f64.
pub const LANES: usize = 8;

/// One value per lane.
pub type Lanes = [f64; LANES];

/// One step point of a chunk, handed to a [`ChunkObserver`].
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

/// Receives every step point of a chunk, `k = 0..=n_steps`, in order.
pub trait ChunkObserver {
    /// Called once per step point.
    fn observe_chunk(&mut self, sample: &ChunkSample);
}

impl<A: ChunkObserver, B: ChunkObserver> ChunkObserver for (A, B) {
    #[inline(always)]
    fn observe_chunk(&mut self, sample: &ChunkSample) {
        self.0.observe_chunk(sample);
        self.1.observe_chunk(sample);
    }
}

impl<O: ChunkObserver> ChunkObserver for Option<O> {
    #[inline(always)]
    fn observe_chunk(&mut self, sample: &ChunkSample) {
        if let Some(o) = self {
            o.observe_chunk(sample);
        }
    }
}

/// Adapts one per-lane [`crate::Observer`] per lane to a chunk (alive lanes only).
#[derive(Clone, Debug, Default)]
pub struct PerLane<O>(pub Vec<O>);

impl<O: crate::Observer> ChunkObserver for PerLane<O> {
    #[inline]
    fn observe_chunk(&mut self, s: &ChunkSample) {
        for (i, o) in self.0.iter_mut().enumerate() {
            if s.alive[i] {
                o.observe(&s.lane(i));
            }
        }
    }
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

#[inline(always)]
fn map<F: Fn(usize) -> f64>(f: F) -> Lanes {
    let mut out = [0.0; LANES];
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
    out
}

fn gather(cars: &[CarParams; LANES], f: impl Fn(&CarParams) -> f64) -> Lanes {
    map(|i| f(&cars[i]))
}

trait SpringLanes {
    fn force_n(&self, travel_m: &Lanes) -> Lanes;
    fn in_stroke(&self, travel_m: &Lanes) -> [bool; LANES];
}

struct LinearLanes {
    k: Lanes,
}

impl SpringLanes for LinearLanes {
    #[inline(always)]
    fn force_n(&self, travel_m: &Lanes) -> Lanes {
        map(|i| self.k[i] * travel_m[i])
    }
    #[inline(always)]
    fn in_stroke(&self, _travel_m: &Lanes) -> [bool; LANES] {
        [true; LANES]
    }
}

struct AirLanes {
    p0: Lanes,
    pa: Lanes,
    v0: Lanes,
    n: Lanes,
    h0: Lanes,
    reservoir: Lanes,
    static_force: Lanes,
    min_travel: Lanes,
    max_travel: Lanes,
}

impl AirLanes {
    /// The lanes' constants, and which lanes have a valid stroke at all (a lane without
    /// one starts dead with `stroke_exceeded`).
    fn new(cars: &[CarParams; LANES]) -> (Self, [bool; LANES]) {
        let mut ok = [true; LANES];
        let mut min_travel = [0.0; LANES];
        let mut max_travel = [0.0; LANES];
        for i in 0..LANES {
            match crate::AirSpring::new(cars[i].air).stroke_m() {
                Some((lo, hi)) => {
                    min_travel[i] = -hi;
                    max_travel[i] = -lo;
                }
                None => ok[i] = false,
            }
        }
        let ae0 = effective_area_m2(0.0);
        let lanes = Self {
            p0: gather(cars, |c| c.air.p0_pa),
            pa: gather(cars, |c| c.air.pa_pa),
            v0: gather(cars, |c| c.air.v0_m3),
            n: gather(cars, |c| c.air.polytropic_n),
            h0: gather(cars, |c| c.air.h0_m),
            reservoir: gather(cars, |c| c.air.v0_m3 - ae0 * c.air.h0_m),
            static_force: gather(cars, |c| (c.air.p0_pa - c.air.pa_pa) * ae0),
            min_travel,
            max_travel,
        };
        (lanes, ok)
    }
}

impl SpringLanes for AirLanes {
    /// `F_sp = F_air(0) - (P0 (V0/V)^n - Pa) A_e(dh)`, `dh = -travel` (see [`crate::AirSpring`]).
    #[inline(always)]
    fn force_n(&self, travel_m: &Lanes) -> Lanes {
        let mut volume = [0.0; LANES];
        let mut ae = [0.0; LANES];
        for i in 0..LANES {
            let dh = -travel_m[i];
            ae[i] = effective_area_m2(dh);
            volume[i] = self.reservoir[i] + ae[i] * (self.h0[i] - dh);
        }
        // (V0/V)^n with one division; lanes outside the short formula's domain (far outside
        // the stroke, or a dead lane) take f64::powf.
        let mut pow = map(|i| pow_ratio(self.v0[i], volume[i], self.n[i]));
        let mut outside = false;
        for i in 0..LANES {
            outside |= !in_pow_domain_ratio(self.v0[i], volume[i]);
        }
        if outside {
            for i in 0..LANES {
                if !in_pow_domain_ratio(self.v0[i], volume[i]) {
                    pow[i] = (self.v0[i] / volume[i]).powf(self.n[i]);
                }
            }
        }
        map(|i| self.static_force[i] - (self.p0[i] * pow[i] - self.pa[i]) * ae[i])
    }
    #[inline(always)]
    fn in_stroke(&self, travel_m: &Lanes) -> [bool; LANES] {
        let mut ok = [false; LANES];
        for i in 0..LANES {
            ok[i] = travel_m[i] >= self.min_travel[i] && travel_m[i] <= self.max_travel[i];
        }
        ok
    }
}

trait DamperLanes {
    fn coefficient(&self, v_s: &Lanes, v_u: &Lanes) -> (Lanes, [bool; LANES]);
}

struct PassiveLanes {
    c: Lanes,
}

impl DamperLanes for PassiveLanes {
    #[inline(always)]
    fn coefficient(&self, _v_s: &Lanes, _v_u: &Lanes) -> (Lanes, [bool; LANES]) {
        (self.c, [false; LANES])
    }
}

struct SkyhookLanes {
    c_sky: Lanes,
    c_min: Lanes,
    c_max: Lanes,
}

impl DamperLanes for SkyhookLanes {
    /// On when `v_s (v_s - v_u) > 0`: `clamp(c_sky v_s / (v_s - v_u), c_min, c_max)`, else
    /// `c_min` (see the kernel module doc for the seed's sign error).
    #[inline(always)]
    fn coefficient(&self, v_s: &Lanes, v_u: &Lanes) -> (Lanes, [bool; LANES]) {
        let mut c = [0.0; LANES];
        let mut on = [false; LANES];
        for i in 0..LANES {
            let rel = v_s[i] - v_u[i];
            on[i] = v_s[i] * rel > 0.0;
            // Computed in every lane; selected only where the valve is on (rel != 0 there).
            let commanded = (self.c_sky[i] * v_s[i] / rel)
                .max(self.c_min[i])
                .min(self.c_max[i]);
            c[i] = if on[i] { commanded } else { self.c_min[i] };
        }
        (c, on)
    }
}

struct Masses {
    inv_ms: Lanes,
    inv_mu: Lanes,
    ku: Lanes,
}

#[inline(always)]
fn accelerations<S: SpringLanes>(
    spring: &S,
    m: &Masses,
    c: &Lanes,
    y: &[Lanes; 4],
    z: f64,
) -> (Lanes, Lanes, Lanes) {
    let travel = map(|i| y[0][i] - y[2][i]);
    let f_sp = spring.force_n(&travel);
    let mut a_s = [0.0; LANES];
    let mut a_u = [0.0; LANES];
    let mut f_t = [0.0; LANES];
    for i in 0..LANES {
        let f_d = c[i] * (y[1][i] - y[3][i]);
        f_t[i] = m.ku[i] * (y[2][i] - z);
        a_s[i] = (-f_sp[i] - f_d) * m.inv_ms[i];
        a_u[i] = (f_sp[i] + f_d - f_t[i]) * m.inv_mu[i];
    }
    (a_s, a_u, f_t)
}

#[inline(always)]
fn stage(y: &[Lanes; 4], h: f64, d: &[Lanes; 4]) -> [Lanes; 4] {
    let mut out = [[0.0; LANES]; 4];
    for s in 0..4 {
        for i in 0..LANES {
            out[s][i] = y[s][i] + h * d[s][i];
        }
    }
    out
}

/// One chunk's state in the time loop.
struct Chunk<'a, S, D, O> {
    spring: S,
    damper: D,
    masses: Masses,
    obs: &'a mut O,
    y: [Lanes; 4],
    alive: [bool; LANES],
    outcome: [LaneOutcome; LANES],
    running: bool,
}

impl<'a, S: SpringLanes, D: DamperLanes, O: ChunkObserver> Chunk<'a, S, D, O> {
    fn new(
        spring: S,
        damper: D,
        masses: Masses,
        alive: [bool; LANES],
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
        Self {
            spring,
            damper,
            masses,
            obs,
            y: [[z0; LANES], [0.0; LANES], [z0; LANES], [0.0; LANES]],
            alive,
            outcome,
            running: alive.iter().any(|a| *a),
        }
    }

    /// Observes step point `k` and, unless it is the last, advances the state to `k + 1`.
    #[inline(always)]
    fn step<const PER_STAGE: bool>(&mut self, k: usize, n: usize, z: &[f64], dt: f64) {
        if !self.running {
            return;
        }
        let (spring, damper, m) = (&self.spring, &self.damper, &self.masses);
        let half = 0.5 * dt;
        let sixth = dt / 6.0;
        let y = self.y;
        let z_k = z[2 * k];
        let (c, valve_on) = damper.coefficient(&y[1], &y[3]);
        let (as1, au1, f_t) = accelerations(spring, m, &c, &y, z_k);
        self.obs.observe_chunk(&ChunkSample {
            step: k,
            t_s: k as f64 * dt,
            x_s_m: y[0],
            v_s_m_s: y[1],
            x_u_m: y[2],
            v_u_m_s: y[3],
            a_s_m_s2: as1,
            z_m: z_k,
            tire_force_n: f_t,
            travel_m: map(|i| y[0][i] - y[2][i]),
            valve_on,
            alive: self.alive,
        });
        if k == n {
            return;
        }
        let coeff = |y: &[Lanes; 4]| {
            if PER_STAGE {
                damper.coefficient(&y[1], &y[3]).0
            } else {
                c
            }
        };
        let (z_h, z_1) = (z[2 * k + 1], z[2 * k + 2]);
        let d1 = [y[1], as1, y[3], au1];
        let y2 = stage(&y, half, &d1);
        let (as2, au2, _) = accelerations(spring, m, &coeff(&y2), &y2, z_h);
        let d2 = [y2[1], as2, y2[3], au2];
        let y3 = stage(&y, half, &d2);
        let (as3, au3, _) = accelerations(spring, m, &coeff(&y3), &y3, z_h);
        let d3 = [y3[1], as3, y3[3], au3];
        let y4 = stage(&y, dt, &d3);
        let (as4, au4, _) = accelerations(spring, m, &coeff(&y4), &y4, z_1);
        let d4 = [y4[1], as4, y4[3], au4];
        let mut next = y;
        for s in 0..4 {
            for i in 0..LANES {
                next[s][i] += sixth * (d1[s][i] + 2.0 * d2[s][i] + 2.0 * d3[s][i] + d4[s][i]);
            }
        }
        self.y = next;
        // Health: one vectorisable mask, and a scalar pass only on the rare step where a
        // lane newly fails.
        let travel = map(|i| next[0][i] - next[2][i]);
        let in_stroke = spring.in_stroke(&travel);
        let mut finite = [false; LANES];
        let mut newly_failed = false;
        for i in 0..LANES {
            finite[i] = next[0][i].is_finite()
                & next[1][i].is_finite()
                & next[2][i].is_finite()
                & next[3][i].is_finite();
            newly_failed |= self.alive[i] & !(finite[i] & in_stroke[i]);
        }
        if newly_failed {
            for i in 0..LANES {
                if self.alive[i] && !(finite[i] && in_stroke[i]) {
                    self.alive[i] = false;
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
            self.running = self.alive.iter().any(|a| *a);
        }
    }
}

/// The time loop over `K` chunks as a `pulp` operation: `with_simd` is compiled for each
/// instruction set and inlines the whole loop, so the lane loops vectorise with that set's
/// registers. The `K` chunks advance together step by step: their computations are
/// independent, so the CPU overlaps one chunk's dependency chain with the other's.
struct Kernel<'c, 'a, S, D, O, const K: usize, const PER_STAGE: bool> {
    chunks: &'c mut [Chunk<'a, S, D, O>; K],
    road: &'c RoadProfile,
}

impl<S: SpringLanes, D: DamperLanes, O: ChunkObserver, const K: usize, const PER_STAGE: bool>
    pulp::WithSimd for Kernel<'_, '_, S, D, O, K, PER_STAGE>
{
    type Output = ();

    #[inline(always)]
    fn with_simd<Sd: pulp::Simd>(self, _simd: Sd) {
        let n = self.road.n_steps();
        let z = self.road.half_step_m();
        assert_eq!(z.len(), 2 * n + 1, "road profile length");
        let dt = self.road.dt_s();
        for k in 0..=n {
            for c in self.chunks.iter_mut() {
                c.step::<PER_STAGE>(k, n, z, dt);
            }
            if self.chunks.iter().all(|c| !c.running) {
                break;
            }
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
    let masses = |cars: &[CarParams; LANES]| Masses {
        inv_ms: gather(cars, |c| 1.0 / c.sprung_mass_kg),
        inv_mu: gather(cars, |c| 1.0 / c.unsprung_mass_kg),
        ku: gather(cars, |c| c.tire_stiffness_n_per_m),
    };
    let linear = |cars: &[CarParams; LANES]| {
        (
            LinearLanes {
                k: gather(cars, |c| c.spring_stiffness_n_per_m),
            },
            [true; LANES],
        )
    };
    let air = |cars: &[CarParams; LANES]| AirLanes::new(cars);
    let passive = |cars: &[CarParams; LANES]| PassiveLanes {
        c: gather(cars, |c| c.damping_n_s_per_m),
    };
    let sky = |cars: &[CarParams; LANES]| SkyhookLanes {
        c_sky: gather(cars, |c| c.c_sky_n_s_per_m()),
        c_min: gather(cars, |c| c.skyhook.c_min_n_s_per_m),
        c_max: gather(cars, |c| c.skyhook.c_max_n_s_per_m),
    };
    let per_stage = control == ControlMode::PerStage;
    let arch = pulp::Arch::new();
    let mut obs = obs.into_iter();
    macro_rules! go {
        ($spring:expr, $damper:expr, $ps:literal) => {{
            let mut chunks: [_; K] = std::array::from_fn(|j| {
                let (spring, alive) = $spring(cars[j]);
                Chunk::new(
                    spring,
                    $damper(cars[j]),
                    masses(cars[j]),
                    alive,
                    road,
                    obs.next().expect("one observer per chunk"),
                )
            });
            arch.dispatch(Kernel::<_, _, _, K, $ps> {
                chunks: &mut chunks,
                road,
            });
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
