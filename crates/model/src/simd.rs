//! Eight `f64` lanes on the best instruction set found at run time.
//!
//! [`Wide`] is the small set of lane-wise operations the chunk kernel and the metric
//! accumulators need, written once and compiled for three back ends:
//!
//! - AVX-512 (`pulp::x86::V4`): one 512-bit register per value;
//! - AVX2 + FMA (`pulp::x86::V3`): two 256-bit registers per value;
//! - [`Portable`]: `[f64; 8]` with `f64::mul_add`, on every other CPU.
//!
//! Every operation is one IEEE operation per lane (`fma` is fused, rounded once, on all
//! three), so a lane's bits do not depend on the back end, its position or its neighbours.
//! Writing the vectors out explicitly, rather than leaving eight-element loops to the
//! auto-vectoriser, keeps the long air-spring kernel in vector registers: the
//! auto-vectoriser scalarised it as soon as fused multiply-adds entered.
//!
//! ```
//! use quarter_sweep_model::{dispatch, dispatch_on, Backend, Wide, WideOp, LANES};
//!
//! struct AddOne([f64; LANES]);
//! impl WideOp for AddOne {
//!     type Output = [f64; LANES];
//!     fn run<W: Wide>(self, w: W) -> [f64; LANES] {
//!         let v = w.load(&self.0);
//!         w.store(w.fma(v, w.splat(2.0), w.splat(1.0)))
//!     }
//! }
//! assert_eq!(dispatch(AddOne([1.0; LANES])), [3.0; LANES]);
//! // Every back end gives the same bits.
//! assert!(matches!(dispatch_on(Backend::Portable, AddOne([1.0; LANES])), Ok(v) if v == [3.0; LANES]));
//! ```

use pulp::Simd;

/// Cars per chunk: one AVX-512 register of f64.
pub const LANES: usize = 8;

/// One value per lane.
pub type Lanes = [f64; LANES];

