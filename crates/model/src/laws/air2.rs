//! The seed's two-chamber air spring, `air2`: the bag and the reservoir joined by an
//! orifice (seed Figure 1b, parts 1-4; docs/design.md, "air2").
//!
//! Deformation `dh = x_u - x_s` (m, compression positive), as for [`super::Air`].
//!
//! - Bag volume `V_b(dh) = A_e(dh) (h0 - dh)` (seed eq. 5's area), reservoir
//!   `V_r = V0 - A_e(0) h0`: at rest the two make `V0`, so a wide orifice is `air`.
//! - State: the bag's air mass `m_b` (kg). The reservoir holds `M - m_b`, where the
//!   total `M = rho_0 V0` is fixed at rest, so mass is conserved exactly.
//! - Each chamber is polytropic about its rest state: `p_i = P0 (rho_i / rho_0)^n`,
//!   `rho_i = m_i / V_i`, `rho_0 = P0 / (R T0)` (R = 287.05 J/(kg K), `T0` the key
//!   `temperature_k`).
//! - Orifice mass flow, bag to reservoir, ISO 6358-style with the upstream state
//!   ([`orifice_mass_flow_kg_s`]):
//!   `mdot = Cd A_o p_u sqrt(2 gamma / ((gamma - 1) R T_u)) phi(r)`, `r = p_d / p_u`,
//!   `phi(r) = sqrt(r^(2/gamma) - r^((gamma+1)/gamma))`, choked (`phi(r*)`) below
//!   `r* = (2 / (gamma + 1))^(gamma / (gamma - 1))`, gamma = 1.4, `T_u = p_u / (rho_u R)`,
//!   so `p_u sqrt(1 / (R T_u)) = sqrt(p_u rho_u)`. Above `r = 0.995` the flow is linear
//!   in `p_u - p_d`, matched there in value: the orifice law alone has an infinite slope
//!   at equal pressures, which an explicit step cannot take. `dm_b/dt = -mdot`.
//! - Force `(p_b - Pa) A_e(dh)`; as for `air`, the spring force in the equations of
//!   motion is its deviation from the static value, tension-positive:
//!   `F_sp = (P0 - Pa) A_e(0) - (p_b - Pa) A_e(dh)`.
//! - `orifice_diameter_m = 0` closes the valve: `m_b` stays at rest and the spring is the
//!   bag alone, `P0 (V_b(0) / V_b)^n`.
//!
//! The valid stroke is where both the bag alone and the lumped `air` spring of the same
//! `P0, V0, n` have a positive stiffness (the seed's area fit is meaningful there); a
//! chamber mass leaving `(0, M)` ends the run with `flow_unstable`.
//!
//! ```
//! use quarter_sweep_model::laws::Air2Spring;
//! use quarter_sweep_model::{CarParams, Param};
//!
//! let spring = Air2Spring::of(&CarParams::default());
//! // At rest the chambers are at P0 and nothing flows.
//! let m_b = spring.rest_bag_mass_kg();
//! assert_eq!(spring.mass_flow_kg_s(0.0, m_b), 0.0);
//! // The low-frequency stiffness is the lumped spring's, the high-frequency one the bag's.
//! let lin = spring.linearised();
//! assert!((lin.static_stiffness_n_per_m() - spring.lumped().stiffness_n_per_m(0.0)).abs() < 1e-6);
//! assert!(lin.bag_stiffness_n_per_m > lin.static_stiffness_n_per_m());
//! ```

use super::air::effective_area;
pub use super::air2_linear::Air2Linear;
pub use super::air2_series::{
    chamber_coeffs, chamber_series, flow_series, flow_series_coeffs, linear_coeffs, linear_series,
    power_coeffs, ExponentSeries, GammaRanges, CHAMBER_TERMS, LINEAR_TERMS, LINEAR_X_MAX,
    LINEAR_X_MIN, ORIFICE_TERMS,
};
use super::air2_series::{orifice_poly, powf_lanes, series_power};
use super::{effective_area_m2, effective_area_slope_m, gather, AirSpring, AirSpringParams};
use super::{Extra, ExtraScalar, SpringLaw, AE_AT_REST_M2};
use crate::fastmath::{estrin_lanes, outside_series_domain, SERIES_X_MAX, SERIES_X_MIN};
use crate::lanes::LANES;
use crate::simd::{Portable, Wide};
use crate::{CarParams, Param, SpringKind};

