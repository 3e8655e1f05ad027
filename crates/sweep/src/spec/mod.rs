//! The YAML spec: raw serde shapes ([`raw`]), then a checked [`Spec`].
//!
//! Parsing is in two stages. serde-saphyr turns the text into the raw structs (unknown
//! keys and wrong types are errors with line and column); [`Spec::parse`] then checks
//! every value against its allowed range ([`validate`]; car parameters from the
//! registry, [`quarter_sweep_model::registry`]) and the rules between parameters, checks
//! RK4 stability, and expands the grids and the roads ([`roads`]). Nothing is simulated
//! before the whole spec is valid.

mod design;
pub(crate) mod orifice;
mod raw;
mod roads;
mod text;
mod validate;

pub use design::SampledDesign;

pub use roads::road_seed;

use crate::error::{Loc, SpecError};
use quarter_sweep_model::{ControlMode, ModelKind, Param, Road, RoadClass, RoadKind, Section};
use raw::{RawModels, RawSection, RawSpec};
use serde_saphyr::{Location, Spanned};
use text::{speed_warnings, yaml_error};
use validate::{Checker, Rule};

/// Largest spec file read, in bytes (16 MiB; the largest committed spec is a few kB).
pub const MAX_SPEC_BYTES: u64 = 16 << 20;

/// Largest sweep accepted, in runs.
pub const MAX_RUNS: u64 = 100_000_000;

/// |lambda_max| dt bound for explicit RK4 (its stability region reaches 2.78 on the
/// negative real axis and 2.83 on the imaginary axis; 2.5 leaves a margin).
pub const RK4_STABILITY_LIMIT: f64 = 2.5;

/// One car-parameter axis of the sweep (every registry parameter has one, most with one
/// value).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The parameter.
    pub param: Param,
    /// The section as the spec wrote it (`control` or its old name `skyhook`).
    pub section_written: String,
    /// Values, in spec order.
    pub values: Vec<f64>,
    /// Where the values were written, if they were.
    pub loc: Option<Location>,
    /// Whether the design samples this parameter: its values are then the ends of its
    /// range, and it does not multiply the runs (the design's points do).
    pub designed: bool,
}

/// `warmup_s` below `duration_s`. The warm-up is the window's start on the sine and
/// iso8608 roads only (step and bump runs are measured over `[0, duration_s]`), so a spec
/// without them may run for less than the default warm-up; a `warmup_s` written in the
/// spec must be below `duration_s` whatever its roads.
fn check_warmup(
    c: &Checker,
    sim: &Simulation,
    warm_loc: Option<Location>,
    dur_loc: Location,
    road_cases: &[RoadCase],
) -> Result<(), SpecError> {
    let (warmup_s, duration_s) = (sim.warmup_s, sim.duration_s);
    if warmup_s < duration_s {
        return Ok(());
    }
    match warm_loc {
        Some(l) => Err(c.invalid(
            &l,
            "simulation.warmup_s",
            warmup_s,
            format!("warmup_s must be less than duration_s = {duration_s}"),
        )),
        None if road_cases.iter().any(|r| r.kind.is_stationary()) => Err(c.invalid(
            &dur_loc,
            "simulation.duration_s",
            duration_s,
            format!(
                "more than the sine and iso8608 roads' warm-up, simulation.warmup_s = \
                 {warmup_s} by default (or set simulation.warmup_s below {duration_s})"
            ),
        )),
        None => Ok(()),
    }
}

/// `name` is the default output directory `out/NAME`: one plain path component, so that a
/// spec cannot write outside `out/`.
fn check_name(c: &Checker, n: &Spanned<String>) -> Result<(), SpecError> {
    let v = &n.value;
    let bad = v.is_empty()
        || v == "."
        || v == ".."
        || v.len() > 200
        || v.chars()
            .any(|ch| ch == '/' || ch == '\\' || ch.is_control());
    if bad {
        return Err(c.invalid(
            &n.referenced,
            "name",
            format!("{v:?}"),
            "one plain directory name (1 to 200 bytes, no `/`, `\\` or control characters, \
             not `.` or `..`): it names the default output directory out/NAME",
        ));
    }
    Ok(())
}

/// The car at the first value of every axis.
pub fn first_car(axes: &[Axis]) -> quarter_sweep_model::CarParams {
    let mut car = quarter_sweep_model::CarParams::default();
    for a in axes {
        car[a.param] = a.values[0];
    }
    car
}

