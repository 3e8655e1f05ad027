//! The `design:` section: which car parameters are sampled, over what ranges, by which
//! design (DESIGN section 4 of the contracts; the README's "Designs" section).

use super::raw::RawDesign;
use super::validate;
use super::validate::{Checker, Num, Rule};
use super::{Axis, Spec, MAX_RUNS};
use crate::error::Loc;
use crate::error::SpecError;
use quarter_sweep_design::{Bounds, Design, DesignKind, Scale};
use quarter_sweep_model::{ModelKind, Param, Section};
use serde_saphyr::{Location, Spanned};

/// The sampled parameters of a spec and their design.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledDesign {
    /// The design (its parameter `j` is `params[j]`).
    pub design: Design,
    /// The sampled parameters, in the order `design.parameters` lists them.
    pub params: Vec<Param>,
    /// Where each parameter's range was written.
    locs: Vec<Location>,
}

impl SampledDesign {
    /// Number of points (runs per model and road realisation, times the other lists).
    pub fn points(&self) -> u64 {
        self.design.points()
    }

    /// The design's kind.
    pub fn kind(&self) -> DesignKind {
        self.design.kind()
    }

    /// Given points (`sweep evaluate`): `values` row by row, one column per parameter.
    pub(super) fn from_points(params: Vec<Param>, values: Vec<f64>) -> Self {
        let d = params.len();
        SampledDesign {
            design: Design::from_points(values, d),
            locs: vec![Location::UNKNOWN; d],
            params,
        }
    }
}

fn kinds() -> String {
    DesignKind::ALL.map(|k| k.name()).join(", ")
}

