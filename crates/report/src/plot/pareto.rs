//! Comfort against road holding: every ok configuration (one colour per value of a
//! column, e.g. one per model), one panel and one front per road (a front across roads
//! would compare a step with a random road), the non-dominated ones highlighted and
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
    by: Option<&str>,
) -> Result<Figure, ReportError> {
    let t = &results.table;
    let ftext = filters_text(&req.filters);
    let (xv, yv) = (t.num(xc)?, t.num(yc)?);
    let rows = ok_rows(t, &req.filters)?;
    // Replicates of one configuration (model, road, speed and every swept axis) are one
    // point, their mean: the front is a design choice, not a road realisation.
    let axes = results.swept_axes();
    let models = t.str(col::MODEL)?;
    let mut index: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    // Per configuration, in first-seen order: its first row, its runs' (x, y) (the
    // point is their mean, the whiskers their sd), their replicates (for the CSV) and the
    // runs planned (for n_ok/n).
    struct Config {
        first: usize,
        xy: Vec<(f64, f64)>,
        replicates: Vec<String>,
        planned: usize,
    }
    let mut configs: Vec<Config> = Vec::new();
    let key_of = |r: usize| -> Result<String, ReportError> {
        let mut key = format!(
            "{}|{}|{}",
            models[r].clone().unwrap_or_default(),
            road_label(t, r)?,
            t.columns[col::SPEED_MPS].text(r)
        );
        for a in &axes {
            key.push('|');
            key.push_str(&t.columns[a].text(r));
        }
        Ok(key)
    };
    // Runs planned per configuration (every status), for n_ok/n.
    let mut planned: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for r in t.select(&req.filters)? {
        *planned.entry(key_of(r)?).or_default() += 1;
    }
    for &r in &rows {
        let (Some(x), Some(y)) = (xv[r], yv[r]) else {
            continue;
        };
        let key = key_of(r)?;
        let rep = t
            .columns
            .get(col::REPLICATE)
            .map(|c| c.text(r))
            .unwrap_or_default();
        match index.get(&key) {
            Some(&i) => {
                configs[i].xy.push((x, y));
                configs[i].replicates.push(rep);
            }
            None => {
                let planned = planned.get(&key).copied().unwrap_or(1);
                index.insert(key, configs.len());
                configs.push(Config {
                    first: r,
                    xy: vec![(x, y)],
                    replicates: vec![rep],
                    planned,
                });
            }
        }
    }
    // The mean: the runs summed in their order from the first.
    let pts: Vec<(usize, f64, f64)> = configs
        .iter()
        .map(|c| {
            let (sx, sy) = c.xy[1..]
                .iter()
                .fold(c.xy[0], |(a, b), &(x, y)| (a + x, b + y));
            let n = c.xy.len() as f64;
            (c.first, sx / n, sy / n)
        })
        .collect();
    let by_first: std::collections::HashMap<usize, &Config> =
        configs.iter().map(|c| (c.first, c)).collect();
    let runs = |r: usize| by_first.get(&r).map_or(0, |c| c.xy.len());
    let replicates_of = |r: usize| -> String {
        by_first.get(&r).map_or_else(String::new, |c| {
            let reps: Vec<&str> = c
                .replicates
                .iter()
                .map(String::as_str)
                .filter(|r| !r.is_empty())
                .collect();
            reps.join(";")
        })
    };
    // The standard deviations of x and y over a configuration's runs (two or more).
    let spread_of = |r: usize| -> Option<(f64, f64)> {
        let c = by_first.get(&r)?;
        let xs: Vec<f64> = c.xy.iter().map(|p| p.0).collect();
        let ys: Vec<f64> = c.xy.iter().map(|p| p.1).collect();
        Some((crate::groups::sd(&xs)?, crate::groups::sd(&ys)?))
    };
    if pts.is_empty() {
        return Err(ReportError::NoData {
            what: format!("Pareto front: no ok run{ftext}"),
        });
    }
    // One front per road, in first-seen order.
    let mut roads: Vec<String> = Vec::new();
    let mut road_of: Vec<String> = Vec::with_capacity(pts.len());
    for p in &pts {
        let road = road_label(t, p.0)?;
        if !roads.contains(&road) {
            roads.push(road.clone());
        }
        road_of.push(road);
    }
    let mut table = String::from("run_id,runs,replicates,model,road");
    for a in &axes {
        table.push(',');
        table.push_str(a);
    }
    table.push_str(&format!(",{xc},{yc}\n"));
    let ids = t.num(col::RUN_ID)?;
    let values = by.map(|b| t.str(b)).transpose()?;
    let names: Vec<String> = match by {
        None => vec!["ok runs".to_string()],
        Some(b) => t.distinct_str(b, &rows)?,
    };
    let mut panels: Vec<Panel> = Vec::with_capacity(roads.len());
    let mut non_dominated = 0;
    for road in &roads {
        let in_road: Vec<(usize, f64, f64)> = pts
            .iter()
            .zip(&road_of)
            .filter(|(_, r)| *r == road)
            .map(|(p, _)| *p)
            .collect();
        let front_rows = pareto_front(&in_road);
        non_dominated += front_rows.len();
        for &(r, x, y) in &front_rows {
            table.push_str(&format!(
                "{},{},{},{},{}",
                ids[r].map(|v| v as u64).unwrap_or_default(),
                runs(r),
                replicates_of(r),
                models[r].clone().unwrap_or_default(),
                road
            ));
            for a in &axes {
                table.push(',');
                table.push_str(&t.columns[a].text(r));
            }
            table.push_str(&format!(",{x},{y}\n"));
        }
        // The points, grouped by `by` (one group of all ok runs without it).
        let groups: Vec<(String, Vec<(f64, f64)>)> = names
            .iter()
            .map(|name| {
                let members = in_road
                    .iter()
                    .filter(|p| values.is_none_or(|v| v[p.0].as_deref() == Some(name.as_str())))
                    .map(|p| (p.1, p.2))
                    .collect();
                (name.clone(), members)
            })
            .collect();
        panels.push((
            road.clone(),
            groups,
            front_rows.iter().map(|p| (p.1, p.2)).collect(),
            front_rows.iter().map(|p| spread_of(p.0)).collect(),
        ));
    }
    Ok(Figure::Pareto {
        title: format!(
            "Comfort vs road holding: {} configurations (n_ok/n {} runs each), {non_dominated} non-dominated (one front per road){ftext}",
            pts.len(),
            counts_text(
                &configs
                    .iter()
                    .map(|c| (c.xy.len(), c.planned))
                    .collect::<Vec<_>>()
            ),
        ),
        x_label: label(xc),
        y_label: label(yc),
        panels,
        table,
    })
}

