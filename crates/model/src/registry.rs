//! The parameter registry: every car, air-spring and control parameter, declared once.
//!
//! A [`ParamDef`] holds what the rest of the tool derives from: the spec key (also the
//! Parquet column), the section, the unit, the seed default, the allowed range with the
//! reason shown in errors, and which springs and dampers the parameter applies to. Spec
//! parsing and validation, the plan's axes, the output columns, `sweep check` and the
//! README's spec table all come from [`Param::ALL`]; a law reads its parameters from a
//! [`CarParams`] by [`Param`]. Adding a parameter is one line here and its use in a law.
//!
//! The declaration order is the documented expansion order of the sweep (the last axis
//! varies fastest), so it must not be reordered.
//!
//! ```
//! use quarter_sweep_model::{CarParams, ModelKind, Param};
//!
//! let p = Param::from_key("sprung_mass_kg").unwrap();
//! assert_eq!(p.def().unit, "kg");
//! let car = CarParams::default().with(p, 900.0);
//! assert_eq!(car[p], 900.0);
//! assert!(p.applies_to(ModelKind::AIR_SKYHOOK));
//! ```

use crate::kinds::{DamperKind, ModelKind, SpringKind};
use std::ops::{Index, IndexMut};

/// The spec section a parameter is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Section {
    /// `vehicle:` masses, stiffnesses, passive damping.
    Vehicle,
    /// `air_spring:` the air spring's gas and geometry.
    AirSpring,
    /// `control:` the semi-active controller (also accepted under its old name
    /// `skyhook:`).
    Control,
    /// `tire:` the tire-road contact.
    Tire,
}

impl Section {
    /// Every section, in spec order.
    pub const ALL: [Self; 4] = [Self::Vehicle, Self::AirSpring, Self::Control, Self::Tire];

    /// The section's key in a spec.
    pub fn key(self) -> &'static str {
        match self {
            Self::Vehicle => "vehicle",
            Self::AirSpring => "air_spring",
            Self::Control => "control",
            Self::Tire => "tire",
        }
    }

    /// Other keys accepted for the section (old names).
    pub fn aliases(self) -> &'static [&'static str] {
        match self {
            Self::Control => &["skyhook"],
            _ => &[],
        }
    }

    /// The section written as `key` (its name or an alias).
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|s| s.key() == key || s.aliases().contains(&key))
    }
}

/// An allowed interval; values must also be finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub min: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
    /// Upper bound.
    pub max: f64,
    /// Whether `max` itself is allowed.
    pub max_inclusive: bool,
}

impl Range {
    /// `> 0`.
    pub const POSITIVE: Self = Self {
        min: 0.0,
        min_inclusive: false,
        max: f64::INFINITY,
        max_inclusive: false,
    };
    /// `>= 0`.
    pub const NON_NEGATIVE: Self = Self {
        min_inclusive: true,
        ..Self::POSITIVE
    };

    /// `(0, max]`.
    pub const fn at_most(max: f64) -> Self {
        Self {
            max,
            max_inclusive: true,
            ..Self::POSITIVE
        }
    }

    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64) -> Self {
        Self {
            min,
            min_inclusive: true,
            max,
            max_inclusive: true,
        }
    }

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && (if self.min_inclusive {
                v >= self.min
            } else {
                v > self.min
            })
            && (if self.max_inclusive {
                v <= self.max
            } else {
                v < self.max
            })
    }

    /// In words, as error messages and the README say it.
    pub fn describe(&self) -> String {
        let lo = if self.min_inclusive { ">=" } else { ">" };
        let (min, max) = (short(self.min), short(self.max));
        if self.max.is_infinite() {
            format!("a finite number {lo} {min}")
        } else if self.min_inclusive && self.max_inclusive {
            format!("a finite number in [{min}, {max}]")
        } else {
            let hi = if self.max_inclusive { "<=" } else { "<" };
            format!("a finite number {lo} {min} and {hi} {max}")
        }
    }
}

