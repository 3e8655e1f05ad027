//! Small dense linear algebra for the analysis and the controller design, with faer: the
//! continuous Lyapunov equation and the continuous algebraic Riccati equation (CARE) of a
//! single-input LQR problem with a cross weight.
//!
//! - [`lyapunov`] solves `F P + P F^T + G = 0` (G symmetric) as a linear system in the
//!   `N (N + 1) / 2` entries of the symmetric `P` (the Kronecker system
//!   `(I (x) F + F (x) I) vec P = -vec G` with its symmetric pairs merged) with faer's LU:
//!   N is 4 or 5 here, a 15 x 15 system at most, solved once per car.
//! - [`care`] solves `A^T X + X A - (X b + n) (b^T X + n^T) / r + Q = 0` by Newton-Kleinman:
//!   from a stabilising gain, each iteration solves one Lyapunov equation of the closed
//!   loop, and the gain `k = (b^T X + n^T) / r` converges quadratically to the stabilising
//!   solution (Kleinman 1968). The gain of the law `u = -k x` minimises
//!   `E[x^T Q x + 2 x^T n u + r u^2]`.
//!
//! ```
//! use quarter_sweep_model::linalg::{care, Care};
//!
//! // A double integrator, cost x1^2 + u^2: the textbook gain k = [1, sqrt(2)].
//! let problem = Care {
//!     a: [[0.0, 1.0], [0.0, 0.0]],
//!     b: [0.0, 1.0],
//!     q: [[1.0, 0.0], [0.0, 0.0]],
//!     n: [0.0, 0.0],
//!     r: 1.0,
//! };
//! let solution = care(&problem, [1.0, 1.0]).unwrap();
//! assert!((solution.k[0] - 1.0).abs() < 1e-12);
//! assert!((solution.k[1] - 2f64.sqrt()).abs() < 1e-12);
//! assert!(problem.residual(&solution.x) < 1e-12);
//! ```

use faer::linalg::solvers::Solve;
use faer::Mat;

/// A square matrix, row-major: `m[i][j]` is row i, column j.
pub type Matrix<const N: usize> = [[f64; N]; N];

/// Errors of the Riccati solver.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum RiccatiError {
    /// The iteration did not settle.
    #[error(
        "Newton-Kleinman did not converge in {iterations} iterations (last relative gain change {change:e})"
    )]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// The last relative change of the gain.
        change: f64,
    },
    /// A non-finite value appeared (the closed loop of an iterate is not stable, or the
    /// weights are out of range).
    #[error("the Riccati iteration produced a non-finite value at iteration {iteration}")]
    NonFinite {
        /// The iteration.
        iteration: usize,
    },
    /// The iterate does not solve the equation.
    #[error("the Riccati residual {residual:e} is above 1e-8")]
    Residual {
        /// The relative residual.
        residual: f64,
    },
    /// The solution leaves a closed-loop mode (nearly) unstable: the cost does not see
    /// every mode of the car.
    #[error("the closed loop of the solution has an eigenvalue with real part {re} (not stabilising): weight every state the cost must control")]
    NotStabilising {
        /// The largest real part, 1/s.
        re: f64,
    },
    /// The input weight is not positive.
    #[error("the input weight r = {r} must be positive")]
    InputWeight {
        /// The weight.
        r: f64,
    },
}

/// Solves the Lyapunov equation `F P + P F^T + G = 0` for `P`, with `G` symmetric (see
/// the module doc): `P` is then symmetric too, so the system is solved for its
/// `N (N + 1) / 2` entries on and above the diagonal, one equation per such entry.
pub fn lyapunov<const N: usize>(f: &Matrix<N>, g: &Matrix<N>) -> Matrix<N> {
    // Packed index of P[i][j] = P[j][i].
    let mut index = [[0usize; N]; N];
    let mut m = 0;
    for i in 0..N {
        for j in i..N {
            index[i][j] = m;
            index[j][i] = m;
            m += 1;
        }
    }
    // Equation (i, j): sum_l F[i][l] P[l][j] + P[i][l] F[j][l] = -G[i][j].
    let mut system = Mat::<f64>::zeros(m, m);
    let mut rhs = Mat::<f64>::zeros(m, 1);
    for i in 0..N {
        for j in i..N {
            let row = index[i][j];
            for l in 0..N {
                system[(row, index[l][j])] += f[i][l];
                system[(row, index[i][l])] += f[j][l];
            }
            rhs[(row, 0)] = -g[i][j];
        }
    }
    let packed = system.partial_piv_lu().solve(&rhs);
    std::array::from_fn(|i| std::array::from_fn(|j| packed[(index[i][j], 0)]))
}

/// A single-input LQR problem: `dx/dt = A x + b u`, cost `E[x^T Q x + 2 x^T n u + r u^2]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Care<const N: usize> {
    /// The state matrix.
    pub a: Matrix<N>,
    /// The input vector.
    pub b: [f64; N],
    /// The state weight (symmetric).
    pub q: Matrix<N>,
    /// The cross weight.
    pub n: [f64; N],
    /// The input weight (positive).
    pub r: f64,
}

