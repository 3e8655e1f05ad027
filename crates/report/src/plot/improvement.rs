//! Improvement bars: percent reduction of metrics relative to a baseline model, per road
//! (the report's definition: run by run against the baseline's run on the same road
//! realisation, then the mean).

use super::common::DrawResult;
use super::common::*;
use super::{label, Figure, PlotRequest};
use crate::data::Results;
use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;
use quarter_sweep_io::columns as col;

/// The bars' data.
pub(super) fn build(
    results: &Results,
    req: &PlotRequest,
    baseline: &str,
    metrics: &[String],
) -> Result<Figure, ReportError> {
    let t = &results.table;
    let ftext = filters_text(&req.filters);
    for m in metrics {
        t.num(m)?;
    }
    let rows = ok_rows(t, &req.filters)?;
    // Every run of the filters (any status), for the bars' n_ok/n.
    let all = t.select(&req.filters)?;
    let mut counts: Vec<(usize, usize)> = Vec::new();
    // Pairs share every swept value both runs have, the tire's contact law included.
    let mut axes = results.swept_axes();
    axes.extend(results.swept_word_axes());
    let models_col = t.str(col::MODEL)?;
    let models = t.distinct_str(col::MODEL, &rows)?;
    if !models.iter().any(|m| m == baseline) {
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
        let of = |model: &str| -> Vec<usize> {
            in_road
                .iter()
                .copied()
                .filter(|&r| models_col[r].as_deref() == Some(model))
                .collect()
        };
        let base_rows = of(baseline);
        // The report's improvement: run by run against the baseline's run on the same
        // road realisation, then the mean over the model's runs on the road.
        let mut values = Vec::with_capacity(others.len());
        for model in &others {
            let rows = of(model);
            let planned = all
                .iter()
                .filter(|&&r| {
                    models_col[r].as_deref() == Some(model.as_str())
                        && road_label(t, r).is_ok_and(|l| &l == road)
                })
                .count();
            counts.push((rows.len(), planned));
            let mut per_metric = Vec::with_capacity(metrics.len());
            for metric in metrics {
                let runs = crate::groups::paired_values(t, &rows, &base_rows, metric, &axes)?;
                per_metric.push(crate::report::mean(&runs).map(|m| (m, crate::groups::sd(&runs))));
            }
            values.push(per_metric);
        }
        roads.push((road.clone(), values));
    }
    Ok(Figure::Improvement {
        title: format!(
            "Mean reduction relative to {baseline} (%, run by run on the same road; n_ok/n {} runs a bar), positive is better{ftext}",
            counts_text(&counts)
        ),
        metrics: metrics.iter().map(|m| label(m)).collect(),
        models: others,
        roads,
    })
}

/// Draws it.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    metrics: &[String],
    models: &[String],
    roads: &ImprovementRoads,
) -> DrawResult<()> {
    let (top, rest) = root.split_vertically(70);
    let (title, size) = fit_title(title, top.dim_in_pixel().0);
    let top = top.titled(&title, ("sans-serif", size)).map_err(err)?;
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
    // Metric names under the bars where they fit; where they would overprint their
    // neighbours, numbers, with the key under the title.
    let longest = metrics
        .iter()
        .map(|m| m.split(' ').next().unwrap_or("").chars().count())
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let panel_px = areas
        .first()
        .map_or(300.0, |a| f64::from(a.dim_in_pixel().0) - 80.0);
    let per_metric_px = panel_px / n_m.max(1) as f64;
    let numbered = per_metric_px < 0.6 * 13.0 * longest + 6.0;
    // The key line: the bars' numbers (when numbered) and what the whiskers are.
    let whiskers = "whiskers: ±1 sd over the bar's runs";
    let key_line = if numbered {
        let key: Vec<String> = metrics
            .iter()
            .enumerate()
            .map(|(i, m)| format!("{} {m}", i + 1))
            .collect();
        format!("bars: {}; {whiskers}", key.join(", "))
    } else {
        whiskers.to_string()
    };
    top.draw(&Text::new(
        key_line,
        (20, 32),
        ("sans-serif", 13).into_font(),
    ))
    .map_err(err)?;
    for (area, (road, values)) in areas.iter().zip(roads) {
        // Each road on its own scale: a large change on one road must not
        // flatten the others.
        let (lo, hi) = bounds(
            values
                .iter()
                .flatten()
                .flatten()
                .flat_map(|(m, sd)| {
                    let sd = sd.unwrap_or(0.0);
                    [m - sd, m + sd]
                })
                .chain([0.0]),
        );
        let mut chart = ChartBuilder::on(area)
            .caption(road, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n_m as f64, lo..hi)
            .map_err(err)?;
        let names = metrics.to_vec();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n_m * 2 + 1)
            .x_label_formatter(&move |v| {
                let i = v.floor() as usize;
                if (v - i as f64 - 0.5).abs() < 1e-9 && i < names.len() {
                    if numbered {
                        (i + 1).to_string()
                    } else {
                        names[i].split(' ').next().unwrap_or("").to_string()
                    }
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
                let (v, _) = (*v)?;
                let x0 = i as f64 + 0.1 + k as f64 * width;
                Some(Rectangle::new([(x0, 0.0), (x0 + width, v)], c.filled()))
            });
            let _ = model;
            chart.draw_series(bars).map_err(err)?;
            // The spread: a whisker of ±1 sd at the bar's centre, with caps.
            for (i, v) in vals.iter().enumerate() {
                let Some((m, Some(sd))) = *v else { continue };
                let xc = i as f64 + 0.1 + (k as f64 + 0.5) * width;
                let cap = 0.25 * width;
                for seg in [
                    [(xc, m - sd), (xc, m + sd)],
                    [(xc - cap, m - sd), (xc + cap, m - sd)],
                    [(xc - cap, m + sd), (xc + cap, m + sd)],
                ] {
                    chart
                        .draw_series(LineSeries::new(seg, BLACK.stroke_width(1)))
                        .map_err(err)?;
                }
            }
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
