//! The YAML spec: raw serde shape, then a checked [`Spec`].
//!
//! Parsing is in two stages. serde-saphyr turns the text into the raw structs below
//! (unknown keys and wrong types are errors with line and column); [`Spec::from_raw`] then
//! checks every value against its allowed range and the cross-parameter rules, and
//! expands the grids. Nothing is simulated before the whole spec is valid.

use crate::error::{Loc, SpecError};
use crate::param::Param;
use quarter_sweep_analysis::LinearQuarterCar;
use quarter_sweep_model::{
    effective_area_m2, AirSpring, AirSpringParams, CarParams, ControlMode, Cutoff, DamperKind,
    Iso8608, ModelKind, Road, RoadClass, SpringKind, SEED_CUTOFF_HZ,
};
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use serde_saphyr::{Location, Spanned};
use std::fmt;

/// Largest sweep accepted, in runs.
pub const MAX_RUNS: u64 = 100_000_000;

/// |lambda_max| dt bound for explicit RK4 (its stability region reaches 2.78 on the
/// negative real axis and 2.83 on the imaginary axis; 2.5 leaves a margin).
pub const RK4_STABILITY_LIMIT: f64 = 2.5;

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    name: Option<Spanned<String>>,
    simulation: Option<RawSimulation>,
    vehicle: Option<RawVehicle>,
    air_spring: Option<RawAir>,
    skyhook: Option<RawSkyhook>,
    models: Option<Spanned<Vec<Spanned<String>>>>,
    roads: Spanned<Vec<RawRoad>>,
    record: Option<Vec<Spanned<RawRecord>>>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    dt_s: Option<Spanned<f64>>,
    duration_s: Option<Spanned<f64>>,
    warmup_s: Option<Spanned<f64>>,
    control: Option<Spanned<String>>,
    seed: Option<Spanned<u64>>,
}

