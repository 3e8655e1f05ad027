//! Line plot: a metric against one swept axis, one line per value of a column.

use super::common::DrawResult;
use super::common::*;
use super::{label, Figure, PlotRequest};
use crate::data::Results;
use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The line plot's data.
pub(super) fn build(
    results: &Results,
    req: &PlotRequest,
    metric: &str,
    x: &str,
    by: &str,
) -> Result<Figure, ReportError> {
    let t = &results.table;
    let ftext = filters_text(&req.filters);
    check_axis(results, x)?;
    let m = t.num(metric)?;
    let xv = t.num(x)?;
    let groups = t.str(by)?;
    let rows = ok_rows(t, &req.filters)?;
    let names = t.distinct_str(by, &rows)?;
    let xs = t.distinct_num(x, &rows)?;
    let all = t.select(&req.filters)?;
    let mut series = Vec::new();
    // Per line, per point: the sd of the metric over the point's runs (two or more).
    let mut spread: Vec<Vec<Option<f64>>> = Vec::new();
    let mut per_point = 0;
    let mut counts = Vec::new();
    for name in names {
        let mut pts = Vec::new();
        let mut sds = Vec::new();
        for &xq in &xs {
            let at = |r: &usize| groups[*r].as_deref() == Some(name.as_str()) && xv[*r] == Some(xq);
            let v: Vec<f64> = rows
                .iter()
                .filter(|r| at(r))
                .filter_map(|&r| m[r])
                .collect();
            let planned = all.iter().filter(|r| at(r)).count();
            if planned > 0 {
                counts.push((v.len(), planned));
            }
            if !v.is_empty() {
                per_point = per_point.max(v.len());
                pts.push((xq, mean(&v)));
                sds.push(crate::groups::sd(&v));
            }
        }
        if !pts.is_empty() {
            series.push((name, pts));
            spread.push(sds);
        }
    }
    if series.is_empty() {
        return Err(ReportError::NoData {
            what: format!("{metric} against {x}{ftext}"),
        });
    }
    Ok(Figure::Line {
        // An averaged line says so (replicates, or axes left free).
        title: if per_point > 1 {
            format!(
                "mean {} by {by} (±1 sd; n_ok/n {} runs per point){ftext}",
                label(metric),
                counts_text(&counts)
            )
        } else {
            format!(
                "{} by {by} (n_ok/n {} per point){ftext}",
                label(metric),
                counts_text(&counts)
            )
        },
        x_label: label(x),
        y_label: label(metric),
        series,
        spread,
    })
}

/// Draws it.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &Lines,
    spread: &[Vec<Option<f64>>],
) -> DrawResult<()> {
    // Each point with its whisker's ends (+-1 sd over its runs).
    let ends = || {
        series.iter().zip(spread).flat_map(|(s, sds)| {
            s.1.iter().zip(sds).flat_map(|(p, sd)| {
                let sd = sd.unwrap_or(0.0);
                [(p.0, p.1 - sd), (p.0, p.1 + sd)]
            })
        })
    };
    let (x0, x1) = bounds(ends().map(|p| p.0));
    let (y0, y1) = bounds(ends().map(|p| p.1));
    // Ticks on the swept values when there are few enough to read.
    let mut xs: Vec<f64> = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.0))
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let own = xs.len() <= 15;
    let mut chart = xy_chart(root, title, (x_label, y_label), (x0..x1, y0..y1), true, own)?;
    if own {
        value_ticks(root, &chart, &xs, &[])?;
    }
    // The whiskers, in each line's colour (the colours of `draw_lines`).
    for (i, (s, sds)) in series.iter().zip(spread).enumerate() {
        let c = colour(i);
        for (&(x, y), sd) in s.1.iter().zip(sds) {
            let Some(sd) = *sd else { continue };
            chart
                .draw_series(LineSeries::new(
                    [(x, y - sd), (x, y + sd)],
                    c.stroke_width(1),
                ))
                .map_err(err)?;
        }
    }
    draw_lines(&mut chart, series, true, 2)
}
