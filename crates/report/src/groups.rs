//! The report's statistics: runs grouped by road, model and configuration (every
//! combination of the swept axes' values), `n_ok/n`, the replicates' spread, the paired
//! improvement, and the tables built from them (road holding, best configuration).

use crate::data::Table;
use crate::plot::{label, road_label};
use crate::report::{mean, sig, ROAD_HOLDING_METRICS};
use crate::ReportError;
use quarter_sweep_io::columns as col;
use std::collections::BTreeMap;
use std::fmt::Write as _;

pub(crate) struct Groups {
    /// Road labels in first-seen order.
    pub(crate) roads: Vec<String>,
    /// Models in first-seen order.
    pub(crate) models: Vec<String>,
    /// `(road, model)` -> ok rows.
    pub(crate) ok: BTreeMap<(String, String), Vec<usize>>,
    /// `(road, model)` -> its configurations (one per combination of the swept axes'
    /// values), in first-seen order: no two speeds or parameter values are pooled.
    pub(crate) cells: BTreeMap<(String, String), Vec<Cell>>,
}

/// The runs of one configuration of a model on a road (its replicates).
pub(crate) struct Cell {
    /// `key=value` of every swept axis that the runs have (empty for none), e.g.
    /// `speed_mps=20, p0_pa=600000`.
    pub(crate) config: String,
    /// The ok runs.
    pub(crate) ok: Vec<usize>,
    /// Every run, ok or not.
    pub(crate) all: Vec<usize>,
}

impl Cell {
    /// `n_ok/n`.
    pub(crate) fn count(&self) -> String {
        format!("{}/{}", self.ok.len(), self.all.len())
    }
}

/// The `key=value` pairs of a configuration label.
pub(crate) fn pairs(config: &str) -> Vec<&str> {
    config.split(", ").filter(|p| !p.is_empty()).collect()
}

pub(crate) fn groups(t: &Table, axes: &[String]) -> Result<Groups, ReportError> {
    let models = t.str(col::MODEL)?;
    let status = t.str(col::STATUS)?;
    let mut g = Groups {
        roads: Vec::new(),
        models: Vec::new(),
        ok: BTreeMap::new(),
        cells: BTreeMap::new(),
    };
    for r in 0..t.rows {
        let road = road_label(t, r)?;
        let model = models[r].clone().unwrap_or_default();
        if !g.roads.contains(&road) {
            g.roads.push(road.clone());
        }
        if !g.models.contains(&model) {
            g.models.push(model.clone());
        }
        let ok = status[r].as_deref() == Some(col::STATUS_OK);
        let entry = g.ok.entry((road.clone(), model.clone())).or_default();
        if ok {
            entry.push(r);
        }
        let config: Vec<String> = axes
            .iter()
            .filter_map(|a| {
                let text = t.columns.get(a)?.text(r);
                (!text.is_empty()).then(|| format!("{a}={text}"))
            })
            .collect();
        let config = config.join(", ");
        let cells = g.cells.entry((road, model)).or_default();
        let cell = match cells.iter().position(|c| c.config == config) {
            Some(i) => &mut cells[i],
            None => {
                cells.push(Cell {
                    config,
                    ok: Vec::new(),
                    all: Vec::new(),
                });
                cells.last_mut().expect("just pushed")
            }
        };
        cell.all.push(r);
        if ok {
            cell.ok.push(r);
        }
    }
    Ok(g)
}

/// A configuration for a table cell (`-` for none).
pub(crate) fn config_cell(config: &str) -> &str {
    if config.is_empty() {
        "-"
    } else {
        config
    }
}

