//! `sweep plot` and `sweep report` on a real sweep's output.

use crate::util::{read_parquet, run_ok, sweep, Scratch};
use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use arrow_array::Array;
use std::path::{Path, PathBuf};

/// The smoke sweep (every model and road kind, swept p0 and zeta, one recorded run).
fn smoke(scratch: &Scratch) -> PathBuf {
    let out = scratch.path().join("out");
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/smoke.yaml");
    run_ok(&spec, &out, &["--threads", "2"]);
    out
}

fn plot_ok(dir: &Path, kind: &str, args: &[&str], file: &Path) {
    let mut all = vec![
        "plot".to_string(),
        dir.display().to_string(),
        kind.to_string(),
    ];
    all.extend(args.iter().map(|s| s.to_string()));
    all.extend(["--out".into(), file.display().to_string()]);
    all.extend([
        "--width".into(),
        "640".into(),
        "--height".into(),
        "480".into(),
    ]);
    let o = sweep(&all);
    assert!(
        o.status.success(),
        "sweep {all:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

const KINDS: [(&str, &[&str]); 5] = [
    (
        "heatmap",
        &[
            "--metric",
            "rms_acc_m_s2",
            "--x",
            "p0_pa",
            "--y",
            "zeta_sky",
            "--filter",
            "model=air_skyhook",
        ],
    ),
    (
        "line",
        &[
            "--metric",
            "rms_tire_force_n",
            "--x",
            "zeta_sky",
            "--by",
            "model",
        ],
    ),
    ("timeseries", &["--road", "step"]),
    (
        "improvement",
        &["--metric", "rms_acc_m_s2", "--metric", "rms_tire_force_n"],
    ),
    ("pareto", &[]),
];

/// A straight segment of an SVG figure: a `<polyline>` of two points (whole pixels).
struct Line2 {
    stroke: String,
    width: String,
    a: (i64, i64),
    b: (i64, i64),
}

/// Every two-point `<polyline>` of `svg`: tick marks, axis lines, whiskers.
fn two_point_lines(svg: &str) -> Vec<Line2> {
    polylines(svg)
        .into_iter()
        .filter_map(|(stroke, width, pts)| {
            let [a, b] = pts[..] else { return None };
            let int = |p: (f64, f64)| (p.0 as i64, p.1 as i64);
            Some(Line2 {
                stroke,
                width,
                a: int(a),
                b: int(b),
            })
        })
        .collect()
}

/// An SVG polyline: its stroke, its stroke width and its points.
type Polyline = (String, String, Vec<(f64, f64)>);

/// Every SVG polyline.
fn polylines(svg: &str) -> Vec<Polyline> {
    let doc = roxmltree::Document::parse(svg).expect("valid SVG");
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter_map(|n| {
            let pts = n
                .attribute("points")?
                .split_whitespace()
                .filter_map(|q| {
                    let (x, y) = q.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            let attr = |k: &str| n.attribute(k).unwrap_or("").to_string();
            Some((attr("stroke"), attr("stroke-width"), pts))
        })
        .collect()
}

#[test]
fn every_plot_kind_renders_png_of_the_requested_size_and_valid_svg() {
    let scratch = Scratch::new();
    let out = smoke(&scratch);
    for (kind, args) in KINDS {
        let png = scratch.path().join(format!("{kind}.png"));
        plot_ok(&out, kind, args, &png);
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(png_size(&bytes), (640, 480), "{kind}");
        // Not blank: a drawn figure compresses to well over a white canvas.
        assert!(bytes.len() > 8_000, "{kind}: {} bytes", bytes.len());

        let svg = scratch.path().join(format!("{kind}.svg"));
        plot_ok(&out, kind, args, &svg);
        let text = std::fs::read_to_string(&svg).unwrap();
        if kind == "heatmap" {
            // Ticks sit on the swept values: p0_pa 6e5 and 8e5, zeta_sky 0.3 and 1.
            let squeezed: String = text.split_whitespace().collect();
            for v in [">6e5<", ">8e5<", ">0.3<", ">1<"] {
                assert!(squeezed.contains(v), "{kind}: no tick {v}");
            }
            // ... and nowhere else (a "nice" axis would label 7e5 and 0.8).
            for v in [">7e5<", ">0.8<"] {
                assert!(
                    !squeezed.contains(v),
                    "{kind}: a tick {v} off the swept values"
                );
            }
            heat_map_cells_carry_their_spread(&out, &text);
        }
        if kind == "improvement" {
            // Two metrics' names do not fit under 4 panels of 640 px: numbers and a key.
            assert!(
                text.contains(
                    "bars: 1 rms_acc (m/s^2), 2 rms_tire_force (N); whiskers: ±1 sd over the bar"
                ),
                "{kind}"
            );
            // The bars say how many runs they hold (smoke: 2/2 to 8/8).
            assert!(text.contains("n_ok/n 2/2 to 8/8 runs a bar"), "{kind}");
            // ... and their spread: every bar of smoke holds 2 or more runs, so each of
            // the 3 models x 2 metrics x 4 roads has a whisker, a vertical black stem
            // (not 5 px long like the y ticks, nor spanning the panel like an axis).
            let stems = two_point_lines(&text)
                .iter()
                .filter(|l| l.stroke == "#000000" && l.a.0 == l.b.0)
                .map(|l| (l.b.1 - l.a.1).abs())
                .filter(|dy| *dy != 5 && *dy < 250)
                .count();
            // The x axes' 5 tick marks a panel make 20 of them (what a figure without
            // whiskers has); the stems add 24, less any shorter than a pixel.
            assert!(stems >= 20 + 20, "{kind}: {stems} vertical lines");
        }
        if kind == "pareto" {
            // The front points of the random road (2 replicates each) carry whiskers of
            // +-1 sd in x and y: black 1-px segments that are neither the 5 px tick
            // marks nor one of the 8 axis lines of the 4 panels.
            assert!(
                text.contains("whiskers ±1 sd over its runs"),
                "{kind}: the legend says what the whiskers are"
            );
            let long_segments = two_point_lines(&text)
                .iter()
                .filter(|l| l.stroke == "#000000" && l.width == "1")
                .filter(|l| (l.b.0 - l.a.0).abs() + (l.b.1 - l.a.1).abs() != 5)
                .count();
            assert!(long_segments >= 8 + 4, "{kind}: {long_segments} segments");
        }
        if kind == "line" {
            // Each point averages two pressures and two replicates: the title says mean.
            assert!(
                text.contains(
                    "mean rms_tire_force (N) by model (±1 sd; n_ok/n 5/5 to 10/10 runs per point)"
                ),
                "{kind}"
            );
            // Each of the 2 models x 2 zeta_sky points has a whisker: a vertical 1-px
            // segment in its line's colour (the tick marks are black).
            let whiskers = two_point_lines(&text)
                .iter()
                .filter(|l| l.stroke != "#000000" && l.width == "1" && l.a.0 == l.b.0)
                .count();
            assert_eq!(whiskers, 4, "{kind}: whiskers");
        }
        let doc = roxmltree::Document::parse(&text)
            .unwrap_or_else(|e| panic!("{kind}: invalid SVG: {e}"));
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        assert_eq!(root.attribute("width"), Some("640"));
        assert!(
            root.descendants()
                .filter(|n| n.has_tag_name("text"))
                .count()
                > 5,
            "{kind}: axis labels and titles are text"
        );
    }
    // The Pareto plot writes its non-dominated set beside the figure.
    let csv = std::fs::read_to_string(scratch.path().join("pareto.csv")).unwrap();
    assert!(csv.starts_with(
        "run_id,runs,replicates,model,road,p0_pa,zeta_sky,rms_acc_m_s2,rms_tire_force_n"
    ));
    // A random road's point is the mean of its replicates, and says which.
    assert!(
        csv.lines()
            .any(|l| l.contains(",2,0;1,") && l.contains("iso8608 C")),
        "{csv}"
    );
    assert!(csv.lines().count() >= 2);
    // One front per road: a step and a random road are not one front (issue 17).
    for road in ["step", "bump", "sine", "iso8608 C"] {
        assert!(
            csv.lines()
                .skip(1)
                .any(|l| l.split(',').nth(4) == Some(road)),
            "no front row for {road}:\n{csv}"
        );
    }
    // Nothing left behind but the figures, their table and the output directory.
    for e in std::fs::read_dir(scratch.path()).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.contains("partial"), "leftover {name}");
    }
}

/// `--t-range` zooms a time history (the title says the window); a bad range is named.
#[test]
fn time_histories_zoom_on_a_window() {
    let scratch = Scratch::new();
    let out = smoke(&scratch);
    let fig = scratch.path().join("zoom.svg");
    let run = |range: &str| {
        sweep([
            "plot",
            out.to_str().unwrap(),
            "timeseries",
            "--t-range",
            range,
            "--out",
            fig.to_str().unwrap(),
        ])
    };
    let o = run("0.5,1.5");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(&fig).unwrap();
    assert!(svg.contains("t = 0.5..1.5 s"), "the title names the window");
    let o = run("event");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read_to_string(&fig)
        .unwrap()
        .contains("(the event)"));
    for (bad, says) in [
        ("2,1", "START < END"),
        ("a,b", "expected START,END"),
        ("50,60", "span"),
    ] {
        let o = run(bad);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{bad}: {err}");
    }
}

#[test]
fn bad_plot_requests_name_what_is_available() {
    let scratch = Scratch::new();
    let out = smoke(&scratch);
    let run = |args: &[&str]| {
        let mut all = vec!["plot".to_string(), out.display().to_string()];
        all.extend(args.iter().map(|s| s.to_string()));
        all.extend([
            "--out".into(),
            scratch.path().join("x.png").display().to_string(),
        ]);
        let o = sweep(&all);
        assert!(!o.status.success(), "{args:?} should fail");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = run(&[
        "heatmap", "--metric", "rms_acc", "--x", "p0_pa", "--y", "zeta_sky",
    ]);
    assert!(
        e.contains("no numeric column \"rms_acc\"") && e.contains("rms_acc_m_s2"),
        "{e}"
    );
    let e = run(&[
        "heatmap",
        "--metric",
        "rms_acc_m_s2",
        "--x",
        "p0_pa",
        "--y",
        "damping_n_s_per_m",
    ]);
    assert!(e.contains("swept axes: p0_pa, zeta_sky"), "{e}");
    let e = run(&[
        "line",
        "--metric",
        "rms_acc_m_s2",
        "--x",
        "zeta_sky",
        "--by",
        "colour",
    ]);
    assert!(
        e.contains("no string column \"colour\"") && e.contains("model"),
        "{e}"
    );
    let e = run(&["heatmap", "--x", "p0_pa", "--y", "zeta_sky"]);
    assert!(e.contains("--metric"), "{e}");
    let empty = scratch.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let o = sweep(["plot", empty.to_str().unwrap(), "pareto"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds no results*.parquet"));
}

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
fn heat_map_cells_carry_their_spread(out: &Path, svg: &str) {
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

/// Polylines of many points (the stiffness figure's curves): stroke, width and points.
fn long_polyline_strokes(svg: &str) -> Vec<Polyline> {
    polylines(svg)
        .into_iter()
        .filter(|(_, _, pts)| pts.len() >= 100)
        .collect()
}

/// The points of [`long_polyline_strokes`].
fn long_polylines(svg: &str) -> Vec<Vec<(f64, f64)>> {
    long_polyline_strokes(svg)
        .into_iter()
        .map(|(_, _, pts)| pts)
        .collect()
}

/// `sweep run` of `spec` (YAML text), then its stiffness figure as SVG text.
fn stiffness_svg(scratch: &Scratch, spec: &[u8]) -> String {
    let spec = scratch.spec("orifices.yaml", spec);
    let out = scratch.path().join("out");
    run_ok(&spec, &out, &[]);
    let file = scratch.path().join("k.svg");
    plot_ok(&out, "stiffness", &[], &file);
    std::fs::read_to_string(&file).unwrap()
}

#[test]
fn the_stiffness_figure_draws_one_curve_per_orifice_in_two_panels() {
    let scratch = Scratch::new();
    let svg = stiffness_svg(
        &scratch,
        b"simulation: {duration_s: 2.0, warmup_s: 0.5}\n\
          air_spring: {orifice_diameter_m: [0, 0.005, 0.02], v0_m3: 0.05}\n\
          models: [air2_passive, air_passive]\n\
          roads:\n  - sine: {amplitude_m: 0.01, frequency_hz: 1.5}\n",
    );
    let curves = long_polylines(&svg);
    // Three orifices (closed, 5 mm, 20 mm) in the |K| panel and in the loss panel.
    assert_eq!(curves.len(), 6, "{} long polylines", curves.len());
    assert!(
        svg.contains("closed (bag alone)")
            && svg.contains("orifice 5 mm")
            && svg.contains("orifice 20 mm")
    );
    // The closed valve's |K| is flat (the bag alone at every frequency) and lossless (its
    // loss line flat too); an open one rises with frequency (SVG y grows downward).
    let flat = |c: &Vec<(f64, f64)>| c.iter().all(|p| (p.1 - c[0].1).abs() < 1.0);
    assert!(
        flat(&curves[0]) && flat(&curves[3]),
        "the closed valve's curves are flat"
    );
    let (first, last) = (curves[1][0].1, curves[1].last().unwrap().1);
    assert!(
        last < first - 10.0,
        "an open orifice stiffens with frequency: {first} -> {last}"
    );
    // A sweep without air2 runs is refused with the reason.
    let other = Scratch::new();
    let smoke_out = smoke(&other);
    let o = sweep(&[
        "plot".to_string(),
        smoke_out.display().to_string(),
        "stiffness".into(),
        "--out".into(),
        scratch.path().join("x.svg").display().to_string(),
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("no air2 runs"), "{e}");
}

/// Ten curves in one figure get ten colours (the palette repeated after eight before):
/// the stiffness figure of ten orifices.
#[test]
fn ten_lines_get_ten_colours() {
    let scratch = Scratch::new();
    let svg = stiffness_svg(
        &scratch,
        b"simulation: {duration_s: 1.0, warmup_s: 0.2}\n\
          air_spring: {orifice_diameter_m: {start: 0.0, stop: 0.018, steps: 10}}\n\
          models: [air2_passive]\n\
          roads:\n  - sine: {amplitude_m: 0.01, frequency_hz: 1.5}\n",
    );
    let curves: Vec<String> = long_polyline_strokes(&svg)
        .into_iter()
        .map(|(stroke, _, _)| stroke)
        .collect();
    assert_eq!(curves.len(), 20, "ten orifices in two panels");
    let mut colours = curves.clone();
    colours.sort();
    colours.dedup();
    assert_eq!(colours.len(), 10, "{colours:?}");
}
