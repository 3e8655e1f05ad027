//! The one RK4: `LANES` cars step together, lanes-outer and time-inner, for any spring
//! and damper law.
//!
//! Equations of motion (seed eqs. 1-3), coordinates upward-positive from static
//! equilibrium:
//!
//! ```text
//! m_s a_s = -F_sp - F_d                 (N)
//! m_u a_u =  F_sp + F_d - F_t
//! F_t     =  min(k_u (x_u - z), W)      (point-contact tire; W = +inf if bilateral)
//! ```
//!
//! `F_sp` comes from the [`SpringLaw`] (which may add states of its own to the four of
//! the car), `F_d = c (v_s - v_u)` with `c` from the [`DamperLaw`]: once per step from the
//! state at the step start and held for the four stages ([`ControlMode::PerStep`]), or in
//! every stage ([`ControlMode::PerStage`]).
//!
//! A chunk keeps its state and constants in vector registers ([`Wide`]) for the whole
//! time loop and reads only the shared road samples. Every operation is the same IEEE
//! operation in every lane (no branch on a lane's value: the valve and the health checks
//! are selects and masks), so a car's bits do not depend on its lane, its neighbours or
//! the instruction set. A lane that fails (non-finite state, or the spring out of its
//! stroke) is marked dead at that step point; its arithmetic goes on harmlessly and
//! nothing is reported for it any more. Nothing is allocated inside the time loop.

use crate::lanes::{ChunkObserver, LaneOutcome, LaneStatus, WideSample, LANES};
use crate::laws::{gather, lag_factors, DamperLaw, Extra, Sensors, SpringLaw, TireLanes};
use crate::simd::{Wide, WideOp};
use crate::{CarParams, ControlMode, Param, RoadProfile};

/// 64 bytes at a 64-byte boundary: see [`Kernel`]'s `run`.
#[repr(C, align(64))]
struct FrameAlign([u8; 64]);

struct Masses<V> {
    /// `-1 / m_s`: `a_s = F_susp * (-1 / m_s)` has the bits of `-F_susp / m_s` (a sign
    /// flip is exact) without a sign flip per stage.
    neg_inv_ms: V,
    inv_mu: V,
    tire: TireLanes<V>,
}

/// A chunk's state: the car's four values and the spring's own.
#[derive(Clone, Copy)]
struct State<V, X> {
    x_s: V,
    v_s: V,
    x_u: V,
    v_u: V,
    spring: X,
}

type ChunkState<W, S> = State<<W as Wide>::V, <S as SpringLaw>::State<W>>;

impl<V: Copy, X: Copy> State<V, X> {
    /// `y + h d` per component, with the spring states' own rule.
    #[inline(always)]
    fn stage<W: Wide<V = V>>(&self, w: W, h: f64, d: &Self) -> Self
    where
        X: Extra<W>,
    {
        let h = w.splat(h);
        State {
            x_s: w.fma(h, d.x_s, self.x_s),
            v_s: w.fma(h, d.v_s, self.v_s),
            x_u: w.fma(h, d.x_u, self.x_u),
            v_u: w.fma(h, d.v_u, self.v_u),
            spring: self.spring.stage(w, h, d.spring),
        }
    }

    #[inline(always)]
    fn add<W: Wide<V = V>>(&self, w: W, d: &Self) -> Self
    where
        X: Extra<W>,
    {
        State {
            x_s: w.add(self.x_s, d.x_s),
            v_s: w.add(self.v_s, d.v_s),
            x_u: w.add(self.x_u, d.x_u),
            v_u: w.add(self.v_u, d.v_u),
            spring: self.spring.add(w, d.spring),
        }
    }
}

/// The derivatives at `y` with coefficient `c` (and the dynamic tire force), given the
/// spring's force and state derivatives `f_sp` at `y`.
#[inline(always)]
fn derivatives<W: Wide, S: SpringLaw>(
    w: W,
    m: &Masses<W::V>,
    c: W::V,
    y: &ChunkState<W, S>,
    (f_sp, d_spring): (W::V, S::State<W>),
    z: f64,
) -> (ChunkState<W, S>, W::V) {
    // Spring plus damper force on the body, downwards, in one fused multiply-add.
    let f_susp = w.fma(c, w.sub(y.v_s, y.v_u), f_sp);
    let f_t = if S::TIRE_CAP_BY_BRANCH && W::ONE_REGISTER {
        m.tire.force_by_branch(w, y.x_u, z)
    } else {
        m.tire.force(w, y.x_u, z)
    };
    let a_s = w.mul(f_susp, m.neg_inv_ms);
    let a_u = w.mul(w.sub(f_susp, f_t), m.inv_mu);
    let d = State {
        x_s: y.v_s,
        v_s: a_s,
        x_u: y.v_u,
        v_u: a_u,
        spring: d_spring,
    };
    (d, f_t)
}

