//! The semi-active damper laws beyond the seed's skyhook: their limits, bit for bit, and
//! what each does on a rough road (docs/design.md, "Damper laws").
//!
//! The laws' agreement with their plain scalar forms on sine, random and step roads, both
//! springs and both control timings, is in crates/analysis/tests/kernel_agreement.rs
//! (every model of `ModelKind::ALL`).

use quarter_sweep_analysis::{MetricConfig, Metrics};
use quarter_sweep_engine::{run_metrics, Job};
use quarter_sweep_model::{
    CarParams, ControlMode, Cutoff, DamperKind, Iso8608, ModelKind, Param, Road, RoadClass,
    RoadProfile, SpringKind,
};

const DT_S: f64 = 1e-3;

fn class_c(seed: u64, n_steps: usize) -> RoadProfile {
    Road::Iso8608(Iso8608 {
        gd_n0_m3: RoadClass::C.gd_n0_m3(),
        speed_mps: 20.0,
        cutoff: Cutoff::default(),
        seed,
    })
    .profile(DT_S, n_steps)
}

fn sine(n_steps: usize) -> RoadProfile {
    Road::Sine {
        amplitude_m: 0.02,
        frequency_hz: 1.5,
    }
    .profile(DT_S, n_steps)
}

/// The metrics of every car (all runs must be `ok`), through the engine's entry points.
fn metrics(
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
) -> Vec<Metrics> {
    let config = MetricConfig {
        dt_s: DT_S,
        warmup_steps: road.n_steps() / 5,
        step: None,
    };
    let job = Job {
        model,
        cars,
        road,
        control,
        metrics: &config,
    };
    run_metrics(&job)
        .into_iter()
        .map(|l| {
            assert!(l.outcome.status.is_ok(), "{model}: {:?}", l.outcome);
            l.metrics.expect("a window")
        })
        .collect()
}

/// Cars that differ in every control parameter (and in the valve's clip).
fn control_cars() -> Vec<CarParams> {
    let base = CarParams::default();
    vec![
        base,
        base.with(Param::ZetaSky, 0.2)
            .with(Param::ZetaGnd, 0.8)
            .with(Param::CMin, 300.0)
            .with(Param::CMax, 4000.0),
        base.with(Param::ZetaSky, 1.2)
            .with(Param::ZetaGnd, 0.1)
            .with(Param::CMin, 100.0)
            .with(Param::CMax, 2500.0)
            .with(Param::SprungMass, 650.0),
    ]
}

fn roads() -> Vec<(&'static str, RoadProfile)> {
    vec![("class C", class_c(11, 6000)), ("sine", sine(4000))]
}

fn every_case(mut check: impl FnMut(SpringKind, ControlMode, &str, &RoadProfile)) {
    for (name, road) in roads() {
        for spring in SpringKind::ALL {
            for control in [ControlMode::PerStep, ControlMode::PerStage] {
                check(spring, control, name, &road);
            }
        }
    }
}

#[test]
fn hybrid_at_alpha_1_is_skyhook_and_at_alpha_0_is_groundhook_bit_for_bit() {
    every_case(|spring, control, name, road| {
        for (alpha, twin) in [(1.0, DamperKind::Skyhook), (0.0, DamperKind::Groundhook)] {
            let cars: Vec<_> = control_cars()
                .into_iter()
                .map(|c| c.with(Param::HybridAlpha, alpha))
                .collect();
            let hybrid = metrics(
                ModelKind::new(spring, DamperKind::Hybrid),
                &cars,
                road,
                control,
            );
            let other = metrics(ModelKind::new(spring, twin), &cars, road, control);
            assert_eq!(hybrid, other, "{spring:?} {control:?} {name} alpha {alpha}");
        }
        // And in between it is neither.
        let cars = control_cars();
        let hybrid = metrics(
            ModelKind::new(spring, DamperKind::Hybrid),
            &cars,
            road,
            control,
        );
        let sky = metrics(
            ModelKind::new(spring, DamperKind::Skyhook),
            &cars,
            road,
            control,
        );
        assert_ne!(hybrid, sky, "{spring:?} {control:?} {name}");
    });
}

/// Every semi-active law with `c_min = c_max = c` and a valve time constant `tau` gives
/// the passive damper `c`'s metrics, bit for bit, in every case.
fn assert_semi_active_equals_passive(tau: f64) {
    let c = 1500.0;
    every_case(|spring, control, name, road| {
        let cars: Vec<_> = control_cars()
            .into_iter()
            .map(|car| {
                car.with(Param::CMin, c)
                    .with(Param::CMax, c)
                    .with(Param::Damping, c)
                    .with(Param::DamperTimeConstant, tau)
            })
            .collect();
        let passive = metrics(
            ModelKind::new(spring, DamperKind::Passive),
            &cars,
            road,
            control,
        );
        for damper in DamperKind::SEMI_ACTIVE {
            let got = metrics(ModelKind::new(spring, damper), &cars, road, control);
            assert_eq!(
                got, passive,
                "{damper:?} {spring:?} {control:?} {name} tau {tau}"
            );
        }
    });
}

