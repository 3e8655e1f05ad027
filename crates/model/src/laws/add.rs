//! Acceleration-driven damping (Savaresi et al. 2005): `c = c_max` when the body's
//! acceleration and the damper's relative velocity share a sign, `a_s v_rel > 0`, else
//! `c_min`. `a_s` is what an accelerometer on the body reads ([`Sensors::a_s`]).

use super::{Clip, DamperLaw, Sensors, SpringLaw};
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, DamperKind};

/// The ADD damper.
#[derive(Clone, Copy, Debug)]
pub struct Add;

impl DamperLaw for Add {
    const KIND: DamperKind = DamperKind::Add;
    const USES_ACCELERATION: bool = true;
    type Lanes<W: Wide> = Clip<W::V>;

    #[inline(always)]
    fn lanes<W: Wide, S: SpringLaw>(w: W, cars: &[CarParams; LANES]) -> Clip<W::V> {
        Clip::gather(w, cars)
    }

    #[inline(always)]
    fn command<W: Wide>(w: W, l: &Clip<W::V>, s: &Sensors<W::V>) -> (W::V, W::M) {
        let on = w.gt(w.mul(s.a_s, w.sub(s.v_s, s.v_u)), w.splat(0.0));
        (w.select(on, l.c_max, l.c_min), on)
    }

    type Scalar = Clip<f64>;
    fn scalar<S: SpringLaw>(car: &CarParams) -> Clip<f64> {
        Clip::of(car)
    }
    #[inline(always)]
    fn command_scalar(l: &Clip<f64>, s: &Sensors<f64>) -> (f64, bool) {
        let on = s.a_s * (s.v_s - s.v_u) > 0.0;
        (if on { l.c_max } else { l.c_min }, on)
    }
    fn max_coefficient_n_s_per_m(car: &CarParams) -> f64 {
        Clip::of(car).c_max
    }
}
