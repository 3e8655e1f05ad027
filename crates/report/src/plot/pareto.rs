//! Comfort against road holding: every ok run, the non-dominated ones highlighted and
//! listed in a CSV beside the figure.

use super::common::DrawResult;
use super::common::*;
use super::{label, Figure, PlotRequest};
use crate::data::Results;
use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;
use quarter_sweep_io::columns as col;

/// The front's data.
pub(super) fn build(
    results: &Results,
    req: &PlotRequest,
    xc: &str,
    yc: &str,
) -> Result<Figure, ReportError> {
    let t = &results.table;
    let ftext = filters_text(&req.filters);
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
    let ids = t.num(col::RUN_ID)?;
    let models = t.str(col::MODEL)?;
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
        x_label: label(xc),
        y_label: label(yc),
        points: pts.iter().map(|p| (p.1, p.2)).collect(),
        front: front_rows.iter().map(|p| (p.1, p.2)).collect(),
        table,
    })
}

/// Draws it.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    points: &[(f64, f64)],
    front: &[(f64, f64)],
) -> DrawResult<()> {
    let (x0, x1) = bounds(points.iter().map(|p| p.0));
    let (y0, y1) = bounds(points.iter().map(|p| p.1));
    let mut chart = xy_chart(root, title, (x_label, y_label), (x0..x1, y0..y1), true)?;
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
