//! The structure-of-arrays batch and its fixed-step RK4 kernel.
//!
//! Equations of motion (seed eqs. 1-3), coordinates upward-positive from static equilibrium:
//!
//! ```text
//! m_s a_s = -F_sp - F_d                 (N)
//! m_u a_u =  F_sp + F_d - F_t
//! F_t     =  k_u (x_u - z)              (linear point-contact tire)
//! ```
//!
//! `F_sp` is the spring force (tension-positive, see [`crate::AirSpring`] for the air
//! spring) and `F_d = c (v_s - v_u)` the damper force, with `c = c_s` for the passive damper
//! and the skyhook law below for the semi-active one.
//!
//! **Skyhook (deviation from seed eq. 12, whose sign is wrong):** `c_sky = 2 zeta_sky
//! sqrt(k_s m_s)`. If `v_s (v_s - v_u) > 0` the valve is on and
//! `c = clamp(c_sky v_s / (v_s - v_u), c_min, c_max)`; otherwise `c = c_min`. The seed's
//! eq. 12 divides by `v_u - v_s`, which would make `c` negative whenever the valve is on.
//!
//! Integration is classic RK4 with step `dt`. Cars run in chunks of [`LANES`] (see
//! [`crate::simulate_chunk`]): lanes-outer, time-inner, reading only the shared road
//! samples, so a car's result is bit-identical whatever batch it is in and wherever it
//! sits. A short chunk is padded with copies of its last car. Nothing is allocated inside
//! the time loop. [`simulate_car_scalar`] is the plain scalar path the chunk kernel is
//! checked against.

use crate::chunk::{simulate_chunk, simulate_chunks_together, ChunkObserver, PerLane, LANES};
use crate::{AirSpring, CarParams, ControlMode, DamperKind, ModelKind, RoadProfile, SpringKind};

/// One step point of one car, handed to an [`Observer`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sample {
    /// Step index k (t = k dt).
    pub step: usize,
    /// Time, s.
    pub t_s: f64,
    /// Sprung-mass displacement, m.
    pub x_s_m: f64,
    /// Sprung-mass velocity, m/s.
    pub v_s_m_s: f64,
    /// Unsprung-mass displacement, m.
    pub x_u_m: f64,
    /// Unsprung-mass velocity, m/s.
    pub v_u_m_s: f64,
    /// Sprung-mass acceleration (the right-hand side at this state), m/s^2.
    pub a_s_m_s2: f64,
    /// Road height, m.
    pub z_m: f64,
    /// Dynamic tire force `k_u (x_u - z)`, N.
    pub tire_force_n: f64,
    /// Suspension travel `x_s - x_u`, m.
    pub travel_m: f64,
    /// Whether the skyhook valve is on (always false for a passive damper).
    pub valve_on: bool,
}

/// Receives every step point of one lane, `k = 0..=n_steps`, in order.
pub trait Observer {
    /// Called once per step point.
    fn observe(&mut self, sample: &Sample);
}

impl<A: Observer, B: Observer> Observer for (A, B) {
    #[inline(always)]
    fn observe(&mut self, sample: &Sample) {
        self.0.observe(sample);
        self.1.observe(sample);
    }
}

impl<O: Observer> Observer for Option<O> {
    #[inline(always)]
    fn observe(&mut self, sample: &Sample) {
        if let Some(o) = self {
            o.observe(sample);
        }
    }
}

/// Stores every sample of a lane: the time series of a recorded run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recorder {
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

impl Recorder {
    /// A recorder with room for `n_steps + 1` samples, so it never reallocates in the loop.
    pub fn with_steps(n_steps: usize) -> Self {
        Self {
            samples: Vec::with_capacity(n_steps + 1),
        }
    }
}

impl Observer for Recorder {
    #[inline]
    fn observe(&mut self, sample: &Sample) {
        self.samples.push(*sample);
    }
}

/// Health of a lane at the end of its run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LaneStatus {
    /// Ran to the end inside the model's validity.
    Ok,
    /// The air spring's deformation left its valid stroke (`k_air <= 0`) or `V <= 0`.
    StrokeExceeded,
    /// The state became non-finite.
    Diverged,
}

impl LaneStatus {
    /// `ok`, `stroke_exceeded` or `diverged`, as in the `status` column.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::StrokeExceeded => "stroke_exceeded",
            Self::Diverged => "diverged",
        }
    }

    /// Whether the metrics of the lane are meaningful.
    pub fn is_ok(self) -> bool {
        self == Self::Ok
    }
}

