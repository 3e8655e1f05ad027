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

use crate::AirSpringParams;

/// Coefficients of seed eq. 5, highest power first.
pub(crate) const AE_COEFFS: [f64; 6] = [-531.0, -4.68, 10.6, -0.601, 0.00261, 0.0451];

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
    pub fn stroke_m(&self) -> Option<(f64, f64)> {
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
