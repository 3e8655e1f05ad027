//! Spec defaults, axis applicability, expansion order and run_id stability.

use quarter_sweep::{road_seed, Plan, Spec};
use quarter_sweep_model::{CarParams, ModelKind, Param, Road};

fn plan(yaml: &str) -> Plan {
    Plan::new(Spec::parse("test.yaml", yaml.as_bytes()).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn omitted_keys_take_the_seed_defaults() {
    let p = plan("roads:\n  - step: {}\n");
    let spec = &p.spec;
    assert_eq!(spec.models, ModelKind::SEED.to_vec());
    assert_eq!(spec.simulation.dt_s, 1e-3);
    assert_eq!(spec.simulation.duration_s, 20.0);
    assert_eq!(spec.simulation.warmup_s, 2.0);
    assert_eq!(spec.simulation.n_steps, 20_000);
    assert_eq!(spec.simulation.warmup_steps, 2_000);
    for g in &p.groups {
        assert_eq!(p.car(g, 0), CarParams::default());
    }
    assert_eq!(
        spec.road_cases[0].road,
        Road::Step {
            amplitude_m: 0.05,
            t0_s: 0.0
        }
    );
    assert!(p.param_columns.is_empty());
}

#[test]
fn axes_multiply_only_the_models_they_apply_to() {
    let p = plan(
        "
vehicle: {damping_n_s_per_m: [1000, 1500], spring_stiffness_n_per_m: [20000, 25000, 30000]}
air_spring: {p0_pa: [0.6e6, 0.7e6, 0.8e6, 0.9e6]}
skyhook: {zeta_sky: [0.2, 0.5, 1.0, 1.5, 2.0]}
roads:
  - step: {}
",
    );
    let runs = |m: ModelKind| p.groups.iter().find(|g| g.model == m).unwrap().runs;
    // damping: passive only; k_s: linear springs and skyhook (c_sky); p0: air; zeta: skyhook.
    assert_eq!(runs(ModelKind::LINEAR_PASSIVE), 2 * 3);
    assert_eq!(runs(ModelKind::LINEAR_SKYHOOK), 3 * 5);
    assert_eq!(runs(ModelKind::AIR_PASSIVE), 2 * 4);
    assert_eq!(runs(ModelKind::AIR_SKYHOOK), 3 * 4 * 5);
    assert_eq!(p.total_runs(), 6 + 15 + 8 + 60);
    assert_eq!(
        p.param_columns,
        [
            "spring_stiffness_n_per_m",
            "damping_n_s_per_m",
            "p0_pa",
            "zeta_sky"
        ]
    );
    // Non-applicable parameters are null in the output.
    let g = p
        .groups
        .iter()
        .find(|g| g.model == ModelKind::AIR_PASSIVE)
        .unwrap();
    let values = p.param_values(g, &p.car(g, 0));
    assert_eq!(values, vec![None, Some(1000.0), Some(0.6e6), None]);
}

#[test]
fn expansion_order_is_roads_then_models_then_axes_last_fastest() {
    let p = plan(
        "
air_spring: {p0_pa: [0.6e6, 0.8e6]}
skyhook: {zeta_sky: [0.2, 0.4, 0.6]}
models: [air_skyhook, linear_passive]
roads:
  - sine: {frequency_hz: [1.0, 2.0]}
  - step: {}
",
    );
    let order: Vec<(String, u64, u64)> = p
        .groups
        .iter()
        .map(|g| {
            (
                format!("{}/{}", p.case(g).kind, g.model),
                g.first_run_id,
                g.runs,
            )
        })
        .collect();
    assert_eq!(
        order,
        [
            ("sine/air_skyhook".to_string(), 0, 6),
            ("sine/linear_passive".to_string(), 6, 1),
            ("sine/air_skyhook".to_string(), 7, 6),
            ("sine/linear_passive".to_string(), 13, 1),
            ("step/air_skyhook".to_string(), 14, 6),
            ("step/linear_passive".to_string(), 20, 1),
        ]
    );
    assert_eq!(
        p.spec.road_cases[0].road,
        Road::Sine {
            amplitude_m: 0.02,
            frequency_hz: 1.0
        }
    );
    assert_eq!(
        p.spec.road_cases[1].road,
        Road::Sine {
            amplitude_m: 0.02,
            frequency_hz: 2.0
        }
    );
    // Within a group the last axis (zeta_sky) runs fastest.
    let g = &p.groups[0];
    let seq: Vec<(f64, f64)> = (0..6)
        .map(|i| p.car(g, i))
        .map(|c| (c[Param::P0], c[Param::ZetaSky]))
        .collect();
    assert_eq!(
        seq,
        [
            (0.6e6, 0.2),
            (0.6e6, 0.4),
            (0.6e6, 0.6),
            (0.8e6, 0.2),
            (0.8e6, 0.4),
            (0.8e6, 0.6)
        ]
    );
}

#[test]
fn batches_cover_every_run_once_and_stay_inside_groups() {
    let p = plan("skyhook: {zeta_sky: {start: 0.1, stop: 1.0, steps: 10}}\nroads:\n  - step: {}\n  - sine: {}\n");
    for size in [1, 3, 7, 64, 1000] {
        let batches = p.batches(size);
        let mut next = vec![0u64; p.groups.len()];
        for b in &batches {
            assert!(b.len >= 1 && b.len <= size);
            assert_eq!(
                b.start, next[b.group],
                "batches are contiguous and in order"
            );
            next[b.group] += b.len;
        }
        for (g, n) in p.groups.iter().zip(next) {
            assert_eq!(g.runs, n);
        }
    }
}

#[test]
fn random_road_seeds_follow_identity_not_order() {
    let p = plan("roads:\n  - iso8608: {class: [C, D], speed_mps: [10, 20], replicates: 3}\n  - iso8608: {class: C, replicates: 1}\n");
    assert_eq!(p.spec.road_cases.len(), 2 * 2 * 3 + 1);
    let seed = |i: usize| match p.spec.road_cases[i].road {
        Road::Iso8608(iso) => iso.seed,
        _ => unreachable!(),
    };
    // Same entry and replicate: common random numbers across class and speed.
    assert_eq!(seed(0), seed(3));
    assert_eq!(seed(0), seed(9));
    // Replicates and entries differ.
    assert_ne!(seed(0), seed(1));
    assert_ne!(seed(0), seed(12));
    assert_eq!(seed(1), road_seed(1, 0, 1));
    // The spec seed changes every road.
    let q = plan("simulation: {seed: 2}\nroads:\n  - iso8608: {class: C}\n");
    match q.spec.road_cases[0].road {
        Road::Iso8608(iso) => assert_ne!(iso.seed, seed(0)),
        _ => unreachable!(),
    }
}

#[test]
fn run_ids_are_stable_for_a_spec() {
    let yaml = "air_spring: {p0_pa: [0.6e6, 0.8e6]}\nroads:\n  - iso8608: {class: [A, B], replicates: 2}\n";
    let a = plan(yaml);
    let b = plan(yaml);
    assert_eq!(a.groups, b.groups);
    assert_eq!(a.total_runs(), 4 * (1 + 1 + 2 + 2));
}

#[test]
fn grid_values_reach_both_ends() {
    let p = plan("air_spring: {p0_pa: {start: 0.4e6, stop: 0.9e6, steps: 11}}\nmodels: [air_passive]\nroads:\n  - step: {}\n");
    let axis = p.spec.axes.iter().find(|a| a.key() == "p0_pa").unwrap();
    assert_eq!(axis.values.len(), 11);
    assert_eq!(axis.values[0], 0.4e6);
    assert_eq!(axis.values[10], 0.9e6);
    assert_eq!(axis.values[1], 0.4e6 + 1.0 * (0.9e6 - 0.4e6) / 10.0);
}

/// Shards partition the runs into consecutive ranges whose estimated cost (air-spring
/// runs weigh 3, linear 1) is within one run of 1/N of the total.
#[test]
fn shards_partition_the_plan_by_cost() {
    let p = plan(
        "models: [linear_passive, air_skyhook]\nair_spring: {p0_pa: {start: 0.5e6, stop: 0.9e6, steps: 9}}\nskyhook: {zeta_sky: [0.2, 0.4, 0.6]}\nroads:\n  - sine: {amplitude_m: [0.01, 0.02]}\n",
    );
    let total = p.total_runs();
    let cost_of = |r: u64| -> u64 {
        let g = p
            .groups
            .iter()
            .find(|g| (g.first_run_id..g.first_run_id + g.runs).contains(&r))
            .unwrap();
        if g.model == ModelKind::AIR_SKYHOOK {
            3
        } else {
            1
        }
    };
    let total_cost: u64 = (0..total).map(cost_of).sum();
    for n in 1..=12u64 {
        let mut next = 0;
        for k in 0..n {
            let r = p.shard_runs(k, n);
            assert_eq!(r.start, next, "N = {n}: consecutive");
            next = r.end;
            let cost: u64 = r.clone().map(cost_of).sum();
            let share = total_cost as f64 / n as f64;
            assert!(
                (cost as f64 - share).abs() <= 3.0,
                "N = {n} shard {k}: {cost} vs {share}"
            );
        }
        assert_eq!(next, total, "N = {n}: covers every run");
    }
}

#[test]
fn check_warns_before_recording_more_than_a_gigabyte() {
    // 2 x 100 air_skyhook runs of 60 s at 1 ms, all recorded: 200 x 60,001 x 81 B = 0.97 GB.
    let small = "simulation: {duration_s: 60}\nmodels: [air_skyhook]\nskyhook: {zeta_sky: {start: 0.1, stop: 1.0, steps: 100}}\nroads:\n  - step: {amplitude_m: [0.01, 0.02]}\nrecord: [{model: air_skyhook}]\n";
    let text = quarter_sweep::check_report(&plan(small), 2);
    assert!(text.contains("record: 200 runs"), "{text}");
    assert!(!text.contains("warning: the record filters"), "{text}");
    // Three amplitudes: 1.46 GB.
    let big = small.replace("[0.01, 0.02]", "[0.01, 0.02, 0.03]");
    let text = quarter_sweep::check_report(&plan(&big), 2);
    assert!(
        text.contains("warning: the record filters would write 1.5 GB"),
        "{text}"
    );
}

#[test]
fn check_warns_when_a_step_exceeds_the_air_spring_stroke() {
    // The seed air spring compresses by 0.0911 m at most (sweep check's table); a 6 cm step
    // already leaves it for air_skyhook (measured), a 5 cm one does not.
    let text = quarter_sweep::check_report(
        &plan("models: [air_passive]\nroads:\n  - step: {amplitude_m: [0.05, 0.12]}\n  - sine: {amplitude_m: 0.02}\n"),
        1,
    );
    assert!(
        text.contains("warning: step amplitude_m up to 0.12 m"),
        "{text}"
    );
    assert!(!text.contains("warning: sine"), "{text}");
    let text = quarter_sweep::check_report(
        &plan("models: [air_passive]\nroads:\n  - step: {amplitude_m: 0.05}\n"),
        1,
    );
    assert!(!text.contains("warning"), "{text}");
    let text = quarter_sweep::check_report(
        &plan("models: [air_skyhook]\nroads:\n  - bump: {height_m: 0.06}\n"),
        1,
    );
    assert!(
        text.contains("warning: bump height_m up to 0.06 m"),
        "{text}"
    );
}
