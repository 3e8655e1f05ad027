//! The seven plot kinds, drawn with plotters to PNG or SVG (by the file's extension) with
//! an embedded DejaVu font, so no system font library is needed. One file per kind
//! gathers its data ([`Figure`]) and draws it; [`common`] holds the shared pieces.

mod common;
mod heatmap;
mod improvement;
mod line;
mod pareto;
mod sensitivity;
mod stiffness;
mod timeseries;

pub use common::{decimate_min_max, fit_title, road_label};
pub(crate) use heatmap::spread_range;
pub use pareto::pareto_front;

use common::{err, DrawResult, ImprovementRoads, Lines};
use quarter_sweep_io::columns as col;

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

use crate::data::Results;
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
    // Names whose last word is not a unit (`polytropic_n` is the exponent n, not newtons).
    const UNITLESS: [&str; 1] = ["polytropic_n"];
    if UNITLESS.contains(&column) {
        return column.to_string();
    }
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
        /// Only `[start, end]` seconds (the whole run if `None`); [`TimeRange::Event`]
        /// zooms on the road's event (where the road profile leaves zero).
        t_range: Option<TimeRange>,
    },
    /// Percent reduction of each metric relative to `baseline`, grouped by road.
    Improvement {
        /// Baseline model.
        baseline: String,
        /// Metrics to compare.
        metrics: Vec<String>,
    },
    /// `x` (comfort, default `rms_acc_m_s2`) against `y` (road holding, default
    /// `rms_tire_force_n`; `dlc` is the usual alternative) over all ok runs, both
    /// minimised, the non-dominated set highlighted and written to `<figure stem>.csv`.
    Pareto {
        /// Horizontal axis.
        x: String,
        /// Vertical axis.
        y: String,
        /// One colour per value of this column (e.g. `damper`); all runs grey without.
        by: Option<String>,
    },
    /// The Sobol' indices `sweep sensitivity` wrote (`DIR.sensitivity.parquet`): bars of
    /// S1 and ST per parameter with their intervals, one panel per group and metric.
    Sensitivity {
        /// Only this metric's indices (all in the file if `None`).
        metric: Option<String>,
    },
    /// The `air2` spring's `|K(f)|` and loss angle, one line per car (the caller picks one
    /// car per orifice diameter of the sweep: the spec's values are needed, which the
    /// results table holds only where swept).
    Stiffness {
        /// The cars.
        cars: Vec<quarter_sweep_model::CarParams>,
    },
}

impl PlotKind {
    /// The seed's Pareto axes: RMS body acceleration against RMS dynamic tire force.
    pub fn pareto() -> Self {
        Self::Pareto {
            x: col::RMS_ACC_M_S2.into(),
            y: col::RMS_TIRE_FORCE_N.into(),
            by: None,
        }
    }
}

/// The time window of a time-history figure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeRange {
    /// `[start, end]`, seconds.
    Seconds(f64, f64),
    /// From 0.5 s before the road profile first leaves zero (the step, the bump) to 3 s
    /// after it.
    Event,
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
/// Smallest side of a figure, px.
pub const MIN_SIDE_PX: u32 = 64;
/// Largest side of a figure, px (a 16,384 px square PNG is 800 MB of pixels to draw).
pub const MAX_SIDE_PX: u32 = 16_384;

/// Draws `req` from `results`; returns the files written (the figure, and for a Pareto
/// plot its table).
pub fn plot(results: &Results, req: &PlotRequest) -> Result<Vec<PathBuf>, ReportError> {
    let (width, height) = req.size;
    if !(MIN_SIDE_PX..=MAX_SIDE_PX).contains(&width)
        || !(MIN_SIDE_PX..=MAX_SIDE_PX).contains(&height)
    {
        return Err(ReportError::BadSize {
            file: req.out.clone(),
            width,
            height,
            min: MIN_SIDE_PX,
            max: MAX_SIDE_PX,
        });
    }
    let figure = Figure::build(results, req)?;
    render(&figure, req)
}

/// A heat map's values, `grid[j][i]` at `(xs[i], ys[j])` (`None`: no value).
pub(crate) type Grid = Vec<Vec<Option<f64>>>;

/// A heat map of values computed elsewhere (the claims' regions), `cells[j][i]` at
/// `(xs[i], ys[j])` with the spread across each cell's runs in `spreads`, and a ring at
/// `mark` (the seed's point).
#[allow(clippy::too_many_arguments)]
pub(crate) fn heatmap_of_cells(
    out: &Path,
    title: String,
    (x_label, y_label, metric_label): (String, String, String),
    xs: Vec<f64>,
    ys: Vec<f64>,
    (cells, spreads): (Grid, Grid),
    mark: Option<(f64, f64)>,
) -> Result<Vec<PathBuf>, ReportError> {
    let figure = Figure::Heatmap {
        title,
        x_label,
        y_label,
        metric_label,
        xs,
        ys,
        cells,
        spreads,
        mark,
    };
    let req = PlotRequest {
        kind: PlotKind::pareto(),
        filters: Vec::new(),
        out: out.to_path_buf(),
        size: (900, 650),
    };
    render(&figure, &req)
}

