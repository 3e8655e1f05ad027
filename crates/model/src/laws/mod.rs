//! Suspension laws: a model is a spring law x a damper law x a tire contact law.
//!
//! Each law lives in one file with its two forms side by side: the lane form, on eight
//! cars at once in vector registers ([`Wide`]), which the chunk kernel runs, and the
//! scalar form, plain `f64` with `powf` and `clamp`, which the scalar reference path runs
//! and the lane form is tested against. A law gathers its per-car constants once per
//! chunk from the cars' [`CarParams`] ([`SpringLaw::lanes`]); a spring may carry RK4
//! states of its own ([`SpringLaw::State`]: `()` for `linear` and `air`, the bag's air
//! mass for `air2`), which the one RK4 of [`crate::rk4`] steps with the car's four.
//!
//! The tire's contact law ([`Contact`]) is a per-car parameter, not a type: it is one
//! `min` against a cap that is `+inf` for the bilateral tire.
//!
//! To add a law: a file here implementing [`SpringLaw`] or [`DamperLaw`], a variant in
//! [`crate::SpringKind`] or [`crate::DamperKind`], a line in [`crate::with_laws!`], and
//! its parameters in [`crate::registry`].

mod add;
mod air;
mod air2;
mod air2_linear;
mod air2_series;
mod groundhook;
mod hybrid;
mod linear;
mod lqr;
mod onoff;
mod passive;
mod sh_add;
mod skyhook;
mod tire;

pub use add::Add;
pub use air::{
    effective_area_m2, effective_area_slope_m, Air, AirSpring, AirSpringParams, AE_AT_REST_M2,
    STROKE_MEMO_SPRINGS,
};
pub use air2::{
    chamber_coeffs, chamber_series, choked_ratio, flow_function, flow_ratio_function, flow_series,
    flow_series_coeffs, linear_coeffs, linear_series, orifice_mass_flow_kg_s, power_coeffs, Air2,
    Air2Linear, Air2Spring, BagMass, ExponentSeries, GammaRanges, CHAMBER_TERMS, GAMMA,
    GAS_CONSTANT_J_PER_KG_K, LINEAR_RATIO, LINEAR_TERMS, LINEAR_X_MAX, LINEAR_X_MIN, ORIFICE_TERMS,
};
pub use groundhook::{c_gnd_n_s_per_m, Groundhook};
pub use hybrid::Hybrid;
pub use linear::Linear;
pub use lqr::{Lqr, LqrDesign};
pub use onoff::SkyhookOnOff;
pub use passive::Passive;
pub use sh_add::ShAdd;
pub use skyhook::{c_sky_n_s_per_m, Skyhook};
pub(crate) use tire::TireLanes;
pub use tire::{static_load_n, tire_force_scalar, Contact};

use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, DamperKind, SpringKind};

/// A spring's own RK4 states on a chunk (`()` when it has none).
pub trait Extra<W: Wide>: Copy {
    /// `self + h d`, lane-wise, rounded once.
    fn stage(self, w: W, h: W::V, d: Self) -> Self;
    /// `self + d`.
    fn add(self, w: W, d: Self) -> Self;
    /// `mask` and the lanes where every state is finite.
    fn and_finite(self, w: W, mask: W::M) -> W::M;
}

impl<W: Wide> Extra<W> for () {
    #[inline(always)]
    fn stage(self, _w: W, _h: W::V, _d: ()) {}
    #[inline(always)]
    fn add(self, _w: W, _d: ()) {}
    #[inline(always)]
    fn and_finite(self, _w: W, mask: W::M) -> W::M {
        mask
    }
}

/// A spring's own states on the scalar path (`()` when it has none): the same
/// operations as [`Extra`], one car.
pub trait ExtraScalar: Copy {
    /// `self + h d`, rounded once.
    fn stage(self, h: f64, d: Self) -> Self;
    /// `self + d`.
    fn add(self, d: Self) -> Self;
    /// Whether every state is finite.
    fn is_finite(self) -> bool;
}

impl ExtraScalar for () {
    #[inline(always)]
    fn stage(self, _h: f64, _d: ()) {}
    #[inline(always)]
    fn add(self, _d: ()) {}
    #[inline(always)]
    fn is_finite(self) -> bool {
        true
    }
}

