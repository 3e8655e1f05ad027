//! The binomial-series power against `f64::powf` over its whole domain.

use quarter_sweep_model::{
    eval_series, in_series_domain, pow_near_one, BinomialSeries, SERIES_EXPONENT_MAX, SERIES_X_MAX,
    SERIES_X_MIN,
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

/// Exponents across the polytropic range (spec: 1 <= n <= 1.67), both signs: the kernel
/// uses `-n`.
const EXPONENTS: [f64; 12] = [
    1.0, 1.1, 1.2, 1.381, 1.4, 1.67, -1.0, -1.1, -1.2, -1.381, -1.4, -1.67,
];

#[test]
fn pow_is_within_4_ulp_of_powf_over_its_domain() {
    assert_eq!(SERIES_EXPONENT_MAX, 1.67);
    let mut worst = 0;
    for e in EXPONENTS {
        for r in samples(1.0 + SERIES_X_MIN, 1.0 + SERIES_X_MAX)
            .into_iter()
            .step_by(3)
        {
            worst = worst.max(ulps(pow_near_one(r, e), r.powf(e)));
        }
    }
    assert!(worst <= 4, "max error {worst} ulp");
}

#[test]
fn pow_is_exact_at_one_and_follows_integer_powers() {
    for e in EXPONENTS {
        assert_eq!(pow_near_one(1.0, e), 1.0);
    }
    // (1 + x)^1 and (1 + x)^-1: the series of exponent 1 has a single term.
    let one = BinomialSeries::new(1.0);
    assert_eq!(&one.coeffs[..2], &[1.0, 0.0]);
    for x in [-0.07, -0.01, 0.03, 0.08] {
        let got = BinomialSeries::new(-1.0).eval(x);
        assert!(ulps(got, 1.0 / (1.0 + x)) <= 4, "x {x}: {got}");
    }
}

#[test]
fn the_kernels_volume_ratio_agrees_with_powf_of_the_quotient() {
    // The kernel forms x = V / V0 - 1 as fma(V, 1 / V0, -1) and takes (1 + x)^(-n) for
    // (V0 / V)^n: the rounding of 1 / V0 adds under one ulp.
    for n in [1.0, 1.381, 1.67] {
        let series = BinomialSeries::new(-n);
        let v0: f64 = 0.095;
        for r in samples(1.0 + SERIES_X_MIN, 1.0 + SERIES_X_MAX)
            .into_iter()
            .step_by(97)
        {
            let volume = v0 * r;
            let x = volume.mul_add(1.0 / v0, -1.0);
            assert!(
                in_series_domain(x)
                    || (x - SERIES_X_MIN).abs() < 1e-15
                    || (x - SERIES_X_MAX).abs() < 1e-15
            );
            let want = (v0 / volume).powf(n);
            let got = series.eval(x);
            assert!(
                ((got - want) / want).abs() < 1e-15,
                "r {r} n {n}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn the_domain_rejects_nan_and_the_outside() {
    assert!(!in_series_domain(f64::NAN));
    assert!(!in_series_domain(SERIES_X_MAX + 1e-9));
    assert!(!in_series_domain(SERIES_X_MIN - 1e-9));
    assert!(in_series_domain(0.0));
    // The valid stroke keeps V0/V within about 0.93-1.07 (README, Models): inside.
    assert!(in_series_domain(1.0 / 0.93 - 1.0) && in_series_domain(1.0 / 1.07 - 1.0));
}

#[test]
fn eval_series_is_the_series_with_any_coefficient_source() {
    let s = BinomialSeries::new(-1.381);
    for x in [-0.05, 0.0, 0.04] {
        assert_eq!(
            eval_series(x, |k| s.coeffs[k]).to_bits(),
            s.eval(x).to_bits()
        );
    }
}
