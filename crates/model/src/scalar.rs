//! The plain scalar path: one car, the laws' scalar forms (`f64::powf`, `f64::clamp`),
//! no chunking, no SIMD. It is the reference the chunk kernel is tested against
//! (agreement within 1e-12 relative). It performs RK4 with the kernel's fused
//! multiply-adds, so that the two differ only in what is under test: the vector code,
//! the binomial-series power and the clipping. A spring's own states
//! ([`SpringLaw::ScalarState`]) are stepped with the car's four by the same RK4, in the
//! kernel's order of operations.

use crate::lanes::{LaneOutcome, LaneStatus, Observer, Sample};
use crate::laws::{
    lag_factors, static_load_n, tire_force_scalar, Contact, DamperLaw, ExtraScalar, Sensors,
    SpringLaw,
};
use crate::{CarParams, ControlMode, ModelKind, Param, RoadProfile};

/// Simulates one car on the scalar path (see the module doc).
pub fn simulate_car_scalar<O: Observer + ?Sized>(
    car: &CarParams,
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut O,
) -> LaneOutcome {
    simulate(car, model, road, control, obs, false)
}

/// [`simulate_car_scalar`] with the spring's force in the kernel's order of operations
/// ([`SpringLaw::scalar_kernel_order`]: for the air spring, the kernel's binomial series
/// instead of `powf`). For the on/off damper laws, whose switch turns a 1e-16 difference
/// in force into a different switching sequence: the laws and the vector code stay under
/// test, the series is tested against `powf` on its own.
pub fn simulate_car_scalar_kernel_order<O: Observer + ?Sized>(
    car: &CarParams,
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut O,
) -> LaneOutcome {
    simulate(car, model, road, control, obs, true)
}

fn simulate<O: Observer + ?Sized>(
    car: &CarParams,
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut O,
    kernel_order: bool,
) -> LaneOutcome {
    // The timing is read at run time (one loop per law pair, half the code of a loop per
    // timing): this path is the reference, not the hot one.
    let per_stage = control == ControlMode::PerStage;
    macro_rules! go {
        ($s:ty, $d:ty) => {
            run::<$s, $d, O>(car, road, obs, kernel_order, per_stage)
        };
    }
    crate::with_laws!(model, go)
}

/// Derivatives `(a_s, a_u, F_t)` of the state.
#[inline(always)]
fn accelerations(
    f_sp: f64,
    inv_ms: f64,
    inv_mu: f64,
    (ku, cap): (f64, f64),
    c: f64,
    [_, vs, xu, vu]: [f64; 4],
    z: f64,
) -> (f64, f64, f64) {
    // The kernel's contraction: spring plus damper force in one fused multiply-add.
    let f_susp = c.mul_add(vs - vu, f_sp);
    let f_t = tire_force_scalar(ku, xu, z, cap);
    (-f_susp * inv_ms, (f_susp - f_t) * inv_mu, f_t)
}

#[inline(always)]
fn axpy(y: [f64; 4], h: f64, d: [f64; 4]) -> [f64; 4] {
    std::array::from_fn(|i| h.mul_add(d[i], y[i]))
}

