//! First-order and total Sobol' indices from a Saltelli design's outputs, with bootstrap
//! confidence intervals: the estimators of SALib's `analyze.sobol` without second order
//! (Saltelli et al. 2010 for the first order, Jansen 1999 for the total), so that SALib
//! can check us.

use crate::hash::{below, hash3};
use thiserror::Error;

/// The two-sided 95 % quantile of the standard normal, `Phi^-1(0.975)` (scipy's
/// `norm.ppf(0.975)`).
pub const Z_95: f64 = 1.959_963_984_540_054;

/// Why indices could not be computed.
#[derive(Debug, Error, PartialEq)]
pub enum SensitivityError {
    /// The outputs are not whole blocks of `d + 2`.
    #[error("{rows} outputs are not whole Saltelli blocks of d + 2 = {block} rows (d = {parameters} parameters)")]
    Layout {
        /// Outputs given.
        rows: usize,
        /// `d + 2`.
        block: usize,
        /// `d`.
        parameters: usize,
    },
    /// No parameters or no blocks.
    #[error("no Saltelli blocks to analyse ({rows} outputs, {parameters} parameters)")]
    Empty {
        /// Outputs given.
        rows: usize,
        /// `d`.
        parameters: usize,
    },
    /// Some outputs are NaN or infinite (failed runs).
    #[error("{count} of {rows} outputs are not finite (failed runs): the indices need every run of the design")]
    NotFinite {
        /// Non-finite outputs.
        count: usize,
        /// Outputs given.
        rows: usize,
    },
}

/// Sobol' indices of each parameter, in design order.
#[derive(Clone, Debug, PartialEq)]
pub struct Indices {
    /// First-order indices `S1`.
    pub s1: Vec<f64>,
    /// Total indices `ST`.
    pub st: Vec<f64>,
    /// Half-widths of the bootstrap 95 % intervals of `s1` (empty without bootstrap).
    pub s1_conf: Vec<f64>,
    /// Half-widths of the bootstrap 95 % intervals of `st` (empty without bootstrap).
    pub st_conf: Vec<f64>,
}

/// The outputs of a Saltelli design of `d` parameters, standardised as SALib does
/// (`(y - mean) / std`: the first-order estimator is not invariant to a shift).
struct Blocks {
    y: Vec<f64>,
    d: usize,
    n: usize,
}

impl Blocks {
    fn new(y: &[f64], d: usize) -> Result<Self, SensitivityError> {
        let block = d + 2;
        if d == 0 || y.is_empty() {
            return Err(SensitivityError::Empty {
                rows: y.len(),
                parameters: d,
            });
        }
        if !y.len().is_multiple_of(block) {
            return Err(SensitivityError::Layout {
                rows: y.len(),
                block,
                parameters: d,
            });
        }
        let bad = y.iter().filter(|v| !v.is_finite()).count();
        if bad > 0 {
            return Err(SensitivityError::NotFinite {
                count: bad,
                rows: y.len(),
            });
        }
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let std = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
        let y = if std > 0.0 {
            y.iter().map(|v| (v - mean) / std).collect()
        } else {
            vec![0.0; y.len()]
        };
        let n = y.len() / block;
        Ok(Blocks { y, d, n })
    }

    fn a(&self, i: usize) -> f64 {
        self.y[i * (self.d + 2)]
    }

    fn b(&self, i: usize) -> f64 {
        self.y[i * (self.d + 2) + self.d + 1]
    }

    fn ab(&self, i: usize, j: usize) -> f64 {
        self.y[i * (self.d + 2) + 1 + j]
    }

