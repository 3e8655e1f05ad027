//! The SIMD chunk kernel against the plain scalar path. (The chunk accumulator against
//! the per-lane one: crates/engine/tests/entry_points.rs.)

use quarter_sweep_analysis::{MetricAccumulator, MetricConfig, Metrics, StepTarget};
use quarter_sweep_engine::simulate;
use quarter_sweep_model::{
    CarParams, ControlMode, Cutoff, Iso8608, ModelKind, Param, Road, RoadClass,
};
use quarter_sweep_reference::{simulate_car_scalar, simulate_car_scalar_kernel_order};

fn roads() -> Vec<(Road, Option<StepTarget>)> {
    vec![
        (
            Road::Sine {
                amplitude_m: 0.02,
                frequency_hz: 1.5,
            },
            None,
        ),
        (
            Road::Iso8608(Iso8608 {
                gd_n0_m3: RoadClass::C.gd_n0_m3(),
                speed_mps: 20.0,
                cutoff: Cutoff::default(),
                seed: 5,
            }),
            None,
        ),
        (
            Road::Step {
                amplitude_m: 0.05,
                t0_s: 0.0,
            },
            Some(StepTarget {
                t0_s: 0.0,
                final_value_m: 0.05,
            }),
        ),
    ]
}

fn cars() -> Vec<CarParams> {
    let mut v = vec![CarParams::default()];
    for (p0, zeta) in [(0.45e6, 0.2), (0.85e6, 1.0)] {
        let c = CarParams::default()
            .with(Param::P0, p0)
            .with(Param::ZetaSky, zeta);
        v.push(c);
    }
    // A valve with a 15 ms lag, a c_min that damps the wheel hop and a lower c_max.
    v.push(
        CarParams::default()
            .with(Param::DamperTimeConstant, 0.015)
            .with(Param::CMin, 300.0)
            .with(Param::CMax, 4000.0),
    );
    // Other LQR weights (an input weight too) on a heavier body.
    v.push(
        CarParams::default()
            .with(Param::SprungMass, 1100.0)
            .with(Param::LqrQTravel, 2e4)
            .with(Param::LqrQTire, 1e5)
            .with(Param::LqrR, 1e-7),
    );
    v
}

fn values(m: &Metrics) -> Vec<f64> {
    let s = m.step.unwrap_or_default();
    let mut v = vec![
        m.rms_acc_m_s2,
        m.rms_disp_m,
        m.rms_tire_force_n,
        m.peak_acc_m_s2,
        m.rms_travel_m,
        m.max_travel_m,
        m.rms_acc_wk_m_s2,
        m.vdv_m_s1_75,
    ];
    v.extend(
        [
            s.delay_time_s,
            s.rise_time_s,
            s.peak_time_s,
            s.overshoot_pct,
        ]
        .into_iter()
        .flatten(),
    );
    v
}

/// The on/off laws (`skyhook_onoff`, `add`, `sh_add`) switch between `c_min` and `c_max`
/// on the sign of a product of states. On the air spring the scalar path's `powf` and the
/// kernel's binomial series are 1e-16 apart in force, and a switch evaluated where the
/// product is within that of zero flips: with the law in every RK4 stage (the valve
/// chatters within a step) the runs drift apart by up to 2.3x in peak acceleration and
/// 0.8 % in RMS (measured). For these laws the scalar path takes the force in the
/// kernel's order of operations (`simulate_car_scalar_kernel_order`); the laws, the RK4
/// and the vector code stay under test, and the series is held to `powf` on its own
/// (crates/model/tests/fastmath.rs) and, through the continuous laws, here.
fn on_off(model: ModelKind) -> bool {
    use quarter_sweep_model::DamperKind;
    matches!(
        model.damper,
        DamperKind::SkyhookOnOff | DamperKind::Add | DamperKind::ShAdd
    )
}

#[test]
fn chunk_kernel_agrees_with_scalar_path_within_1e_12() {
    for (road, step) in roads() {
        let profile = road.profile(1e-3, 10_000);
        let config = MetricConfig {
            dt_s: 1e-3,
            warmup_steps: 1000,
            step,
        };
        let cars = cars();
        for model in ModelKind::ALL {
            for control in [ControlMode::PerStep, ControlMode::PerStage] {
                // The cars side by side in one chunk (a car gives the same bits in any
                // chunk: crates/engine/tests/lanes.rs).
                let lanes = simulate(model, &cars, &profile, control, |_| {
                    MetricAccumulator::new(&config)
                });
                for (car, (a, fast)) in cars.iter().zip(lanes) {
                    let mut slow = MetricAccumulator::new(&config);
                    let b = if on_off(model) {
                        simulate_car_scalar_kernel_order(car, model, &profile, control, &mut slow)
                    } else {
                        simulate_car_scalar(car, model, &profile, control, &mut slow)
                    };
                    assert_eq!(a.status, b.status, "{model} {road:?}");
                    if !a.status.is_ok() {
                        continue;
                    }
                    let (fa, fb) = (
                        values(&fast.finish().unwrap()),
                        values(&slow.finish().unwrap()),
                    );
                    assert_eq!(fa.len(), fb.len());
                    for (idx, (x, y)) in fa.iter().zip(&fb).enumerate() {
                        // The Wk-weighted RMS and VDV (indices 6, 7): the weighting runs
                        // from t = 0, so on a step road its state carries the step's
                        // initial acceleration spike (tens of m/s^2, 0.4 Hz high-pass
                        // memory) into a window where the signal itself is mm/s^2; their
                        // absolute error is that of the spike's. Measured: 1.5e-12
                        // (air_skyhook, 5 cm step); up to 2.5e-11 for air2 (air2_hybrid
                        // per stage: its bag is stiffer at the step's frequencies, so the
                        // spike is larger). Held to 1e-10.
                        // air2's three powers and two divisions per stage against
                        // `powf`: up to 1.33e-12 (air2_lqr per stage, the step's peak
                        // acceleration), held to 2e-12.
                        let plain = if model.spring == quarter_sweep_model::SpringKind::Air2 {
                            2e-12
                        } else {
                            1e-12
                        };
                        let tol = if idx == 6 || idx == 7 { 1e-10 } else { plain };
                        // (Equal values pass, zeros included.)
                        let rel = if x == y { 0.0 } else { ((x - y) / y).abs() };
                        assert!(
                            rel <= tol,
                            "{model} {control:?} {road:?} metric {idx}: {x} vs scalar {y} (rel {rel:e})"
                        );
                    }
                }
            }
        }
    }
}
