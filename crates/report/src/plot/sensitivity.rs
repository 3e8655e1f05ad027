//! Sobol' index bars: first-order and total index of each parameter with their 95 %
//! intervals, one panel per group and metric of `DIR.sensitivity.parquet`.

use super::common::{colour, err, fit_title, DrawResult};
use super::Figure;
use crate::data::Results;
use crate::sensitivity::Sensitivity;
use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One panel: its title, the parameters and `(s1, s1_conf, st, st_conf)` of each.
pub(super) type Panel = (String, Vec<String>, Vec<[f64; 4]>);

/// Most panels in one figure.
const MAX_PANELS: usize = 12;

/// The panels' data, read from the table `sweep sensitivity` wrote.
pub(super) fn build(results: &Results, metric: Option<&str>) -> Result<Figure, ReportError> {
    let path = quarter_sweep_io::Layout::new(&results.dir, None).sensitivity();
    if !path.exists() {
        return Err(ReportError::NoData {
            what: format!(
                "{} does not exist: run `sweep sensitivity {} --metric COLUMN` first",
                path.display(),
                results.dir.display()
            ),
        });
    }
    let table = Sensitivity::read(&path)?;
    // Base points planned per group: the design's `N (d + 2)` runs per group over the
    // `d + 2` runs of a base point (every sampled parameter is in the table).
    let mut parameters: Vec<&str> = table.rows.iter().map(|r| r.parameter.as_str()).collect();
    parameters.sort_unstable();
    parameters.dedup();
    let planned = results
        .table
        .num(quarter_sweep_io::columns::SAMPLE_ID)
        .ok()
        .and_then(|ids| ids.iter().flatten().copied().reduce(f64::max))
        .map(|max_id| (max_id as u64 + 1) / (parameters.len() as u64 + 2));
    let mut panels: Vec<Panel> = Vec::new();
    for r in table
        .rows
        .iter()
        .filter(|r| metric.is_none_or(|m| r.metric == m))
    {
        let group: Vec<&str> = r
            .group
            .iter()
            .map(String::as_str)
            .filter(|g| !g.is_empty())
            .collect();
        // n_ok/n: the base points whose runs are all ok, of those planned.
        let count = match planned {
            Some(n) => format!("{}/{n}", r.base_points),
            None => r.base_points.to_string(),
        };
        let title = format!(
            "{} -- {} (base points n_ok/n {count})",
            group.join(", "),
            r.metric
        );
        if panels.last().is_none_or(|p| p.0 != title) {
            panels.push((title, Vec::new(), Vec::new()));
        }
        let p = panels.last_mut().expect("just pushed");
        p.1.push(r.parameter.clone());
        p.2.push([r.s1, r.s1_conf, r.st, r.st_conf]);
    }
    if panels.is_empty() {
        let metrics: Vec<&str> = table.rows.iter().map(|r| r.metric.as_str()).collect();
        return Err(ReportError::NoData {
            what: format!(
                "no indices of {} in {} (metrics there: {})",
                metric.unwrap_or("any metric"),
                path.display(),
                metrics.join(", ")
            ),
        });
    }
    if panels.len() > MAX_PANELS {
        return Err(ReportError::NoData {
            what: format!(
                "{} groups are more panels than one figure holds ({MAX_PANELS}): choose one --metric, or fewer --by keys in `sweep sensitivity`",
                panels.len()
            ),
        });
    }
    let intervals = panels
        .iter()
        .flat_map(|p| &p.2)
        .any(|v| v[1].is_finite() || v[3].is_finite());
    Ok(Figure::Sensitivity {
        title: if intervals {
            "Sobol' indices: first order S1 and total ST, 95 % bootstrap intervals".into()
        } else {
            "Sobol' indices: first order S1 and total ST (no intervals: --bootstrap 0)".into()
        },
        panels,
    })
}

/// Draws it.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
) -> DrawResult<()> {
    let (top, rest) = root.split_vertically(60);
    let (title, size) = fit_title(title, top.dim_in_pixel().0);
    let top = top
        .titled(&title, ("sans-serif", size.min(18)))
        .map_err(err)?;
    let font = ("sans-serif", 15).into_font();
    for (k, name) in ["S1 (first order)", "ST (total)"].iter().enumerate() {
        let x = 20 + 200 * k as i32;
        top.draw(&Rectangle::new(
            [(x, 6), (x + 16, 20)],
            colour(k + 1).filled(),
        ))
        .map_err(err)?;
        top.draw(&Text::new(name.to_string(), (x + 22, 5), font.clone()))
            .map_err(err)?;
    }
    let areas = rest.split_evenly((panels.len().max(1), 1));
    for (area, (name, params, values)) in areas.iter().zip(panels) {
        let n = params.len();
        let hi = values
            .iter()
            .flat_map(|v| [v[0] + v[1].max(0.0), v[2] + v[3].max(0.0)])
            .filter(|v| v.is_finite())
            .fold(1.0f64, f64::max)
            * 1.05;
        let lo = values
            .iter()
            .flat_map(|v| [v[0] - v[1].max(0.0), v[2] - v[3].max(0.0)])
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::min);
        let mut chart = ChartBuilder::on(area)
            .caption(name, ("sans-serif", 15))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..n as f64, lo..hi)
            .map_err(err)?;
        let names = params.clone();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n * 2 + 1)
            .x_label_formatter(&move |v| {
                let i = v.floor() as usize;
                if (v - i as f64 - 0.5).abs() < 1e-9 && i < names.len() {
                    names[i].clone()
                } else {
                    String::new()
                }
            })
            .y_desc("index")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        for (k, (value, conf)) in [(0usize, 1usize), (2, 3)].into_iter().enumerate() {
            let c = colour(k + 1);
            let x0 = |i: usize| i as f64 + 0.15 + 0.35 * k as f64;
            chart
                .draw_series(
                    values
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| v[value].is_finite())
                        .map(|(i, v)| {
                            Rectangle::new([(x0(i), 0.0), (x0(i) + 0.33, v[value])], c.filled())
                        }),
                )
                .map_err(err)?;
            for (i, v) in values.iter().enumerate() {
                if v[value].is_finite() && v[conf].is_finite() {
                    let x = x0(i) + 0.165;
                    chart
                        .draw_series(LineSeries::new(
                            [(x, v[value] - v[conf]), (x, v[value] + v[conf])],
                            BLACK.stroke_width(2),
                        ))
                        .map_err(err)?;
                }
            }
        }
        chart
            .draw_series(LineSeries::new(
                [(0.0, 0.0), (n as f64, 0.0)],
                BLACK.stroke_width(1),
            ))
            .map_err(err)?;
    }
    Ok(())
}
