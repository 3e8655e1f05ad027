//! Pieces every figure kind uses: colours, rows, axes checks, ticks, bounds, lines and
//! legends.

use crate::data::{Results, Table};
use crate::ReportError;
use plotters::prelude::*;
use quarter_sweep_io::columns as col;

pub(super) type DrawResult<T> = Result<T, String>;

/// An x-y chart on `f64` axes.
pub(super) type XyChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The x-y chart every single-panel figure starts from: its caption, margins, label areas
/// and labelled axes (`grid: false` for a heat map, whose cells are the grid).
pub(super) fn xy_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    (x, y): (std::ops::Range<f64>, std::ops::Range<f64>),
    grid: bool,
    blank_x: bool,
) -> DrawResult<XyChart<'a, DB>> {
    let (width_px, _) = root.dim_in_pixel();
    let (title, size) = fit_title(title, width_px);
    let mut chart = ChartBuilder::on(root)
        // A long title (filters) in a smaller face, or shortened, so it fits the width.
        .caption(title, ("sans-serif", size))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    let mut mesh = chart.configure_mesh();
    if !grid {
        // A heat map: no grid, and its own ticks on the swept values (drawn by it).
        mesh.disable_mesh();
        mesh.x_label_formatter(&|_| String::new());
        mesh.y_label_formatter(&|_| String::new());
        mesh.x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(err)?;
        return Ok(chart);
    }
    // `blank_x`: the caller draws ticks on its own values (`value_ticks`).
    let blank = |_: &f64| String::new();
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .x_labels(8)
        .x_label_formatter(if blank_x { &blank } else { &tick })
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Average advance of a DejaVu Sans glyph in this project's titles (lower case, digits,
/// `_`, `=` and brackets), in units of the font size, with a margin: a 115-character
/// heat-map title drawn at 11 px measured 0.45 em a character.
const GLYPH_WIDTH_EM: f64 = 0.5;

/// The title and font size (20 px down to 11) at which it fits `width_px`; a title too
/// long even at 11 px is shortened, ending in `...`.
pub fn fit_title(title: &str, width_px: u32) -> (String, u32) {
    let room = f64::from(width_px) - 30.0;
    let chars = title.chars().count() as f64;
    for size in (11..=20).rev() {
        if chars * GLYPH_WIDTH_EM * f64::from(size) <= room {
            return (title.to_string(), size);
        }
    }
    let keep = ((room / (GLYPH_WIDTH_EM * 11.0)) as usize)
        .saturating_sub(3)
        .max(1);
    let short: String = title.chars().take(keep).collect();
    (format!("{}...", short.trim_end()), 11)
}

pub(super) fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}
/// Series colours: distinct, readable on white.
/// Twelve distinguishable colours (Tableau 10's, then navy and a dark green; black is
/// kept for axes and whiskers); a
/// figure with more lines repeats them.
pub(super) const PALETTE: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 128),
    RGBColor(0, 90, 70),
];

pub(super) fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}
/// Named polylines: a legend entry and its points.
pub(super) type Lines = Vec<(String, Vec<(f64, f64)>)>;
/// Per road: its name and `values[model][metric]` of the improvement figure: the mean
/// run-by-run reduction and its standard deviation over the bar's runs.
pub(super) type ImprovementRoads = Vec<(String, Vec<Vec<Option<(f64, Option<f64>)>>>)>;

/// Rows that pass the filters and have status `ok`.
pub(super) fn ok_rows(t: &Table, filters: &[(String, String)]) -> Result<Vec<usize>, ReportError> {
    let rows = t.select(filters)?;
    let status = t.str(col::STATUS)?;
    Ok(rows
        .into_iter()
        .filter(|&r| status[r].as_deref() == Some(col::STATUS_OK))
        .collect())
}