/// Which models a parameter multiplies: those whose spring is in `springs` or whose
/// damper is in `dampers`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Applies {
    /// Springs that use it.
    pub springs: &'static [SpringKind],
    /// Dampers that use it.
    pub dampers: &'static [DamperKind],
}

/// The dampers whose law uses `c_sky` (and so the vehicle's `k_s`).
const USES_C_SKY: [DamperKind; 2] = [DamperKind::Skyhook, DamperKind::Hybrid];

impl Applies {
    /// Every model.
    pub const ALL: Self = Self {
        springs: &SpringKind::ALL,
        dampers: &[],
    };

    /// Whether the parameter applies to `model`.
    pub fn to(&self, model: ModelKind) -> bool {
        self.springs.contains(&model.spring) || self.dampers.contains(&model.damper)
    }
}

/// One declared parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamDef {
    /// Spec key and Parquet column.
    pub key: &'static str,
    /// Spec section.
    pub section: Section,
    /// Unit, as the README writes it.
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// The seed's value (Section 7), or this tool's where the seed is silent.
    pub default: f64,
    /// Allowed values.
    pub range: Range,
    /// Why the range, shown in errors after it (may be empty).
    pub reason: &'static str,
    /// Which models it multiplies.
    pub applies: Applies,
    /// For a parameter written as a word: the words, whose index is the value a
    /// [`CarParams`] holds (empty for a number).
    pub words: &'static [&'static str],
}

impl ParamDef {
    /// The word of value `v`, for a word parameter.
    pub fn word(&self, v: f64) -> Option<&'static str> {
        (v >= 0.0 && v.fract() == 0.0)
            .then(|| self.words.get(v as usize).copied())
            .flatten()
    }

    /// The value of `word`, for a word parameter.
    pub fn value_of_word(&self, word: &str) -> Option<f64> {
        self.words.iter().position(|w| *w == word).map(|i| i as f64)
    }
}

macro_rules! words {
    () => {
        &[]
    };
    ($w:expr) => {
        $w
    };
}

