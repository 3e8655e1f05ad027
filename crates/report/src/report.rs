//! `DIR.report/report.md`: the seed study's tables and figures, from a results directory.

use quarter_sweep_io::columns as col;
use std::fmt::Write as _;
use std::path::PathBuf;

use crate::data::Results;
use crate::groups::{
    best_configuration_table, config_cell, groups, mean_sd_cell, paired_values, pairs,
    road_holding_table, Cell,
};
use crate::plot::{label, plot, PlotKind, PlotRequest};
use crate::ReportError;

/// The RMS and comfort metrics of the report's per-road table, in column order.
pub const REPORT_METRICS: [&str; 7] = [
    col::RMS_ACC_M_S2,
    col::RMS_DISP_M,
    col::RMS_TIRE_FORCE_N,
    col::PEAK_ACC_M_S2,
    col::RMS_TRAVEL_M,
    col::RMS_ACC_WK_M_S2,
    col::VDV_M_S1_75,
];

/// The road-holding metrics of the report's second per-road table, in column order.
pub const ROAD_HOLDING_METRICS: [&str; 4] = [
    col::DLC,
    col::MIN_CONTACT_FORCE_N,
    col::AIRBORNE_FRACTION,
    col::LIFT_OFFS,
];

/// Step characteristics, in the seed's Section 7 order plus the 10-90 % rise and the
/// settling time.
const STEP_METRICS: [&str; 6] = [
    col::DELAY_TIME_S,
    col::RISE_TIME_S,
    col::RISE_TIME_10_90_S,
    col::PEAK_TIME_S,
    col::OVERSHOOT_PCT,
    col::SETTLING_TIME_S,
];

/// Metrics compared against the baseline.
const IMPROVEMENT_METRICS: [&str; 5] = [
    col::RMS_ACC_M_S2,
    col::RMS_DISP_M,
    col::RMS_TIRE_FORCE_N,
    col::PEAK_ACC_M_S2,
    col::RMS_ACC_WK_M_S2,
];

/// The baseline of the improvement tables (the seed's).
const BASELINE: &str = "linear_passive";

/// What [`write_report`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportSummary {
    /// `DIR.report/report.md`.
    pub report: PathBuf,
    /// Figures (and tables) under `DIR.report/figures/`.
    pub figures: Vec<PathBuf>,
}

/// Four significant digits, plain notation where readable.
pub(crate) fn sig(x: f64) -> String {
    significant(x, 4)
}

/// `digits` significant digits (1 or more), plain notation from 0.001 to 99999.
pub(crate) fn significant(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    let after = digits.saturating_sub(1);
    if (-3..5).contains(&mag) {
        let decimals = (after as i32 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.after$e}")
    }
}

/// The paired improvement's cell: `+12.3 ± 1.4 %` (mean and sd of the run-by-run
/// values, in points), `+12.3 %` for one run, `-` for none.
pub(crate) fn improvement_cell(xs: &[f64]) -> String {
    crate::groups::spread_text(xs, |m| format!("{m:+.1}"), |s| format!("{s:.1}"))
        .map_or_else(|| "-".into(), |t| format!("{t} %"))
}

