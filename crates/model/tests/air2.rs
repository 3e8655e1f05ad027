//! The `air2` spring's pieces against closed forms: the orifice law's continuity, sign and
//! symmetry; the closed valve's stiffness at rest; the linearisation's limits.

use quarter_sweep_model::laws::{
    choked_ratio, flow_function, flow_ratio_function, orifice_mass_flow_kg_s, Air2Spring, GAMMA,
    LINEAR_RATIO,
};
use quarter_sweep_model::{effective_area_m2, effective_area_slope_m, CarParams, Param};

mod flow_law {
    use super::*;

    #[test]
    fn the_choking_ratio_is_the_maximum_of_the_flow_function() {
        // r* = (2 / 2.4)^3.5 = 0.528281788... (the textbook value for gamma = 1.4).
        let r_star = choked_ratio();
        assert!((r_star - 0.528_281_787_717_174).abs() < 1e-15, "{r_star}");
        let h = 1e-6;
        let slope = (flow_function(r_star + h) - flow_function(r_star - h)) / (2.0 * h);
        assert!(slope.abs() < 1e-6, "d phi / dr at r* = {slope}");
        assert!(flow_function(r_star) > flow_function(r_star + 0.01));
        assert!(flow_function(r_star) > flow_function(r_star - 0.01));
    }

    #[test]
    fn it_is_continuous_with_a_continuous_slope_at_the_choking_ratio() {
        let r_star = choked_ratio();
        let e = 1e-9;
        let (below, above) = (
            flow_ratio_function(r_star - e),
            flow_ratio_function(r_star + e),
        );
        assert!((below - above).abs() < 1e-12, "{below} vs {above}");
        // Choked: flat. Just above: the slope of phi, which is zero at its maximum.
        let h = 1e-5;
        let slope_below =
            (flow_ratio_function(r_star - h) - flow_ratio_function(r_star - 2.0 * h)) / h;
        let slope_above =
            (flow_ratio_function(r_star + 2.0 * h) - flow_ratio_function(r_star + h)) / h;
        assert_eq!(slope_below, 0.0);
        assert!(slope_above.abs() < 1e-4, "{slope_above}");
    }

    #[test]
    fn it_is_continuous_at_the_start_of_the_linear_region_and_zero_at_equal_pressures() {
        let e = 1e-12;
        let (below, above) = (
            flow_ratio_function(LINEAR_RATIO - e),
            flow_ratio_function(LINEAR_RATIO + e),
        );
        assert!((below - above).abs() < 1e-9, "{below} vs {above}");
        assert_eq!(flow_ratio_function(1.0), 0.0);
        // Linear in 1 - r above 0.995: psi(0.9975) is half of psi(0.995).
        let half = flow_ratio_function(0.9975) / flow_ratio_function(LINEAR_RATIO);
        assert!((half - 0.5).abs() < 1e-12, "{half}");
        // And the textbook value at r = 0.995 (gamma = 1.4): sqrt(r^(10/7) - r^(12/7)).
        let r: f64 = 0.995;
        let phi = (r.powf(10.0 / 7.0) - r.powf(12.0 / 7.0)).sqrt();
        assert!((flow_function(LINEAR_RATIO) - phi).abs() < 1e-15);
        assert_eq!(GAMMA, 1.4);
    }