/// The outcome of one lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneOutcome {
    /// Health.
    pub status: LaneStatus,
    /// Last step point that was observed (`n_steps` when the lane ran to the end).
    pub last_step: usize,
}

/// A batch of quarter cars of one model, stored as structure of arrays: one `Vec<f64>` per
/// parameter, all of the same length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CarBatch {
    /// m_s, kg.
    pub sprung_mass_kg: Vec<f64>,
    /// m_u, kg.
    pub unsprung_mass_kg: Vec<f64>,
    /// k_s, N/m.
    pub spring_stiffness_n_per_m: Vec<f64>,
    /// k_u, N/m.
    pub tire_stiffness_n_per_m: Vec<f64>,
    /// c_s, N s/m.
    pub damping_n_s_per_m: Vec<f64>,
    /// P0, Pa.
    pub p0_pa: Vec<f64>,
    /// Pa, Pa.
    pub pa_pa: Vec<f64>,
    /// V0, m^3.
    pub v0_m3: Vec<f64>,
    /// n.
    pub polytropic_n: Vec<f64>,
    /// h0, m.
    pub h0_m: Vec<f64>,
    /// zeta_sky.
    pub zeta_sky: Vec<f64>,
    /// c_min, N s/m.
    pub c_min_n_s_per_m: Vec<f64>,
    /// c_max, N s/m.
    pub c_max_n_s_per_m: Vec<f64>,
}

