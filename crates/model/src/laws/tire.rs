//! The tire: a point-contact spring that only pushes (docs/design.md section 4).
//!
//! The dynamic tire force (the deviation of the tire's load from its static value
//! `W = (m_s + m_u) g`, positive when the tire unloads) is
//!
//! ```text
//! F_t = min(k_u (x_u - z), W)        unilateral (the default)
//! F_t = k_u (x_u - z)                bilateral (the seed's two-way spring)
//! ```
//!
//! and the contact force the road gives is `W - F_t`: zero while the wheel is airborne
//! (unilateral), negative where a bilateral tire pulls the wheel down, which no road can.
//! While the wheel touches the road the two laws give the same bits: `min(f, W) = f`.
//! In the lanes the cap is one `min` per stage, with `W = +inf` for a bilateral tire, so
//! one kernel serves both; for the linear spring on AVX-512 the `min` is taken only in a
//! stage where a lane reaches the cap (the same bits:
//! [`crate::SpringLaw::TIRE_CAP_BY_BRANCH`]).
//!
//! ```
//! use quarter_sweep_model::laws::{tire_force_scalar, Contact};
//! use quarter_sweep_model::{CarParams, Param};
//!
//! let car = CarParams::default();
//! let cap = Contact::of(&car).cap_n(&car);
//! // A wheel 10 cm above its rest height on a flat road: the tire would have to pull.
//! assert_eq!(tire_force_scalar(car[Param::TireStiffness], 0.10, 0.0, cap), cap);
//! ```

use super::gather;
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, Param, GRAVITY_M_S2};

/// The contact law of a car's tire (the `tire.contact` key).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Contact {
    /// The tire only pushes: the wheel can leave the road.
    Unilateral,
    /// The seed's two-way spring: the road can pull the wheel down.
    Bilateral,
}

impl Contact {
    /// The words of the spec key, in value order (the registry stores the index).
    pub const WORDS: [&'static str; 2] = ["unilateral", "bilateral"];

    /// The contact law of a car.
    pub fn of(car: &CarParams) -> Self {
        if car[Param::Contact] == 1.0 {
            Self::Bilateral
        } else {
            Self::Unilateral
        }
    }

    /// Its name in specs and output.
    pub fn name(self) -> &'static str {
        Self::WORDS[self as usize]
    }

    /// The cap on the dynamic tire force, N: `W` for a unilateral tire, `+inf` for a
    /// bilateral one.
    pub fn cap_n(self, car: &CarParams) -> f64 {
        match self {
            Self::Unilateral => static_load_n(car),
            Self::Bilateral => f64::INFINITY,
        }
    }
}

/// The static tire load `W = (m_s + m_u) g`, N.
#[inline]
pub fn static_load_n(car: &CarParams) -> f64 {
    (car[Param::SprungMass] + car[Param::UnsprungMass]) * GRAVITY_M_S2
}

/// The scalar dynamic tire force, N: `min(k_u (x_u - z), cap)`, with the lane form's
/// operand order (the cap where the linear force is NaN: the wheel's NaN state itself
/// ends the run as `diverged`).
#[inline(always)]
pub fn tire_force_scalar(ku: f64, x_u_m: f64, z_m: f64, cap_n: f64) -> f64 {
    let f = ku * (x_u_m - z_m);
    if f < cap_n {
        f
    } else {
        cap_n
    }
}

/// A chunk's tire constants.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TireLanes<V> {
    /// `k_u`, N/m.
    pub ku: V,
    /// The cap on the dynamic force, N ([`Contact::cap_n`]).
    pub cap: V,
    /// `W`, N.
    pub static_load: V,
}

impl<V: Copy> TireLanes<V> {
    /// Gathers eight cars' tire constants.
    #[inline(always)]
    pub fn gather<W: Wide<V = V>>(w: W, cars: &[CarParams; LANES]) -> Self {
        Self {
            ku: gather(w, cars, |c| c[Param::TireStiffness]),
            cap: gather(w, cars, |c| Contact::of(c).cap_n(c)),
            static_load: gather(w, cars, static_load_n),
        }
    }

    /// The dynamic tire force of eight wheels at heights `x_u` on a road at `z`. The
    /// cap is `min`'s second operand, which x86 can read from memory (the cap stays
    /// spilled on AVX2; the first operand must be in a register), and which `min` gives
    /// where the force is NaN ([`tire_force_scalar`]).
    #[inline(always)]
    pub fn force<W: Wide<V = V>>(&self, w: W, x_u: V, z: f64) -> V {
        w.min(w.mul(self.ku, w.sub(x_u, w.splat(z))), self.cap)
    }

    /// [`TireLanes::force`] with the `min` taken only when a lane reaches the cap (or is
    /// NaN): the same bits, and the test's branch is off the stage's chain where the `min`
    /// was on it. Which of the two pays depends on the spring
    /// ([`crate::SpringLaw::TIRE_CAP_BY_BRANCH`]).
    #[inline(always)]
    pub fn force_by_branch<W: Wide<V = V>>(&self, w: W, x_u: V, z: f64) -> V {
        let f = w.mul(self.ku, w.sub(x_u, w.splat(z)));
        if w.any(w.not(w.lt(f, self.cap))) {
            w.min(f, self.cap)
        } else {
            f
        }
    }
}