/// Per road and model with several configurations: the one with the lowest mean
/// `rms_acc_m_s2`, and whether it sits on the edge of the grid (an axis of 3 or more
/// values at its smallest or largest: the optimum may lie beyond the grid).
pub(crate) fn best_configuration_table(
    md: &mut String,
    t: &Table,
    g: &Groups,
) -> Result<(), ReportError> {
    let mut lines = Vec::new();
    for road in &g.roads {
        for model in &g.models {
            let Some(cells) = g.cells.get(&(road.clone(), model.clone())) else {
                continue;
            };
            if cells.len() < 2 {
                continue;
            }
            let mut best: Option<(&Cell, f64)> = None;
            for c in cells {
                if let Some(v) = mean_of(t, &c.ok, col::RMS_ACC_M_S2)? {
                    if best.is_none_or(|(_, b)| v < b) {
                        best = Some((c, v));
                    }
                }
            }
            let Some((c, _)) = best else { continue };
            let mut edges = Vec::new();
            for pair in pairs(&c.config) {
                let Some((key, value)) = pair.split_once('=') else {
                    continue;
                };
                let mut values: Vec<f64> = cells
                    .iter()
                    .flat_map(|o| {
                        pairs(&o.config)
                            .into_iter()
                            .map(str::to_string)
                            .collect::<Vec<_>>()
                    })
                    .filter_map(|p| {
                        let (k, v) = p.split_once('=')?;
                        (k == key).then(|| v.parse::<f64>().ok()).flatten()
                    })
                    .collect();
                values.sort_by(f64::total_cmp);
                values.dedup();
                let Ok(x) = value.parse::<f64>() else {
                    continue;
                };
                if values.len() >= 3 {
                    if x == values[0] {
                        edges.push(format!("{key} at its smallest"));
                    } else if x == values[values.len() - 1] {
                        edges.push(format!("{key} at its largest"));
                    }
                }
            }
            let edge = if edges.is_empty() {
                "no".to_string()
            } else {
                format!("yes: {}", edges.join(", "))
            };
            lines.push(format!(
                "| {road} | {model} | {} | {} | {} | {edge} |",
                config_cell(&c.config),
                c.count(),
                mean_sd_cell(t, &c.ok, col::RMS_ACC_M_S2)?
            ));
        }
    }
    if lines.is_empty() {
        return Ok(());
    }
    let _ = writeln!(md, "## Best configuration per road and model\n");
    let _ = writeln!(
        md,
        "The configuration with the lowest mean `rms_acc_m_s2` (`± sd` across its \
         replicates); \"on the edge\" names an axis of 3 or more values at its smallest or \
         largest value: the optimum may lie outside the grid, so extend it there.\n"
    );
    let _ = writeln!(
        md,
        "| road | model | configuration | n_ok/n | rms_acc (m/s^2) | on the edge |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for l in lines {
        let _ = writeln!(md, "{l}");
    }
    let _ = writeln!(md);
    Ok(())
}

/// The run-by-run improvement of `metric`: for each of `rows`, `100 (b - v) / b` against
/// the run of `base` on the same road realisation (the same replicate, and the same value
/// of every swept axis, `axes`, that both runs have: speed, road keys, shared car
/// parameters); a run without a pair is left out. The report's improvement is their mean,
/// its spread their standard deviation.
pub(crate) fn paired_values(
    t: &Table,
    rows: &[usize],
    base: &[usize],
    metric: &str,
    axes: &[String],
) -> Result<Vec<f64>, ReportError> {
    let v = t.num(metric)?;
    let keys: Vec<&crate::data::Column> = std::iter::once(col::REPLICATE)
        .chain(axes.iter().map(String::as_str))
        .filter_map(|k| t.columns.get(k))
        .collect();
    let same = |a: usize, b: usize| {
        keys.iter().all(|c| {
            let (x, y) = (c.text(a), c.text(b));
            x == y || x.is_empty() || y.is_empty()
        })
    };
    let mut xs = Vec::new();
    for &r in rows {
        let Some(b) = base.iter().find(|&&b| same(b, r)) else {
            continue;
        };
        if let (Some(x), Some(y)) = (v[r], v[*b]) {
            if y != 0.0 {
                xs.push(100.0 * (y - x) / y);
            }
        }
    }
    Ok(xs)
}

