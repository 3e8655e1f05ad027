//! A small spec through the real binary, read back from Parquet.

use crate::util::{concat, parquet_files, read_parquet, run_ok, sweep, Scratch};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::Array;
use arrow_schema::DataType;

/// 2 p0 x 3 zeta: linear_passive 1, linear_skyhook 3, air_passive 2, air_skyhook 6 = 12
/// runs per road realisation; 2 iso replicates + step + sine = 4 realisations: 48 runs.
pub const SMALL: &str = "
name: small
simulation: {dt_s: 0.001, duration_s: 2.0, warmup_s: 0.5, seed: 7}
air_spring: {p0_pa: [0.6e6, 0.8e6]}
skyhook: {zeta_sky: {start: 0.2, stop: 1.0, steps: 3}}
roads:
  - iso8608: {class: C, speed_mps: 20, replicates: 2}
  - step: {amplitude_m: 0.05}
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
record: [{model: air_skyhook, road: step}]
";

const EXPECTED_COLUMNS: [&str; 23] = [
    "run_id",
    "model",
    "spring",
    "damper",
    "road",
    "road_class",
    "speed_mps",
    "replicate",
    "p0_pa",
    "zeta_sky",
    "amplitude_m",
    "status",
    "rms_acc_m_s2",
    "rms_disp_m",
    "rms_tire_force_n",
    "peak_acc_m_s2",
    "rms_travel_m",
    "max_travel_m",
    "delay_time_s",
    "rise_time_s",
    "rise_time_10_90_s",
    "peak_time_s",
    "overshoot_pct",
];