/// The specific gas constant of air, J/(kg K).
pub const GAS_CONSTANT_J_PER_KG_K: f64 = 287.05;
/// The ratio of specific heats of air in the orifice law.
pub const GAMMA: f64 = 1.4;
/// Above this pressure ratio `p_d / p_u` the flow is linear in the pressure difference.
pub const LINEAR_RATIO: f64 = 0.995;

/// The critical (choking) pressure ratio `r* = (2 / (gamma + 1))^(gamma / (gamma - 1))`.
pub fn choked_ratio() -> f64 {
    (2.0 / (GAMMA + 1.0)).powf(GAMMA / (GAMMA - 1.0))
}

/// The flow function `phi(r) = sqrt(r^(2/gamma) - r^((gamma+1)/gamma))` for `r` in
/// `[r*, 1]` (no choking or linear region: see [`flow_ratio_function`]).
pub fn flow_function(r: f64) -> f64 {
    (r.powf(2.0 / GAMMA) - r.powf((GAMMA + 1.0) / GAMMA)).sqrt()
}

/// The orifice law's dependence on the pressure ratio `r = p_d / p_u` in `[0, 1]`:
/// `phi(r*)` when choked, `phi(r)` between, and `phi(0.995) (1 - r) / (1 - 0.995)` above
/// 0.995 (linear in `p_u - p_d = p_u (1 - r)`).
pub fn flow_ratio_function(r: f64) -> f64 {
    if r > LINEAR_RATIO {
        flow_function(LINEAR_RATIO) * (1.0 - r) / (1.0 - LINEAR_RATIO)
    } else if r >= choked_ratio() {
        flow_function(r)
    } else {
        flow_function(choked_ratio())
    }
}

/// The orifice's mass flow from the bag to the reservoir, kg/s (negative when the
/// reservoir's pressure is higher), for a flow coefficient `k = Cd A_o sqrt(2 gamma /
/// (gamma - 1))` in m^2 (pressures in Pa and densities in kg/m^3 then give kg/s):
/// `sign * k sqrt(p_u rho_u) psi(p_d / p_u)` with [`flow_ratio_function`] `psi`.
/// Zero at equal pressures and odd under swapping the chambers.
pub fn orifice_mass_flow_kg_s(
    flow_coefficient_m2: f64,
    (p_bag_pa, rho_bag_kg_m3): (f64, f64),
    (p_res_pa, rho_res_kg_m3): (f64, f64),
) -> f64 {
    let one_way = |p_u: f64, rho_u: f64, p_d: f64| {
        flow_coefficient_m2 * (p_u * rho_u).sqrt() * flow_ratio_function(p_d / p_u)
    };
    if p_bag_pa >= p_res_pa {
        one_way(p_bag_pa, rho_bag_kg_m3, p_res_pa)
    } else {
        -one_way(p_res_pa, rho_res_kg_m3, p_bag_pa)
    }
}

/// One car's two-chamber air spring with its constants precomputed (the scalar physics).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Air2Spring {
    /// The gas and geometry shared with `air`.
    pub params: AirSpringParams,
    /// Rest temperature T0, K.
    pub temperature_k: f64,
    /// `Cd A_o sqrt(2 gamma / (gamma - 1))`, m^2 (0 with the valve closed).
    pub flow_coefficient_m2: f64,
    rho0_kg_m3: f64,
    bag0_m3: f64,
    reservoir_m3: f64,
    static_force_n: f64,
}