/// Reads `design:`: `None` for the grid (the default).
pub(super) fn parse(
    c: &Checker,
    raw: &Option<Spanned<RawDesign>>,
    models: &[ModelKind],
    warnings: &mut Vec<String>,
) -> Result<Option<SampledDesign>, SpecError> {
    let Some(raw) = raw else { return Ok(None) };
    let at = raw.referenced;
    let raw = &raw.value;
    let kind = match &raw.kind {
        None => DesignKind::Grid,
        Some(k) => DesignKind::from_name(&k.value).ok_or_else(|| {
            c.invalid(
                &k.referenced,
                "design.kind",
                format!("{:?}", k.value),
                kinds(),
            )
        })?,
    };
    if kind == DesignKind::Grid {
        for (given, key) in [
            (raw.samples.as_ref().map(|s| s.referenced), "design.samples"),
            (raw.seed.as_ref().map(|s| s.referenced), "design.seed"),
            (
                raw.parameters.as_ref().map(|s| s.referenced),
                "design.parameters",
            ),
        ] {
            if let Some(l) = given {
                return Err(c.invalid(
                    &l,
                    key,
                    "given for the grid",
                    "only with kind: sobol, halton, lhs or saltelli (the grid takes its values from the lists of each section)",
                ));
            }
        }
        return Ok(None);
    }
    let Some(params) = &raw.parameters else {
        return Err(c.invalid(
            &at,
            "design.parameters",
            "missing",
            format!(
                "a map of the sampled parameters, e.g. `parameters: {{air_spring.p0_pa: {{min: 0.4e6, max: 0.9e6}}}}` ({} samples each)",
                kind.name()
            ),
        ));
    };
    let list = &params.value.0;
    let max_params = kind.max_parameters();
    if list.is_empty() || list.len() > max_params {
        return Err(c.invalid(
            &params.referenced,
            "design.parameters",
            format!("{} parameters", list.len()),
            format!("1 to {max_params} parameters for kind {}", kind.name()),
        ));
    }
    let Some(samples) = &raw.samples else {
        return Err(c.invalid(
            &at,
            "design.samples",
            "missing",
            "the number of base points, e.g. `samples: 1024` (a power of 2 for sobol and saltelli)",
        ));
    };
    let d = list.len() as u64;
    let n = samples.value;
    let per_sample = if kind == DesignKind::Saltelli {
        d + 2
    } else {
        1
    };
    // Sobol' and LHS points are indexed by 32-bit integers.
    let cap = (MAX_RUNS / per_sample).min(1 << 32);
    if n == 0 || n > cap {
        let why = if kind == DesignKind::Saltelli {
            format!(" (saltelli runs samples x (d + 2) = samples x {per_sample})")
        } else {
            String::new()
        };
        return Err(c.invalid(
            &samples.referenced,
            "design.samples",
            n,
            format!("a whole number in [1, {cap}]{why}"),
        ));
    }
    if matches!(kind, DesignKind::Sobol | DesignKind::Saltelli) && !n.is_power_of_two() {
        let l = &samples.referenced;
        warnings.push(format!(
            "{}:{}:{}: design.samples = {n} is not a power of 2: the balance of Sobol' points (and the convergence of the indices) holds for 2^k points; {} or {} would keep it",
            c.file,
            l.line(),
            l.column(),
            n.next_power_of_two() / 2,
            n.next_power_of_two()
        ));
    }
    let seed = match (&raw.seed, kind) {
        (Some(s), DesignKind::Halton) => {
            return Err(c.invalid(
                &s.referenced,
                "design.seed",
                s.value,
                "no seed for halton (the sequence is not randomised); sobol and lhs take one",
            ))
        }
        (Some(s), _) => s.value,
        (None, _) => 1,
    };
    let mut bounds = Vec::with_capacity(list.len());
    let mut sampled: Vec<Param> = Vec::with_capacity(list.len());
    let mut locs = Vec::with_capacity(list.len());
    for (written, range) in list {
        let l = &range.referenced;
        let key = format!("design.parameters.{written}");
        let (section, name) = match written.split_once('.') {
            Some((s, k)) => (Some(s), k),
            None => (None, written.as_str()),
        };
        let known = || {
            let keys: Vec<String> = Param::ALL
                .iter()
                .filter(|p| p.def().words.is_empty())
                .map(|p| format!("{}.{}", p.def().section.key(), p.key()))
                .collect();
            format!("a car parameter `section.key`, one of {}", keys.join(", "))
        };
        let p =
            Param::from_key(name).ok_or_else(|| c.invalid(l, &key, "an unknown key", known()))?;
        let def = p.def();
        if let Some(s) = section {
            if Section::from_key(s) != Some(def.section) {
                return Err(c.invalid(
                    l,
                    &key,
                    "in the wrong section",
                    format!(
                        "{name} belongs in {} (write {}.{name})",
                        def.section.key(),
                        def.section.key()
                    ),
                ));
            }
        }
        if !def.words.is_empty() {
            return Err(c.invalid(
                l,
                &key,
                "a parameter written as words",
                format!(
                    "a numeric parameter; list the words of {name} in its section to sweep them"
                ),
            ));
        }
        if sampled.contains(&p) {
            return Err(c.invalid(l, &key, "given twice", "each parameter once"));
        }
        if !models.iter().any(|m| p.applies_to(*m)) {
            let names: Vec<&str> = models.iter().map(|m| m.name()).collect();
            return Err(c.invalid(
                l,
                &key,
                "used by no model of the spec",
                format!("a parameter of one of the models {}", names.join(", ")),
            ));
        }
        let rule = Rule::Registry(def.range, def.reason);
        for (v, which) in [(&range.value.min, "min"), (&range.value.max, "max")] {
            if !rule.ok(v.value) {
                return Err(c.invalid(
                    &v.referenced,
                    &format!("{key}.{which}"),
                    Num(v.value),
                    rule.describe(),
                ));
            }
        }
        let (min, max) = (range.value.min.value, range.value.max.value);
        if min >= max {
            return Err(c.invalid(
                &range.value.max.referenced,
                &format!("{key}.max"),
                Num(max),
                format!("more than min = {min}"),
            ));
        }
        let scale = match &range.value.scale {
            None => Scale::Linear,
            Some(s) => match s.value.as_str() {
                "linear" => Scale::Linear,
                "log" => Scale::Log,
                other => {
                    return Err(c.invalid(
                        &s.referenced,
                        &format!("{key}.scale"),
                        format!("{other:?}"),
                        "linear or log",
                    ))
                }
            },
        };
        if scale == Scale::Log && min <= 0.0 {
            return Err(c.invalid(
                &range.value.min.referenced,
                &format!("{key}.min"),
                Num(min),
                "more than 0 on a log scale",
            ));
        }
        bounds.push(Bounds { min, max, scale });
        sampled.push(p);
        locs.push(*l);
    }
    Ok(Some(SampledDesign {
        design: Design::new(kind, n, seed, bounds),
        params: sampled,
        locs,
    }))
}

