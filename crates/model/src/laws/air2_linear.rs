//! `air2` linearised about rest ([`super::Air2Spring::linearised`]): a Zener element, the
//! bag's stiffness in parallel with the reservoir's share behind the orifice's damping.
//!
//! ```
//! use quarter_sweep_model::laws::Air2Spring;
//! use quarter_sweep_model::CarParams;
//!
//! let lin = Air2Spring::of(&CarParams::default()).linearised();
//! // At zero frequency the pressures equalise: the stiffness is below the bag's.
//! assert!(lin.static_stiffness_n_per_m() < lin.bag_stiffness_n_per_m);
//! // Far above the orifice's corner the valve has no time to pass air: the bag alone.
//! let (re, _) = lin.dynamic_stiffness_n_per_m(1e6 * lin.orifice_rate_1_s());
//! assert!((re - lin.bag_stiffness_n_per_m).abs() < 1e-6 * re);
//! ```

/// `air2` linearised about rest, in `travel = x_s - x_u` and the bag mass deviation
/// `dm`: `F_sp = k_b travel + F_m dm`, `d(dm)/dt = -G (p_t travel + p_m dm)` (the
/// pressure difference `p_b - p_r` is `p_t travel + p_m dm`). One internal state: a
/// Zener element, the bag's stiffness `k_b` in parallel with the reservoir's share in
/// series with the orifice's damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Air2Linear {
    /// `k_b = dF_sp/d(travel)` with the bag's mass held: the bag alone's stiffness, N/m.
    pub bag_stiffness_n_per_m: f64,
    /// `F_m = dF_sp/d(m_b)`, N/kg.
    pub force_per_mass_n_per_kg: f64,
    /// `p_t = dp_b/d(travel)`, Pa/m.
    pub bag_pressure_per_travel_pa_per_m: f64,
    /// `p_m = d(p_b - p_r)/d(m_b)`, Pa/kg.
    pub pressure_difference_per_mass_pa_per_kg: f64,
    /// `G`: the linear orifice law's `dmdot / d(p_b - p_r)` at rest, kg/(s Pa).
    pub conductance_kg_per_s_pa: f64,
}

impl Air2Linear {
    /// The orifice mode's rate `G p_m`, 1/s: the eigenvalue `-G p_m` of the flow with
    /// the travel held (the relaxation rate of the pressure difference).
    pub fn orifice_rate_1_s(&self) -> f64 {
        self.conductance_kg_per_s_pa * self.pressure_difference_per_mass_pa_per_kg
    }

    /// The stiffness at zero frequency (pressures equalised): `k_b - F_m p_t / p_m`, N/m.
    pub fn static_stiffness_n_per_m(&self) -> f64 {
        self.bag_stiffness_n_per_m
            - self.force_per_mass_n_per_kg * self.bag_pressure_per_travel_pa_per_m
                / self.pressure_difference_per_mass_pa_per_kg
    }

    /// The dynamic stiffness at `omega`, as `(re, im)` N/m:
    /// `K = k_b - F_m G p_t / (i omega + G p_m)`.
    pub fn dynamic_stiffness_n_per_m(&self, omega_rad_s: f64) -> (f64, f64) {
        let g = self.conductance_kg_per_s_pa;
        let num = self.force_per_mass_n_per_kg * g * self.bag_pressure_per_travel_pa_per_m;
        let a = self.orifice_rate_1_s();
        // num / (a + i w) = num (a - i w) / (a^2 + w^2)
        let den = a * a + omega_rad_s * omega_rad_s;
        if den == 0.0 {
            // A closed valve at zero frequency: the bag alone.
            return (self.bag_stiffness_n_per_m, 0.0);
        }
        (
            self.bag_stiffness_n_per_m - num * a / den,
            num * omega_rad_s / den,
        )
    }
}
