//! Short, accurate `ln`, `exp` and `powf` for the air spring's `(V0/V)^n`.
//!
//! Inside the valid stroke `V0/V` stays within about 0.93-1.07, so the power needs only a
//! logarithm near 1 and an exponential of a small argument. Both are polynomials of plain
//! `+ - * /` (no table, no branch), so the compiler vectorises them across lanes and every
//! lane gets the same bits whatever the SIMD width. Outside the domain the caller falls
//! back to `f64::powf`. Accuracy (tested over the whole domain): within 4 ulp of `f64::ln`,
//! `f64::exp` and `f64::powf`.

/// Lower end of the ratio domain of [`ln_near_one`] and [`pow_near_one`] (the valid stroke
/// keeps `V0/V` within about 0.93-1.07).
pub const RATIO_MIN: f64 = 0.92;
/// Upper end of the ratio domain.
pub const RATIO_MAX: f64 = 1.08;
/// |y| bound of [`exp_small`] (n <= 1.67 times |ln 0.92| = 0.139).
pub const EXP_ARG_MAX: f64 = 0.14;

/// `ln(r)` for `r` in `[0.92, 1.08]`: `2 atanh(s)`, `s = (r - 1)/(r + 1)`, series to `s^13`.
#[inline(always)]
pub fn ln_near_one(r: f64) -> f64 {
    ln_ratio(r, 1.0)
}

/// `ln(a / b)` for `a / b` in `[0.92, 1.08]` with a single division:
/// `2 atanh(s)`, `s = (a - b) / (a + b)` (`a - b` is exact there, Sterbenz), series
/// `2 s (1 + s^2/3 + ... + s^12/13)`, truncation below 1e-19 for |s| <= 0.042. The tail
/// polynomial is evaluated by Estrin's scheme: short dependency chains vectorise better.
#[inline(always)]
pub fn ln_ratio(a: f64, b: f64) -> f64 {
    let s = (a - b) / (a + b);
    let u = s * s;
    let u2 = u * u;
    let e0 = 1.0 / 3.0 + (1.0 / 5.0) * u;
    let e1 = 1.0 / 7.0 + (1.0 / 9.0) * u;
    let e2 = 1.0 / 11.0 + (1.0 / 13.0) * u;
    let p = (e0 + e1 * u2) + e2 * (u2 * u2);
    let two_s = 2.0 * s;
    two_s + two_s * (u * p)
}

/// `exp(y)` for `|y| <= 0.14`: Taylor series to `y^10` (truncation below 1e-17), by
/// Estrin's scheme.
#[inline(always)]
pub fn exp_small(y: f64) -> f64 {
    const A: [f64; 11] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
    ];
    let y2 = y * y;
    let y4 = y2 * y2;
    // Terms from y^2 on (y^2 .. y^10 as 1/2 + y/6 + ... + y^8/10!), then 1 + y added last
    // to keep the rounding small.
    let q1 = A[2] + A[3] * y;
    let q2 = A[4] + A[5] * y;
    let q3 = A[6] + A[7] * y;
    let q4 = A[8] + A[9] * y;
    let r1 = q1 + q2 * y2;
    let r2 = q3 + q4 * y2;
    let tail = (r1 + r2 * y4) + A[10] * (y4 * y4);
    1.0 + (y + y2 * tail)
}

/// `r^n` for `r` in `[RATIO_MIN, RATIO_MAX]` and `n` in `[1, 1.67]`; use `f64::powf` outside.
#[inline(always)]
pub fn pow_near_one(r: f64, n: f64) -> f64 {
    exp_small(n * ln_near_one(r))
}

/// `(a / b)^n` for `a / b` in `[RATIO_MIN, RATIO_MAX]` and `n` in `[1, 1.67]`.
#[inline(always)]
pub fn pow_ratio(a: f64, b: f64, n: f64) -> f64 {
    exp_small(n * ln_ratio(a, b))
}

/// Whether `r` is inside the domain of [`pow_near_one`].
#[inline(always)]
pub fn in_pow_domain(r: f64) -> bool {
    (RATIO_MIN..=RATIO_MAX).contains(&r)
}

/// Whether `a / b` is inside the domain of [`pow_ratio`], without dividing:
/// `RATIO_MIN b <= a <= RATIO_MAX b` for `b > 0`.
#[inline(always)]
pub fn in_pow_domain_ratio(a: f64, b: f64) -> bool {
    b > 0.0 && a >= RATIO_MIN * b && a <= RATIO_MAX * b
}
