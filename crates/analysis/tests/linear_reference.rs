//! The kernel against closed-form linear references computed with faer, which share no
//! code with the RK4 kernel: exact step and sine responses by eigendecomposition, the
//! frequency response, and the Lyapunov stationary RMS.

use faer::linalg::solvers::Solve;
use faer::Mat;
use quarter_sweep_analysis::{LinearQuarterCar, MetricAccumulator, MetricConfig, StepTarget};
use quarter_sweep_engine::simulate_car;
use quarter_sweep_model::{
    CarParams, ControlMode, Cutoff, Iso8608, ModelKind, Param, Recorder, Road, RoadClass,
};

fn record(car: &CarParams, model: ModelKind, road: &Road, dt_s: f64, n_steps: usize) -> Recorder {
    let profile = road.profile(dt_s, n_steps);
    let mut rec = Recorder::with_steps(n_steps);
    let out = simulate_car(car, model, &profile, ControlMode::PerStep, &mut rec);
    assert!(out.status.is_ok(), "{model}: {:?}", out.status);
    rec
}

fn max_position_error(rec: &Recorder, exact: &[[f64; 4]]) -> f64 {
    rec.samples
        .iter()
        .zip(exact)
        .map(|(s, e)| (s.x_s_m - e[0]).abs().max((s.x_u_m - e[2]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn rk4_step_response_matches_exact_solution() {
    let car = CarParams::default();
    let lin = LinearQuarterCar::linear(&car);
    let dt = 1e-3;
    let n = 10_000;
    let rec = record(
        &car,
        ModelKind::LINEAR_PASSIVE,
        &Road::Step {
            amplitude_m: 0.05,
            t0_s: 0.0,
        },
        dt,
        n,
    );
    let times: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
    let exact = lin.step_response(0.05, &times).unwrap();
    let err = max_position_error(&rec, &exact);
    assert!(err < 1e-6, "max |x - x_exact| = {err:e} m");
    // The reference is not trivially zero: the body moves by centimetres.
    assert!(exact.iter().map(|e| e[0]).fold(0.0, f64::max) > 0.06);
}

#[test]
fn rk4_error_falls_sixteenfold_when_dt_halves() {
    let car = CarParams::default();
    let lin = LinearQuarterCar::linear(&car);
    let road = Road::Sine {
        amplitude_m: 0.02,
        frequency_hz: 1.5,
    };
    let horizon_s = 4.0;
    let err = |dt: f64| {
        let n = (horizon_s / dt).round() as usize;
        let rec = record(&car, ModelKind::LINEAR_PASSIVE, &road, dt, n);
        let times: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
        let exact = lin.sine_response(0.02, 1.5, &times).unwrap();
        max_position_error(&rec, &exact)
    };
    let (e1, e2) = (err(8e-3), err(4e-3));
    let ratio = e1 / e2;
    assert!(
        (13.0..=19.0).contains(&ratio),
        "error {e1:e} -> {e2:e}: ratio {ratio}"
    );
}

/// Least-squares fit of `a sin(wt) + b cos(wt) + c`; returns the amplitude.
fn sine_amplitude(times: &[f64], values: &[f64], f_hz: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let basis = |t: f64| [(w * t).sin(), (w * t).cos(), 1.0];
    let mut ata = Mat::<f64>::zeros(3, 3);
    let mut atb = Mat::<f64>::zeros(3, 1);
    for (&t, &v) in times.iter().zip(values) {
        let phi = basis(t);
        for i in 0..3 {
            atb[(i, 0)] += phi[i] * v;
            for j in 0..3 {
                ata[(i, j)] += phi[i] * phi[j];
            }
        }
    }
    let x = ata.partial_piv_lu().solve(&atb);
    x[(0, 0)].hypot(x[(1, 0)])
}

fn steady_sine_amplitudes(
    car: &CarParams,
    model: ModelKind,
    amplitude_m: f64,
    f_hz: f64,
) -> (f64, f64) {
    // 40 s: the body mode (decay rate about 0.7 1/s) has died out by t = 30 s.
    let dt = 1e-3;
    let rec = record(
        car,
        model,
        &Road::Sine {
            amplitude_m,
            frequency_hz: f_hz,
        },
        dt,
        40_000,
    );
    let tail = &rec.samples[30_000..];
    let t: Vec<f64> = tail.iter().map(|s| s.t_s).collect();
    let xs: Vec<f64> = tail.iter().map(|s| s.x_s_m).collect();
    let acc: Vec<f64> = tail.iter().map(|s| s.a_s_m_s2).collect();
    (
        sine_amplitude(&t, &xs, f_hz),
        sine_amplitude(&t, &acc, f_hz),
    )
}

#[test]
fn sine_steady_state_matches_frequency_response() {
    let car = CarParams::default();
    let lin = LinearQuarterCar::linear(&car);
    let amp = 0.02;
    for f in [0.5, 1.0, 1.5, 3.0, 8.0, 15.0] {
        let (xs, acc) = steady_sine_amplitudes(&car, ModelKind::LINEAR_PASSIVE, amp, f);
        let h = lin.frequency_response(f);
        let (xs_ref, acc_ref) = (amp * h.x_s.norm(), amp * h.a_s.norm());
        assert!(
            (xs / xs_ref - 1.0).abs() < 0.005,
            "{f} Hz: x_s {xs:e} vs {xs_ref:e}"
        );
        assert!(
            (acc / acc_ref - 1.0).abs() < 0.005,
            "{f} Hz: a_s {acc:e} vs {acc_ref:e}"
        );
    }
}

#[test]
fn small_amplitude_air_spring_behaves_like_its_linearisation() {
    // At 1 mm the air spring stays in its linear range: the response matches the
    // frequency response with k_s = k_air(0) to 1 %.
    let car = CarParams::default();
    let lin = LinearQuarterCar::air_linearised(&car);
    for f in [1.0, 3.0, 8.0] {
        let (xs, acc) = steady_sine_amplitudes(&car, ModelKind::AIR_PASSIVE, 1e-3, f);
        let h = lin.frequency_response(f);
        assert!(
            (xs / (1e-3 * h.x_s.norm()) - 1.0).abs() < 0.01,
            "{f} Hz x_s"
        );
        assert!(
            (acc / (1e-3 * h.a_s.norm()) - 1.0).abs() < 0.01,
            "{f} Hz a_s"
        );
    }
}

#[test]
fn random_road_rms_matches_lyapunov() {
    let car = CarParams::default();
    let lin = LinearQuarterCar::linear(&car);
    let base = Iso8608 {
        gd_n0_m3: RoadClass::C.gd_n0_m3(),
        speed_mps: 20.0,
        cutoff: Cutoff::default(),
        seed: 0,
    };
    let reference = lin.random_road_rms(&base).unwrap();
    let dt = 1e-3;
    let n = 300_000; // 300 s per replicate
    let config = MetricConfig {
        dt_s: 1e-3,
        warmup_steps: 5_000,
        step: None,
    };
    let replicates = 12;
    let (mut acc2, mut disp2, mut tire2) = (0.0, 0.0, 0.0);
    for seed in 0..replicates {
        let road = Road::Iso8608(Iso8608 {
            seed: 100 + seed,
            ..base
        })
        .profile(dt, n);
        let mut m = MetricAccumulator::new(&config);
        simulate_car(
            &car,
            ModelKind::LINEAR_PASSIVE,
            &road,
            ControlMode::PerStep,
            &mut m,
        );
        let m = m.finish().unwrap();
        acc2 += m.rms_acc_m_s2.powi(2);
        disp2 += m.rms_disp_m.powi(2);
        tire2 += m.rms_tire_force_n.powi(2);
    }
    let r = replicates as f64;
    let (acc, disp, tire) = ((acc2 / r).sqrt(), (disp2 / r).sqrt(), (tire2 / r).sqrt());
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(
        rel(acc, reference.rms_acc_m_s2) < 0.04,
        "acc {acc} vs {}",
        reference.rms_acc_m_s2
    );
    assert!(
        rel(tire, reference.rms_tire_force_n) < 0.04,
        "tire {tire} vs {}",
        reference.rms_tire_force_n
    );
    assert!(
        rel(disp, reference.rms_disp_m) < 0.15,
        "disp {disp} vs {}",
        reference.rms_disp_m
    );
}

#[test]
fn modes_of_seed_car_are_plausible() {
    // Closed-form decoupled estimates: body sqrt(k_s k_u / (k_s + k_u) / m_s) / 2pi = 0.775 Hz,
    // wheel sqrt((k_s + k_u) / m_u) / 2pi = 7.9 Hz. The coupled modes lie close.
    let modes = LinearQuarterCar::linear(&CarParams::default())
        .modes()
        .unwrap();
    assert_eq!(modes.len(), 2);
    assert!(
        (modes[0].natural_frequency_hz - 0.775).abs() < 0.02,
        "{modes:?}"
    );
    assert!(
        (modes[1].natural_frequency_hz - 7.9).abs() < 0.3,
        "{modes:?}"
    );
    assert!(modes
        .iter()
        .all(|m| m.damping_ratio > 0.0 && m.damping_ratio < 1.0));
}

/// Ogata's characteristics read directly off a densely sampled exact response.
fn characteristics_from_samples(t: &[f64], y: &[f64]) -> [f64; 6] {
    let first = |level: f64| t[y.iter().position(|&v| v >= level).unwrap()];
    let (i_peak, &y_peak) = y
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    let last_out = y.iter().rposition(|v| (v - 1.0).abs() > 0.02).unwrap();
    [
        first(0.5),
        first(1.0),
        first(0.9) - first(0.1),
        t[i_peak],
        100.0 * (y_peak - 1.0),
        t[last_out + 1],
    ]
}

#[test]
fn step_characteristics_match_exact_solution() {
    for (car, model) in [
        (CarParams::default(), ModelKind::LINEAR_PASSIVE),
        (
            CarParams::default().with(Param::Damping, 3500.0),
            ModelKind::LINEAR_PASSIVE,
        ),
    ] {
        let lin = LinearQuarterCar::linear(&car);
        let amp = 0.05;
        let t_fine: Vec<f64> = (0..=1_000_000).map(|k| k as f64 * 1e-5).collect();
        let y: Vec<f64> = lin
            .step_response(amp, &t_fine)
            .unwrap()
            .iter()
            .map(|x| x[0] / amp)
            .collect();
        let want = characteristics_from_samples(&t_fine, &y);

        let road = Road::Step {
            amplitude_m: amp,
            t0_s: 0.0,
        }
        .profile(1e-3, 10_000);
        let config = MetricConfig {
            dt_s: 1e-3,
            warmup_steps: 0,
            step: Some(StepTarget {
                t0_s: 0.0,
                final_value_m: amp,
            }),
        };
        let mut acc = MetricAccumulator::new(&config);
        simulate_car(&car, model, &road, ControlMode::PerStep, &mut acc);
        let s = acc.finish().unwrap().step.unwrap();
        let got = [
            s.delay_time_s.unwrap(),
            s.rise_time_s.unwrap(),
            s.rise_time_10_90_s.unwrap(),
            s.peak_time_s.unwrap(),
            s.overshoot_pct.unwrap(),
            s.settling_time_s.unwrap(),
        ];
        let names = [
            "delay",
            "rise",
            "rise 10-90",
            "peak time",
            "overshoot %",
            "settling",
        ];
        for i in 0..6 {
            let tol = if i == 4 { 0.5 } else { 1e-3 };
            assert!(
                (got[i] - want[i]).abs() <= tol,
                "c_s {}: {}: {} vs exact {}",
                car[Param::Damping],
                names[i],
                got[i],
                want[i]
            );
        }
    }
}
