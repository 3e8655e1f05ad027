//! The names of things: springs, dampers, models (spring x damper) and control timings.
//!
//! A law is registered by a variant here (its name in specs and output) and a line in
//! [`crate::with_laws!`] (its type); its physics lives in one file under `laws/`.

use std::fmt;
use std::sync::OnceLock;

/// Gravitational acceleration used for static-load checks, m/s^2.
pub const GRAVITY_M_S2: f64 = 9.80665;

/// The spring of a quarter car.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SpringKind {
    /// `F_sp = k_s (x_s - x_u)` ([`crate::laws::Linear`]).
    Linear,
    /// Polytropic air spring, bag plus reservoir as one volume ([`crate::laws::Air`]).
    Air,
    /// Bag and reservoir joined by an orifice, each chamber polytropic
    /// ([`crate::laws::Air2`]).
    Air2,
}

impl SpringKind {
    /// Every spring, in the canonical order.
    pub const ALL: [Self; 3] = [Self::Linear, Self::Air, Self::Air2];
    /// The air springs (the ones the `air_spring:` keys apply to).
    pub const AIR: [Self; 2] = [Self::Air, Self::Air2];

    /// The name in specs and output (`linear`, `air`, `air2`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Air => "air",
            Self::Air2 => "air2",
        }
    }
}

/// The damper of a quarter car (docs/design.md, "Damper laws"). Every semi-active law
/// clips its coefficient to `[c_min, c_max]` and falls back to `c_min` when its condition
/// fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DamperKind {
    /// `F_d = c_s (v_s - v_u)` ([`crate::laws::Passive`]).
    Passive,
    /// The seed's semi-active skyhook, continuous and clipped ([`crate::laws::Skyhook`]).
    Skyhook,
    /// Karnopp's on/off skyhook ([`crate::laws::SkyhookOnOff`]).
    SkyhookOnOff,
    /// Groundhook: a damper to the ground on the wheel ([`crate::laws::Groundhook`]).
    Groundhook,
    /// Skyhook and groundhook mixed by `hybrid_alpha` ([`crate::laws::Hybrid`]).
    Hybrid,
    /// Acceleration-driven damping, Savaresi 2005 ([`crate::laws::Add`]).
    Add,
    /// Mixed skyhook-ADD, Savaresi and Spelta 2007 ([`crate::laws::ShAdd`]).
    ShAdd,
    /// Clipped optimal control, Hrovat 1997 ([`crate::laws::Lqr`]).
    Lqr,
}

impl DamperKind {
    /// Every damper, in the canonical order.
    pub const ALL: [Self; 8] = [
        Self::Passive,
        Self::Skyhook,
        Self::SkyhookOnOff,
        Self::Groundhook,
        Self::Hybrid,
        Self::Add,
        Self::ShAdd,
        Self::Lqr,
    ];
    /// The semi-active dampers (every one but `passive`).
    pub const SEMI_ACTIVE: [Self; 7] = [
        Self::Skyhook,
        Self::SkyhookOnOff,
        Self::Groundhook,
        Self::Hybrid,
        Self::Add,
        Self::ShAdd,
        Self::Lqr,
    ];

    /// The name in specs and output (`passive`, `skyhook`, `skyhook_onoff`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Self::Passive => "passive",
            Self::Skyhook => "skyhook",
            Self::SkyhookOnOff => "skyhook_onoff",
            Self::Groundhook => "groundhook",
            Self::Hybrid => "hybrid",
            Self::Add => "add",
            Self::ShAdd => "sh_add",
            Self::Lqr => "lqr",
        }
    }
}

/// A model: spring x damper, named `SPRING_DAMPER`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ModelKind {
    /// The spring.
    pub spring: SpringKind,
    /// The damper.
    pub damper: DamperKind,
}

impl ModelKind {
    /// `linear_passive`.
    pub const LINEAR_PASSIVE: Self = Self::new(SpringKind::Linear, DamperKind::Passive);
    /// `linear_skyhook`.
    pub const LINEAR_SKYHOOK: Self = Self::new(SpringKind::Linear, DamperKind::Skyhook);
    /// `air_passive`.
    pub const AIR_PASSIVE: Self = Self::new(SpringKind::Air, DamperKind::Passive);
    /// `air_skyhook`.
    pub const AIR_SKYHOOK: Self = Self::new(SpringKind::Air, DamperKind::Skyhook);
    /// `air2_passive`.
    pub const AIR2_PASSIVE: Self = Self::new(SpringKind::Air2, DamperKind::Passive);
    /// `air2_skyhook`.
    pub const AIR2_SKYHOOK: Self = Self::new(SpringKind::Air2, DamperKind::Skyhook);
    /// The seed paper's four models, which a spec without `models:` runs.
    pub const SEED: [Self; 4] = [
        Self::LINEAR_PASSIVE,
        Self::LINEAR_SKYHOOK,
        Self::AIR_PASSIVE,
        Self::AIR_SKYHOOK,
    ];
    /// Number of models.
    pub const COUNT: usize = SpringKind::ALL.len() * DamperKind::ALL.len();
    /// Every model, spring-major (the canonical expansion order).
    pub const ALL: [Self; Self::COUNT] = {
        let mut out = [Self::LINEAR_PASSIVE; Self::COUNT];
        let mut i = 0;
        while i < Self::COUNT {
            let s = SpringKind::ALL[i / DamperKind::ALL.len()];
            let d = DamperKind::ALL[i % DamperKind::ALL.len()];
            out[i] = Self::new(s, d);
            i += 1;
        }
        out
    };

    /// Builds a model from its parts.
    pub const fn new(spring: SpringKind, damper: DamperKind) -> Self {
        Self { spring, damper }
    }

    fn index(self) -> usize {
        self.spring as usize * DamperKind::ALL.len() + self.damper as usize
    }

    /// The snake_case name used in specs and output (`air_skyhook`, ...).
    pub fn name(self) -> &'static str {
        static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
        NAMES.get_or_init(|| {
            Self::ALL
                .iter()
                .map(|m| &*format!("{}_{}", m.spring.name(), m.damper.name()).leak())
                .collect()
        })[self.index()]
    }

    /// Parses a model name; `None` for anything but a registered spring x damper.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Relative cost of one car-step ([`crate::SpringLaw::STEP_COST`] of its spring).
    pub fn step_cost(self) -> u32 {
        macro_rules! go {
            ($s:ty, $d:ty) => {{
                // (The damper does not change the cost of a step measurably.)
                let _damper = std::marker::PhantomData::<$d>;
                <$s as crate::SpringLaw>::STEP_COST
            }};
        }
        crate::with_laws!(self, go)
    }

    /// The spring's name.
    pub fn spring_name(self) -> &'static str {
        self.spring.name()
    }

    /// The damper's name.
    pub fn damper_name(self) -> &'static str {
        self.damper.name()
    }
}

impl fmt::Display for ModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// When a semi-active controller recomputes its damping coefficient.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ControlMode {
    /// Once per step from the state at the step start, held for the four RK4 stages
    /// (a controller sampled at 1/dt, as the seed's adapted RK4 does). The default.
    #[default]
    PerStep,
    /// Recomputed in every RK4 stage (a continuous-time controller).
    PerStage,
}

impl ControlMode {
    /// `per_step` or `per_stage`.
    pub fn name(self) -> &'static str {
        match self {
            Self::PerStep => "per_step",
            Self::PerStage => "per_stage",
        }
    }
}