#[test]
fn small_spec_writes_the_documented_table() {
    let s = Scratch::new();
    let spec = s.spec("small.yaml", SMALL);
    let out = s.path().join("out");
    run_ok(&spec, &out, &[]);
    let (batches, kv) = read_parquet(&out.join("results.parquet"));
    let t = concat(&batches);
    assert_eq!(t.num_rows(), 48, "row count = grid size");
    let schema = t.schema();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(&names[..23], &EXPECTED_COLUMNS[..]);
    assert_eq!(names[23], "settling_time_s");
    assert_eq!(
        schema.field_with_name("run_id").unwrap().data_type(),
        &DataType::UInt64
    );
    for c in ["model", "spring", "damper", "road", "road_class", "status"] {
        assert!(
            matches!(
                schema.field_with_name(c).unwrap().data_type(),
                DataType::Dictionary(_, _)
            ),
            "{c} is dictionary-encoded"
        );
    }
    let ids = t
        .column_by_name("run_id")
        .unwrap()
        .as_primitive::<UInt64Type>();
    let ids: Vec<u64> = ids.values().to_vec();
    assert_eq!(
        ids,
        (0..48).collect::<Vec<u64>>(),
        "run_ids unique, in order"
    );
    // Footer metadata: the full spec text, the version and a run summary.
    assert_eq!(
        kv.get("quarter_sweep.spec").map(String::as_str),
        Some(SMALL)
    );
    assert_eq!(
        kv.get("quarter_sweep.version").map(String::as_str),
        Some(env!("CARGO_PKG_VERSION"))
    );
    assert!(kv
        .get("quarter_sweep.summary")
        .unwrap()
        .contains("\"runs\": 48"));
    // Step metrics exist exactly for step-road rows.
    let road = t
        .column_by_name("road")
        .unwrap()
        .as_dictionary::<arrow_array::types::Int32Type>();
    let road_values = road.values().as_string::<i32>();
    let delay = t
        .column_by_name("delay_time_s")
        .unwrap()
        .as_primitive::<Float64Type>();
    for i in 0..t.num_rows() {
        let kind = road_values.value(road.keys().value(i) as usize);
        assert_eq!(delay.is_valid(i), kind == "step", "row {i} ({kind})");
    }
    let rms = t
        .column_by_name("rms_acc_m_s2")
        .unwrap()
        .as_primitive::<Float64Type>();
    assert!(rms.iter().flatten().all(|v| v.is_finite() && v > 0.0));
    // DIR is a dataset of results: one Parquet file, the time series beside it in `DIR.timeseries/`,
    // and no temp file beside it.
    let mut files = parquet_files(&out);
    files.sort();
    assert_eq!(files, vec!["results.parquet"]);
    assert_eq!(
        parquet_files(crate::util::timeseries_of(&out).parent().unwrap()),
        vec!["results.parquet"]
    );
    let stray: Vec<_> = std::fs::read_dir(s.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .filter(|n| n.to_string_lossy().contains("partial"))
        .collect();
    assert!(stray.is_empty(), "temporary files left: {stray:?}");
}

#[test]
fn recorded_runs_have_full_time_series() {
    let s = Scratch::new();
    let spec = s.spec("small.yaml", SMALL);
    let out = s.path().join("out");
    run_ok(&spec, &out, &[]);
    let (batches, _) = read_parquet(&crate::util::timeseries_of(&out));
    let t = concat(&batches);
    // air_skyhook on the step road: 2 p0 x 3 zeta = 6 runs of 2001 samples.
    assert_eq!(t.num_rows(), 6 * 2001);
    let names: Vec<String> = t
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    assert_eq!(
        names,
        [
            "run_id",
            "t_s",
            "x_s_m",
            "x_u_m",
            "v_s_m_s",
            "v_u_m_s",
            "a_s_m_s2",
            "z_m",
            "tire_force_n",
            "valve_on",
            "contact_force_n"
        ]
    );
    let z = t
        .column_by_name("z_m")
        .unwrap()
        .as_primitive::<Float64Type>();
    assert!(
        z.values().iter().all(|v| *v == 0.05),
        "a step at t0 = 0 is 0.05 m at every sample"
    );
}

#[test]
fn same_spec_twice_gives_identical_tables() {
    let s = Scratch::new();
    let spec = s.spec("small.yaml", SMALL);
    let (a, b) = (s.path().join("a"), s.path().join("b"));
    run_ok(&spec, &a, &[]);
    run_ok(&spec, &b, &[]);
    let ta = concat(&read_parquet(&a.join("results.parquet")).0);
    let tb = concat(&read_parquet(&b.join("results.parquet")).0);
    assert_eq!(ta, tb);
}

#[test]
fn runs_that_leave_the_stroke_are_flagged_not_fatal() {
    let s = Scratch::new();
    let spec = s.spec(
        "big_step.yaml",
        "
simulation: {duration_s: 3.0, warmup_s: 0.5}
models: [linear_passive, air_passive]
roads:
  - step: {amplitude_m: [0.05, 0.2]}
",
    );
    let out = s.path().join("out");
    run_ok(&spec, &out, &[]);
    let t = concat(&read_parquet(&out.join("results.parquet")).0);
    assert_eq!(t.num_rows(), 4);
    let status = t
        .column_by_name("status")
        .unwrap()
        .as_dictionary::<arrow_array::types::Int32Type>();
    let values = status.values().as_string::<i32>();
    let statuses: Vec<&str> = (0..4)
        .map(|i| values.value(status.keys().value(i) as usize))
        .collect();
    // Order: amplitude 0.05 (linear, air), then 0.2 (linear, air).
    assert_eq!(statuses, ["ok", "ok", "ok", "stroke_exceeded"]);
    let rms = t
        .column_by_name("rms_acc_m_s2")
        .unwrap()
        .as_primitive::<Float64Type>();
    assert!(
        rms.is_valid(2) && rms.is_null(3),
        "a flagged run's metrics are null"
    );
}

#[test]
fn check_reports_grid_and_air_spring() {
    let s = Scratch::new();
    let spec = s.spec("small.yaml", SMALL);
    let o = sweep(["check".as_ref(), spec.as_os_str()]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("total: 48 runs"), "{text}");
    assert!(text.contains("air_skyhook"), "{text}");
    assert!(text.contains("F_air0 N"), "{text}");
    assert!(text.contains("stroke dh m"), "{text}");
    assert!(text.contains("estimated time"), "{text}");
}

#[test]
fn help_has_examples() {
    for args in [
        vec!["--help"],
        vec!["run", "--help"],
        vec!["check", "--help"],
    ] {
        let o = sweep(&args);
        assert!(o.status.success());
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(text.contains("Example"), "{args:?}: {text}");
    }
}

#[test]
fn shipped_specs_are_valid() {
    for spec in ["smoke", "pressure_vs_zeta", "paper", "road_classes"] {
        let path = format!("{}/sweeps/{spec}.yaml", env!("CARGO_MANIFEST_DIR"));
        let o = sweep(["check", path.as_str()]);
        assert!(
            o.status.success(),
            "{spec}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn check_warns_where_the_wheel_or_the_air_spring_is_likely_to_leave() {
    let s = Scratch::new();
    let rough = s.spec(
        "rough.yaml",
        "models: [linear_passive, air_skyhook]\n\
         roads:\n  - iso8608: {class: [A, F], speed_mps: 30}\n  - bump: {height_m: 0.10}\n",
    );
    let o = sweep(["check".as_ref(), rough.as_os_str()]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for needle in [
        "iso8608 class F at 30 m/s: the linear estimate of RMS dynamic tire force",
        "iso8608 class F at 30 m/s: the linear estimate of RMS suspension travel of the air spring",
        "a bump of 0.1 m exceeds the static tire deflection W / k_u = 0.0834 m",
        "c_min_n_s_per_m = 0",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in:\n{text}");
    }
    assert!(!text.contains("class A at"), "class A is smooth:\n{text}");
    // A smooth road, a small bump and a damped wheel hop: nothing to say.
    let smooth = s.spec(
        "smooth.yaml",
        "models: [linear_passive, air_skyhook]\ncontrol: {c_min_n_s_per_m: 300}\n\
         roads:\n  - iso8608: {class: A, speed_mps: 20}\n  - bump: {height_m: 0.05}\n",
    );
    let o = sweep(["check".as_ref(), smooth.as_os_str()]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(!text.contains("tire and stroke"), "{text}");
}

/// Runs a one-run spec that records its series: the table's `rms_acc_m_s2` and the
/// recorded `a_s_m_s2` at every step point.
fn table_rms_acc_and_recorded_acc(s: &Scratch, spec: &std::path::Path) -> (f64, Vec<f64>) {
    let out = s.path().join("out");
    run_ok(spec, &out, &[]);
    let t = concat(&read_parquet(&out.join("results.parquet")).0);
    let table = t
        .column_by_name("rms_acc_m_s2")
        .unwrap()
        .as_primitive::<Float64Type>()
        .value(0);
    let ts = concat(&read_parquet(&crate::util::timeseries_of(&out)).0);
    let a = ts
        .column_by_name("a_s_m_s2")
        .unwrap()
        .as_primitive::<Float64Type>();
    (table, a.values().to_vec())
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

#[test]
fn a_bump_inside_the_warm_up_is_measured() {
    // The bump at t0 = 1 s, inside warmup_s = 2 s: the window is the whole run, so the
    // RMS of the recorded acceleration over every sample is the table's figure.
    let s = Scratch::new();
    let spec = s.spec(
        "bump.yaml",
        "simulation: {dt_s: 0.001, duration_s: 4.0, warmup_s: 2.0}\n\
         models: [linear_passive]\n\
         roads:\n  - bump: {height_m: 0.05, length_m: 1.0, speed_mps: 10, t0_s: 1.0}\n\
         record: [{road: bump}]\n",
    );
    let (table, a) = table_rms_acc_and_recorded_acc(&s, &spec);
    assert_eq!(a.len(), 4001);
    let whole = rms(&a);
    let after_warmup = rms(&a[2000..]);
    assert!(
        (table - whole).abs() <= 1e-12 * whole,
        "table {table} vs whole-run RMS {whole}"
    );
    assert!(
        after_warmup < 0.5 * whole,
        "the bump is the signal: {after_warmup} vs {whole}"
    );
}

#[test]
fn a_bump_run_shorter_than_the_default_warm_up_needs_no_warmup_key() {
    // warmup_s (2 s by default) is the window's start on sine and iso8608 roads only, so
    // a 1.5 s bump run without it is valid and measured over the whole run.
    let s = Scratch::new();
    let spec = s.spec(
        "short_bump.yaml",
        "simulation: {dt_s: 0.001, duration_s: 1.5}\n\
         models: [linear_passive]\n\
         roads:\n  - bump: {height_m: 0.05, length_m: 1.0, speed_mps: 10, t0_s: 0.5}\n\
         record: [{road: bump}]\n",
    );
    let o = sweep(["check".as_ref(), spec.as_os_str()]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        text.contains("metrics over the whole run (step and bump roads)"),
        "{text}"
    );
    let (table, a) = table_rms_acc_and_recorded_acc(&s, &spec);
    assert_eq!(a.len(), 1501);
    let whole = rms(&a);
    assert!(
        (table - whole).abs() <= 1e-12 * whole,
        "table {table} vs whole-run RMS {whole}"
    );
}

#[test]
fn sweep_check_names_each_road_kinds_window() {
    let s = Scratch::new();
    let spec = s.spec(
        "mixed.yaml",
        "simulation: {duration_s: 3.0, warmup_s: 0.5}\n\
         models: [linear_passive]\n\
         roads:\n  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}\n  - bump: {height_m: 0.05}\n",
    );
    let o = sweep(["check".as_ref(), spec.as_os_str()]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains(
            "metrics from 0.5 s on sine and iso8608 roads, over the whole run on step and bump"
        ),
        "{text}"
    );
}