/// One chunk's state in the time loop.
struct Chunk<'a, W: Wide, S: SpringLaw, D: DamperLaw, O: ChunkObserver> {
    spring: S::Lanes<W>,
    damper: D::Lanes<W>,
    masses: Masses<W::V>,
    obs: &'a mut O,
    regs: O::Regs<W>,
    y: ChunkState<W, S>,
    /// The valve's coefficient in force at the step start: the state of its first-order
    /// lag (with no lag, the last applied coefficient). What an accelerometer sees.
    c_in_force: W::V,
    /// `exp(-dt / (2 tau))` and `exp(-dt / tau)` of the valve lag (0 without one).
    lag_half: W::V,
    lag_full: W::V,
    alive: W::M,
    all_alive: bool,
    outcome: [LaneOutcome; LANES],
    running: bool,
}

impl<'a, W: Wide, S: SpringLaw, D: DamperLaw, O: ChunkObserver> Chunk<'a, W, S, D, O> {
    #[inline(always)]
    fn new(w: W, cars: &[CarParams; LANES], road: &RoadProfile, obs: &'a mut O) -> Self {
        let (spring, alive) = S::lanes(w, cars);
        let damper = D::lanes::<W, S>(w, cars);
        let masses = Masses {
            neg_inv_ms: gather(w, cars, |c| -1.0 / c[Param::SprungMass]),
            inv_mu: gather(w, cars, |c| 1.0 / c[Param::UnsprungMass]),
            tire: TireLanes::gather(w, cars),
        };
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
        let rest = S::rest(w, &spring);
        Self {
            spring,
            damper,
            masses,
            obs,
            regs,
            y: State {
                x_s: w.splat(z0),
                v_s: w.splat(0.0),
                x_u: w.splat(z0),
                v_u: w.splat(0.0),
                spring: rest,
            },
            c_in_force: gather(w, cars, |c| c[Param::CMin]),
            lag_half: gather(w, cars, |c| lag_factors(c, road.dt_s()).0),
            lag_full: gather(w, cars, |c| lag_factors(c, road.dt_s()).1),
            alive: w.mask(alive),
            all_alive: alive.iter().all(|a| *a),
            outcome,
            running: alive.iter().any(|a| *a),
        }
    }

