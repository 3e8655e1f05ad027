//! A batch: cars of one model on one road, cut into chunks of [`LANES`] and run through
//! the RK4 kernel ([`crate::rk4`]).
//!
//! Lanes are gathered once per chunk straight from the cars' [`CarParams`]; a short
//! chunk is padded with copies of its last car (whose outcomes are dropped), so a car's
//! result is bit-identical whatever batch it is in and wherever it sits.
//! [`simulate_laws`] is generic over the laws and the chunk observer; its instantiations
//! are compiled once, in the `quarter-sweep-engine` crate (which also has `simulate`,
//! `simulate_on` and `simulate_car` for any per-lane observer, called through `dyn`), and
//! nowhere in this crate, which compiles no kernel.
//! [`with_laws!`](crate::with_laws) maps a run-time [`ModelKind`] to its law types.

use crate::lanes::{ChunkObserver, LaneOutcome, LANES};
use crate::laws::{DamperLaw, SpringLaw};
use crate::rk4::{Kernel, KernelBuild};
use crate::simd::{dispatch_on, dispatch_simd, Backend};
use crate::{CarParams, ControlMode, RoadProfile};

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
/// if this CPU cannot run `backend`. `B` picks the [`Hot`](crate::Hot) or the
/// [`Compact`](crate::Compact) build of the kernel. Every back end and both builds give
/// the same bits.
pub fn simulate_laws<S: SpringLaw, D: DamperLaw, C: ChunkObserver, B: KernelBuild>(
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
        if !B::COMPACT && S::PAIRED && backend != Backend::Portable && chunk + 1 < n_chunks {
            // Two chunks side by side: their dependency chains overlap in the CPU. On AVX2
            // the pair's state lives in memory, which for the linear spring is no slower
            // than a lone chunk's spills and does not hang on where the register allocator
            // put them: measured 2026-12-24 on an AMD EPYC Zen 5 (its AVX2 kernel, by
            // QUARTER_SWEEP_BACKEND=avx2), 0.89x / 0.96x the time of a lone chunk for
            // linear_passive / linear_skyhook, where the lone chunk's tire `min` had cost
            // 11 % (docs/performance-log.md; on a Zen 3 host before the tire's cap existed, a
            // lone chunk was 4.6 % faster).
            let ((ca, la), (cb, lb)) = (chunk_cars(cars, chunk), chunk_cars(cars, chunk + 1));
            let mut oa = make_observer(chunk, la);
            let mut ob = make_observer(chunk + 1, lb);
            let kernel = Kernel::<S, D, C, B, 2> {
                cars: [&ca, &cb],
                road,
                control,
                obs: [&mut oa, &mut ob],
                laws: std::marker::PhantomData,
            };
            let [ra, rb] = dispatch_simd(backend, kernel).ok()?;
            out.push((ra[..la].to_vec(), oa));
            out.push((rb[..lb].to_vec(), ob));
            chunk += 2;
        } else {
            let (c, lanes) = chunk_cars(cars, chunk);
            let mut obs = make_observer(chunk, lanes);
            let kernel = Kernel::<S, D, C, B, 1> {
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