    #[test]
    fn the_mass_flow_is_odd_in_the_pressure_difference_and_zero_at_equal_pressures() {
        let k = 2.0e-4;
        let (rho_b, rho_r) = (8.2, 8.4);
        assert_eq!(orifice_mass_flow_kg_s(k, (7e5, rho_b), (7e5, rho_r)), 0.0);
        for (p_b, p_r) in [
            (7.1e5, 7e5),
            (9e5, 7e5),
            (3e5, 7e5),
            (7e5, 7.0001e5),
            (1e6, 1e5),
        ] {
            let forward = orifice_mass_flow_kg_s(k, (p_b, rho_b), (p_r, rho_r));
            let back = orifice_mass_flow_kg_s(k, (p_r, rho_r), (p_b, rho_b));
            assert_eq!(forward, -back, "{p_b} {p_r}");
            assert_eq!(forward > 0.0, p_b > p_r, "flows from high to low pressure");
        }
        // The ISO 6358 form by hand, unchoked: Cd A p_u sqrt(2 gamma / ((gamma - 1) R T_u)) phi.
        let (p_u, rho_u, p_d) = (8e5, 9.0, 7e5);
        let t_u = p_u / (rho_u * 287.05);
        let by_hand = (k / 7f64.sqrt())
            * p_u
            * (2.0 * 1.4 / (0.4 * 287.05 * t_u)).sqrt()
            * flow_function(p_d / p_u);
        let ours = orifice_mass_flow_kg_s(k, (p_u, rho_u), (p_d, 1.0));
        assert!(
            (ours - by_hand).abs() < 1e-12 * by_hand,
            "{ours} vs {by_hand}"
        );
        // Choked: independent of the downstream pressure.
        let a = orifice_mass_flow_kg_s(k, (1e6, 10.0), (2e5, 1.0));
        let b = orifice_mass_flow_kg_s(k, (1e6, 10.0), (4e5, 1.0));
        assert_eq!(a, b);
    }
}

mod closed_valve {
    use super::*;

    #[test]
    fn its_stiffness_at_rest_is_the_bag_alone_closed_form() {
        let car = CarParams::default().with(Param::OrificeDiameter, 0.0);
        let s = Air2Spring::of(&car);
        assert_eq!(s.flow_coefficient_m2, 0.0);
        // k(0) = n P0 A_e(0) (A_e(0) - h0 A_e'(0)) / V_b(0) + (P0 - Pa) A_e'(0), the bag
        // alone's polytropic spring (issue 14), with V_b(0) = A_e(0) h0.
        let (n, p0, pa, h0) = (
            car[Param::PolytropicN],
            car[Param::P0],
            car[Param::Pa],
            car[Param::H0],
        );
        let (ae, dae) = (effective_area_m2(0.0), effective_area_slope_m(0.0));
        let closed_form = n * p0 * ae * (ae - h0 * dae) / (ae * h0) + (p0 - pa) * dae;
        // The spring force's central difference in travel with the bag's mass held (no
        // flow through a closed valve).
        let m_b = s.rest_bag_mass_kg();
        let h = 1e-6;
        let fd = (s.spring_force_n(h, m_b) - s.spring_force_n(-h, m_b)) / (2.0 * h);
        assert!(
            (fd - closed_form).abs() < 1e-6 * closed_form,
            "{fd} vs {closed_form}"
        );
        let lin = s.linearised();
        assert!((lin.bag_stiffness_n_per_m - closed_form).abs() < 1e-6 * closed_form);
        assert_eq!(
            lin.dynamic_stiffness_n_per_m(0.0),
            (lin.bag_stiffness_n_per_m, 0.0)
        );
        assert_eq!(s.mass_flow_kg_s(0.05, m_b), 0.0);
    }
}

mod linearisation {
    use super::*;

    #[test]
    fn its_limits_are_the_lumped_spring_and_the_bag_alone() {
        let s = Air2Spring::of(&CarParams::default());
        let lin = s.linearised();
        let lumped = s.lumped().stiffness_n_per_m(0.0);
        let (re0, im0) = lin.dynamic_stiffness_n_per_m(1e-9);
        assert!((re0 - lumped).abs() < 1e-6 * lumped, "{re0} vs {lumped}");
        assert!(im0.abs() < 1e-9 * lumped, "{im0}");
        let (re_inf, _) = lin.dynamic_stiffness_n_per_m(1e9);
        assert!((re_inf - lin.bag_stiffness_n_per_m).abs() < 1e-6 * re_inf);
        // The loss angle peaks at the geometric mean of the two corner frequencies.
        let loss = |w: f64| {
            let (re, im) = lin.dynamic_stiffness_n_per_m(w);
            im.atan2(re)
        };
        let a = lin.orifice_rate_1_s();
        let peak = a * (lin.static_stiffness_n_per_m() / lin.bag_stiffness_n_per_m).sqrt();
        assert!(loss(peak) > loss(0.9 * peak) && loss(peak) > loss(1.1 * peak));
    }

