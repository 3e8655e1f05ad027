//! Linear analysis of the quarter car with faer: modes, frequency response, exact time
//! responses and the stationary RMS under an ISO 8608 road (Lyapunov equation).
//!
//! State `x = [x_s, v_s, x_u, v_u]` (m, m/s), input road height `z` (m):
//!
//! ```text
//! dx/dt = A x + b z,
//! A = [[0, 1, 0, 0],
//!      [-k_s/m_s, -c_s/m_s, k_s/m_s, c_s/m_s],
//!      [0, 0, 0, 1],
//!      [k_s/m_u, c_s/m_u, -(k_s + k_u)/m_u, -c_s/m_u]],   b = [0, 0, 0, k_u/m_u].
//! ```
//!
//! For the air spring, `k_s` is the linearised stiffness `k_air(0)`.
//!
//! Under a random road the road filter `dz/dt = -p z + q w` (p = 2 pi n00 v, see
//! [`quarter_sweep_model::Iso8608`]) is a fifth state; the stationary covariance `P` of
//! the augmented system `F` solves `F P + P F^T + g g^T = 0` with `g = [0, 0, 0, 0, q]`,
//! which is solved as a linear system in the 15 entries of the symmetric `P` (the
//! Kronecker system `(I (x) F + F (x) I) vec P = -vec(g g^T)` with its symmetric pairs
//! merged) with faer's LU ([`quarter_sweep_model::linalg::lyapunov`]).
//!
//! [`active_lqr_random_road`] does the same for the active LQR law of the `lqr` damper
//! (a force actuator, unclipped, `u = -K x`): the lower bound of what the clipped law can
//! reach in its own cost.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use quarter_sweep_model::laws::{Air, LqrDesign};
use quarter_sweep_model::linalg::{lyapunov, Matrix, RiccatiError};
use quarter_sweep_model::{CarParams, Iso8608, Param, SpringLaw};

/// Errors of the linear analysis.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LinearError {
    /// The eigendecomposition did not converge.
    #[error("eigendecomposition of the {n}x{n} state matrix did not converge")]
    Eigen {
        /// Matrix size.
        n: usize,
    },
    /// The system is not asymptotically stable, so there is no stationary response.
    #[error("the linear quarter car is not stable (eigenvalue with real part {re} >= 0)")]
    Unstable {
        /// Largest real part, 1/s.
        re: f64,
    },
}

/// A vibration mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// Undamped natural frequency `|lambda| / 2 pi`, Hz.
    pub natural_frequency_hz: f64,
    /// Damping ratio `-Re(lambda) / |lambda|`.
    pub damping_ratio: f64,
}

/// Complex responses per metre of road amplitude at one frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrequencyResponse {
    /// `x_s / z`.
    pub x_s: c64,
    /// `a_s / z`, 1/s^2.
    pub a_s: c64,
    /// `F_t / z`, N/m.
    pub tire_force: c64,
    /// `(x_s - x_u) / z`.
    pub travel: c64,
}

/// Stationary RMS responses under a random road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationaryRms {
    /// RMS sprung-mass acceleration, m/s^2.
    pub rms_acc_m_s2: f64,
    /// RMS sprung-mass displacement, m.
    pub rms_disp_m: f64,
    /// RMS suspension travel, m.
    pub rms_travel_m: f64,
    /// RMS dynamic tire force, N.
    pub rms_tire_force_n: f64,
}

/// A linear two-degree-of-freedom quarter car.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearQuarterCar {
    /// m_s, kg.
    pub sprung_mass_kg: f64,
    /// m_u, kg.
    pub unsprung_mass_kg: f64,
    /// k_s, N/m.
    pub spring_stiffness_n_per_m: f64,
    /// k_u, N/m.
    pub tire_stiffness_n_per_m: f64,
    /// c_s, N s/m.
    pub damping_n_s_per_m: f64,
}

impl LinearQuarterCar {
    /// The `linear_passive` car.
    pub fn linear(car: &CarParams) -> Self {
        Self {
            sprung_mass_kg: car[Param::SprungMass],
            unsprung_mass_kg: car[Param::UnsprungMass],
            spring_stiffness_n_per_m: car[Param::SpringStiffness],
            tire_stiffness_n_per_m: car[Param::TireStiffness],
            damping_n_s_per_m: car[Param::Damping],
        }
    }

