//! The `air2` spring in the kernel against references that share no code with it: an
//! independent RK4 of the two-chamber equations (both masses as states, so that their sum
//! is a check), the `air` spring at the two limits of the orifice, and the faer frequency
//! response of the linearisation; and the lanes against the scalar path.

use quarter_sweep_analysis::{LinearAir2QuarterCar, MetricAccumulator, MetricConfig, Metrics};
use quarter_sweep_engine::{run_metrics, run_recorded, Job};
use quarter_sweep_model::{
    CarParams, ControlMode, Cutoff, Iso8608, LaneStatus, ModelKind, Param, Road, RoadClass,
    RoadProfile,
};
use quarter_sweep_reference::simulate_car_scalar;

const BILATERAL: f64 = 1.0;

/// The two-chamber quarter car (passive damper, bilateral tire) written from the equations
/// of docs/design.md ("air2") with plain `powf`, no fused operations and no code of the
/// crate, integrated by classical RK4 on the road's own half-step samples. State
/// `[x_s, v_s, x_u, v_u, m_b, m_r]`: the reservoir's mass is integrated too, so that
/// `m_b + m_r` is a check of the flow's bookkeeping. Returns the states at every step
/// point, the smallest pressure ratio `p_d / p_u` seen at a step point, and whether the
/// flow stayed in range.
struct Reference {
    states: Vec<[f64; 6]>,
    min_ratio: f64,
}

