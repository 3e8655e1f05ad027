//! A batch: cars of one model on one road, cut into chunks of [`LANES`] and run through
//! the RK4 kernel ([`crate::rk4`]).
//!
//! Lanes are gathered once per chunk straight from the cars' [`CarParams`]; a short
//! chunk is padded with copies of its last car (whose outcomes are dropped), so a car's
//! result is bit-identical whatever batch it is in and wherever it sits. The functions
//! here are generic over the laws and the observer; the sweep's own instantiations are
//! compiled once, in the `quarter-sweep-engine` crate. [`with_laws!`](crate::with_laws)
//! maps a run-time [`ModelKind`] to its law types.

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
        use $crate::laws::{Air, Linear, Passive, Skyhook};
        use $crate::{DamperKind, SpringKind};
        let model: $crate::ModelKind = $model;
        match (model.spring, model.damper) {
            (SpringKind::Linear, DamperKind::Passive) => $go!(Linear, Passive),
            (SpringKind::Linear, DamperKind::Skyhook) => $go!(Linear, Skyhook),
            (SpringKind::Air, DamperKind::Passive) => $go!(Air, Passive),
            (SpringKind::Air, DamperKind::Skyhook) => $go!(Air, Skyhook),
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

/// [`simulate_laws`] for a run-time model on the fastest back end. Generic over the
/// observer: each observer type compiles the kernel of every model again, so the sweep
/// itself goes through the engine crate's entry points instead.
pub fn simulate_chunks<C: ChunkObserver>(
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    make_observer: impl FnMut(usize, usize) -> C,
) -> Vec<(Vec<LaneOutcome>, C)> {
    simulate_chunks_on(
        Backend::detected(),
        model,
        cars,
        road,
        control,
        make_observer,
    )
    .expect("the detected back end is available")
}

/// [`simulate_chunks`] on a chosen back end; `None` if this CPU cannot run it.
pub fn simulate_chunks_on<C: ChunkObserver>(
    backend: Backend,
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    make_observer: impl FnMut(usize, usize) -> C,
) -> Option<Vec<(Vec<LaneOutcome>, C)>> {
    macro_rules! go {
        ($s:ty, $d:ty) => {
            simulate_laws::<$s, $d, C>(backend, cars, road, control, make_observer)
        };
    }
    crate::with_laws!(model, go)
}

/// Runs every car with one per-lane [`Observer`] each (`make_observer(i)` for car `i`).
pub fn simulate<O: Observer>(
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    mut make_observer: impl FnMut(usize) -> O,
) -> Vec<(LaneOutcome, O)> {
    let mut next = 0;
    let chunks = simulate_chunks(model, cars, road, control, |_, lanes| {
        let obs = PerLane((next..next + lanes).map(&mut make_observer).collect());
        next += lanes;
        obs
    });
    let mut out = Vec::with_capacity(cars.len());
    for (outcomes, per_lane) in chunks {
        out.extend(outcomes.into_iter().zip(per_lane.0));
    }
    out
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