    #[test]
    fn the_orifice_conductance_is_the_flow_law_s_slope_at_rest() {
        let s = Air2Spring::of(&CarParams::default());
        let lin = s.linearised();
        let m_b = s.rest_bag_mass_kg();
        // A tiny mass shift: d mdot / d m_b = G d(p_b - p_r)/d m_b.
        let dm = 1e-9 * m_b;
        let slope =
            (s.mass_flow_kg_s(0.0, m_b + dm) - s.mass_flow_kg_s(0.0, m_b - dm)) / (2.0 * dm);
        let want = lin.orifice_rate_1_s();
        assert!((slope - want).abs() < 1e-5 * want, "{slope} vs {want}");
        // Mass is shared, not made: the two chambers hold M at any split.
        let [(_, rho_b), (_, rho_r)] = s.chambers(0.03, 0.9 * m_b);
        let total = rho_b * s.bag_volume_m3(0.03) + rho_r * s.reservoir_volume_m3();
        assert!((total - s.total_mass_kg()).abs() < 1e-15 * total.max(1.0));
    }
}

mod kernel_flow {
    use super::*;
    use quarter_sweep_model::laws::{Air2, ExponentSeries, GammaRanges, SpringLaw};

    /// The ranges of the kernel's density ratio `q = rho_d / rho_u` reach down past the
    /// choking ratio (in `q`, `r*^(1/n) >= r*` for `n >= 1`) and up to 1, each within the
    /// binomial series' domain about its centre.
    #[test]
    fn the_density_ratio_ranges_cover_the_unchoked_flow() {
        let g = GammaRanges::new();
        assert!(g.centres[0] * (1.0 - 0.075) <= choked_ratio(), "{g:?}");
        assert!((g.centres[3] * 1.0875 - 1.0).abs() < 1e-15, "{g:?}");
        for k in 0..3 {
            // Each range starts where the one below ends.
            assert!((g.edges[k] - g.centres[k] * 1.0875).abs() < 1e-15, "{g:?}");
        }
        for n in [1.0, 1.381, 1.67] {
            let s = ExponentSeries::new(n);
            assert!(
                s.choked_q >= choked_ratio() && s.choked_q < g.edges[2],
                "{s:?}"
            );
            assert!(
                s.linear_q >= LINEAR_RATIO && s.linear_q > g.edges[2],
                "{s:?}"
            );
            // The memo gives what it would compute.
            assert_eq!(ExponentSeries::cached(n), s);
            assert_eq!(ExponentSeries::cached(n), s);
        }
    }

    /// The kernel's mass flow (series for every power) equals the scalar law's (`powf`)
    /// at pressure ratios from 0.03 to 1 either way, for the smallest, the default and the
    /// largest polytropic exponent: choked, through all four ranges of `q`, and linear.
    #[test]
    fn the_kernel_s_flow_is_the_orifice_law_at_every_pressure_ratio() {
        for n in [1.0, 1.381, 1.67] {
            let car = CarParams::default().with(Param::PolytropicN, n);
            let kernel = Air2::scalar_kernel_order(&car).unwrap();
            let reference = Air2::scalar(&car).unwrap();
            let s = Air2Spring::of(&car);
            let total = s.total_mass_kg();
            let mut lowest = 1.0f64;
            let mut flows = Vec::new();
            for i in 1..4000 {
                let m_b = total * f64::from(i) / 4000.0;
                let [(p_b, _), (p_r, _)] = s.chambers(0.0, m_b);
                lowest = lowest.min(p_b.min(p_r) / p_b.max(p_r));
                let (_, got) = Air2::force_scalar(&kernel, 0.0, &m_b);
                let (_, want) = Air2::force_scalar(&reference, 0.0, &m_b);
                flows.push((got, want));
            }
            assert!(lowest < 0.05, "ratios down to {lowest}");
            // Against the largest flow (the choked one): near equal pressures the flow is
            // proportional to 1 - r, where the pressures' last-bit differences (series
            // against powf) are amplified by 1 / (1 - r), a cancellation the formula has
            // either way.
            let scale = flows.iter().map(|f| f.1.abs()).fold(0.0, f64::max);
            let worst = flows
                .iter()
                .map(|(g, w)| (g - w).abs() / scale)
                .fold(0.0, f64::max);
            // Measured 2026-12-24 with Phi_n of the density ratio: 9.9e-16, 7.2e-16 and
            // 5.0e-16 at n = 1, 1.381, 1.67 (5.2e-16 at 1.381 with G of the pressure
            // ratio before).
            assert!(
                worst < 1e-14,
                "n = {n}: worst difference {worst:e} of the choked flow"
            );
        }
    }
}

