//! The `air2` orifice's own mode against explicit RK4 (docs/design.md, "air2").
//!
//! Linearised about rest with the travel held, the bag's mass deviation relaxes as
//! `d(dm)/dt = -G p_m dm` ([`quarter_sweep_model::laws::Air2Linear::orifice_rate_1_s`]):
//! a real eigenvalue that grows with the orifice's area, `d^2`. A wide orifice is a stiff
//! mode; explicit RK4 takes `rate dt` up to 2.785 on the negative real axis, and the
//! spec check keeps the margin of [`RK4_STABILITY_LIMIT`].

use super::validate::{corners, sig4, Checker};
use super::{Axis, Simulation, RK4_STABILITY_LIMIT};
use crate::error::SpecError;
use quarter_sweep_model::laws::Air2Spring;
use quarter_sweep_model::{CarParams, ModelKind, Param, SpringKind};
use serde_saphyr::Location;

/// The fastest orifice mode (1/s) over the corners of the `air2` axes, and its car.
pub(crate) fn fastest_orifice(axes: &[Axis]) -> (f64, CarParams) {
    let base = super::first_car(axes);
    let params: Vec<Param> = Param::ALL
        .into_iter()
        .filter(|p| p.def().applies.springs.contains(&SpringKind::Air2))
        .collect();
    corners(axes, &params, base)
        .into_iter()
        .map(|car| (Air2Spring::of(&car).linearised().orifice_rate_1_s(), car))
        .fold((0.0, base), |best, x| if x.0 > best.0 { x } else { best })
}

/// Refuses a `dt_s` that the orifice mode of some `air2` car makes unstable, naming the
/// orifice diameter, the largest `dt_s` and the widest orifice this `dt_s` takes.
pub(super) fn stability(
    c: &Checker,
    axes: &[Axis],
    models: &[ModelKind],
    sim: &Simulation,
    dt_loc: Option<Location>,
) -> Result<(), SpecError> {
    if !models.iter().any(|m| m.spring == SpringKind::Air2) {
        return Ok(());
    }
    let (rate, car) = fastest_orifice(axes);
    if rate * sim.dt_s <= RK4_STABILITY_LIMIT {
        return Ok(());
    }
    let d = car[Param::OrificeDiameter];
    // The rate is proportional to the orifice's area.
    let d_max = d * (RK4_STABILITY_LIMIT / (rate * sim.dt_s)).sqrt();
    let axis = &axes[Param::OrificeDiameter as usize];
    let key = format!("{}.{}", axis.section_written, Param::OrificeDiameter.key());
    let at = axis.loc.or(dt_loc).unwrap_or(Location::UNKNOWN);
    Err(c.invalid(
        &at,
        &key,
        d,
        format!(
            "air2: the orifice's flow mode (bag and reservoir pressures equalising, linearised \
             at rest) has rate {} 1/s, more than explicit RK4 takes at dt_s = {}: use dt_s <= {} s, \
             or {} <= {} m at this dt_s",
            sig4(rate),
            sim.dt_s,
            sig4(RK4_STABILITY_LIMIT / rate),
            Param::OrificeDiameter.key(),
            sig4(d_max)
        ),
    ))
}
