//! The five plot kinds, drawn with plotters to PNG or SVG (by the file's extension) with
//! an embedded DejaVu font, so no system font library is needed.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

use crate::data::{Results, Table};
use crate::ReportError;

/// Registers the embedded font once per process.
fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// `rms_acc_m_s2` -> `rms_acc (m/s^2)`: the unit from the column's suffix.
pub fn label(column: &str) -> String {
    const UNITS: [(&str, &str); 16] = [
        ("_m_s1_75", "m/s^1.75"),
        ("_m_s2", "m/s^2"),
        ("_n_s_per_m", "N s/m"),
        ("_n_per_m", "N/m"),
        ("_m_s", "m/s"),
        ("_mps", "m/s"),
        ("_m3", "m^3"),
        ("_pct", "%"),
        ("_pa", "Pa"),
        ("_kg", "kg"),
        ("_hz", "Hz"),
        ("_m", "m"),
        ("_n", "N"),
        ("_s", "s"),
        ("_m3_per_cycle", "m^3"),
        ("_m2", "m^2"),
    ];
    for (suffix, unit) in UNITS {
        if let Some(stem) = column.strip_suffix(suffix) {
            return format!("{stem} ({unit})");
        }
    }
    column.to_string()
}

/// What to draw.
#[derive(Clone, Debug, PartialEq)]
pub enum PlotKind {
    /// `metric` over two swept axes (mean of the runs per cell), with a colour bar.
    Heatmap {
        /// Colour.
        metric: String,
        /// Horizontal axis.
        x: String,
        /// Vertical axis.
        y: String,
    },
    /// `metric` against one axis, one line per value of `by` (mean of the runs per point).
    Line {
        /// Vertical axis.
        metric: String,
        /// Horizontal axis.
        x: String,
        /// Series column (`model`, `road_class`, ...).
        by: String,
    },
    /// Recorded time series (x_s, a_s, tire force) of one road, one line per run.
    Timeseries {
        /// Road kind to show (`step`, `bump`, `sine`, `iso8608`); the first recorded one
        /// if `None`.
        road: Option<String>,
    },
    /// Percent reduction of each metric relative to `baseline`, grouped by road.
    Improvement {
        /// Baseline model.
        baseline: String,
        /// Metrics to compare.
        metrics: Vec<String>,
    },
    /// rms_acc against rms_tire_force over all ok runs, the non-dominated set highlighted
    /// and written to `<figure stem>.csv`.
    Pareto,
}

/// A plot request.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotRequest {
    /// The kind and its columns.
    pub kind: PlotKind,
    /// `(column, value)` filters applied to the results rows first.
    pub filters: Vec<(String, String)>,
    /// Output file: `.png` or `.svg`.
    pub out: PathBuf,
    /// Size in pixels.
    pub size: (u32, u32),
}

