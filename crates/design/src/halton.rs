//! The Halton sequence: radical inverses in the first primes.

/// The first 64 primes, one base per dimension.
pub(crate) const PRIMES: [u64; 64] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97,
    101, 103, 107, 109, 113, 127, 131, 137, 139, 149, 151, 157, 163, 167, 173, 179, 181, 191, 193,
    197, 199, 211, 223, 227, 229, 233, 239, 241, 251, 257, 263, 269, 271, 277, 281, 283, 293, 307,
    311,
];

/// Most dimensions a Halton design has.
pub const HALTON_MAX_DIMS: usize = PRIMES.len();

/// Coordinate `dim` of Halton point `index`: the radical inverse of `index + 1` in the
/// `dim`-th prime (the origin, the radical inverse of 0, is skipped: it would put every
/// parameter at its minimum).
pub fn halton(index: u64, dim: usize) -> f64 {
    let base = PRIMES[dim];
    let inv = 1.0 / base as f64;
    let mut n = index + 1;
    let (mut x, mut f) = (0.0, inv);
    while n > 0 {
        x += (n % base) as f64 * f;
        n /= base;
        f *= inv;
    }
    x
}