#[test]
fn every_semi_active_law_with_c_min_equal_to_c_max_is_the_passive_damper() {
    assert_semi_active_equals_passive(0.0);
}

/// Means of `f` for models `a` and `b` over 16 class C replicates at 20 m/s (the same
/// roads for both, 50 s each: the replicate-to-replicate spread of an RMS over a short
/// road is as large as the laws' differences), over the replicates where both runs are
/// `ok` (a soft law may leave the air spring's stroke on one).
fn paired_class_c_means(
    a: ModelKind,
    b: ModelKind,
    car: CarParams,
    f: impl Fn(&Metrics) -> f64,
) -> (f64, f64) {
    let config = MetricConfig {
        dt_s: DT_S,
        warmup_steps: 2000,
        step: None,
    };
    let (mut sum_a, mut sum_b, mut n) = (0.0, 0.0, 0);
    for seed in 0..16 {
        let road = class_c(100 + seed, 50_000);
        let run = |model| {
            let job = Job {
                model,
                cars: &[car],
                road: &road,
                control: ControlMode::PerStep,
                metrics: &config,
            };
            run_metrics(&job).pop().and_then(|l| l.metrics)
        };
        if let (Some(ma), Some(mb)) = (run(a), run(b)) {
            sum_a += f(&ma);
            sum_b += f(&mb);
            n += 1;
        }
    }
    assert!(n >= 8, "{a} and {b}: only {n} of 16 replicates ok");
    (sum_a / n as f64, sum_b / n as f64)
}

/// The clip of both tests: `c_min` 300 N s/m damps the wheel hop when a valve is off,
/// `c_max` 2500 N s/m (about 0.9 of the body's critical damping) keeps an on/off valve from
/// jarring the body. With the default `c_max` 10,000 pure groundhook and ADD lose to
/// skyhook and passive respectively (measured: sweeps/control_laws.yaml).
fn clipped() -> CarParams {
    CarParams::default()
        .with(Param::CMin, 300.0)
        .with(Param::CMax, 2500.0)
}

#[test]
fn on_class_c_groundhook_holds_the_road_better_than_skyhook() {
    // A weak groundhook (zeta_gnd 0.4) leaves the body mode undamped and loses (dlc 0.110
    // vs 0.085, sweep of 8 replicates): its gain is part of the claim. The claim is the
    // seed springs': on `air2` with its default 10 mm orifice (a bag about four times
    // stiffer than the lumped spring at wheel-hop frequency) groundhook loses, measured
    // dlc 0.0842 vs 0.0753.
    for spring in [SpringKind::Linear, SpringKind::Air] {
        let car = clipped().with(Param::ZetaGnd, 1.5);
        let (gnd, sky) = paired_class_c_means(
            ModelKind::new(spring, DamperKind::Groundhook),
            ModelKind::new(spring, DamperKind::Skyhook),
            car,
            |m| m.road_holding.dlc,
        );
        eprintln!("{spring:?}: dlc groundhook {gnd:.4} vs skyhook {sky:.4}");
        assert!(
            gnd < sky,
            "{spring:?}: dlc groundhook {gnd} vs skyhook {sky}"
        );
    }
}

#[test]
fn on_class_c_add_rides_more_comfortably_than_passive() {
    for spring in SpringKind::ALL {
        let (add, passive) = paired_class_c_means(
            ModelKind::new(spring, DamperKind::Add),
            ModelKind::new(spring, DamperKind::Passive),
            clipped(),
            |m| m.rms_acc_m_s2,
        );
        eprintln!("{spring:?}: rms_acc add {add:.4} vs passive {passive:.4}");
        assert!(
            add < passive,
            "{spring:?}: rms_acc add {add} vs passive {passive}"
        );
    }
}

#[test]
fn a_lag_of_a_nanosecond_is_no_lag_and_a_real_one_matters() {
    every_case(|spring, control, name, road| {
        let cars = control_cars();
        let lagged = |tau: f64| -> Vec<CarParams> {
            cars.iter()
                .map(|c| c.with(Param::DamperTimeConstant, tau))
                .collect()
        };
        for damper in DamperKind::SEMI_ACTIVE {
            let model = ModelKind::new(spring, damper);
            let none = metrics(model, &cars, road, control);
            // exp(-dt / 2e-9) underflows to 0: the coefficient is the command, bit for bit.
            let nano = metrics(model, &lagged(1e-9), road, control);
            assert_eq!(nano, none, "{model} {control:?} {name}");
            // A 20 ms valve (a real one's order) changes the ride.
            let slow = metrics(model, &lagged(0.02), road, control);
            assert_ne!(slow, none, "{model} {control:?} {name}");
        }
        // The continuous skyhook converges to no lag as the lag shrinks.
        let model = ModelKind::new(spring, DamperKind::Skyhook);
        let none = metrics(model, &cars, road, control);
        let short = metrics(model, &lagged(1e-5), road, control);
        for (a, b) in short.iter().zip(&none) {
            let rel = (a.rms_acc_m_s2 / b.rms_acc_m_s2 - 1.0).abs();
            assert!(
                rel < 1e-3,
                "{model} {control:?} {name}: tau 10 us moves rms_acc {rel:e}"
            );
        }
    });
}