type DrawResult<T> = Result<T, String>;

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Draws `req` from `results`; returns the files written (the figure, and for a Pareto
/// plot its table).
pub fn plot(results: &Results, req: &PlotRequest) -> Result<Vec<PathBuf>, ReportError> {
    fonts();
    let figure = Figure::build(results, req)?;
    let ext = req
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let draw_err = |why: String| ReportError::Draw {
        file: req.out.clone(),
        why,
    };
    if let Some(parent) = req.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| ReportError::Io {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    let tmp = temp_name(&req.out);
    match ext.as_deref() {
        Some("png") => {
            let root = BitMapBackend::new(&tmp, req.size).into_drawing_area();
            figure.draw(&root).map_err(draw_err)?;
            root.present().map_err(|e| draw_err(err(e)))?;
        }
        Some("svg") => {
            let root = SVGBackend::new(&tmp, req.size).into_drawing_area();
            figure.draw(&root).map_err(draw_err)?;
            root.present().map_err(|e| draw_err(err(e)))?;
        }
        _ => {
            return Err(ReportError::BadOutput {
                file: req.out.clone(),
            })
        }
    }
    quarter_sweep_io::publish(&tmp, &req.out)?;
    let mut written = vec![req.out.clone()];
    if let Figure::Pareto { table, .. } = &figure {
        let csv = req.out.with_extension("csv");
        quarter_sweep_io::write_atomic(&csv, table.as_bytes())?;
        written.push(csv);
    }
    Ok(written)
}

/// `dir/.name.partial`: written first, renamed into place.
fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("figure");
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("png");
    path.with_file_name(format!(".{name}.partial.{ext}"))
}

/// Series colours: distinct, readable on white.
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Named polylines: a legend entry and its points.
type Lines = Vec<(String, Vec<(f64, f64)>)>;

/// A figure with its data gathered and checked, ready to draw on any backend.
enum Figure {
    Heatmap {
        title: String,
        x_label: String,
        y_label: String,
        metric_label: String,
        xs: Vec<f64>,
        ys: Vec<f64>,
        /// `cells[j][i]` at `(xs[i], ys[j])`.
        cells: Vec<Vec<Option<f64>>>,
    },
    Line {
        title: String,
        x_label: String,
        y_label: String,
        series: Lines,
    },
    Timeseries {
        title: String,
        /// Per panel: label, and per run: legend and points.
        panels: Vec<(String, Lines)>,
    },
    Improvement {
        title: String,
        metrics: Vec<String>,
        models: Vec<String>,
        /// Per road: name and `values[model][metric]`.
        roads: Vec<(String, Vec<Vec<Option<f64>>>)>,
    },
    Pareto {
        title: String,
        points: Vec<(f64, f64)>,
        front: Vec<(f64, f64)>,
        table: String,
    },
}

/// Rows that pass the filters and have status `ok`.
fn ok_rows(t: &Table, filters: &[(String, String)]) -> Result<Vec<usize>, ReportError> {
    let rows = t.select(filters)?;
    let status = t.str("status")?;
    Ok(rows
        .into_iter()
        .filter(|&r| status[r].as_deref() == Some("ok"))
        .collect())
}

/// Road label of a row: `iso8608 C` for classes, else the road kind.
pub fn road_label(t: &Table, row: usize) -> Result<String, ReportError> {
    let road = t.str("road")?[row].clone().unwrap_or_default();
    let class = t.str("road_class")?[row].clone();
    Ok(match class {
        Some(c) => format!("{road} {c}"),
        None => road,
    })
}

fn check_axis(results: &Results, axis: &str) -> Result<(), ReportError> {
    let swept = results.swept_axes();
    if swept.iter().any(|a| a == axis) {
        Ok(())
    } else {
        Err(ReportError::NotSwept {
            axis: axis.to_string(),
            available: swept,
        })
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn filters_text(filters: &[(String, String)]) -> String {
    if filters.is_empty() {
        String::new()
    } else {
        let f: Vec<String> = filters.iter().map(|(k, v)| format!("{k}={v}")).collect();
        format!(" [{}]", f.join(", "))
    }
}

impl Figure {
    fn build(results: &Results, req: &PlotRequest) -> Result<Self, ReportError> {
        let t = &results.table;
        let ftext = filters_text(&req.filters);
        match &req.kind {
            PlotKind::Heatmap { metric, x, y } => {
                check_axis(results, x)?;
                check_axis(results, y)?;
                let m = t.num(metric)?;
                let (xv, yv) = (t.num(x)?, t.num(y)?);
                let rows = ok_rows(t, &req.filters)?;
                let xs = t.distinct_num(x, &rows)?;
                let ys = t.distinct_num(y, &rows)?;
                let mut acc = vec![vec![Vec::new(); xs.len()]; ys.len()];
                for &r in &rows {
                    if let (Some(a), Some(b), Some(v)) = (xv[r], yv[r], m[r]) {
                        let i = xs.iter().position(|&q| q == a).expect("distinct");
                        let j = ys.iter().position(|&q| q == b).expect("distinct");
                        acc[j][i].push(v);
                    }
                }
                let per_cell = acc.iter().flatten().map(Vec::len).max().unwrap_or(0);
                if per_cell == 0 {
                    return Err(ReportError::NoData {
                        what: format!("{metric} over {x} x {y}{ftext}"),
                    });
                }
                let cells = acc
                    .iter()
                    .map(|row| {
                        row.iter()
                            .map(|v| (!v.is_empty()).then(|| mean(v)))
                            .collect()
                    })
                    .collect();
                let note = if per_cell > 1 {
                    format!(", mean of up to {per_cell} runs per cell")
                } else {
                    String::new()
                };
                Ok(Figure::Heatmap {
                    title: format!("{}{ftext}{note}", label(metric)),
                    x_label: label(x),
                    y_label: label(y),
                    metric_label: label(metric),
                    xs,
                    ys,
                    cells,
                })
            }
            PlotKind::Line { metric, x, by } => {
                check_axis(results, x)?;
                let m = t.num(metric)?;
                let xv = t.num(x)?;
                let groups = t.str(by)?;
                let rows = ok_rows(t, &req.filters)?;
                let names = t.distinct_str(by, &rows)?;
                let xs = t.distinct_num(x, &rows)?;
                let mut series = Vec::new();
                for name in names {
                    let mut pts = Vec::new();
                    for &xq in &xs {
                        let v: Vec<f64> = rows
                            .iter()
                            .filter(|&&r| {
                                groups[r].as_deref() == Some(name.as_str()) && xv[r] == Some(xq)
                            })
                            .filter_map(|&r| m[r])
                            .collect();
                        if !v.is_empty() {
                            pts.push((xq, mean(&v)));
                        }
                    }
                    if !pts.is_empty() {
                        series.push((name, pts));
                    }
                }
                if series.is_empty() {
                    return Err(ReportError::NoData {
                        what: format!("{metric} against {x}{ftext}"),
                    });
                }
                Ok(Figure::Line {
                    title: format!("{} by {by}{ftext}", label(metric)),
                    x_label: label(x),
                    y_label: label(metric),
                    series,
                })
            }
            PlotKind::Timeseries { road } => {
                let ts = results.timeseries.as_ref().ok_or_else(|| ReportError::NoData {
                    what: format!(
                        "time series: {} has no timeseries.parquet (add a `record` filter to the spec)",
                        results.dir.display()
                    ),
                })?;
                let ids = t.num("run_id")?;
                let models = t.str("model")?;
                let mut run_road = std::collections::BTreeMap::new();
                for r in t.select(&req.filters)? {
                    if let Some(id) = ids[r] {
                        run_road.insert(
                            id as u64,
                            (
                                models[r].clone().unwrap_or_default(),
                                road_label(t, r)?,
                                t.str("road")?[r].clone().unwrap_or_default(),
                            ),
                        );
                    }
                }
                let ts_id = ts.num("run_id")?;
                let mut recorded: Vec<u64> = Vec::new();
                for v in ts_id.iter().flatten() {
                    let id = *v as u64;
                    if recorded.last() != Some(&id) && !recorded.contains(&id) {
                        recorded.push(id);
                    }
                }
                let roads_recorded: Vec<String> = recorded
                    .iter()
                    .filter_map(|id| run_road.get(id).map(|x| x.2.clone()))
                    .fold(Vec::new(), |mut acc, r| {
                        if !acc.contains(&r) {
                            acc.push(r);
                        }
                        acc
                    });
                let want = match road {
                    Some(r) => {
                        if !roads_recorded.contains(r) {
                            return Err(ReportError::NoData {
                                what: format!(
                                    "time series of road {r}; recorded roads: {}",
                                    roads_recorded.join(", ")
                                ),
                            });
                        }
                        r.clone()
                    }
                    None => roads_recorded
                        .first()
                        .cloned()
                        .ok_or_else(|| ReportError::NoData {
                            what: "time series: no recorded run matches the filters".into(),
                        })?,
                };
                let runs: Vec<u64> = recorded
                    .iter()
                    .copied()
                    .filter(|id| run_road.get(id).is_some_and(|x| x.2 == want))
                    .collect();
                let t_s = ts.num("t_s")?;
                let mut panels = Vec::new();
                let mut road_name = want.clone();
                for col in ["x_s_m", "a_s_m_s2", "tire_force_n"] {
                    let v = ts.num(col)?;
                    let mut lines = Vec::new();
                    for id in &runs {
                        let (model, rl, _) = &run_road[id];
                        road_name = rl.clone();
                        let pts: Vec<(f64, f64)> = (0..ts.rows)
                            .filter(|&i| ts_id[i] == Some(*id as f64))
                            .filter_map(|i| Some((t_s[i]?, v[i]?)))
                            .collect();
                        lines.push((format!("{model} (run {id})"), pts));
                    }
                    panels.push((label(col), lines));
                }
                Ok(Figure::Timeseries {
                    title: format!("Time histories, {road_name} road{ftext}"),
                    panels,
                })
            }
            PlotKind::Improvement { baseline, metrics } => {
                for m in metrics {
                    t.num(m)?;
                }
                let rows = ok_rows(t, &req.filters)?;
                let models_col = t.str("model")?;
                let models = t.distinct_str("model", &rows)?;
                if !models.contains(baseline) {
                    return Err(ReportError::NoData {
                        what: format!(
                            "baseline model {baseline}; models with ok runs: {}",
                            models.join(", ")
                        ),
                    });
                }
                let others: Vec<String> = models.into_iter().filter(|m| m != baseline).collect();
                let mut road_names: Vec<String> = Vec::new();
                for &r in &rows {
                    let l = road_label(t, r)?;
                    if !road_names.contains(&l) {
                        road_names.push(l);
                    }
                }
                let mut roads = Vec::new();
                for road in &road_names {
                    let in_road: Vec<usize> = rows
                        .iter()
                        .copied()
                        .filter(|&r| road_label(t, r).is_ok_and(|l| &l == road))
                        .collect();
                    let mean_of = |model: &str, metric: &str| -> Option<f64> {
                        let v = t.num(metric).ok()?;
                        let xs: Vec<f64> = in_road
                            .iter()
                            .filter(|&&r| models_col[r].as_deref() == Some(model))
                            .filter_map(|&r| v[r])
                            .collect();
                        (!xs.is_empty()).then(|| mean(&xs))
                    };
                    let values = others
                        .iter()
                        .map(|model| {
                            metrics
                                .iter()
                                .map(|metric| {
                                    let base = mean_of(baseline, metric)?;
                                    let v = mean_of(model, metric)?;
                                    (base != 0.0).then(|| 100.0 * (base - v) / base)
                                })
                                .collect()
                        })
                        .collect();
                    roads.push((road.clone(), values));
                }
                Ok(Figure::Improvement {
                    title: format!(
                        "Reduction relative to {baseline} (%), positive is better{ftext}"
                    ),
                    metrics: metrics.iter().map(|m| label(m)).collect(),
                    models: others,
                    roads,
                })
            }
            PlotKind::Pareto => {
                let (xc, yc) = ("rms_acc_m_s2", "rms_tire_force_n");
                let (xv, yv) = (t.num(xc)?, t.num(yc)?);
                let rows = ok_rows(t, &req.filters)?;
                let pts: Vec<(usize, f64, f64)> = rows
                    .iter()
                    .filter_map(|&r| Some((r, xv[r]?, yv[r]?)))
                    .collect();
                if pts.is_empty() {
                    return Err(ReportError::NoData {
                        what: format!("Pareto front: no ok run{ftext}"),
                    });
                }
                let front_rows = pareto_front(&pts);
                let mut table = String::from("run_id,model,road");
                let axes = results.swept_axes();
                for a in &axes {
                    table.push(',');
                    table.push_str(a);
                }
                table.push_str(&format!(",{xc},{yc}\n"));
                let ids = t.num("run_id")?;
                let models = t.str("model")?;
                for &(r, x, y) in &front_rows {
                    table.push_str(&format!(
                        "{},{},{}",
                        ids[r].map(|v| v as u64).unwrap_or_default(),
                        models[r].clone().unwrap_or_default(),
                        road_label(t, r)?
                    ));
                    for a in &axes {
                        table.push(',');
                        table.push_str(&t.columns[a].text(r));
                    }
                    table.push_str(&format!(",{x},{y}\n"));
                }
                Ok(Figure::Pareto {
                    title: format!(
                        "Comfort vs road holding: {} ok runs, {} non-dominated{ftext}",
                        pts.len(),
                        front_rows.len()
                    ),
                    points: pts.iter().map(|p| (p.1, p.2)).collect(),
                    front: front_rows.iter().map(|p| (p.1, p.2)).collect(),
                    table,
                })
            }
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<()> {
        root.fill(&WHITE).map_err(err)?;
        match self {
            Figure::Heatmap {
                title,
                x_label,
                y_label,
                metric_label,
                xs,
                ys,
                cells,
            } => draw_heatmap(root, title, x_label, y_label, metric_label, xs, ys, cells),
            Figure::Line {
                title,
                x_label,
                y_label,
                series,
            } => {
                let (x0, x1) = bounds(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)));
                let (y0, y1) = bounds(series.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
                let mut chart = ChartBuilder::on(root)
                    .caption(title, ("sans-serif", 22))
                    .margin(15)
                    .x_label_area_size(50)
                    .y_label_area_size(80)
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc(x_label)
                    .y_desc(y_label)
                    .x_labels(8)
                    .x_label_formatter(&tick)
                    .y_label_formatter(&tick)
                    .label_style(("sans-serif", 15))
                    .draw()
                    .map_err(err)?;
                draw_lines(&mut chart, series, true)
            }
            Figure::Timeseries { title, panels } => {
                let (top, rest) = root.split_vertically(40);
                top.titled(title, ("sans-serif", 22)).map_err(err)?;
                let areas = rest.split_evenly((panels.len(), 1));
                for (area, (y_label, lines)) in areas.iter().zip(panels) {
                    let (x0, x1) = bounds(lines.iter().flat_map(|l| l.1.iter().map(|p| p.0)));
                    let (y0, y1) = bounds(lines.iter().flat_map(|l| l.1.iter().map(|p| p.1)));
                    let mut chart = ChartBuilder::on(area)
                        .margin(10)
                        .x_label_area_size(40)
                        .y_label_area_size(80)
                        .build_cartesian_2d(x0..x1, y0..y1)
                        .map_err(err)?;
                    chart
                        .configure_mesh()
                        .x_desc("t (s)")
                        .y_desc(y_label)
                        .x_label_formatter(&tick)
                        .y_label_formatter(&tick)
                        .label_style(("sans-serif", 14))
                        .draw()
                        .map_err(err)?;
                    draw_lines(&mut chart, lines, false)?;
                }
                Ok(())
            }
            Figure::Improvement {
                title,
                metrics,
                models,
                roads,
            } => {
                let (top, rest) = root.split_vertically(70);
                let top = top.titled(title, ("sans-serif", 20)).map_err(err)?;
                // One legend for all panels, in a row under the title.
                let font = ("sans-serif", 15).into_font();
                let mut x = 20;
                for (k, model) in models.iter().enumerate() {
                    let c = colour(k + 1);
                    top.draw(&Rectangle::new([(x, 8), (x + 16, 22)], c.filled()))
                        .map_err(err)?;
                    top.draw(&Text::new(model.clone(), (x + 22, 7), font.clone()))
                        .map_err(err)?;
                    x += 40 + 9 * model.len() as i32;
                }
                let areas = rest.split_evenly((1, roads.len().max(1)));
                let n_m = metrics.len();
                for (area, (road, values)) in areas.iter().zip(roads) {
                    // Each road on its own scale: a large change on one road must not
                    // flatten the others.
                    let (lo, hi) = bounds(values.iter().flatten().flatten().copied().chain([0.0]));
                    let mut chart = ChartBuilder::on(area)
                        .caption(road, ("sans-serif", 18))
                        .margin(10)
                        .x_label_area_size(40)
                        .y_label_area_size(60)
                        .build_cartesian_2d(0.0..n_m as f64, lo..hi)
                        .map_err(err)?;
                    let names = metrics.clone();
                    chart
                        .configure_mesh()
                        .disable_x_mesh()
                        .x_labels(n_m * 2 + 1)
                        .x_label_formatter(&move |v| {
                            let i = v.floor() as usize;
                            if (v - i as f64 - 0.5).abs() < 1e-9 && i < names.len() {
                                names[i].split(' ').next().unwrap_or("").to_string()
                            } else {
                                String::new()
                            }
                        })
                        .y_desc("reduction (%)")
                        .y_label_formatter(&tick)
                        .label_style(("sans-serif", 13))
                        .draw()
                        .map_err(err)?;
                    let width = 0.8 / models.len().max(1) as f64;
                    for (k, (model, vals)) in models.iter().zip(values).enumerate() {
                        let c = colour(k + 1);
                        let bars = vals.iter().enumerate().filter_map(|(i, v)| {
                            let v = (*v)?;
                            let x0 = i as f64 + 0.1 + k as f64 * width;
                            Some(Rectangle::new([(x0, 0.0), (x0 + width, v)], c.filled()))
                        });
                        let _ = model;
                        chart.draw_series(bars).map_err(err)?;
                    }
                    chart
                        .draw_series(LineSeries::new(
                            [(0.0, 0.0), (n_m as f64, 0.0)],
                            BLACK.stroke_width(1),
                        ))
                        .map_err(err)?;
                }
                Ok(())
            }
            Figure::Pareto {
                title,
                points,
                front,
                ..
            } => {
                let (x0, x1) = bounds(points.iter().map(|p| p.0));
                let (y0, y1) = bounds(points.iter().map(|p| p.1));
                let mut chart = ChartBuilder::on(root)
                    .caption(title, ("sans-serif", 20))
                    .margin(15)
                    .x_label_area_size(50)
                    .y_label_area_size(80)
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc(label("rms_acc_m_s2"))
                    .y_desc(label("rms_tire_force_n"))
                    .x_label_formatter(&tick)
                    .y_label_formatter(&tick)
                    .label_style(("sans-serif", 15))
                    .draw()
                    .map_err(err)?;
                let grey = RGBColor(160, 160, 160);
                chart
                    .draw_series(points.iter().map(|&p| Circle::new(p, 3, grey.filled())))
                    .map_err(err)?
                    .label("ok runs")
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, grey.filled()));
                let red = colour(1);
                chart
                    .draw_series(LineSeries::new(front.iter().copied(), red.stroke_width(2)))
                    .map_err(err)?;
                chart
                    .draw_series(front.iter().map(|&p| Circle::new(p, 5, red.filled())))
                    .map_err(err)?
                    .label("non-dominated")
                    .legend(move |(x, y)| Circle::new((x + 10, y), 5, red.filled()));
                legend(&mut chart)
            }
        }
    }
}

/// One coloured, labelled line per entry (with point markers if `markers`), then the
/// legend.
fn draw_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    lines: &Lines,
    markers: bool,
) -> DrawResult<()> {
    for (i, (name, pts)) in lines.iter().enumerate() {
        let c = colour(i);
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        if markers {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .map_err(err)?;
        }
    }
    legend(chart)
}

fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> DrawResult<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)
}

