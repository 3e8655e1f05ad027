//! The linear spring: `F_sp = k_s (x_s - x_u)`.

use super::{gather, SpringLaw};
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, Param, SpringKind};

/// The linear spring.
#[derive(Clone, Copy, Debug)]
pub struct Linear;

impl SpringLaw for Linear {
    const KIND: SpringKind = SpringKind::Linear;
    const PAIRED: bool = true;
    const TIRE_CAP_BY_BRANCH: bool = true;
    const STEP_COST: u32 = 1;
    type Lanes<W: Wide> = W::V;
    type State<W: Wide> = ();

    #[inline(always)]
    fn lanes<W: Wide>(w: W, cars: &[CarParams; LANES]) -> (W::V, [bool; LANES]) {
        (
            gather(w, cars, |c| c[Param::SpringStiffness]),
            [true; LANES],
        )
    }
    #[inline(always)]
    fn rest<W: Wide>(_w: W, _k: &W::V) {}
    #[inline(always)]
    fn force<W: Wide>(w: W, k: &W::V, travel_m: W::V, _state: &()) -> (W::V, ()) {
        (w.mul(*k, travel_m), ())
    }
    #[inline(always)]
    fn in_stroke<W: Wide>(w: W, _k: &W::V, _travel_m: W::V) -> W::M {
        w.mask([true; LANES])
    }

    type Scalar = f64;
    type ScalarState = ();
    fn scalar(car: &CarParams) -> Option<f64> {
        Some(car[Param::SpringStiffness])
    }
    fn rest_scalar(_k: &f64) {}
    #[inline(always)]
    fn force_scalar(k: &f64, travel_m: f64, _state: &()) -> (f64, ()) {
        (k * travel_m, ())
    }
    #[inline(always)]
    fn in_stroke_scalar(_k: &f64, _travel_m: f64) -> bool {
        true
    }
    fn rest_stiffness_n_per_m(car: &CarParams) -> f64 {
        car[Param::SpringStiffness]
    }
    fn max_stiffness_n_per_m(car: &CarParams) -> f64 {
        car[Param::SpringStiffness]
    }
}
