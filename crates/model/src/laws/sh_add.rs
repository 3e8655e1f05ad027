//! Mixed skyhook-ADD (Savaresi and Spelta 2007): with `w = 2 pi sh_add_crossover_hz`,
//! the law is the on/off skyhook where the motion is slow (`a_s^2 - w^2 v_s^2 <= 0`:
//! `c = c_max` if `v_s v_rel > 0`) and ADD where it is fast (`a_s^2 - w^2 v_s^2 > 0`:
//! `c = c_max` if `a_s v_rel > 0`); `c_min` otherwise. `a_s` is the accelerometer's
//! reading ([`Sensors::a_s`]).

use super::{gather, Clip, DamperLaw, Sensors, SpringLaw};
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, DamperKind, Param};

/// The SH-ADD damper.
#[derive(Clone, Copy, Debug)]
pub struct ShAdd;

/// A chunk's (or one car's) SH-ADD constants.
#[derive(Clone, Copy, Debug)]
pub struct ShAddLanes<V> {
    /// `w^2`, 1/s^2.
    w2: V,
    clip: Clip<V>,
}

fn w2(car: &CarParams) -> f64 {
    let w = 2.0 * std::f64::consts::PI * car[Param::ShAddCrossover];
    w * w
}

impl DamperLaw for ShAdd {
    const KIND: DamperKind = DamperKind::ShAdd;
    const USES_ACCELERATION: bool = true;
    type Lanes<W: Wide> = ShAddLanes<W::V>;

    #[inline(always)]
    fn lanes<W: Wide, S: SpringLaw>(w: W, cars: &[CarParams; LANES]) -> ShAddLanes<W::V> {
        ShAddLanes {
            w2: gather(w, cars, w2),
            clip: Clip::gather(w, cars),
        }
    }

    #[inline(always)]
    fn command<W: Wide>(w: W, l: &ShAddLanes<W::V>, s: &Sensors<W::V>) -> (W::V, W::M) {
        let rel = w.sub(s.v_s, s.v_u);
        let zero = w.splat(0.0);
        let fast = w.gt(
            w.sub(w.mul(s.a_s, s.a_s), w.mul(l.w2, w.mul(s.v_s, s.v_s))),
            zero,
        );
        let sky = w.gt(w.mul(s.v_s, rel), zero);
        let add = w.gt(w.mul(s.a_s, rel), zero);
        let on = w.or(w.and(fast, add), w.and(w.not(fast), sky));
        (w.select(on, l.clip.c_max, l.clip.c_min), on)
    }

    type Scalar = ShAddLanes<f64>;
    fn scalar<S: SpringLaw>(car: &CarParams) -> ShAddLanes<f64> {
        ShAddLanes {
            w2: w2(car),
            clip: Clip::of(car),
        }
    }
    #[inline(always)]
    fn command_scalar(l: &ShAddLanes<f64>, s: &Sensors<f64>) -> (f64, bool) {
        let rel = s.v_s - s.v_u;
        let on = if s.a_s * s.a_s - l.w2 * (s.v_s * s.v_s) > 0.0 {
            s.a_s * rel > 0.0
        } else {
            s.v_s * rel > 0.0
        };
        (if on { l.clip.c_max } else { l.clip.c_min }, on)
    }
    fn max_coefficient_n_s_per_m(car: &CarParams) -> f64 {
        Clip::of(car).c_max
    }
}