    /// The `air_passive` car linearised at `dh = 0` (`k_s = k_air(0)`).
    pub fn air_linearised(car: &CarParams) -> Self {
        Self {
            spring_stiffness_n_per_m: Air::rest_stiffness_n_per_m(car),
            ..Self::linear(car)
        }
    }

    /// The state matrix `A`.
    pub fn state_matrix(&self) -> Mat<f64> {
        let (ms, mu) = (self.sprung_mass_kg, self.unsprung_mass_kg);
        let (ks, ku, cs) = (
            self.spring_stiffness_n_per_m,
            self.tire_stiffness_n_per_m,
            self.damping_n_s_per_m,
        );
        let rows = [
            [0.0, 1.0, 0.0, 0.0],
            [-ks / ms, -cs / ms, ks / ms, cs / ms],
            [0.0, 0.0, 0.0, 1.0],
            [ks / mu, cs / mu, -(ks + ku) / mu, -cs / mu],
        ];
        Mat::from_fn(4, 4, |i, j| rows[i][j])
    }

    /// The road input vector `b`.
    pub fn input_vector(&self) -> [f64; 4] {
        [
            0.0,
            0.0,
            0.0,
            self.tire_stiffness_n_per_m / self.unsprung_mass_kg,
        ]
    }

    fn eigen(&self) -> Result<(Vec<c64>, Mat<c64>), LinearError> {
        let a = self.state_matrix();
        let evd = a.eigen().map_err(|_| LinearError::Eigen { n: 4 })?;
        let values = (0..4).map(|i| evd.S()[i]).collect();
        Ok((values, evd.U().to_owned()))
    }

    /// The two modes (body and wheel hop), lowest frequency first, from the eigenvalues.
    pub fn modes(&self) -> Result<Vec<Mode>, LinearError> {
        let (values, _) = self.eigen()?;
        let mut modes: Vec<Mode> = values
            .iter()
            .filter(|l| l.im >= 0.0)
            .map(|l| Mode {
                natural_frequency_hz: l.norm() / (2.0 * std::f64::consts::PI),
                damping_ratio: -l.re / l.norm(),
            })
            .collect();
        modes.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
        Ok(modes)
    }

    /// Frequency response at `f_hz`: solves `(i w I - A) X = b` with faer's LU.
    pub fn frequency_response(&self, f_hz: f64) -> FrequencyResponse {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let x = self.harmonic_state(w);
        let iw2 = c64::new(-w * w, 0.0);
        FrequencyResponse {
            x_s: x[0],
            a_s: iw2 * x[0],
            tire_force: (x[2] - c64::new(1.0, 0.0)) * self.tire_stiffness_n_per_m,
            travel: x[0] - x[2],
        }
    }

    /// `X = (i w I - A)^-1 b`: the complex state amplitude per metre of road.
    fn harmonic_state(&self, w_rad_s: f64) -> [c64; 4] {
        let a = self.state_matrix();
        let m = Mat::<c64>::from_fn(4, 4, |i, j| {
            let diag = if i == j {
                c64::new(0.0, w_rad_s)
            } else {
                c64::new(0.0, 0.0)
            };
            diag - c64::new(a[(i, j)], 0.0)
        });
        let b = self.input_vector();
        let rhs = Mat::<c64>::from_fn(4, 1, |i, _| c64::new(b[i], 0.0));
        let x = m.partial_piv_lu().solve(&rhs);
        [x[(0, 0)], x[(1, 0)], x[(2, 0)], x[(3, 0)]]
    }

    /// Exact free response `e^{A t} x0` at each time, by eigendecomposition
    /// `A = V diag(lambda) V^-1`.
    pub fn free_response(
        &self,
        x0: [f64; 4],
        times_s: &[f64],
    ) -> Result<Vec<[f64; 4]>, LinearError> {
        let (values, v) = self.eigen()?;
        let rhs = Mat::<c64>::from_fn(4, 1, |i, _| c64::new(x0[i], 0.0));
        let coeffs = v.partial_piv_lu().solve(&rhs);
        Ok(times_s
            .iter()
            .map(|&t| {
                let mut out = [0.0; 4];
                for (row, slot) in out.iter_mut().enumerate() {
                    let mut acc = c64::new(0.0, 0.0);
                    for m in 0..4 {
                        acc += v[(row, m)] * coeffs[(m, 0)] * (values[m] * t).exp();
                    }
                    *slot = acc.re;
                }
                out
            })
            .collect())
    }