#[test]
fn a_lagged_valve_with_a_constant_command_is_the_passive_damper() {
    // c_min = c_max = c: the valve starts at c_min and is always commanded c, so its lag
    // never moves it.
    assert_semi_active_equals_passive(0.03);
}

/// `skyhook` with `c_max -> large` is the ideal semi-active skyhook, the force
/// `F_d = c_sky v_s` wherever `v_s v_rel > 0` (0 elsewhere, `c_min` 0). Evaluated in every
/// RK4 stage the commanded coefficient times `v_rel` is that force exactly, however large
/// the coefficient gets near `v_rel = 0`: the run equals a plain RK4 of the ideal force law
/// (written here, sharing only the road samples). The default `c_max` (10,000) clips and
/// differs.
#[test]
fn skyhook_with_an_unbounded_c_max_is_the_ideal_skyhook_force() {
    let road = sine(6000);
    let car = CarParams::default();
    let (ms, mu, ks, ku) = (
        car[Param::SprungMass],
        car[Param::UnsprungMass],
        car[Param::SpringStiffness],
        car[Param::TireStiffness],
    );
    let c_sky = quarter_sweep_model::c_sky_n_s_per_m(&car);
    let w = quarter_sweep_model::static_load_n(&car);
    let deriv = |y: [f64; 4], z: f64| {
        let [xs, vs, xu, vu] = y;
        let f_sp = ks * (xs - xu);
        let f_d = if vs * (vs - vu) > 0.0 {
            c_sky * vs
        } else {
            0.0
        };
        let f_t = (ku * (xu - z)).min(w);
        [vs, (-f_sp - f_d) / ms, vu, (f_sp + f_d - f_t) / mu]
    };
    let z = road.half_step_m();
    let dt = road.dt_s();
    let mut y = [0.0; 4];
    let mut reference = vec![y];
    for k in 0..road.n_steps() {
        let add = |y: [f64; 4], h: f64, d: [f64; 4]| std::array::from_fn(|i| y[i] + h * d[i]);
        let d1 = deriv(y, z[2 * k]);
        let d2 = deriv(add(y, dt / 2.0, d1), z[2 * k + 1]);
        let d3 = deriv(add(y, dt / 2.0, d2), z[2 * k + 1]);
        let d4 = deriv(add(y, dt, d3), z[2 * k + 2]);
        y = std::array::from_fn(|i| y[i] + dt / 6.0 * (d1[i] + 2.0 * d2[i] + 2.0 * d3[i] + d4[i]));
        reference.push(y);
    }
    let worst = |c_max: f64| {
        let mut rec = quarter_sweep_model::Recorder::with_steps(road.n_steps());
        let out = quarter_sweep_engine::simulate_car(
            &car.with(Param::CMax, c_max),
            ModelKind::LINEAR_SKYHOOK,
            &road,
            ControlMode::PerStage,
            &mut rec,
        );
        assert!(out.status.is_ok(), "c_max {c_max}: {out:?}");
        let scale = reference.iter().map(|r| r[0].abs()).fold(0.0, f64::max);
        rec.samples
            .iter()
            .zip(&reference)
            .map(|(s, r)| (s.x_s_m - r[0]).abs().max((s.x_u_m - r[2]).abs()))
            .fold(0.0, f64::max)
            / scale
    };
    let unbounded = worst(1e15);
    assert!(unbounded < 1e-9, "c_max 1e15: {unbounded:e}");
    let clipped = worst(10_000.0);
    assert!(clipped > 1e-6, "c_max 1e4 clips: {clipped:e}");
}

/// A car whose LQR design has no solution (no acceleration weight and no input weight:
/// the input is free, `R = 0`; the spec's ranges refuse it) is reported as
/// `diverged`, on the lanes and on the scalar path, never run with the valve off as if
/// nothing were wrong.
#[test]
fn an_lqr_car_without_a_gain_is_diverged_not_passive() {
    let road = sine(2000);
    let bad = CarParams::default().with(Param::LqrQAcc, 0.0);
    let good = CarParams::default();
    for spring in SpringKind::ALL {
        let model = ModelKind::new(spring, DamperKind::Lqr);
        let config = MetricConfig {
            dt_s: DT_S,
            warmup_steps: 0,
            step: None,
        };
        let lanes = run_metrics(&Job {
            model,
            cars: &[good, bad, good],
            road: &road,
            control: ControlMode::PerStep,
            metrics: &config,
        });
        let status: Vec<_> = lanes.iter().map(|l| l.outcome.status).collect();
        use quarter_sweep_model::LaneStatus;
        assert_eq!(
            status,
            [LaneStatus::Ok, LaneStatus::Diverged, LaneStatus::Ok],
            "{model}"
        );
        let mut rec = quarter_sweep_model::Recorder::with_steps(road.n_steps());
        let scalar = quarter_sweep_reference::simulate_car_scalar(
            &bad,
            model,
            &road,
            ControlMode::PerStep,
            &mut rec,
        );
        assert_eq!(scalar.status, LaneStatus::Diverged, "{model} scalar");
    }
}
