//! The claims file: its schema (unknown keys are errors) and its checks, each error
//! naming the file and line.

use crate::ReportError;
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::path::Path;

/// A claims file: `claims:` a list of [`Claim`]s.
#[derive(Clone, Debug, PartialEq)]
pub struct Claims {
    /// The claims, in the order the table lists them.
    pub claims: Vec<Claim>,
    /// The seed's values of swept parameters (`v0_m3: 0.095`): in a sweep over them the
    /// claims table judges each claim at this point, and the "where" section marks it.
    pub seed_point: Vec<(String, f64)>,
}

/// One claim of the seed.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// A short name for the table.
    pub claim: String,
    /// The seed's words (a short quote).
    pub quote: String,
    /// The seed's section.
    pub section: String,
    /// The metric column it is about.
    pub metric: String,
    /// The road labels it is about (`step`, `bump`, `sine`, `iso8608 C`).
    pub roads: Vec<String>,
    /// What is claimed.
    pub kind: ClaimKind,
    /// Why ours differs, when it does (shown with the verdict `differs` or `does not hold`).
    pub reason: Option<String>,
}

/// A word or a list of words.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

/// The file's shape: every key of every kind, checked per kind after reading.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    claims: Vec<Spanned<RawClaim>>,
    seed_point: Option<std::collections::BTreeMap<String, f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawClaim {
    claim: String,
    quote: String,
    section: String,
    kind: String,
    metric: String,
    road: OneOrMany,
    reason: Option<String>,
    model: Option<String>,
    baseline: Option<String>,
    seed_value: Option<f64>,
    seed_unit: Option<String>,
    to_seed_unit: Option<f64>,
    tolerance_pct: Option<f64>,
    tolerance_points: Option<f64>,
    reading: Option<Reading>,
    pairs: Option<Vec<[String; 2]>>,
    models: Option<Vec<String>>,
}

/// The kinds of claim.
#[derive(Clone, Debug, PartialEq)]
pub enum ClaimKind {
    /// A model's value of the metric (the mean over its ok runs on the road).
    Value {
        /// The model.
        model: String,
        /// The seed's value.
        seed_value: f64,
        /// Its unit as the seed writes it.
        seed_unit: String,
        /// Our value is multiplied by this to be in the seed's unit (1 if omitted).
        to_seed_unit: Option<f64>,
        /// Relative tolerance that counts as reproduced, %.
        tolerance_pct: f64,
        /// Another reading of the seed's number: its value times `factor` in our unit,
        /// compared and shown in the reason (e.g. times in 10 ms units: 0.01).
        reading: Option<Reading>,
    },
    /// A model's percent reduction of the metric against a baseline model: the report's
    /// improvement, `100 (baseline - model) / baseline` run by run against the baseline's
    /// run on the same road realisation, then the mean.
    Reduction {
        /// The model.
        model: String,
        /// The baseline.
        baseline: String,
        /// The seed's reduction, %.
        seed_value: f64,
        /// Absolute tolerance that counts as reproduced, percentage points.
        tolerance_points: f64,
    },
    /// Each pair `[a, b]`: `a`'s metric is lower than `b`'s on every road.
    Lower {
        /// The pairs.
        pairs: Vec<[String; 2]>,
    },
    /// On every road the model with the lowest metric is one of `models`.
    Best {
        /// The models.
        models: Vec<String>,
    },
}

/// Another reading of a seed's number.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Reading {
    /// The seed's number times this is in our unit.
    pub factor: f64,
    /// What the reading assumes, in words (`the seed's times in 10 ms units`).
    pub assumes: String,
}

/// Why a claims file was refused.
fn bad(path: &Path, why: String) -> ReportError {
    ReportError::Claims {
        file: path.to_path_buf(),
        why,
    }
}

