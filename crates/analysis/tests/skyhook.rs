//! The seed's central claim: on/off skyhook lowers RMS body acceleration on a random road.

use quarter_sweep_analysis::{MetricAccumulator, MetricConfig};
use quarter_sweep_engine::simulate_car;
use quarter_sweep_model::{
    CarParams, ControlMode, Cutoff, Iso8608, ModelKind, Param, Road, RoadClass,
};

fn rms_acc(car: &CarParams, model: ModelKind, control: ControlMode) -> f64 {
    let config = MetricConfig {
        dt_s: 1e-3,
        warmup_steps: 2_000,
        step: None,
    };
    let mut sum2 = 0.0;
    for seed in 0..4 {
        let road = Road::Iso8608(Iso8608 {
            gd_n0_m3: RoadClass::C.gd_n0_m3(),
            speed_mps: 20.0,
            cutoff: Cutoff::default(),
            seed,
        })
        .profile(1e-3, 60_000);
        let mut m = MetricAccumulator::new(&config);
        let out = simulate_car(car, model, &road, control, &mut m);
        assert!(out.status.is_ok());
        sum2 += m.finish().unwrap().rms_acc_m_s2.powi(2);
    }
    (sum2 / 4.0).sqrt()
}

#[test]
fn skyhook_lowers_rms_acceleration_below_passive() {
    let passive = rms_acc(
        &CarParams::default(),
        ModelKind::LINEAR_PASSIVE,
        ControlMode::PerStep,
    );
    for control in [ControlMode::PerStep, ControlMode::PerStage] {
        for zeta_sky in [0.3, 0.5, 0.7, 1.0] {
            let car = CarParams::default().with(Param::ZetaSky, zeta_sky);
            let sky = rms_acc(&car, ModelKind::LINEAR_SKYHOOK, control);
            assert!(
                sky < passive,
                "{control:?} zeta {zeta_sky}: skyhook {sky} >= passive {passive}"
            );
        }
    }
}

#[test]
fn per_step_and_per_stage_differ_but_agree_closely() {
    let car = CarParams::default();
    let a = rms_acc(&car, ModelKind::LINEAR_SKYHOOK, ControlMode::PerStep);
    let b = rms_acc(&car, ModelKind::LINEAR_SKYHOOK, ControlMode::PerStage);
    assert_ne!(
        a, b,
        "the two control timings must not be the same computation"
    );
    assert!((a / b - 1.0).abs() < 0.05, "per_step {a} vs per_stage {b}");
}

#[test]
fn valve_is_on_exactly_when_skyhook_condition_holds() {
    use quarter_sweep_model::Recorder;
    let road = Road::Sine {
        amplitude_m: 0.02,
        frequency_hz: 1.5,
    }
    .profile(1e-3, 5_000);
    let mut rec = Recorder::with_steps(5_000);
    simulate_car(
        &CarParams::default(),
        ModelKind::LINEAR_SKYHOOK,
        &road,
        ControlMode::PerStep,
        &mut rec,
    );
    let on = rec.samples.iter().filter(|s| s.valve_on).count();
    // The valve really switches (both states occur often).
    assert!(on > 250 && on < 4750, "valve on {on} of 5001");
    for s in &rec.samples {
        assert_eq!(s.valve_on, s.v_s_m_s * (s.v_s_m_s - s.v_u_m_s) > 0.0);
    }
}