/// Lane-wise operations on eight `f64` lanes (see the module doc).
pub trait Wide: Copy {
    /// Eight `f64` values.
    type V: Copy;
    /// Whether the sweep's hot path (the [`Hot`](crate::Hot) kernel build) compiles one
    /// time loop for both control timings on this back end, as [`Compact`](crate::Compact)
    /// does everywhere: true for [`Portable`], whose step costs so much more than the
    /// timing's branch that a second loop would only be compiled code.
    const ONE_TIME_LOOP: bool = false;
    /// Whether a value is one register (AVX-512's `zmm`): there the kernels wait on their
    /// dependency chains more than on their count of operations, which is what a law's
    /// choices between the two go by (for one: [`crate::SpringLaw::TIRE_CAP_BY_BRANCH`]).
    const ONE_REGISTER: bool = false;
    /// Eight booleans.
    type M: Copy;
    /// All lanes `x`.
    fn splat(self, x: f64) -> Self::V;
    /// From an array.
    fn load(self, a: &Lanes) -> Self::V;
    /// To an array.
    fn store(self, v: Self::V) -> Lanes;
    /// `a + b`.
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a - b`.
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b`.
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a / b`.
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b + c`, rounded once.
    fn fma(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `sqrt(a)`, correctly rounded (IEEE 754, as `f64::sqrt`).
    fn sqrt(self, a: Self::V) -> Self::V;
    /// `-a`.
    fn neg(self, a: Self::V) -> Self::V;
    /// `|a|`.
    fn abs(self, a: Self::V) -> Self::V;
    /// `min(a, b)` (`b` where either is NaN).
    fn min(self, a: Self::V, b: Self::V) -> Self::V;
    /// `max(a, b)` (`b` where either is NaN).
    fn max(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a == b`.
    fn eq(self, a: Self::V, b: Self::V) -> Self::M;
    /// `a < b`.
    fn lt(self, a: Self::V, b: Self::V) -> Self::M;
    /// `a <= b`.
    fn le(self, a: Self::V, b: Self::V) -> Self::M;
    /// Both.
    fn and(self, a: Self::M, b: Self::M) -> Self::M;
    /// Either.
    fn or(self, a: Self::M, b: Self::M) -> Self::M;
    /// Not.
    fn not(self, a: Self::M) -> Self::M;
    /// `if m { t } else { f }` per lane.
    fn select(self, m: Self::M, t: Self::V, f: Self::V) -> Self::V;
    /// Whether any lane is set.
    fn any(self, m: Self::M) -> bool;
    /// From booleans.
    fn mask(self, b: [bool; LANES]) -> Self::M;
    /// To booleans.
    fn bools(self, m: Self::M) -> [bool; LANES];

    /// `a >= b`.
    #[inline(always)]
    fn ge(self, a: Self::V, b: Self::V) -> Self::M {
        self.le(b, a)
    }
    /// `a > b`.
    #[inline(always)]
    fn gt(self, a: Self::V, b: Self::V) -> Self::M {
        self.lt(b, a)
    }
    /// Lanes whose value is finite (`a - a == 0` fails for infinities and NaN).
    #[inline(always)]
    fn is_finite(self, a: Self::V) -> Self::M {
        let d = self.sub(a, a);
        self.eq(d, d)
    }
}

/// An operation run on eight lanes with whatever [`Wide`] back end [`dispatch`] picks.
pub trait WideOp {
    /// What the operation returns.
    type Output;
    /// Runs the operation; everything it calls should be `#[inline(always)]` so that it is
    /// compiled for the back end's instruction set.
    fn run<W: Wide>(self, w: W) -> Self::Output;
}

/// A [`Wide`] back end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// AVX-512F (x86-64-v4): one 512-bit register per value.
    Avx512,
    /// AVX2 + FMA (x86-64-v3): two 256-bit registers per value.
    Avx2Fma,
    /// Plain arrays ([`Portable`]), on any CPU.
    Portable,
}

/// The environment variable that picks the back end instead of the fastest one:
/// `avx512`, `avx2`, `portable` or `auto` (the default; unset or empty means `auto`).
/// Every back end gives the same bits, so it changes only the speed: for measuring one
/// instruction set on a host that has a faster one, or checking that claim.
pub const BACKEND_ENV: &str = "QUARTER_SWEEP_BACKEND";

/// A [`BACKEND_ENV`] this process cannot honour.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BackendError {
    /// Not one of the words.
    #[error(
        "{BACKEND_ENV}={value:?} is not a back end: use one of avx512, avx2, portable or auto"
    )]
    Unknown {
        /// The variable's value.
        value: String,
    },
    /// A back end this CPU does not run.
    #[error("{BACKEND_ENV}={} asks for a back end this CPU does not run (it runs: {})", .backend.name(), .runs.join(", "))]
    Unavailable {
        /// The back end asked for.
        backend: Backend,
        /// The back ends this CPU runs, fastest first.
        runs: Vec<&'static str>,
    },
}

impl Backend {
    /// Every back end, fastest first.
    pub const ALL: [Self; 3] = [Self::Avx512, Self::Avx2Fma, Self::Portable];

