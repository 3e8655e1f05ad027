//! A short, accurate power `(1 + x)^e` for the air spring's `(V0/V)^n`.
//!
//! Inside the valid stroke `V/V0` stays within about 0.93-1.07, so the power is needed only
//! near 1. There the binomial series `sum_k C(e, k) x^k` converges fast, and its
//! coefficients depend only on the exponent, which is a per-car constant: they are
//! computed once per car ([`BinomialSeries::new`]) and the power costs one polynomial of
//! fused multiply-adds, with no division, table or branch. The compiler vectorises it
//! across lanes, and `f64::mul_add` is a single correctly rounded operation on every
//! instruction set, so every lane gets the same bits whatever the SIMD width. Outside the
//! domain the caller falls back to `f64::powf`.
//!
//! Accuracy (tested over the whole domain for exponents in `[-1.67, 1.67]`): within 4 ulp
//! of `f64::powf`.
//!
//! ```
//! use quarter_sweep_model::BinomialSeries;
//!
//! let cube_root = BinomialSeries::new(1.0 / 3.0);
//! let r: f64 = 1.05;
//! assert!((cube_root.eval(r - 1.0) - r.powf(1.0 / 3.0)).abs() < 1e-15);
//! ```

/// Lower end of `x` in `(1 + x)^e` (`V/V0 >= 0.925`, that is `V0/V <= 1.081`).
pub const SERIES_X_MIN: f64 = -0.075;
/// Upper end of `x` (`V/V0 <= 1.0875`, that is `V0/V >= 0.9195`).
pub const SERIES_X_MAX: f64 = 0.0875;
/// Largest |exponent| the series is accurate for (the polytropic index is at most 1.67).
pub const SERIES_EXPONENT_MAX: f64 = 1.67;
/// Terms after the leading 1: the truncation error of the degree-16 series at
/// |x| = 0.0875 and |e| = 1.67 is below 1e-17 (`|C(e, 17)| x^17 < 8 * 0.0875^17`).
const TERMS: usize = 16;

/// `(1 + x)^e` for one exponent `e`, as `1 + x P(x)` with the binomial coefficients
/// `C(e, 1) .. C(e, 16)` in `P`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BinomialSeries {
    /// `C(e, k + 1)`, k = 0..16.
    pub coeffs: [f64; TERMS],
}

impl BinomialSeries {
    /// The series of `(1 + x)^exponent`; accurate for `|exponent| <= 1.67`.
    pub fn new(exponent: f64) -> Self {
        let mut coeffs = [0.0; TERMS];
        let mut c = 1.0;
        for (k, out) in coeffs.iter_mut().enumerate() {
            // C(e, k+1) = C(e, k) (e - k) / (k + 1)
            c = c * (exponent - k as f64) / (k + 1) as f64;
            *out = c;
        }
        Self { coeffs }
    }

    /// `(1 + x)^e` for `x` in `[SERIES_X_MIN, SERIES_X_MAX]`.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> f64 {
        eval_series(x, |k| self.coeffs[k])
    }
}

/// `1 + x P(x)`, `P(x) = sum_k c(k) x^k` (k = 0..16), by Estrin's scheme: its dependency
/// chain is four levels deep instead of Horner's sixteen, which matters because the
/// kernel's stages are latency-bound. `c` lets the kernel read per-lane coefficients.
#[inline(always)]
pub fn eval_series(x: f64, c: impl Fn(usize) -> f64) -> f64 {
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let p = |k: usize| c(k + 1).mul_add(x, c(k));
    let q0 = p(2).mul_add(x2, p(0));
    let q1 = p(6).mul_add(x2, p(4));
    let q2 = p(10).mul_add(x2, p(8));
    let q3 = p(14).mul_add(x2, p(12));
    let r0 = q1.mul_add(x4, q0);
    let r1 = q3.mul_add(x4, q2);
    let poly = r1.mul_add(x8, r0);
    x.mul_add(poly, 1.0)
}

/// `r^e` for `r - 1` in `[SERIES_X_MIN, SERIES_X_MAX]` and `|e| <= 1.67`; use `f64::powf`
/// outside. Builds the series on each call: the kernel keeps one per car instead.
pub fn pow_near_one(r: f64, exponent: f64) -> f64 {
    BinomialSeries::new(exponent).eval(r - 1.0)
}