impl Air2Spring {
    /// The spring of a car.
    pub fn of(car: &CarParams) -> Self {
        let params = AirSpringParams::of(car);
        let d = car[Param::OrificeDiameter];
        let area_m2 = std::f64::consts::PI * 0.25 * d * d;
        let temperature_k = car[Param::Temperature];
        let bag0_m3 = AE_AT_REST_M2 * params.h0_m;
        Self {
            params,
            temperature_k,
            flow_coefficient_m2: car[Param::DischargeCoefficient]
                * area_m2
                * (2.0 * GAMMA / (GAMMA - 1.0)).sqrt(),
            rho0_kg_m3: params.p0_pa / (GAS_CONSTANT_J_PER_KG_K * temperature_k),
            bag0_m3,
            reservoir_m3: params.v0_m3 - bag0_m3,
            static_force_n: (params.p0_pa - params.pa_pa) * AE_AT_REST_M2,
        }
    }

    /// The rest density `rho_0 = P0 / (R T0)`, kg/m^3.
    pub fn rest_density_kg_m3(&self) -> f64 {
        self.rho0_kg_m3
    }

    /// The bag volume `V_b(dh) = A_e(dh) (h0 - dh)`, m^3.
    pub fn bag_volume_m3(&self, dh_m: f64) -> f64 {
        effective_area_m2(dh_m) * (self.params.h0_m - dh_m)
    }

    /// The reservoir volume `V0 - A_e(0) h0`, m^3.
    pub fn reservoir_volume_m3(&self) -> f64 {
        self.reservoir_m3
    }

    /// The bag's air mass at rest `rho_0 A_e(0) h0`, kg.
    pub fn rest_bag_mass_kg(&self) -> f64 {
        self.rho0_kg_m3 * self.bag0_m3
    }

    /// The air mass of bag plus reservoir, `rho_0 V0`, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.rho0_kg_m3 * self.params.v0_m3
    }

    /// `(pressure Pa, density kg/m^3)` of the bag and of the reservoir at `dh_m` with
    /// `m_b` kg in the bag.
    pub fn chambers(&self, dh_m: f64, bag_mass_kg: f64) -> [(f64, f64); 2] {
        let p = &self.params;
        let state = |mass: f64, volume: f64| {
            // An emptied chamber (an unstable step) holds no pressure; NaN passes.
            let rho = mass / volume;
            let rho = if rho < 0.0 { 0.0 } else { rho };
            (p.p0_pa * (rho / self.rho0_kg_m3).powf(p.polytropic_n), rho)
        };
        [
            state(bag_mass_kg, self.bag_volume_m3(dh_m)),
            state(self.total_mass_kg() - bag_mass_kg, self.reservoir_m3),
        ]
    }

    /// The mass flow bag -> reservoir, kg/s.
    pub fn mass_flow_kg_s(&self, dh_m: f64, bag_mass_kg: f64) -> f64 {
        let [bag, res] = self.chambers(dh_m, bag_mass_kg);
        orifice_mass_flow_kg_s(self.flow_coefficient_m2, bag, res)
    }

    /// Total bag force `(p_b - Pa) A_e(dh)`, N.
    pub fn force_n(&self, dh_m: f64, bag_mass_kg: f64) -> f64 {
        let [(p_b, _), _] = self.chambers(dh_m, bag_mass_kg);
        (p_b - self.params.pa_pa) * effective_area_m2(dh_m)
    }

    /// The spring force of the equations of motion, tension-positive, at
    /// `travel = x_s - x_u = -dh`: `F_air(0) - (p_b - Pa) A_e(dh)`.
    pub fn spring_force_n(&self, travel_m: f64, bag_mass_kg: f64) -> f64 {
        self.static_force_n - self.force_n(-travel_m, bag_mass_kg)
    }

    /// [`Air2Spring::spring_force_n`] and [`Air2Spring::mass_flow_kg_s`] at `travel_m`
    /// from one evaluation of the chambers (the same values).
    pub fn force_and_flow(&self, travel_m: f64, bag_mass_kg: f64) -> (f64, f64) {
        let dh_m = -travel_m;
        let [bag, res] = self.chambers(dh_m, bag_mass_kg);
        let force_n = (bag.0 - self.params.pa_pa) * effective_area_m2(dh_m);
        (
            self.static_force_n - force_n,
            orifice_mass_flow_kg_s(self.flow_coefficient_m2, bag, res),
        )
    }

    /// The bag alone (the valve closed): the polytropic `air` spring of volume
    /// `A_e(0) h0`.
    pub fn bag_alone(&self) -> AirSpring {
        AirSpring::new(AirSpringParams {
            v0_m3: self.bag0_m3,
            ..self.params
        })
    }

    /// The lumped `air` spring of the same `P0, V0, n` (the orifice wide open).
    pub fn lumped(&self) -> AirSpring {
        AirSpring::new(self.params)
    }

    /// The valid stroke `(dh_min, dh_max)`, m: where both [`Air2Spring::bag_alone`] and
    /// [`Air2Spring::lumped`] have a valid stroke ([`AirSpring::stroke_m`]).
    pub fn stroke_m(&self) -> Option<(f64, f64)> {
        let (a_lo, a_hi) = self.lumped().stroke_m()?;
        let (b_lo, b_hi) = self.bag_alone().stroke_m()?;
        Some((a_lo.max(b_lo), a_hi.min(b_hi)))
    }

    /// The spring linearised about rest.
    pub fn linearised(&self) -> Air2Linear {
        let p = &self.params;
        let (m_b, m_r) = (
            self.rest_bag_mass_kg(),
            self.total_mass_kg() - self.rest_bag_mass_kg(),
        );
        let np0 = p.polytropic_n * p.p0_pa;
        // dV_b/d(dh) at rest.
        let dvb = effective_area_slope_m(0.0) * p.h0_m - AE_AT_REST_M2;
        Air2Linear {
            bag_stiffness_n_per_m: self.bag_alone().stiffness_n_per_m(0.0),
            force_per_mass_n_per_kg: -AE_AT_REST_M2 * np0 / m_b,
            // dp_b/d(travel) = -dp_b/d(dh) = n P0 dV_b/d(dh) / V_b(0).
            bag_pressure_per_travel_pa_per_m: np0 * dvb / self.bag0_m3,
            pressure_difference_per_mass_pa_per_kg: np0 * (1.0 / m_b + 1.0 / m_r),
            conductance_kg_per_s_pa: self.flow_coefficient_m2
                * flow_ratio_function_slope()
                * (self.rho0_kg_m3 / p.p0_pa).sqrt(),
        }
    }
}

