//! Hybrid skyhook-groundhook: with `s_sh = v_s` if `v_s v_rel > 0` (else 0), `s_gh = -v_u`
//! if `-v_u v_rel > 0` (else 0) and `alpha = hybrid_alpha`,
//! `c = clamp((alpha c_sky s_sh + (1 - alpha) c_gnd s_gh) / v_rel, c_min, c_max)`, and
//! `c_min` when neither half is on. `alpha = 1` is [`super::Skyhook`] and `alpha = 0` is
//! [`super::Groundhook`], bit for bit.

use super::{c_gnd_n_s_per_m, c_sky_n_s_per_m, gather, Clip, DamperLaw, Sensors, SpringLaw};
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, DamperKind, Param};

/// The hybrid damper.
#[derive(Clone, Copy, Debug)]
pub struct Hybrid;

/// A chunk's (or one car's) hybrid constants.
#[derive(Clone, Copy, Debug)]
pub struct HybridLanes<V, M> {
    /// `alpha c_sky`.
    sky: V,
    /// `(1 - alpha) c_gnd`.
    gnd: V,
    /// Whether each half takes part (`alpha > 0`, `alpha < 1`).
    sky_used: M,
    gnd_used: M,
    clip: Clip<V>,
}

fn halves(car: &CarParams) -> (f64, f64) {
    let alpha = car[Param::HybridAlpha];
    (
        alpha * c_sky_n_s_per_m(car),
        (1.0 - alpha) * c_gnd_n_s_per_m(car),
    )
}

impl DamperLaw for Hybrid {
    const KIND: DamperKind = DamperKind::Hybrid;
    type Lanes<W: Wide> = HybridLanes<W::V, W::M>;

    #[inline(always)]
    fn lanes<W: Wide, S: SpringLaw>(w: W, cars: &[CarParams; LANES]) -> HybridLanes<W::V, W::M> {
        HybridLanes {
            sky: gather(w, cars, |c| halves(c).0),
            gnd: gather(w, cars, |c| halves(c).1),
            sky_used: w.mask(std::array::from_fn(|i| cars[i][Param::HybridAlpha] > 0.0)),
            gnd_used: w.mask(std::array::from_fn(|i| cars[i][Param::HybridAlpha] < 1.0)),
            clip: Clip::gather(w, cars),
        }
    }

    #[inline(always)]
    fn command<W: Wide>(w: W, l: &HybridLanes<W::V, W::M>, s: &Sensors<W::V>) -> (W::V, W::M) {
        let rel = w.sub(s.v_s, s.v_u);
        let zero = w.splat(0.0);
        let minus_vu = w.neg(s.v_u);
        let sky_on = w.gt(w.mul(s.v_s, rel), zero);
        let gnd_on = w.gt(w.mul(minus_vu, rel), zero);
        let s_sh = w.select(sky_on, s.v_s, zero);
        let s_gh = w.select(gnd_on, minus_vu, zero);
        let num = w.add(w.mul(l.sky, s_sh), w.mul(l.gnd, s_gh));
        let on = w.or(w.and(l.sky_used, sky_on), w.and(l.gnd_used, gnd_on));
        // Selected only where a half is on (rel != 0 there).
        let commanded = l.clip.lanes(w, w.div(num, rel));
        (w.select(on, commanded, l.clip.c_min), on)
    }

    type Scalar = HybridLanes<f64, bool>;
    fn scalar<S: SpringLaw>(car: &CarParams) -> HybridLanes<f64, bool> {
        let (sky, gnd) = halves(car);
        HybridLanes {
            sky,
            gnd,
            sky_used: car[Param::HybridAlpha] > 0.0,
            gnd_used: car[Param::HybridAlpha] < 1.0,
            clip: Clip::of(car),
        }
    }
    #[inline(always)]
    fn command_scalar(l: &HybridLanes<f64, bool>, s: &Sensors<f64>) -> (f64, bool) {
        let rel = s.v_s - s.v_u;
        let sky_on = s.v_s * rel > 0.0;
        let gnd_on = -s.v_u * rel > 0.0;
        let s_sh = if sky_on { s.v_s } else { 0.0 };
        let s_gh = if gnd_on { -s.v_u } else { 0.0 };
        if (l.sky_used && sky_on) || (l.gnd_used && gnd_on) {
            (l.clip.scalar((l.sky * s_sh + l.gnd * s_gh) / rel), true)
        } else {
            (l.clip.c_min, false)
        }
    }
    fn max_coefficient_n_s_per_m(car: &CarParams) -> f64 {
        Clip::of(car).c_max
    }
}