/// Whether `x` is inside the series' domain (false for NaN).
#[inline(always)]
pub fn in_series_domain(x: f64) -> bool {
    (SERIES_X_MIN..=SERIES_X_MAX).contains(&x)
}

/// The lanes of `x` outside the series' domain (NaN included): the lane form of
/// [`in_series_domain`], negated.
#[inline(always)]
pub(crate) fn outside_series_domain<W: crate::simd::Wide>(w: W, x: W::V) -> W::M {
    w.not(w.and(
        w.ge(x, w.splat(SERIES_X_MIN)),
        w.le(x, w.splat(SERIES_X_MAX)),
    ))
}

/// `sum_k c[k] x^k` (`N` coefficients, `1 <= N <= 16`) in eight lanes by Estrin's scheme,
/// the order of the lane series of the kernel (`air2`'s powers split it in two, its
/// `series_power`): neighbours pair as
/// `c[k] + c[k + 1] x`, those pairs pair with `x^2`, then `x^4` and `x^8`, and a block
/// without an upper half is carried up a level unchanged. The chain is four levels deep
/// where Horner's would be `N - 1`. For `N = 16` it has the bits of [`eval_series`]'s
/// polynomial.
///
/// Every index is a constant once inlined and `c` is read in place, so the coefficients
/// stay memory operands of the multiply-adds. (A version that copied `c` to a local array
/// and reduced it level by level gave the same bits and ran the `air` kernels 1.5-1.7x
/// slower.)
#[inline(always)]
pub(crate) fn estrin_lanes<W: crate::simd::Wide, const N: usize>(
    w: W,
    c: &[W::V; N],
    x: W::V,
) -> W::V {
    const {
        assert!(
            N >= 1 && N <= 16,
            "Estrin's scheme here takes 1 to 16 terms"
        )
    };
    let x2 = w.mul(x, x);
    let x4 = w.mul(x2, x2);
    let x8 = w.mul(x4, x4);
    if 8 < N {
        w.fma(
            estrin3(w, c, 8, [x, x2, x4]),
            x8,
            estrin3(w, c, 0, [x, x2, x4]),
        )
    } else {
        estrin3(w, c, 0, [x, x2, x4])
    }
}

/// [`estrin_lanes`]'s block of the 8 coefficients from `lo` (4, 2 below): an upper half
/// past the end is left out. Functions, not closures, so that they are always inlined.
#[inline(always)]
pub(crate) fn estrin3<W: crate::simd::Wide, const N: usize>(
    w: W,
    c: &[W::V; N],
    lo: usize,
    [x, x2, x4]: [W::V; 3],
) -> W::V {
    if lo + 4 < N {
        w.fma(
            estrin2(w, c, lo + 4, [x, x2]),
            x4,
            estrin2(w, c, lo, [x, x2]),
        )
    } else {
        estrin2(w, c, lo, [x, x2])
    }
}

#[inline(always)]
pub(crate) fn estrin2<W: crate::simd::Wide, const N: usize>(
    w: W,
    c: &[W::V; N],
    lo: usize,
    [x, x2]: [W::V; 2],
) -> W::V {
    if lo + 2 < N {
        w.fma(estrin1(w, c, lo + 2, x), x2, estrin1(w, c, lo, x))
    } else {
        estrin1(w, c, lo, x)
    }
}

#[inline(always)]
fn estrin1<W: crate::simd::Wide, const N: usize>(w: W, c: &[W::V; N], lo: usize, x: W::V) -> W::V {
    if lo + 1 < N {
        w.fma(c[lo + 1], x, c[lo])
    } else {
        c[lo]
    }
}

/// Longest series [`economise`] takes.
pub const ECONOMISE_MAX_TERMS: usize = 40;