impl CarBatch {
    /// An empty batch with room for `n` cars.
    pub fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Self {
            sprung_mass_kg: v(),
            unsprung_mass_kg: v(),
            spring_stiffness_n_per_m: v(),
            tire_stiffness_n_per_m: v(),
            damping_n_s_per_m: v(),
            p0_pa: v(),
            pa_pa: v(),
            v0_m3: v(),
            polytropic_n: v(),
            h0_m: v(),
            zeta_sky: v(),
            c_min_n_s_per_m: v(),
            c_max_n_s_per_m: v(),
        }
    }

    /// Appends a car.
    pub fn push(&mut self, car: &CarParams) {
        self.sprung_mass_kg.push(car.sprung_mass_kg);
        self.unsprung_mass_kg.push(car.unsprung_mass_kg);
        self.spring_stiffness_n_per_m
            .push(car.spring_stiffness_n_per_m);
        self.tire_stiffness_n_per_m.push(car.tire_stiffness_n_per_m);
        self.damping_n_s_per_m.push(car.damping_n_s_per_m);
        self.p0_pa.push(car.air.p0_pa);
        self.pa_pa.push(car.air.pa_pa);
        self.v0_m3.push(car.air.v0_m3);
        self.polytropic_n.push(car.air.polytropic_n);
        self.h0_m.push(car.air.h0_m);
        self.zeta_sky.push(car.skyhook.zeta_sky);
        self.c_min_n_s_per_m.push(car.skyhook.c_min_n_s_per_m);
        self.c_max_n_s_per_m.push(car.skyhook.c_max_n_s_per_m);
    }

    /// Builds a batch from cars.
    pub fn from_cars(cars: &[CarParams]) -> Self {
        let mut batch = Self::with_capacity(cars.len());
        for car in cars {
            batch.push(car);
        }
        batch
    }

    /// Number of cars.
    pub fn len(&self) -> usize {
        self.sprung_mass_kg.len()
    }

    /// Whether the batch is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The parameters of car `i`.
    pub fn car(&self, i: usize) -> CarParams {
        CarParams {
            sprung_mass_kg: self.sprung_mass_kg[i],
            unsprung_mass_kg: self.unsprung_mass_kg[i],
            spring_stiffness_n_per_m: self.spring_stiffness_n_per_m[i],
            tire_stiffness_n_per_m: self.tire_stiffness_n_per_m[i],
            damping_n_s_per_m: self.damping_n_s_per_m[i],
            air: crate::AirSpringParams {
                p0_pa: self.p0_pa[i],
                pa_pa: self.pa_pa[i],
                v0_m3: self.v0_m3[i],
                polytropic_n: self.polytropic_n[i],
                h0_m: self.h0_m[i],
            },
            skyhook: crate::SkyhookParams {
                zeta_sky: self.zeta_sky[i],
                c_min_n_s_per_m: self.c_min_n_s_per_m[i],
                c_max_n_s_per_m: self.c_max_n_s_per_m[i],
            },
        }
    }

    fn assert_consistent(&self) {
        let n = self.len();
        for (name, len) in [
            ("unsprung_mass_kg", self.unsprung_mass_kg.len()),
            (
                "spring_stiffness_n_per_m",
                self.spring_stiffness_n_per_m.len(),
            ),
            ("tire_stiffness_n_per_m", self.tire_stiffness_n_per_m.len()),
            ("damping_n_s_per_m", self.damping_n_s_per_m.len()),
            ("p0_pa", self.p0_pa.len()),
            ("pa_pa", self.pa_pa.len()),
            ("v0_m3", self.v0_m3.len()),
            ("polytropic_n", self.polytropic_n.len()),
            ("h0_m", self.h0_m.len()),
            ("zeta_sky", self.zeta_sky.len()),
            ("c_min_n_s_per_m", self.c_min_n_s_per_m.len()),
            ("c_max_n_s_per_m", self.c_max_n_s_per_m.len()),
        ] {
            assert_eq!(
                len, n,
                "CarBatch column {name} has {len} cars, expected {n}"
            );
        }
    }

    /// Simulates every car of the batch as `model` over `road`, sequentially (callers
    /// parallelise over batches). `make_observer(i)` builds lane `i`'s observer.
    pub fn simulate<O: Observer>(
        &self,
        model: ModelKind,
        road: &RoadProfile,
        control: ControlMode,
        mut make_observer: impl FnMut(usize) -> O,
    ) -> Vec<(LaneOutcome, O)> {
        let mut next = 0;
        let chunks = self.simulate_chunks(model, road, control, |_, lanes| {
            let obs = PerLane((next..next + lanes).map(&mut make_observer).collect());
            next += lanes;
            obs
        });
        let mut out = Vec::with_capacity(self.len());
        for (outcomes, per_lane) in chunks {
            out.extend(outcomes.into_iter().zip(per_lane.0));
        }
        out
    }

    /// Simulates the batch in chunks of [`LANES`] cars with one [`ChunkObserver`] per
    /// chunk, the fast path: `make_observer(chunk, lanes)` gets the chunk index and its
    /// number of real cars (the rest of the chunk is padding, whose outcomes are dropped).
    pub fn simulate_chunks<C: ChunkObserver>(
        &self,
        model: ModelKind,
        road: &RoadProfile,
        control: ControlMode,
        mut make_observer: impl FnMut(usize, usize) -> C,
    ) -> Vec<(Vec<LaneOutcome>, C)> {
        self.assert_consistent();
        let n = self.len();
        let n_chunks = n.div_ceil(LANES);
        let lanes_of = |chunk: usize| LANES.min(n - chunk * LANES);
        let cars_of = |chunk: usize| -> [CarParams; LANES] {
            let (start, lanes) = (chunk * LANES, lanes_of(chunk));
            std::array::from_fn(|i| self.car(start + i.min(lanes - 1)))
        };
        // Measured (sweep run, sweeps/bench): two linear chunks side by side run faster
        // than one (their short dependency chains overlap); for the air spring, whose
        // step keeps more values live, pairing is 3 % slower (2.88e8 vs 2.95e8 car-steps/s
        // on 2 threads).
        let together = model.spring == SpringKind::Linear;
        let mut out = Vec::with_capacity(n_chunks);
        let mut chunk = 0;
        while chunk < n_chunks {
            if together && chunk + 1 < n_chunks {
                // Two chunks side by side: their dependency chains overlap in the CPU.
                let (ca, cb) = (cars_of(chunk), cars_of(chunk + 1));
                let mut oa = make_observer(chunk, lanes_of(chunk));
                let mut ob = make_observer(chunk + 1, lanes_of(chunk + 1));
                let [ra, rb] =
                    simulate_chunks_together([&ca, &cb], model, road, control, [&mut oa, &mut ob]);
                out.push((ra[..lanes_of(chunk)].to_vec(), oa));
                out.push((rb[..lanes_of(chunk + 1)].to_vec(), ob));
                chunk += 2;
            } else {
                let cars = cars_of(chunk);
                let mut obs = make_observer(chunk, lanes_of(chunk));
                let outcomes = simulate_chunk(&cars, model, road, control, &mut obs);
                out.push((outcomes[..lanes_of(chunk)].to_vec(), obs));
                chunk += 1;
            }
        }
        out
    }
}