/// Tick marks and labels on the given values under the x axis (`xs`) and left of the y
/// axis (`ys`) of `chart`, drawn on `area` (the chart's own area): at most 15 a side.
pub(super) fn value_ticks<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &XyChart<'_, DB>,
    xs: &[f64],
    ys: &[f64],
) -> DrawResult<()> {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let font = ("sans-serif", 15).into_font();
    let every = |n: usize| n.div_ceil(15).max(1);
    let (xr, yr) = (chart.x_range(), chart.y_range());
    for &x in xs.iter().step_by(every(xs.len())) {
        let (px, py) = chart.backend_coord(&(x, yr.start));
        area.draw(&PathElement::new(vec![(px, py), (px, py + 5)], BLACK))
            .map_err(err)?;
        area.draw(&Text::new(
            tick(&x),
            (px, py + 8),
            TextStyle::from(font.clone()).pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(err)?;
    }
    for &y in ys.iter().step_by(every(ys.len())) {
        let (px, py) = chart.backend_coord(&(xr.start, y));
        area.draw(&PathElement::new(vec![(px - 5, py), (px, py)], BLACK))
            .map_err(err)?;
        area.draw(&Text::new(
            tick(&y),
            (px - 8, py),
            TextStyle::from(font.clone()).pos(Pos::new(HPos::Right, VPos::Center)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// `n_ok/n` of a figure's cells: `8/8`, or the range `6/8 to 8/8` when they differ.
pub(super) fn counts_text(counts: &[(usize, usize)]) -> String {
    let show = |c: &(usize, usize)| format!("{}/{}", c.0, c.1);
    let lo = counts.iter().min_by_key(|c| (c.0 * 1000 / c.1.max(1), c.1));
    let hi = counts.iter().max_by_key(|c| (c.0 * 1000 / c.1.max(1), c.1));
    match (lo, hi) {
        (Some(a), Some(b)) if a == b => show(a),
        (Some(a), Some(b)) => format!("{} to {}", show(a), show(b)),
        _ => "0/0".into(),
    }
}

/// Road label of a row: `iso8608 C` for classes, else the road kind.
pub fn road_label(t: &Table, row: usize) -> Result<String, ReportError> {
    let road = t.str(col::ROAD)?[row].clone().unwrap_or_default();
    let class = t.str(col::ROAD_CLASS)?[row].clone();
    Ok(match class {
        Some(c) => format!("{road} {c}"),
        None => road,
    })
}

pub(super) fn check_axis(results: &Results, axis: &str) -> Result<(), ReportError> {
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

pub(super) fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

pub(super) fn filters_text(filters: &[(String, String)]) -> String {
    if filters.is_empty() {
        String::new()
    } else {
        let f: Vec<String> = filters.iter().map(|(k, v)| format!("{k}={v}")).collect();
        format!(" [{}]", f.join(", "))
    }
}
/// One coloured, labelled line per entry (with point markers if `markers`), then the
/// legend.
pub(super) fn draw_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    lines: &Lines,
    markers: bool,
    stroke_px: u32,
) -> DrawResult<()> {
    for (i, (name, pts)) in lines.iter().enumerate() {
        let c = colour(i);
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied(),
                c.stroke_width(stroke_px),
            ))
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

pub(super) fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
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
pub(super) fn tick(v: &f64) -> String {
    let v = *v;
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        // 4.50e5 -> 4.5e5, 4.00e5 -> 4e5.
        let s = format!("{v:.2e}");
        let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = if mantissa.contains('.') {
            mantissa.trim_end_matches('0').trim_end_matches('.')
        } else {
            mantissa
        };
        return format!("{mantissa}e{exp}");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// `[min, max]` padded by 5 % (and widened when flat).
pub(super) fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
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
pub(super) fn edges(v: &[f64]) -> Vec<f64> {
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

/// At most two points per pixel column: the smallest and the largest value of the points
/// whose x falls in each of `columns` equal slices of `[x0, x1]`, in the order they
/// occur, so that a line through them has every extreme of the original and no more
/// segments than the figure can show (a 20 s run at 1 ms is 20,000 points a line).
/// Points outside `[x0, x1]` are dropped; fewer than `2 columns` points are kept as
/// they are.
pub fn decimate_min_max(
    points: &[(f64, f64)],
    x0: f64,
    x1: f64,
    columns: usize,
) -> Vec<(f64, f64)> {
    let inside: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| p.0 >= x0 && p.0 <= x1)
        .collect();
    let columns = columns.max(1);
    if inside.len() <= 2 * columns || x1 <= x0 {
        return inside;
    }
    let width = (x1 - x0) / columns as f64;
    let mut out = Vec::with_capacity(2 * columns);
    let mut i = 0;
    while i < inside.len() {
        let col = (((inside[i].0 - x0) / width) as usize).min(columns - 1);
        let (mut lo, mut hi) = (i, i);
        while i < inside.len() && (((inside[i].0 - x0) / width) as usize).min(columns - 1) == col {
            if inside[i].1 < inside[lo].1 {
                lo = i;
            }
            if inside[i].1 > inside[hi].1 {
                hi = i;
            }
            i += 1;
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(inside[a]);
        if b != a {
            out.push(inside[b]);
        }
    }
    out
}