/// `psi(r) / (1 - r)` in the linear region: `phi(0.995) / 0.005`.
fn flow_ratio_function_slope() -> f64 {
    flow_function(LINEAR_RATIO) / (1.0 - LINEAR_RATIO)
}

/// The bag's air mass on a chunk: the spring's one RK4 state.
#[derive(Clone, Copy, Debug)]
pub struct BagMass<V>(pub V);

impl<W: Wide> Extra<W> for BagMass<W::V> {
    #[inline(always)]
    fn stage(self, w: W, h: W::V, d: Self) -> Self {
        BagMass(w.fma(h, d.0, self.0))
    }
    #[inline(always)]
    fn add(self, w: W, d: Self) -> Self {
        BagMass(w.add(self.0, d.0))
    }
    #[inline(always)]
    fn and_finite(self, w: W, mask: W::M) -> W::M {
        w.and(mask, w.is_finite(self.0))
    }
}

impl ExtraScalar for f64 {
    #[inline(always)]
    fn stage(self, h: f64, d: f64) -> f64 {
        h.mul_add(d, self)
    }
    #[inline(always)]
    fn add(self, d: f64) -> f64 {
        self + d
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
}

/// The two-chamber air spring as a law of the chunk kernel.
#[derive(Clone, Copy, Debug)]
pub struct Air2;

/// Constants of an `air2` chunk. Every power of a chamber's `rho / rho_0` is an
/// economised binomial series about 1 ([`chamber_coeffs`]), with `f64::powf` for a lane
/// outside the series' domain; the orifice law is one square root times the upstream
/// chamber's `(rho_u / rho_0)^(n/2)` and the series of its analytic part `Phi_n(q)` in the
/// density ratio ([`flow_series_coeffs`]) about the centre of `q`'s range
/// ([`GammaRanges`]), which never needs `powf`. The series depend on `n`, so they are per
/// lane ([`ExponentSeries`]).
#[derive(Clone, Copy, Debug)]
pub struct Air2Lanes<W: Wide> {
    p0: W::V,
    neg_pa: W::V,
    h0: W::V,
    rho0: W::V,
    static_force: W::V,
    /// `-1 / (rho_0 V_r)`: the reservoir's `rho_r / rho_0` per kg in the bag.
    neg_inv_res_mass: W::V,
    /// `M / (rho_0 V_r) - 1`: the reservoir's `rho_r / rho_0 - 1`, less `m_b / (rho_0 V_r)`.
    total_over_res_mass_less_one: W::V,
    rest_mass: W::V,
    total_mass: W::V,
    /// `k sqrt(P0 rho_0)`, `k` the flow coefficient, is a factor of each range's series
    /// (`flow`), of `linear_slope` and of `choked_flow`: the flow is the root of a ratio of
    /// densities times them.
    series_n: [W::V; CHAMBER_TERMS],
    series_half: [W::V; CHAMBER_TERMS],
    /// The orifice's `Phi_n(q)` by range reduction ([`GammaRanges`]): the lower edges of
    /// the upper three ranges, each range's `1 / c`, and each range's series.
    ratio_edges: [W::V; 3],
    ratio_inv_centre: [W::V; 4],
    flow: [[W::V; ORIFICE_TERMS]; 4],
    /// `(1 - q^n) / (1 - q)` in the linear region.
    linear_series: [W::V; LINEAR_TERMS],
    /// `phi(0.995) / 0.005` and `phi(r*)`, `psi`'s linear slope and choked value, times
    /// `k sqrt(P0 rho_0)`.
    linear_slope: W::V,
    choked_flow: W::V,
    /// `0.995^(1/n)` and `r*^(1/n)`: the linear and the choked region in `q`.
    linear_q: W::V,
    choked_q: W::V,
    min_travel: W::V,
    max_travel: W::V,
    n: [f64; LANES],
}

impl<W: Wide> Air2Lanes<W> {
    /// `(F_sp, dm_b/dt)` at `travel_m` with `m_b` in the bag.
    ///
    /// Each lane's value depends on that lane alone (a lane's series, its fallback, its
    /// range of the density ratio), so a car gives the same bits in any chunk.
    ///
    /// The stage's chain runs from `m_b` through the flow to the next stage's `m_b`, so
    /// everything that can wait for `m_b` alone does: with `q = rho_d / rho_u`, `r = q^n`
    /// and `Delta = (rho_u - rho_d) / rho_0` (the difference of the chambers' `x`, each
    /// one `fma` of `m_b`), `k sqrt(p_u rho_u) psi(r) = k sqrt(P0 rho_0 Delta) (rho_u /
    /// rho_0)^(n/2) Phi_n(q)`, so the square root and the division for `q` wait for `m_b`
    /// only, beside the one power series on the flow's chain (measured 2026-12-24 on an
    /// AVX-512 Zen 5 host, where the kernel is bound by that chain: 0.79x the time of the
    /// form in the pressure ratio; on the AVX2 kernel, bound by its count of operations,
    /// 1.02x). `1 / (rho_0 V_b)`, which waits for the travel only, is divided off it.
    #[inline(always)]
    fn force(&self, w: W, travel_m: W::V, m_b: W::V) -> (W::V, W::V) {
        let one = w.splat(1.0);
        let ae = effective_area(w, w.neg(travel_m));
        let vb = w.mul(ae, w.add(self.h0, travel_m));
        // rho / rho_0 of each chamber, and rho / rho_0 - 1 straight from m_b. A chamber
        // emptied by an unstable step holds no pressure rather than a NaN, so that the
        // step's end finds the mass out of range (`flow_unstable`): its x is below -1,
        // outside the series' domain, and powf takes the clamped ratio (clamped there
        // only: elsewhere a negative ratio gives a finite flow). NaN passes through.
        let inv_bag = w.div(one, w.mul(self.rho0, vb));
        let x_b = w.fma(m_b, inv_bag, w.splat(-1.0));
        let x_r = w.fma(
            m_b,
            self.neg_inv_res_mass,
            self.total_over_res_mass_less_one,
        );
        // Both chambers follow one polytropic law, so the denser one has the higher
        // pressure: it is upstream.
        let bag_up = w.ge(x_b, x_r);
        let x_u = w.max(x_b, x_r);
        let x_d = w.min(x_b, x_r);
        let ratio_u = w.add(x_u, one);
        // (rho / rho_0)^n of the bag (its force) and (rho_u / rho_0)^(n/2) upstream, by
        // the chambers' series, or powf lane by lane outside their domain (one test of
        // the pair's extremes first).
        let mut s_b = series_power(w, &self.series_n, x_b);
        let mut t_u = series_power(w, &self.series_half, x_u);
        let inside = w.and(
            w.ge(x_d, w.splat(SERIES_X_MIN)),
            w.le(x_u, w.splat(SERIES_X_MAX)),
        );
        if w.any(w.not(inside)) {
            let (n, zero) = (&self.n, w.splat(0.0));
            let out_b = outside_series_domain(w, x_b);
            if w.any(out_b) {
                s_b = powf_lanes(w, s_b, out_b, w.max(zero, w.mul(m_b, inv_bag)), |i| n[i]);
            }
            let out_u = outside_series_domain(w, x_u);
            if w.any(out_u) {
                t_u = powf_lanes(w, t_u, out_u, w.max(zero, ratio_u), |i| 0.5 * n[i]);
            }
        }
        // mdot = k sqrt(p_u rho_u) psi(q^n) = sqrt(Delta) t_u k sqrt(P0 rho_0) Phi_n(q)
        // below the linear region; there, psi = phi(0.995) (1 - r) / 0.005 with 1 - r =
        // (1 - q) S_n(q) and 1 - q = Delta / (rho_u / rho_0), so the root takes Delta^2 /
        // (rho_u / rho_0); choked, psi = phi(r*) and the root takes rho_u / rho_0.
        let delta = w.sub(x_u, x_d);
        let q = w.div(w.add(x_d, one), ratio_u);
        let mut root = w.sqrt(delta);
        let (e, ic) = (&self.ratio_edges, &self.ratio_inv_centre);
        let in3 = w.ge(q, e[2]);
        let linear = w.gt(q, self.linear_q);
        // Every lane in the top range and none linear (most stages), one test. (The top
        // range's series is written out twice: as a closure it was not inlined into the
        // vector code, 7x slower.)
        let x_top = w.fma(q, ic[3], w.splat(-1.0));
        let factor = if !w.any(w.or(w.not(in3), linear)) {
            orifice_poly(w, &self.flow[3], x_top)
        } else {
            let mut factor = if w.any(w.not(in3)) {
                let (in1, in2) = (w.ge(q, e[0]), w.ge(q, e[1]));
                let pick = |k: usize| {
                    w.select(
                        in3,
                        self.flow[3][k],
                        w.select(
                            in2,
                            self.flow[2][k],
                            w.select(in1, self.flow[1][k], self.flow[0][k]),
                        ),
                    )
                };
                let coeffs = [
                    pick(0),
                    pick(1),
                    pick(2),
                    pick(3),
                    pick(4),
                    pick(5),
                    pick(6),
                    pick(7),
                    pick(8),
                    pick(9),
                ];
                let inv_c = w.select(
                    in3,
                    ic[3],
                    w.select(in2, ic[2], w.select(in1, ic[1], ic[0])),
                );
                let g = orifice_poly(w, &coeffs, w.fma(q, inv_c, w.splat(-1.0)));
                // A choked lane (never in the top range) takes the root of rho_u / rho_0.
                let choked = w.lt(q, self.choked_q);
                if w.any(choked) {
                    root = w.select(choked, w.sqrt(ratio_u), root);
                    w.select(choked, self.choked_flow, g)
                } else {
                    g
                }
            } else {
                // Every lane in the top range: the same values as the general branch,
                // without its selections.
                orifice_poly(w, &self.flow[3], x_top)
            };
            if w.any(linear) {
                let lin_root = w.sqrt(w.mul(delta, w.div(delta, ratio_u)));
                root = w.select(linear, lin_root, root);
                // q - 1 is exact (Sterbenz).
                let s = estrin_lanes(w, &self.linear_series, w.sub(q, one));
                factor = w.select(linear, w.mul(self.linear_slope, s), factor);
            }
            factor
        };
        let mdot = w.mul(factor, w.mul(root, t_u));
        let dm_b = w.select(bag_up, w.neg(mdot), mdot);
        // p_b - Pa = P0 s_b - Pa.
        let gauge = w.fma(self.p0, s_b, self.neg_pa);
        (w.fma(w.neg(ae), gauge, self.static_force), dm_b)
    }
}

/// One car's `air2` for the scalar path.
#[derive(Clone, Copy, Debug)]
pub struct Air2Scalar {
    spring: Air2Spring,
    min_travel_m: f64,
    max_travel_m: f64,
    /// The lane form on one car (for a force in the kernel's order of operations).
    kernel_order: Option<Air2Lanes<Portable>>,
}

impl SpringLaw for Air2 {
    const KIND: SpringKind = SpringKind::Air2;
    // Measured (sweep run, sweeps/bench/air2_passive.yaml): pairing chunks gives 1.01x
    // on 1 and 2 threads, no gain, for twice the kernel code; on a Zen 5 (2026-12-24,
    // paired wall ratios) 0.98 / 0.94 the time before the stage's chain was shortened,
    // 1.07 / 1.00 after.
    const PAIRED: bool = false;
    const TIRE_CAP_BY_BRANCH: bool = false;
    // Measured (docs/performance-log.md): air2_passive against air_passive.
    const STEP_COST: u32 = 6;
    type Lanes<W: Wide> = Air2Lanes<W>;
    type State<W: Wide> = BagMass<W::V>;

