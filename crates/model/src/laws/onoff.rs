//! Karnopp's on/off skyhook (Karnopp 1974): the valve is fully closed (`c_max`) whenever
//! the body moves the same way as the damper works against it, `v_s (v_s - v_u) > 0`, and
//! fully open (`c_min`) otherwise.

use super::{Clip, DamperLaw, Sensors, SpringLaw};
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, DamperKind};

/// The on/off skyhook damper.
#[derive(Clone, Copy, Debug)]
pub struct SkyhookOnOff;

impl DamperLaw for SkyhookOnOff {
    const KIND: DamperKind = DamperKind::SkyhookOnOff;
    type Lanes<W: Wide> = Clip<W::V>;

    #[inline(always)]
    fn lanes<W: Wide, S: SpringLaw>(w: W, cars: &[CarParams; LANES]) -> Clip<W::V> {
        Clip::gather(w, cars)
    }

    #[inline(always)]
    fn command<W: Wide>(w: W, l: &Clip<W::V>, s: &Sensors<W::V>) -> (W::V, W::M) {
        let on = w.gt(w.mul(s.v_s, w.sub(s.v_s, s.v_u)), w.splat(0.0));
        (w.select(on, l.c_max, l.c_min), on)
    }

    type Scalar = Clip<f64>;
    fn scalar<S: SpringLaw>(car: &CarParams) -> Clip<f64> {
        Clip::of(car)
    }
    #[inline(always)]
    fn command_scalar(l: &Clip<f64>, s: &Sensors<f64>) -> (f64, bool) {
        let on = s.v_s * (s.v_s - s.v_u) > 0.0;
        (if on { l.c_max } else { l.c_min }, on)
    }
    fn max_coefficient_n_s_per_m(car: &CarParams) -> f64 {
        Clip::of(car).c_max
    }
}
