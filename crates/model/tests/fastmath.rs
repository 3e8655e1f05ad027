//! The binomial-series power against `f64::powf` over its whole domain.

use quarter_sweep_model::{
    economise, eval_series, in_series_domain, pow_near_one, BinomialSeries, SERIES_EXPONENT_MAX,
    SERIES_X_MAX, SERIES_X_MIN,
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

/// Chebyshev economisation ([`economise`]) against closed forms.
mod economisation {
    use super::economise;

    fn horner(c: &[f64], x: f64) -> f64 {
        c.iter().rev().fold(0.0, |s, c| s.mul_add(x, *c))
    }

    /// A polynomial of lower degree than the terms kept is its own economisation.
    #[test]
    fn a_short_polynomial_comes_back_unchanged() {
        let p = [0.5, -2.0, 3.0, 0.25, 0.0, 0.0, 0.0, 0.0];
        let e: [f64; 5] = economise(&p, -0.3, 0.2);
        for (got, want) in e.iter().zip(&p) {
            assert!((got - want).abs() < 1e-13, "{e:?}");
        }
    }

    /// `exp(x)` on `[-h, h]` from 20 Taylor terms cut to 7: the error is the Chebyshev
    /// series' first dropped term, about `h^7 / (7! 2^6)` (the economisation of `x^7`),
    /// the same sign-alternating size at the ends and inside, 64 times below the
    /// truncated Taylor series' `h^7 / 7!` at the ends.
    #[test]
    fn exp_is_economised_to_the_chebyshev_bound() {
        let taylor: Vec<f64> = (0..20)
            .scan(1.0, |f, k| {
                let t = *f;
                *f /= f64::from(k + 1);
                Some(t)
            })
            .collect();
        let h = 0.1;
        let e: [f64; 7] = economise(&taylor, -h, h);
        let bound = h.powi(7) / 5040.0 / 64.0;
        let worst = (0..=1000)
            .map(|i| -h + 2.0 * h * f64::from(i) / 1000.0)
            .map(|x| (horner(&e, x) - x.exp()).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 1.1 * bound && worst > 0.9 * bound,
            "{worst:e} against {bound:e}"
        );
        let taylor_end = (horner(&taylor[..7], h) - h.exp()).abs();
        assert!(taylor_end > 50.0 * worst, "{taylor_end:e}");
    }

    /// The interval need not be centred on 0: `1 / (1 - x)` on `[0.1, 0.3]` (its Taylor
    /// series about 0 converges there), against the closed form.
    #[test]
    fn an_off_centre_interval_is_economised_about_its_own_centre() {
        let taylor = [1.0; 40];
        let e: [f64; 12] = economise(&taylor, 0.1, 0.3);
        let worst = (0..=1000)
            .map(|i| 0.1 + 0.2 * f64::from(i) / 1000.0)
            .map(|x| (horner(&e, x) - 1.0 / (1.0 - x)).abs())
            .fold(0.0, f64::max);
        // The Chebyshev coefficients of 1/(1 - x) on [0.1, 0.3] fall as rho^-k, rho = 8
        // + sqrt(63) = 15.9 (the pole at 1 is 8 half-widths from the centre 0.2): after 12
        // terms about 2 rho^-12 / (1 - 0.2) = 9e-15 (measured 1.0e-14, 2026-12-24); the 40
        // Taylor terms themselves leave 0.3^40 = 1e-21.
        assert!(worst < 3e-14, "{worst:e}");
    }
}
