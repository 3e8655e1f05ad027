//! Heat map: a metric over two swept axes (mean of the runs per cell, and the standard
//! deviation across them written in the cell where it fits), with a colour bar.

use super::common::DrawResult;
use super::common::*;
use super::{label, Figure, PlotRequest};
use crate::data::Results;
use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The heat map's data.
pub(super) fn build(
    results: &Results,
    req: &PlotRequest,
    metric: &str,
    x: &str,
    y: &str,
) -> Result<Figure, ReportError> {
    let t = &results.table;
    let ftext = filters_text(&req.filters);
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
    // Runs planned per cell (every status), for `n_ok/n`.
    let mut planned = vec![vec![0usize; xs.len()]; ys.len()];
    for r in t.select(&req.filters)? {
        if let (Some(a), Some(b)) = (xv[r], yv[r]) {
            if let (Some(i), Some(j)) = (
                xs.iter().position(|&q| q == a),
                ys.iter().position(|&q| q == b),
            ) {
                planned[j][i] += 1;
            }
        }
    }
    let counts: Vec<(usize, usize)> = acc
        .iter()
        .flatten()
        .zip(planned.iter().flatten())
        .filter(|(_, n)| **n > 0)
        .map(|(v, n)| (v.len(), *n))
        .collect();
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
    let spreads: Vec<Vec<Option<f64>>> = acc
        .iter()
        .map(|row| row.iter().map(|v| crate::groups::sd(v)).collect())
        .collect();
    let n = counts_text(&counts);
    let note = if per_cell > 1 {
        format!(
            ", mean ±sd of the ok runs per cell (n_ok/n {n}{})",
            spread_range(&spreads)
        )
    } else {
        format!(" (n_ok/n {n} per cell)")
    };
    Ok(Figure::Heatmap {
        title: format!("{}{ftext}{note}", label(metric)),
        x_label: label(x),
        y_label: label(y),
        metric_label: label(metric),
        xs,
        ys,
        cells,
        spreads,
        mark: None,
    })
}

/// `, sd 0.031-0.052`: the range of the cells' spreads (empty without any).
pub(crate) fn spread_range(spreads: &[Vec<Option<f64>>]) -> String {
    let (lo, hi) = spreads
        .iter()
        .flatten()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if lo > hi {
        String::new()
    } else if lo == hi {
        format!(", sd {}", crate::groups::sig2(lo))
    } else {
        format!(
            ", sd {}-{}",
            crate::groups::sig2(lo),
            crate::groups::sig2(hi)
        )
    }
}

/// One row of a heat map's cells.
type Row = Vec<Option<f64>>;

/// The ring around the marked point, px.
const MARK_RADIUS_PX: i32 = 11;

/// Smallest cell, in pixels, that holds its `±sd` text.
const SPREAD_TEXT_MIN_PX: (i32, i32) = (58, 20);

pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    (x_label, y_label, metric_label): (&str, &str, &str),
    (xs, ys): (&[f64], &[f64]),
    (cells, spreads): (&[Row], &[Row]),
    mark: Option<(f64, f64)>,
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
    let mut chart = xy_chart(
        &main,
        title,
        (x_label, y_label),
        (xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1]),
        false,
        true,
    )?;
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
    // The spread across each cell's runs, under the mean's colour, where it fits.
    {
        use plotters::style::text_anchor::{HPos, Pos, VPos};
        for (j, row) in spreads.iter().enumerate() {
            for (i, sd) in row.iter().enumerate() {
                let (Some(sd), Some(v)) = (sd, cells[j][i]) else {
                    continue;
                };
                let (a, b) = (
                    chart.backend_coord(&(xe[i], ye[j])),
                    chart.backend_coord(&(xe[i + 1], ye[j + 1])),
                );
                let (cell_w, cell_h) = ((b.0 - a.0).abs(), (b.1 - a.1).abs());
                if cell_w < SPREAD_TEXT_MIN_PX.0 || cell_h < SPREAD_TEXT_MIN_PX.1 {
                    continue;
                }
                // Dark text on the bright end of the colour map.
                let bright = (v - lo) / (hi - lo) > 0.6;
                let colour = if bright { BLACK } else { WHITE };
                let size = (cell_h / 3).clamp(10, 15);
                let mut at =
                    chart.backend_coord(&(0.5 * (xe[i] + xe[i + 1]), 0.5 * (ye[j] + ye[j + 1])));
                // Below the ring when the marked point is in this cell.
                if let Some(p) = mark.filter(|p| {
                    (xe[i].min(xe[i + 1])..=xe[i].max(xe[i + 1])).contains(&p.0)
                        && (ye[j].min(ye[j + 1])..=ye[j].max(ye[j + 1])).contains(&p.1)
                }) {
                    let ring = chart.backend_coord(&p);
                    at.1 = ring.1 + MARK_RADIUS_PX + 4 + size / 2;
                    if at.1 + size / 2 > a.1.max(b.1) {
                        continue;
                    }
                }
                main.draw(&Text::new(
                    format!("±{}", crate::groups::sig2(*sd)),
                    at,
                    ("sans-serif", size)
                        .into_font()
                        .color(&colour)
                        .pos(Pos::new(HPos::Center, VPos::Center)),
                ))
                .map_err(err)?;
            }
        }
    }
    if let Some(p) = mark {
        chart
            .draw_series([
                Circle::new(p, MARK_RADIUS_PX, WHITE.stroke_width(4)),
                Circle::new(p, MARK_RADIUS_PX, BLACK.stroke_width(2)),
            ])
            .map_err(err)?;
    }
    // Ticks on the swept values themselves, under the cells' centres.
    value_ticks(&main, &chart, xs, ys)?;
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
