//! Road inputs (seed Section 4), sampled once per batch on a grid of `dt/2`.
//!
//! Every RK4 stage of step `k` reads the road at `t_k`, `t_k + dt/2` or `t_k + dt`, so a
//! profile holds `2 N + 1` samples at `t_j = j dt / 2`, and all cars of a batch share it.
//!
//! - `step`: `z = amplitude_m` for `t >= t0_s`, else 0 (m).
//! - `bump`: one half-sine `z = height_m sin(pi v (t - t0) / length_m)` for
//!   `t0 <= t <= t0 + length_m / v`, else 0.
//! - `sine`: `z = amplitude_m sin(2 pi f t)`.
//! - `iso8608`: random road whose one-sided spatial PSD is ISO 8608's
//!   `G_d(n) = G_d(n0) (n / n0)^-2` (n0 = 0.1 cycle/m, waviness 2) above a lower cut-off
//!   `n00`. It is first-order filtered white noise (seed eq. 13),
//!   `dz/dt = -2 pi n00 v z + q w(t)`, whose spatial PSD is `G_d(n0) n0^2 / (n^2 + n00^2)`.
//!   **Deviation from seed eq. 13**: its "unit white noise" is ambiguous by a factor of 2,
//!   so the ISO PSD is the authority: stationary variance `sigma^2 = pi G_d(n0) n0^2 / (2 n00)`.
//!   The profile is the exact discretisation (an Ornstein-Uhlenbeck step) on the `dt/2`
//!   grid: `z[j+1] = phi z[j] + sigma sqrt(1 - phi^2) xi_j`, `phi = exp(-2 pi n00 v dt/2)`,
//!   `xi_j ~ N(0, 1)` from xoshiro256++ seeded with the road's seed; `z[0]` is drawn from
//!   the stationary distribution, so the road is stationary from `t = 0`.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::f64::consts::PI;

/// ISO 8608 reference spatial frequency n0, cycle/m.
pub const ISO8608_N0_CYCLES_PER_M: f64 = 0.1;

/// The seed's lower cut-off in time, f0 = 0.0628 Hz (seed Section 4).
pub const SEED_CUTOFF_HZ: f64 = 0.0628;

/// ISO 8608 road class A-H.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RoadClass {
    /// 16e-6 m^3
    A,
    /// 64e-6 m^3
    B,
    /// 256e-6 m^3
    C,
    /// 1024e-6 m^3
    D,
    /// 4096e-6 m^3
    E,
    /// 16384e-6 m^3
    F,
    /// 65536e-6 m^3
    G,
    /// 262144e-6 m^3
    H,
}

impl RoadClass {
    /// All classes, A first.
    pub const ALL: [Self; 8] = [
        Self::A,
        Self::B,
        Self::C,
        Self::D,
        Self::E,
        Self::F,
        Self::G,
        Self::H,
    ];

    /// Geometric-mean `G_d(n0) = 16e-6 * 4^k` m^3 of class k (A = 0), ISO 8608.
    pub fn gd_n0_m3(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }

    /// The class letter.
    pub fn letter(self) -> &'static str {
        ["A", "B", "C", "D", "E", "F", "G", "H"][self as usize]
    }

    /// Parses `A`..`H` (upper or lower case).
    pub fn from_letter(s: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|c| c.letter().eq_ignore_ascii_case(s))
    }
}

/// Lower cut-off of the random road's filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cutoff {
    /// In time, Hz (the seed's f0; `n00 = f / v`).
    Hz(f64),
    /// In space, cycle/m (`n00` itself; 0.011 is usual).
    CyclesPerM(f64),
}

impl Default for Cutoff {
    fn default() -> Self {
        Self::Hz(SEED_CUTOFF_HZ)
    }
}

/// An ISO 8608 random road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iso8608 {
    /// Roughness `G_d(n0)`, m^3.
    pub gd_n0_m3: f64,
    /// Vehicle speed, m/s.
    pub speed_mps: f64,
    /// Lower cut-off.
    pub cutoff: Cutoff,
    /// Seed of the white noise.
    pub seed: u64,
}

impl Iso8608 {
    /// Spatial cut-off `n00`, cycle/m.
    pub fn cutoff_cycles_per_m(&self) -> f64 {
        match self.cutoff {
            Cutoff::Hz(f) => f / self.speed_mps,
            Cutoff::CyclesPerM(n) => n,
        }
    }

    /// Filter pole `2 pi n00 v`, 1/s.
    pub fn pole_rad_s(&self) -> f64 {
        2.0 * PI * self.cutoff_cycles_per_m() * self.speed_mps
    }

    /// Stationary variance `pi G_d(n0) n0^2 / (2 n00)`, m^2.
    pub fn variance_m2(&self) -> f64 {
        let n0 = ISO8608_N0_CYCLES_PER_M;
        PI * self.gd_n0_m3 * n0 * n0 / (2.0 * self.cutoff_cycles_per_m())
    }

    /// One-sided spatial PSD of the filtered profile, `G_d(n0) n0^2 / (n^2 + n00^2)`, m^3.
    pub fn spatial_psd_m3(&self, n_cycles_per_m: f64) -> f64 {
        let n0 = ISO8608_N0_CYCLES_PER_M;
        let n00 = self.cutoff_cycles_per_m();
        self.gd_n0_m3 * n0 * n0 / (n_cycles_per_m * n_cycles_per_m + n00 * n00)
    }

    /// Intensity `q` of the white noise in `dz/dt = -pole z + q w`, m/s^0.5:
    /// `q^2 = 2 pole sigma^2`.
    pub fn noise_intensity(&self) -> f64 {
        (2.0 * self.pole_rad_s() * self.variance_m2()).sqrt()
    }

