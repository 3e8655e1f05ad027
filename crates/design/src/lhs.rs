//! Latin hypercube designs whose points are computed from their index alone.

use crate::hash::{hash3, unit_f64};

/// Coordinate `dim` of point `index` of an `n`-point Latin hypercube drawn from `seed`:
/// the point sits in stratum `pi_dim(index)` of `n` equal strata, at a uniformly drawn
/// place inside it, where `pi_dim` is a seeded permutation of `0..n` (Kensler's
/// hash-based permutation, "Correlated Multi-Jittered Sampling", Pixar 2013, with cycle
/// walking). Every stratum of every axis holds exactly one of the `n` points.
///
/// # Panics
/// If `n` is 0 or above 2^32, or `index >= n`.
pub fn lhs(index: u64, dim: usize, n: u64, seed: u64) -> f64 {
    assert!(
        (1..=1 << 32).contains(&n) && index < n,
        "LHS point {index} of {n}"
    );
    let key = hash3(seed, PERMUTATION_STREAM, dim as u64) as u32;
    let stratum = permute(index as u32, (n - 1) as u32, key);
    let jitter = unit_f64(hash3(seed ^ JITTER_STREAM, dim as u64, index));
    let u = (f64::from(stratum) + jitter) / n as f64;
    // Rounding may reach the stratum's upper edge; stay inside it.
    u.min(next_below((f64::from(stratum) + 1.0) / n as f64))
}

/// Tags that keep the permutation keys and the jitters apart.
const PERMUTATION_STREAM: u64 = 0x1A75;
const JITTER_STREAM: u64 = 0x7172_0004_0000_0000;

/// The largest double below `x` (for `x` > 0).
fn next_below(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

/// A seeded permutation of `0..=last`, evaluated at `i` (Kensler 2013, listing 3).
fn permute(mut i: u32, last: u32, p: u32) -> u32 {
    let l = u64::from(last) + 1;
    let mut w = last;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if u64::from(i) < l {
            break;
        }
    }
    ((u64::from(i) + u64::from(p)) % l) as u32
}