/// A spring law (see the module doc).
pub trait SpringLaw: 'static {
    /// Its name in specs and output.
    const KIND: SpringKind;
    /// Whether two chunks step side by side on the SIMD back ends (measured per law: the
    /// linear spring's short dependency chains overlap; the air spring keeps too many
    /// values live for it, on AVX-512, and on AVX2 a pair of `air_skyhook` chunks took
    /// 1.15x a lone chunk's time).
    const PAIRED: bool;
    /// Whether, on a back end whose value is one register ([`Wide::ONE_REGISTER`]:
    /// AVX-512), the tire's cap is taken by a branch on "a lane reached it" instead of one
    /// `min` per stage (the same bits either way). Measured per law, 2026-12-24 on an
    /// AVX-512 Zen 5 host, `scripts/bench_ab.py`: the `min` cost the linear spring 3.5-4 %
    /// of its wall time and the branch 0-2 %; on `air` and `air2` the branch was 1.5-7 %
    /// slower than the `min`; on the AVX2 kernel it was no better for the linear spring
    /// (0.98-0.99 the time with `passive`, 1.01-1.04 with `skyhook`).
    const TIRE_CAP_BY_BRANCH: bool;
    /// Relative cost of one car-step against the linear spring's 1 (measured kernel
    /// throughput, README Performance): what shards balance.
    const STEP_COST: u32;
    /// Per-chunk constants, in registers for the whole time loop.
    type Lanes<W: Wide>: Copy;
    /// The spring's own RK4 states.
    type State<W: Wide>: Extra<W>;
    /// Gathers the constants of eight cars, and which of them can run at all (a lane
    /// without a valid stroke starts dead with `stroke_exceeded`).
    fn lanes<W: Wide>(w: W, cars: &[CarParams; LANES]) -> (Self::Lanes<W>, [bool; LANES]);
    /// The states at rest.
    fn rest<W: Wide>(w: W, lanes: &Self::Lanes<W>) -> Self::State<W>;
    /// The tension-positive force at `travel_m = x_s - x_u`, and the states' derivatives.
    fn force<W: Wide>(
        w: W,
        lanes: &Self::Lanes<W>,
        travel_m: W::V,
        state: &Self::State<W>,
    ) -> (W::V, Self::State<W>);
    /// Lanes inside the law's valid stroke.
    fn in_stroke<W: Wide>(w: W, lanes: &Self::Lanes<W>, travel_m: W::V) -> W::M;
    /// Lanes whose own states are inside their physical range, or `None` for a law
    /// without states to check. A lane outside ends with `flow_unstable`.
    #[inline(always)]
    fn state_ok<W: Wide>(_w: W, _lanes: &Self::Lanes<W>, _state: &Self::State<W>) -> Option<W::M> {
        None
    }

    /// The scalar form's constants; `None` when the car has no valid stroke.
    type Scalar: Copy;
    /// The spring's own states on the scalar path.
    type ScalarState: ExtraScalar;
    /// The scalar constants of one car.
    fn scalar(car: &CarParams) -> Option<Self::Scalar>;
    /// The scalar constants for a force in the lane form's order of operations, bit for
    /// bit the lane force (where the two orders already agree, [`SpringLaw::scalar`]).
    fn scalar_kernel_order(car: &CarParams) -> Option<Self::Scalar> {
        Self::scalar(car)
    }
    /// The scalar states at rest.
    fn rest_scalar(s: &Self::Scalar) -> Self::ScalarState;
    /// The scalar force and the states' derivatives.
    fn force_scalar(
        s: &Self::Scalar,
        travel_m: f64,
        state: &Self::ScalarState,
    ) -> (f64, Self::ScalarState);
    /// Whether the scalar travel is inside the valid stroke.
    fn in_stroke_scalar(s: &Self::Scalar, travel_m: f64) -> bool;
    /// Whether the scalar states are inside their physical range ([`SpringLaw::state_ok`]).
    fn state_ok_scalar(_s: &Self::Scalar, _state: &Self::ScalarState) -> bool {
        true
    }
    /// The stiffness at rest, N/m (for linear analysis and `sweep check`).
    fn rest_stiffness_n_per_m(car: &CarParams) -> f64;
    /// The largest stiffness over the valid stroke, N/m (for the RK4 stability check).
    fn max_stiffness_n_per_m(car: &CarParams) -> f64;
}