    /// Its name in [`BACKEND_ENV`] and in a run's summary.
    pub fn name(self) -> &'static str {
        match self {
            Self::Avx512 => "avx512",
            Self::Avx2Fma => "avx2",
            Self::Portable => "portable",
        }
    }

    /// The back end the kernels run on: the one [`BACKEND_ENV`] names, or else the
    /// fastest this CPU runs ([`Backend::fastest`]). Read once per process. An unusable
    /// value falls back to the fastest here: the entry points that start work call
    /// [`Backend::requested`] first and report it instead.
    pub fn detected() -> Self {
        static CHOSEN: std::sync::OnceLock<Backend> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            Self::requested()
                .ok()
                .flatten()
                .unwrap_or_else(Self::fastest)
        })
    }

    /// The back end [`BACKEND_ENV`] asks for (`None`: unset, empty or `auto`), or why it
    /// cannot be had.
    pub fn requested() -> Result<Option<Self>, BackendError> {
        let value = std::env::var_os(BACKEND_ENV).unwrap_or_default();
        Self::parse_request(&value.to_string_lossy())
    }

    /// [`Backend::requested`] of a given value (the words in any case, blanks around
    /// them ignored).
    pub fn parse_request(value: &str) -> Result<Option<Self>, BackendError> {
        let word = value.trim().to_ascii_lowercase();
        if word.is_empty() || word == "auto" {
            return Ok(None);
        }
        let backend = Self::ALL
            .into_iter()
            .find(|b| b.name() == word)
            .ok_or_else(|| BackendError::Unknown {
                value: value.to_string(),
            })?;
        if backend.available() {
            Ok(Some(backend))
        } else {
            Err(BackendError::Unavailable {
                backend,
                runs: Self::ALL
                    .into_iter()
                    .filter(|b| b.available())
                    .map(Self::name)
                    .collect(),
            })
        }
    }

    /// The fastest back end this CPU runs.
    pub fn fastest() -> Self {
        Self::ALL
            .into_iter()
            .find(|b| b.available())
            .unwrap_or(Self::Portable)
    }

    /// Whether this CPU runs the back end.
    pub fn available(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => pulp::x86::V4::try_new().is_some(),
            #[cfg(target_arch = "x86_64")]
            Self::Avx2Fma => pulp::x86::V3::try_new().is_some(),
            Self::Portable => true,
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }
}

/// Runs `op` on the fastest back end this CPU runs ([`Backend::detected`]).
pub fn dispatch<Op: WideOp>(op: Op) -> Op::Output {
    match dispatch_on(Backend::detected(), op) {
        Ok(out) => out,
        Err(_) => unreachable!("the detected back end is available"),
    }
}

/// Runs `op` on `backend`, or gives it back if this CPU cannot run that back end. All
/// back ends give the same bits; this is how the tests check it.
pub fn dispatch_on<Op: WideOp>(backend: Backend, op: Op) -> Result<Op::Output, Op> {
    match backend {
        Backend::Portable => Ok(op.run(Portable)),
        simd => dispatch_simd(simd, op),
    }
}

/// [`dispatch_on`] for the two SIMD back ends alone (AVX-512 and AVX2 + FMA): the paired
/// kernels call it, since the portable back end does not run them (so they are not
/// compiled for it, where they would be dead code).
pub(crate) fn dispatch_simd<Op: WideOp>(backend: Backend, op: Op) -> Result<Op::Output, Op> {
    match backend {
        #[cfg(target_arch = "x86_64")]
        Backend::Avx512 => match pulp::x86::V4::try_new() {
            Some(v4) => Ok(Simd::vectorize(v4, OnSimd(Packed::<_, 1>(v4), op))),
            None => Err(op),
        },
        #[cfg(target_arch = "x86_64")]
        Backend::Avx2Fma => match pulp::x86::V3::try_new() {
            Some(v3) => Ok(Simd::vectorize(v3, OnSimd(Packed::<_, 2>(v3), op))),
            None => Err(op),
        },
        #[allow(unreachable_patterns)]
        _ => Err(op),
    }
}

/// Enters `pulp`'s target-feature context, then runs the op with the concrete back end.
struct OnSimd<W, Op>(W, Op);

impl<W: Wide, Op: WideOp> pulp::WithSimd for OnSimd<W, Op> {
    type Output = Op::Output;
    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) -> Self::Output {
        self.1.run(self.0)
    }
}

/// `N` registers of a `pulp` instruction set make eight lanes (`N * S::F64_LANES == 8`).
/// Only instantiated for V4 (N = 1) and V3 (N = 2), whose `mul_add_e` is fused.
#[derive(Clone, Copy, Debug)]
struct Packed<S, const N: usize>(S);

macro_rules! lanewise {
    ($self:ident, $f:ident, $($a:ident),+) => {
        std::array::from_fn(|j| $self.0.$f($($a[j]),+))
    };
}

