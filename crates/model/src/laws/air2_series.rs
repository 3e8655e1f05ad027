//! The short series of the `air2` kernel ([`super::Air2`]): the chambers' polytropic
//! powers `(1 + x)^e` as binomial series about rest, and the orifice law as a function of
//! the density ratio `q = rho_d / rho_u`, `Phi_n(q) = psi(q^n) / sqrt(1 - q)`, as Taylor
//! series about the centres of four ranges of `q`, each economised on its domain
//! ([`economise`]: the Chebyshev truncation of the long series, full double accuracy for
//! 3-4 terms fewer), so that a stage needs one square root and no `powf` (which stays the
//! fallback of a lane outside the series' domain). All of them depend on the polytropic
//! exponent `n`, so a chunk takes them per lane ([`ExponentSeries`], computed once per
//! exponent). The scalar forms (`chamber_series`, `flow_series`, ...) give the lanes' bits
//! on one value, for the accuracy tests.
//!
//! ```
//! use quarter_sweep_model::laws::{chamber_series, flow_series, GammaRanges};
//!
//! // (1 + x)^1.4 at 5 % compression, against powf.
//! assert!((chamber_series(1.4, 0.05) - 1.05_f64.powf(1.4)).abs() < 1e-15);
//! // The ranges cover the density ratio from choking to 1.
//! let ranges = GammaRanges::new();
//! assert!(ranges.centres.windows(2).all(|c| c[0] < c[1]));
//! assert!(flow_series(1.4, 0.9).is_finite());
//! ```

use super::air2::GAMMA;
use crate::fastmath::{economise, estrin2, estrin3, estrin_lanes, SERIES_X_MAX, SERIES_X_MIN};
use crate::lanes::LANES;
use crate::simd::{Portable, Wide};
use std::cell::RefCell;

/// Four ranges of the density ratio `q` that cover `[q*, 1]` (`q* = r*^(1/n)` at or above
/// the choking pressure ratio `r*` for `n >= 1`), each `[c (1 + SERIES_X_MIN), c (1 +
/// SERIES_X_MAX)]` about its centre `c`, the top one ending at 1: on range `k`, `x = q /
/// c_k - 1` is inside the series' domain, where the orifice's [`flow_series_coeffs`] about
/// `c_k` hold.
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
/// against 1.0 for 10). The same 10 serve the upstream chamber's `(1 + x)^(n/2)`.
pub const CHAMBER_TERMS: usize = 10;
/// Terms of the linear region's `(1 - q^n) / (1 - q)`, on `q - 1` in
/// [`LINEAR_X_MIN`]`..`[`LINEAR_X_MAX`].
pub const LINEAR_TERMS: usize = 5;
/// The linear region's `q - 1` reaches down to `0.995^(1/n) - 1 >= -0.005` (and a rounding
/// above 0).
pub const LINEAR_X_MIN: f64 = -0.0052;
/// See [`LINEAR_X_MIN`].
pub const LINEAR_X_MAX: f64 = 0.0002;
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