macro_rules! registry {
    ($( $(#[doc = $doc:literal])+ $id:ident = $key:literal, $section:ident, $unit:literal,
        default $default:expr, $range:expr, $reason:literal, $applies:expr
        $(, words $words:expr)?; )+) => {
        /// A declared parameter (see [`ParamDef`] for what each one carries).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Param {
            $( $(#[doc = $doc])+ $id, )+
        }

        impl Param {
            /// Every parameter, in declaration (expansion) order.
            pub const ALL: [Param; [$(Param::$id),+].len()] = [$(Param::$id),+];
            /// Number of parameters.
            pub const COUNT: usize = Self::ALL.len();
        }

        const DEFS: [ParamDef; Param::COUNT] = [$(
            ParamDef {
                key: $key,
                section: Section::$section,
                unit: $unit,
                description: concat!($($doc),+),
                default: $default,
                range: $range,
                reason: $reason,
                applies: $applies,
                words: words!($($words)?),
            },
        )+];
    };
}

registry! {
    /// Sprung (body) mass m_s.
    SprungMass = "sprung_mass_kg", Vehicle, "kg", default 800.0, Range::closed(0.1, 1.0e5), "a physical quarter car: 0.1 kg (a test rig) to 100 t",
        Applies::ALL;
    /// Unsprung (wheel) mass m_u.
    UnsprungMass = "unsprung_mass_kg", Vehicle, "kg", default 50.0, Range::closed(0.01, 1.0e4), "a physical wheel: 10 g to 10 t",
        Applies::ALL;
    /// Linear spring stiffness k_s; also sets `c_sky = 2 zeta_sky sqrt(k_s m_s)`.
    SpringStiffness = "spring_stiffness_n_per_m", Vehicle, "N/m", default 23_390.0,
        Range::closed(1.0, 1.0e8), "",
        Applies { springs: &[SpringKind::Linear], dampers: &USES_C_SKY };
    /// Tire stiffness k_u.
    TireStiffness = "tire_stiffness_n_per_m", Vehicle, "N/m", default 100_000.0,
        Range::closed(1.0, 1.0e9), "", Applies::ALL;
    /// Passive damping coefficient c_s.
    Damping = "damping_n_s_per_m", Vehicle, "N s/m", default 1200.0, Range::closed(0.0, 1.0e7), "",
        Applies { springs: &[], dampers: &[DamperKind::Passive] };
    /// Absolute static pressure P0.
    P0 = "p0_pa", AirSpring, "Pa", default 0.7e6, Range::closed(1.0e3, 1.0e8), "absolute pressure in Pa, 0.01 to 1000 bar: 4 bar is 4e5",
        Applies { springs: &SpringKind::AIR, dampers: &[] };
    /// Atmospheric pressure Pa.
    Pa = "pa_pa", AirSpring, "Pa", default 0.1e6, Range::closed(1.0e3, 1.0e6), "absolute pressure in Pa, 0.01 to 10 bar: 1 bar is 1e5",
        Applies { springs: &SpringKind::AIR, dampers: &[] };
    /// Total volume of bag plus reservoir at rest, V0.
    V0 = "v0_m3", AirSpring, "m^3", default 0.095, Range::closed(1.0e-6, 10.0), "",
        Applies { springs: &SpringKind::AIR, dampers: &[] };
    /// Polytropic exponent n.
    PolytropicN = "polytropic_n", AirSpring, "", default 1.381, Range::closed(1.0, 1.67),
        "from isothermal (1) to a monatomic gas's adiabatic 1.67",
        Applies { springs: &SpringKind::AIR, dampers: &[] };
    /// Bag height at rest, h0.
    H0 = "h0_m", AirSpring, "m", default 0.252, Range::closed(1.0e-3, 10.0), "",
        Applies { springs: &SpringKind::AIR, dampers: &[] };
    /// `air2`: diameter of the orifice between bag and reservoir (0: the valve closed,
    /// the bag alone).
    OrificeDiameter = "orifice_diameter_m", AirSpring, "m", default 0.01, Range::closed(0.0, 1.0),
        "0 closes the valve; 1 m is far wider than any pipe",
        Applies { springs: &[SpringKind::Air2], dampers: &[] };
    /// `air2`: discharge coefficient Cd of the orifice.
    DischargeCoefficient = "discharge_coefficient", AirSpring, "", default 0.8, Range::at_most(1.0),
        "a real orifice passes at most the ideal flow", Applies { springs: &[SpringKind::Air2], dampers: &[] };
    /// `air2`: gas temperature at rest T0 (sets the rest density `P0 / (R T0)`).
    Temperature = "temperature_k", AirSpring, "K", default 293.15, Range::closed(150.0, 1000.0),
        "absolute temperature in K: 20 C is 293.15", Applies { springs: &[SpringKind::Air2], dampers: &[] };
    /// Skyhook damping ratio zeta_sky: `c_sky = 2 zeta_sky sqrt(k_s m_s)`.
    ZetaSky = "zeta_sky", Control, "", default 0.4, Range::closed(0.0, 20.0), "",
        Applies { springs: &[], dampers: &USES_C_SKY };
    /// Damping coefficient when the valve is off, and the lower clip, c_min.
    CMin = "c_min_n_s_per_m", Control, "N s/m", default 0.0, Range::closed(0.0, 1.0e7), "",
        Applies { springs: &[], dampers: &DamperKind::SEMI_ACTIVE };
    /// Upper clip of the commanded coefficient, c_max (the seed is silent on it).
    CMax = "c_max_n_s_per_m", Control, "N s/m", default 10_000.0, Range::at_most(1.0e7), "",
        Applies { springs: &[], dampers: &DamperKind::SEMI_ACTIVE };
    /// Groundhook damping ratio zeta_gnd: `c_gnd = 2 zeta_gnd sqrt(k_u m_u)`.
    ZetaGnd = "zeta_gnd", Control, "", default 0.4, Range::closed(0.0, 20.0), "",
        Applies { springs: &[], dampers: &[DamperKind::Groundhook, DamperKind::Hybrid] };
    /// The hybrid law's skyhook share alpha (1: skyhook, 0: groundhook).
    HybridAlpha = "hybrid_alpha", Control, "", default 0.5, Range::closed(0.0, 1.0), "",
        Applies { springs: &[], dampers: &[DamperKind::Hybrid] };
    /// SH-ADD's switching frequency between its skyhook and ADD halves (default between
    /// the body and wheel-hop modes).
    ShAddCrossover = "sh_add_crossover_hz", Control, "Hz", default 2.0, Range::at_most(1.0e3), "",
        Applies { springs: &[], dampers: &[DamperKind::ShAdd] };
    /// Clipped LQR: weight of the body acceleration `a_s^2` in the design cost (the
    /// other weights are relative to it).
    LqrQAcc = "lqr_q_acc", Control, "", default 1.0, Range::POSITIVE,
        "it also keeps the input weight q_acc / m_s^2 + r positive",
        Applies { springs: &[], dampers: &[DamperKind::Lqr] };
    /// Clipped LQR: weight of the suspension travel `(x_s - x_u)^2`.
    LqrQTravel = "lqr_q_travel", Control, "1/s^4", default 1.0e3, Range::POSITIVE,
        "without it the body's drift is not in the cost and no optimal gain exists",
        Applies { springs: &[], dampers: &[DamperKind::Lqr] };
    /// Clipped LQR: weight of the tire deflection `(x_u - z)^2` (road holding).
    LqrQTire = "lqr_q_tire", Control, "1/s^4", default 1.0e4, Range::NON_NEGATIVE, "",
        Applies { springs: &[], dampers: &[DamperKind::Lqr] };
    /// Clipped LQR: weight of the actuator force `u^2`.
    LqrR = "lqr_r", Control, "1/kg^2", default 0.0, Range::NON_NEGATIVE, "",
        Applies { springs: &[], dampers: &[DamperKind::Lqr] };
    /// Time constant of the valve: the coefficient follows the command through a
    /// first-order lag (0: instantaneous).
    DamperTimeConstant = "damper_time_constant_s", Control, "s", default 0.0,
        Range::closed(0.0, 10.0), "", Applies { springs: &[], dampers: &DamperKind::SEMI_ACTIVE };
    /// Tire-road contact: `unilateral` (the tire only pushes; the wheel can leave the
    /// road) or `bilateral` (the seed's two-way spring).
    Contact = "contact", Tire, "", default 0.0, Range::closed(0.0, 1.0), "", Applies::ALL,
        words &crate::laws::Contact::WORDS;
}

impl Param {
    /// The declaration.
    pub fn def(self) -> &'static ParamDef {
        &DEFS[self as usize]
    }

    /// The spec key (also the Parquet column).
    pub fn key(self) -> &'static str {
        self.def().key
    }

    /// The parameter of a spec key.
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.key() == key)
    }

    /// Whether it multiplies `model`'s runs.
    pub fn applies_to(self, model: ModelKind) -> bool {
        self.def().applies.to(model)
    }
}