    #[inline(always)]
    fn lanes<W: Wide>(w: W, cars: &[CarParams; LANES]) -> (Air2Lanes<W>, [bool; LANES]) {
        let springs = cars.map(|c| Air2Spring::of(&c));
        let mut ok = [true; LANES];
        let mut min_travel = [0.0; LANES];
        let mut max_travel = [0.0; LANES];
        for i in 0..LANES {
            match springs[i].stroke_m() {
                Some((lo, hi)) => {
                    min_travel[i] = -hi;
                    max_travel[i] = -lo;
                }
                None => ok[i] = false,
            }
        }
        let series = springs.map(|s| ExponentSeries::cached(s.params.polytropic_n));
        // k sqrt(P0 rho_0).
        let flow_k =
            springs.map(|s| s.flow_coefficient_m2 * (s.params.p0_pa * s.rho0_kg_m3).sqrt());
        let ranges = GammaRanges::new();
        let each = |f: &dyn Fn(&Air2Spring) -> f64| w.load(&springs.map(|s| f(&s)));
        let per = |f: &dyn Fn(&ExponentSeries) -> f64| w.load(&series.map(|s| f(&s)));
        let lanes = Air2Lanes {
            p0: gather(w, cars, |c| c[Param::P0]),
            neg_pa: gather(w, cars, |c| -c[Param::Pa]),
            h0: gather(w, cars, |c| c[Param::H0]),
            rho0: each(&|s| s.rho0_kg_m3),
            static_force: each(&|s| s.static_force_n),
            neg_inv_res_mass: each(&|s| -1.0 / (s.rho0_kg_m3 * s.reservoir_m3)),
            total_over_res_mass_less_one: each(&|s| {
                s.total_mass_kg() / (s.rho0_kg_m3 * s.reservoir_m3) - 1.0
            }),
            rest_mass: each(&|s| s.rest_bag_mass_kg()),
            total_mass: each(&|s| s.total_mass_kg()),
            series_n: std::array::from_fn(|k| per(&|s| s.chamber[k])),
            series_half: std::array::from_fn(|k| per(&|s| s.half[k])),
            ratio_edges: ranges.edges.map(|e| w.splat(e)),
            ratio_inv_centre: ranges.centres.map(|c| w.splat(1.0 / c)),
            flow: std::array::from_fn(|r| {
                std::array::from_fn(|k| {
                    w.load(&std::array::from_fn(|i| series[i].flow[r][k] * flow_k[i]))
                })
            }),
            linear_series: std::array::from_fn(|k| per(&|s| s.linear[k])),
            linear_slope: w.load(&flow_k.map(|k| k * flow_ratio_function_slope())),
            choked_flow: w.load(&flow_k.map(|k| k * flow_function(choked_ratio()))),
            linear_q: per(&|s| s.linear_q),
            choked_q: per(&|s| s.choked_q),
            min_travel: w.load(&min_travel),
            max_travel: w.load(&max_travel),
            n: springs.map(|s| s.params.polytropic_n),
        };
        (lanes, ok)
    }