fn reference(car: &CarParams, road: &RoadProfile) -> Reference {
    let g = |p: Param| car[p];
    let (ms, mu, ku, cs) = (
        g(Param::SprungMass),
        g(Param::UnsprungMass),
        g(Param::TireStiffness),
        g(Param::Damping),
    );
    let (p0, pa, v0, n, h0) = (
        g(Param::P0),
        g(Param::Pa),
        g(Param::V0),
        g(Param::PolytropicN),
        g(Param::H0),
    );
    let (d, cd, t0) = (
        g(Param::OrificeDiameter),
        g(Param::DischargeCoefficient),
        g(Param::Temperature),
    );
    // Seed eq. 5, by Horner's rule.
    let area =
        |dh: f64| ((((-531.0 * dh - 4.68) * dh + 10.6) * dh - 0.601) * dh + 0.00261) * dh + 0.0451;
    let r_gas = 287.05;
    let gamma: f64 = 1.4;
    let rho0 = p0 / (r_gas * t0);
    let vr = v0 - 0.0451 * h0;
    let a_o = std::f64::consts::PI * d * d / 4.0;
    let r_star = (2.0 / (gamma + 1.0)).powf(gamma / (gamma - 1.0));
    let phi = |r: f64| (r.powf(2.0 / gamma) - r.powf((gamma + 1.0) / gamma)).sqrt();
    // ISO 6358 from the upstream state; linear in the pressure difference above 0.995.
    let mdot_one_way = |p_u: f64, rho_u: f64, p_d: f64| {
        let t_u = p_u / (rho_u * r_gas);
        let r = p_d / p_u;
        let psi = if r > 0.995 {
            phi(0.995) * (1.0 - r) / 0.005
        } else if r >= r_star {
            phi(r)
        } else {
            phi(r_star)
        };
        cd * a_o * p_u * (2.0 * gamma / ((gamma - 1.0) * r_gas * t_u)).sqrt() * psi
    };
    let static_force = (p0 - pa) * 0.0451;
    // (derivatives, pressure ratio p_d / p_u)
    let rhs = |y: [f64; 6], z: f64| {
        let dh = y[2] - y[0];
        let ae = area(dh);
        let vb = ae * (h0 - dh);
        let rho_b = y[4] / vb;
        let rho_r = y[5] / vr;
        let p_b = p0 * (rho_b / rho0).powf(n);
        let p_r = p0 * (rho_r / rho0).powf(n);
        let (mdot, ratio) = if p_b >= p_r {
            (mdot_one_way(p_b, rho_b, p_r), p_r / p_b)
        } else {
            (-mdot_one_way(p_r, rho_r, p_b), p_b / p_r)
        };
        // Spring deviation force, tension-positive, plus the damper.
        let f_sp = static_force - (p_b - pa) * ae;
        let f = f_sp + cs * (y[1] - y[3]);
        let f_t = ku * (y[2] - z);
        ([y[1], -f / ms, y[3], (f - f_t) / mu, -mdot, mdot], ratio)
    };
    let dt = road.dt_s();
    let z = road.half_step_m();
    let z0 = road.initial_height_m();
    let mut y = [z0, 0.0, z0, 0.0, rho0 * 0.0451 * h0, rho0 * vr];
    let mut out = Reference {
        states: vec![y],
        min_ratio: 1.0,
    };
    for k in 0..road.n_steps() {
        let add = |a: [f64; 6], b: [f64; 6], s: f64| std::array::from_fn(|i| a[i] + s * b[i]);
        let (k1, ratio) = rhs(y, z[2 * k]);
        out.min_ratio = out.min_ratio.min(ratio);
        let (k2, _) = rhs(add(y, k1, dt / 2.0), z[2 * k + 1]);
        let (k3, _) = rhs(add(y, k2, dt / 2.0), z[2 * k + 1]);
        let (k4, _) = rhs(add(y, k3, dt), z[2 * k + 2]);
        y = std::array::from_fn(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        out.states.push(y);
    }
    out
}

/// The largest relative difference `|other - reference| / |reference|` over every metric
/// (0 where the two are equal, infinite for a NaN), with the metric's name and both values.
fn worst_rel(reference: &Metrics, other: &Metrics) -> (f64, &'static str, f64, f64) {
    let list = |m: &Metrics| {
        [
            (m.rms_acc_m_s2, "rms_acc"),
            (m.rms_disp_m, "rms_disp"),
            (m.rms_tire_force_n, "rms_tire_force"),
            (m.peak_acc_m_s2, "peak_acc"),
            (m.rms_travel_m, "rms_travel"),
            (m.max_travel_m, "max_travel"),
            (m.rms_acc_wk_m_s2, "rms_acc_wk"),
            (m.vdv_m_s1_75, "vdv"),
            (m.road_holding.dlc, "dlc"),
            (m.road_holding.min_contact_force_n, "min_contact"),
        ]
    };
    list(reference)
        .into_iter()
        .zip(list(other))
        .map(|((r, what), (o, _))| {
            // A NaN is no agreement: it counts as an infinite difference.
            let rel = if r == o {
                0.0
            } else {
                let d = (o - r).abs() / r.abs().max(1e-300);
                if d.is_nan() {
                    f64::INFINITY
                } else {
                    d
                }
            };
            (rel, what, r, o)
        })
        .fold((0.0, "", 0.0, 0.0), |w, x| if x.0 > w.0 { x } else { w })
}

fn class_c(dt_s: f64, n: usize) -> RoadProfile {
    Road::Iso8608(Iso8608 {
        gd_n0_m3: RoadClass::C.gd_n0_m3(),
        speed_mps: 20.0,
        cutoff: Cutoff::default(),
        seed: 11,
    })
    .profile(dt_s, n)
}

fn metrics(
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    warmup: usize,
) -> Vec<Option<Metrics>> {
    let config = MetricConfig {
        dt_s: road.dt_s(),
        warmup_steps: warmup,
        step: None,
    };
    run_metrics(&Job {
        model,
        cars,
        road,
        control: ControlMode::PerStep,
        metrics: &config,
    })
    .into_iter()
    .map(|l| l.metrics)
    .collect()
}

/// A car that chokes the orifice on an 8 cm step: a heavy body on a stiff tire and a
/// short bag, so that the bag is compressed before air can leave it through 1 mm
/// (measured smallest pressure ratio 0.39, against r* = 0.528).
fn choking_car() -> CarParams {
    CarParams::default()
        .with(Param::OrificeDiameter, 0.001)
        .with(Param::PolytropicN, 1.67)
        .with(Param::SprungMass, 2000.0)
        .with(Param::TireStiffness, 5e5)
        .with(Param::H0, 0.15)
        .with(Param::Contact, BILATERAL)
}

mod limits {
    use super::*;

    #[test]
    fn a_wide_orifice_reproduces_the_lumped_air_spring() {
        // The orifice relaxes the pressures at a rate proportional to its area: about
        // 2.0e4 1/s at 0.2 m, 1.25e5 1/s at 0.5 m. What is left of the bag's own stiffness
        // goes as (bag / lumped stiffness - 1) omega / rate: at 0.2 m (dt = 1e-4 s) the
        // metrics differ from `air` by up to 3.6e-3 (max_travel, class C; rms_disp 4.8e-3
        // on the 1.5 Hz sine, near the body's resonance), measured; at 0.5 m by a sixth of
        // that. dt = 1.6e-5 s keeps rate dt at 2.0 for RK4.
        let (dt, n) = (1.6e-5, 312_500);
        let roads = [
            class_c(dt, n),
            Road::Sine {
                amplitude_m: 0.02,
                frequency_hz: 1.5,
            }
            .profile(dt, n),
        ];
        let cars: Vec<CarParams> = [0.5e6, 0.7e6, 0.9e6]
            .iter()
            .map(|&p0| {
                // c_min > 0: with the seed's c_min = 0 a skyhook leaves the wheel hop
                // undamped but for the orifice's own loss, which `air` lacks, and the two
                // differ by 1-3 % on class C at 0.2 m (measured).
                CarParams::default()
                    .with(Param::P0, p0)
                    .with(Param::OrificeDiameter, 0.5)
                    .with(Param::CMin, 300.0)
            })
            .collect();
        for road in &roads {
            for (air_damper, air2_damper) in [
                (ModelKind::AIR_PASSIVE, ModelKind::AIR2_PASSIVE),
                (ModelKind::AIR_SKYHOOK, ModelKind::AIR2_SKYHOOK),
            ] {
                let a = metrics(air_damper, &cars, road, 62_500);
                let b = metrics(air2_damper, &cars, road, 62_500);
                for (a, b) in a.iter().zip(&b) {
                    let (a, b) = (a.unwrap(), b.unwrap());
                    let (rel, what, x, y) = worst_rel(&a, &b);
                    assert!(
                        rel < 2e-3,
                        "{air2_damper} {what}: air {x} vs air2 {y} ({rel:e})"
                    );
                }
            }
        }
    }

    #[test]
    fn a_closed_valve_is_the_bag_alone() {
        // `air` with V0 = A_e(0) h0 has no reservoir: the bag alone, the same equations as
        // a closed `air2` (outside a spec: the spec asks V0 above the bag volume).
        let (dt, n) = (1e-3, 10_000);
        let road = class_c(dt, n);
        let cars: Vec<CarParams> = [800.0, 1500.0, 2500.0]
            .iter()
            .map(|&c| {
                CarParams::default()
                    .with(Param::Damping, c)
                    .with(Param::OrificeDiameter, 0.0)
            })
            .collect();
        let bags: Vec<CarParams> = cars
            .iter()
            .map(|c| {
                c.with(
                    Param::V0,
                    quarter_sweep_model::laws::AE_AT_REST_M2 * c[Param::H0],
                )
            })
            .collect();
        let a = metrics(ModelKind::AIR_PASSIVE, &bags, &road, 1_000);
        let b = metrics(ModelKind::AIR2_PASSIVE, &cars, &road, 1_000);
        for (a, b) in a.iter().zip(&b) {
            let (a, b) = (a.unwrap(), b.unwrap());
            let (rel, what, x, y) = worst_rel(&a, &b);
            assert!(
                rel < 1e-9,
                "{what}: bag alone {x} vs closed air2 {y} ({rel:e})"
            );
        }
    }
}

mod reference_integration {
    use super::*;

    fn recorded_x_s(
        model: ModelKind,
        car: &CarParams,
        road: &RoadProfile,
    ) -> (LaneStatus, Vec<f64>) {
        let config = MetricConfig {
            dt_s: road.dt_s(),
            warmup_steps: 0,
            step: None,
        };
        let out = run_recorded(&Job {
            model,
            cars: std::slice::from_ref(car),
            road,
            control: ControlMode::PerStep,
            metrics: &config,
        });
        let (lane, samples) = &out[0];
        (
            lane.outcome.status,
            samples.iter().map(|s| s.x_s_m).collect(),
        )
    }

    #[test]
    fn the_kernel_follows_an_independent_integration_choked_and_unchoked_and_mass_is_conserved() {
        let dt = 1e-3;
        // A large step through a small orifice chokes; a 10 mm orifice on a rough road
        // stays unchoked.
        let step = Road::Step {
            amplitude_m: 0.08,
            t0_s: 0.1,
        }
        .profile(dt, 3_000);
        let cases = [
            (choking_car(), step, true),
            (
                CarParams::default().with(Param::Contact, BILATERAL),
                class_c(dt, 5_000),
                false,
            ),
        ];
        for (car, road, chokes) in cases {
            let r = reference(&car, &road);
            let r_star = quarter_sweep_model::laws::choked_ratio();
            assert_eq!(
                r.min_ratio < r_star,
                chokes,
                "smallest pressure ratio {}",
                r.min_ratio
            );
            let (m0, last) = (r.states[0], r.states.last().unwrap());
            let drift = ((last[4] + last[5]) - (m0[4] + m0[5])).abs() / (m0[4] + m0[5]);
            assert!(
                drift < 1e-12,
                "bag plus reservoir mass drifted by {drift:e}"
            );
            let (status, x_s) = recorded_x_s(ModelKind::AIR2_PASSIVE, &car, &road);
            assert_eq!(status, LaneStatus::Ok);
            let worst = x_s
                .iter()
                .zip(&r.states)
                .map(|(a, b)| (a - b[0]).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-9,
                "x_s differs from the reference by {worst:e} m"
            );
        }
    }

    #[test]
    fn a_too_wide_orifice_for_the_step_diverges_in_rk4_and_the_kernel_says_flow_unstable() {
        // 0.3 m at dt = 1 ms: rate dt about 45, far outside RK4's region (`sweep check`
        // refuses such a spec); run directly, the lane ends with a status, not a panic.
        let road = class_c(1e-3, 2_000);
        let car = CarParams::default()
            .with(Param::OrificeDiameter, 0.3)
            .with(Param::Contact, BILATERAL);
        let r = reference(&car, &road);
        assert!(
            r.states.iter().any(|s| s.iter().any(|v| !v.is_finite())),
            "the independent RK4 must diverge"
        );
        let (status, _) = recorded_x_s(ModelKind::AIR2_PASSIVE, &car, &road);
        assert_eq!(status, LaneStatus::FlowUnstable);
        let mut rec = quarter_sweep_model::Recorder::with_steps(road.n_steps());
        let scalar = simulate_car_scalar(
            &car,
            ModelKind::AIR2_PASSIVE,
            &road,
            ControlMode::PerStep,
            &mut rec,
        );
        assert_eq!(scalar.status, LaneStatus::FlowUnstable);
    }
}

mod frequency_response {
    use super::*;

    #[test]
    fn a_small_sine_agrees_with_the_linearisation() {
        // 1 mm road sine, 0.2-10 Hz: the steady-state amplitude of x_s and of the tire
        // force after the transient, from the last whole periods, against |H(f)| of the
        // 5-state linearisation (faer).
        let dt = 1e-3;
        let car = CarParams::default()
            .with(Param::Contact, BILATERAL)
            .with(Param::OrificeDiameter, 0.006);
        let lin = LinearAir2QuarterCar::of(&car);
        for f in [0.2f64, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 8.0, 10.0] {
            let periods = (30.0 * f).clamp(12.0, 60.0);
            let duration = periods / f + 15.0;
            let n = (duration / dt).round() as usize;
            let road = Road::Sine {
                amplitude_m: 1e-3,
                frequency_hz: f,
            }
            .profile(dt, n);
            let config = MetricConfig {
                dt_s: dt,
                warmup_steps: 0,
                step: None,
            };
            let out = run_recorded(&Job {
                model: ModelKind::AIR2_PASSIVE,
                cars: &[car],
                road: &road,
                control: ControlMode::PerStep,
                metrics: &config,
            });
            let samples = &out[0].1;
            // The last 10 whole periods (at least 5 s).
            let window = ((10.0f64 / f).max(5.0) * f).round() / f;
            let from = samples.len() - (window / dt).round() as usize;
            let rms = |g: &dyn Fn(&quarter_sweep_model::Sample) -> f64| {
                let v: Vec<f64> = samples[from..].iter().map(g).collect();
                let mean = v.iter().sum::<f64>() / v.len() as f64;
                (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
            };
            let h = lin.frequency_response(f);
            for (sim, want, what) in [
                (rms(&|s| s.x_s_m), h.x_s.norm() * 1e-3 / 2f64.sqrt(), "x_s"),
                (
                    rms(&|s| s.tire_force_n),
                    h.tire_force.norm() * 1e-3 / 2f64.sqrt(),
                    "tire force",
                ),
            ] {
                let rel = (sim - want).abs() / want;
                assert!(
                    rel < 0.01,
                    "{f} Hz {what}: simulated {sim:e} vs linear {want:e} ({rel:.4})"
                );
            }
        }
    }
}

mod lanes {
    use super::*;

    #[test]
    fn the_lanes_match_the_scalar_path_choked_and_unchoked() {
        let dt = 1e-3;
        let roads = [
            Road::Step {
                amplitude_m: 0.08,
                t0_s: 0.1,
            }
            .profile(dt, 3_000),
            class_c(dt, 5_000),
        ];
        let cars: Vec<CarParams> = (0..10)
            .map(|i| {
                let base = if i < 5 {
                    choking_car()
                } else {
                    CarParams::default()
                };
                base.with(
                    Param::OrificeDiameter,
                    [0.0, 0.001, 0.004, 0.01, 0.03][i % 5],
                )
                .with(Param::ZetaSky, 0.2 + 0.1 * i as f64)
            })
            .collect();
        let mut compared = 0;
        for road in &roads {
            let config = MetricConfig {
                dt_s: dt,
                warmup_steps: 0,
                step: None,
            };
            for model in ModelKind::ALL
                .into_iter()
                .filter(|m| m.spring == quarter_sweep_model::SpringKind::Air2)
            {
                let job = Job {
                    model,
                    cars: &cars,
                    road,
                    control: ControlMode::PerStep,
                    metrics: &config,
                };
                for (car, lane) in cars.iter().zip(run_metrics(&job)) {
                    let mut acc = MetricAccumulator::new(&config);
                    let outcome = quarter_sweep_reference::simulate_car_scalar_kernel_order(
                        car,
                        model,
                        road,
                        ControlMode::PerStep,
                        &mut acc,
                    );
                    let plain = {
                        let mut acc = MetricAccumulator::new(&config);
                        let o =
                            simulate_car_scalar(car, model, road, ControlMode::PerStep, &mut acc);
                        (o, acc.finish())
                    };
                    assert_eq!(outcome, lane.outcome, "{model}");
                    if !outcome.status.is_ok() {
                        continue;
                    }
                    let (a, b) = (lane.metrics.unwrap(), acc.finish().unwrap());
                    // The kernel-order force is the lanes' bit for bit; the metric
                    // accumulators may round the Wk filter differently.
                    let (rel, what, y, x) = worst_rel(&b, &a);
                    assert!(rel <= 1e-12, "{model} {what} (kernel order): {x} vs {y}");
                    // The plain scalar path (powf): within 1e-12 for the laws without an
                    // on/off switch.
                    let switching = matches!(
                        model.damper,
                        quarter_sweep_model::DamperKind::SkyhookOnOff
                            | quarter_sweep_model::DamperKind::Add
                            | quarter_sweep_model::DamperKind::ShAdd
                    );
                    if !switching {
                        assert_eq!(plain.0, lane.outcome, "{model}");
                        let c = plain.1.unwrap();
                        let (rel, what, y, x) = worst_rel(&c, &a);
                        assert!(rel <= 1e-12, "{model} {what}: {x} vs {y} ({rel:e})");
                    }
                    compared += 1;
                }
            }
        }
        assert!(compared >= 120, "only {compared} ok runs compared");
    }
}