    /// Observes step point `k` and, unless it is the last, advances the state to `k + 1`.
    #[inline(always)]
    fn step<T: Timing>(&mut self, w: W, k: usize, n: usize, z: &[f64], dt: f64, timing: T) {
        // A passive damper has no valve (and no lag); a constant once inlined.
        let semi_active = D::KIND != crate::DamperKind::Passive;
        if !self.running {
            return;
        }
        let (spring, damper, m) = (&self.spring, &self.damper, &self.masses);
        let y = self.y;
        let z_k = z[2 * k];
        // What the controller measures at `y`, with the spring force there and the
        // coefficient in force `c_prev`.
        let sensors = |y: &ChunkState<W, S>, f_sp: W::V, c_prev: W::V, z: f64| Sensors {
            v_s: y.v_s,
            v_u: y.v_u,
            travel_m: w.sub(y.x_s, y.x_u),
            tire_deflection_m: w.sub(y.x_u, w.splat(z)),
            a_s: if D::USES_ACCELERATION {
                w.mul(w.fma(c_prev, w.sub(y.v_s, y.v_u), f_sp), m.neg_inv_ms)
            } else {
                w.splat(0.0)
            },
        };
        let force = |y: &ChunkState<W, S>| S::force(w, spring, w.sub(y.x_s, y.x_u), &y.spring);
        let f1 = force(&y);
        let c_k = self.c_in_force;
        // The valve follows the command `u` through its lag, exactly while `u` is held:
        // `c(t) = u + (c_k - u) exp(-t / tau)`; the RK4 stages see its value at the step's
        // midpoint (`c = u` exactly without a lag).
        let (lag_half, lag_full) = (self.lag_half, self.lag_full);
        let lagged = |u: W::V| {
            if semi_active {
                w.fma(w.sub(c_k, u), lag_half, u)
            } else {
                u
            }
        };
        let (u, valve_on) = D::command(w, damper, &sensors(&y, f1.0, c_k, z_k));
        let c = lagged(u);
        let (d1, f_t) = derivatives::<W, S>(w, m, c, &y, f1, z_k);
        self.obs.observe_chunk(
            w,
            &mut self.regs,
            &WideSample {
                step: k,
                t_s: k as f64 * dt,
                x_s_m: y.x_s,
                v_s_m_s: y.v_s,
                x_u_m: y.x_u,
                v_u_m_s: y.v_u,
                a_s_m_s2: d1.v_s,
                z_m: z_k,
                tire_force_n: f_t,
                contact_force_n: w.sub(m.tire.static_load, f_t),
                static_load_n: m.tire.static_load,
                travel_m: w.sub(y.x_s, y.x_u),
                valve_on,
                alive: self.alive,
                all_alive: self.all_alive,
            },
        );
        if k == n {
            return;
        }
        // The stage's command and coefficient: the step's (held), or the law's at the
        // stage state, through the lag.
        let coeff = |y: &ChunkState<W, S>, f_sp: W::V, c_prev: W::V, z: f64| {
            if timing.per_stage() {
                let u = D::command(w, damper, &sensors(y, f_sp, c_prev, z)).0;
                (lagged(u), u)
            } else {
                (c, u)
            }
        };
        let (z_h, z_1) = (z[2 * k + 1], z[2 * k + 2]);
        // The weighted slope sum d1 + 2 d2 + 2 d3 + d4 is accumulated stage by stage, so
        // only one set of slopes is live at a time.
        let y2 = y.stage(w, 0.5 * dt, &d1);
        let f2 = force(&y2);
        let (c2, _) = coeff(&y2, f2.0, c, z_h);
        let (d2, _) = derivatives::<W, S>(w, m, c2, &y2, f2, z_h);
        let sum = d1.stage(w, 2.0, &d2);
        let y3 = y.stage(w, 0.5 * dt, &d2);
        let f3 = force(&y3);
        let (c3, _) = coeff(&y3, f3.0, c2, z_h);
        let (d3, _) = derivatives::<W, S>(w, m, c3, &y3, f3, z_h);
        let sum = sum.stage(w, 2.0, &d3);
        let y4 = y.stage(w, dt, &d3);
        let f4 = force(&y4);
        let (c4, u_last) = coeff(&y4, f4.0, c3, z_1);
        let (d4, _) = derivatives::<W, S>(w, m, c4, &y4, f4, z_1);
        if semi_active {
            // The lag state at the step's end, toward the latest command.
            self.c_in_force = w.fma(w.sub(c_k, u_last), lag_full, u_last);
        }
        let sum = sum.add(w, &d4);
        let next = y.stage(w, dt / 6.0, &sum);
        self.y = next;
        // Health: one mask, and a scalar pass only on the rare step where a lane newly
        // fails.
        // The sum of the four is finite exactly when each is (a NaN or an infinity
        // propagates), short of an overflow at 1e308, which is divergence anyway: one
        // check instead of four.
        let car_finite = w.is_finite(w.add(w.add(next.x_s, next.v_s), w.add(next.x_u, next.v_u)));
        let finite = next.spring.and_finite(w, car_finite);
        let healthy = w.and(finite, S::in_stroke(w, spring, w.sub(next.x_s, next.x_u)));
        // A spring's own states in their physical range (a constant `None` for a spring
        // without states to check).
        let state_ok = S::state_ok(w, spring, &next.spring);
        let healthy = match state_ok {
            Some(ok) => w.and(healthy, ok),
            None => healthy,
        };
        if w.any(w.and(self.alive, w.not(healthy))) {
            let (alive, healthy) = (w.bools(self.alive), w.bools(healthy));
            let (car_finite, finite) = (w.bools(car_finite), w.bools(finite));
            let state_ok = state_ok.map_or(finite, |m| w.bools(m));
            let mut still = alive;
            for i in 0..LANES {
                if alive[i] && !healthy[i] {
                    still[i] = false;
                    let status = if !car_finite[i] {
                        LaneStatus::Diverged
                    } else if !(state_ok[i] && finite[i]) {
                        LaneStatus::FlowUnstable
                    } else {
                        LaneStatus::StrokeExceeded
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

/// How a time loop knows whether the damper's law is evaluated in every RK4 stage
/// ([`ControlMode::PerStage`]) or once per step: a constant, one loop per timing (the
/// sweep's hot path), or a flag read at run time, one loop for both (half the code).
pub(crate) trait Timing: Copy {
    /// Whether the law is evaluated in every stage.
    fn per_stage(self) -> bool;
}

/// The timing as a constant.
#[derive(Clone, Copy)]
struct FixedTiming<const PER_STAGE: bool>;

impl<const PER_STAGE: bool> Timing for FixedTiming<PER_STAGE> {
    #[inline(always)]
    fn per_stage(self) -> bool {
        PER_STAGE
    }
}

/// The timing read at run time (a branch taken the same way at every step).
#[derive(Clone, Copy)]
struct RunTimeTiming(bool);

impl Timing for RunTimeTiming {
    #[inline(always)]
    fn per_stage(self) -> bool {
        self.0
    }
}

mod sealed {
    /// Only this module's two builds implement [`super::KernelBuild`].
    pub trait Sealed {}
    impl Sealed for super::Hot {}
    impl Sealed for super::Compact {}
}

/// Which instantiation of the kernel an entry point compiles: [`Hot`] or [`Compact`]
/// (sealed: there are these two). Both give the same bits.
pub trait KernelBuild: sealed::Sealed {
    /// Whether this is [`Compact`].
    const COMPACT: bool;
}

/// The sweep's hot path: one time loop per control timing (on the SIMD back ends; the
/// portable one has one loop, [`Wide::ONE_TIME_LOOP`]), and on the SIMD back ends two
/// chunks side by side for a spring that gains by it ([`crate::SpringLaw::PAIRED`]).
#[derive(Debug)]
pub enum Hot {}

/// Half the code or less, for entry points whose cost is elsewhere (the observed runs, whose
/// observers cost more than the step): one time loop for both timings, one chunk at a time.
#[derive(Debug)]
pub enum Compact {}

impl KernelBuild for Hot {
    const COMPACT: bool = false;
}

impl KernelBuild for Compact {
    const COMPACT: bool = true;
}

/// The time loop over `K` chunks: the `K` chunks advance together step by step; their
/// computations are independent, so the CPU overlaps one chunk's dependency chain with
/// the other's.
#[inline(always)]
fn time_loop<W: Wide, S: SpringLaw, D: DamperLaw, O: ChunkObserver, const K: usize, T: Timing>(
    w: W,
    chunks: &mut [Chunk<'_, W, S, D, O>; K],
    road: &RoadProfile,
    timing: T,
) {
    let n = road.n_steps();
    let z = road.half_step_m();
    assert_eq!(z.len(), 2 * n + 1, "road profile length");
    let dt = road.dt_s();
    for k in 0..=n {
        for c in chunks.iter_mut() {
            c.step(w, k, n, z, dt, timing);
        }
        if chunks.iter().all(|c| !c.running) {
            break;
        }
    }
    for c in chunks.iter_mut() {
        c.obs.store(w, c.regs);
    }
}

/// The whole simulation of `K` chunks of one spring x damper as a [`WideOp`], compiled
/// once per back end.
pub(crate) struct Kernel<'c, 'o, S, D, O, B, const K: usize> {
    pub cars: [&'c [CarParams; LANES]; K],
    pub road: &'c RoadProfile,
    pub control: ControlMode,
    pub obs: [&'o mut O; K],
    pub laws: std::marker::PhantomData<(S, D, B)>,
}

impl<S: SpringLaw, D: DamperLaw, O: ChunkObserver, B: KernelBuild, const K: usize> WideOp
    for Kernel<'_, '_, S, D, O, B, K>
{
    type Output = [[LaneOutcome; LANES]; K];

    #[inline(always)]
    fn run<W: Wide>(self, w: W) -> Self::Output {
        let Self {
            cars,
            road,
            control,
            obs,
            ..
        } = self;
        // A 64-byte-aligned local in memory makes LLVM realign this frame (the kernel
        // is inlined into it): its ymm and zmm spills then go to aligned slots. On the
        // ABI's 16-byte alignment they were unaligned, at offsets that moved with the
        // callers' stack depth, so a 32-byte slot could straddle two cache lines.
        // Measured: 7-14 % faster on four of the five bench models
        // (docs/performance-log.md), the same bits.
        // (A `let`: `&FrameAlign([0; 64])` alone would be promoted to a static.)
        let frame_align = FrameAlign([0; 64]);
        std::hint::black_box(&frame_align);
        let mut obs = obs.into_iter();
        let mut chunks: [Chunk<'_, W, S, D, O>; K] = std::array::from_fn(|j| {
            Chunk::new(
                w,
                cars[j],
                road,
                obs.next().expect("one observer per chunk"),
            )
        });
        // A passive damper ignores the state: one time loop serves both timings.
        let per_stage = control == ControlMode::PerStage && D::KIND != crate::DamperKind::Passive;
        if B::COMPACT || W::ONE_TIME_LOOP {
            time_loop(w, &mut chunks, road, RunTimeTiming(per_stage));
        } else if per_stage {
            time_loop(w, &mut chunks, road, FixedTiming::<true>);
        } else {
            time_loop(w, &mut chunks, road, FixedTiming::<false>);
        }
        chunks.map(|c| c.outcome)
    }
}