/// What a damper's controller measures.
#[derive(Clone, Copy, Debug)]
pub struct Sensors<V> {
    /// Sprung-mass velocity, m/s.
    pub v_s: V,
    /// Unsprung-mass velocity, m/s.
    pub v_u: V,
    /// Suspension travel `x_s - x_u`, m.
    pub travel_m: V,
    /// Tire deflection `x_u - z` against the road under the wheel at that instant, m.
    pub tire_deflection_m: V,
    /// Sprung-mass acceleration as an accelerometer on the body reads it, m/s^2: the
    /// spring force at the current state with the damper coefficient in force since the
    /// last controller update (`c_min` before the first). Only laws that declare
    /// [`DamperLaw::USES_ACCELERATION`] get it; the others see 0.
    pub a_s: V,
}

/// A damper law: the coefficient it commands and whether its valve is on.
pub trait DamperLaw: 'static {
    /// Its name in specs and output.
    const KIND: DamperKind;
    /// Whether it reads [`Sensors::a_s`] (the kernel measures it only then).
    const USES_ACCELERATION: bool = false;
    /// Per-chunk constants.
    type Lanes<W: Wide>: Copy;
    /// Gathers the constants of eight cars on spring `S` (a law designed on a model of
    /// the car, [`Lqr`], needs the spring's stiffness at rest).
    fn lanes<W: Wide, S: SpringLaw>(w: W, cars: &[CarParams; LANES]) -> Self::Lanes<W>;
    /// The coefficient (N s/m) and the valve state.
    fn command<W: Wide>(w: W, lanes: &Self::Lanes<W>, s: &Sensors<W::V>) -> (W::V, W::M);
    /// The scalar form's constants.
    type Scalar: Copy;
    /// The scalar constants of one car on spring `S`.
    fn scalar<S: SpringLaw>(car: &CarParams) -> Self::Scalar;
    /// The scalar coefficient and valve state.
    fn command_scalar(s: &Self::Scalar, sensors: &Sensors<f64>) -> (f64, bool);
    /// The largest coefficient it can command, N s/m (for the RK4 stability check).
    fn max_coefficient_n_s_per_m(car: &CarParams) -> f64;
}

/// The valve lag's factors `(exp(-dt / (2 tau)), exp(-dt / tau))` for a step `dt_s`,
/// `tau = damper_time_constant_s`; `(0, 0)` without a lag. Over a step the coefficient
/// follows the held command `u` exactly, `c(t) = u + (c_k - u) exp(-t / tau)`: the RK4
/// stages take its midpoint value, the next step starts from its end value.
pub fn lag_factors(car: &CarParams, dt_s: f64) -> (f64, f64) {
    let tau = car[crate::Param::DamperTimeConstant];
    if tau > 0.0 {
        ((-0.5 * dt_s / tau).exp(), (-dt_s / tau).exp())
    } else {
        (0.0, 0.0)
    }
}

/// A semi-active law's clip `[c_min, c_max]` (one car's, or a chunk's as lanes).
#[derive(Clone, Copy, Debug)]
pub struct Clip<V> {
    /// The coefficient with the valve off, and the lower clip, N s/m.
    pub c_min: V,
    /// The upper clip, N s/m.
    pub c_max: V,
}

impl Clip<f64> {
    /// One car's clip.
    pub fn of(car: &CarParams) -> Self {
        Self {
            c_min: car[crate::Param::CMin],
            c_max: car[crate::Param::CMax],
        }
    }

    /// `c` clipped.
    #[inline(always)]
    pub fn scalar(&self, c: f64) -> f64 {
        c.clamp(self.c_min, self.c_max)
    }
}

impl<V: Copy> Clip<V> {
    /// The clips of eight cars.
    #[inline(always)]
    pub fn gather<W: Wide<V = V>>(w: W, cars: &[CarParams; LANES]) -> Self {
        Self {
            c_min: gather(w, cars, |c| c[crate::Param::CMin]),
            c_max: gather(w, cars, |c| c[crate::Param::CMax]),
        }
    }

    /// `c` clipped, lane-wise (the same IEEE operations as [`Clip::scalar`]).
    #[inline(always)]
    pub fn lanes<W: Wide<V = V>>(&self, w: W, c: V) -> V {
        w.min(w.max(c, self.c_min), self.c_max)
    }
}

/// `f(car)` of eight cars, as one value per lane.
#[inline(always)]
pub(crate) fn gather<W: Wide>(
    w: W,
    cars: &[CarParams; LANES],
    f: impl Fn(&CarParams) -> f64,
) -> W::V {
    w.load(&std::array::from_fn(|i| f(&cars[i])))
}
