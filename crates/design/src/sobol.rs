//! Sobol' sequences with Joe-Kuo direction numbers and hash-based Owen scrambling.

use crate::hash::hash3;
use crate::joe_kuo::DIRECTIONS;

/// Most dimensions a [`Sobol`] sequence has (the direction numbers shipped).
pub const SOBOL_MAX_DIMS: usize = DIRECTIONS.len();

/// A Sobol' sequence in base 2 with 32-bit resolution: point `i` is computed from `i`
/// alone (no state), for `i < 2^32`.
///
/// Scrambled, each coordinate goes through a nested uniform (Owen) scramble drawn from
/// the seed: Burley's hash-based form ("Practical Hash-based Owen Scrambling", JCGT 9(4),
/// 2020), in which output bit `k` depends only on input bits above it, so the first
/// `2^m` points stay a (t, m, s)-net, each elementary interval holding its count.
#[derive(Clone, Debug, PartialEq)]
pub struct Sobol {
    /// Direction integers `v_k` of each dimension, bit 31 first.
    directions: Vec<[u32; 32]>,
    /// Per-dimension scramble seeds, when scrambled.
    scramble: Option<Vec<u32>>,
}

impl Sobol {
    /// The first `dims` dimensions (at most [`SOBOL_MAX_DIMS`]), Owen-scrambled from
    /// `seed` when `seed` is given.
    ///
    /// # Panics
    /// If `dims` exceeds [`SOBOL_MAX_DIMS`] (the spec checks it first).
    pub fn new(dims: usize, seed: Option<u64>) -> Self {
        assert!(dims <= SOBOL_MAX_DIMS, "{dims} Sobol dimensions");
        let directions = DIRECTIONS[..dims]
            .iter()
            .map(|&(poly, m)| direction_integers(poly, m))
            .collect();
        let scramble = seed.map(|s| {
            (0..dims as u64)
                .map(|d| hash3(s, SCRAMBLE_STREAM, d) as u32)
                .collect()
        });
        Sobol {
            directions,
            scramble,
        }
    }

    /// Number of dimensions.
    pub fn dims(&self) -> usize {
        self.directions.len()
    }

    /// Coordinate `dim` of point `index` (in Gray-code order, the order of Joe and Kuo's
    /// generator and scipy's), as a 32-bit integer: the point is this / 2^32.
    pub fn integer(&self, index: u64, dim: usize) -> u32 {
        let v = &self.directions[dim];
        let mut x = 0u32;
        // Gray-code order, as Joe and Kuo's and scipy's generators give the points.
        let mut i = (index ^ (index >> 1)) as u32;
        let mut k = 0;
        while i != 0 {
            if i & 1 == 1 {
                x ^= v[k];
            }
            i >>= 1;
            k += 1;
        }
        match &self.scramble {
            None => x,
            Some(seeds) => nested_uniform_scramble(x, seeds[dim]),
        }
    }

    /// Coordinate `dim` of point `index`, in `[0, 1)`: unscrambled, the exact dyadic
    /// `x / 2^32`; scrambled, the middle of the point's cell of width 2^-32 (the
    /// scramble randomises the bits the 32 do not hold).
    pub fn unit(&self, index: u64, dim: usize) -> f64 {
        let x = f64::from(self.integer(index, dim));
        if self.scramble.is_some() {
            (x + 0.5) * TWO_POW_MINUS_32
        } else {
            x * TWO_POW_MINUS_32
        }
    }
}

/// Tag of the scramble seeds' hash stream.
const SCRAMBLE_STREAM: u64 = 0x50B0;

const TWO_POW_MINUS_32: f64 = 1.0 / 4_294_967_296.0;

/// The 32 direction integers of one dimension (Bratley and Fox's recurrence).
fn direction_integers(poly: u32, m_init: &[u32]) -> [u32; 32] {
    let mut v = [0u32; 32];
    if poly == 1 {
        // Dimension 0: the van der Corput sequence.
        for (k, slot) in v.iter_mut().enumerate() {
            *slot = 1 << (31 - k);
        }
        return v;
    }
    let s = (31 - poly.leading_zeros()) as usize; // the degree
    let mut m = [0u32; 32];
    m[..s].copy_from_slice(&m_init[..s]);
    for k in s..32 {
        // m_k = 2 a_1 m_{k-1} ^ 4 a_2 m_{k-2} ^ ... ^ 2^s m_{k-s} ^ m_{k-s}
        let mut x = m[k - s] ^ (m[k - s] << s);
        for i in 1..s {
            let a = (poly >> (s - i)) & 1;
            if a == 1 {
                x ^= m[k - i] << i;
            }
        }
        m[k] = x;
    }
    for k in 0..32 {
        v[k] = m[k] << (31 - k);
    }
    v
}

/// Laine and Karras' bit permutation with Burley's improved constants: each output bit
/// depends only on the input bits below it.
fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// A nested uniform scramble in base 2: bit `k` of the output (from the top) flips by a
/// function of the bits above it and the seed.
fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}
