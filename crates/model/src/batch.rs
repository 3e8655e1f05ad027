//! A batch: cars of one model on one road, cut into chunks of [`LANES`] and run through
//! the RK4 kernel ([`crate::rk4`]).
//!
//! Lanes are gathered once per chunk straight from the cars' [`CarParams`]; a short
//! chunk is padded with copies of its last car (whose outcomes are dropped), so a car's
//! result is bit-identical whatever batch it is in and wherever it sits.
//! [`simulate_laws`] is generic over the laws and the chunk observer: the sweep's own
//! instantiations are compiled once, in the `quarter-sweep-engine` crate. [`simulate`],
//! [`simulate_on`] and [`simulate_car`] take any per-lane [`Observer`] but call it through
//! `dyn` ([`simulate_dyn_on`]), so their kernels are compiled once, here, and a test or
//! an example that uses them does not compile every model's kernel again.
//! [`with_laws!`](crate::with_laws) maps a run-time [`ModelKind`] to its law types.

use crate::lanes::{ChunkObserver, LaneOutcome, Observer, PerLane, LANES};
use crate::laws::{DamperLaw, SpringLaw};
use crate::rk4::Kernel;
use crate::simd::{dispatch_on, Backend};
use crate::{CarParams, ControlMode, ModelKind, RoadProfile};

/// Calls the macro `$go!(SpringType, DamperType)` for a run-time [`ModelKind`]: the one
/// place that maps model names to law types (a new law adds its line here).
///
/// ```
/// use quarter_sweep_model::{with_laws, DamperLaw, ModelKind, SpringLaw};
/// macro_rules! names { ($s:ty, $d:ty) => { (<$s as SpringLaw>::KIND, <$d as DamperLaw>::KIND) } }
/// let m = ModelKind::AIR_SKYHOOK;
/// assert_eq!(with_laws!(m, names), (m.spring, m.damper));
/// ```
#[macro_export]
macro_rules! with_laws {
    ($model:expr, $go:ident) => {{
        use $crate::laws::{
            Add, Air, Air2, Groundhook, Hybrid, Linear, Lqr, Passive, ShAdd, Skyhook, SkyhookOnOff,
        };
        use $crate::{DamperKind, SpringKind};
        let model: $crate::ModelKind = $model;
        macro_rules! damper {
            ($spring:ty) => {
                match model.damper {
                    DamperKind::Passive => $go!($spring, Passive),
                    DamperKind::Skyhook => $go!($spring, Skyhook),
                    DamperKind::SkyhookOnOff => $go!($spring, SkyhookOnOff),
                    DamperKind::Groundhook => $go!($spring, Groundhook),
                    DamperKind::Hybrid => $go!($spring, Hybrid),
                    DamperKind::Add => $go!($spring, Add),
                    DamperKind::ShAdd => $go!($spring, ShAdd),
                    DamperKind::Lqr => $go!($spring, Lqr),
                }
            };
        }
        match model.spring {
            SpringKind::Linear => damper!(Linear),
            SpringKind::Air => damper!(Air),
            SpringKind::Air2 => damper!(Air2),
        }
    }};
}

/// The `LANES` cars of chunk `chunk` (padded with copies of the last car).
#[inline]
fn chunk_cars(cars: &[CarParams], chunk: usize) -> ([CarParams; LANES], usize) {
    let start = chunk * LANES;
    let lanes = LANES.min(cars.len() - start);
    (
        std::array::from_fn(|i| cars[start + i.min(lanes - 1)]),
        lanes,
    )
}