/// The stabilising solution of a [`Care`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CareSolution<const N: usize> {
    /// The Riccati solution X (symmetric, positive semi-definite).
    pub x: Matrix<N>,
    /// The optimal gain: `u = -k x`.
    pub k: [f64; N],
    /// Newton-Kleinman iterations taken.
    pub iterations: usize,
}

impl<const N: usize> Care<N> {
    /// The gain `(b^T X + n^T) / r` of a Riccati solution `x`.
    pub fn gain(&self, x: &Matrix<N>) -> [f64; N] {
        std::array::from_fn(|j| {
            ((0..N).map(|i| self.b[i] * x[i][j]).sum::<f64>() + self.n[j]) / self.r
        })
    }

    /// The Riccati residual of `x`, relative: the largest entry of
    /// `A^T X + X A - (X b + n)(b^T X + n^T) / r + Q` over the largest of its terms'.
    pub fn residual(&self, x: &Matrix<N>) -> f64 {
        let k = self.gain(x);
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for i in 0..N {
            for j in 0..N {
                let atx: f64 = (0..N).map(|l| self.a[l][i] * x[l][j]).sum();
                let xa: f64 = (0..N).map(|l| x[i][l] * self.a[l][j]).sum();
                let quad = self.r * k[i] * k[j];
                let total = atx + xa - quad + self.q[i][j];
                worst = worst.max(total.abs());
                scale = scale.max(
                    atx.abs()
                        .max(xa.abs())
                        .max(quad.abs())
                        .max(self.q[i][j].abs()),
                );
            }
        }
        worst / scale
    }
}

/// The stabilising solution of the CARE by Newton-Kleinman (module doc), started from a
/// gain `k0` under which `A - b k0` is stable (a passive damper, for the quarter car).
pub fn care<const N: usize>(p: &Care<N>, k0: [f64; N]) -> Result<CareSolution<N>, RiccatiError> {
    if p.r.is_nan() || p.r <= 0.0 {
        return Err(RiccatiError::InputWeight { r: p.r });
    }
    // The cross weight folded into the state: with u = -n^T x / r + v, the problem in v has
    // A' = A - b n^T / r, Q' = Q - n n^T / r and no cross weight.
    let a: Matrix<N> =
        std::array::from_fn(|i| std::array::from_fn(|j| p.a[i][j] - p.b[i] * p.n[j] / p.r));
    let q: Matrix<N> =
        std::array::from_fn(|i| std::array::from_fn(|j| p.q[i][j] - p.n[i] * p.n[j] / p.r));
    let mut k: [f64; N] = std::array::from_fn(|j| k0[j] - p.n[j] / p.r);
    const MAX_ITERATIONS: usize = 60;
    let mut settled = 0;
    let mut change = f64::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        // (A' - b k)^T X + X (A' - b k) + Q' + r k^T k = 0.
        let closed_t: Matrix<N> =
            std::array::from_fn(|i| std::array::from_fn(|j| a[j][i] - p.b[j] * k[i]));
        let g: Matrix<N> =
            std::array::from_fn(|i| std::array::from_fn(|j| q[i][j] + p.r * k[i] * k[j]));
        let x = lyapunov(&closed_t, &g);
        if x.iter().flatten().any(|v| !v.is_finite()) {
            return Err(RiccatiError::NonFinite { iteration });
        }
        let next: [f64; N] =
            std::array::from_fn(|j| (0..N).map(|i| p.b[i] * x[i][j]).sum::<f64>() / p.r);
        let norm = next.iter().map(|v| v.abs()).fold(0.0, f64::max);
        change = (0..N).map(|j| (next[j] - k[j]).abs()).fold(0.0, f64::max) / norm.max(1e-300);
        k = next;
        // Quadratic convergence: once the change is below 1e-9, one more iteration takes
        // the error to its square, below rounding.
        if change < 1e-9 {
            settled += 1;
            if settled == 2 {
                let solution = CareSolution {
                    x,
                    k: p.gain(&x),
                    iterations: iteration,
                };
                return check(p, solution);
            }
        }
    }
    Err(RiccatiError::NotConverged {
        iterations: MAX_ITERATIONS,
        change,
    })
}

/// The solution if it solves the equation and stabilises the closed loop: without a
/// detectable cost the iteration can settle on a solution that leaves a mode on the
/// imaginary axis.
fn check<const N: usize>(p: &Care<N>, s: CareSolution<N>) -> Result<CareSolution<N>, RiccatiError> {
    let residual = p.residual(&s.x);
    if residual.is_nan() || residual > 1e-8 {
        return Err(RiccatiError::Residual { residual });
    }
    let closed = Mat::<f64>::from_fn(N, N, |i, j| p.a[i][j] - p.b[i] * s.k[j]);
    let values = closed.eigenvalues().map_err(|_| RiccatiError::NonFinite {
        iteration: s.iterations,
    })?;
    let scale = values.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let worst = values
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    if worst >= -1e-6 * scale {
        return Err(RiccatiError::NotStabilising { re: worst });
    }
    Ok(s)
}