/// Simulates one car through the chunk kernel (padded with copies of itself). A failing
/// lane stops at the step point where it failed; that point is not observed.
pub fn simulate_car<O: Observer>(
    car: &CarParams,
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut O,
) -> LaneOutcome {
    struct First<'a, O>(&'a mut O);
    impl<O: Observer> ChunkObserver for First<'_, O> {
        type Regs<W: crate::Wide> = ();
        fn load<W: crate::Wide>(&mut self, _w: W) {}
        fn store<W: crate::Wide>(&mut self, _w: W, _regs: ()) {}
        #[inline]
        fn observe_chunk<W: crate::Wide>(&mut self, w: W, _: &mut (), s: &crate::WideSample<W>) {
            let s = s.to_arrays(w);
            if s.alive[0] {
                self.0.observe(&s.lane(0));
            }
        }
    }
    simulate_chunk(&[*car; LANES], model, road, control, &mut First(obs))[0]
}

/// The plain scalar path: one car, `f64::powf` and `f64::clamp`, no chunking, no SIMD. It
/// is the reference the chunk kernel is tested against (agreement within 1e-12 relative).
/// It performs RK4 with the kernel's fused multiply-adds, so that the two differ only in
/// what is under test: the vector code, the binomial-series power and the skyhook clamp.
pub fn simulate_car_scalar<O: Observer>(
    car: &CarParams,
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut O,
) -> LaneOutcome {
    let linear = || LinearLaw {
        k: car.spring_stiffness_n_per_m,
    };
    let passive = || PassiveLaw {
        c: car.damping_n_s_per_m,
    };
    let sky = || SkyhookLaw {
        c_sky: car.c_sky_n_s_per_m(),
        c_min: car.skyhook.c_min_n_s_per_m,
        c_max: car.skyhook.c_max_n_s_per_m,
    };
    let per_stage = control == ControlMode::PerStage;
    match (model.spring, model.damper) {
        (SpringKind::Linear, DamperKind::Passive) => {
            run::<_, _, _, false>(car, linear(), passive(), road, obs)
        }
        (SpringKind::Linear, DamperKind::Skyhook) if per_stage => {
            run::<_, _, _, true>(car, linear(), sky(), road, obs)
        }
        (SpringKind::Linear, DamperKind::Skyhook) => {
            run::<_, _, _, false>(car, linear(), sky(), road, obs)
        }
        (SpringKind::Air, damper) => {
            let Some(air) = AirLaw::new(car) else {
                return LaneOutcome {
                    status: LaneStatus::StrokeExceeded,
                    last_step: 0,
                };
            };
            match damper {
                DamperKind::Passive => run::<_, _, _, false>(car, air, passive(), road, obs),
                DamperKind::Skyhook if per_stage => {
                    run::<_, _, _, true>(car, air, sky(), road, obs)
                }
                DamperKind::Skyhook => run::<_, _, _, false>(car, air, sky(), road, obs),
            }
        }
    }
}

trait SpringLaw: Copy {
    fn force_n(&self, travel_m: f64) -> f64;
    fn in_stroke(&self, travel_m: f64) -> bool;
}

trait DamperLaw: Copy {
    /// The coefficient and valve state for the velocities.
    fn coefficient(&self, v_s: f64, v_u: f64) -> (f64, bool);
}

#[derive(Clone, Copy)]
struct LinearLaw {
    k: f64,
}

impl SpringLaw for LinearLaw {
    #[inline(always)]
    fn force_n(&self, travel_m: f64) -> f64 {
        self.k * travel_m
    }
    #[inline(always)]
    fn in_stroke(&self, _travel_m: f64) -> bool {
        true
    }
}

#[derive(Clone, Copy)]
struct AirLaw {
    spring: AirSpring,
    min_travel_m: f64,
    max_travel_m: f64,
}

impl AirLaw {
    fn new(car: &CarParams) -> Option<Self> {
        let spring = AirSpring::new(car.air);
        let (dh_min, dh_max) = spring.stroke_m()?;
        Some(Self {
            spring,
            min_travel_m: -dh_max,
            max_travel_m: -dh_min,
        })
    }
}

impl SpringLaw for AirLaw {
    #[inline(always)]
    fn force_n(&self, travel_m: f64) -> f64 {
        self.spring.spring_force_n(travel_m)
    }
    #[inline(always)]
    fn in_stroke(&self, travel_m: f64) -> bool {
        travel_m >= self.min_travel_m && travel_m <= self.max_travel_m
    }
}

#[derive(Clone, Copy)]
struct PassiveLaw {
    c: f64,
}

impl DamperLaw for PassiveLaw {
    #[inline(always)]
    fn coefficient(&self, _v_s: f64, _v_u: f64) -> (f64, bool) {
        (self.c, false)
    }
}

#[derive(Clone, Copy)]
struct SkyhookLaw {
    c_sky: f64,
    c_min: f64,
    c_max: f64,
}