/// Chebyshev economisation: the `N` monomial coefficients of a polynomial close to the
/// best (minimax) one of its degree for `sum_k taylor[k] x^k` on `[lo, hi]`. The long series is expanded in the Chebyshev polynomials of the interval
/// and cut after `T_{N-1}`; its error is then spread evenly over the interval instead of
/// growing towards the ends as a truncated Taylor series' does. On the air springs'
/// domain (`|x| < 0.09`, the nearest singularity at `x = -1`) each term then gains 1.4
/// decimal digits instead of the Taylor series' 1.06: full double accuracy for 3-4 terms
/// fewer, which is what the `air2` kernel's series need.
///
/// Every step is a plain `f64` recurrence (the shift to the interval's centre, the scaling
/// to `[-1, 1]`, Horner's rule in the Chebyshev basis and back), with no linear solve; the
/// coefficients are those of a smooth function, so no step cancels.
///
/// ```
/// use quarter_sweep_model::economise;
///
/// // exp(x) on [-0.1, 0.1]: 7 terms of the Taylor series leave 2e-11 at the ends, 7
/// // economised ones 3e-13 (2e-11 / 2^6).
/// let taylor: Vec<f64> = (0..20).scan(1.0, |f, k| { let t = *f; *f /= f64::from(k + 1); Some(t) }).collect();
/// let p: [f64; 7] = economise(&taylor, -0.1, 0.1);
/// let eval = |x: f64| p.iter().rev().fold(0.0, |s, c| s * x + c);
/// assert!((eval(0.1) - 0.1f64.exp()).abs() < 1e-12);
/// ```
pub fn economise<const N: usize>(taylor: &[f64], lo: f64, hi: f64) -> [f64; N] {
    const M: usize = ECONOMISE_MAX_TERMS;
    let len = taylor.len();
    assert!(
        (1..=len).contains(&N) && len <= M && lo < hi,
        "economise takes 1 <= N <= {len} <= {M} terms and lo < hi"
    );
    // `f64::mul_add` is a library call in a build without FMA, an instruction inside
    // AVX2 + FMA's target features: the same bits (both round once), and a sweep that
    // gives every car its own exponent economises seven series per car (measured
    // 2026-12-24: the calls were 5 % of such a run).
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return pulp::Simd::vectorize(v3, Economise::<N> { taylor, lo, hi });
    }
    economise_body(taylor, lo, hi)
}

/// [`economise`] in a target-feature context.
struct Economise<'a, const N: usize> {
    taylor: &'a [f64],
    lo: f64,
    hi: f64,
}

impl<const N: usize> pulp::WithSimd for Economise<'_, N> {
    type Output = [f64; N];
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> [f64; N] {
        economise_body(self.taylor, self.lo, self.hi)
    }
}

/// The work of [`economise`], its arguments checked.
#[inline(always)]
fn economise_body<const N: usize>(taylor: &[f64], lo: f64, hi: f64) -> [f64; N] {
    const M: usize = ECONOMISE_MAX_TERMS;
    let len = taylor.len();
    let (mid, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
    // q(t) = p(mid + half t), t in [-1, 1].
    let mut q = [0.0; M];
    q[..len].copy_from_slice(taylor);
    taylor_shift(&mut q[..len], mid);
    let mut scale = 1.0;
    for v in &mut q[..len] {
        *v *= scale;
        scale *= half;
    }
    // q's Chebyshev coefficients, by Horner's rule with t T_0 = T_1 and t T_k = (T_{k-1} +
    // T_{k+1}) / 2.
    let mut cheb = [0.0; M + 1];
    for j in (0..len).rev() {
        let mut next = [0.0; M + 1];
        for k in 0..len {
            let c = cheb[k];
            if k == 0 {
                next[1] += c;
            } else {
                next[k - 1] += c / 2.0;
                next[k + 1] += c / 2.0;
            }
        }
        next[0] += q[j];
        cheb = next;
    }
    // Back to monomials in t, from the first N (T_{k+1} = 2 t T_k - T_{k-1}).
    let mut out = [0.0; N];
    let (mut prev, mut cur) = ([0.0; M], [0.0; M]);
    prev[0] = 1.0;
    cur[1] = 1.0;
    out[0] = cheb[0];
    for k in 1..N {
        for i in 0..=k {
            out[i] += cheb[k] * cur[i];
        }
        if k + 1 == N {
            break;
        }
        let mut next = [0.0; M];
        for i in 0..=k {
            next[i + 1] += 2.0 * cur[i];
            next[i] -= prev[i];
        }
        prev = cur;
        cur = next;
    }
    // t = (x - mid) / half.
    let mut scale = 1.0;
    for v in &mut out {
        *v *= scale;
        scale /= half;
    }
    taylor_shift(&mut out, -mid);
    out
}

/// The coefficients of `p(x + s)` from those of `p(x)`, in place (repeated synthetic
/// division).
#[inline(always)]
fn taylor_shift(c: &mut [f64], s: f64) {
    let n = c.len();
    for i in 0..n {
        for j in (i..n.saturating_sub(1)).rev() {
            c[j] = s.mul_add(c[j + 1], c[j]);
        }
    }
}
