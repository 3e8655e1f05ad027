//! The `air2` quarter car linearised about rest, with faer: the car's frequency response
//! (the spring's own dynamic stiffness is [`Air2Linear::dynamic_stiffness_n_per_m`]).
//!
//! State `x = [x_s, v_s, x_u, v_u, dm]` (dm: the bag's air-mass deviation, kg), with the
//! spring of [`Air2Linear`] (`F_sp = k_b (x_s - x_u) + F_m dm`,
//! `d(dm)/dt = -G (p_t (x_s - x_u) + p_m dm)`) and a passive damper `c_s`:
//!
//! ```text
//! m_s dv_s/dt = -F_sp - c_s (v_s - v_u)
//! m_u dv_u/dt =  F_sp + c_s (v_s - v_u) - k_u (x_u - z)
//! ```
//!
//! The frequency response solves `(i w I - A) X = b` with faer's LU, as
//! [`crate::LinearQuarterCar`] does for four states.

use crate::FrequencyResponse;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use quarter_sweep_model::laws::{Air2Linear, Air2Spring};
use quarter_sweep_model::{CarParams, Param};

/// The `air2_passive` quarter car linearised about rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearAir2QuarterCar {
    /// m_s, kg.
    pub sprung_mass_kg: f64,
    /// m_u, kg.
    pub unsprung_mass_kg: f64,
    /// k_u, N/m.
    pub tire_stiffness_n_per_m: f64,
    /// c_s, N s/m.
    pub damping_n_s_per_m: f64,
    /// The spring.
    pub spring: Air2Linear,
}

impl LinearAir2QuarterCar {
    /// The `air2_passive` car of `car`.
    pub fn of(car: &CarParams) -> Self {
        Self {
            sprung_mass_kg: car[Param::SprungMass],
            unsprung_mass_kg: car[Param::UnsprungMass],
            tire_stiffness_n_per_m: car[Param::TireStiffness],
            damping_n_s_per_m: car[Param::Damping],
            spring: Air2Spring::of(car).linearised(),
        }
    }

    /// The 5 x 5 state matrix `A`.
    pub fn state_matrix(&self) -> Mat<f64> {
        let (ms, mu) = (self.sprung_mass_kg, self.unsprung_mass_kg);
        let (ku, cs) = (self.tire_stiffness_n_per_m, self.damping_n_s_per_m);
        let s = &self.spring;
        let (kb, fm) = (s.bag_stiffness_n_per_m, s.force_per_mass_n_per_kg);
        let (g, pt, pm) = (
            s.conductance_kg_per_s_pa,
            s.bag_pressure_per_travel_pa_per_m,
            s.pressure_difference_per_mass_pa_per_kg,
        );
        let rows = [
            [0.0, 1.0, 0.0, 0.0, 0.0],
            [-kb / ms, -cs / ms, kb / ms, cs / ms, -fm / ms],
            [0.0, 0.0, 0.0, 1.0, 0.0],
            [kb / mu, cs / mu, -(kb + ku) / mu, -cs / mu, fm / mu],
            [-g * pt, 0.0, g * pt, 0.0, -g * pm],
        ];
        Mat::from_fn(5, 5, |i, j| rows[i][j])
    }

    /// The frequency response per metre of road at `f_hz`.
    pub fn frequency_response(&self, f_hz: f64) -> FrequencyResponse {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let a = self.state_matrix();
        let m = Mat::<c64>::from_fn(5, 5, |i, j| {
            let diag = if i == j {
                c64::new(0.0, w)
            } else {
                c64::new(0.0, 0.0)
            };
            diag - c64::new(a[(i, j)], 0.0)
        });
        let rhs = Mat::<c64>::from_fn(5, 1, |i, _| {
            c64::new(
                if i == 3 {
                    self.tire_stiffness_n_per_m / self.unsprung_mass_kg
                } else {
                    0.0
                },
                0.0,
            )
        });
        let x = m.partial_piv_lu().solve(&rhs);
        FrequencyResponse {
            x_s: x[(0, 0)],
            a_s: c64::new(-w * w, 0.0) * x[(0, 0)],
            tire_force: (x[(2, 0)] - c64::new(1.0, 0.0)) * self.tire_stiffness_n_per_m,
            travel: x[(0, 0)] - x[(2, 0)],
        }
    }
}
