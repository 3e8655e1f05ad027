//! Clipped optimal control (Hrovat 1997): the damper follows the active LQR law where it
//! can.
//!
//! The design model is the undamped quarter car with a force actuator `u` between body
//! and wheel (+u on the body, -u on the wheel), state `x = [x_s - x_u, v_s, x_u - z, v_u]`
//! and the road velocity as white noise:
//!
//! ```text
//! d(x_s - x_u)/dt = v_s - v_u          m_s dv_s/dt = -k (x_s - x_u) + u
//! d(x_u - z)/dt   = v_u - dz/dt        m_u dv_u/dt =  k (x_s - x_u) - k_u (x_u - z) - u
//! ```
//!
//! with `k = k_s` for the linear spring and the air spring's `k_air(0)`
//! ([`SpringLaw::rest_stiffness_n_per_m`]). The gain `u = -K x` minimises
//! `E[q_acc a_s^2 + q_travel (x_s - x_u)^2 + q_tire (x_u - z)^2 + r u^2]`, where
//! `a_s = (-k (x_s - x_u) + u) / m_s` gives the cross weight: `Q = q_acc c^T c +
//! diag(q_travel, 0, q_tire, 0)`, `n = q_acc c^T / m_s`, `R = q_acc / m_s^2 + r`, with
//! `c = [-k / m_s, 0, 0, 0]`. K comes from the Riccati equation ([`crate::linalg::care`],
//! faer), once per car. The damper then commands `c = clamp(-u / v_rel, c_min, c_max)` if
//! `-u v_rel > 0` (the force it can give has the sign of `v_rel`), else `c_min`.
//!
//! ```
//! use quarter_sweep_model::laws::{Linear, LqrDesign};
//! use quarter_sweep_model::CarParams;
//!
//! let design = LqrDesign::of::<Linear>(&CarParams::default());
//! let k = design.gain().unwrap();
//! // The active law damps the body: u opposes v_s.
//! assert!(k[1] > 0.0);
//! assert!(design.care().residual(&design.solve().unwrap().x) < 1e-10);
//! ```

use super::{Clip, DamperLaw, Sensors, SpringLaw};
use crate::lanes::LANES;
use crate::linalg::{care, Care, CareSolution, RiccatiError};
use crate::simd::Wide;
use crate::{CarParams, DamperKind, Param};

/// The clipped-LQR damper.
#[derive(Clone, Copy, Debug)]
pub struct Lqr;

/// What the LQR gain depends on: the design model and the weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrDesign {
    /// m_s, kg.
    pub sprung_mass_kg: f64,
    /// m_u, kg.
    pub unsprung_mass_kg: f64,
    /// The spring's stiffness at rest k, N/m.
    pub spring_stiffness_n_per_m: f64,
    /// k_u, N/m.
    pub tire_stiffness_n_per_m: f64,
    /// Weight of `a_s^2`.
    pub q_acc: f64,
    /// Weight of `(x_s - x_u)^2`, 1/s^4.
    pub q_travel_1_s4: f64,
    /// Weight of `(x_u - z)^2`, 1/s^4.
    pub q_tire_1_s4: f64,
    /// Weight of `u^2`, 1/kg^2.
    pub r_1_kg2: f64,
}

impl LqrDesign {
    /// The design of `car` with spring `S`.
    pub fn of<S: SpringLaw>(car: &CarParams) -> Self {
        Self {
            sprung_mass_kg: car[Param::SprungMass],
            unsprung_mass_kg: car[Param::UnsprungMass],
            spring_stiffness_n_per_m: S::rest_stiffness_n_per_m(car),
            tire_stiffness_n_per_m: car[Param::TireStiffness],
            q_acc: car[Param::LqrQAcc],
            q_travel_1_s4: car[Param::LqrQTravel],
            q_tire_1_s4: car[Param::LqrQTire],
            r_1_kg2: car[Param::LqrR],
        }
    }

