//! The short ln/exp/pow against the standard library over their whole domains.

use quarter_sweep_model::{
    exp_small, ln_near_one, ln_ratio, pow_near_one, pow_ratio, EXP_ARG_MAX, RATIO_MAX, RATIO_MIN,
};

/// Distance in units in the last place between two finite doubles of the same sign.
fn ulps(a: f64, b: f64) -> u64 {
    if a == b {
        return 0;
    }
    assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
    (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
}

/// Dense grid plus the ends and a pseudo-random scatter.
fn samples(lo: f64, hi: f64) -> Vec<f64> {
    let n = 200_000;
    let mut v: Vec<f64> = (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect();
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..200_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        v.push(lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64));
    }
    v.extend([lo, hi, 1.0, 1.0 + f64::EPSILON, 1.0 - f64::EPSILON / 2.0]);
    v.retain(|r| (lo..=hi).contains(r));
    v
}

#[test]
fn ln_is_within_4_ulp_over_its_domain() {
    let mut worst = 0;
    for r in samples(RATIO_MIN, RATIO_MAX) {
        if r == 1.0 {
            assert_eq!(ln_near_one(r), 0.0);
            continue;
        }
        worst = worst.max(ulps(ln_near_one(r), r.ln()));
    }
    assert!(worst <= 4, "max error {worst} ulp");
}

#[test]
fn ln_ratio_matches_ln_of_the_quotient() {
    // a / b is itself rounded (half an ulp of a number near 1), so compare absolutely:
    // what matters downstream is the absolute error of the exponent fed to exp.
    let mut worst: f64 = 0.0;
    for r in samples(RATIO_MIN, RATIO_MAX) {
        let (a, b) = (0.095, 0.095 / r);
        worst = worst.max((ln_ratio(a, b) - (a / b).ln()).abs());
    }
    assert!(
        worst <= 2.0 * f64::EPSILON,
        "worst absolute error {worst:e}"
    );
}

#[test]
fn exp_is_within_4_ulp_over_its_domain() {
    let mut worst = 0;
    for y in samples(-EXP_ARG_MAX, EXP_ARG_MAX) {
        worst = worst.max(ulps(exp_small(y), y.exp()));
    }
    assert!(worst <= 4, "max error {worst} ulp");
}

#[test]
fn pow_is_within_4_ulp_of_powf_over_its_domain() {
    let mut worst = 0;
    for n in [1.0, 1.2, 1.381, 1.4, 1.67] {
        for r in samples(RATIO_MIN, RATIO_MAX).into_iter().step_by(7) {
            worst = worst.max(ulps(pow_near_one(r, n), r.powf(n)));
        }
    }
    assert!(worst <= 4, "max error {worst} ulp");
}

#[test]
fn pow_ratio_agrees_with_powf_of_the_quotient() {
    for n in [1.0, 1.381, 1.67] {
        for r in samples(RATIO_MIN, RATIO_MAX).into_iter().step_by(97) {
            let (a, b) = (0.095, 0.095 / r);
            let want = (a / b).powf(n);
            let got = pow_ratio(a, b, n);
            assert!(
                ((got - want) / want).abs() < 1e-15,
                "r {r} n {n}: {got} vs {want}"
            );
        }
    }
}
