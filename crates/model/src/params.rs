//! Per-car physical parameters and the model kinds.

use std::fmt;

/// Gravitational acceleration used for static-load checks, m/s^2.
pub const GRAVITY_M_S2: f64 = 9.80665;

/// The spring of a quarter car.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SpringKind {
    /// `F_sp = k_s (x_s - x_u)`.
    Linear,
    /// Polytropic air spring, bag plus reservoir (seed eqs. 4-8, see [`crate::AirSpring`]).
    Air,
}

/// The damper of a quarter car.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DamperKind {
    /// `F_d = c_s (v_s - v_u)`.
    Passive,
    /// On/off semi-active skyhook (seed Section 3).
    Skyhook,
}

/// One of the four seed models: spring x damper.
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
    /// All four, in the canonical order used for expansion.
    pub const ALL: [Self; 4] = [
        Self::LINEAR_PASSIVE,
        Self::LINEAR_SKYHOOK,
        Self::AIR_PASSIVE,
        Self::AIR_SKYHOOK,
    ];

    /// Builds a model from its parts.
    pub const fn new(spring: SpringKind, damper: DamperKind) -> Self {
        Self { spring, damper }
    }

    /// The snake_case name used in specs and output (`air_skyhook`, ...).
    pub fn name(self) -> &'static str {
        match (self.spring, self.damper) {
            (SpringKind::Linear, DamperKind::Passive) => "linear_passive",
            (SpringKind::Linear, DamperKind::Skyhook) => "linear_skyhook",
            (SpringKind::Air, DamperKind::Passive) => "air_passive",
            (SpringKind::Air, DamperKind::Skyhook) => "air_skyhook",
        }
    }

    /// Parses a model name; `None` for anything but the four seed names.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// `"linear"` or `"air"`.
    pub fn spring_name(self) -> &'static str {
        match self.spring {
            SpringKind::Linear => "linear",
            SpringKind::Air => "air",
        }
    }

    /// `"passive"` or `"skyhook"`.
    pub fn damper_name(self) -> &'static str {
        match self.damper {
            DamperKind::Passive => "passive",
            DamperKind::Skyhook => "skyhook",
        }
    }
}

impl fmt::Display for ModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// When the skyhook controller recomputes its damping coefficient.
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

/// Air-spring parameters (seed Section 7 defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirSpringParams {
    /// Absolute static pressure P0, Pa.
    pub p0_pa: f64,
    /// Atmospheric pressure Pa, Pa.
    pub pa_pa: f64,
    /// Total volume of bag plus reservoir at dh = 0, m^3.
    pub v0_m3: f64,
    /// Polytropic exponent n.
    pub polytropic_n: f64,
    /// Bag height at dh = 0, m.
    pub h0_m: f64,
}

impl Default for AirSpringParams {
    fn default() -> Self {
        Self {
            p0_pa: 0.7e6,
            pa_pa: 0.1e6,
            v0_m3: 0.095,
            polytropic_n: 1.381,
            h0_m: 0.252,
        }
    }
}

/// On/off skyhook parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyhookParams {
    /// Skyhook damping ratio: `c_sky = 2 zeta_sky sqrt(k_s m_s)`.
    pub zeta_sky: f64,
    /// Coefficient when the valve is off, and lower clip, N s/m.
    pub c_min_n_s_per_m: f64,
    /// Upper clip of the commanded coefficient, N s/m.
    pub c_max_n_s_per_m: f64,
}

impl Default for SkyhookParams {
    fn default() -> Self {
        Self {
            zeta_sky: 0.4,
            c_min_n_s_per_m: 0.0,
            c_max_n_s_per_m: 10_000.0,
        }
    }
}

/// Every parameter of one quarter car. Which fields matter depends on the model:
/// the air-spring block only for `air_*`, the skyhook block only for `*_skyhook`,
/// `damping_n_s_per_m` only for `*_passive`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarParams {
    /// Sprung (body) mass m_s, kg.
    pub sprung_mass_kg: f64,
    /// Unsprung (wheel) mass m_u, kg.
    pub unsprung_mass_kg: f64,
    /// Linear spring stiffness k_s, N/m. Also sets `c_sky` for the skyhook.
    pub spring_stiffness_n_per_m: f64,
    /// Tire stiffness k_u, N/m.
    pub tire_stiffness_n_per_m: f64,
    /// Passive damping c_s, N s/m.
    pub damping_n_s_per_m: f64,
    /// Air spring.
    pub air: AirSpringParams,
    /// Skyhook.
    pub skyhook: SkyhookParams,
}

impl Default for CarParams {
    /// The seed paper's Section 7 values.
    fn default() -> Self {
        Self {
            sprung_mass_kg: 800.0,
            unsprung_mass_kg: 50.0,
            spring_stiffness_n_per_m: 23_390.0,
            tire_stiffness_n_per_m: 100_000.0,
            damping_n_s_per_m: 1200.0,
            air: AirSpringParams::default(),
            skyhook: SkyhookParams::default(),
        }
    }
}

impl CarParams {
    /// Skyhook reference coefficient `c_sky = 2 zeta_sky sqrt(k_s m_s)`, N s/m.
    pub fn c_sky_n_s_per_m(&self) -> f64 {
        2.0 * self.skyhook.zeta_sky * (self.spring_stiffness_n_per_m * self.sprung_mass_kg).sqrt()
    }
}
