//! `sweep plot` and `sweep report` on a real sweep's output.

use crate::util::{read_parquet, run_ok, sweep, Scratch};
use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use arrow_array::Array;
use std::path::{Path, PathBuf};

mod report;

use report::heat_map_cells_carry_their_spread;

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