impl DamperLaw for SkyhookLaw {
    #[inline(always)]
    fn coefficient(&self, v_s: f64, v_u: f64) -> (f64, bool) {
        let rel = v_s - v_u;
        if v_s * rel > 0.0 {
            ((self.c_sky * v_s / rel).clamp(self.c_min, self.c_max), true)
        } else {
            (self.c_min, false)
        }
    }
}

/// Derivatives `(a_s, a_u, F_t)` of the state.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn accelerations<S: SpringLaw>(
    spring: &S,
    inv_ms: f64,
    inv_mu: f64,
    ku: f64,
    c: f64,
    [xs, vs, xu, vu]: [f64; 4],
    z: f64,
) -> (f64, f64, f64) {
    // The kernel's contraction: spring plus damper force in one fused multiply-add.
    let f_susp = c.mul_add(vs - vu, spring.force_n(xs - xu));
    let f_t = ku * (xu - z);
    (-f_susp * inv_ms, (f_susp - f_t) * inv_mu, f_t)
}

#[inline(always)]
fn axpy(y: [f64; 4], h: f64, d: [f64; 4]) -> [f64; 4] {
    [
        h.mul_add(d[0], y[0]),
        h.mul_add(d[1], y[1]),
        h.mul_add(d[2], y[2]),
        h.mul_add(d[3], y[3]),
    ]
}

fn run<S: SpringLaw, D: DamperLaw, O: Observer, const PER_STAGE: bool>(
    car: &CarParams,
    spring: S,
    damper: D,
    road: &RoadProfile,
    obs: &mut O,
) -> LaneOutcome {
    let inv_ms = 1.0 / car.sprung_mass_kg;
    let inv_mu = 1.0 / car.unsprung_mass_kg;
    let ku = car.tire_stiffness_n_per_m;
    let dt = road.dt_s();
    let half = 0.5 * dt;
    let sixth = dt / 6.0;
    let n = road.n_steps();
    let z = road.half_step_m();
    assert_eq!(z.len(), 2 * n + 1, "road profile length");
    let z0 = road.initial_height_m();
    let mut y = [z0, 0.0, z0, 0.0];
    for k in 0..=n {
        let z_k = z[2 * k];
        let (c, valve_on) = damper.coefficient(y[1], y[3]);
        let (as1, au1, f_t) = accelerations(&spring, inv_ms, inv_mu, ku, c, y, z_k);
        obs.observe(&Sample {
            step: k,
            t_s: k as f64 * dt,
            x_s_m: y[0],
            v_s_m_s: y[1],
            x_u_m: y[2],
            v_u_m_s: y[3],
            a_s_m_s2: as1,
            z_m: z_k,
            tire_force_n: f_t,
            travel_m: y[0] - y[2],
            valve_on,
        });
        if k == n {
            break;
        }
        let stage_c = |y: &[f64; 4]| {
            if PER_STAGE {
                damper.coefficient(y[1], y[3]).0
            } else {
                c
            }
        };
        let z_h = z[2 * k + 1];
        let z_1 = z[2 * k + 2];
        let d1 = [y[1], as1, y[3], au1];
        let y2 = axpy(y, half, d1);
        let (as2, au2, _) = accelerations(&spring, inv_ms, inv_mu, ku, stage_c(&y2), y2, z_h);
        let d2 = [y2[1], as2, y2[3], au2];
        let y3 = axpy(y, half, d2);
        let (as3, au3, _) = accelerations(&spring, inv_ms, inv_mu, ku, stage_c(&y3), y3, z_h);
        let d3 = [y3[1], as3, y3[3], au3];
        let y4 = axpy(y, dt, d3);
        let (as4, au4, _) = accelerations(&spring, inv_ms, inv_mu, ku, stage_c(&y4), y4, z_1);
        let d4 = [y4[1], as4, y4[3], au4];
        // d1 + 2 d2 + 2 d3 + d4 in the kernel's order and contraction.
        for i in 0..4 {
            let sum = 2.0f64.mul_add(d3[i], 2.0f64.mul_add(d2[i], d1[i])) + d4[i];
            y[i] = sixth.mul_add(sum, y[i]);
        }
        let status = if !y.iter().all(|v| v.is_finite()) {
            LaneStatus::Diverged
        } else if !spring.in_stroke(y[0] - y[2]) {
            LaneStatus::StrokeExceeded
        } else {
            continue;
        };
        return LaneOutcome {
            status,
            last_step: k,
        };
    }
    LaneOutcome {
        status: LaneStatus::Ok,
        last_step: n,
    }
}
