//! A design: a kind, a number of samples, a seed and the parameters' ranges, mapping a
//! point index to parameter values.

use crate::halton::{halton, HALTON_MAX_DIMS};
use crate::lhs::lhs;
use crate::sobol::{Sobol, SOBOL_MAX_DIMS};

/// How the points of a design are placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DesignKind {
    /// The cartesian product of the listed values (no sampled parameters).
    Grid,
    /// A scrambled Sobol' sequence (seeded).
    Sobol,
    /// The Halton sequence (not seeded).
    Halton,
    /// A Latin hypercube (seeded).
    Lhs,
    /// Saltelli's layout for Sobol' indices on a scrambled Sobol' base.
    Saltelli,
    /// A table of points given from outside (`sweep evaluate`); not a spec word.
    Points,
}

impl DesignKind {
    /// Every kind a spec may name, in the order the spec reference lists them.
    pub const ALL: [Self; 5] = [
        Self::Grid,
        Self::Sobol,
        Self::Halton,
        Self::Lhs,
        Self::Saltelli,
    ];

    /// The spec word.
    pub fn name(self) -> &'static str {
        match self {
            Self::Grid => "grid",
            Self::Sobol => "sobol",
            Self::Halton => "halton",
            Self::Lhs => "lhs",
            Self::Saltelli => "saltelli",
            Self::Points => "points",
        }
    }

    /// The kind a spec word names.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Most sampled parameters this kind takes.
    pub fn max_parameters(self) -> usize {
        match self {
            Self::Grid => 0,
            Self::Sobol => SOBOL_MAX_DIMS,
            Self::Halton => HALTON_MAX_DIMS,
            Self::Lhs => usize::MAX,
            Self::Saltelli => SOBOL_MAX_DIMS / 2,
            Self::Points => usize::MAX,
        }
    }
}

/// How a sampled parameter's unit coordinate maps to its range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// `min + u (max - min)`.
    Linear,
    /// `min (max / min)^u`: uniform in the logarithm (needs `min > 0`).
    Log,
}

impl Scale {
    /// The spec word.
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Log => "log",
        }
    }
}

/// The range of one sampled parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// The mapping from `[0, 1)`.
    pub scale: Scale,
}

impl Bounds {
    /// The value at unit coordinate `u` in `[0, 1)`: always in `[min, max]`.
    pub fn at(&self, u: f64) -> f64 {
        let v = match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            Scale::Log => (self.min.ln() + u * (self.max / self.min).ln()).exp(),
        };
        v.clamp(self.min, self.max)
    }
}

/// A design of `points()` points over `bounds.len()` parameters. A point is a function
/// of its index alone.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    kind: DesignKind,
    samples: u64,
    seed: u64,
    bounds: Vec<Bounds>,
    sobol: Option<Sobol>,
    /// The points of a [`DesignKind::Points`] design, row by row.
    table: Vec<f64>,
}

impl Design {
    /// A design of `kind` with `samples` base points (Saltelli: `samples (d + 2)` points)
    /// drawn from `seed` over the parameter ranges `bounds`.
    ///
    /// # Panics
    /// If there are more parameters than [`DesignKind::max_parameters`], or `samples`
    /// is 0 or (for `lhs`) above 2^32 (the spec checks all of it first).
    pub fn new(kind: DesignKind, samples: u64, seed: u64, bounds: Vec<Bounds>) -> Self {
        assert!(
            bounds.len() <= kind.max_parameters(),
            "{} parameters",
            bounds.len()
        );
        assert!(samples >= 1, "a design of no samples");
        assert!(
            kind != DesignKind::Lhs || samples <= 1 << 32,
            "{samples} LHS strata"
        );
        let sobol = match kind {
            DesignKind::Sobol => Some(Sobol::new(bounds.len(), Some(seed))),
            DesignKind::Saltelli => Some(Sobol::new(2 * bounds.len(), Some(seed))),
            _ => None,
        };
        Design {
            kind,
            samples,
            seed,
            bounds,
            sobol,
            table: Vec::new(),
        }
    }

    /// A design of given points: `rows` holds `n` points of `d` values each, row by row;
    /// each parameter's bounds are its smallest and largest value.
    ///
    /// # Panics
    /// If `rows.len()` is not a positive multiple of `d`.
    pub fn from_points(rows: Vec<f64>, d: usize) -> Self {
        assert!(
            d >= 1 && !rows.is_empty() && rows.len().is_multiple_of(d),
            "{} values of {d}",
            rows.len()
        );
        let n = rows.len() / d;
        let bounds = (0..d)
            .map(|j| {
                let col = rows.iter().skip(j).step_by(d);
                Bounds {
                    min: col.clone().copied().fold(f64::INFINITY, f64::min),
                    max: col.copied().fold(f64::NEG_INFINITY, f64::max),
                    scale: Scale::Linear,
                }
            })
            .collect();
        Design {
            kind: DesignKind::Points,
            samples: n as u64,
            seed: 0,
            bounds,
            sobol: None,
            table: rows,
        }
    }

    /// The kind.
    pub fn kind(&self) -> DesignKind {
        self.kind
    }

    /// Base points as given (`samples`).
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The parameters' ranges, in order.
    pub fn bounds(&self) -> &[Bounds] {
        &self.bounds
    }

    /// Number of points: `samples`, or `samples (d + 2)` for Saltelli.
    pub fn points(&self) -> u64 {
        match self.kind {
            DesignKind::Saltelli => self.samples * (self.bounds.len() as u64 + 2),
            _ => self.samples,
        }
    }

    /// Unit coordinate of parameter `dim` at point `index`, in `[0, 1)`.
    pub fn unit(&self, index: u64, dim: usize) -> f64 {
        match self.kind {
            DesignKind::Grid => 0.0,
            DesignKind::Points => {
                let b = &self.bounds[dim];
                let v = self.value(index, dim);
                if b.max > b.min {
                    (v - b.min) / (b.max - b.min)
                } else {
                    0.0
                }
            }
            DesignKind::Sobol => self.sobol_unit(index, dim),
            DesignKind::Halton => halton(index, dim),
            DesignKind::Lhs => lhs(index, dim, self.samples, self.seed),
            DesignKind::Saltelli => {
                let d = self.bounds.len() as u64;
                let (base, row) = (index / (d + 2), index % (d + 2));
                // SALib's `sample.sobol` without second order: A, AB_1..AB_d, B.
                let from_b = row == d + 1 || row == dim as u64 + 1;
                let column = if from_b { self.bounds.len() + dim } else { dim };
                self.sobol_unit(base, column)
            }
        }
    }

    fn sobol_unit(&self, index: u64, dim: usize) -> f64 {
        self.sobol
            .as_ref()
            .expect("a Sobol design has its sequence")
            .unit(index, dim)
    }

    /// Value of parameter `dim` at point `index` (a given point's value as given).
    pub fn value(&self, index: u64, dim: usize) -> f64 {
        if self.kind == DesignKind::Points {
            return self.table[index as usize * self.bounds.len() + dim];
        }
        self.bounds[dim].at(self.unit(index, dim))
    }
}