impl Claims {
    /// Reads and checks a claims file: unknown keys, missing keys and wrong types are
    /// errors with the line and column.
    pub fn load(path: &Path) -> Result<Self, ReportError> {
        let text = std::fs::read_to_string(path).map_err(|source| ReportError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(path, &text)
    }

    /// Parses claims text read from `path`.
    pub fn parse(path: &Path, text: &str) -> Result<Self, ReportError> {
        let raw: RawFile = serde_saphyr::from_str(text).map_err(|e| {
            let at = e
                .location()
                .map(|l| format!("{}:{}: ", l.line(), l.column()))
                .unwrap_or_default();
            let first = e.to_string();
            let first = first.lines().next().unwrap_or("").to_string();
            bad(path, format!("{at}{first}"))
        })?;
        let mut claims = Vec::with_capacity(raw.claims.len());
        let raw_claims = raw.claims;
        for sp in raw_claims {
            let l = sp.referenced;
            let c = sp.value;
            let at = |why: String| {
                bad(
                    path,
                    format!("{}:{}: claim {:?}: {why}", l.line(), l.column(), c.claim),
                )
            };
            // The keys of each kind: those it needs, and the optional ones it takes.
            let (needs, takes): (&[&str], &[&str]) = match c.kind.as_str() {
                "value" => (
                    &["model", "seed_value", "seed_unit", "tolerance_pct"],
                    &["to_seed_unit", "reading"],
                ),
                "reduction" => (
                    &["model", "baseline", "seed_value", "tolerance_points"],
                    &[],
                ),
                "lower" => (&["pairs"], &[]),
                "best" => (&["models"], &[]),
                other => {
                    return Err(at(format!(
                        "kind {other:?} is not one of value, reduction, lower, best"
                    )))
                }
            };
            let given: [(&str, bool); 10] = [
                ("model", c.model.is_some()),
                ("baseline", c.baseline.is_some()),
                ("seed_value", c.seed_value.is_some()),
                ("seed_unit", c.seed_unit.is_some()),
                ("to_seed_unit", c.to_seed_unit.is_some()),
                ("tolerance_pct", c.tolerance_pct.is_some()),
                ("tolerance_points", c.tolerance_points.is_some()),
                ("reading", c.reading.is_some()),
                ("pairs", c.pairs.is_some()),
                ("models", c.models.is_some()),
            ];
            for (key, is) in given {
                if is && !needs.contains(&key) && !takes.contains(&key) {
                    return Err(at(format!(
                        "`{key}` is not a key of a {} claim (it takes {})",
                        c.kind,
                        needs
                            .iter()
                            .chain(takes)
                            .copied()
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
                if !is && needs.contains(&key) {
                    return Err(at(format!("a {} claim needs `{key}`", c.kind)));
                }
            }
            for t in [c.tolerance_pct, c.tolerance_points, c.to_seed_unit]
                .into_iter()
                .flatten()
            {
                if !(t.is_finite() && t >= 0.0) {
                    return Err(at(format!("{t} is not a finite number >= 0")));
                }
            }
            let kind = match c.kind.as_str() {
                "value" => ClaimKind::Value {
                    model: c.model.clone().unwrap_or_default(),
                    seed_value: c.seed_value.unwrap_or_default(),
                    seed_unit: c.seed_unit.clone().unwrap_or_default(),
                    to_seed_unit: c.to_seed_unit,
                    tolerance_pct: c.tolerance_pct.unwrap_or_default(),
                    reading: c.reading.clone(),
                },
                "reduction" => ClaimKind::Reduction {
                    model: c.model.clone().unwrap_or_default(),
                    baseline: c.baseline.clone().unwrap_or_default(),
                    seed_value: c.seed_value.unwrap_or_default(),
                    tolerance_points: c.tolerance_points.unwrap_or_default(),
                },
                "lower" => ClaimKind::Lower {
                    pairs: c.pairs.clone().unwrap_or_default(),
                },
                _ => ClaimKind::Best {
                    models: c.models.clone().unwrap_or_default(),
                },
            };
            let roads = match c.road {
                OneOrMany::One(r) => vec![r],
                OneOrMany::Many(v) => v,
            };
            if roads.is_empty() {
                return Err(bad(
                    path,
                    format!(
                        "{}:{}: claim {:?}: `road` is empty",
                        l.line(),
                        l.column(),
                        c.claim
                    ),
                ));
            }
            claims.push(Claim {
                claim: c.claim,
                quote: c.quote,
                section: c.section,
                metric: c.metric,
                roads,
                kind,
                reason: c.reason,
            });
        }
        let seed_point = raw.seed_point.unwrap_or_default().into_iter().collect();
        Ok(Claims { claims, seed_point })
    }
}