fn run<S: SpringLaw, D: DamperLaw, O: Observer + ?Sized>(
    car: &CarParams,
    road: &RoadProfile,
    obs: &mut O,
    kernel_order: bool,
    per_stage: bool,
) -> LaneOutcome {
    let spring = if kernel_order {
        S::scalar_kernel_order(car)
    } else {
        S::scalar(car)
    };
    let Some(spring) = spring else {
        return LaneOutcome {
            status: LaneStatus::StrokeExceeded,
            last_step: 0,
        };
    };
    let damper = D::scalar::<S>(car);
    let inv_ms = 1.0 / car[Param::SprungMass];
    let inv_mu = 1.0 / car[Param::UnsprungMass];
    let tire = (car[Param::TireStiffness], Contact::of(car).cap_n(car));
    let static_load = static_load_n(car);
    let dt = road.dt_s();
    let half = 0.5 * dt;
    let sixth = dt / 6.0;
    let n = road.n_steps();
    let z = road.half_step_m();
    assert_eq!(z.len(), 2 * n + 1, "road profile length");
    let z0 = road.initial_height_m();
    let mut y = [z0, 0.0, z0, 0.0];
    let mut xs = S::rest_scalar(&spring);
    // What the controller measures at `y`, with the spring force there and the
    // coefficient in force `c_prev` (the kernel's expression for `a_s`).
    let command = |y: &[f64; 4], f_sp: f64, c_prev: f64, z: f64| {
        D::command_scalar(
            &damper,
            &Sensors {
                v_s: y[1],
                v_u: y[3],
                travel_m: y[0] - y[2],
                tire_deflection_m: y[2] - z,
                a_s: if D::USES_ACCELERATION {
                    -c_prev.mul_add(y[1] - y[3], f_sp) * inv_ms
                } else {
                    0.0
                },
            },
        )
    };
    let spring_force =
        |y: &[f64; 4], xs: &S::ScalarState| S::force_scalar(&spring, y[0] - y[2], xs);
    // `(a_s, a_u, F_t)` and the spring states' derivatives, given the spring's.
    let acc = |c: f64, y: [f64; 4], (f_sp, dxs): (f64, S::ScalarState), z: f64| {
        (accelerations(f_sp, inv_ms, inv_mu, tire, c, y, z), dxs)
    };
    // The valve's lag state (docs: `laws::lag_factors`); a passive damper has none.
    let semi_active = D::KIND != crate::DamperKind::Passive;
    let (lag_half, lag_full) = lag_factors(car, dt);
    let mut c_in_force = car[Param::CMin];
    for k in 0..=n {
        let z_k = z[2 * k];
        let f1 = spring_force(&y, &xs);
        let c_k = c_in_force;
        // The kernel's lag: the command's value through the lag at the step's midpoint.
        let lagged = |u: f64| {
            if semi_active {
                (c_k - u).mul_add(lag_half, u)
            } else {
                u
            }
        };
        let (u, valve_on) = command(&y, f1.0, c_k, z_k);
        let c = lagged(u);
        let ((as1, au1, f_t), dx1) = acc(c, y, f1, z_k);
        obs.observe(&Sample {
            step: k,
            t_s: k as f64 * dt,
            x_s_m: y[0],
            v_s_m_s: y[1],
            x_u_m: y[2],
            v_u_m_s: y[3],
            a_s_m_s2: as1,
            z_m: z_k,
            tire_force_n: f_t,
            contact_force_n: static_load - f_t,
            static_load_n: static_load,
            travel_m: y[0] - y[2],
            valve_on,
        });
        if k == n {
            break;
        }
        let stage_c = |y: &[f64; 4], f_sp: f64, c_prev: f64, z: f64| {
            if per_stage {
                let u = command(y, f_sp, c_prev, z).0;
                (lagged(u), u)
            } else {
                (c, u)
            }
        };
        let z_h = z[2 * k + 1];
        let z_1 = z[2 * k + 2];
        let d1 = [y[1], as1, y[3], au1];
        let (y2, xs2) = (axpy(y, half, d1), xs.stage(half, dx1));
        let f2 = spring_force(&y2, &xs2);
        let (c2, _) = stage_c(&y2, f2.0, c, z_h);
        let ((as2, au2, _), dx2) = acc(c2, y2, f2, z_h);
        let d2 = [y2[1], as2, y2[3], au2];
        let (y3, xs3) = (axpy(y, half, d2), xs.stage(half, dx2));
        let f3 = spring_force(&y3, &xs3);
        let (c3, _) = stage_c(&y3, f3.0, c2, z_h);
        let ((as3, au3, _), dx3) = acc(c3, y3, f3, z_h);
        let d3 = [y3[1], as3, y3[3], au3];
        let (y4, xs4) = (axpy(y, dt, d3), xs.stage(dt, dx3));
        let f4 = spring_force(&y4, &xs4);
        let (c4, u_last) = stage_c(&y4, f4.0, c3, z_1);
        let ((as4, au4, _), dx4) = acc(c4, y4, f4, z_1);
        let d4 = [y4[1], as4, y4[3], au4];
        if semi_active {
            c_in_force = (c_k - u_last).mul_add(lag_full, u_last);
        }
        // d1 + 2 d2 + 2 d3 + d4 in the kernel's order and contraction.
        for i in 0..4 {
            let sum = 2.0f64.mul_add(d3[i], 2.0f64.mul_add(d2[i], d1[i])) + d4[i];
            y[i] = sixth.mul_add(sum, y[i]);
        }
        let dxs = dx1.stage(2.0, dx2).stage(2.0, dx3).add(dx4);
        xs = xs.stage(sixth, dxs);
        let status = if !y.iter().all(|v| v.is_finite()) {
            LaneStatus::Diverged
        } else if !(S::state_ok_scalar(&spring, &xs) && xs.is_finite()) {
            LaneStatus::FlowUnstable
        } else if !S::in_stroke_scalar(&spring, y[0] - y[2]) {
            LaneStatus::StrokeExceeded
        } else {
            continue;
        };
        return LaneOutcome {
            status,
            last_step: k,
        };
    }
    LaneOutcome {
        status: LaneStatus::Ok,
        last_step: n,
    }
}
