//! Time histories of the recorded runs of one road: x_s, a_s and the tire force.

use super::common::DrawResult;
use super::common::*;
use super::{label, Figure, PlotRequest, TimeRange};
use crate::data::Results;
use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;
use quarter_sweep_io::columns as col;

/// The time histories' data.
pub(super) fn build(
    results: &Results,
    req: &PlotRequest,
    road: &Option<String>,
    t_range: Option<TimeRange>,
) -> Result<Figure, ReportError> {
    let t = &results.table;
    let ftext = filters_text(&req.filters);
    let ts = results
        .timeseries
        .as_ref()
        .ok_or_else(|| ReportError::NoData {
            what: format!(
                "time series: {} has no recorded runs in DIR.timeseries/ (add a `record` filter to the spec)",
                results.dir.display()
            ),
        })?;
    let ids = t.num(col::RUN_ID)?;
    let models = t.str(col::MODEL)?;
    let mut run_road = std::collections::BTreeMap::new();
    for r in t.select(&req.filters)? {
        if let Some(id) = ids[r] {
            run_road.insert(
                id as u64,
                (
                    models[r].clone().unwrap_or_default(),
                    road_label(t, r)?,
                    t.str(col::ROAD)?[r].clone().unwrap_or_default(),
                ),
            );
        }
    }
    let ts_id = ts.num(col::RUN_ID)?;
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
    let t_s = ts.num(col::T_S)?;
    let rows_of = |id: u64| -> Vec<usize> {
        (0..ts.rows)
            .filter(|&i| ts_id[i] == Some(id as f64))
            .collect()
    };
    let run_rows: Vec<Vec<usize>> = runs.iter().map(|id| rows_of(*id)).collect();
    let times = || run_rows.iter().flatten().filter_map(|&i| t_s[i]);
    let (t_min, t_max) = (
        times().fold(f64::INFINITY, f64::min),
        times().fold(f64::NEG_INFINITY, f64::max),
    );
    let (x0, x1, zoom) = match t_range {
        None => (t_min, t_max, String::new()),
        Some(TimeRange::Seconds(a, b)) => {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(ReportError::NoData {
                    what: format!(
                        "time range {a},{b}: give START,END with START < END, in seconds"
                    ),
                });
            }
            if b < t_min || a > t_max {
                return Err(ReportError::NoData {
                    what: format!(
                        "time range {a},{b} s: the recorded runs span {t_min}..{t_max} s"
                    ),
                });
            }
            (a.max(t_min), b.min(t_max), format!(", t = {a}..{b} s"))
        }
        Some(TimeRange::Event) => {
            // Where the first run's road profile leaves zero: the step or the bump.
            let z = ts.num(col::Z_M)?;
            let first = run_rows.first().and_then(|rows| {
                rows.iter()
                    .find(|&&i| z[i].is_some_and(|v| v.abs() > 1e-12))
                    .and_then(|&i| t_s[i])
            });
            match first {
                Some(t0) => {
                    let (a, b) = ((t0 - 0.5).max(t_min), (t0 + 3.0).min(t_max));
                    (
                        a,
                        b,
                        format!(", t = {}..{} s (the event)", tick(&a), tick(&b)),
                    )
                }
                None => (t_min, t_max, String::new()),
            }
        }
    };
    // Two points per pixel column at most (the figure's width, less its margins).
    let columns = (req.size.0 as usize).saturating_sub(100).max(50);
    let mut panels = Vec::new();
    let mut road_name = want.clone();
    for col in [col::X_S_M, col::A_S_M_S2, col::TIRE_FORCE_N] {
        let v = ts.num(col)?;
        let mut lines = Vec::new();
        for (id, rows) in runs.iter().zip(&run_rows) {
            let (model, rl, _) = &run_road[id];
            road_name = rl.clone();
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter_map(|&i| Some((t_s[i]?, v[i]?)))
                .collect();
            lines.push((
                format!("{model} (run {id})"),
                decimate_min_max(&pts, x0, x1, columns),
            ));
        }
        panels.push((label(col), lines));
    }
    Ok(Figure::Timeseries {
        title: format!("Time histories, {road_name} road{zoom}{ftext}"),
        panels,
    })
}

/// Draws it.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[(String, Lines)],
) -> DrawResult<()> {
    let (top, rest) = root.split_vertically(40);
    let (title, size) = fit_title(title, top.dim_in_pixel().0);
    top.titled(&title, ("sans-serif", size)).map_err(err)?;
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
        // One pixel: a thicker line's mitred joins spike past the extremes of a dense signal.
        draw_lines(&mut chart, lines, false, 1)?;
    }
    Ok(())
}