/// The linear region's `S_n(q) = (1 - q^n) / (1 - q)`: with `x = q - 1`, `(1 + x)^n = 1 +
/// x P(x)` gives `S_n = P(x)`, so these are [`power_coeffs`] on the region's `x`.
pub fn linear_coeffs(exponent: f64) -> [f64; LINEAR_TERMS] {
    power_coeffs(exponent, LINEAR_X_MIN, LINEAR_X_MAX)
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

/// The coefficients in `x = q / c - 1` about `q = c` of the analytic part of the orifice
/// law in the density ratio `q = rho_d / rho_u` (the pressure ratio is `r = q^n`):
/// `Phi_n(q) = psi(q^n) / sqrt(1 - q) = sqrt((q^(2n/gamma) - q^(n(gamma+1)/gamma)) / (1 -
/// q))`: the singular `sqrt(1 - q)` is left to the kernel's one square root. At `n = 1`
/// this is `G(r) = phi(r) / sqrt(1 - r)` of the pressure ratio.
///
/// The numerator's binomial series `N(x)` vanishes at `q = 1`, `x0 = (1 - c) / c`, so
/// `N = (x0 - x) Q` with `Q_k = x0 Q_{k+1} - N_{k+1}`, taken downward from where `x0`'s
/// powers have fallen below 1e-24 (each step scales the error by `x0 < 1`; upward, it
/// would grow by `1 / x0`); `Phi^2 = Q / c`
/// and `Phi` by the series' square root. `Phi` is analytic on the disc `|x| < 1` (its
/// nearest singularity is `q = 0`), so the truncation falls like that of the chambers'
/// powers. The Taylor series' first [`TAYLOR_TERMS`] are then economised ([`economise`])
/// on the series' domain of `x`.
pub fn flow_series_coeffs(exponent: f64, centre: f64) -> [f64; ORIFICE_TERMS] {
    const K: usize = 400;
    let (a, b) = (exponent * 2.0 / GAMMA, exponent * (GAMMA + 1.0) / GAMMA);
    let (ca, cb) = (centre.powf(a), centre.powf(b));
    let x0 = (1.0 - centre) / centre;
    // The downward recurrence forgets its start by x0 per term: x0^m below 1e-24 past the
    // Taylor terms taken (48 terms about the top centre, 234 about the lowest; a sweep
    // that gives every car its own exponent computes these per car).
    let len = (TAYLOR_TERMS + 1 + (-55.3 / x0.ln()).ceil() as usize).min(K);
    // N_j = c^a C(a, j) - c^b C(b, j).
    let mut numerator = [0.0; K];
    let (mut binom_a, mut binom_b) = (1.0, 1.0);
    for (j, n) in numerator[..len].iter_mut().enumerate() {
        *n = ca * binom_a - cb * binom_b;
        let (jf, next) = (j as f64, (j + 1) as f64);
        binom_a *= (a - jf) / next;
        binom_b *= (b - jf) / next;
    }
    let mut q = [0.0; K];
    for k in (0..len - 1).rev() {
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

/// Every series of one polytropic exponent `n` that the kernel takes, with the density
/// ratios where the orifice law changes form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExponentSeries {
    /// `(1 + x)^n`, [`chamber_coeffs`].
    pub chamber: [f64; CHAMBER_TERMS],
    /// `(1 + x)^(n/2)`, [`chamber_coeffs`] of `n / 2`.
    pub half: [f64; CHAMBER_TERMS],
    /// [`flow_series_coeffs`] about each centre of [`GammaRanges`].
    pub flow: [[f64; ORIFICE_TERMS]; 4],
    /// [`linear_coeffs`].
    pub linear: [f64; LINEAR_TERMS],
    /// `0.995^(1/n)`: above it the flow is linear in the pressure difference.
    pub linear_q: f64,
    /// `r*^(1/n)`: below it the flow is choked.
    pub choked_q: f64,
}

impl ExponentSeries {
    /// The series of exponent `n`.
    pub fn new(exponent: f64) -> Self {
        let ranges = GammaRanges::new();
        Self {
            chamber: chamber_coeffs(exponent),
            half: chamber_coeffs(0.5 * exponent),
            flow: ranges.centres.map(|c| flow_series_coeffs(exponent, c)),
            linear: linear_coeffs(exponent),
            linear_q: super::air2::LINEAR_RATIO.powf(1.0 / exponent),
            choked_q: super::air2::choked_ratio().powf(1.0 / exponent),
        }
    }

    /// [`ExponentSeries::new`], remembered per thread: a sweep takes few exponents, and
    /// computing one took 3 % of a bench run when each chunk did (measured 2026-12-24,
    /// `perf record` of `sweeps/bench/air2_passive.yaml`). At most [`Self::MEMO_SIZE`]
    /// are kept; the values are those of `new` whatever the memo holds.
    pub fn cached(exponent: f64) -> Self {
        thread_local! {
            static MEMO: RefCell<Vec<(u64, ExponentSeries)>> = const { RefCell::new(Vec::new()) };
        }
        let bits = exponent.to_bits();
        MEMO.with(|memo| {
            let mut memo = memo.borrow_mut();
            if let Some((_, s)) = memo.iter().find(|(b, _)| *b == bits) {
                return *s;
            }
            let s = Self::new(exponent);
            if memo.len() >= Self::MEMO_SIZE {
                memo.clear();
            }
            memo.push((bits, s));
            s
        })
    }

    /// The most exponents [`ExponentSeries::cached`] keeps per thread.
    pub const MEMO_SIZE: usize = 64;
}

/// The orifice's polynomial with coefficients `c`, by Estrin's scheme.
#[inline(always)]
pub(super) fn orifice_poly<W: Wide>(w: W, c: &[W::V; ORIFICE_TERMS], x: W::V) -> W::V {
    estrin_lanes(w, c, x)
}

/// The kernel's `Phi_n(q)` ([`flow_series_coeffs`]) for `q` in `[q*, 1]`, on the range
/// the kernel takes: the lanes' bits on one value (for tests of its accuracy).
pub fn flow_series(exponent: f64, q: f64) -> f64 {
    let ranges = GammaRanges::new();
    let k = ranges.edges.iter().filter(|e| q >= **e).count();
    let c = flow_series_coeffs(exponent, ranges.centres[k]).map(|c| [c; LANES]);
    let x = q.mul_add(1.0 / ranges.centres[k], -1.0);
    orifice_poly(Portable, &c, [x; LANES])[0]
}

/// The kernel's `(1 - q^n) / (1 - q)` of the linear region ([`linear_coeffs`]) at `q`:
/// the lanes' bits on one value.
pub fn linear_series(exponent: f64, q: f64) -> f64 {
    let c = linear_coeffs(exponent).map(|c| [c; LANES]);
    estrin_lanes(Portable, &c, [q - 1.0; LANES])[0]
}

/// `(1 + x)^exponent` by the kernel's chamber series, for `x` in `[SERIES_X_MIN,
/// SERIES_X_MAX]`: the lanes' bits on one value (for tests of its accuracy).
pub fn chamber_series(exponent: f64, x: f64) -> f64 {
    series_value(&chamber_coeffs(exponent), x)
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