    /// The state matrix of the undamped design model (module doc).
    pub fn state_matrix(&self) -> [[f64; 4]; 4] {
        let (ms, mu) = (self.sprung_mass_kg, self.unsprung_mass_kg);
        let (k, ku) = (self.spring_stiffness_n_per_m, self.tire_stiffness_n_per_m);
        [
            [0.0, 1.0, 0.0, -1.0],
            [-k / ms, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [k / mu, 0.0, -ku / mu, 0.0],
        ]
    }

    /// The actuator's input vector.
    pub fn input_vector(&self) -> [f64; 4] {
        [
            0.0,
            1.0 / self.sprung_mass_kg,
            0.0,
            -1.0 / self.unsprung_mass_kg,
        ]
    }

    /// The Riccati problem (module doc).
    pub fn care(&self) -> Care<4> {
        let ms = self.sprung_mass_kg;
        let c0 = -self.spring_stiffness_n_per_m / ms;
        let d = 1.0 / ms;
        let mut q = [[0.0; 4]; 4];
        q[0][0] = self.q_acc * c0 * c0 + self.q_travel_1_s4;
        q[2][2] = self.q_tire_1_s4;
        Care {
            a: self.state_matrix(),
            b: self.input_vector(),
            q,
            n: [self.q_acc * c0 * d, 0.0, 0.0, 0.0],
            r: self.q_acc * d * d + self.r_1_kg2,
        }
    }

    /// The Riccati solution, from a passive damper at 0.5 of the body's critical damping
    /// (under which the undamped car is stable).
    pub fn solve(&self) -> Result<CareSolution<4>, RiccatiError> {
        let c = (self.spring_stiffness_n_per_m * self.sprung_mass_kg)
            .abs()
            .sqrt()
            .max(1.0);
        care(&self.care(), [0.0, c, 0.0, -c])
    }

    /// The gain `K` of `u = -K x`: N/m, N s/m, N/m, N s/m.
    pub fn gain(&self) -> Result<[f64; 4], RiccatiError> {
        self.solve().map(|s| s.k)
    }
}

/// The gain of one car, NaN where the design has no solution (the registry's ranges keep
/// every design solvable; [`clip_of`] then makes the run diverge and say so in its
/// status rather than run with the valve off). The last
/// design solved on this thread is remembered: a sweep's chunks mostly share one (the
/// same bits either way, so results do not depend on which thread ran what).
fn gain_or_nan<S: SpringLaw>(car: &CarParams) -> [f64; 4] {
    thread_local! {
        static LAST: std::cell::Cell<Option<(LqrDesign, [f64; 4])>> =
            const { std::cell::Cell::new(None) };
    }
    let design = LqrDesign::of::<S>(car);
    if let Some((last, k)) = LAST.get() {
        if last == design {
            return k;
        }
    }
    let k = design.gain().unwrap_or([f64::NAN; 4]);
    LAST.set(Some((design, k)));
    k
}

/// The clip of a car with gain `k`: NaN where the gain is, so that the coefficient and
/// the state become NaN at the first step (status `diverged`) instead of `c_min` for
/// ever (a NaN command fails the valve's `-u v_rel > 0` test).
fn clip_of(car: &CarParams, k: &[f64; 4]) -> Clip<f64> {
    if k.iter().all(|v| v.is_finite()) {
        Clip::of(car)
    } else {
        Clip {
            c_min: f64::NAN,
            c_max: f64::NAN,
        }
    }
}

/// A chunk's (or one car's) LQR constants.
#[derive(Clone, Copy, Debug)]
pub struct LqrLanes<V> {
    /// The gain's four entries.
    k: [V; 4],
    clip: Clip<V>,
}

impl DamperLaw for Lqr {
    const KIND: DamperKind = DamperKind::Lqr;
    type Lanes<W: Wide> = LqrLanes<W::V>;

    #[inline(always)]
    fn lanes<W: Wide, S: SpringLaw>(w: W, cars: &[CarParams; LANES]) -> LqrLanes<W::V> {
        // One Riccati solve per distinct design (a chunk's padding and its cars that
        // differ only in the clip or the lag share one).
        let mut gains = [[0.0; 4]; LANES];
        for i in 0..LANES {
            let same = i > 0 && LqrDesign::of::<S>(&cars[i]) == LqrDesign::of::<S>(&cars[i - 1]);
            gains[i] = if same {
                gains[i - 1]
            } else {
                gain_or_nan::<S>(&cars[i])
            };
        }
        let clips: [Clip<f64>; LANES] = std::array::from_fn(|i| clip_of(&cars[i], &gains[i]));
        LqrLanes {
            k: std::array::from_fn(|j| w.load(&std::array::from_fn(|i| gains[i][j]))),
            clip: Clip {
                c_min: w.load(&clips.map(|c| c.c_min)),
                c_max: w.load(&clips.map(|c| c.c_max)),
            },
        }
    }

    #[inline(always)]
    fn command<W: Wide>(w: W, l: &LqrLanes<W::V>, s: &Sensors<W::V>) -> (W::V, W::M) {
        let rel = w.sub(s.v_s, s.v_u);
        // -u = K x.
        let minus_u = w.fma(
            l.k[3],
            s.v_u,
            w.fma(
                l.k[2],
                s.tire_deflection_m,
                w.fma(l.k[1], s.v_s, w.mul(l.k[0], s.travel_m)),
            ),
        );
        let on = w.gt(w.mul(minus_u, rel), w.splat(0.0));
        // Computed in every lane; selected only where the valve is on (rel != 0 there).
        let commanded = l.clip.lanes(w, w.div(minus_u, rel));
        (w.select(on, commanded, l.clip.c_min), on)
    }

    type Scalar = LqrLanes<f64>;
    fn scalar<S: SpringLaw>(car: &CarParams) -> LqrLanes<f64> {
        let k = gain_or_nan::<S>(car);
        LqrLanes {
            k,
            clip: clip_of(car, &k),
        }
    }
    #[inline(always)]
    fn command_scalar(l: &LqrLanes<f64>, s: &Sensors<f64>) -> (f64, bool) {
        let rel = s.v_s - s.v_u;
        let minus_u =
            l.k[0] * s.travel_m + l.k[1] * s.v_s + l.k[2] * s.tire_deflection_m + l.k[3] * s.v_u;
        if minus_u * rel > 0.0 {
            (l.clip.scalar(minus_u / rel), true)
        } else {
            (l.clip.c_min, false)
        }
    }
    fn max_coefficient_n_s_per_m(car: &CarParams) -> f64 {
        Clip::of(car).c_max
    }
}
