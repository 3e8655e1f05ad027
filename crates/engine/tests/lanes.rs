//! Lane independence and lane health.

use quarter_sweep_engine::{simulate, simulate_on};
use quarter_sweep_model::{
    CarParams, ControlMode, Cutoff, Iso8608, LaneStatus, ModelKind, Observer, Param, Road,
    RoadClass, Sample,
};

/// Folds every bit of every sample into a fingerprint, so two lanes compare bit for bit
/// without storing their time series.
#[derive(Default, Clone, Copy, PartialEq, Eq, Debug)]
struct Fingerprint {
    hash: u64,
    count: usize,
}

impl Observer for Fingerprint {
    fn observe(&mut self, s: &Sample) {
        for v in [
            s.x_s_m,
            s.v_s_m_s,
            s.x_u_m,
            s.v_u_m_s,
            s.a_s_m_s2,
            s.z_m,
            s.tire_force_n,
        ] {
            self.hash = (self.hash ^ v.to_bits()).wrapping_mul(0x100_0000_01b3);
        }
        self.hash = (self.hash ^ u64::from(s.valve_on)).wrapping_mul(0x100_0000_01b3);
        self.count += 1;
    }
}

/// Deterministic, varied parameters for car `i` (a cheap LCG, no shared RNG).
fn varied_car(i: usize) -> CarParams {
    let u = |salt: u64| {
        let x = (i as u64 + 1)
            .wrapping_mul(6364136223846793005)
            .wrapping_add(salt.wrapping_mul(1442695040888963407));
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut car = CarParams::default();
    car[Param::SprungMass] = 600.0 + 400.0 * u(1);
    car[Param::Damping] = 800.0 + 1500.0 * u(2);
    car[Param::SpringStiffness] = 18_000.0 + 10_000.0 * u(3);
    car[Param::P0] = 0.6e6 + 0.25e6 * u(4);
    car[Param::ZetaSky] = 0.1 + 0.9 * u(5);
    // The air springs' exponent (air2's series are per lane by it) and air2's orifice.
    car[Param::PolytropicN] = 1.0 + 0.67 * u(6);
    car[Param::OrificeDiameter] = 0.005 + 0.02 * u(7);
    car
}

fn random_road(n_steps: usize) -> quarter_sweep_model::RoadProfile {
    Road::Iso8608(Iso8608 {
        gd_n0_m3: RoadClass::C.gd_n0_m3(),
        speed_mps: 20.0,
        cutoff: Cutoff::default(),
        seed: 3,
    })
    .profile(1e-3, n_steps)
}

#[test]
fn a_car_is_bit_identical_alone_or_anywhere_in_a_batch_of_1000() {
    let road = random_road(1000);
    let probe = CarParams::default();
    // The probe at three places of one batch (lanes 0, 5 and 7 of chunks 0, 54 and 124),
    // every other car different.
    let positions = [0, 437, 999];
    let mut cars: Vec<_> = (0..1000).map(varied_car).collect();
    for position in positions {
        cars[position] = probe;
    }
    for model in ModelKind::ALL {
        for control in [ControlMode::PerStep, ControlMode::PerStage] {
            let alone = simulate(model, &[probe], &road, control, |_| Fingerprint::default());
            let lanes = simulate(model, &cars, &road, control, |_| Fingerprint::default());
            for position in positions {
                assert_eq!(
                    lanes[position], alone[0],
                    "{model} {control:?} at {position}"
                );
                assert_eq!(lanes[position].1.count, 1001);
                // The neighbours in its chunk really are different cars.
                assert_ne!(lanes[position ^ 1].1, alone[0].1);
            }
        }
    }
}

#[test]
fn oversized_step_flags_only_its_own_lane() {
    // A 0.2 m step pushes dh beyond the valid stroke (about +0.09 m) of the seed car.
    // The neighbours have a soft tire (2 kN/m), so the wheel rises slowly, the body
    // follows and the deformation stays within the stroke.
    let road = Road::Step {
        amplitude_m: 0.2,
        t0_s: 0.0,
    }
    .profile(1e-3, 5000);
    let mut neighbour = CarParams::default();
    neighbour[Param::TireStiffness] = 2000.0;
    neighbour[Param::Damping] = 3000.0;
    let cars = [neighbour, CarParams::default(), neighbour];
    let lanes = simulate(
        ModelKind::AIR_PASSIVE,
        &cars,
        &road,
        ControlMode::PerStep,
        |_| Fingerprint::default(),
    );
    assert_eq!(lanes[1].0.status, LaneStatus::StrokeExceeded);
    assert!(lanes[1].0.last_step < 5000);
    let alone = simulate(
        ModelKind::AIR_PASSIVE,
        &[neighbour],
        &road,
        ControlMode::PerStep,
        |_| Fingerprint::default(),
    );
    for i in [0, 2] {
        assert_eq!(lanes[i].0.status, LaneStatus::Ok);
        assert_eq!(lanes[i], alone[0], "neighbour {i} changed");
    }
}

#[test]
fn non_finite_state_is_diverged() {
    // dt = 0.1 s: omega dt = 4.7 for the 7.5 Hz wheel hop mode, beyond RK4's
    // stability limit of about 2.8 on the imaginary axis. The bilateral tire: a
    // unilateral one caps the growing wheel hop at lift-off and stays finite.
    let road = Road::Step {
        amplitude_m: 0.05,
        t0_s: 0.0,
    }
    .profile(0.1, 5_000);
    let lanes = simulate(
        ModelKind::LINEAR_PASSIVE,
        &[CarParams::default().with(Param::Contact, 1.0)],
        &road,
        ControlMode::PerStep,
        |_| Fingerprint::default(),
    );
    assert_eq!(lanes[0].0.status, LaneStatus::Diverged);
}

/// Every SIMD back end this CPU runs gives the same bits as the portable one, for every
/// model and both control modes, on a random road (whose air-spring volume ratio also
/// visits the `powf` fallback for the softest cars) and a large step that kills lanes.
#[test]
fn every_backend_gives_the_portable_bits() {
    use quarter_sweep_model::{Backend, LANES};
    let roads = [
        random_road(4000),
        Road::Step {
            amplitude_m: 0.2,
            t0_s: 0.0,
        }
        .profile(1e-3, 2000),
    ];
    let mut compared = 0;
    for road in &roads {
        for model in ModelKind::ALL {
            for control in [ControlMode::PerStep, ControlMode::PerStage] {
                let cars: [CarParams; LANES] = std::array::from_fn(varied_car);
                let run = |backend| {
                    simulate_on(backend, model, &cars, road, control, |_| {
                        Fingerprint::default()
                    })
                };
                let portable = run(Backend::Portable).expect("portable always runs");
                for backend in [Backend::Avx512, Backend::Avx2Fma] {
                    if let Some(got) = run(backend) {
                        assert_eq!(got, portable, "{backend:?} {model:?} {control:?}");
                        compared += 1;
                    }
                }
            }
        }
    }
    eprintln!("compared {compared} back-end runs with the portable one");
    // Every x86-64 CPU this project is tested on has at least AVX2 + FMA.
    if cfg!(target_arch = "x86_64") && Backend::Avx2Fma.available() {
        assert!(compared >= 2 * 4 * 2);
    }
}
