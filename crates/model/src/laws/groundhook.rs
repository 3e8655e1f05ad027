//! Groundhook: the wheel's counterpart of skyhook, a damper `c_gnd` between the wheel
//! and the ground. With `c_gnd = 2 zeta_gnd sqrt(k_u m_u)` and `v_rel = v_s - v_u`: if
//! `-v_u v_rel > 0` the valve is on and `c = clamp(-c_gnd v_u / v_rel, c_min, c_max)`;
//! otherwise `c = c_min`. It trades body comfort for tire-load control.

use super::{gather, Clip, DamperLaw, Sensors, SpringLaw};
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, DamperKind, Param};

/// Groundhook reference coefficient `c_gnd = 2 zeta_gnd sqrt(k_u m_u)`, N s/m.
pub fn c_gnd_n_s_per_m(car: &CarParams) -> f64 {
    2.0 * car[Param::ZetaGnd] * (car[Param::TireStiffness] * car[Param::UnsprungMass]).sqrt()
}

/// The groundhook damper.
#[derive(Clone, Copy, Debug)]
pub struct Groundhook;

/// A chunk's (or one car's) groundhook constants.
#[derive(Clone, Copy, Debug)]
pub struct GroundhookLanes<V> {
    c_gnd: V,
    clip: Clip<V>,
}

impl DamperLaw for Groundhook {
    const KIND: DamperKind = DamperKind::Groundhook;
    type Lanes<W: Wide> = GroundhookLanes<W::V>;

    #[inline(always)]
    fn lanes<W: Wide, S: SpringLaw>(w: W, cars: &[CarParams; LANES]) -> GroundhookLanes<W::V> {
        GroundhookLanes {
            c_gnd: gather(w, cars, c_gnd_n_s_per_m),
            clip: Clip::gather(w, cars),
        }
    }

    #[inline(always)]
    fn command<W: Wide>(w: W, l: &GroundhookLanes<W::V>, s: &Sensors<W::V>) -> (W::V, W::M) {
        let rel = w.sub(s.v_s, s.v_u);
        let minus_vu = w.neg(s.v_u);
        let on = w.gt(w.mul(minus_vu, rel), w.splat(0.0));
        // Computed in every lane; selected only where the valve is on (rel != 0 there).
        let commanded = l.clip.lanes(w, w.div(w.mul(l.c_gnd, minus_vu), rel));
        (w.select(on, commanded, l.clip.c_min), on)
    }

    type Scalar = GroundhookLanes<f64>;
    fn scalar<S: SpringLaw>(car: &CarParams) -> GroundhookLanes<f64> {
        GroundhookLanes {
            c_gnd: c_gnd_n_s_per_m(car),
            clip: Clip::of(car),
        }
    }
    #[inline(always)]
    fn command_scalar(l: &GroundhookLanes<f64>, s: &Sensors<f64>) -> (f64, bool) {
        let rel = s.v_s - s.v_u;
        if -s.v_u * rel > 0.0 {
            (l.clip.scalar(l.c_gnd * -s.v_u / rel), true)
        } else {
            (l.clip.c_min, false)
        }
    }
    fn max_coefficient_n_s_per_m(car: &CarParams) -> f64 {
        Clip::of(car).c_max
    }
}