/// How two parameters must compare, checked over the whole grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Order {
    /// Every `left` above every `factor * right`.
    Above,
    /// Every `left` at most every `factor * right`.
    AtMost,
}

/// A rule between two parameters, checked when a model of the spec uses `left`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relation {
    /// The parameter reported.
    pub left: Param,
    /// The comparison.
    pub order: Order,
    /// The other parameter.
    pub right: Param,
    /// `left` is compared with `factor * right`.
    pub factor: f64,
    /// What `factor * right` is, in words (`None`: the right parameter's key).
    pub right_label: Option<&'static str>,
    /// Why, shown after the rule (may be empty).
    pub reason: &'static str,
}

/// Rules between parameters.
pub const RELATIONS: [Relation; 3] = [
    Relation {
        left: Param::P0,
        order: Order::Above,
        right: Param::Pa,
        factor: 1.0,
        right_label: None,
        reason: "absolute pressure above atmospheric",
    },
    Relation {
        left: Param::V0,
        order: Order::Above,
        right: Param::H0,
        factor: crate::laws::AE_AT_REST_M2,
        right_label: Some("the bag volume A_e(0) h0"),
        reason: "V0 is bag plus reservoir",
    },
    Relation {
        left: Param::CMin,
        order: Order::AtMost,
        right: Param::CMax,
        factor: 1.0,
        right_label: None,
        reason: "",
    },
];