/// Marks the sampled parameters' axes: their values are the range's ends (so that the
/// checks between parameters and of RK4's stability see the whole box), and a sampled
/// parameter may not also be given in its section.
pub(super) fn apply(c: &Checker, d: &SampledDesign, axes: &mut [Axis]) -> Result<(), SpecError> {
    for ((p, b), l) in d.params.iter().zip(d.design.bounds()).zip(&d.locs) {
        let axis = &mut axes[*p as usize];
        if let Some(given) = axis.loc {
            return Err(c.invalid(
                &given,
                &format!("{}.{}", axis.section_written, p.key()),
                "also sampled by the design",
                if d.kind() == DesignKind::Points {
                    "one place: it is a column of the points; remove it from the base spec, or the column".to_string()
                } else {
                    format!(
                        "one place: it is sampled by design.parameters at line {}; remove it here, or from the design",
                        l.line()
                    )
                },
            ));
        }
        axis.values = if b.min < b.max {
            vec![b.min, b.max]
        } else {
            vec![b.min]
        };
        axis.loc = Some(*l);
        axis.designed = true;
    }
    Ok(())
}

impl Spec {
    /// This spec as the base of `sweep evaluate`: its runs are the given points (in input
    /// order, `sample_id` the row) times its roads and models. The base may not have a
    /// design of its own, nor give a parameter the points set; the checks between
    /// parameters and of RK4's stability run again over the points' ranges. The spec's
    /// text (the footer's) gets a comment naming the points and their checksum, so that
    /// other points are another sweep.
    pub fn with_points(mut self, points: &crate::Points) -> Result<Self, SpecError> {
        let c = Checker { file: &points.file };
        if let Some(d) = &self.design {
            return Err(SpecError::Invalid {
                loc: Loc {
                    file: self.file.clone(),
                    line: None,
                    column: None,
                },
                key: "design".into(),
                value: format!("kind {}", d.kind().name()),
                allowed:
                    "no design in the base spec of `sweep evaluate`: the points are the design"
                        .into(),
            });
        }
        for p in &points.params {
            if !self.models.iter().any(|m| p.applies_to(*m)) {
                let names: Vec<&str> = self.models.iter().map(|m| m.name()).collect();
                return Err(c.invalid(
                    &Location::UNKNOWN,
                    p.key(),
                    "a column of the points used by no model of the base spec",
                    format!("a parameter of one of the models {}", names.join(", ")),
                ));
            }
        }
        let design = SampledDesign::from_points(points.params.clone(), points.values.clone());
        let base = Checker { file: &self.file };
        apply(&base, &design, &mut self.axes)?;
        let runs: u128 = self
            .models
            .iter()
            .map(|m| {
                self.axes
                    .iter()
                    .filter(|a| a.multiplies(*m))
                    .map(|a| a.values.len() as u128)
                    .product::<u128>()
            })
            .sum::<u128>()
            * u128::from(design.points())
            * self.road_cases.len() as u128;
        if runs > u128::from(MAX_RUNS) {
            return Err(SpecError::TooLarge {
                loc: c.file_loc(),
                runs,
                cap: MAX_RUNS,
                largest: format!(
                    "points ({}), roads and models of {}",
                    points.len(),
                    self.file
                ),
            });
        }
        validate::relations(&c, &self.axes, &self.models)?;
        validate::stability(&c, &self.axes, &self.models, &self.simulation, None)?;
        let keys: Vec<&str> = points.params.iter().map(|p| p.key()).collect();
        self.text.push_str(&format!(
            "\n# sweep evaluate: {} points of {} from {} (CRC-32 {})\n",
            points.len(),
            keys.join(", "),
            points.file,
            points.checksum
        ));
        self.design = Some(design);
        Ok(self)
    }
}
