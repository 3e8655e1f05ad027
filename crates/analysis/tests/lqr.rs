//! The clipped LQR damper against its active law in the faer linear analysis: the active
//! law (a force actuator, unclipped) is optimal in the design cost for a white-noise road
//! velocity (crates/model/tests/lqr.rs checks that optimality), so a damper, which can only
//! dissipate, does worse in that cost. An ISO 8608 road's velocity is white above its
//! low-frequency cutoff: the bound holds with a wide margin there (measured: active 0.52,
//! clipped 0.67, passive 1.34 on the linear seed car).

use quarter_sweep_analysis::{active_lqr_random_road, MetricAccumulator, MetricConfig};
use quarter_sweep_engine::simulate_car;
use quarter_sweep_model::laws::{Air, Air2, Linear, LqrDesign};
use quarter_sweep_model::{
    CarParams, ControlMode, Cutoff, Iso8608, ModelKind, Param, Road, RoadClass, SpringKind,
    SpringLaw,
};

fn class_c(seed: u64) -> Iso8608 {
    Iso8608 {
        gd_n0_m3: RoadClass::C.gd_n0_m3(),
        speed_mps: 20.0,
        cutoff: Cutoff::default(),
        seed,
    }
}

fn design(spring: SpringKind, car: &CarParams) -> LqrDesign {
    match spring {
        SpringKind::Linear => LqrDesign::of::<Linear>(car),
        SpringKind::Air => LqrDesign::of::<Air>(car),
        SpringKind::Air2 => LqrDesign::of::<Air2>(car),
    }
}

/// The design cost of a simulated run, from its RMS metrics (r = 0: no force term), mean
/// over `seeds` class C roads of 60 s, over the runs that stay `ok` (at least all but one;
/// the soft passive air car leaves its stroke on one of them).
fn simulated_cost(model: ModelKind, car: &CarParams, seeds: u64) -> f64 {
    let d = design(model.spring, car);
    assert_eq!(d.r_1_kg2, 0.0);
    let dt = 1e-3;
    let n = 60_000;
    let config = MetricConfig {
        dt_s: dt,
        warmup_steps: 2000,
        step: None,
    };
    let mut total = 0.0;
    let mut ok = 0;
    for seed in 0..seeds {
        let profile = Road::Iso8608(class_c(seed)).profile(dt, n);
        let mut acc = MetricAccumulator::new(&config);
        let out = simulate_car(car, model, &profile, ControlMode::PerStep, &mut acc);
        if !out.status.is_ok() {
            continue;
        }
        ok += 1;
        let m = acc.finish().unwrap();
        let defl = m.rms_tire_force_n / d.tire_stiffness_n_per_m;
        total += d.q_acc * m.rms_acc_m_s2.powi(2)
            + d.q_travel_1_s4 * m.rms_travel_m.powi(2)
            + d.q_tire_1_s4 * defl * defl;
    }
    assert!(ok + 1 >= seeds, "{model}: {ok} of {seeds} runs ok");
    total / ok as f64
}

/// The clip of the study (sweeps/control_laws.yaml).
fn clipped() -> CarParams {
    CarParams::default()
        .with(Param::CMin, 300.0)
        .with(Param::CMax, 2500.0)
}

#[test]
fn the_active_lqr_law_bounds_the_clipped_damper_from_below_in_its_cost() {
    for spring in SpringKind::ALL {
        let car = clipped();
        let active = active_lqr_random_road(&design(spring, &car), &class_c(0)).unwrap();
        let clipped_cost = simulated_cost(
            ModelKind::new(spring, quarter_sweep_model::DamperKind::Lqr),
            &car,
            4,
        );
        let passive_cost = simulated_cost(
            ModelKind::new(spring, quarter_sweep_model::DamperKind::Passive),
            &car,
            4,
        );
        eprintln!(
            "{spring:?}: active {:.4} clipped {clipped_cost:.4} passive {passive_cost:.4}",
            active.cost
        );
        assert!(
            active.cost < clipped_cost,
            "{spring:?}: active {} vs clipped {clipped_cost}",
            active.cost
        );
        assert!(
            clipped_cost < passive_cost,
            "{spring:?}: clipped {clipped_cost} vs passive {passive_cost}"
        );
    }
}

/// The air spring's design uses its stiffness at rest `k_air(0)`.
#[test]
fn the_air_design_is_the_linearised_air_spring() {
    let car = CarParams::default();
    let d = LqrDesign::of::<Air>(&car);
    assert_eq!(
        d.spring_stiffness_n_per_m,
        Air::rest_stiffness_n_per_m(&car)
    );
    assert_ne!(d.spring_stiffness_n_per_m, car[Param::SpringStiffness]);
}