mod kernel_series {
    use quarter_sweep_model::laws::{
        chamber_series, choked_ratio, flow_function, flow_series, flow_series_coeffs,
        linear_series, GammaRanges, GAMMA, LINEAR_RATIO, LINEAR_X_MAX, LINEAR_X_MIN,
    };
    use quarter_sweep_model::{SERIES_X_MAX, SERIES_X_MIN};

    /// Relative difference, in units of the double epsilon.
    fn eps_off(got: f64, want: f64) -> f64 {
        ((got - want) / want).abs() / f64::EPSILON
    }

    /// The worst relative difference of `series(exponent, x)` from `reference(x)` over a
    /// grid of `x` in `[lo, hi]`.
    fn worst(
        series: impl Fn(f64, f64) -> f64,
        reference: impl Fn(f64) -> f64,
        exponent: f64,
        lo: f64,
        hi: f64,
    ) -> f64 {
        (0..=40_000)
            .map(|i| lo + (hi - lo) * f64::from(i) / 40_000.0)
            .map(|x| eps_off(series(exponent, x), reference(x)))
            .fold(0.0, f64::max)
    }

    /// `(1 - q^n) / (1 - q)` without cancellation: `-expm1(n ln q) / (1 - q)`, `1 - q`
    /// exact near 1.
    fn linear_reference(n: f64, q: f64) -> f64 {
        -(n * q.ln()).exp_m1() / (1.0 - q)
    }

    /// The kernel's economised power series (10 terms for `(1 + x)^n` and for the
    /// upstream chamber's `(1 + x)^(n/2)`) stay within 2.5 epsilons (relative) of `powf`
    /// over their domain, and the linear region's 5 terms of `(1 - q^n) / (1 - q)` within
    /// 4 of its reference: their truncation (below 1e-17) is under the rounding.
    #[test]
    fn the_air2_series_are_powf_to_a_few_rounding_errors() {
        for n in [1.0, 1.1, 1.2, 1.381, 1.4, 1.5, 1.67] {
            let power = |e: f64| move |x: f64| (1.0 + x).powf(e);
            let w = worst(chamber_series, power(n), n, SERIES_X_MIN, SERIES_X_MAX);
            let half = worst(
                chamber_series,
                power(0.5 * n),
                0.5 * n,
                SERIES_X_MIN,
                SERIES_X_MAX,
            );
            let lin = worst(
                |n, x| linear_series(n, 1.0 + x),
                |x| linear_reference(n, 1.0 + x),
                n,
                LINEAR_X_MIN,
                -1e-9,
            );
            // Measured (2026-12-24) at most 2.00 epsilons for the powers: two roundings of
            // the result, of the leading `1 + x A(x)` and of the sum with the tail
            // (`series_power`), and powf's own. (With Estrin's scheme and a last `fma`, one
            // rounding, 1.0: 9 terms then gave 1.85; the 1 folded into Estrin's first
            // pair, 2.8.)
            assert!(w < 2.5, "(1 + x)^n, n = {n}: {w} epsilons");
            assert!(half < 2.5, "(1 + x)^(n/2), n = {n}: {half} epsilons");
            // Measured at most 2.67 (n = 1.5; the half powers 1.00): the reference's own
            // three roundings (ln, expm1, the division) are most of it.
            assert!(lin < 4.0, "(1 - q^n) / (1 - q), n = {n}: {lin} epsilons");
        }
        // The linear region's domain is the kernel's: 0.995^(1/n) - 1 for n >= 1 and a
        // rounding above 1.
        const { assert!(LINEAR_X_MIN < LINEAR_RATIO - 1.0 && LINEAR_X_MAX > 0.0) };
    }