/// One road's panel: its label, the points per group, its front, and the front points'
/// spread (the sd of x and y over each point's runs, where it has two or more).
pub(super) type Panel = (
    String,
    Vec<(String, Vec<(f64, f64)>)>,
    Vec<(f64, f64)>,
    Vec<Option<(f64, f64)>>,
);

/// Draws it: one panel per road, in a grid, each on its own scale.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    labels: (&str, &str),
    panels: &[Panel],
) -> DrawResult<()> {
    if panels.len() == 1 {
        let (road, groups, front, spread) = &panels[0];
        return draw_panel(
            root,
            &format!("{title} -- {road}"),
            labels,
            groups,
            (front, spread),
            true,
        );
    }
    let (top, rest) = root.split_vertically(70);
    let (title, size) = fit_title(title, top.dim_in_pixel().0);
    let top = top
        .titled(&title, ("sans-serif", size.min(18)))
        .map_err(err)?;
    // One legend for every panel, in a row under the title, so that it hides no point.
    let font = ("sans-serif", 14).into_font();
    let names: Vec<&str> = panels[0].1.iter().map(|g| g.0.as_str()).collect();
    let single = names.len() == 1;
    let mut x = 20;
    for (i, name) in names.iter().enumerate() {
        let c = if single {
            RGBColor(160, 160, 160)
        } else {
            colour(i)
        };
        top.draw(&Circle::new((x + 6, 14), 5, c.filled()))
            .map_err(err)?;
        top.draw(&Text::new(name.to_string(), (x + 16, 6), font.clone()))
            .map_err(err)?;
        x += 36 + 8 * name.len() as i32;
    }
    let front_colour = if single { colour(1) } else { BLACK };
    top.draw(&Circle::new((x + 6, 14), 6, front_colour.stroke_width(2)))
        .map_err(err)?;
    top.draw(&Text::new(FRONT_LABEL, (x + 16, 6), font))
        .map_err(err)?;
    let cols = (panels.len() as f64).sqrt().ceil() as usize;
    let rows = panels.len().div_ceil(cols);
    let areas = rest.split_evenly((rows, cols));
    for (area, (road, groups, front, spread)) in areas.iter().zip(panels) {
        draw_panel(area, road, labels, groups, (front, spread), false)?;
    }
    Ok(())
}