impl Axis {
    /// Spec key, also the output column name.
    pub fn key(&self) -> &'static str {
        self.param.key()
    }

    /// Whether the parameter is one of `model`'s (a sampled one too).
    pub fn applies_to(&self, model: ModelKind) -> bool {
        self.param.applies_to(model)
    }

    /// Whether the axis's values multiply `model`'s runs (a sampled parameter's do not).
    pub fn multiplies(&self, model: ModelKind) -> bool {
        !self.designed && self.applies_to(model)
    }

    /// The smallest value.
    pub fn min(&self) -> f64 {
        self.values.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The largest value.
    pub fn max(&self) -> f64 {
        self.values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The registered model names, for messages.
fn model_names() -> String {
    ModelKind::ALL.map(|m| m.name()).join(", ")
}

/// Simulation settings (scalars: they are not swept).
#[derive(Clone, Debug, PartialEq)]
pub struct Simulation {
    /// RK4 step, s.
    pub dt_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Start of the metric window, s.
    pub warmup_s: f64,
    /// Skyhook control timing.
    pub control: ControlMode,
    /// Root seed of every random road.
    pub seed: u64,
    /// `duration_s / dt_s`.
    pub n_steps: usize,
    /// First step index in the metric window, `ceil(warmup_s / dt_s)`.
    pub warmup_steps: usize,
}

/// One road realisation: a road with all its parameters fixed.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadCase {
    /// The road's kind.
    pub kind: RoadKind,
    /// The road, with its seed.
    pub road: Road,
    /// Class, for iso8608 given by class.
    pub class: Option<RoadClass>,
    /// Speed, m/s, for bump and iso8608.
    pub speed_mps: Option<f64>,
    /// Replicate, for iso8608.
    pub replicate: Option<u32>,
    /// Values of this road's numeric keys (for the output's swept columns).
    pub params: Vec<(&'static str, f64)>,
}

/// A `record` filter: runs matching every given field get a time series.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RecordFilter {
    /// Model name.
    pub model: Option<ModelKind>,
    /// Road kind.
    pub road: Option<RoadKind>,
    /// Road class letter.
    pub road_class: Option<RoadClass>,
    /// Replicate.
    pub replicate: Option<u32>,
}

impl RecordFilter {
    /// Whether a run of `model` on `case` matches.
    pub fn matches(&self, model: ModelKind, case: &RoadCase) -> bool {
        self.model.is_none_or(|m| m == model)
            && self.road.is_none_or(|r| r == case.kind)
            && self.road_class.is_none_or(|c| Some(c) == case.class)
            && self.replicate.is_none_or(|r| Some(r) == case.replicate)
    }
}

/// A checked spec.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// The file name as given.
    pub file: String,
    /// The full spec text (stored in the output's footer).
    pub text: String,
    /// Sweep name.
    pub name: String,
    /// Simulation settings.
    pub simulation: Simulation,
    /// Models, in spec order.
    pub models: Vec<ModelKind>,
    /// One axis per registry parameter, in registry (expansion) order.
    pub axes: Vec<Axis>,
    /// Road realisations, in expansion order.
    pub road_cases: Vec<RoadCase>,
    /// Time-series filters.
    pub record: Vec<RecordFilter>,
    /// The design of the sampled parameters; `None` for the grid.
    pub design: Option<SampledDesign>,
    /// Values that are allowed but look like a slip (a speed in km/h), each with its
    /// `file:line:column`: `sweep check` prints them, `sweep run` says them on stderr.
    pub warnings: Vec<String>,
}

impl Spec {
    /// Parses and checks spec bytes read from `file`.
    pub fn parse(file: &str, bytes: &[u8]) -> Result<Self, SpecError> {
        let text = match std::str::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => {
                let good = &bytes[..e.valid_up_to()];
                let line = good.iter().filter(|b| **b == b'\n').count() as u64 + 1;
                let col = good.iter().rev().take_while(|b| **b != b'\n').count() as u64 + 1;
                return Err(SpecError::NotUtf8 {
                    loc: Loc {
                        file: file.into(),
                        line: Some(line),
                        column: Some(col),
                    },
                });
            }
        };
        if let Some(at) = bytes.iter().position(|b| *b == 0) {
            let good = &bytes[..at];
            let line = good.iter().filter(|b| **b == b'\n').count() as u64 + 1;
            let col = good.iter().rev().take_while(|b| **b != b'\n').count() as u64 + 1;
            return Err(SpecError::NotText {
                loc: Loc {
                    file: file.into(),
                    line: Some(line),
                    column: Some(col),
                },
            });
        }
        let has_content = text
            .lines()
            .any(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#') && l.trim() != "---");
        if !has_content {
            return Err(SpecError::Empty { file: file.into() });
        }
        // An unknown tag (`!foo 0.001`) is an error, never silently dropped.
        let options = serde_saphyr::options! { reject_unsupported_tags: true };
        // A `~` (or empty) value is an error too, never read as "not given".
        serde_saphyr::from_str_with_options::<raw::NoNulls>(text, options.clone())
            .map_err(|e| yaml_error(file, text, &e))?;
        let raw: RawSpec = serde_saphyr::from_str_with_options(text, options)
            .map_err(|e| yaml_error(file, text, &e))?;
        Self::from_raw(file, text, raw)
    }

