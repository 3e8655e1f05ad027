//! Air spring: static force, analytic stiffness against a finite difference, stroke.

use quarter_sweep_model::{AirSpring, AirSpringParams};

fn seed_spring() -> AirSpring {
    AirSpring::new(AirSpringParams::default())
}

#[test]
fn deviation_force_is_zero_at_equilibrium() {
    let s = seed_spring();
    assert_eq!(s.spring_force_n(0.0), 0.0);
    // V(0) = V0 exactly, so P(0) = P0 (bag-plus-reservoir volume, docs/design.md section 1).
    assert!((s.volume_m3(0.0) - 0.095).abs() < 1e-15);
    assert!((s.pressure_pa(0.0) - 0.7e6).abs() < 1e-6);
    // F_air(0) = (P0 - Pa) A_e(0) = 0.6e6 * 0.0451 = 27060 N (seed eq. 4 and eq. 5 at 0).
    assert!((s.static_force_n() - 27_060.0).abs() < 1e-6);
}

#[test]
fn analytic_stiffness_matches_central_difference_over_stroke() {
    for p0_pa in [0.4e6, 0.7e6, 0.9e6] {
        let s = AirSpring::new(AirSpringParams {
            p0_pa,
            ..AirSpringParams::default()
        });
        let (lo, hi) = s.stroke_m().expect("valid stroke");
        let k0 = s.stiffness_n_per_m(0.0);
        let h = 1e-6;
        let n = 400;
        for i in 0..=n {
            let dh = lo + (hi - lo) * i as f64 / n as f64;
            let fd = (s.force_n(dh + h) - s.force_n(dh - h)) / (2.0 * h);
            let k = s.stiffness_n_per_m(dh);
            // Relative to |k|, but not below 1 % of k(0): k -> 0 at the stroke edges.
            let scale = k.abs().max(0.01 * k0);
            assert!(
                ((k - fd) / scale).abs() < 1e-6,
                "p0 {p0_pa}: dh {dh}: analytic {k} vs finite difference {fd}"
            );
        }
    }
}

#[test]
fn linearised_stiffness_is_close_to_seed_linear_spring() {
    // docs/design.md section 1: about 21.96 kN/m, close to the seed's k_s = 23.39 kN/m.
    let k0 = seed_spring().stiffness_n_per_m(0.0);
    assert!((21_500.0..=22_500.0).contains(&k0), "k_air(0) = {k0}");
}

#[test]
fn stroke_is_where_stiffness_is_positive() {
    let s = seed_spring();
    let (lo, hi) = s.stroke_m().unwrap();
    // docs/design.md section 1: about -0.12 m < dh < +0.09 m.
    assert!((-0.13..-0.11).contains(&lo), "lower edge {lo}");
    assert!((0.08..0.10).contains(&hi), "upper edge {hi}");
    for dh in [lo + 1e-6, hi - 1e-6, 0.5 * lo, 0.5 * hi] {
        assert!(
            s.stiffness_n_per_m(dh) > 0.0,
            "k must be positive inside, dh {dh}"
        );
    }
    for dh in [lo - 1e-4, hi + 1e-4] {
        assert!(
            s.stiffness_n_per_m(dh) <= 0.0,
            "k must be <= 0 just outside, dh {dh}"
        );
    }
}

#[test]
fn no_stroke_when_unpressurised() {
    // P0 = Pa: no static force; the area term alone gives no positive stiffness at 0.
    let s = AirSpring::new(AirSpringParams {
        p0_pa: 0.1e6,
        ..AirSpringParams::default()
    });
    let k0 = s.stiffness_n_per_m(0.0);
    assert_eq!(s.stroke_m().is_some(), k0 > 0.0);
}

/// The stroke is remembered per thread by the spring's parameters: each spring keeps its
/// own, across more springs than the memo holds (when it starts over).
#[test]
fn the_remembered_stroke_is_each_spring_s_own() {
    use quarter_sweep_model::laws::STROKE_MEMO_SPRINGS;
    let spring = |p0_pa: f64| {
        AirSpring::new(AirSpringParams {
            p0_pa,
            ..AirSpringParams::default()
        })
    };
    let (a, b) = (spring(0.5e6), spring(0.9e6));
    let (first_a, first_b) = (a.stroke_m(), b.stroke_m());
    assert_ne!(first_a, first_b);
    // A fresh thread (an empty memo) searches again and finds the same.
    let fresh = std::thread::spawn(move || (a.stroke_m(), b.stroke_m()))
        .join()
        .unwrap();
    assert_eq!(fresh, (first_a, first_b));
    for i in 0..=STROKE_MEMO_SPRINGS {
        let s = spring(0.6e6 + i as f64);
        let stroke = s.stroke_m();
        assert!(stroke.is_some());
        if i % 1000 == 0 {
            assert_eq!(a.stroke_m(), first_a);
            assert_eq!(b.stroke_m(), first_b);
            assert_eq!(s.stroke_m(), stroke);
        }
    }
    assert_eq!((a.stroke_m(), b.stroke_m()), (first_a, first_b));
}
