//! The short series of the `air2` kernel ([`super::Air2`]): the chambers' polytropic
//! powers `(1 + x)^n` as binomial series about rest, and the orifice law's analytic part
//! `G(r)` as Taylor series about the centres of four ranges of the pressure ratio, each
//! economised on its domain ([`economise`]: the Chebyshev truncation of the long series,
//! full double accuracy for 3-4 terms fewer), so that a stage needs one square root and
//! no `powf` (which stays the fallback of a lane outside the series' domain). The scalar
//! forms (`chamber_series`, `orifice_series`, ...) give the lanes' bits on one value, for
//! the accuracy tests.
//!
//! ```
//! use quarter_sweep_model::laws::{chamber_series, orifice_series, GammaRanges};
//!
//! // (1 + x)^1.4 at 5 % compression, against powf.
//! assert!((chamber_series(1.4, 0.05) - 1.05_f64.powf(1.4)).abs() < 1e-15);
//! // The ranges cover the pressure ratio from choking to 1.
//! let ranges = GammaRanges::new();
//! assert!(ranges.centres.windows(2).all(|c| c[0] < c[1]));
//! assert!(orifice_series(0.9).is_finite());
//! ```

use super::air2::GAMMA;
use crate::fastmath::{economise, estrin2, estrin3, estrin_lanes, SERIES_X_MAX, SERIES_X_MIN};
use crate::lanes::LANES;
use crate::simd::{Portable, Wide};

/// Four ranges of the pressure ratio that cover `[r*, 1]`, each `[c (1 + SERIES_X_MIN),
/// c (1 + SERIES_X_MAX)]` about its centre `c`, the top one ending at 1: on range `k`,
/// `x = r / c_k - 1` is inside the series' domain, where the orifice's
/// [`orifice_series_coeffs`] about `c_k` hold (the powers of `r` have the same domain).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GammaRanges {
    /// The centres `c_0 < ... < c_3`.
    pub centres: [f64; 4],
    /// The lower edges of ranges 1-3 (range 0 takes everything below).
    pub edges: [f64; 3],
}

impl GammaRanges {
    /// The ranges, built down from 1.
    pub fn new() -> Self {
        let mut centres = [0.0; 4];
        let mut upper = 1.0;
        for k in (0..4).rev() {
            centres[k] = upper / (1.0 + SERIES_X_MAX);
            upper = centres[k] * (1.0 + SERIES_X_MIN);
        }
        let edges = [1, 2, 3].map(|k| centres[k] * (1.0 + SERIES_X_MIN));
        Self { centres, edges }
    }
}

impl Default for GammaRanges {
    fn default() -> Self {
        Self::new()
    }
}

/// Coefficients of the chambers' polynomial `P` in `(1 + x)^e = 1 + x P(x)`: 10 over the
/// whole domain `[SERIES_X_MIN, SERIES_X_MAX]`, economised ([`economise`]) from the
/// binomial series, whose truncation after 10 terms would leave 3e-15 at the domain's
/// ends (13 terms for 1e-18); economised, 10 leave 3e-18 (mpmath's Chebyshev fit of
/// degree 9 to `((1 + x)^e - 1) / x` on the domain, times |x|: 3.1e-18 at `e = 1.4`,
/// 1.9e-18 at 1.67; 9 terms would leave 1e-16, measured 1.85 epsilons with the rounding
/// against 1.0 for 10). 7 for the reservoir near its rest density (below 1e-18 for |x| <=
/// [`RESERVOIR_X_MAX`]; the Taylor series needed 8, and 6 economised gave 1.97 epsilons).
pub const CHAMBER_TERMS: usize = 10;
/// Terms of the reservoir's short series.
pub const RESERVOIR_TERMS: usize = 7;
/// The reservoir's density stays within 2 % of rest unless it is small: outside, the
/// chambers' series (or `powf`) takes over, lane by lane.
pub const RESERVOIR_X_MAX: f64 = 0.02;
/// Terms of the binomial and orifice Taylor series that [`economise`] shortens (their
/// truncation below 1e-25 on the domain).
const TAYLOR_TERMS: usize = 24;

