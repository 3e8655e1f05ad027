//! The nonlinear air spring (seed eqs. 4-9, with eq. 7 and eq. 9 corrected).
//!
//! Deformation `dh = x_u - x_s` (m, compression positive).
//!
//! - Effective area, seed eq. 5 (m^2):
//!   `A_e(dh) = -531 dh^5 - 4.68 dh^4 + 10.6 dh^3 - 0.601 dh^2 + 0.00261 dh + 0.0451`.
//! - Volume (m^3). **Deviation from seed eq. 7**: `V = (h0 - dh) A_e` cannot hold with
//!   `V0 = 0.095 m^3`, since `A_e(0) h0 = 0.0114 m^3`. `V0` is the total of bag plus
//!   reservoir (seed Figure 1b); the reservoir part stays constant and only the bag changes:
//!   `V(dh) = V0 - A_e(0) h0 + A_e(dh) (h0 - dh)`, so `V(0) = V0`.
//! - Polytropic gas (seed eq. 6): `P = P0 (V0 / V)^n` (Pa, absolute).
//! - Force (seed eq. 4): `F_air = (P - Pa) A_e` (N, pushing the masses apart).
//! - `F_air(0)` carries the static load, so the spring force in the equations of motion is
//!   the deviation, tension-positive like the linear spring's `k_s (x_s - x_u)`:
//!   `F_sp = -(F_air(dh) - F_air(0))`.
//! - Stiffness. **Deviation from seed eq. 9**, which is garbled (it mixes `k` for the
//!   exponent and has the wrong powers). Differentiating the force above:
//!   `dV/d(dh) = A_e'(dh) (h0 - dh) - A_e(dh)`,
//!   `dP/d(dh) = -n P / V dV/d(dh)`,
//!   `k_air = dF_air/d(dh) = dP/d(dh) A_e + (P - Pa) A_e'`   (N/m).
//!
//! The eq. 5 fit is only meaningful where `k_air > 0`; [`AirSpring::stroke_m`] finds that
//! interval around `dh = 0` (about -0.12 m to +0.09 m at the seed values).

use super::{gather, SpringLaw};
use crate::fastmath::{estrin_lanes, in_series_domain, outside_series_domain, BinomialSeries};
use crate::lanes::LANES;
use crate::simd::Wide;
use crate::{CarParams, Param, SpringKind};

/// Air-spring parameters of one car (seed Section 7 defaults, from the registry).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirSpringParams {
    /// Absolute static pressure P0, Pa.
    pub p0_pa: f64,
    /// Atmospheric pressure Pa, Pa.
    pub pa_pa: f64,
    /// Total volume of bag plus reservoir at dh = 0, m^3.
    pub v0_m3: f64,
    /// Polytropic exponent n.
    pub polytropic_n: f64,
    /// Bag height at dh = 0, m.
    pub h0_m: f64,
}

impl AirSpringParams {
    /// The air-spring parameters of a car.
    pub fn of(car: &CarParams) -> Self {
        Self {
            p0_pa: car[Param::P0],
            pa_pa: car[Param::Pa],
            v0_m3: car[Param::V0],
            polytropic_n: car[Param::PolytropicN],
            h0_m: car[Param::H0],
        }
    }
}

impl Default for AirSpringParams {
    fn default() -> Self {
        Self::of(&CarParams::default())
    }
}

/// Coefficients of seed eq. 5, highest power first.
const AE_COEFFS: [f64; 6] = [-531.0, -4.68, 10.6, -0.601, 0.00261, 0.0451];

/// `A_e(0)`, m^2: the bag's area at rest (seed eq. 5's constant term).
pub const AE_AT_REST_M2: f64 = AE_COEFFS[5];

/// Effective area `A_e(dh)`, m^2 (seed eq. 5).
#[inline(always)]
pub fn effective_area_m2(dh_m: f64) -> f64 {
    // Estrin's scheme: (c5 + c4 x) + x^2 (c3 + c2 x) + x^4 (c1 + c0 x). A shorter
    // dependency chain than Horner's for the kernel's inner loop.
    let c = AE_COEFFS;
    let x2 = dh_m * dh_m;
    let lo = c[4].mul_add(dh_m, c[5]);
    let mid = c[2].mul_add(dh_m, c[3]);
    let hi = c[0].mul_add(dh_m, c[1]);
    (x2 * x2).mul_add(hi, x2.mul_add(mid, lo))
}