/// Draws a built figure to `req.out` (whose size [`plot`] checked, or a fixed one).
fn render(figure: &Figure, req: &PlotRequest) -> Result<Vec<PathBuf>, ReportError> {
    fonts();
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
    // Whatever is at the temporary name (a killed run's leftover, or a planted link) goes
    // first, so nothing is written through it (the SVG backend opens its file by name).
    match std::fs::remove_file(&tmp) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(ReportError::Io {
                path: tmp,
                source: e,
            })
        }
        _ => {}
    }
    match ext.as_deref() {
        Some("png") => {
            let (width, height) = req.size;
            let mut rgb = vec![0u8; width as usize * height as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, req.size).into_drawing_area();
                figure.draw(&root).map_err(draw_err)?;
                root.present().map_err(|e| draw_err(err(e)))?;
            }
            let png = encode_png(&rgb, req.size).map_err(|e| draw_err(err(e)))?;
            quarter_sweep_io::create_temp(&tmp)
                .and_then(|mut f| std::io::Write::write_all(&mut f, &png))
                .map_err(|source| ReportError::Io {
                    path: tmp.clone(),
                    source,
                })?;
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
    if let Figure::Pareto { table, .. } = figure {
        let csv = req.out.with_extension("csv");
        quarter_sweep_io::write_atomic(&csv, table.as_bytes())?;
        written.push(csv);
    }
    Ok(written)
}

/// An RGB8 image as PNG bytes, with the settings plotters' own PNG writer (the `image`
/// crate's encoder) used: fast deflate, adaptive filtering starting from Sub. The `png`
/// crate, which that encoder wraps, is called directly so that `image` and its decoders
/// are not compiled (16 s of the cold build); the figures' bytes are the same.
fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(bytes)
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
        /// The standard deviation across each cell's runs (`None` for fewer than 2),
        /// written in the cell as `±sd` where it fits.
        spreads: Vec<Vec<Option<f64>>>,
        /// A point to ring (the seed's).
        mark: Option<(f64, f64)>,
    },
    Line {
        title: String,
        x_label: String,
        y_label: String,
        series: Lines,
        /// Per line, per point: the sd over the point's runs.
        spread: Vec<Vec<Option<f64>>>,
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
        roads: ImprovementRoads,
    },
    Pareto {
        title: String,
        x_label: String,
        y_label: String,
        /// One per road: its points per group and its front.
        panels: Vec<pareto::Panel>,
        table: String,
    },
    Sensitivity {
        title: String,
        panels: Vec<sensitivity::Panel>,
    },
    Stiffness {
        title: String,
        curves: Vec<stiffness::Curve>,
    },
}

impl Figure {
    fn build(results: &Results, req: &PlotRequest) -> Result<Self, ReportError> {
        match &req.kind {
            PlotKind::Heatmap { metric, x, y } => heatmap::build(results, req, metric, x, y),
            PlotKind::Line { metric, x, by } => line::build(results, req, metric, x, by),
            PlotKind::Timeseries { road, t_range } => {
                timeseries::build(results, req, road, *t_range)
            }
            PlotKind::Improvement { baseline, metrics } => {
                improvement::build(results, req, baseline, metrics)
            }
            PlotKind::Pareto { x, y, by } => pareto::build(results, req, x, y, by.as_deref()),
            PlotKind::Sensitivity { metric } => sensitivity::build(results, metric.as_deref()),
            PlotKind::Stiffness { cars } => stiffness::build(
                cars,
                &format!(
                    "air2 dynamic stiffness, linearised at rest ({})",
                    results.dir.display()
                ),
            ),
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
                spreads,
                mark,
            } => heatmap::draw(
                root,
                title,
                (x_label, y_label, metric_label),
                (xs, ys),
                (cells, spreads),
                *mark,
            ),
            Figure::Line {
                title,
                x_label,
                y_label,
                series,
                spread,
            } => line::draw(root, title, x_label, y_label, series, spread),
            Figure::Timeseries { title, panels } => timeseries::draw(root, title, panels),
            Figure::Improvement {
                title,
                metrics,
                models,
                roads,
            } => improvement::draw(root, title, metrics, models, roads),
            Figure::Pareto {
                title,
                x_label,
                y_label,
                panels,
                ..
            } => pareto::draw(root, title, (x_label, y_label), panels),
            Figure::Sensitivity { title, panels } => sensitivity::draw(root, title, panels),
            Figure::Stiffness { title, curves } => stiffness::draw(root, title, curves),
        }
    }
}