/// Runs `cars` as `S` x `D` on `road` in chunks, with one [`ChunkObserver`] per chunk:
/// `make_observer(chunk, lanes)` gets the chunk index and its number of real cars. `None`
/// if this CPU cannot run `backend`. Every back end gives the same bits.
pub fn simulate_laws<S: SpringLaw, D: DamperLaw, C: ChunkObserver>(
    backend: Backend,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    mut make_observer: impl FnMut(usize, usize) -> C,
) -> Option<Vec<(Vec<LaneOutcome>, C)>> {
    if !backend.available() {
        return None;
    }
    let n_chunks = cars.len().div_ceil(LANES);
    let mut out = Vec::with_capacity(n_chunks);
    let mut chunk = 0;
    while chunk < n_chunks {
        if S::PAIRED && chunk + 1 < n_chunks {
            // Two chunks side by side: their dependency chains overlap in the CPU.
            let ((ca, la), (cb, lb)) = (chunk_cars(cars, chunk), chunk_cars(cars, chunk + 1));
            let mut oa = make_observer(chunk, la);
            let mut ob = make_observer(chunk + 1, lb);
            let kernel = Kernel::<S, D, C, 2> {
                cars: [&ca, &cb],
                road,
                control,
                obs: [&mut oa, &mut ob],
                laws: std::marker::PhantomData,
            };
            let [ra, rb] = dispatch_on(backend, kernel).ok()?;
            out.push((ra[..la].to_vec(), oa));
            out.push((rb[..lb].to_vec(), ob));
            chunk += 2;
        } else {
            let (c, lanes) = chunk_cars(cars, chunk);
            let mut obs = make_observer(chunk, lanes);
            let kernel = Kernel::<S, D, C, 1> {
                cars: [&c],
                road,
                control,
                obs: [&mut obs],
                laws: std::marker::PhantomData,
            };
            let [outcomes] = dispatch_on(backend, kernel).ok()?;
            out.push((outcomes[..lanes].to_vec(), obs));
            chunk += 1;
        }
    }
    Some(out)
}

/// A chunk's per-lane observers, called through `dyn`: the one observer type of
/// [`simulate_dyn_on`], so the kernel of every model is compiled once, in this crate,
/// whatever observers the callers use.
type DynLanes<'a> = PerLane<&'a mut dyn Observer>;

/// Runs every car through the chunk kernel on `backend`, car `i` observed by
/// `observers[i]`; `None` if this CPU cannot run `backend`. Not generic: the kernels are
/// compiled here once (the sweep's own, faster instantiations are the engine crate's).
#[inline(never)]
pub fn simulate_dyn_on(
    backend: Backend,
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    observers: &mut [&mut dyn Observer],
) -> Option<Vec<LaneOutcome>> {
    assert_eq!(cars.len(), observers.len(), "one observer per car");
    let mut chunks = observers.chunks_mut(LANES);
    // One short Vec per chunk of 8 cars (not in the time loop).
    let make = |_, _| -> DynLanes<'_> {
        PerLane(
            chunks
                .next()
                .expect("one slice per chunk")
                .iter_mut()
                .map(|o| &mut **o as &mut dyn Observer)
                .collect(),
        )
    };
    macro_rules! go {
        ($s:ty, $d:ty) => {
            simulate_laws::<$s, $d, DynLanes>(backend, cars, road, control, make)
        };
    }
    let out = crate::with_laws!(model, go)?;
    Some(out.into_iter().flat_map(|(o, _)| o).collect())
}

/// Runs every car with one per-lane [`Observer`] each (`make_observer(i)` for car `i`) on
/// `backend`; `None` if this CPU cannot run it. Every back end gives the same bits.
pub fn simulate_on<O: Observer>(
    backend: Backend,
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    make_observer: impl FnMut(usize) -> O,
) -> Option<Vec<(LaneOutcome, O)>> {
    let mut observers: Vec<O> = (0..cars.len()).map(make_observer).collect();
    let outcomes = {
        let mut dyns: Vec<&mut dyn Observer> = observers
            .iter_mut()
            .map(|o| o as &mut dyn Observer)
            .collect();
        simulate_dyn_on(backend, model, cars, road, control, &mut dyns)?
    };
    Some(outcomes.into_iter().zip(observers).collect())
}

/// Runs every car with one per-lane [`Observer`] each (`make_observer(i)` for car `i`),
/// on the fastest back end.
pub fn simulate<O: Observer>(
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    make_observer: impl FnMut(usize) -> O,
) -> Vec<(LaneOutcome, O)> {
    simulate_on(
        Backend::detected(),
        model,
        cars,
        road,
        control,
        make_observer,
    )
    .expect("the detected back end is available")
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
    let mut lanes = simulate(model, std::slice::from_ref(car), road, control, |_| {
        crate::lanes::Recorder::with_steps(road.n_steps())
    });
    let (outcome, rec) = lanes.pop().expect("one lane");
    for s in &rec.samples {
        obs.observe(s);
    }
    outcome
}