    /// Reads and checks a spec file.
    /// Only a regular file (or a link to one) of at most [`MAX_SPEC_BYTES`] is read: a
    /// device such as `/dev/zero` or a FIFO is refused before it is opened for reading.
    pub fn load(path: &std::path::Path) -> Result<Self, SpecError> {
        use std::io::Read;
        let file = path.display().to_string();
        let read_err = |source| SpecError::Read {
            file: file.clone(),
            source,
        };
        let meta = std::fs::metadata(path).map_err(read_err)?;
        if !meta.is_file() {
            let what = if meta.is_dir() {
                "a directory"
            } else {
                "not a regular file (a device, FIFO or socket)"
            };
            return Err(SpecError::NotAFile {
                file: file.clone(),
                what,
            });
        }
        if meta.len() > MAX_SPEC_BYTES {
            return Err(SpecError::TooBig {
                file: file.clone(),
                bytes: meta.len(),
                max: MAX_SPEC_BYTES,
            });
        }
        // Bounded also when the size on disk says nothing (files of /proc report 0).
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_SPEC_BYTES + 1).read_to_end(&mut bytes))
            .map_err(read_err)?;
        if bytes.len() as u64 > MAX_SPEC_BYTES {
            return Err(SpecError::TooBig {
                file: file.clone(),
                bytes: bytes.len() as u64,
                max: MAX_SPEC_BYTES,
            });
        }
        Self::parse(&file, &bytes)
    }

    fn from_raw(file: &str, text: &str, raw: RawSpec) -> Result<Self, SpecError> {
        let c = Checker { file };
        if let Some(n) = &raw.name {
            check_name(&c, n)?;
        }
        let name = raw.name.map(|n| n.value).unwrap_or_else(|| {
            std::path::Path::new(file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "sweep".into())
        });

        let sim = raw.simulation.unwrap_or_default();
        let (dt_s, dt_loc) =
            c.scalar(&sim.dt_s, "simulation.dt_s", 1e-3, Rule::Range(1e-6, 0.1))?;
        let (duration_s, dur_loc) = c.scalar(
            &sim.duration_s,
            "simulation.duration_s",
            20.0,
            Rule::Range(1e-3, 1e6),
        )?;
        let (warmup_s, warm_loc) =
            c.scalar(&sim.warmup_s, "simulation.warmup_s", 2.0, Rule::NonNegative)?;
        let dur_l = dur_loc.or(dt_loc).unwrap_or(Location::UNKNOWN);
        let steps_f = duration_s / dt_s;
        let n_steps = steps_f.round();
        if (steps_f - n_steps).abs() > 1e-6 * n_steps.max(1.0) {
            return Err(c.invalid(
                &dur_l,
                "simulation.duration_s",
                duration_s,
                format!(
                    "a whole number of dt_s = {dt_s} steps (nearest: {})",
                    n_steps * dt_s
                ),
            ));
        }
        if n_steps > 1e9 {
            return Err(c.invalid(
                &dur_l,
                "simulation.duration_s",
                duration_s,
                format!("at most 1e9 steps of dt_s = {dt_s}"),
            ));
        }
        let n_steps = n_steps as usize;
        let warmup_steps = ((warmup_s / dt_s) - 1e-9).ceil().max(0.0) as usize;
        let control = match &sim.control {
            None => ControlMode::PerStep,
            Some(s) => match s.value.as_str() {
                "per_step" => ControlMode::PerStep,
                "per_stage" => ControlMode::PerStage,
                other => {
                    return Err(c.invalid(
                        &s.referenced,
                        "simulation.control",
                        format!("{other:?}"),
                        "per_step or per_stage",
                    ))
                }
            },
        };
        let seed = sim.seed.map(|s| s.value).unwrap_or(1);
        let simulation = Simulation {
            dt_s,
            duration_s,
            warmup_s,
            control,
            seed,
            n_steps,
            warmup_steps,
        };

        let models = match &raw.models {
            None => ModelKind::SEED.to_vec(),
            Some(Spanned {
                value: RawModels::Word(word),
                referenced,
                ..
            }) => {
                if word != "all" {
                    return Err(c.invalid(
                        referenced,
                        "models",
                        format!("{word:?}"),
                        format!("`all` or a list of {}", model_names()),
                    ));
                }
                ModelKind::ALL.to_vec()
            }
            Some(Spanned {
                value: RawModels::List(list),
                referenced,
                ..
            }) => {
                if list.is_empty() {
                    return Err(c.invalid(
                        referenced,
                        "models",
                        "[]",
                        format!("`all` or a non-empty list of {}", model_names()),
                    ));
                }
                let mut out = Vec::new();
                for m in list {
                    let kind = ModelKind::from_name(&m.value).ok_or_else(|| {
                        c.invalid(
                            &m.referenced,
                            "models",
                            format!("{:?}", m.value),
                            format!("`all` or a list of {}", model_names()),
                        )
                    })?;
                    if out.contains(&kind) {
                        return Err(c.invalid(
                            &m.referenced,
                            "models",
                            &m.value,
                            "each model once",
                        ));
                    }
                    out.push(kind);
                }
                out
            }
        };

        let mut warnings = speed_warnings(file, text);
        let design = design::parse(&c, &raw.design, &models, &mut warnings)?;
        let points = design.as_ref().map_or(1, |d| d.points());

        let mut sections: Vec<(&str, Section, &RawSection)> = Vec::new();
        for (written, raw_section) in [
            ("vehicle", &raw.vehicle),
            ("air_spring", &raw.air_spring),
            ("control", &raw.control),
            ("skyhook", &raw.skyhook),
            ("tire", &raw.tire),
        ] {
            if let Some(s) = raw_section {
                let section = Section::from_key(written).expect("a registry section");
                sections.push((written, section, s));
            }
        }
        // Counted before anything is expanded: a grid of 1e8 steps is 800 MB of values.
        let (runs, mut sizes) = validate::count_runs(&sections, &models, &raw.roads.value, points);
        if runs > u128::from(MAX_RUNS) {
            sizes.sort_by_key(|s| std::cmp::Reverse(s.1));
            let largest = sizes
                .iter()
                .take(3)
                .map(|(k, n)| format!("{k} ({n})"))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(SpecError::TooLarge {
                loc: c.file_loc(),
                runs,
                cap: MAX_RUNS,
                largest,
            });
        }
        let mut axes = validate::axes(&c, &sections)?;
        if let Some(d) = &design {
            design::apply(&c, d, &mut axes)?;
        }
        validate::relations(&c, &axes, &models)?;
        validate::stability(&c, &axes, &models, &simulation, dt_loc)?;

        let road_cases = roads::road_cases(&c, &raw.roads, seed)?;
        check_warmup(&c, &simulation, warm_loc, dur_l, &road_cases)?;

        let mut record = Vec::new();
        for r in raw.record.iter().flatten() {
            let l = &r.referenced;
            let v = &r.value;
            let model = match &v.model {
                None => None,
                Some(m) => Some(ModelKind::from_name(m).ok_or_else(|| {
                    c.invalid(l, "record.model", format!("{m:?}"), model_names())
                })?),
            };
            if let Some(road) = &v.road {
                if RoadKind::from_name(road).is_none() {
                    return Err(c.invalid(
                        l,
                        "record.road",
                        format!("{road:?}"),
                        "one of step, bump, sine, iso8608",
                    ));
                }
            }
            let road_class = match &v.road_class {
                None => None,
                Some(s) => Some(RoadClass::from_letter(s).ok_or_else(|| {
                    c.invalid(
                        l,
                        "record.road_class",
                        format!("{s:?}"),
                        "a class letter A-H",
                    )
                })?),
            };
            record.push(RecordFilter {
                model,
                road: v.road.as_deref().and_then(RoadKind::from_name),
                road_class,
                replicate: v.replicate,
            });
        }

        let spec = Spec {
            file: file.into(),
            text: text.into(),
            name,
            simulation,
            models,
            axes,
            road_cases,
            record,
            design,
            warnings,
        };
        debug_assert_eq!(
            spec.total_runs(),
            runs,
            "count_runs disagrees with the expansion"
        );
        Ok(spec)
    }

    /// Points of the design: 1 for the grid.
    pub fn design_points(&self) -> u64 {
        self.design.as_ref().map_or(1, |d| d.points())
    }

    /// Runs of one model on one road realisation: the design's points times the product
    /// of the axes that multiply the model.
    pub fn runs_per_case(&self, model: ModelKind) -> u128 {
        let grid: u128 = self
            .axes
            .iter()
            .filter(|a| a.multiplies(model))
            .map(|a| a.values.len() as u128)
            .product();
        grid * u128::from(self.design_points())
    }

    /// Total runs in the sweep.
    pub fn total_runs(&self) -> u128 {
        let per_model: u128 = self.models.iter().map(|m| self.runs_per_case(*m)).sum();
        per_model * self.road_cases.len() as u128
    }
}