/// Every parameter of one quarter car, indexed by [`Param`]. Which ones matter depends
/// on the model ([`Param::applies_to`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarParams {
    values: [f64; Param::COUNT],
}

impl Default for CarParams {
    /// The seed paper's Section 7 values (the registry's defaults).
    fn default() -> Self {
        Self {
            values: DEFS.map(|d| d.default),
        }
    }
}

impl Index<Param> for CarParams {
    type Output = f64;
    #[inline(always)]
    fn index(&self, p: Param) -> &f64 {
        &self.values[p as usize]
    }
}

impl IndexMut<Param> for CarParams {
    #[inline(always)]
    fn index_mut(&mut self, p: Param) -> &mut f64 {
        &mut self.values[p as usize]
    }
}

impl CarParams {
    /// The car with `p` set to `value`.
    pub fn with(mut self, p: Param, value: f64) -> Self {
        self[p] = value;
        self
    }
}

/// A bound as a reader writes it: `1e8`, not `100000000`.
fn short(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e5).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// The README's table of car parameters, rendered from the registry (a test holds the
/// README equal to it).
pub fn markdown_table() -> String {
    let mut s = String::from("| key | default | allowed | applies to |\n|---|---|---|---|\n");
    for p in Param::ALL {
        let d = p.def();
        let r = d.range;
        let mut allowed = if !d.words.is_empty() {
            d.words
                .iter()
                .map(|w| format!("`{w}`"))
                .collect::<Vec<_>>()
                .join(" or ")
        } else if r.max.is_infinite() {
            format!(
                "{} {}",
                if r.min_inclusive { ">=" } else { ">" },
                short(r.min)
            )
        } else if !r.min_inclusive {
            format!("> {}, <= {}", short(r.min), short(r.max))
        } else {
            format!("{}..{}", short(r.min), short(r.max))
        };
        if !d.unit.is_empty() {
            allowed.push_str(&format!(" {}", d.unit));
        }
        for rel in RELATIONS.iter().filter(|rel| rel.left == p) {
            let op = match rel.order {
                Order::Above => ">",
                Order::AtMost => "<=",
            };
            let right = rel
                .right_label
                .map(str::to_string)
                .unwrap_or_else(|| format!("`{}`", rel.right.key()));
            allowed.push_str(&format!(", {op} {right}"));
        }
        if !d.reason.is_empty() {
            allowed.push_str(&format!(" ({})", d.reason));
        }
        let a = d.applies;
        let applies = if a.springs.len() == crate::SpringKind::ALL.len() {
            "all".to_string()
        } else {
            let mut parts: Vec<String> = a
                .springs
                .iter()
                .map(|k| format!("{} springs", k.name()))
                .collect();
            if a.dampers == crate::DamperKind::SEMI_ACTIVE {
                parts.push("semi-active dampers".to_string());
            } else {
                parts.extend(a.dampers.iter().map(|k| format!("{} dampers", k.name())));
            }
            parts.join(", ")
        };
        s.push_str(&format!(
            "| `{}.{}` | {} | {} | {}: {} |\n",
            d.section.key(),
            d.key,
            d.word(d.default)
                .map(|w| format!("`{w}`"))
                .unwrap_or_else(|| d.default.to_string()),
            allowed,
            applies,
            d.description.trim()
        ));
    }
    s
}
