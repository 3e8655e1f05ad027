//! The seed's semi-active skyhook (seed Section 3, eq. 12 with its sign corrected).
//!
//! `c_sky = 2 zeta_sky sqrt(k_s m_s)`. If `v_s (v_s - v_u) > 0` the valve is on and
//! `c = clamp(c_sky v_s / (v_s - v_u), c_min, c_max)`; otherwise `c = c_min`. The seed's
//! eq. 12 divides by `v_u - v_s`, which would make `c` negative whenever the valve is on.

use super::{gather, DamperLaw, Sensors, SpringLaw};
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, DamperKind, Param};

/// Skyhook reference coefficient `c_sky = 2 zeta_sky sqrt(k_s m_s)`, N s/m.
pub fn c_sky_n_s_per_m(car: &CarParams) -> f64 {
    2.0 * car[Param::ZetaSky] * (car[Param::SpringStiffness] * car[Param::SprungMass]).sqrt()
}

/// The skyhook damper.
#[derive(Clone, Copy, Debug)]
pub struct Skyhook;

/// A chunk's skyhook constants.
#[derive(Clone, Copy, Debug)]
pub struct SkyhookLanes<V> {
    c_sky: V,
    c_min: V,
    c_max: V,
}

/// One car's skyhook constants.
#[derive(Clone, Copy, Debug)]
pub struct SkyhookScalar {
    c_sky: f64,
    c_min: f64,
    c_max: f64,
}

impl DamperLaw for Skyhook {
    const KIND: DamperKind = DamperKind::Skyhook;
    type Lanes<W: Wide> = SkyhookLanes<W::V>;

    #[inline(always)]
    fn lanes<W: Wide, S: SpringLaw>(w: W, cars: &[CarParams; LANES]) -> SkyhookLanes<W::V> {
        SkyhookLanes {
            c_sky: gather(w, cars, c_sky_n_s_per_m),
            c_min: gather(w, cars, |c| c[Param::CMin]),
            c_max: gather(w, cars, |c| c[Param::CMax]),
        }
    }

    #[inline(always)]
    fn command<W: Wide>(w: W, l: &SkyhookLanes<W::V>, s: &Sensors<W::V>) -> (W::V, W::M) {
        let rel = w.sub(s.v_s, s.v_u);
        let on = w.gt(w.mul(s.v_s, rel), w.splat(0.0));
        // Computed in every lane; selected only where the valve is on (rel != 0 there).
        let commanded = w.min(w.max(w.div(w.mul(l.c_sky, s.v_s), rel), l.c_min), l.c_max);
        (w.select(on, commanded, l.c_min), on)
    }

    type Scalar = SkyhookScalar;
    fn scalar<S: SpringLaw>(car: &CarParams) -> SkyhookScalar {
        SkyhookScalar {
            c_sky: c_sky_n_s_per_m(car),
            c_min: car[Param::CMin],
            c_max: car[Param::CMax],
        }
    }
    #[inline(always)]
    fn command_scalar(l: &SkyhookScalar, s: &Sensors<f64>) -> (f64, bool) {
        let rel = s.v_s - s.v_u;
        if s.v_s * rel > 0.0 {
            ((l.c_sky * s.v_s / rel).clamp(l.c_min, l.c_max), true)
        } else {
            (l.c_min, false)
        }
    }
    fn max_coefficient_n_s_per_m(car: &CarParams) -> f64 {
        car[Param::CMax]
    }
}