    #[inline(always)]
    fn rest<W: Wide>(_w: W, l: &Air2Lanes<W>) -> BagMass<W::V> {
        BagMass(l.rest_mass)
    }

    #[inline(always)]
    fn force<W: Wide>(
        w: W,
        l: &Air2Lanes<W>,
        travel_m: W::V,
        state: &BagMass<W::V>,
    ) -> (W::V, BagMass<W::V>) {
        let (f, dm) = l.force(w, travel_m, state.0);
        (f, BagMass(dm))
    }

    #[inline(always)]
    fn in_stroke<W: Wide>(w: W, l: &Air2Lanes<W>, travel_m: W::V) -> W::M {
        w.and(w.ge(travel_m, l.min_travel), w.le(travel_m, l.max_travel))
    }

    /// The bag's mass inside `(0, M)` (false for NaN).
    #[inline(always)]
    fn state_ok<W: Wide>(w: W, l: &Air2Lanes<W>, state: &BagMass<W::V>) -> Option<W::M> {
        Some(w.and(w.gt(state.0, w.splat(0.0)), w.lt(state.0, l.total_mass)))
    }

    type Scalar = Air2Scalar;
    type ScalarState = f64;
    fn scalar(car: &CarParams) -> Option<Air2Scalar> {
        let spring = Air2Spring::of(car);
        let (dh_min, dh_max) = spring.stroke_m()?;
        Some(Air2Scalar {
            spring,
            min_travel_m: -dh_max,
            max_travel_m: -dh_min,
            kernel_order: None,
        })
    }
    fn scalar_kernel_order(car: &CarParams) -> Option<Air2Scalar> {
        Self::scalar(car).map(|s| Air2Scalar {
            kernel_order: Some(Self::lanes(Portable, &[*car; LANES]).0),
            ..s
        })
    }
    fn rest_scalar(s: &Air2Scalar) -> f64 {
        s.spring.rest_bag_mass_kg()
    }
    #[inline(always)]
    fn force_scalar(s: &Air2Scalar, travel_m: f64, m_b: &f64) -> (f64, f64) {
        match &s.kernel_order {
            None => {
                let (force_n, flow_kg_s) = s.spring.force_and_flow(travel_m, *m_b);
                (force_n, -flow_kg_s)
            }
            Some(l) => {
                let (f, dm) = l.force(Portable, [travel_m; LANES], [*m_b; LANES]);
                (f[0], dm[0])
            }
        }
    }
    #[inline(always)]
    fn in_stroke_scalar(s: &Air2Scalar, travel_m: f64) -> bool {
        travel_m >= s.min_travel_m && travel_m <= s.max_travel_m
    }
    fn state_ok_scalar(s: &Air2Scalar, m_b: &f64) -> bool {
        *m_b > 0.0 && *m_b < s.spring.total_mass_kg()
    }
    /// The quasi-static stiffness, the pressures equalised: the lumped `air` spring's
    /// `k_air(0)` at the same `P0, V0, n` (what the LQR design uses, docs/design.md).
    fn rest_stiffness_n_per_m(car: &CarParams) -> f64 {
        Air2Spring::of(car).lumped().stiffness_n_per_m(0.0)
    }
    /// The bag alone's largest stiffness over the stroke (its high-frequency limit,
    /// above the lumped spring's): 101 samples.
    fn max_stiffness_n_per_m(car: &CarParams) -> f64 {
        let s = Air2Spring::of(car);
        let Some((lo, hi)) = s.stroke_m() else {
            return 0.0;
        };
        let bag = s.bag_alone();
        (0..=100)
            .map(|i| bag.stiffness_n_per_m(lo + (hi - lo) * f64::from(i) / 100.0))
            .fold(0.0, f64::max)
    }
}
