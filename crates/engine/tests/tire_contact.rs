//! The unilateral tire against references that share no code with the kernel: a drop
//! test against an event-located integration, bit-identity with the bilateral tire
//! while the wheel touches the road, and the lanes against the scalar path on a road
//! that throws the wheel many times.

use quarter_sweep_analysis::{MetricAccumulator, MetricConfig, StepTarget};
use quarter_sweep_engine::{run_metrics, run_recorded, Job};
use quarter_sweep_model::{
    CarParams, ControlMode, Cutoff, Iso8608, ModelKind, Param, Road, RoadClass,
};
use quarter_sweep_reference::simulate_car_scalar;

const BILATERAL: f64 = 1.0;

/// `(lift-off times, landing times)` of a recorded contact force sampled every `dt_s`:
/// the first sample with no contact, and the first one back in contact.
fn events(contact_force_n: &[f64], dt_s: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut lift, mut land) = (Vec::new(), Vec::new());
    let mut airborne = false;
    for (k, &f) in contact_force_n.iter().enumerate() {
        let now = f <= 0.0;
        if now && !airborne {
            lift.push(k as f64 * dt_s);
        }
        if !now && airborne {
            land.push(k as f64 * dt_s);
        }
        airborne = now;
    }
    (lift, land)
}

/// The drop-test reference: the linear passive quarter car integrated by classical RK4
/// at `h = 1e-6 s`, each phase with its own smooth law (in contact the two-way tire
/// spring; in the air no tire force at all), the switches located by bisection on the
/// contact force `W - k_u (x_u - z)` to 1e-13 s. The car rests until the road drops at
/// `t0_s`, so the integration starts there from rest. Returns the switch times.
fn drop_reference(car: &CarParams, step_m: f64, t0_s: f64, duration_s: f64) -> Vec<f64> {
    let (ms, mu) = (car[Param::SprungMass], car[Param::UnsprungMass]);
    let (ks, ku, cs) = (
        car[Param::SpringStiffness],
        car[Param::TireStiffness],
        car[Param::Damping],
    );
    let w = (ms + mu) * 9.80665;
    // State relative to static equilibrium: [x_s, v_s, x_u, v_u].
    let rhs = |y: [f64; 4], air: bool| {
        let susp = ks * (y[0] - y[2]) + cs * (y[1] - y[3]);
        // Dynamic tire force: in the air the whole static load is gone.
        let tire = if air { w } else { ku * (y[2] - step_m) };
        [y[1], -susp / ms, y[3], (susp - tire) / mu]
    };
    let rk4 = |y: [f64; 4], h: f64, air: bool| {
        let add = |a: [f64; 4], b: [f64; 4], s: f64| std::array::from_fn(|i| a[i] + s * b[i]);
        let k1 = rhs(y, air);
        let k2 = rhs(add(y, k1, h / 2.0), air);
        let k3 = rhs(add(y, k2, h / 2.0), air);
        let k4 = rhs(add(y, k3, h), air);
        std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    let contact = |y: [f64; 4]| w - ku * (y[2] - step_m);
    let h = 1e-6;
    let n = ((duration_s - t0_s) / h).round() as usize;
    let mut y = [0.0; 4];
    let mut air = contact(y) <= 0.0;
    let mut switches = if air { vec![t0_s] } else { Vec::new() };
    for k in 0..n {
        let t = t0_s + k as f64 * h;
        let next = rk4(y, h, air);
        if (contact(next) > 0.0) == air {
            // Bisection on the step fraction: the contact force changes sign inside.
            let (mut lo, mut hi) = (0.0, h);
            while hi - lo > 1e-13 {
                let mid = 0.5 * (lo + hi);
                if (contact(rk4(y, mid, air)) > 0.0) == air {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let y_event = rk4(y, hi, air);
            switches.push(t + hi);
            air = !air;
            y = rk4(y_event, h - hi, air);
        } else {
            y = next;
        }
    }
    switches
}

#[test]
fn a_wheel_dropped_off_a_step_flies_and_lands_when_the_reference_says() {
    // 0.12 m down at 0.5 s: more than the static tire deflection W / k_u = 8.3 cm.
    let (dt_s, duration_s, t0_s, step_m) = (1e-3, 2.0, 0.5, -0.12);
    let car = CarParams::default();
    let n = (duration_s / dt_s) as usize;
    let road = Road::Step {
        amplitude_m: step_m,
        t0_s,
    }
    .profile(dt_s, n);
    let config = MetricConfig {
        dt_s,
        warmup_steps: 0,
        step: Some(StepTarget {
            t0_s,
            final_value_m: step_m,
        }),
    };
    let cars = [car];
    let job = Job {
        model: ModelKind::LINEAR_PASSIVE,
        cars: &cars,
        road: &road,
        control: ControlMode::PerStep,
        metrics: &config,
    };
    let (lane, samples) = run_recorded(&job).remove(0);
    let m = lane.metrics.expect("an ok run");
    assert_eq!(m.road_holding.lift_offs, 1);
    let contact: Vec<f64> = samples.iter().map(|s| s.contact_force_n).collect();
    assert!(
        contact.iter().all(|f| *f >= 0.0),
        "a unilateral tire never pulls: min {}",
        contact.iter().copied().fold(f64::INFINITY, f64::min)
    );
    let (lift, land) = events(&contact, dt_s);
    let reference = drop_reference(&car, step_m, t0_s, duration_s);
    // The reference flies once: off at the step, back down about 0.1 s later.
    assert_eq!(reference.len(), 2, "reference switches {reference:?}");
    assert_eq!((lift.len(), land.len()), (1, 1), "{lift:?} {land:?}");
    assert!(
        (lift[0] - reference[0]).abs() <= dt_s,
        "{lift:?} vs {reference:?}"
    );
    // A sample sees the landing at the first step point after it.
    assert!(
        (land[0] - reference[1]).abs() <= dt_s,
        "landing {} vs reference {}",
        land[0],
        reference[1]
    );
    let flight_s = land[0] - lift[0];
    assert!(
        (flight_s - (reference[1] - reference[0])).abs() <= dt_s,
        "flight {flight_s} s"
    );
    // In the air the whole static load W = 8.3 kN pushes the 50 kg wheel down at about
    // 167 m/s^2: it falls the 3.7 cm to the new road in about 21 ms.
    assert!(
        flight_s > 0.015,
        "the wheel flies for a while: {flight_s} s"
    );
    // The airborne share of the window is the flight, to within a sample.
    let airborne_s = m.road_holding.airborne_fraction * (n + 1) as f64 * dt_s;
    assert!((airborne_s - flight_s).abs() <= 1.5 * dt_s, "{airborne_s}");
    assert_eq!(m.road_holding.min_contact_force_n, 0.0);
}

fn iso(class: RoadClass, speed_mps: f64, seed: u64) -> Road {
    Road::Iso8608(Iso8608 {
        gd_n0_m3: class.gd_n0_m3(),
        speed_mps,
        cutoff: Cutoff::default(),
        seed,
    })
}

#[test]
fn unilateral_and_bilateral_agree_bit_for_bit_while_the_wheel_touches_the_road() {
    // The seed's class C road at 20 m/s, every model, both control timings.
    let (dt_s, n) = (1e-3, 20_000);
    let road = iso(RoadClass::C, 20.0, 1).profile(dt_s, n);
    let config = MetricConfig {
        dt_s,
        warmup_steps: 2_000,
        step: None,
    };
    let cars: Vec<CarParams> = (0..9)
        .map(|i| CarParams::default().with(Param::ZetaSky, 0.1 + 0.1 * i as f64))
        .collect();
    let bilateral: Vec<CarParams> = cars
        .iter()
        .map(|c| c.with(Param::Contact, BILATERAL))
        .collect();
    let mut compared = 0;
    for model in ModelKind::ALL {
        for control in [ControlMode::PerStep, ControlMode::PerStage] {
            let job = |cars| Job {
                model,
                cars,
                road: &road,
                control,
                metrics: &config,
            };
            let uni = run_recorded(&job(&cars));
            let bi = run_recorded(&job(&bilateral));
            for ((u, us), (b, bs)) in uni.iter().zip(&bi) {
                assert_eq!(u, b, "{model} {control:?}");
                assert_eq!(us, bs, "{model} {control:?}: time series");
                // (An air skyhook with a small zeta_sky leaves its stroke on this road.)
                if let Some(m) = u.metrics {
                    assert_eq!(m.road_holding.airborne_fraction, 0.0, "{model}");
                    assert!(m.road_holding.min_contact_force_n > 0.0);
                    compared += 1;
                }
            }
        }
    }
    assert!(compared >= 60, "only {compared} ok runs compared");
}

#[test]
fn lanes_match_the_scalar_path_on_a_road_that_throws_the_wheel() {
    // Class F at 30 m/s lifts the wheel again and again.
    let (dt_s, n) = (1e-3, 10_000);
    let road = iso(RoadClass::F, 30.0, 3).profile(dt_s, n);
    let config = MetricConfig {
        dt_s,
        warmup_steps: 1_000,
        step: None,
    };
    let cars: Vec<CarParams> = (0..10)
        .map(|i| {
            CarParams::default()
                .with(Param::Damping, 600.0 + 300.0 * i as f64)
                .with(Param::ZetaSky, 0.2 + 0.1 * i as f64)
                .with(Param::P0, 0.6e6 + 2e4 * i as f64)
        })
        .collect();
    let mut lifts = 0;
    for model in ModelKind::ALL {
        let job = Job {
            model,
            cars: &cars,
            road: &road,
            control: ControlMode::PerStep,
            metrics: &config,
        };
        for (car, lane) in cars.iter().zip(run_metrics(&job)) {
            let mut acc = MetricAccumulator::new(&config);
            let outcome = simulate_car_scalar(car, model, &road, ControlMode::PerStep, &mut acc);
            assert_eq!(outcome, lane.outcome, "{model}");
            if !outcome.status.is_ok() {
                continue;
            }
            let (a, b) = (lane.metrics.unwrap(), acc.finish().unwrap());
            let (ra, rb) = (a.road_holding, b.road_holding);
            assert_eq!(ra.lift_offs, rb.lift_offs, "{model}");
            assert_eq!(ra.airborne_fraction, rb.airborne_fraction, "{model}");
            lifts += ra.lift_offs;
            for (x, y, what) in [
                (a.rms_acc_m_s2, b.rms_acc_m_s2, "rms_acc"),
                (a.rms_tire_force_n, b.rms_tire_force_n, "rms_tire_force"),
                (a.rms_travel_m, b.rms_travel_m, "rms_travel"),
                (ra.dlc, rb.dlc, "dlc"),
                (
                    ra.min_contact_force_n,
                    rb.min_contact_force_n,
                    "min_contact",
                ),
            ] {
                let rel = (x - y).abs() / y.abs().max(1e-300);
                assert!(
                    rel <= 1e-12 || x == y,
                    "{model} {what}: {x} vs {y} ({rel:e})"
                );
            }
        }
    }
    assert!(lifts >= 40, "the road must throw the wheels often: {lifts}");
}