/// Derivative `dA_e/d(dh)`, m.
#[inline(always)]
pub fn effective_area_slope_m(dh_m: f64) -> f64 {
    let c = AE_COEFFS;
    (((5.0 * c[0] * dh_m + 4.0 * c[1]) * dh_m + 3.0 * c[2]) * dh_m + 2.0 * c[3]) * dh_m + c[4]
}

/// An air spring with its constants precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirSpring {
    params: AirSpringParams,
    reservoir_m3: f64,
    static_force_n: f64,
}

impl AirSpring {
    /// Precomputes the reservoir volume and the static force.
    pub fn new(params: AirSpringParams) -> Self {
        let reservoir_m3 = params.v0_m3 - effective_area_m2(0.0) * params.h0_m;
        let static_force_n = (params.p0_pa - params.pa_pa) * effective_area_m2(0.0);
        Self {
            params,
            reservoir_m3,
            static_force_n,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &AirSpringParams {
        &self.params
    }

    /// Constant reservoir volume `V0 - A_e(0) h0`, m^3.
    pub fn reservoir_volume_m3(&self) -> f64 {
        self.reservoir_m3
    }

    /// Gas volume `V(dh)`, m^3.
    #[inline(always)]
    pub fn volume_m3(&self, dh_m: f64) -> f64 {
        self.reservoir_m3 + effective_area_m2(dh_m) * (self.params.h0_m - dh_m)
    }

    /// Absolute pressure `P(dh) = P0 (V0/V)^n`, Pa.
    #[inline(always)]
    pub fn pressure_pa(&self, dh_m: f64) -> f64 {
        self.params.p0_pa
            * (self.params.v0_m3 / self.volume_m3(dh_m)).powf(self.params.polytropic_n)
    }

    /// Total force `F_air(dh) = (P - Pa) A_e`, N.
    #[inline(always)]
    pub fn force_n(&self, dh_m: f64) -> f64 {
        (self.pressure_pa(dh_m) - self.params.pa_pa) * effective_area_m2(dh_m)
    }

    /// Static force `F_air(0) = (P0 - Pa) A_e(0)`, N: the load the spring carries at rest.
    pub fn static_force_n(&self) -> f64 {
        self.static_force_n
    }

    /// Deviation spring force for the equations of motion, tension-positive:
    /// `F_sp = -(F_air(dh) - F_air(0))` with `dh = x_u - x_s = -travel`.
    #[inline(always)]
    pub fn spring_force_n(&self, travel_m: f64) -> f64 {
        self.static_force_n - self.force_n(-travel_m)
    }

    /// Analytic stiffness `k_air(dh) = dF_air/d(dh)`, N/m (see the module doc).
    pub fn stiffness_n_per_m(&self, dh_m: f64) -> f64 {
        let p = &self.params;
        let ae = effective_area_m2(dh_m);
        let dae = effective_area_slope_m(dh_m);
        let v = self.volume_m3(dh_m);
        let pressure = self.pressure_pa(dh_m);
        let dv = dae * (p.h0_m - dh_m) - ae;
        let dp = -p.polytropic_n * pressure / v * dv;
        dp * ae + (pressure - p.pa_pa) * dae
    }

    /// The valid stroke `(dh_min, dh_max)`, m: the interval around `dh = 0` where
    /// `k_air > 0` and `V > 0`. `None` when `k_air(0) <= 0` (no valid stroke at all).
    ///
    /// Found by marching outward from 0 in 1 mm steps (at most to `±h0`) and then bisecting
    /// the sign change to 1e-12 m.
    ///
    /// Remembered per thread (up to [`STROKE_MEMO_SPRINGS`] springs, by the bits of their
    /// parameters): the search costs a few hundred `powf` calls, about 10 us, and a
    /// sweep's chunks share few springs (a pressure x damping grid has one per pressure).
    /// The same bits either way.
    pub fn stroke_m(&self) -> Option<(f64, f64)> {
        type Key = [u64; 5];
        thread_local! {
            static MEMO: std::cell::RefCell<std::collections::HashMap<Key, Option<(f64, f64)>>> =
                std::cell::RefCell::new(std::collections::HashMap::new());
        }
        let p = &self.params;
        let key = [p.p0_pa, p.pa_pa, p.v0_m3, p.polytropic_n, p.h0_m].map(f64::to_bits);
        if let Some(stroke) = MEMO.with_borrow(|m| m.get(&key).copied()) {
            return stroke;
        }
        let stroke = self.search_stroke_m();
        MEMO.with_borrow_mut(|m| {
            if m.len() >= STROKE_MEMO_SPRINGS {
                m.clear();
            }
            m.insert(key, stroke);
        });
        stroke
    }

    /// [`AirSpring::stroke_m`] searched: 1 mm steps out from rest to the first invalid
    /// deformation, then bisection to 1e-12 m.
    fn search_stroke_m(&self) -> Option<(f64, f64)> {
        let valid = |dh: f64| self.volume_m3(dh) > 0.0 && self.stiffness_n_per_m(dh) > 0.0;
        if !valid(0.0) {
            return None;
        }
        let edge = |dir: f64| {
            let limit = self.params.h0_m;
            let step = 1e-3;
            let mut inside = 0.0;
            let mut i = 1u32;
            loop {
                let dh = dir * (f64::from(i) * step).min(limit);
                if !valid(dh) {
                    let (mut a, mut b) = (inside, dh);
                    while (b - a).abs() > 1e-12 {
                        let mid = 0.5 * (a + b);
                        if valid(mid) {
                            a = mid;
                        } else {
                            b = mid;
                        }
                    }
                    return a;
                }
                inside = dh;
                if dh.abs() >= limit {
                    return dh;
                }
                i += 1;
            }
        };
        Some((edge(-1.0), edge(1.0)))
    }
}

/// Springs whose stroke each thread remembers ([`AirSpring::stroke_m`]).
pub const STROKE_MEMO_SPRINGS: usize = 4096;

/// The air spring as a law of the chunk kernel.
#[derive(Clone, Copy, Debug)]
pub struct Air;

/// Constants of an air-spring chunk. `(V0/V)^n = (1 + x)^(-n)` with `x = V/V0 - 1`, by the
/// per-lane binomial series of [`BinomialSeries`].
#[derive(Clone, Copy, Debug)]
pub struct AirLanes<W: Wide> {
    p0: W::V,
    pa: W::V,
    inv_v0: W::V,
    series: [W::V; 16],
    h0: W::V,
    reservoir: W::V,
    static_force: W::V,
    min_travel: W::V,
    max_travel: W::V,
    /// For the `powf` fallback.
    v0: [f64; LANES],
    n: [f64; LANES],
}

impl<W: Wide> AirLanes<W> {
    /// `1 + x P(x)` in the same order as [`crate::eval_series`] (same bits as
    /// [`BinomialSeries::eval`]).
    #[inline(always)]
    fn series(&self, w: W, x: W::V) -> W::V {
        binomial_lanes(w, &self.series, x)
    }
}

/// `1 + x P(x)` with per-lane coefficients `c` of [`BinomialSeries`], in the order of
/// [`crate::eval_series`] (the same bits as [`BinomialSeries::eval`]).
#[inline(always)]
pub(super) fn binomial_lanes<W: Wide>(w: W, c: &[W::V; 16], x: W::V) -> W::V {
    w.fma(x, estrin_lanes(w, c, x), w.splat(1.0))
}

/// `A_e(dh)` of seed eq. 5 in the same order as [`effective_area_m2`].
#[inline(always)]
pub(super) fn effective_area<W: Wide>(w: W, dh: W::V) -> W::V {
    // Six explicit splats: an `array::map` here is not always inlined, and a call in the
    // time loop costs a third of the air kernel's speed (measured 6.0e7 -> 4.1e7).
    let a = AE_COEFFS;
    let c = [
        w.splat(a[0]),
        w.splat(a[1]),
        w.splat(a[2]),
        w.splat(a[3]),
        w.splat(a[4]),
        w.splat(a[5]),
    ];
    let x2 = w.mul(dh, dh);
    let lo = w.fma(c[4], dh, c[5]);
    let mid = w.fma(c[2], dh, c[3]);
    let hi = w.fma(c[0], dh, c[1]);
    w.fma(w.mul(x2, x2), hi, w.fma(x2, mid, lo))
}

/// One car's air spring for the scalar path: the spring and its travel limits, and, in
/// the kernel-order mode, the lane form's constants.
#[derive(Clone, Copy, Debug)]
pub struct AirScalar {
    spring: AirSpring,
    min_travel_m: f64,
    max_travel_m: f64,
    kernel_order: Option<KernelOrder>,
}

/// The lane form's per-car constants, for a scalar force in the kernel's own order of
/// operations (the binomial series, [`effective_area`]'s contraction): bit for bit the
/// lane force. The scalar path uses it only where a discontinuous law would turn the
/// `powf`-vs-series difference (1e-16 of the force) into a different switching sequence
/// ([`crate::simulate_car_scalar_kernel_order`]).
#[derive(Clone, Copy, Debug)]
struct KernelOrder {
    p0: f64,
    pa: f64,
    inv_v0: f64,
    series: BinomialSeries,
    h0: f64,
    reservoir: f64,
    static_force: f64,
    v0: f64,
    n: f64,
}

impl KernelOrder {
    fn of(car: &CarParams) -> Self {
        let ae0 = AE_AT_REST_M2;
        Self {
            p0: car[Param::P0],
            pa: car[Param::Pa],
            inv_v0: 1.0 / car[Param::V0],
            series: BinomialSeries::new(-car[Param::PolytropicN]),
            h0: car[Param::H0],
            reservoir: car[Param::V0] - ae0 * car[Param::H0],
            static_force: (car[Param::P0] - car[Param::Pa]) * ae0,
            v0: car[Param::V0],
            n: car[Param::PolytropicN],
        }
    }

    /// [`Air::force`] for one car, operation for operation.
    fn force(&self, travel_m: f64) -> f64 {
        let dh = -travel_m;
        let a = AE_COEFFS;
        let x2 = dh * dh;
        let lo = a[4].mul_add(dh, a[5]);
        let mid = a[2].mul_add(dh, a[3]);
        let hi = a[0].mul_add(dh, a[1]);
        let ae = (x2 * x2).mul_add(hi, x2.mul_add(mid, lo));
        let volume = ae.mul_add(self.h0 + travel_m, self.reservoir);
        let x = volume.mul_add(self.inv_v0, -1.0);
        let pow = if in_series_domain(x) {
            self.series.eval(x)
        } else {
            (self.v0 / volume).powf(self.n)
        };
        let gauge = self.p0.mul_add(pow, -self.pa);
        (-ae).mul_add(gauge, self.static_force)
    }
}

impl SpringLaw for Air {
    const KIND: SpringKind = SpringKind::Air;
    // Measured (sweep run, sweeps/bench): pairing air chunks is 3 % slower (2.88e8 vs
    // 2.95e8 car-steps/s on 2 threads).
    const PAIRED: bool = false;
    const TIRE_CAP_BY_BRANCH: bool = false;
    // About a third of the linear spring's car-steps per second (README, Performance).
    const STEP_COST: u32 = 3;
    type Lanes<W: Wide> = AirLanes<W>;
    type State<W: Wide> = ();

    #[inline(always)]
    fn lanes<W: Wide>(w: W, cars: &[CarParams; LANES]) -> (AirLanes<W>, [bool; LANES]) {
        let mut ok = [true; LANES];
        let mut min_travel = [0.0; LANES];
        let mut max_travel = [0.0; LANES];
        let mut series = [[0.0; LANES]; 16];
        let params = cars.map(|c| AirSpringParams::of(&c));
        for i in 0..LANES {
            match AirSpring::new(params[i]).stroke_m() {
                Some((lo, hi)) => {
                    min_travel[i] = -hi;
                    max_travel[i] = -lo;
                }
                None => ok[i] = false,
            }
            let c = BinomialSeries::new(-params[i].polytropic_n).coeffs;
            for k in 0..16 {
                series[k][i] = c[k];
            }
        }
        let ae0 = AE_AT_REST_M2;
        let lanes = AirLanes {
            p0: gather(w, cars, |c| c[Param::P0]),
            pa: gather(w, cars, |c| c[Param::Pa]),
            inv_v0: gather(w, cars, |c| 1.0 / c[Param::V0]),
            series: series.map(|c| w.load(&c)),
            h0: gather(w, cars, |c| c[Param::H0]),
            reservoir: gather(w, cars, |c| c[Param::V0] - ae0 * c[Param::H0]),
            static_force: gather(w, cars, |c| (c[Param::P0] - c[Param::Pa]) * ae0),
            min_travel: w.load(&min_travel),
            max_travel: w.load(&max_travel),
            v0: params.map(|p| p.v0_m3),
            n: params.map(|p| p.polytropic_n),
        };
        (lanes, ok)
    }

    #[inline(always)]
    fn rest<W: Wide>(_w: W, _l: &AirLanes<W>) {}

    /// `F_sp = F_air(0) - (P0 (V0/V)^n - Pa) A_e(dh)`, `dh = -travel` (see [`AirSpring`]).
    #[inline(always)]
    fn force<W: Wide>(w: W, l: &AirLanes<W>, travel_m: W::V, _state: &()) -> (W::V, ()) {
        let dh = w.neg(travel_m);
        let ae = effective_area(w, dh);
        let volume = w.fma(ae, w.add(l.h0, travel_m), l.reservoir);
        let x = w.fma(volume, l.inv_v0, w.splat(-1.0));
        let mut pow = l.series(w, x);
        // Lanes outside the series' domain (far outside the stroke, or a dead lane) take
        // f64::powf; NaN fails both comparisons.
        let outside = outside_series_domain(w, x);
        if w.any(outside) {
            let (xs, vol) = (w.store(x), w.store(volume));
            let mut p = w.store(pow);
            for i in 0..LANES {
                if !in_series_domain(xs[i]) {
                    p[i] = (l.v0[i] / vol[i]).powf(l.n[i]);
                }
            }
            pow = w.load(&p);
        }
        let gauge = w.fma(l.p0, pow, w.neg(l.pa));
        (w.fma(w.neg(ae), gauge, l.static_force), ())
    }

    #[inline(always)]
    fn in_stroke<W: Wide>(w: W, l: &AirLanes<W>, travel_m: W::V) -> W::M {
        w.and(w.ge(travel_m, l.min_travel), w.le(travel_m, l.max_travel))
    }

    type Scalar = AirScalar;
    type ScalarState = ();
    fn scalar(car: &CarParams) -> Option<AirScalar> {
        let spring = AirSpring::new(AirSpringParams::of(car));
        let (dh_min, dh_max) = spring.stroke_m()?;
        Some(AirScalar {
            spring,
            min_travel_m: -dh_max,
            max_travel_m: -dh_min,
            kernel_order: None,
        })
    }
    fn scalar_kernel_order(car: &CarParams) -> Option<AirScalar> {
        Self::scalar(car).map(|s| AirScalar {
            kernel_order: Some(KernelOrder::of(car)),
            ..s
        })
    }
    fn rest_scalar(_s: &AirScalar) {}
    #[inline(always)]
    fn force_scalar(s: &AirScalar, travel_m: f64, _state: &()) -> (f64, ()) {
        match &s.kernel_order {
            None => (s.spring.spring_force_n(travel_m), ()),
            Some(k) => (k.force(travel_m), ()),
        }
    }
    #[inline(always)]
    fn in_stroke_scalar(s: &AirScalar, travel_m: f64) -> bool {
        travel_m >= s.min_travel_m && travel_m <= s.max_travel_m
    }
    fn rest_stiffness_n_per_m(car: &CarParams) -> f64 {
        AirSpring::new(AirSpringParams::of(car)).stiffness_n_per_m(0.0)
    }
    /// The largest of 101 samples of `k_air` across the valid stroke.
    fn max_stiffness_n_per_m(car: &CarParams) -> f64 {
        let s = AirSpring::new(AirSpringParams::of(car));
        let Some((lo, hi)) = s.stroke_m() else {
            return 0.0;
        };
        (0..=100)
            .map(|i| s.stiffness_n_per_m(lo + (hi - lo) * f64::from(i) / 100.0))
            .fold(0.0, f64::max)
    }
}