/// The sample standard deviation of `xs` (`None` for fewer than 2).
pub(crate) fn sd(xs: &[f64]) -> Option<f64> {
    if xs.len() < 2 {
        return None;
    }
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    Some((xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt())
}

/// Two significant digits (for a spread beside a four-digit mean).
pub(crate) fn sig2(x: f64) -> String {
    crate::report::significant(x, 2)
}

/// A table cell of values across replicates: `mean ± sd` (the sample standard
/// deviation, two significant digits), the mean alone for one value, `-` for none;
/// `fmt` writes the mean.
pub(crate) fn spread_cell(xs: &[f64], fmt: impl Fn(f64) -> String) -> String {
    spread_text(xs, fmt, sig2).unwrap_or_else(|| "-".into())
}

/// `mean ± sd` with the mean written by `mean_fmt` and the sample standard deviation by
/// `sd_fmt`, the mean alone for one value; `None` for none.
pub(crate) fn spread_text(
    xs: &[f64],
    mean_fmt: impl Fn(f64) -> String,
    sd_fmt: impl Fn(f64) -> String,
) -> Option<String> {
    let m = mean(xs)?;
    Some(match sd(xs) {
        None => mean_fmt(m),
        Some(s) => format!("{} ± {}", mean_fmt(m), sd_fmt(s)),
    })
}

/// The values of `metric` over `rows` (nulls left out).
pub(crate) fn values_of(t: &Table, rows: &[usize], metric: &str) -> Result<Vec<f64>, ReportError> {
    let v = t.num(metric)?;
    Ok(rows.iter().filter_map(|&r| v[r]).collect())
}

/// [`spread_cell`] of `metric` over `rows`, the mean in four significant digits.
pub(crate) fn mean_sd_cell(t: &Table, rows: &[usize], metric: &str) -> Result<String, ReportError> {
    Ok(spread_cell(&values_of(t, rows, metric)?, sig))
}

pub(crate) fn mean_of(t: &Table, rows: &[usize], metric: &str) -> Result<Option<f64>, ReportError> {
    Ok(mean(&values_of(t, rows, metric)?))
}

/// The road-holding table: per road and model (and tire contact law, when the sweep
/// has both), the means over ok runs. Skipped for results written before the columns
/// existed.
pub(crate) fn road_holding_table(
    md: &mut String,
    t: &Table,
    g: &Groups,
) -> Result<(), ReportError> {
    if ROAD_HOLDING_METRICS.iter().any(|m| t.num(m).is_err()) {
        return Ok(());
    }
    let contact = t.str("contact").ok();
    let _ = writeln!(
        md,
        "## Road holding per road and model
"
    );
    let _ = writeln!(
        md,
        "Means over the ok runs: `dlc` = RMS dynamic tire force / static load W; the \
         smallest contact force `W - F_t` (0: the wheel left the road; negative: a bilateral \
         tire pulled it down); the share of the window in the air; lift-offs per run; \
         `± sd`: the standard deviation across the replicates.\n"
    );
    let heads: Vec<String> = ROAD_HOLDING_METRICS.iter().map(|m| label(m)).collect();
    let with_contact = contact.is_some();
    let _ = writeln!(
        md,
        "| road | model | configuration |{} n_ok/n | {} |",
        if with_contact { " contact |" } else { "" },
        heads.join(" | ")
    );
    let _ = writeln!(
        md,
        "|---|---|---|{}---|{}",
        if with_contact { "---|" } else { "" },
        "---|".repeat(heads.len())
    );
    let laws: Vec<Option<String>> = match contact {
        Some(c) => {
            let mut v: Vec<Option<String>> = Vec::new();
            for x in c {
                if !v.contains(x) {
                    v.push(x.clone());
                }
            }
            v
        }
        None => vec![None],
    };
    for road in &g.roads {
        for model in &g.models {
            let Some(cells) = g.cells.get(&(road.clone(), model.clone())) else {
                continue;
            };
            for c in cells {
                for law in &laws {
                    let of_law = |r: &usize| contact.is_none_or(|c| c[*r] == *law);
                    let rows: Vec<usize> = c.ok.iter().copied().filter(of_law).collect();
                    let planned = c.all.iter().filter(|r| of_law(r)).count();
                    if rows.is_empty() {
                        continue;
                    }
                    let cells: Result<Vec<String>, ReportError> = ROAD_HOLDING_METRICS
                        .iter()
                        .map(|m| mean_sd_cell(t, &rows, m))
                        .collect();
                    let law = law.as_ref().map(|l| format!(" {l} |")).unwrap_or_default();
                    let _ = writeln!(
                        md,
                        "| {road} | {model} | {} |{law} {}/{planned} | {} |",
                        config_cell(&c.config),
                        rows.len(),
                        cells?.join(" | ")
                    );
                }
            }
        }
    }
    let _ = writeln!(md);
    Ok(())
}