    /// Exact response from rest to a step `z = amplitude` at `t = 0`.
    pub fn step_response(
        &self,
        amplitude_m: f64,
        times_s: &[f64],
    ) -> Result<Vec<[f64; 4]>, LinearError> {
        let x_ss = [amplitude_m, 0.0, amplitude_m, 0.0];
        let free = self.free_response(x_ss.map(|v| -v), times_s)?;
        Ok(free
            .into_iter()
            .map(|x| [x[0] + x_ss[0], x[1], x[2] + x_ss[2], x[3]])
            .collect())
    }

    /// Exact response from rest to `z = amplitude sin(2 pi f t)` starting at `t = 0`:
    /// the harmonic particular solution `Im(X e^{i w t})` plus the free response that
    /// cancels it at `t = 0`.
    pub fn sine_response(
        &self,
        amplitude_m: f64,
        f_hz: f64,
        times_s: &[f64],
    ) -> Result<Vec<[f64; 4]>, LinearError> {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let x = self.harmonic_state(w).map(|v| v * amplitude_m);
        let particular = |t: f64| x.map(|v| (v * c64::new(0.0, w * t).exp()).im);
        let free = self.free_response(particular(0.0).map(|v| -v), times_s)?;
        Ok(times_s
            .iter()
            .zip(free)
            .map(|(&t, f)| {
                let p = particular(t);
                [p[0] + f[0], p[1] + f[1], p[2] + f[2], p[3] + f[3]]
            })
            .collect())
    }

    /// Stationary RMS responses under an ISO 8608 road, from the Lyapunov equation of the
    /// car plus the road filter (see the module doc).
    pub fn random_road_rms(&self, road: &Iso8608) -> Result<StationaryRms, LinearError> {
        let (values, _) = self.eigen()?;
        if let Some(re) = values.iter().map(|l| l.re).find(|&re| re >= 0.0) {
            return Err(LinearError::Unstable { re });
        }
        const N: usize = 5;
        let a = self.state_matrix();
        let b = self.input_vector();
        let f: Matrix<N> = std::array::from_fn(|i| {
            std::array::from_fn(|j| match (i, j) {
                (4, 4) => -road.pole_rad_s(),
                (4, _) => 0.0,
                (_, 4) => b[i],
                _ => a[(i, j)],
            })
        });
        let acc_row = f[1];
        let ku = self.tire_stiffness_n_per_m;
        let [rms_acc_m_s2, rms_disp_m, rms_travel_m, rms_tire_force_n] = stationary_rms(
            &f,
            road,
            [
                acc_row,
                [1.0, 0.0, 0.0, 0.0, 0.0],
                [1.0, 0.0, -1.0, 0.0, 0.0],
                [0.0, 0.0, ku, 0.0, -ku],
            ],
        );
        Ok(StationaryRms {
            rms_acc_m_s2,
            rms_disp_m,
            rms_travel_m,
            rms_tire_force_n,
        })
    }
}

/// The RMS of the outputs `rows` (each a row `c`, output `c x`) of the stable system `F`
/// (the car plus the road filter as its fifth state) driven through the filter by the
/// road's white noise: `sqrt(c P c^T)` with `F P + P F^T + g g^T = 0`.
fn stationary_rms<const R: usize>(f: &Matrix<5>, road: &Iso8608, rows: [[f64; 5]; R]) -> [f64; R] {
    let q = road.noise_intensity();
    let mut g = [[0.0; 5]; 5];
    g[4][4] = q * q;
    let p = lyapunov(f, &g);
    rows.map(|c| {
        let mut s = 0.0;
        for i in 0..5 {
            for j in 0..5 {
                s += c[i] * p[i][j] * c[j];
            }
        }
        s.max(0.0).sqrt()
    })
}

