//! Time histories of the recorded runs of one road: x_s, a_s and the tire force.

use super::common::DrawResult;
use super::common::*;
use super::{label, Figure, PlotRequest};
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
    let mut panels = Vec::new();
    let mut road_name = want.clone();
    for col in [col::X_S_M, col::A_S_M_S2, col::TIRE_FORCE_N] {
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

/// Draws it.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[(String, Lines)],
) -> DrawResult<()> {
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
