//! `sweep check`'s warnings about the tire and the stroke: roads likely to lift the
//! wheel, a semi-active valve that leaves the wheel hop undamped, and random roads likely to push
//! an air spring out of its stroke.
//!
//! The estimates are linear (docs/design.md section 1): the quarter car with its spring
//! linearised at rest, the passive damper `c_s` of the vehicle section (a skyhook with a
//! small `c_min` damps the wheel less, so its real figures are larger), and the
//! stationary RMS responses under an ISO 8608 road from the Lyapunov equation. They are
//! evaluated at the corners of the grid (every combination of each swept parameter's
//! smallest and largest value).

use crate::plan::Plan;
use quarter_sweep_analysis::LinearQuarterCar;
use quarter_sweep_model::{static_load_n, CarParams, DamperKind, Param, Road, SpringKind};

/// A Gaussian response exceeds 3 x its RMS about 0.3 % of the time: often enough, over a
/// run of thousands of steps, to count as "will happen".
const PEAK_PER_RMS: f64 = 3.0;

/// At most this many swept parameters span the corners (2^n cars); the rest keep their
/// first value.
const MAX_CORNER_AXES: usize = 10;

/// The grid's corner cars.
fn corners(plan: &Plan) -> Vec<CarParams> {
    let mut cars = vec![crate::spec::first_car(&plan.spec.axes)];
    let swept = plan.spec.axes.iter().filter(|a| a.values.len() > 1);
    for axis in swept.take(MAX_CORNER_AXES) {
        let (lo, hi) = (axis.min(), axis.max());
        cars = cars
            .into_iter()
            .flat_map(|c| [c.with(axis.param, lo), c.with(axis.param, hi)])
            .collect();
    }
    cars
}

/// The `warning:` and `note:` lines (without a trailing newline).
pub(super) fn warnings(plan: &Plan) -> Vec<String> {
    let spec = &plan.spec;
    let cars = corners(plan);
    let models = &spec.models;
    let mut out = Vec::new();
    let min_load = cars.iter().map(static_load_n).fold(f64::INFINITY, f64::min);
    let min_static_deflection_m = cars
        .iter()
        .map(|c| static_load_n(c) / c[Param::TireStiffness])
        .fold(f64::INFINITY, f64::min);
    let air = models.iter().any(|m| m.spring == SpringKind::Air);
    let linear = models.iter().any(|m| m.spring == SpringKind::Linear);
    // The smallest stroke half-width of the air springs in the grid.
    let (extension_m, compression_m) = super::smallest_air_stroke_m(cars.iter());
    let air_stroke_m = extension_m.min(compression_m);
    let mut seen: Vec<(String, f64)> = Vec::new();
    for case in &spec.road_cases {
        let label = match (case.class, case.speed_mps) {
            (Some(c), Some(v)) => format!("iso8608 class {} at {v} m/s", c.letter()),
            (None, Some(v)) => format!("iso8608 at {v} m/s"),
            _ => case.kind.name().to_string(),
        };
        match &case.road {
            Road::Iso8608(iso) => {
                if seen.iter().any(|(l, _)| *l == label) {
                    continue; // replicates share the estimate
                }
                seen.push((label.clone(), 0.0));
                let (mut tire_n, mut travel_air_m) = (0.0f64, 0.0f64);
                for car in &cars {
                    let springs = [
                        (linear, LinearQuarterCar::linear(car), false),
                        (air, LinearQuarterCar::air_linearised(car), true),
                    ];
                    for (used, lin, is_air) in springs {
                        let Some(rms) = used.then(|| lin.random_road_rms(iso).ok()).flatten()
                        else {
                            continue;
                        };
                        tire_n = tire_n.max(rms.rms_tire_force_n);
                        if is_air {
                            travel_air_m = travel_air_m.max(rms.rms_travel_m);
                        }
                    }
                }
                if PEAK_PER_RMS * tire_n > min_load {
                    out.push(format!(
                        "warning: {label}: the linear estimate of RMS dynamic tire force is up \
                         to {tire_n:.0} N, and {PEAK_PER_RMS} x that exceeds the static load \
                         W = {min_load:.0} N: the wheel is likely to leave the road (see \
                         lift_offs and airborne_fraction; a bilateral tire would pull it down)"
                    ));
                }
                if air && PEAK_PER_RMS * travel_air_m > air_stroke_m {
                    out.push(format!(
                        "warning: {label}: the linear estimate of RMS suspension travel of the \
                         air spring is up to {travel_air_m:.4} m, and {PEAK_PER_RMS} x that \
                         exceeds its stroke ({air_stroke_m:.4} m either way): air-spring runs \
                         are likely to end stroke_exceeded (metrics null)"
                    ));
                }
            }
            Road::Bump { height_m, .. }
            | Road::Step {
                amplitude_m: height_m,
                ..
            } => {
                let (key, h) = (format!("{} height", case.kind.name()), height_m.abs());
                if h > min_static_deflection_m && !seen.iter().any(|(k, v)| *k == key && *v >= h) {
                    seen.retain(|(k, _)| *k != key);
                    seen.push((key.clone(), h));
                    out.push(format!(
                        "warning: a {} of {h} m exceeds the static tire deflection W / k_u = \
                         {min_static_deflection_m:.4} m: the wheel is likely to leave the road \
                         after it (see lift_offs and airborne_fraction)",
                        case.kind.name()
                    ));
                }
            }
            Road::Sine { .. } => {}
        }
    }
    let semi_active = models.iter().any(|m| m.damper != DamperKind::Passive);
    let c_min = &spec.axes[Param::CMin as usize].values;
    if semi_active && c_min.contains(&0.0) {
        out.push(
            "note: c_min_n_s_per_m = 0 (the seed's choice, kept) leaves the wheel hop \
             undamped whenever a semi-active valve is off: expect large tire-force peaks and \
             lift-offs on rough roads and after bumps; a c_min_n_s_per_m > 0 damps it"
                .to_string(),
        );
    }
    out
}