/// Stationary RMS responses and cost of the active LQR law under a random road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveLqr {
    /// The gain `K` of `u = -K x`, `x = [x_s - x_u, v_s, x_u - z, v_u]`.
    pub gain: [f64; 4],
    /// RMS sprung-mass acceleration, m/s^2.
    pub rms_acc_m_s2: f64,
    /// RMS suspension travel, m.
    pub rms_travel_m: f64,
    /// RMS dynamic tire force, N.
    pub rms_tire_force_n: f64,
    /// RMS actuator force, N.
    pub rms_force_n: f64,
    /// The design cost `q_acc a^2 + q_travel travel^2 + q_tire (F_t / k_u)^2 + r u^2` of
    /// these RMS values.
    pub cost: f64,
}

/// The active LQR law of `design` with gain `gain` on the undamped car it was designed
/// on, under `road` (the road filter as a fifth state, as in
/// [`LinearQuarterCar::random_road_rms`]). Pass the design's own gain for the optimum;
/// any other stabilising gain gives its (higher) cost.
pub fn active_lqr_random_road_with_gain(
    design: &LqrDesign,
    gain: [f64; 4],
    road: &Iso8608,
) -> Result<ActiveLqr, LinearError> {
    let (ms, mu) = (design.sprung_mass_kg, design.unsprung_mass_kg);
    let (k, ku) = (
        design.spring_stiffness_n_per_m,
        design.tire_stiffness_n_per_m,
    );
    // u = -K [x_s - x_u, v_s, x_u - z, v_u] in the coordinates [x_s, v_s, x_u, v_u, z].
    let u = [-gain[0], -gain[1], gain[0] - gain[2], -gain[3], gain[2]];
    let acc: [f64; 5] = std::array::from_fn(|j| {
        let spring = match j {
            0 => -k / ms,
            2 => k / ms,
            _ => 0.0,
        };
        spring + u[j] / ms
    });
    let wheel: [f64; 5] = std::array::from_fn(|j| {
        let forces = match j {
            0 => k,
            2 => -(k + ku),
            4 => ku,
            _ => 0.0,
        };
        (forces - u[j]) / mu
    });
    let f: Matrix<5> = [
        [0.0, 1.0, 0.0, 0.0, 0.0],
        acc,
        [0.0, 0.0, 0.0, 1.0, 0.0],
        wheel,
        [0.0, 0.0, 0.0, 0.0, -road.pole_rad_s()],
    ];
    let fm = Mat::<f64>::from_fn(5, 5, |i, j| f[i][j]);
    let worst = fm
        .eigenvalues()
        .map_err(|_| LinearError::Eigen { n: 5 })?
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    if worst >= 0.0 {
        return Err(LinearError::Unstable { re: worst });
    }
    let [rms_acc_m_s2, rms_travel_m, rms_tire_force_n, rms_force_n] = stationary_rms(
        &f,
        road,
        [acc, [1.0, 0.0, -1.0, 0.0, 0.0], [0.0, 0.0, ku, 0.0, -ku], u],
    );
    let deflection = rms_tire_force_n / ku;
    Ok(ActiveLqr {
        gain,
        rms_acc_m_s2,
        rms_travel_m,
        rms_tire_force_n,
        rms_force_n,
        cost: design.q_acc * rms_acc_m_s2 * rms_acc_m_s2
            + design.q_travel_1_s4 * rms_travel_m * rms_travel_m
            + design.q_tire_1_s4 * deflection * deflection
            + design.r_1_kg2 * rms_force_n * rms_force_n,
    })
}

/// [`active_lqr_random_road_with_gain`] with the design's optimal gain.
pub fn active_lqr_random_road(
    design: &LqrDesign,
    road: &Iso8608,
) -> Result<ActiveLqr, LqrAnalysisError> {
    let gain = design.gain()?;
    Ok(active_lqr_random_road_with_gain(design, gain, road)?)
}

/// Errors of [`active_lqr_random_road`].
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LqrAnalysisError {
    /// The design has no gain.
    #[error(transparent)]
    Riccati(#[from] RiccatiError),
    /// The closed loop has no stationary response.
    #[error(transparent)]
    Linear(#[from] LinearError),
}