/// Tick text: at most four significant digits, exponent notation for large or small.
fn tick(v: &f64) -> String {
    let v = *v;
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        let s = format!("{v:.2e}");
        return s.replace(".00e", "e");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// `[min, max]` padded by 5 % (and widened when flat).
fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-12)
    };
    (lo - pad, hi + pad)
}

/// Cell edges: midpoints between sorted values, extended half a step at the ends.
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        let h = 0.5 * v[0].abs().max(1e-12);
        return vec![v[0] - h, v[0] + h];
    }
    let mut e = vec![v[0] - 0.5 * (v[1] - v[0])];
    for w in v.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    let n = v.len();
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

#[allow(clippy::too_many_arguments)]
fn draw_heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    metric_label: &str,
    xs: &[f64],
    ys: &[f64],
    cells: &[Vec<Option<f64>>],
) -> DrawResult<()> {
    let (w, _) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally(w.saturating_sub(130));
    let (xe, ye) = (edges(xs), edges(ys));
    let (lo, hi) = {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in cells.iter().flatten().flatten() {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        if hi <= lo {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        }
    };
    let map = |v: f64| ViridisRGB::get_color_normalized(v, lo, hi);
    let mut chart = ChartBuilder::on(&main)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(8)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    let mut rects = Vec::new();
    for (j, row) in cells.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            if let Some(v) = v {
                rects.push(Rectangle::new(
                    [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                    map(*v).filled(),
                ));
            }
        }
    }
    chart.draw_series(rects).map_err(err)?;
    // Colour bar with the metric's unit.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(65)
        .margin_right(10)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(metric_label)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    let steps = 100;
    cb.draw_series((0..steps).map(|k| {
        let a = lo + (hi - lo) * k as f64 / steps as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, a), (1.0, b)], map(0.5 * (a + b)).filled())
    }))
    .map_err(err)?;
    Ok(())
}

/// The non-dominated points (lower is better in both), sorted by x.
pub fn pareto_front(points: &[(usize, f64, f64)]) -> Vec<(usize, f64, f64)> {
    let mut sorted: Vec<(usize, f64, f64)> = points.to_vec();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.2.total_cmp(&b.2)));
    let mut front: Vec<(usize, f64, f64)> = Vec::new();
    let mut best_y = f64::INFINITY;
    for p in sorted {
        if p.2 < best_y {
            best_y = p.2;
            front.push(p);
        }
    }
    front
}