/// The `N` coefficients of `P` in `(1 + x)^e = 1 + x P(x)` on `[lo, hi]`, economised
/// from the binomial series `P(x) = sum_k C(e, k + 1) x^k`.
pub fn power_coeffs<const N: usize>(exponent: f64, lo: f64, hi: f64) -> [f64; N] {
    let mut taylor = [0.0; TAYLOR_TERMS];
    let mut c = 1.0;
    for (k, out) in taylor.iter_mut().enumerate() {
        // C(e, k + 1) = C(e, k) (e - k) / (k + 1)
        c = c * (exponent - k as f64) / (k + 1) as f64;
        *out = c;
    }
    economise(&taylor, lo, hi)
}

/// The chambers' coefficients of `(1 + x)^e` over the series' domain.
pub fn chamber_coeffs(exponent: f64) -> [f64; CHAMBER_TERMS] {
    power_coeffs(exponent, SERIES_X_MIN, SERIES_X_MAX)
}

/// The reservoir's coefficients of `(1 + x)^e` for `|x| <=` [`RESERVOIR_X_MAX`].
pub fn reservoir_coeffs(exponent: f64) -> [f64; RESERVOIR_TERMS] {
    power_coeffs(exponent, -RESERVOIR_X_MAX, RESERVOIR_X_MAX)
}

/// `1 + x P(x)`, `P` the `N` coefficients `c` of one of the power series (5 to 12), as
/// `(1 + x A(x)) + x^5 B(x)`, `A` the first four terms and `B` the rest, each by Estrin's
/// scheme: the chain is one level shorter than Estrin's over all of `P` and a last `fma`
/// (four levels against five: the powers are on the stage's chain), for two roundings
/// instead of one, the leading `1 + x A` and its sum with the small tail `x^5 B`.
/// Measured 2026-12-24 against `powf`: at most 2.0 epsilons (one rounding gave 1.0;
/// folding the 1 into Estrin's first pair instead, as short, 2.8). (As two Horner chains
/// in `x^2`, fewer instructions and a longer chain, the kernel ran 1.25x slower, measured
/// with the reservoir's 8 terms.)
#[inline(always)]
pub(super) fn series_power<W: Wide, const N: usize>(w: W, c: &[W::V; N], x: W::V) -> W::V {
    const {
        assert!(
            N >= 5 && N <= 12,
            "the power series here take 5 to 12 terms"
        )
    };
    let x2 = w.mul(x, x);
    let x4 = w.mul(x2, x2);
    let x5 = w.mul(x4, x);
    // A: Estrin's block of the coefficients 0-3; B: the block of 4-11 (its missing upper
    // parts left out, as in `estrin_lanes`).
    let lo = estrin2(w, c, 0, [x, x2]);
    let hi = estrin3(w, c, 4, [x, x2, x4]);
    w.fma(x5, hi, w.fma(x, lo, w.splat(1.0)))
}

/// [`series_power`] on one value: the lanes' bits.
fn series_value<const N: usize>(c: &[f64; N], x: f64) -> f64 {
    series_power(Portable, &c.map(|c| [c; LANES]), [x; LANES])[0]
}

/// Coefficients of the orifice's polynomial: degree 9, economised from the Taylor series
/// (below 2e-16 relative over the domain, mpmath's Chebyshev fit of degree 9 to `G` about
/// the top centre; the Taylor series would need degree 13 for 7e-17, 9 leaves 3e-12).
pub const ORIFICE_TERMS: usize = 10;

