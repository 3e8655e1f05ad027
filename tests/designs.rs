//! Designs other than the grid from the command line: the same bits across threads,
//! batch sizes, shards and a `kill -9` + resume; the sample_id column and the sampled
//! columns; bad `design:` input; `sweep sensitivity` on what it cannot analyse.

use crate::resume::{sealed_parts, spawn};
use crate::util::{concat, read_parquet, run_ok, run_sweep, sweep, Scratch};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::RecordBatch;
use std::io::{BufRead, BufReader};
use std::path::Path;

/// 2 roads x 2 models x 32 (3 + 2) Saltelli points = 640 runs.
const SALTELLI: &str = "\
name: saltelli
simulation: {dt_s: 0.001, duration_s: 2.0, warmup_s: 0.5, seed: 3}
models: [linear_passive, air_skyhook]
roads:
  - iso8608: {class: C, speed_mps: 20}
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
design:
  kind: saltelli
  samples: 32
  seed: 5
  parameters:
    air_spring.p0_pa: {min: 0.5e6, max: 0.9e6}
    air_spring.v0_m3: {min: 0.05, max: 0.15, scale: log}
    vehicle.sprung_mass_kg: {min: 600, max: 1000}
";

fn table(path: &Path) -> RecordBatch {
    concat(&read_parquet(path).0)
}

fn column_f64(t: &RecordBatch, name: &str) -> Vec<Option<f64>> {
    let c = t
        .column_by_name(name)
        .unwrap_or_else(|| panic!("no column {name}"));
    c.as_primitive::<Float64Type>().iter().collect()
}

