//! Designs of experiments for sweeps beyond the grid, and the Sobol' sensitivity indices
//! computed from them.
//!
//! - [`Sobol`]: Sobol' sequences with Joe and Kuo's direction numbers and hash-based Owen
//!   scrambling; [`halton`]; [`lhs`], a Latin hypercube whose point `i` is computed
//!   from `i` alone; [`Design`], which maps a point index to parameter values over
//!   [`Bounds`] (linear or log scale), including Saltelli's layout
//!   ([`DesignKind::Saltelli`]: SALib's `sample.sobol` without second order).
//! - [`sobol_indices`]: first-order (Saltelli 2010) and total (Jansen) indices from a
//!   Saltelli design's outputs, with bootstrap intervals.
//!
//! Every point is a function of the design and its index only, so a sweep's shards,
//! resumed runs and thread counts give the same points bit for bit.
//!
//! # Example
//!
//! ```
//! use quarter_sweep_design::{sobol_indices, Bounds, Design, DesignKind, Scale};
//!
//! // y = 4 x0 + x1 on [0, 1]^2: S1 = ST = 16/17 and 1/17.
//! let unit = Bounds { min: 0.0, max: 1.0, scale: Scale::Linear };
//! let design = Design::new(DesignKind::Saltelli, 1024, 7, vec![unit, unit]);
//! assert_eq!(design.points(), 1024 * 4);
//! let y: Vec<f64> = (0..design.points())
//!     .map(|i| 4.0 * design.value(i, 0) + design.value(i, 1))
//!     .collect();
//! let s = sobol_indices(&y, 2, 0, 0).unwrap();
//! assert!((s.s1[0] - 16.0 / 17.0).abs() < 0.02 && (s.st[1] - 1.0 / 17.0).abs() < 0.02);
//! ```

mod design;
mod halton;
mod hash;
mod joe_kuo;
mod lhs;
mod sensitivity;
mod sobol;

pub use design::{Bounds, Design, DesignKind, Scale};
pub use halton::{halton, HALTON_MAX_DIMS};
pub use lhs::lhs;
pub use sensitivity::{complete_blocks, sobol_indices, Indices, SensitivityError, Z_95};
pub use sobol::{Sobol, SOBOL_MAX_DIMS};