/// A panel's front points and their spread (see [`Panel`]).
type Front<'a> = (&'a [(f64, f64)], &'a [Option<(f64, f64)>]);

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    groups: &[(String, Vec<(f64, f64)>)],
    (front, spread): Front<'_>,
    with_legend: bool,
) -> DrawResult<()> {
    let all = || groups.iter().flat_map(|g| g.1.iter());
    // The whiskers' ends stay inside the axes.
    let ends = || {
        front.iter().zip(spread).flat_map(|(p, s)| {
            let (sx, sy) = s.unwrap_or((0.0, 0.0));
            [(p.0 - sx, p.1 - sy), (p.0 + sx, p.1 + sy)]
        })
    };
    let (x0, x1) = bounds(all().map(|p| p.0).chain(ends().map(|p| p.0)));
    let (y0, y1) = bounds(all().map(|p| p.1).chain(ends().map(|p| p.1)));
    let mut chart = xy_chart(
        area,
        title,
        (x_label, y_label),
        (x0..x1, y0..y1),
        true,
        false,
    )?;
    let single = groups.len() == 1;
    for (i, (name, points)) in groups.iter().enumerate() {
        // One group: grey, so the front stands out; several: a colour each.
        let c = if single {
            RGBColor(160, 160, 160)
        } else {
            colour(i)
        };
        if points.is_empty() {
            continue;
        }
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 3, c.filled())))
            .map_err(err)?
            .label(name.as_str())
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
    }
    let front_colour = if single { colour(1) } else { BLACK };
    chart
        .draw_series(LineSeries::new(
            front.iter().copied(),
            front_colour.stroke_width(2),
        ))
        .map_err(err)?;
    chart
        .draw_series(
            front
                .iter()
                .map(|&p| Circle::new(p, 5, front_colour.stroke_width(2))),
        )
        .map_err(err)?
        .label("non-dominated, ±1 sd over its runs")
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, front_colour.stroke_width(2)));
    // The front points' spread over their runs (random-road replicates): +-1 sd in x
    // and in y.
    for (&(x, y), s) in front.iter().zip(spread) {
        let Some((sx, sy)) = *s else { continue };
        for seg in [[(x - sx, y), (x + sx, y)], [(x, y - sy), (x, y + sy)]] {
            chart
                .draw_series(LineSeries::new(seg, front_colour.stroke_width(1)))
                .map_err(err)?;
        }
    }
    if with_legend {
        legend(&mut chart)?;
    }
    Ok(())
}

/// The legend entry of the front.
const FRONT_LABEL: &str = "non-dominated (the road's front; whiskers ±1 sd over its runs)";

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