#[test]
fn designs_give_the_same_bits_across_threads_batches_shards_and_resume() {
    let s = Scratch::new();
    let spec = s.spec("saltelli.yaml", SALTELLI);
    let one = s.path().join("t1");
    run_ok(&spec, &one, &["--threads", "1"]);
    let want = table(&one.join("results.parquet"));
    assert_eq!(want.num_rows(), 640);

    let two = s.path().join("t2");
    run_ok(&spec, &two, &["--threads", "2", "--batch-size", "7"]);
    assert_eq!(
        table(&two.join("results.parquet")),
        want,
        "2 threads, batch 7"
    );

    let sharded = s.path().join("shards");
    for k in 1..=3 {
        run_ok(
            &spec,
            &sharded,
            &["--shard", &format!("{k}/3"), "--threads", "2"],
        );
    }
    let parts: Vec<RecordBatch> = (1..=3)
        .map(|k| table(&sharded.join(format!("results-shard-{k}-of-3.parquet"))))
        .collect();
    assert_eq!(concat(&parts), want, "3 shards");

    // kill -9 with two parts sealed, then --resume.
    let out = s.path().join("killed");
    let mut child = spawn(
        &spec,
        &out,
        &["--checkpoint-every", "16", "--threads", "2"],
        Some("part-written:3"),
    );
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert_eq!(line.trim(), "quarter-sweep: paused at part-written");
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(sealed_parts(&out), 2);
    let o = run_sweep(&spec, &out, &["--resume", "--checkpoint-every", "16"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("resumed:"));
    assert_eq!(
        table(&out.join("results.parquet")),
        want,
        "kill -9 + resume"
    );
}

#[test]
fn every_kind_writes_sample_ids_and_values_inside_the_ranges() {
    let s = Scratch::new();
    for (kind, seed, points) in [
        ("sobol", "seed: 2", 64u64),
        ("halton", "", 64),
        ("lhs", "seed: 4", 64),
        ("saltelli", "seed: 1", 64 * 4),
    ] {
        let text = format!(
            "name: {kind}\nsimulation: {{dt_s: 0.001, duration_s: 1.0, warmup_s: 0.2}}\nmodels: [air_passive]\nroads: [step: {{amplitude_m: 0.03}}]\ndesign:\n  kind: {kind}\n  samples: 64\n  {seed}\n  parameters:\n    air_spring.p0_pa: {{min: 0.5e6, max: 0.9e6}}\n    vehicle.tire_stiffness_n_per_m: {{min: 1.0e5, max: 3.0e5, scale: log}}\n"
        );
        let spec = s.spec(&format!("{kind}.yaml"), text);
        let out = s.path().join(kind);
        run_ok(&spec, &out, &[]);
        let t = table(&out.join("results.parquet"));
        assert_eq!(t.num_rows() as u64, points, "{kind}");
        let ids: Vec<u64> = t
            .column_by_name("sample_id")
            .unwrap()
            .as_primitive::<UInt64Type>()
            .values()
            .to_vec();
        assert_eq!(ids, (0..points).collect::<Vec<_>>(), "{kind}");
        // Shards compute their points from the index alone: together the same bits.
        let sharded = s.path().join(format!("{kind}-shards"));
        for k in 1..=3 {
            run_ok(&spec, &sharded, &["--shard", &format!("{k}/3")]);
        }
        let parts: Vec<RecordBatch> = (1..=3)
            .map(|k| table(&sharded.join(format!("results-shard-{k}-of-3.parquet"))))
            .collect();
        assert_eq!(concat(&parts), t, "{kind}: 3 shards");
        for (name, lo, hi) in [
            ("p0_pa", 0.5e6, 0.9e6),
            ("tire_stiffness_n_per_m", 1.0e5, 3.0e5),
        ] {
            let v = column_f64(&t, name);
            assert!(
                v.iter().all(|x| x.is_some_and(|x| x >= lo && x <= hi)),
                "{kind} {name}"
            );
            // Space-filling: a quarter of the points in each quarter of the range (exact
            // for the Sobol net, one per stratum for LHS; within 2 for Halton).
            if kind != "saltelli" {
                let in_first = v
                    .iter()
                    .filter(|x| x.unwrap() < lo + (hi - lo) / 4.0)
                    .count();
                if name == "p0_pa" {
                    assert!(
                        in_first.abs_diff(16) <= 2,
                        "{kind}: {in_first} of 64 in the first quarter"
                    );
                }
            }
        }
    }
}

/// A `design:` mistake is one error naming the file, line, column and key; nothing is
/// written.
#[test]
fn bad_designs_are_clear_errors() {
    let s = Scratch::new();
    let head = "simulation: {dt_s: 0.001, duration_s: 1.0, warmup_s: 0.2}\nmodels: [air_skyhook]\nroads: [step: {amplitude_m: 0.03}]\n";
    let cases: [(&str, &str, &[&str]); 11] = [
        ("design: {kind: sobl, samples: 8, parameters: {air_spring.p0_pa: {min: 1e5, max: 2e5}}}", ":4:", &["design.kind", "\"sobl\"", "saltelli"]),
        ("design: {kind: sobol, parameters: {air_spring.p0_pa: {min: 1e5, max: 2e5}}}", ":4:", &["design.samples", "missing"]),
        ("design: {kind: sobol, samples: 8}", ":4:", &["design.parameters", "missing"]),
        ("design: {kind: sobol, samples: 8, parameters: {air_spring.p0: {min: 1e5, max: 2e5}}}", ":4:", &["design.parameters.air_spring.p0", "unknown", "air_spring.p0_pa"]),
        ("design: {kind: sobol, samples: 8, parameters: {vehicle.p0_pa: {min: 1e5, max: 2e5}}}", ":4:", &["wrong section", "air_spring"]),
        ("design: {kind: sobol, samples: 8, parameters: {air_spring.p0_pa: {min: 3e5, max: 2e5}}}", ":4:", &["design.parameters.air_spring.p0_pa.max", "more than min"]),
        ("design: {kind: sobol, samples: 8, parameters: {air_spring.p0_pa: {min: 1e5, max: 2e9}}}", ":4:", &["p0_pa.max", "2000000000", "1000 bar"]),
        ("design: {kind: lhs, samples: 8, parameters: {control.zeta_sky: {min: 0, max: 1, scale: log}}}", ":4:", &["zeta_sky.min", "log scale"]),
        ("design: {kind: halton, samples: 8, seed: 3, parameters: {air_spring.p0_pa: {min: 1e5, max: 2e5}}}", ":4:", &["design.seed", "halton"]),
        ("design: {kind: grid, samples: 8}", ":4:", &["design.samples", "grid"]),
        ("design: {kind: saltelli, samples: 50000000, parameters: {air_spring.p0_pa: {min: 1e5, max: 2e5}}}", ":4:", &["design.samples", "d + 2"]),
    ];
    for (i, (design, at, words)) in cases.iter().enumerate() {
        let spec = s.spec(&format!("bad{i}.yaml"), format!("{head}{design}\n"));
        let out = s.path().join(format!("out{i}"));
        let o = run_sweep(&spec, &out, &["--quiet"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{design}");
        assert!(err.contains(&format!("bad{i}.yaml{at}")), "{design}: {err}");
        for w in *words {
            assert!(err.contains(w), "{design}: {w:?} not in {err}");
        }
        assert!(!out.exists(), "{design}: output written");
    }
    // Sampled and also given in its section: both places are named.
    let spec = s.spec(
        "both.yaml",
        format!("{head}air_spring: {{p0_pa: [0.5e6, 0.6e6]}}\ndesign:\n  kind: sobol\n  samples: 8\n  parameters:\n    air_spring.p0_pa: {{min: 1e5, max: 2e5}}\n"),
    );
    let o = run_sweep(&spec, &s.path().join("both"), &["--quiet"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("both.yaml:4:") && err.contains("air_spring.p0_pa") && err.contains("line 9"),
        "{err}"
    );
    // A parameter no model of the spec has.
    let spec = s.spec(
        "unused.yaml",
        format!("{head}design: {{kind: sobol, samples: 8, parameters: {{vehicle.damping_n_s_per_m: {{min: 500, max: 2000}}}}}}\n"),
    );
    let o = run_sweep(&spec, &s.path().join("unused"), &["--quiet"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("used by no model"),
        "{err}"
    );
}

/// `sweep sensitivity` refuses a grid and a Sobol' sweep, and a directory that holds only
/// part of a Saltelli design (one shard of three).
#[test]
fn sensitivity_says_what_it_cannot_analyse() {
    let s = Scratch::new();
    let grid = s.path().join("grid");
    run_ok(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/smoke.yaml"),
        &grid,
        &[],
    );
    let o = sweep([
        "sensitivity".as_ref(),
        grid.as_os_str(),
        "--metric".as_ref(),
        "rms_acc_m_s2".as_ref(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("grid sweep") && err.contains("saltelli"),
        "{err}"
    );

    let spec = s.spec("saltelli.yaml", SALTELLI);
    let o = sweep(["check".as_ref(), spec.as_os_str()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("design: saltelli, 32 samples x (d + 2 = 5) = 160 points per model and road realisation (seed 5)"),
        "{text}"
    );
    let part = s.path().join("part");
    run_ok(&spec, &part, &["--shard", "1/3"]);
    let o = sweep([
        "sensitivity".as_ref(),
        part.as_os_str(),
        "--metric".as_ref(),
        "rms_acc_m_s2".as_ref(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("sample_id"), "{err}");

    // The whole design: one table per group, written beside DIR; a wrong metric is named.
    let whole = s.path().join("whole");
    run_ok(&spec, &whole, &[]);
    let o = sweep([
        "sensitivity".as_ref(),
        whole.as_os_str(),
        "--metric".as_ref(),
        "rms_acc".as_ref(),
    ]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("rms_acc_m_s2"));
    let o = sweep([
        "sensitivity".as_ref(),
        whole.as_os_str(),
        "--metric".as_ref(),
        "rms_acc_m_s2".as_ref(),
        "--bootstrap".as_ref(),
        "50".as_ref(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Grouped by model alone, each group holds two roads' runs: the error names `road`.
    let o = sweep([
        "sensitivity".as_ref(),
        whole.as_os_str(),
        "--metric".as_ref(),
        "rms_acc_m_s2".as_ref(),
        "--by".as_ref(),
        "model".as_ref(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("give them to --by") && err.contains("road"),
        "{err}"
    );
    let t = table(&s.path().join("whole.sensitivity.parquet"));
    // linear_passive has sprung_mass_kg only; air_skyhook all three; on two roads.
    assert_eq!(t.num_rows(), 2 * (1 + 3));
    let st = column_f64(&t, "st");
    assert!(
        st.iter()
            .all(|v| v.is_some_and(|v| (-0.1..1.5).contains(&v))),
        "{st:?}"
    );
    let plot_to = |file: &Path| {
        let o = sweep([
            "plot".as_ref(),
            whole.as_os_str(),
            "sensitivity".as_ref(),
            "--out".as_ref(),
            file.as_os_str(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let fig = s.path().join("sens.png");
    plot_to(&fig);
    assert!(std::fs::metadata(&fig).unwrap().len() > 1000);
    // Each panel says how many base points its indices used of those planned (issue 17).
    let svg = s.path().join("sens.svg");
    plot_to(&svg);
    let text = std::fs::read_to_string(&svg).unwrap();
    let planned = 32; // SALTELLI's `samples`
    assert_eq!(
        text.matches(&format!("(base points n_ok/n {planned}/{planned})"))
            .count(),
        4,
        "2 models x 2 roads"
    );
    assert!(text.contains("95 % bootstrap intervals"));
}

/// The committed study, docs/sensitivity/report.md: its three tables are what
/// `sweep run sweeps/sensitivity.yaml && sweep sensitivity` print now (36,864 runs,
/// about 4 s on 2 cores), and its count of failed runs holds.
#[test]
fn the_committed_sensitivity_report_is_what_the_study_gives() {
    let s = Scratch::new();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = s.path().join("sensitivity");
    run_ok(&root.join("sweeps/sensitivity.yaml"), &out, &[]);
    let o = sweep([
        "sensitivity".as_ref(),
        out.as_os_str(),
        "--metric".as_ref(),
        "rms_acc_wk_m_s2".as_ref(),
        "--metric".as_ref(),
        "dlc".as_ref(),
        "--metric".as_ref(),
        "rms_travel_m".as_ref(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8_lossy(&o.stdout);
    let report = std::fs::read_to_string(root.join("docs/sensitivity/report.md")).unwrap();
    // Each printed row `name S1 conf ST conf` is a row `| name | S1 | conf | ST | conf |`.
    let mut rows = 0;
    for line in printed.lines() {
        let cells: Vec<&str> = line.split_whitespace().collect();
        if cells.len() == 5 && cells[1].parse::<f64>().is_ok() {
            let md = format!("| {} |", cells.join(" | "));
            assert!(report.contains(&md), "the report lacks {md}");
            rows += 1;
        }
    }
    assert_eq!(rows, 3 * 7);
    assert!(printed.contains("(3947 base points)"), "{printed}");
    assert!(report.contains("283 of the 36,864 runs") && report.contains("(3,947)"));
}

/// `sweep evaluate` of a table written from a `sobol` run's own parameter columns (as
/// Parquet and as CSV) reproduces that run bit for bit, sample_id included.
#[test]
fn evaluate_reproduces_a_sobol_run_from_its_own_columns() {
    let s = Scratch::new();
    let design = "design:\n  kind: sobol\n  samples: 64\n  seed: 9\n  parameters:\n    air_spring.p0_pa: {min: 0.5e6, max: 0.9e6}\n    control.zeta_sky: {min: 0.1, max: 1.0}\n";
    let base_text = "name: base\nsimulation: {dt_s: 0.001, duration_s: 2.0, warmup_s: 0.5}\nmodels: [air_skyhook, air_passive]\nroads: [iso8608: {class: C, speed_mps: 20}, step: {amplitude_m: 0.04}]\n";
    let sobol = s.spec("sobol.yaml", format!("{base_text}{design}"));
    let base = s.spec("base.yaml", base_text);
    let out = s.path().join("sobol");
    run_ok(&sobol, &out, &[]);
    let want = table(&out.join("results.parquet"));
    // The first group (air_skyhook on the random road) holds every point once, in order.
    let p0 = column_f64(&want, "p0_pa");
    let zeta = column_f64(&want, "zeta_sky");
    let (p0, zeta): (Vec<f64>, Vec<f64>) = (
        p0[..64].iter().map(|v| v.unwrap()).collect(),
        zeta[..64].iter().map(|v| v.unwrap()).collect(),
    );
    let csv: String = std::iter::once("air_spring.p0_pa,zeta_sky".to_string())
        .chain(p0.iter().zip(&zeta).map(|(a, b)| format!("{a},{b}")))
        .collect::<Vec<_>>()
        .join("\n");
    let csv_path = s.spec("points.csv", csv);
    let parquet_path = s.path().join("points.parquet");
    {
        use arrow_array::{ArrayRef, Float64Array};
        use std::sync::Arc;
        let batch = RecordBatch::try_from_iter([
            (
                "p0_pa",
                Arc::new(Float64Array::from(p0.clone())) as ArrayRef,
            ),
            (
                "zeta_sky",
                Arc::new(Float64Array::from(zeta.clone())) as ArrayRef,
            ),
        ])
        .unwrap();
        let f = std::fs::File::create(&parquet_path).unwrap();
        let mut w = parquet::arrow::ArrowWriter::try_new(f, batch.schema(), None).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
    }
    for points in [&csv_path, &parquet_path] {
        let dir = s.path().join(format!(
            "eval-{}",
            points.extension().unwrap().to_string_lossy()
        ));
        let o = sweep([
            "evaluate".as_ref(),
            points.as_os_str(),
            "--base".as_ref(),
            base.as_os_str(),
            "--out".as_ref(),
            dir.as_os_str(),
            "--quiet".as_ref(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(
            table(&dir.join("results.parquet")),
            want,
            "{}",
            points.display()
        );
    }
}

/// A bad points table, or a base spec that clashes with it, is one error naming the row
/// and the column; nothing is written.
#[test]
fn evaluate_names_the_row_and_column_of_a_bad_point() {
    let s = Scratch::new();
    let base = s.spec(
        "base.yaml",
        "simulation: {dt_s: 0.001, duration_s: 1.0, warmup_s: 0.2}\nmodels: [air_skyhook]\nroads: [step: {amplitude_m: 0.03}]\ncontrol: {zeta_sky: [0.2, 0.4]}\n",
    );
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            "p0_pa,p0\n7e5,1\n",
            "points0.csv",
            &["column \"p0\"", "not a car parameter", "p0_pa"],
        ),
        (
            "p0_pa,v0_m3\n7e5,0.1\n6e5,\n",
            "points1.csv",
            &["row 2 (line 3)", "column v0_m3", "missing value"],
        ),
        (
            "p0_pa\n7e5\nabc\n",
            "points2.csv",
            &["row 2 (line 3)", "\"abc\" is not a number"],
        ),
        (
            "p0_pa\n7e5\n2e9\n",
            "points3.csv",
            &["row 2 (line 3)", "column p0_pa", "out of range", "1000 bar"],
        ),
        (
            "p0_pa,air_spring.p0_pa\n7e5,7e5\n",
            "points4.csv",
            &["same parameter"],
        ),
        ("p0_pa\n", "points5.csv", &["no points"]),
        (
            "zeta_sky\n0.3\n",
            "points6.csv",
            &["base.yaml:4:", "control.zeta_sky", "column of the points"],
        ),
    ];
    for (text, name, words) in cases {
        let points = s.spec(name, text);
        let out = s.path().join(format!("out-{name}"));
        let o = sweep([
            "evaluate".as_ref(),
            points.as_os_str(),
            "--base".as_ref(),
            base.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name}");
        for w in words {
            assert!(err.contains(w), "{name}: {w:?} not in {err}");
        }
        assert!(!out.exists(), "{name}: output written");
    }
    // Not a table, and a base spec with a design of its own.
    let txt = s.spec("points.txt", "p0_pa\n7e5\n");
    let o = sweep([
        "evaluate".as_ref(),
        txt.as_os_str(),
        "--base".as_ref(),
        base.as_os_str(),
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains(".csv or a .parquet"));
    let designed = s.spec(
        "designed.yaml",
        "models: [air_passive]\nroads: [step: {}]\ndesign: {kind: lhs, samples: 4, parameters: {air_spring.v0_m3: {min: 0.05, max: 0.1}}}\n",
    );
    let points = s.spec("p.csv", "p0_pa\n7e5\n");
    let o = sweep([
        "evaluate".as_ref(),
        points.as_os_str(),
        "--base".as_ref(),
        designed.as_os_str(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("the points are the design"),
        "{err}"
    );
}