pub(crate) fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Writes `DIR.report/report.md` and its figures under `DIR.report/figures/`; with a
/// claims file (its path and its claims), a "Claims" table after the run counts.
pub fn write_report(
    results: &Results,
    claims: Option<(&std::path::Path, &crate::claims::Claims)>,
) -> Result<ReportSummary, ReportError> {
    let t = &results.table;
    let axes = results.swept_axes();
    // Configurations also split on a swept word parameter (`contact`).
    let mut config_axes = axes.clone();
    config_axes.extend(results.swept_word_axes());
    let g = groups(t, &config_axes)?;
    let layout = quarter_sweep_io::Layout::new(&results.dir, None);
    let fig_dir = layout.figures_dir();
    let mut figures = Vec::new();
    let mut md = String::new();
    let name = results
        .spec
        .as_deref()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("name:").map(|n| n.trim().to_string()))
        })
        .unwrap_or_else(|| results.dir.display().to_string());
    let _ = writeln!(md, "# Sweep report: {name}\n");
    let _ = writeln!(
        md,
        "Written by `sweep report` (quarter-sweep {}) from `{}`: {} runs. Every number \
         below is read from the Parquet files; where several runs share a cell (random-road \
         replicates), the cell is their mean ± their standard deviation and `n_ok/n` says \
         how many.\n",
        results.version.as_deref().unwrap_or("?"),
        results.dir.display(),
        t.rows
    );

    // Run status.
    let status = t.str(col::STATUS)?;
    let mut statuses: Vec<String> = Vec::new();
    for s in status.iter().flatten() {
        if !statuses.contains(s) {
            statuses.push(s.clone());
        }
    }
    let _ = writeln!(md, "## Runs\n");
    let _ = writeln!(md, "| model | {} |", statuses.join(" | "));
    let _ = writeln!(md, "|---|{}", "---|".repeat(statuses.len()));
    let models_col = t.str(col::MODEL)?;
    for model in &g.models {
        let counts: Vec<String> = statuses
            .iter()
            .map(|s| {
                (0..t.rows)
                    .filter(|&r| {
                        models_col[r].as_deref() == Some(model) && status[r].as_deref() == Some(s)
                    })
                    .count()
                    .to_string()
            })
            .collect();
        let _ = writeln!(md, "| {model} | {} |", counts.join(" | "));
    }
    let _ = writeln!(md);

    if let Some((file, claims)) = claims {
        let verdicts = crate::claims::evaluate_with_axes(claims, t, &axes)?;
        crate::claims::claims_section(&mut md, &verdicts, file);
        figures.extend(crate::claims_where::where_section(
            &mut md,
            claims,
            t,
            &g,
            &config_axes,
            &fig_dir,
        )?);
    }

    // Step characteristics (seed Section 7).
    let step_roads: Vec<&String> = g.roads.iter().filter(|r| r.as_str() == "step").collect();
    if !step_roads.is_empty() {
        let _ = writeln!(md, "## Step response (seed Section 7)\n");
        let _ = writeln!(
            md,
            "Ogata's characteristics of `x_s` on the step road, times from the step.\n"
        );
        let heads: Vec<String> = STEP_METRICS.iter().map(|m| label(m)).collect();
        let _ = writeln!(
            md,
            "| model | configuration | n_ok/n | {} |",
            heads.join(" | ")
        );
        let _ = writeln!(md, "|---|---|---|{}", "---|".repeat(heads.len()));
        for model in &g.models {
            for c in &g.cells[&("step".to_string(), model.clone())] {
                let cells: Result<Vec<String>, ReportError> = STEP_METRICS
                    .iter()
                    .map(|m| mean_sd_cell(t, &c.ok, m))
                    .collect();
                let _ = writeln!(
                    md,
                    "| {model} | {} | {} | {} |",
                    config_cell(&c.config),
                    c.count(),
                    cells?.join(" | ")
                );
            }
        }
        let _ = writeln!(md);
    }

    // RMS per model and road.
    let _ = writeln!(md, "## RMS and comfort per road and model\n");
    let _ = writeln!(
        md,
        "Means over the ok runs of each configuration (`n_ok/n`: ok runs of those planned); \
         `± sd` is the standard deviation across them (random-road replicates).\n"
    );
    let heads: Vec<String> = REPORT_METRICS.iter().map(|m| label(m)).collect();
    let _ = writeln!(
        md,
        "| road | model | configuration | n_ok/n | {} | comfort (ISO 2631-1) |",
        heads.join(" | ")
    );
    let _ = writeln!(md, "|---|---|---|---|{}---|", "---|".repeat(heads.len()));
    let comfort = t.str(col::COMFORT_CLASS).ok();
    for road in &g.roads {
        for model in &g.models {
            let Some(configs) = g.cells.get(&(road.clone(), model.clone())) else {
                continue;
            };
            for c in configs {
                let rows = &c.ok;
                let cells: Result<Vec<String>, ReportError> = REPORT_METRICS
                    .iter()
                    .map(|m| mean_sd_cell(t, rows, m))
                    .collect();
                // The most frequent label among the runs.
                let label_of = comfort.map(|cl| {
                    let mut counts: Vec<(String, usize)> = Vec::new();
                    for &r in rows {
                        if let Some(l) = &cl[r] {
                            match counts.iter_mut().find(|(k, _)| k == l) {
                                Some((_, n)) => *n += 1,
                                None => counts.push((l.clone(), 1)),
                            }
                        }
                    }
                    counts
                        .into_iter()
                        .max_by_key(|(_, n)| *n)
                        .map(|(l, _)| l)
                        .unwrap_or_else(|| "-".into())
                });
                let _ = writeln!(
                    md,
                    "| {road} | {model} | {} | {} | {} | {} |",
                    config_cell(&c.config),
                    c.count(),
                    cells?.join(" | "),
                    label_of.unwrap_or_else(|| "-".into())
                );
            }
        }
    }
    let _ = writeln!(md);
    road_holding_table(&mut md, t, &g)?;

    // Improvements relative to the baseline.
    if g.models.iter().any(|m| m == BASELINE) {
        let _ = writeln!(md, "## Improvement relative to {BASELINE}\n");
        let _ = writeln!(
            md,
            "`100 (baseline - model) / baseline` for each run against the baseline's run on the \
             same road realisation (the same replicate of the same road), then the mean over \
             the configuration's runs: positive is a reduction; `± sd` is the standard \
             deviation of the run-by-run improvement across the replicates, in points. \
             `scripts/load_results.py` computes the same numbers.\n"
        );
        let heads: Vec<String> = IMPROVEMENT_METRICS.iter().map(|m| label(m)).collect();
        let _ = writeln!(
            md,
            "| road | model | configuration | n_ok/n | {} |",
            heads.join(" | ")
        );
        let _ = writeln!(md, "|---|---|---|---|{}", "---|".repeat(heads.len()));
        for road in &g.roads {
            let base_cells = g.cells.get(&(road.clone(), BASELINE.to_string()));
            for model in g.models.iter().filter(|m| m.as_str() != BASELINE) {
                let Some(configs) = g.cells.get(&(road.clone(), model.clone())) else {
                    continue;
                };
                for c in configs {
                    // The baseline's configuration on the same road: its axes' values
                    // (speed, road keys; not the parameters it does not have) equal.
                    let mine = pairs(&c.config);
                    let base: Vec<&Cell> = base_cells
                        .into_iter()
                        .flatten()
                        .filter(|b| pairs(&b.config).iter().all(|p| mine.contains(p)))
                        .collect();
                    let base_cell = (base.len() == 1).then(|| base[0]);
                    let cells: Result<Vec<String>, ReportError> = IMPROVEMENT_METRICS
                        .iter()
                        .map(|m| {
                            Ok(match base_cell {
                                Some(b) => {
                                    improvement_cell(&paired_values(t, &c.ok, &b.ok, m, &axes)?)
                                }
                                None => "-".into(),
                            })
                        })
                        .collect();
                    let _ = writeln!(
                        md,
                        "| {road} | {model} | {} | {} | {} |",
                        config_cell(&c.config),
                        c.count(),
                        cells?.join(" | ")
                    );
                }
            }
        }
        let _ = writeln!(md);
    }

    best_configuration_table(&mut md, t, &g)?;

    // Figures.
    let _ = writeln!(md, "## Figures\n");
    let mut draw = |md: &mut String,
                    kind: PlotKind,
                    file: &str,
                    filters: Vec<(String, String)>,
                    caption: String|
     -> Result<(), ReportError> {
        let out = fig_dir.join(file);
        let size = match kind {
            PlotKind::Timeseries { .. } => (1000, 900),
            PlotKind::Improvement { .. } => (1200, 520),
            _ => (900, 650),
        };
        let written = plot(
            results,
            &PlotRequest {
                kind,
                filters,
                out,
                size,
            },
        )?;
        let _ = writeln!(md, "![{caption}](figures/{file})\n\n*{caption}*\n");
        figures.extend(written);
        Ok(())
    };
    if let Some(ts) = &results.timeseries {
        let ids = t.num(col::RUN_ID)?;
        let roads_col = t.str(col::ROAD)?;
        let recorded: std::collections::BTreeSet<u64> = ts
            .num(col::RUN_ID)?
            .iter()
            .flatten()
            .map(|v| *v as u64)
            .collect();
        let mut kinds: Vec<String> = Vec::new();
        for r in 0..t.rows {
            if ids[r].is_some_and(|id| recorded.contains(&(id as u64))) {
                if let Some(k) = &roads_col[r] {
                    if !kinds.contains(k) {
                        kinds.push(k.clone());
                    }
                }
            }
        }
        for k in kinds {
            draw(
                &mut md,
                PlotKind::Timeseries {
                    road: Some(k.clone()),
                    // The step and the bump are events: zoom on them.
                    t_range: (k == "step" || k == "bump").then_some(crate::TimeRange::Event),
                },
                &format!("timeseries_{k}.png"),
                vec![],
                format!("Time histories on the {k} road: x_s, a_s and dynamic tire force of the recorded runs"),
            )?;
        }
    }
    if g.models.iter().any(|m| m == BASELINE) && g.models.len() > 1 {
        draw(
            &mut md,
            PlotKind::Improvement {
                baseline: BASELINE.into(),
                metrics: vec![
                    col::RMS_ACC_M_S2.into(),
                    col::RMS_DISP_M.into(),
                    col::RMS_TIRE_FORCE_N.into(),
                ],
            },
            "improvement.png",
            vec![],
            format!("RMS reduction relative to {BASELINE}, per road"),
        )?;
    }
    if axes.len() >= 2 {
        for model in &g.models {
            let f = vec![(col::MODEL.to_string(), model.clone())];
            let rows = t.select(&f)?;
            let has = |a: &str| t.num(a).map(|v| rows.iter().any(|&r| v[r].is_some()));
            if has(&axes[0])? && has(&axes[1])? {
                draw(
                    &mut md,
                    PlotKind::Heatmap {
                        metric: col::RMS_ACC_M_S2.into(),
                        x: axes[0].clone(),
                        y: axes[1].clone(),
                    },
                    &format!("heatmap_{model}.png"),
                    f,
                    format!(
                        "RMS body acceleration of {model} over {} x {}",
                        axes[0], axes[1]
                    ),
                )?;
            }
        }
    } else if axes.len() == 1 {
        draw(
            &mut md,
            PlotKind::Line {
                metric: col::RMS_ACC_M_S2.into(),
                x: axes[0].clone(),
                by: col::MODEL.into(),
            },
            "line.png",
            vec![],
            format!("RMS body acceleration against {}", axes[0]),
        )?;
    }
    if g.ok.values().map(Vec::len).sum::<usize>() >= 2 {
        draw(
            &mut md,
            PlotKind::pareto(),
            "pareto.png",
            vec![],
            "Comfort (RMS body acceleration) against road holding (RMS dynamic tire force); the non-dominated runs are listed in figures/pareto.csv".into(),
        )?;
    }

    if let Some(spec) = &results.spec {
        let _ = writeln!(md, "## Spec\n\n```yaml\n{}\n```", spec.trim_end());
    }
    let path = layout.report_dir().join("report.md");
    quarter_sweep_io::write_atomic(&path, md.as_bytes())?;
    Ok(ReportSummary {
        report: path,
        figures,
    })
}