/// The coefficients in `x = r / c - 1` about `r = c` of the analytic part of the
/// orifice law, `G(r) = phi(r) / sqrt(1 - r) = sqrt((r^(2/gamma) - r^((gamma+1)/gamma))
/// / (1 - r))`: the singular `sqrt(1 - r)` is left to the kernel's one square root.
///
/// The numerator's binomial series `N(x)` vanishes at `r = 1`, `x0 = (1 - c) / c`, so
/// `N = (x0 - x) Q` with `Q_k = x0 Q_{k+1} - N_{k+1}`, taken downward from 400 terms (each
/// step scales the error by `x0 < 1`; upward, it would grow by `1 / x0`); `G^2 = Q / c`
/// and `G` by the series' square root. `G` is analytic on the disc `|x| < 1` (its nearest
/// singularity is `r = 0`), so the truncation falls like that of the chambers' powers.
/// The Taylor series' first [`TAYLOR_TERMS`] are then economised ([`economise`]) on the
/// series' domain of `x`.
pub fn orifice_series_coeffs(centre: f64) -> [f64; ORIFICE_TERMS] {
    const K: usize = 400;
    let (a, b) = (2.0 / GAMMA, (GAMMA + 1.0) / GAMMA);
    let (ca, cb) = (centre.powf(a), centre.powf(b));
    // N_j = c^a C(a, j) - c^b C(b, j).
    let mut numerator = [0.0; K];
    let (mut binom_a, mut binom_b) = (1.0, 1.0);
    for (j, n) in numerator.iter_mut().enumerate() {
        *n = ca * binom_a - cb * binom_b;
        let (jf, next) = (j as f64, (j + 1) as f64);
        binom_a *= (a - jf) / next;
        binom_b *= (b - jf) / next;
    }
    let x0 = (1.0 - centre) / centre;
    let mut q = [0.0; K];
    for k in (0..K - 1).rev() {
        q[k] = x0 * q[k + 1] - numerator[k + 1];
    }
    let p: [f64; TAYLOR_TERMS] = std::array::from_fn(|k| q[k] / centre);
    let mut g = [0.0; TAYLOR_TERMS];
    g[0] = p[0].sqrt();
    for k in 1..TAYLOR_TERMS {
        let cross: f64 = (1..k).map(|j| g[j] * g[k - j]).sum();
        g[k] = (p[k] - cross) / (2.0 * g[0]);
    }
    economise(&g, SERIES_X_MIN, SERIES_X_MAX)
}

/// [`orifice_series_coeffs`] of the four ranges of [`GammaRanges`], computed once.
pub(super) fn orifice_table() -> &'static [[f64; ORIFICE_TERMS]; 4] {
    static TABLE: std::sync::OnceLock<[[f64; ORIFICE_TERMS]; 4]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| GammaRanges::new().centres.map(orifice_series_coeffs))
}

/// The orifice's polynomial with coefficients `c`, by Estrin's scheme.
#[inline(always)]
pub(super) fn orifice_poly<W: Wide>(w: W, c: &[W::V; ORIFICE_TERMS], x: W::V) -> W::V {
    estrin_lanes(w, c, x)
}

/// The kernel's `G(r)` ([`orifice_series_coeffs`]) for `r` in `[r*, 1]`, on the range
/// the kernel takes: the lanes' bits on one value (for tests of its accuracy).
pub fn orifice_series(r: f64) -> f64 {
    let ranges = GammaRanges::new();
    let k = ranges.edges.iter().filter(|e| r >= **e).count();
    let c = orifice_table()[k].map(|c| [c; LANES]);
    let x = r.mul_add(1.0 / ranges.centres[k], -1.0);
    orifice_poly(Portable, &c, [x; LANES])[0]
}

/// `(1 + x)^exponent` by the kernel's chamber series, for `x` in `[SERIES_X_MIN,
/// SERIES_X_MAX]`: the lanes' bits on one value (for tests of its accuracy).
pub fn chamber_series(exponent: f64, x: f64) -> f64 {
    series_value(&chamber_coeffs(exponent), x)
}

/// `(1 + x)^exponent` by the reservoir's short series, for `|x| <=`
/// [`RESERVOIR_X_MAX`]: the lanes' bits on one value.
pub fn reservoir_series(exponent: f64, x: f64) -> f64 {
    series_value(&reservoir_coeffs(exponent), x)
}

/// `pow` with `f64::powf(base, exponent(i))` in the lanes `out` (NaN stays NaN).
#[inline(always)]
pub(super) fn powf_lanes<W: Wide>(
    w: W,
    pow: W::V,
    out: W::M,
    base: W::V,
    exponent: impl Fn(usize) -> f64,
) -> W::V {
    let (out, b) = (w.bools(out), w.store(base));
    let mut p = w.store(pow);
    for i in 0..LANES {
        if out[i] {
            p[i] = b[i].powf(exponent(i));
        }
    }
    w.load(&p)
}