impl<S: Simd, const N: usize> Wide for Packed<S, N> {
    const ONE_REGISTER: bool = N == 1;
    type V = [S::f64s; N];
    type M = [S::m64s; N];
    #[inline(always)]
    fn splat(self, x: f64) -> Self::V {
        [self.0.splat_f64s(x); N]
    }
    #[inline(always)]
    fn load(self, a: &Lanes) -> Self::V {
        const { assert!(N * S::F64_LANES == LANES) };
        let (head, _) = S::as_simd_f64s(a);
        std::array::from_fn(|j| head[j])
    }
    #[inline(always)]
    fn store(self, v: Self::V) -> Lanes {
        let mut out = [0.0; LANES];
        let (head, _) = S::as_mut_simd_f64s(&mut out);
        for (h, x) in head.iter_mut().zip(v) {
            *h = x;
        }
        out
    }
    #[inline(always)]
    fn add(self, a: Self::V, b: Self::V) -> Self::V {
        lanewise!(self, add_f64s, a, b)
    }
    #[inline(always)]
    fn sub(self, a: Self::V, b: Self::V) -> Self::V {
        lanewise!(self, sub_f64s, a, b)
    }
    #[inline(always)]
    fn mul(self, a: Self::V, b: Self::V) -> Self::V {
        lanewise!(self, mul_f64s, a, b)
    }
    #[inline(always)]
    fn div(self, a: Self::V, b: Self::V) -> Self::V {
        lanewise!(self, div_f64s, a, b)
    }
    #[inline(always)]
    fn fma(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V {
        lanewise!(self, mul_add_e_f64s, a, b, c)
    }
    #[inline(always)]
    fn sqrt(self, a: Self::V) -> Self::V {
        lanewise!(self, sqrt_f64s, a)
    }
    #[inline(always)]
    fn neg(self, a: Self::V) -> Self::V {
        lanewise!(self, neg_f64s, a)
    }
    #[inline(always)]
    fn abs(self, a: Self::V) -> Self::V {
        lanewise!(self, abs_f64s, a)
    }
    #[inline(always)]
    fn min(self, a: Self::V, b: Self::V) -> Self::V {
        lanewise!(self, min_f64s, a, b)
    }
    #[inline(always)]
    fn max(self, a: Self::V, b: Self::V) -> Self::V {
        lanewise!(self, max_f64s, a, b)
    }
    #[inline(always)]
    fn eq(self, a: Self::V, b: Self::V) -> Self::M {
        lanewise!(self, equal_f64s, a, b)
    }
    #[inline(always)]
    fn lt(self, a: Self::V, b: Self::V) -> Self::M {
        lanewise!(self, less_than_f64s, a, b)
    }
    #[inline(always)]
    fn le(self, a: Self::V, b: Self::V) -> Self::M {
        lanewise!(self, less_than_or_equal_f64s, a, b)
    }
    #[inline(always)]
    fn and(self, a: Self::M, b: Self::M) -> Self::M {
        lanewise!(self, and_m64s, a, b)
    }
    #[inline(always)]
    fn or(self, a: Self::M, b: Self::M) -> Self::M {
        lanewise!(self, or_m64s, a, b)
    }
    #[inline(always)]
    fn not(self, a: Self::M) -> Self::M {
        lanewise!(self, not_m64s, a)
    }
    #[inline(always)]
    fn select(self, m: Self::M, t: Self::V, f: Self::V) -> Self::V {
        lanewise!(self, select_f64s, m, t, f)
    }
    #[inline(always)]
    fn any(self, m: Self::M) -> bool {
        m.iter()
            .any(|&mj| self.0.first_true_m64s(mj) < S::F64_LANES)
    }
    #[inline(always)]
    fn mask(self, b: [bool; LANES]) -> Self::M {
        let ones = self.load(&b.map(|x| if x { 1.0 } else { 0.0 }));
        self.eq(ones, self.splat(1.0))
    }
    #[inline(always)]
    fn bools(self, m: Self::M) -> [bool; LANES] {
        let ones = self.store(self.select(m, self.splat(1.0), self.splat(0.0)));
        ones.map(|x| x != 0.0)
    }
}

/// Plain arrays and `f64::mul_add` (a correctly rounded fused multiply-add, in software
/// where the CPU has none): the back end of last resort, bit-identical to the others.
#[derive(Clone, Copy, Debug, Default)]
pub struct Portable;

#[inline(always)]
fn each(f: impl Fn(usize) -> f64) -> Lanes {
    std::array::from_fn(f)
}

impl Wide for Portable {
    type V = Lanes;
    const ONE_TIME_LOOP: bool = true;
    type M = [bool; LANES];
    #[inline(always)]
    fn splat(self, x: f64) -> Lanes {
        [x; LANES]
    }
    #[inline(always)]
    fn load(self, a: &Lanes) -> Lanes {
        *a
    }
    #[inline(always)]
    fn store(self, v: Lanes) -> Lanes {
        v
    }
    #[inline(always)]
    fn add(self, a: Lanes, b: Lanes) -> Lanes {
        each(|i| a[i] + b[i])
    }
    #[inline(always)]
    fn sub(self, a: Lanes, b: Lanes) -> Lanes {
        each(|i| a[i] - b[i])
    }
    #[inline(always)]
    fn mul(self, a: Lanes, b: Lanes) -> Lanes {
        each(|i| a[i] * b[i])
    }
    #[inline(always)]
    fn div(self, a: Lanes, b: Lanes) -> Lanes {
        each(|i| a[i] / b[i])
    }
    #[inline(always)]
    fn fma(self, a: Lanes, b: Lanes, c: Lanes) -> Lanes {
        each(|i| a[i].mul_add(b[i], c[i]))
    }
    #[inline(always)]
    fn sqrt(self, a: Lanes) -> Lanes {
        each(|i| a[i].sqrt())
    }
    #[inline(always)]
    fn neg(self, a: Lanes) -> Lanes {
        each(|i| -a[i])
    }
    #[inline(always)]
    fn abs(self, a: Lanes) -> Lanes {
        each(|i| a[i].abs())
    }
    #[inline(always)]
    fn min(self, a: Lanes, b: Lanes) -> Lanes {
        // x86 semantics: the second operand unless a < b.
        each(|i| if a[i] < b[i] { a[i] } else { b[i] })
    }
    #[inline(always)]
    fn max(self, a: Lanes, b: Lanes) -> Lanes {
        each(|i| if a[i] > b[i] { a[i] } else { b[i] })
    }
    #[inline(always)]
    fn eq(self, a: Lanes, b: Lanes) -> [bool; LANES] {
        std::array::from_fn(|i| a[i] == b[i])
    }
    #[inline(always)]
    fn lt(self, a: Lanes, b: Lanes) -> [bool; LANES] {
        std::array::from_fn(|i| a[i] < b[i])
    }
    #[inline(always)]
    fn le(self, a: Lanes, b: Lanes) -> [bool; LANES] {
        std::array::from_fn(|i| a[i] <= b[i])
    }
    #[inline(always)]
    fn and(self, a: [bool; LANES], b: [bool; LANES]) -> [bool; LANES] {
        std::array::from_fn(|i| a[i] & b[i])
    }
    #[inline(always)]
    fn or(self, a: [bool; LANES], b: [bool; LANES]) -> [bool; LANES] {
        std::array::from_fn(|i| a[i] | b[i])
    }
    #[inline(always)]
    fn not(self, a: [bool; LANES]) -> [bool; LANES] {
        a.map(|x| !x)
    }
    #[inline(always)]
    fn select(self, m: [bool; LANES], t: Lanes, f: Lanes) -> Lanes {
        each(|i| if m[i] { t[i] } else { f[i] })
    }
    #[inline(always)]
    fn any(self, m: [bool; LANES]) -> bool {
        m.iter().any(|x| *x)
    }
    #[inline(always)]
    fn mask(self, b: [bool; LANES]) -> [bool; LANES] {
        b
    }
    #[inline(always)]
    fn bools(self, m: [bool; LANES]) -> [bool; LANES] {
        m
    }
}
