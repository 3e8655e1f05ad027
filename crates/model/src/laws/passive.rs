//! The passive damper: `F_d = c_s (v_s - v_u)`.

use super::{gather, DamperLaw, Sensors, SpringLaw};
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, DamperKind, Param};

/// The passive damper.
#[derive(Clone, Copy, Debug)]
pub struct Passive;

impl DamperLaw for Passive {
    const KIND: DamperKind = DamperKind::Passive;
    type Lanes<W: Wide> = W::V;

    #[inline(always)]
    fn lanes<W: Wide, S: SpringLaw>(w: W, cars: &[CarParams; LANES]) -> W::V {
        gather(w, cars, |c| c[Param::Damping])
    }
    #[inline(always)]
    fn command<W: Wide>(w: W, c: &W::V, _s: &Sensors<W::V>) -> (W::V, W::M) {
        (*c, w.mask([false; LANES]))
    }

    type Scalar = f64;
    fn scalar<S: SpringLaw>(car: &CarParams) -> f64 {
        car[Param::Damping]
    }
    #[inline(always)]
    fn command_scalar(c: &f64, _s: &Sensors<f64>) -> (f64, bool) {
        (*c, false)
    }
    fn max_coefficient_n_s_per_m(car: &CarParams) -> f64 {
        car[Param::Damping]
    }
}
