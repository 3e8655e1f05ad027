//! `sweep report`: its tables against the Parquet values, sharded directories, the grid
//! edge and the tire law's split.

use super::*;

/// Parses a Markdown table that follows the heading `## {heading}`.
fn table(md: &str, heading: &str) -> Vec<Vec<String>> {
    let start = md.find(&format!("## {heading}")).expect("heading");
    md[start..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

#[test]
fn report_tables_equal_the_parquet_values() {
    let scratch = Scratch::new();
    let out = smoke(&scratch);
    let o = sweep(["report", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(crate::util::report_of(&out).join("report.md")).unwrap();

    // Means straight from the Parquet file, per (road label, model, configuration), over
    // ok runs: a configuration is `key=value, ...` of the swept axes (`-` for none), so
    // no two parameter values are pooled (issue 17).
    let (batches, _) = read_parquet(&out.join("results.parquet"));
    let b = crate::util::concat(&batches);
    let strings = |name: &str| -> Vec<Option<String>> {
        let a = arrow_cast(b.column_by_name(name).unwrap());
        a
    };
    let (road, class, model, status) = (
        strings("road"),
        strings("road_class"),
        strings("model"),
        strings("status"),
    );
    let floats = |name: &str| -> Vec<Option<f64>> {
        b.column_by_name(name)
            .unwrap()
            .as_primitive::<Float64Type>()
            .iter()
            .collect()
    };
    let (p0, zeta) = (floats("p0_pa"), floats("zeta_sky"));
    let config_matches = |r: usize, config: &str| -> bool {
        let mut want: Vec<(&str, f64)> = Vec::new();
        if config != "-" {
            for pair in config.split(", ") {
                let (k, v) = pair.split_once('=').unwrap();
                want.push((k, v.parse().unwrap()));
            }
        }
        let has = |k: &str, v: Option<f64>| match want.iter().find(|(n, _)| *n == k) {
            Some((_, x)) => v == Some(*x),
            None => v.is_none(),
        };
        has("p0_pa", p0[r]) && has("zeta_sky", zeta[r])
    };
    let select = |road_label: &str, m: &str, config: &str, ok_only: bool| -> Vec<usize> {
        (0..b.num_rows())
            .filter(|&r| {
                let label = match &class[r] {
                    Some(c) => format!("{} {c}", road[r].as_deref().unwrap()),
                    None => road[r].clone().unwrap(),
                };
                label == road_label
                    && model[r].as_deref() == Some(m)
                    && (!ok_only || status[r].as_deref() == Some("ok"))
                    && config_matches(r, config)
            })
            .collect()
    };
    // The mean, and the sample standard deviation for 2 or more runs.
    let stats = |road_label: &str, m: &str, config: &str, metric: &str| -> Option<MeanSd> {
        let col = b.column_by_name(metric).unwrap();
        // lift_offs is a u32 column.
        let v: arrow_array::Float64Array = match col.data_type() {
            arrow_schema::DataType::UInt32 => col
                .as_primitive::<arrow_array::types::UInt32Type>()
                .iter()
                .map(|x| x.map(f64::from))
                .collect(),
            _ => col.as_primitive::<Float64Type>().clone(),
        };
        let xs: Vec<f64> = select(road_label, m, config, true)
            .into_iter()
            .filter(|&r| !v.is_null(r))
            .map(|r| v.value(r))
            .collect();
        mean_and_sd(&xs)
    };
    let count = |road_label: &str, m: &str, config: &str| {
        format!(
            "{}/{}",
            select(road_label, m, config, true).len(),
            select(road_label, m, config, false).len()
        )
    };
    // A cell is `mean ± sd` (four and two significant digits), the mean alone for a
    // single run.
    let close = |cell: &str, want: Option<MeanSd>, what: &str| match want {
        None => assert_eq!(cell, "-", "{what}"),
        Some((w, sd)) => {
            let (mean_text, sd_text) = match cell.split_once(" ± ") {
                Some((m, s)) => (m, Some(s)),
                None => (cell, None),
            };
            let got: f64 = mean_text
                .parse()
                .unwrap_or_else(|_| panic!("{what}: {cell:?}"));
            assert!(
                (got - w).abs() <= 6e-4 * w.abs(),
                "{what}: report {got} vs Parquet {w}"
            );
            match (sd, sd_text) {
                (None, None) => {}
                (Some(sd), Some(text)) => {
                    let got: f64 = text.parse().unwrap_or_else(|_| panic!("{what}: {cell:?}"));
                    assert!(
                        (got - sd).abs() <= 0.05 * sd,
                        "{what}: report sd {got} vs Parquet {sd}"
                    );
                }
                (sd, text) => panic!("{what}: sd {sd:?} vs the cell's {text:?} ({cell:?})"),
            }
        }
    };

    // 4 roads x 9 configurations: linear_passive 1, linear_skyhook 2 (zeta_sky),
    // air_passive 2 (p0_pa), air_skyhook 4.
    let rms = table(&md, "RMS and comfort per road and model");
    assert_eq!(rms.len(), 4 * 9, "4 roads x 9 configurations");
    for row in &rms {
        assert_eq!(row[3], count(&row[0], &row[1], &row[2]), "{row:?}");
        for (k, metric) in quarter_sweep_report::REPORT_METRICS.iter().enumerate() {
            close(
                &row[4 + k],
                stats(&row[0], &row[1], &row[2], metric),
                &format!("{} {} {} {metric}", row[0], row[1], row[2]),
            );
        }
    }
    // The random road's replicates give a spread in every metric column (issue 17).
    let random: Vec<&Vec<String>> = rms.iter().filter(|r| r[0] == "iso8608 C").collect();
    assert_eq!(random.len(), 9);
    for row in random {
        for c in &row[4..4 + quarter_sweep_report::REPORT_METRICS.len()] {
            assert!(c.contains(" ± "), "{row:?}");
        }
    }
    let holding = table(&md, "Road holding per road and model");
    assert_eq!(holding.len(), 4 * 9, "4 roads x 9 configurations");
    for row in &holding {
        for (k, metric) in quarter_sweep_report::ROAD_HOLDING_METRICS
            .iter()
            .enumerate()
        {
            close(
                &row[4 + k],
                stats(&row[0], &row[1], &row[2], metric),
                &format!("{} {} {} {metric}", row[0], row[1], row[2]),
            );
        }
    }
    let step = table(&md, "Step response");
    assert_eq!(step.len(), 9);
    let step_metrics = [
        "delay_time_s",
        "rise_time_s",
        "rise_time_10_90_s",
        "peak_time_s",
        "overshoot_pct",
        "settling_time_s",
    ];
    for row in &step {
        for (k, metric) in step_metrics.iter().enumerate() {
            close(
                &row[3 + k],
                stats("step", &row[0], &row[1], metric),
                &format!("step {} {} {metric}", row[0], row[1]),
            );
        }
    }
    // Improvements: 100 (base - model) / base run by run against the baseline's run on
    // the same replicate, then the mean; one decimal.
    let imp = table(&md, "Improvement relative to linear_passive");
    assert_eq!(imp.len(), 4 * 8);
    let acc = floats("rms_acc_m_s2");
    let replicate: Vec<Option<u32>> = b
        .column_by_name("replicate")
        .unwrap()
        .as_primitive::<arrow_array::types::UInt32Type>()
        .iter()
        .collect();
    for row in &imp {
        let base = select(&row[0], "linear_passive", "-", true);
        let pairs: Vec<f64> = select(&row[0], &row[1], &row[2], true)
            .into_iter()
            .map(|r| {
                let b0 = base
                    .iter()
                    .find(|&&q| replicate[q] == replicate[r])
                    .map(|&q| acc[q].unwrap())
                    .unwrap();
                100.0 * (b0 - acc[r].unwrap()) / b0
            })
            .collect();
        let (want, want_sd) = mean_and_sd(&pairs).unwrap();
        assert_eq!(row[3], count(&row[0], &row[1], &row[2]), "{row:?}");
        // `+12.3 ± 1.4 %`: one decimal each, the sd of the run-by-run values.
        let text = row[4].trim_end_matches(" %");
        let (got, got_sd) = match text.split_once(" ± ") {
            Some((m, s)) => (m.parse::<f64>().unwrap(), Some(s.parse::<f64>().unwrap())),
            None => (text.parse().unwrap(), None),
        };
        assert!((got - want).abs() <= 0.051, "{row:?}: {got} vs {want}");
        match (got_sd, want_sd) {
            (Some(g), Some(w)) => assert!((g - w).abs() <= 0.051, "{row:?}: sd {g} vs {w}"),
            (None, None) => {}
            (g, w) => panic!("{row:?}: sd {g:?} vs {w:?}"),
        }
    }
    // The best configuration per road and model is the RMS table's lowest rms_acc; with
    // two values per axis no optimum is called "on the edge".
    let best = table(&md, "Best configuration per road and model");
    assert_eq!(
        best.len(),
        4 * 3,
        "4 roads x the 3 models with several configurations"
    );
    for row in &best {
        let lowest = rms
            .iter()
            .filter(|r| r[0] == row[0] && r[1] == row[1])
            .min_by(|a, b| {
                let mean = |c: &str| c.split(" ± ").next().unwrap().parse::<f64>().unwrap();
                let (x, y) = (mean(&a[4]), mean(&b[4]));
                x.total_cmp(&y)
            })
            .unwrap();
        assert_eq!((&row[2], &row[4]), (&lowest[2], &lowest[4]), "{row:?}");
        assert_eq!(row[5], "no", "{row:?}");
    }
    // Figures it links exist; the spec is included.
    for line in md.lines().filter(|l| l.starts_with("![")) {
        let file = line.split("](").nth(1).unwrap().trim_end_matches(')');
        let meta = std::fs::metadata(crate::util::report_of(&out).join(file))
            .unwrap_or_else(|_| panic!("{file}"));
        assert!(meta.len() > 8_000, "{file}");
    }
    assert!(
        md.contains("timeseries_step.png")
            && md.contains("improvement.png")
            && md.contains("pareto.png")
    );
    assert!(md.contains("```yaml\n# Tiny sweep for CI"));
    // The directory still reads as the sweep: no new file, the report beside it in
    // `DIR.report/`.
    assert_eq!(crate::util::parquet_files(&out), ["results.parquet"]);
    assert!(crate::util::report_of(&out)
        .join("figures/pareto.png")
        .exists());
}

/// Each of the heat map's 2 x 2 cells (air_skyhook's ok runs at one p0_pa and zeta_sky:
/// 2 replicates and 3 deterministic roads) writes `±sd` of its runs' rms_acc, the sd
/// computed here from the Parquet file; the title says so (issue 17).
pub(super) fn heat_map_cells_carry_their_spread(out: &Path, svg: &str) {
    assert!(svg.contains("mean ±sd of the ok runs per cell"), "title");
    let (batches, _) = read_parquet(&out.join("results.parquet"));
    let b = crate::util::concat(&batches);
    let floats = |name: &str| -> Vec<Option<f64>> {
        b.column_by_name(name)
            .unwrap()
            .as_primitive::<Float64Type>()
            .iter()
            .collect()
    };
    let (model, status) = (
        arrow_cast(b.column_by_name("model").unwrap()),
        arrow_cast(b.column_by_name("status").unwrap()),
    );
    let (p0, zeta, acc) = (floats("p0_pa"), floats("zeta_sky"), floats("rms_acc_m_s2"));
    let mut want = Vec::new();
    for p in [6e5, 8e5] {
        for z in [0.3, 1.0] {
            let xs: Vec<f64> = (0..b.num_rows())
                .filter(|&r| {
                    model[r].as_deref() == Some("air_skyhook")
                        && status[r].as_deref() == Some("ok")
                        && p0[r] == Some(p)
                        && zeta[r] == Some(z)
                })
                .map(|r| acc[r].unwrap())
                .collect();
            assert_eq!(xs.len(), 5, "p0 {p} zeta {z}");
            want.push(mean_and_sd(&xs).unwrap().1.unwrap());
        }
    }
    let doc = roxmltree::Document::parse(svg).unwrap();
    let mut got: Vec<f64> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .filter_map(|t| t.trim().strip_prefix('±'))
        .map(|v| v.parse().unwrap())
        .collect();
    got.sort_by(f64::total_cmp);
    want.sort_by(f64::total_cmp);
    assert_eq!(got.len(), 4, "one ±sd a cell: {got:?}");
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= 0.05 * w, "cell sd {g} vs Parquet {w}");
    }
}

/// A mean and, for 2 or more values, the sample standard deviation.
type MeanSd = (f64, Option<f64>);

fn mean_and_sd(xs: &[f64]) -> Option<MeanSd> {
    if xs.is_empty() {
        return None;
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let sd = (xs.len() > 1)
        .then(|| (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt());
    Some((m, sd))
}

fn arrow_cast(a: &arrow_array::ArrayRef) -> Vec<Option<String>> {
    let d = a.as_dictionary::<arrow_array::types::Int32Type>();
    let values = d.values().as_string::<i32>();
    (0..d.len())
        .map(|i| d.key(i).map(|k| values.value(k).to_string()))
        .collect()
}

#[test]
fn report_reads_a_sharded_directory_as_the_whole_sweep() {
    let scratch = Scratch::new();
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/smoke.yaml");
    let full = scratch.path().join("full");
    let sharded = scratch.path().join("sharded");
    run_ok(&spec, &full, &[]);
    for k in 1..=3 {
        run_ok(&spec, &sharded, &["--shard", &format!("{k}/3")]);
    }
    for d in [&full, &sharded] {
        let o = sweep(["report", d.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let read =
        |d: &Path| std::fs::read_to_string(crate::util::report_of(d).join("report.md")).unwrap();
    let (a, b) = (read(&full), read(&sharded));
    // Same tables and figures; only the directory named in the header differs.
    let body = |s: &str| s.lines().skip(3).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&a), body(&b));
    assert!(crate::util::report_of(&sharded)
        .join("figures/timeseries_step.png")
        .exists());
}

/// An optimum on the grid's edge is said: on a class C road the softest of three
/// pressures (0.5 MPa) rides best, at the grid's smallest value (whichever wins, the
/// flag follows the winner's place in the grid).
#[test]
fn the_best_configuration_on_the_grid_edge_is_flagged() {
    let scratch = Scratch::new();
    let spec = scratch.spec(
        "edge.yaml",
        "simulation: {dt_s: 0.001, duration_s: 4.0, warmup_s: 1.0}\nmodels: [air_passive]\nair_spring: {p0_pa: [0.5e6, 0.7e6, 0.9e6]}\nroads: [iso8608: {class: C, speed_mps: 20}]\n",
    );
    let out = scratch.path().join("edge");
    run_ok(&spec, &out, &[]);
    let o = sweep(["report", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(crate::util::report_of(&out).join("report.md")).unwrap();
    let rms = table(&md, "RMS and comfort per road and model");
    let best = table(&md, "Best configuration per road and model");
    assert_eq!(best.len(), 1);
    let values: Vec<f64> = rms.iter().map(|r| r[4].parse().unwrap()).collect();
    let i = (0..3)
        .min_by(|&a, &b| values[a].total_cmp(&values[b]))
        .unwrap();
    assert_eq!(best[0][2], rms[i][2]);
    let want = match i {
        0 => "yes: p0_pa at its smallest",
        2 => "yes: p0_pa at its largest",
        _ => "no",
    };
    assert_eq!(best[0][5], want, "{best:?}");
}

/// A swept word parameter is a configuration too: the two tire laws are two rows, and
/// the improvement pairs each law with the baseline's run of the same law.
#[test]
fn the_report_splits_rows_by_the_tire_law() {
    let scratch = Scratch::new();
    let spec = scratch.spec(
        "contact.yaml",
        "simulation: {dt_s: 0.001, duration_s: 2.0, warmup_s: 0.5}\nmodels: [linear_passive, linear_skyhook]\ntire: {contact: [unilateral, bilateral]}\nroads: [sine: {amplitude_m: 0.02, frequency_hz: 1.5}]\n",
    );
    let out = scratch.path().join("contact");
    run_ok(&spec, &out, &[]);
    let o = sweep(["report", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(crate::util::report_of(&out).join("report.md")).unwrap();
    let rms = table(&md, "RMS and comfort per road and model");
    let configs: Vec<&str> = rms.iter().map(|r| r[2].as_str()).collect();
    assert_eq!(
        configs,
        [
            "contact=unilateral",
            "contact=bilateral",
            "contact=unilateral",
            "contact=bilateral"
        ]
    );
    let imp = table(&md, "Improvement relative to linear_passive");
    assert_eq!(imp.len(), 2);
    assert!(imp.iter().all(|r| r[3] != "-"), "{imp:?}");
}