    /// `(S1, ST)` of every parameter over the base points `rows` (a bootstrap resample
    /// repeats some), written into `s1` and `st`.
    fn estimate(&self, rows: &[usize], s1: &mut [f64], st: &mut [f64]) {
        let m = rows.len() as f64;
        // The variance of A and B together (numpy's `var`, ddof 0).
        let mean = rows.iter().map(|&i| self.a(i) + self.b(i)).sum::<f64>() / (2.0 * m);
        let var = rows
            .iter()
            .map(|&i| (self.a(i) - mean).powi(2) + (self.b(i) - mean).powi(2))
            .sum::<f64>()
            / (2.0 * m);
        let (lo, hi) = rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &i| {
                (
                    lo.min(self.a(i)).min(self.b(i)),
                    hi.max(self.a(i)).max(self.b(i)),
                )
            });
        // SALib returns zeros for a constant output (and where the variance is ~0).
        if hi - lo <= f64::EPSILON || var <= f64::EPSILON {
            s1.fill(0.0);
            st.fill(0.0);
            return;
        }
        for j in 0..self.d {
            let (mut first, mut total) = (0.0, 0.0);
            for &i in rows {
                let (a, b, ab) = (self.a(i), self.b(i), self.ab(i, j));
                first += b * (ab - a);
                total += (a - ab) * (a - ab);
            }
            s1[j] = first / m / var;
            st[j] = 0.5 * total / m / var;
        }
    }
}

/// The outputs of the Saltelli blocks (of `d + 2`) whose every output is finite, and the
/// number of blocks left out: a failed run takes its base point out of the estimate
/// (block-wise deletion, which estimates the indices over the region where the runs
/// succeed).
pub fn complete_blocks(y: &[f64], d: usize) -> (Vec<f64>, usize) {
    let block = d + 2;
    let mut out = Vec::with_capacity(y.len());
    let mut dropped = 0;
    for b in y.chunks(block) {
        if b.len() == block && b.iter().all(|v| v.is_finite()) {
            out.extend_from_slice(b);
        } else {
            dropped += 1;
        }
    }
    (out, dropped)
}

/// First-order and total indices of the `d` parameters of a Saltelli design from its
/// outputs `y` in `sample_id` order (blocks of `d + 2`: A, AB_1..AB_d, B). With
/// `resamples > 0`, also the half-widths of bootstrap 95 % intervals (`Z_95` times the
/// standard deviation of the estimates over `resamples` resamples of the base points,
/// drawn from `seed`).
pub fn sobol_indices(
    y: &[f64],
    d: usize,
    resamples: usize,
    seed: u64,
) -> Result<Indices, SensitivityError> {
    let blocks = Blocks::new(y, d)?;
    let all: Vec<usize> = (0..blocks.n).collect();
    let (mut s1, mut st) = (vec![0.0; d], vec![0.0; d]);
    blocks.estimate(&all, &mut s1, &mut st);
    let (mut s1_conf, mut st_conf) = (Vec::new(), Vec::new());
    if resamples > 0 {
        let (mut sum1, mut sumt) = (vec![0.0; d], vec![0.0; d]);
        let (mut sq1, mut sqt) = (vec![0.0; d], vec![0.0; d]);
        let (mut e1, mut et) = (vec![0.0; d], vec![0.0; d]);
        let mut rows = vec![0usize; blocks.n];
        for r in 0..resamples {
            for (i, slot) in rows.iter_mut().enumerate() {
                *slot = below(hash3(seed, r as u64, i as u64), blocks.n as u64) as usize;
            }
            blocks.estimate(&rows, &mut e1, &mut et);
            for j in 0..d {
                sum1[j] += e1[j];
                sq1[j] += e1[j] * e1[j];
                sumt[j] += et[j];
                sqt[j] += et[j] * et[j];
            }
        }
        // Standard deviation with ddof 1, as SALib's `std(ddof=1)`.
        let k = resamples as f64;
        let sd = |sum: f64, sq: f64| {
            if resamples < 2 {
                f64::NAN
            } else {
                ((sq - sum * sum / k) / (k - 1.0)).max(0.0).sqrt()
            }
        };
        s1_conf = (0..d).map(|j| Z_95 * sd(sum1[j], sq1[j])).collect();
        st_conf = (0..d).map(|j| Z_95 * sd(sumt[j], sqt[j])).collect();
    }
    Ok(Indices {
        s1,
        st,
        s1_conf,
        st_conf,
    })
}