    /// Fills `out` with the exact OU discretisation at spacing `h_s` seconds.
    pub fn fill(&self, h_s: f64, out: &mut [f64]) {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        let sigma = self.variance_m2().sqrt();
        let phi = (-self.pole_rad_s() * h_s).exp();
        let gain = sigma * (1.0 - phi * phi).sqrt();
        let mut z = 0.0;
        for (j, slot) in out.iter_mut().enumerate() {
            let xi: f64 = StandardNormal.sample(&mut rng);
            z = if j == 0 {
                sigma * xi
            } else {
                phi * z + gain * xi
            };
            *slot = z;
        }
    }
}

/// The kinds of road, as named in specs and in the `road` column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RoadKind {
    /// A step.
    Step,
    /// One half-sine bump.
    Bump,
    /// A harmonic road.
    Sine,
    /// An ISO 8608 random road.
    Iso8608,
}

impl std::fmt::Display for RoadKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl RoadKind {
    /// Every kind, in the order of the spec reference.
    pub const ALL: [Self; 4] = [Self::Step, Self::Bump, Self::Sine, Self::Iso8608];

    /// Whether the road is stationary (`sine`, `iso8608`): its metric window starts
    /// after `warmup_s`. A `step` or `bump` is an event, measured over `[0, duration_s]`.
    pub fn is_stationary(self) -> bool {
        matches!(self, Self::Sine | Self::Iso8608)
    }

    /// `step`, `bump`, `sine` or `iso8608`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Step => "step",
            Self::Bump => "bump",
            Self::Sine => "sine",
            Self::Iso8608 => "iso8608",
        }
    }

    /// The kind named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// A road input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Road {
    /// Step of `amplitude_m` at `t0_s`.
    Step {
        /// Height after the step, m.
        amplitude_m: f64,
        /// Time of the step, s.
        t0_s: f64,
    },
    /// One half-sine bump.
    Bump {
        /// Peak height, m.
        height_m: f64,
        /// Length along the road, m.
        length_m: f64,
        /// Vehicle speed, m/s.
        speed_mps: f64,
        /// Time the wheel reaches the bump, s.
        t0_s: f64,
    },
    /// Harmonic road.
    Sine {
        /// Amplitude, m.
        amplitude_m: f64,
        /// Frequency, Hz.
        frequency_hz: f64,
    },
    /// ISO 8608 random road.
    Iso8608(Iso8608),
}

impl Road {
    /// Its kind.
    pub fn kind(&self) -> RoadKind {
        match self {
            Road::Step { .. } => RoadKind::Step,
            Road::Bump { .. } => RoadKind::Bump,
            Road::Sine { .. } => RoadKind::Sine,
            Road::Iso8608(_) => RoadKind::Iso8608,
        }
    }

    /// Road height at time `t_s`, m, for the deterministic roads; `None` for `iso8608`,
    /// which exists only as a sampled profile.
    pub fn height_m(&self, t_s: f64) -> Option<f64> {
        match *self {
            Road::Step { amplitude_m, t0_s } => Some(if t_s >= t0_s { amplitude_m } else { 0.0 }),
            Road::Bump {
                height_m,
                length_m,
                speed_mps,
                t0_s,
            } => {
                let end = t0_s + length_m / speed_mps;
                Some(if t_s >= t0_s && t_s <= end {
                    height_m * (PI * speed_mps * (t_s - t0_s) / length_m).sin()
                } else {
                    0.0
                })
            }
            Road::Sine {
                amplitude_m,
                frequency_hz,
            } => Some(amplitude_m * (2.0 * PI * frequency_hz * t_s).sin()),
            Road::Iso8608(_) => None,
        }
    }

    /// Samples the road for `n_steps` steps of `dt_s`: `2 n_steps + 1` values at `j dt/2`.
    pub fn profile(&self, dt_s: f64, n_steps: usize) -> RoadProfile {
        let mut half_step_m = vec![0.0; 2 * n_steps + 1];
        let h_s = 0.5 * dt_s;
        match self {
            Road::Iso8608(iso) => iso.fill(h_s, &mut half_step_m),
            _ => {
                for (j, slot) in half_step_m.iter_mut().enumerate() {
                    *slot = self.height_m(j as f64 * h_s).unwrap_or(0.0);
                }
            }
        }
        // The car starts at rest in static equilibrium on the road height just before
        // t = 0: zero for the deterministic roads (a step at t0 = 0 is then felt), the
        // stationary draw z[0] for a random road.
        let initial_height_m = match self {
            Road::Iso8608(_) => half_step_m[0],
            _ => 0.0,
        };
        RoadProfile {
            dt_s,
            n_steps,
            initial_height_m,
            half_step_m,
        }
    }
}

/// A road sampled on the `dt/2` grid, shared by every car of a batch.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadProfile {
    dt_s: f64,
    n_steps: usize,
    initial_height_m: f64,
    half_step_m: Vec<f64>,
}

impl RoadProfile {
    /// Step size, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Number of RK4 steps.
    pub fn n_steps(&self) -> usize {
        self.n_steps
    }

    /// The height the car rests on at t = 0 before any input, m.
    pub fn initial_height_m(&self) -> f64 {
        self.initial_height_m
    }

    /// Samples at `j dt / 2`, `j = 0..=2 n_steps`, m.
    pub fn half_step_m(&self) -> &[f64] {
        &self.half_step_m
    }

    /// Road height at step point `k` (t = k dt), m.
    pub fn at_step(&self, k: usize) -> f64 {
        self.half_step_m[2 * k]
    }
}