type P = Option<Spanned<Param>>;

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    sprung_mass_kg: P,
    unsprung_mass_kg: P,
    spring_stiffness_n_per_m: P,
    tire_stiffness_n_per_m: P,
    damping_n_s_per_m: P,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawAir {
    p0_pa: P,
    pa_pa: P,
    v0_m3: P,
    polytropic_n: P,
    h0_m: P,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawSkyhook {
    zeta_sky: P,
    c_min_n_s_per_m: P,
    c_max_n_s_per_m: P,
}

#[derive(Deserialize, Debug)]
#[serde(rename_all = "snake_case")]
enum RawRoad {
    Step(RawStep),
    Bump(RawBump),
    Sine(RawSine),
    Iso8608(RawIso),
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawStep {
    amplitude_m: P,
    t0_s: P,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawBump {
    height_m: P,
    length_m: P,
    speed_mps: P,
    t0_s: P,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawSine {
    amplitude_m: P,
    frequency_hz: P,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawIso {
    class: Option<Spanned<ClassList>>,
    gd_n0_m3: P,
    speed_mps: P,
    replicates: Option<Spanned<u32>>,
    cutoff_hz: P,
    cutoff_cycles_per_m: P,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawRecord {
    model: Option<String>,
    road: Option<String>,
    road_class: Option<String>,
    replicate: Option<u32>,
}

/// `class: C` or `class: [A, B, C]`.
#[derive(Debug)]
struct ClassList(Vec<String>);

impl<'de> Deserialize<'de> for ClassList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ClassList;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a road class letter A-H or a list of them")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ClassList, E> {
                Ok(ClassList(vec![v.to_string()]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<ClassList, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element::<String>()? {
                    out.push(v);
                }
                Ok(ClassList(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// Which models a parameter axis multiplies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Applies {
    /// Every model.
    All,
    /// Passive dampers only (`c_s`).
    Passive,
    /// Linear springs, and skyhook dampers through `c_sky = 2 zeta sqrt(k_s m_s)`.
    LinearOrSkyhook,
    /// Air springs only.
    Air,
    /// Skyhook dampers only.
    Skyhook,
}

impl Applies {
    /// Whether the axis applies to `model`.
    pub fn to(self, model: ModelKind) -> bool {
        match self {
            Applies::All => true,
            Applies::Passive => model.damper == DamperKind::Passive,
            Applies::LinearOrSkyhook => {
                model.spring == SpringKind::Linear || model.damper == DamperKind::Skyhook
            }
            Applies::Air => model.spring == SpringKind::Air,
            Applies::Skyhook => model.damper == DamperKind::Skyhook,
        }
    }
}

/// One car-parameter axis of the sweep (all thirteen exist, most with one value).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Spec key, also the output column name.
    pub key: &'static str,
    /// Spec section (`vehicle`, `air_spring`, `skyhook`).
    pub section: &'static str,
    /// Values, in spec order.
    pub values: Vec<f64>,
    /// Which models it multiplies.
    pub applies: Applies,
}

impl Axis {
    /// The car field this axis sets.
    fn field<'c>(&self, car: &'c mut CarParams) -> &'c mut f64 {
        match self.key {
            "sprung_mass_kg" => &mut car.sprung_mass_kg,
            "unsprung_mass_kg" => &mut car.unsprung_mass_kg,
            "spring_stiffness_n_per_m" => &mut car.spring_stiffness_n_per_m,
            "tire_stiffness_n_per_m" => &mut car.tire_stiffness_n_per_m,
            "damping_n_s_per_m" => &mut car.damping_n_s_per_m,
            "p0_pa" => &mut car.air.p0_pa,
            "pa_pa" => &mut car.air.pa_pa,
            "v0_m3" => &mut car.air.v0_m3,
            "polytropic_n" => &mut car.air.polytropic_n,
            "h0_m" => &mut car.air.h0_m,
            "zeta_sky" => &mut car.skyhook.zeta_sky,
            "c_min_n_s_per_m" => &mut car.skyhook.c_min_n_s_per_m,
            "c_max_n_s_per_m" => &mut car.skyhook.c_max_n_s_per_m,
            other => unreachable!("unknown axis {other}"),
        }
    }

    /// Sets this axis's parameter on a car.
    pub fn set(&self, car: &mut CarParams, value: f64) {
        *self.field(car) = value;
    }

    /// Reads this axis's parameter from a car.
    pub fn get(&self, car: &CarParams) -> f64 {
        let mut copy = *car;
        *self.field(&mut copy)
    }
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
    /// `step`, `bump`, `sine` or `iso8608`.
    pub kind: &'static str,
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
    pub road: Option<String>,
    /// Road class letter.
    pub road_class: Option<RoadClass>,
    /// Replicate.
    pub replicate: Option<u32>,
}

impl RecordFilter {
    /// Whether a run of `model` on `case` matches.
    pub fn matches(&self, model: ModelKind, case: &RoadCase) -> bool {
        self.model.is_none_or(|m| m == model)
            && self.road.as_deref().is_none_or(|r| r == case.kind)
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
    /// The thirteen car-parameter axes, in the documented order.
    pub axes: Vec<Axis>,
    /// Road realisations, in expansion order.
    pub road_cases: Vec<RoadCase>,
    /// Time-series filters.
    pub record: Vec<RecordFilter>,
}

fn loc(file: &str, l: &Location) -> Loc {
    let line = l.line();
    Loc {
        file: file.to_string(),
        line: (line > 0).then_some(line),
        column: (line > 0).then_some(l.column()),
    }
}

/// Range rule for a numeric key.
#[derive(Clone, Copy)]
enum Rule {
    Positive,
    NonNegative,
    NonZero,
    Range(f64, f64),
}

impl Rule {
    fn ok(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Rule::Positive => v > 0.0,
                Rule::NonNegative => v >= 0.0,
                Rule::NonZero => v != 0.0,
                Rule::Range(lo, hi) => (lo..=hi).contains(&v),
            }
    }
    fn describe(self) -> String {
        match self {
            Rule::Positive => "a finite number > 0".into(),
            Rule::NonNegative => "a finite number >= 0".into(),
            Rule::NonZero => "a finite number other than 0".into(),
            Rule::Range(lo, hi) => format!("a finite number in [{lo}, {hi}]"),
        }
    }
}

struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn invalid(
        &self,
        l: &Location,
        key: &str,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> SpecError {
        SpecError::Invalid {
            loc: loc(self.file, l),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    fn file_loc(&self) -> Loc {
        Loc {
            file: self.file.to_string(),
            line: None,
            column: None,
        }
    }

    /// Expands a parameter and checks every value.
    fn param(
        &self,
        p: &P,
        key: &str,
        default: f64,
        rule: Rule,
    ) -> Result<(Vec<f64>, Option<Location>), SpecError> {
        let Some(sp) = p else {
            return Ok((vec![default], None));
        };
        let l = &sp.referenced;
        match &sp.value {
            Param::Grid { start, stop, steps } => {
                if *steps == 0 {
                    return Err(self.invalid(l, key, "{steps: 0}", "a grid needs steps >= 1"));
                }
                if *steps == 1 && start != stop {
                    return Err(self.invalid(
                        l,
                        key,
                        format!("{{start: {start}, stop: {stop}, steps: 1}}"),
                        "steps: 1 needs start == stop; use steps >= 2 for a range",
                    ));
                }
                if *steps > MAX_RUNS {
                    return Err(self.invalid(
                        l,
                        key,
                        format!("{{steps: {steps}}}"),
                        format!("at most {MAX_RUNS} steps"),
                    ));
                }
                for v in [start, stop] {
                    if !rule.ok(*v) {
                        return Err(self.invalid(l, key, v, rule.describe()));
                    }
                }
            }
            Param::List(v) if v.is_empty() => {
                return Err(self.invalid(l, key, "[]", "a non-empty list of numbers"));
            }
            _ => {}
        }
        let values = sp.value.values();
        if let Some(bad) = values.iter().find(|v| !rule.ok(**v)) {
            return Err(self.invalid(l, key, bad, rule.describe()));
        }
        Ok((values, Some(*l)))
    }

    fn scalar(
        &self,
        s: &Option<Spanned<f64>>,
        key: &str,
        default: f64,
        rule: Rule,
    ) -> Result<(f64, Option<Location>), SpecError> {
        match s {
            None => Ok((default, None)),
            Some(sp) if rule.ok(sp.value) => Ok((sp.value, Some(sp.referenced))),
            Some(sp) => Err(self.invalid(&sp.referenced, key, sp.value, rule.describe())),
        }
    }
}

/// Seed of the white noise of replicate `replicate` of road entry `entry`: SplitMix64 of
/// the spec seed and the realisation's identity, never of a thread or batch. Classes and
/// speeds of one entry share the noise (common random numbers), so comparisons between
/// them are not blurred by different roads.
pub fn road_seed(spec_seed: u64, entry: usize, replicate: u32) -> u64 {
    let mut x = spec_seed
        ^ (entry as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ u64::from(replicate).wrapping_mul(0xD1B5_4A32_D192_ED03);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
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
        let has_content = text
            .lines()
            .any(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#') && l.trim() != "---");
        if !has_content {
            return Err(SpecError::Empty { file: file.into() });
        }
        let raw: RawSpec = serde_saphyr::from_str(text).map_err(|e| yaml_error(file, text, &e))?;
        Self::from_raw(file, text, raw)
    }

    /// Reads and checks a spec file.
    pub fn load(path: &std::path::Path) -> Result<Self, SpecError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| SpecError::Read {
            file: file.clone(),
            source,
        })?;
        Self::parse(&file, &bytes)
    }

    fn from_raw(file: &str, text: &str, raw: RawSpec) -> Result<Self, SpecError> {
        let c = Checker { file };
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
        if warmup_s >= duration_s {
            return Err(c.invalid(
                &warm_loc.unwrap_or(Location::UNKNOWN),
                "simulation.warmup_s",
                warmup_s,
                format!("warmup_s must be less than duration_s = {duration_s}"),
            ));
        }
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
            None => ModelKind::ALL.to_vec(),
            Some(list) => {
                if list.value.is_empty() {
                    return Err(c.invalid(&list.referenced, "models", "[]", "a non-empty list of linear_passive, linear_skyhook, air_passive, air_skyhook"));
                }
                let mut out = Vec::new();
                for m in &list.value {
                    let kind = ModelKind::from_name(&m.value).ok_or_else(|| {
                        c.invalid(
                            &m.referenced,
                            "models",
                            format!("{:?}", m.value),
                            "one of linear_passive, linear_skyhook, air_passive, air_skyhook",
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

        let d = CarParams::default();
        let veh = raw.vehicle.unwrap_or_default();
        let air = raw.air_spring.unwrap_or_default();
        let sky = raw.skyhook.unwrap_or_default();
        let mut axes = Vec::new();
        let mut locs: Vec<Option<Location>> = Vec::new();
        let specs: [(&P, &'static str, &'static str, f64, Rule, Applies); 13] = [
            (
                &veh.sprung_mass_kg,
                "vehicle",
                "sprung_mass_kg",
                d.sprung_mass_kg,
                Rule::Positive,
                Applies::All,
            ),
            (
                &veh.unsprung_mass_kg,
                "vehicle",
                "unsprung_mass_kg",
                d.unsprung_mass_kg,
                Rule::Positive,
                Applies::All,
            ),
            (
                &veh.spring_stiffness_n_per_m,
                "vehicle",
                "spring_stiffness_n_per_m",
                d.spring_stiffness_n_per_m,
                Rule::Positive,
                Applies::LinearOrSkyhook,
            ),
            (
                &veh.tire_stiffness_n_per_m,
                "vehicle",
                "tire_stiffness_n_per_m",
                d.tire_stiffness_n_per_m,
                Rule::Positive,
                Applies::All,
            ),
            (
                &veh.damping_n_s_per_m,
                "vehicle",
                "damping_n_s_per_m",
                d.damping_n_s_per_m,
                Rule::NonNegative,
                Applies::Passive,
            ),
            (
                &air.p0_pa,
                "air_spring",
                "p0_pa",
                d.air.p0_pa,
                Rule::Positive,
                Applies::Air,
            ),
            (
                &air.pa_pa,
                "air_spring",
                "pa_pa",
                d.air.pa_pa,
                Rule::Positive,
                Applies::Air,
            ),
            (
                &air.v0_m3,
                "air_spring",
                "v0_m3",
                d.air.v0_m3,
                Rule::Positive,
                Applies::Air,
            ),
            (
                &air.polytropic_n,
                "air_spring",
                "polytropic_n",
                d.air.polytropic_n,
                Rule::Range(1.0, 1.67),
                Applies::Air,
            ),
            (
                &air.h0_m,
                "air_spring",
                "h0_m",
                d.air.h0_m,
                Rule::Positive,
                Applies::Air,
            ),
            (
                &sky.zeta_sky,
                "skyhook",
                "zeta_sky",
                d.skyhook.zeta_sky,
                Rule::Range(0.0, 20.0),
                Applies::Skyhook,
            ),
            (
                &sky.c_min_n_s_per_m,
                "skyhook",
                "c_min_n_s_per_m",
                d.skyhook.c_min_n_s_per_m,
                Rule::NonNegative,
                Applies::Skyhook,
            ),
            (
                &sky.c_max_n_s_per_m,
                "skyhook",
                "c_max_n_s_per_m",
                d.skyhook.c_max_n_s_per_m,
                Rule::Positive,
                Applies::Skyhook,
            ),
        ];
        for (p, section, key, default, rule, applies) in specs {
            let (values, l) = c.param(p, &format!("{section}.{key}"), default, rule)?;
            axes.push(Axis {
                key,
                section,
                values,
                applies,
            });
            locs.push(l);
        }
        let ax = |key: &str| axes.iter().position(|a| a.key == key).unwrap();
        let min = |i: usize| axes[i].values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |i: usize| {
            axes[i]
                .values
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let uses_air = models.iter().any(|m| m.spring == SpringKind::Air);
        let uses_sky = models.iter().any(|m| m.damper == DamperKind::Skyhook);
        let at = |i: usize| locs[i].unwrap_or(Location::UNKNOWN);
        if uses_air {
            let (p0, pa, v0, h0) = (ax("p0_pa"), ax("pa_pa"), ax("v0_m3"), ax("h0_m"));
            if min(p0) <= max(pa) {
                return Err(c.invalid(
                    &at(p0),
                    "air_spring.p0_pa",
                    min(p0),
                    format!(
                        "p0_pa must exceed pa_pa = {} (absolute pressure above atmospheric)",
                        max(pa)
                    ),
                ));
            }
            let bag = effective_area_m2(0.0) * max(h0);
            if min(v0) <= bag {
                return Err(c.invalid(&at(v0), "air_spring.v0_m3", min(v0), format!("v0_m3 must exceed the bag volume A_e(0) h0 = {bag:.5} m^3 (V0 is bag plus reservoir)")));
            }
        }
        if uses_sky {
            let (lo, hi) = (ax("c_min_n_s_per_m"), ax("c_max_n_s_per_m"));
            if max(lo) > min(hi) {
                return Err(c.invalid(
                    &at(lo),
                    "skyhook.c_min_n_s_per_m",
                    max(lo),
                    format!(
                        "c_min_n_s_per_m must not exceed c_max_n_s_per_m = {}",
                        min(hi)
                    ),
                ));
            }
        }

        // Explicit RK4 stability: the fastest mode of the stiffest, lightest car.
        for &model in &models {
            let worst = CarParams {
                sprung_mass_kg: min(ax("sprung_mass_kg")),
                unsprung_mass_kg: min(ax("unsprung_mass_kg")),
                spring_stiffness_n_per_m: max(ax("spring_stiffness_n_per_m")),
                tire_stiffness_n_per_m: max(ax("tire_stiffness_n_per_m")),
                damping_n_s_per_m: max(ax("damping_n_s_per_m")),
                ..CarParams::default()
            };
            let mut lin = LinearQuarterCar::linear(&worst);
            if model.spring == SpringKind::Air {
                lin.spring_stiffness_n_per_m = max_air_stiffness(&axes);
            }
            if model.damper == DamperKind::Skyhook {
                lin.damping_n_s_per_m = max(ax("c_max_n_s_per_m"));
            }
            let fastest = lin
                .state_matrix()
                .eigenvalues()
                .map(|v| v.iter().map(|l| l.norm()).fold(0.0, f64::max))
                .unwrap_or(0.0);
            if fastest * dt_s > RK4_STABILITY_LIMIT {
                return Err(c.invalid(&dt_loc.unwrap_or(Location::UNKNOWN), "simulation.dt_s", dt_s, format!("{model}: the fastest mode has |lambda| = {fastest:.1} 1/s, so explicit RK4 needs dt_s <= {RK4_STABILITY_LIMIT}/|lambda| = {:.6} s", RK4_STABILITY_LIMIT / fastest)));
            }
        }

        let road_cases = road_cases(&c, &raw.roads, seed)?;

        let mut record = Vec::new();
        for r in raw.record.iter().flatten() {
            let l = &r.referenced;
            let v = &r.value;
            let model = match &v.model {
                None => None,
                Some(m) => Some(ModelKind::from_name(m).ok_or_else(|| {
                    c.invalid(
                        l,
                        "record.model",
                        format!("{m:?}"),
                        "one of linear_passive, linear_skyhook, air_passive, air_skyhook",
                    )
                })?),
            };
            if let Some(road) = &v.road {
                if !["step", "bump", "sine", "iso8608"].contains(&road.as_str()) {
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
                road: v.road.clone(),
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
        };
        let runs = spec.total_runs();
        if runs > u128::from(MAX_RUNS) {
            let mut sizes: Vec<(String, usize)> = spec
                .axes
                .iter()
                .filter(|a| a.values.len() > 1)
                .map(|a| (format!("{}.{}", a.section, a.key), a.values.len()))
                .collect();
            sizes.push(("roads (realisations)".into(), spec.road_cases.len()));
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
        Ok(spec)
    }

    /// Runs of one model on one road realisation: the product of the applicable axes.
    pub fn runs_per_case(&self, model: ModelKind) -> u128 {
        self.axes
            .iter()
            .filter(|a| a.applies.to(model))
            .map(|a| a.values.len() as u128)
            .product()
    }

    /// Total runs in the sweep.
    pub fn total_runs(&self) -> u128 {
        let per_model: u128 = self.models.iter().map(|m| self.runs_per_case(*m)).sum();
        per_model * self.road_cases.len() as u128
    }
}

/// The largest air-spring stiffness over the valid stroke, over the corners of the
/// air-spring axes (for the RK4 stability check).
fn max_air_stiffness(axes: &[Axis]) -> f64 {
    let get = |key: &str| &axes.iter().find(|a| a.key == key).unwrap().values;
    let ends = |key: &str| {
        let v = get(key);
        [
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ]
    };
    let mut worst: f64 = 0.0;
    for p0 in ends("p0_pa") {
        for pa in ends("pa_pa") {
            for v0 in ends("v0_m3") {
                for n in ends("polytropic_n") {
                    for h0 in ends("h0_m") {
                        let s = AirSpring::new(AirSpringParams {
                            p0_pa: p0,
                            pa_pa: pa,
                            v0_m3: v0,
                            polytropic_n: n,
                            h0_m: h0,
                        });
                        if let Some((lo, hi)) = s.stroke_m() {
                            for i in 0..=100 {
                                let dh = lo + (hi - lo) * f64::from(i) / 100.0;
                                worst = worst.max(s.stiffness_n_per_m(dh));
                            }
                        }
                    }
                }
            }
        }
    }
    worst
}

fn road_cases(
    c: &Checker,
    roads: &Spanned<Vec<RawRoad>>,
    seed: u64,
) -> Result<Vec<RoadCase>, SpecError> {
    if roads.value.is_empty() {
        return Err(c.invalid(
            &roads.referenced,
            "roads",
            "[]",
            "a non-empty list of step, bump, sine or iso8608 entries",
        ));
    }
    let mut out = Vec::new();
    for (entry, r) in roads.value.iter().enumerate() {
        let k = |key: &str, kind: &str| format!("roads[{entry}].{kind}.{key}");
        match r {
            RawRoad::Step(s) => {
                let (amp, _) = c.param(
                    &s.amplitude_m,
                    &k("amplitude_m", "step"),
                    0.05,
                    Rule::NonZero,
                )?;
                let (t0, _) = c.param(&s.t0_s, &k("t0_s", "step"), 0.0, Rule::NonNegative)?;
                for &a in &amp {
                    for &t in &t0 {
                        out.push(RoadCase {
                            kind: "step",
                            road: Road::Step {
                                amplitude_m: a,
                                t0_s: t,
                            },
                            class: None,
                            speed_mps: None,
                            replicate: None,
                            params: vec![("amplitude_m", a), ("t0_s", t)],
                        });
                    }
                }
            }
            RawRoad::Bump(b) => {
                let (h, _) = c.param(&b.height_m, &k("height_m", "bump"), 0.05, Rule::NonZero)?;
                let (len, _) = c.param(&b.length_m, &k("length_m", "bump"), 1.0, Rule::Positive)?;
                let (v, _) =
                    c.param(&b.speed_mps, &k("speed_mps", "bump"), 10.0, Rule::Positive)?;
                let (t0, _) = c.param(&b.t0_s, &k("t0_s", "bump"), 0.0, Rule::NonNegative)?;
                for &hh in &h {
                    for &l in &len {
                        for &vv in &v {
                            for &t in &t0 {
                                out.push(RoadCase {
                                    kind: "bump",
                                    road: Road::Bump {
                                        height_m: hh,
                                        length_m: l,
                                        speed_mps: vv,
                                        t0_s: t,
                                    },
                                    class: None,
                                    speed_mps: Some(vv),
                                    replicate: None,
                                    params: vec![("height_m", hh), ("length_m", l), ("t0_s", t)],
                                });
                            }
                        }
                    }
                }
            }
            RawRoad::Sine(s) => {
                let (amp, _) = c.param(
                    &s.amplitude_m,
                    &k("amplitude_m", "sine"),
                    0.02,
                    Rule::NonZero,
                )?;
                let (f, _) = c.param(
                    &s.frequency_hz,
                    &k("frequency_hz", "sine"),
                    1.5,
                    Rule::Positive,
                )?;
                for &a in &amp {
                    for &ff in &f {
                        out.push(RoadCase {
                            kind: "sine",
                            road: Road::Sine {
                                amplitude_m: a,
                                frequency_hz: ff,
                            },
                            class: None,
                            speed_mps: None,
                            replicate: None,
                            params: vec![("amplitude_m", a), ("frequency_hz", ff)],
                        });
                    }
                }
            }
            RawRoad::Iso8608(iso) => {
                let roughness: Vec<(Option<RoadClass>, f64)> = match (&iso.class, &iso.gd_n0_m3) {
                    (Some(cl), Some(g)) => {
                        let _ = cl;
                        return Err(c.invalid(
                            &g.referenced,
                            &k("gd_n0_m3", "iso8608"),
                            "given with class",
                            "either class or gd_n0_m3, not both",
                        ));
                    }
                    (Some(cl), None) => {
                        if cl.value.0.is_empty() {
                            return Err(c.invalid(
                                &cl.referenced,
                                &k("class", "iso8608"),
                                "[]",
                                "a class letter A-H or a non-empty list of them",
                            ));
                        }
                        let mut v = Vec::new();
                        for s in &cl.value.0 {
                            let class = RoadClass::from_letter(s).ok_or_else(|| {
                                c.invalid(
                                    &cl.referenced,
                                    &k("class", "iso8608"),
                                    format!("{s:?}"),
                                    "ISO 8608 class letters A, B, C, D, E, F, G or H",
                                )
                            })?;
                            v.push((Some(class), class.gd_n0_m3()));
                        }
                        v
                    }
                    (None, Some(_)) => c
                        .param(
                            &iso.gd_n0_m3,
                            &k("gd_n0_m3", "iso8608"),
                            0.0,
                            Rule::Range(1e-9, 1.0),
                        )?
                        .0
                        .into_iter()
                        .map(|g| (None, g))
                        .collect(),
                    (None, None) => vec![(Some(RoadClass::C), RoadClass::C.gd_n0_m3())],
                };
                let (speeds, _) = c.param(
                    &iso.speed_mps,
                    &k("speed_mps", "iso8608"),
                    20.0,
                    Rule::Range(0.1, 200.0),
                )?;
                let replicates = match &iso.replicates {
                    None => 1,
                    Some(r) if r.value >= 1 => r.value,
                    Some(r) => {
                        return Err(c.invalid(
                            &r.referenced,
                            &k("replicates", "iso8608"),
                            r.value,
                            "an integer >= 1",
                        ))
                    }
                };
                let cutoffs: Vec<(Cutoff, &'static str, f64)> =
                    match (&iso.cutoff_hz, &iso.cutoff_cycles_per_m) {
                        (Some(_), Some(n)) => {
                            return Err(c.invalid(
                                &n.referenced,
                                &k("cutoff_cycles_per_m", "iso8608"),
                                "given with cutoff_hz",
                                "either cutoff_hz or cutoff_cycles_per_m, not both",
                            ))
                        }
                        (_, Some(_)) => c
                            .param(
                                &iso.cutoff_cycles_per_m,
                                &k("cutoff_cycles_per_m", "iso8608"),
                                0.011,
                                Rule::Range(1e-5, 1.0),
                            )?
                            .0
                            .into_iter()
                            .map(|n| (Cutoff::CyclesPerM(n), "cutoff_cycles_per_m", n))
                            .collect(),
                        _ => c
                            .param(
                                &iso.cutoff_hz,
                                &k("cutoff_hz", "iso8608"),
                                SEED_CUTOFF_HZ,
                                Rule::Range(1e-4, 10.0),
                            )?
                            .0
                            .into_iter()
                            .map(|f| (Cutoff::Hz(f), "cutoff_hz", f))
                            .collect(),
                    };
                for &(class, gd) in &roughness {
                    for &v in &speeds {
                        for &(cutoff, ckey, cval) in &cutoffs {
                            for rep in 0..replicates {
                                let road = Road::Iso8608(Iso8608 {
                                    gd_n0_m3: gd,
                                    speed_mps: v,
                                    cutoff,
                                    seed: road_seed(seed, entry, rep),
                                });
                                out.push(RoadCase {
                                    kind: "iso8608",
                                    road,
                                    class,
                                    speed_mps: Some(v),
                                    replicate: Some(rep),
                                    params: vec![("gd_n0_m3", gd), (ckey, cval)],
                                });
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(out)
}

/// Turns a serde-saphyr error into a one-paragraph message naming the key on that line.
fn yaml_error(file: &str, text: &str, e: &serde_saphyr::Error) -> SpecError {
    let location = e.location();
    let line = location.map(|l| l.line()).filter(|l| *l > 0);
    let column = location.map(|l| l.column()).filter(|_| line.is_some());
    let key = line
        .and_then(|l| text.lines().nth(l as usize - 1))
        .and_then(|src| {
            let t = src.trim_start().trim_start_matches("- ");
            let (k, _) = t.split_once(':')?;
            let k = k.trim().trim_start_matches('{').trim();
            (!k.is_empty() && !k.contains(' ')).then(|| format!("at `{k}`: "))
        })
        .unwrap_or_default();
    // The parser's message may carry its own location and a snippet: keep the first line.
    let full = e.to_string();
    let mut message = full.lines().next().unwrap_or("").trim();
    message = message.strip_prefix("error: ").unwrap_or(message);
    if message.starts_with("line ") {
        if let Some((_, rest)) = message.split_once(": ") {
            message = rest;
        }
    }
    let message = message.to_string();
    SpecError::Yaml {
        loc: Loc {
            file: file.into(),
            line,
            column,
        },
        key,
        message,
    }
}