    /// The truncation matters where it should: the linear region's short series is not
    /// accurate over the top range of `q` (so the kernel must not take it there).
    #[test]
    fn the_linear_series_is_short_only_in_the_linear_region() {
        let w = worst(
            |n, x| linear_series(n, 1.0 + x),
            |x| linear_reference(1.4, 1.0 + x),
            1.4,
            SERIES_X_MIN,
            -0.01,
        );
        // Measured 4.8e7 epsilons (2026-12-24).
        assert!(w > 100.0, "{w} epsilons");
    }

    /// `Phi_n(q) = psi(q^n) / sqrt(1 - q)` without the textbook form's cancellation as
    /// `q -> 1`: `q^(na) - q^(nb) = q^(na) (1 - q^(n (b - a)))`, `a = 2 / gamma`, `b =
    /// (gamma + 1) / gamma`, and `1 - q^(n (b - a)) = -expm1(n (b - a) ln q)`; `1 - q` is
    /// exact for `q` in `[0.5, 1]`.
    fn phi_reference(n: f64, q: f64) -> f64 {
        let a = 2.0 / GAMMA;
        let b = (GAMMA + 1.0) / GAMMA;
        (q.powf(n * a) * -(n * (b - a) * q.ln()).exp_m1() / (1.0 - q)).sqrt()
    }

    /// The orifice's series (the kernel's `Phi_n`, range by range) is the flow function:
    /// within a few roundings of [`phi_reference`] from the choking to the linear ratio,
    /// and that reference is `phi(q^n) / sqrt(1 - q)` of the scalar law.
    #[test]
    fn the_orifice_series_is_the_flow_function() {
        for n in [1.0, 1.381, 1.67] {
            let (q_star, q_lin) = (choked_ratio().powf(1.0 / n), LINEAR_RATIO.powf(1.0 / n));
            let qs = (0..=40_000).map(|i| q_star + (q_lin - q_star) * f64::from(i) / 40_000.0);
            let mut worst = 0.0f64;
            for q in qs {
                worst = worst.max(eps_off(flow_series(n, q), phi_reference(n, q)));
                let textbook = flow_function(q.powf(n)) / (1.0 - q).sqrt();
                // The textbook form loses up to 2e-14 to its subtraction near 0.995.
                assert!(
                    ((phi_reference(n, q) - textbook) / textbook).abs() < 1e-13,
                    "n = {n}, q = {q}"
                );
            }
            // Measured 2026-12-24: 4.0, 4.7 and 5.1 epsilons at n = 1, 1.381, 1.67 (4.0
            // for G of the pressure ratio before): the roundings of the reference and the
            // series, and the economised degree 9's 1 epsilon.
            assert!(worst < 8.0, "Phi_{n} on [q*, q_lin]: {worst} epsilons");
        }
    }

    /// Each range's series starts at `Phi_n(c)` and follows the shape of `Phi_n`: its
    /// slope at the centre against a central difference of the reference.
    #[test]
    fn the_orifice_coefficients_are_phi_and_its_slope_at_each_centre() {
        for n in [1.0, 1.381, 1.67] {
            for c in GammaRanges::new().centres {
                let g = flow_series_coeffs(n, c);
                // Measured 2026-12-24 at most 5.2 epsilons (n = 1.381, the lowest centre):
                // the reference's roundings, and the economisation moves the constant term
                // by its Chebyshev tail.
                let off = eps_off(g[0], phi_reference(n, c));
                assert!(off < 8.0, "n = {n}: Phi({c}) = {} ({off} epsilons)", g[0]);
                // dPhi/dx = c dPhi/dq; h = 1e-5 leaves a truncation near 1e-10.
                let h = 1e-5;
                let slope = c * (phi_reference(n, c + h) - phi_reference(n, c - h)) / (2.0 * h);
                assert!(
                    ((g[1] - slope) / slope).abs() < 1e-8,
                    "n = {n}, c = {c}: {} against {slope}",
                    g[1]
                );
            }
        }
        // gamma enters as 1.4.
        assert_eq!(GAMMA, 1.4);
    }
}
