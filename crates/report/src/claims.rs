//! The seed's claims, checked one by one: a claims file (data: the seed's words, its
//! value or ordering, the tolerance) evaluated against a results table, as the report's
//! "Claims" table. The code knows no seed numbers; they are all in the file.

mod file;

pub use file::{Claim, ClaimKind, Claims, Reading};

use crate::data::Table;
use crate::plot::road_label;
use crate::report::sig;
use crate::ReportError;
use quarter_sweep_io::columns as col;
use std::fmt::Write as _;
use std::path::Path;

/// One evaluated row of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    /// The claim's name.
    pub claim: String,
    /// The seed's section.
    pub section: String,
    /// The seed's value (text).
    pub seed: String,
    /// Ours (text).
    pub ours: String,
    /// The standard deviation of ours across the runs it averages (random-road
    /// replicates; in points for a reduction), or empty.
    pub spread: String,
    /// `n_ok/n`: the ok runs of the claim's models on its roads (at the seed's point) of
    /// those planned.
    pub runs: String,
    /// `reproduced`, `differs`, `holds`, `does not hold`, or `no data`.
    pub verdict: &'static str,
    /// The reason (where it differs), or empty.
    pub reason: String,
}

/// `n_ok/n` of the runs of `models` on `roads` at `point`.
fn runs_text(
    t: &Table,
    roads: &[String],
    models: &[String],
    point: &[(String, f64)],
) -> Result<String, ReportError> {
    let (m, status) = (t.str(col::MODEL)?, t.str(col::STATUS)?);
    let (mut ok, mut all) = (0, 0);
    for r in 0..t.rows {
        let model_in = m[r].as_ref().is_some_and(|x| models.contains(x));
        if model_in && at_point(t, r, point) && roads.contains(&road_label(t, r)?) {
            all += 1;
            if status[r].as_deref() == Some(col::STATUS_OK) {
                ok += 1;
            }
        }
    }
    Ok(format!("{ok}/{all}"))
}

/// Whether row `r` is at `point` (a column the row lacks, or null there, is no
/// constraint).
pub(crate) fn at_point(t: &Table, r: usize, point: &[(String, f64)]) -> bool {
    point.iter().all(|(k, v)| match t.num(k) {
        Ok(col) => col[r].is_none_or(|x| x == *v),
        Err(_) => true,
    })
}

/// The ok runs of `model` on `road` at `point`.
pub(crate) fn ok_rows_at(
    t: &Table,
    road: &str,
    model: &str,
    point: &[(String, f64)],
) -> Result<Vec<usize>, ReportError> {
    let (models, status) = (t.str(col::MODEL)?, t.str(col::STATUS)?);
    let mut rows = Vec::new();
    for r in 0..t.rows {
        if models[r].as_deref() == Some(model)
            && status[r].as_deref() == Some(col::STATUS_OK)
            && road_label(t, r)? == road
            && at_point(t, r, point)
        {
            rows.push(r);
        }
    }
    Ok(rows)
}

/// The mean of `metric` over the ok runs of `model` on `road` at `point`; `None`
/// without any.
fn mean_at(
    t: &Table,
    road: &str,
    model: &str,
    metric: &str,
    point: &[(String, f64)],
) -> Result<Option<f64>, ReportError> {
    crate::groups::mean_of(t, &ok_rows_at(t, road, model, point)?, metric)
}

/// The standard deviation of `metric` over the ok runs of `model` on `road` at `point`,
/// as text (`-` for fewer than 2 runs).
fn sd_text_at(
    t: &Table,
    road: &str,
    model: &str,
    metric: &str,
    point: &[(String, f64)],
) -> Result<String, ReportError> {
    let values = crate::groups::values_of(t, &ok_rows_at(t, road, model, point)?, metric)?;
    Ok(crate::groups::sd(&values)
        .map(crate::groups::sig2)
        .unwrap_or_else(|| "-".into()))
}

/// The spreads of an ordering's sides, `-` for each run without replicates; empty when no
/// side has any.
fn spread_list(parts: &[String]) -> String {
    // The text after a road's `iso8608 C: ` prefix.
    let values = |p: &String| p.rsplit(": ").next().unwrap_or_default().to_string();
    if parts
        .iter()
        .any(|p| values(p).chars().any(|c| c.is_ascii_digit()))
    {
        parts.join("; ")
    } else {
        String::new()
    }
}

/// Evaluates every claim on `t`.
pub fn evaluate(claims: &Claims, t: &Table) -> Result<Vec<Verdict>, ReportError> {
    evaluate_with_axes(claims, t, &[])
}

/// [`evaluate`], pairing the runs of a reduction on the swept `axes` too (the report's
/// improvement).
pub(crate) fn evaluate_with_axes(
    claims: &Claims,
    t: &Table,
    axes: &[String],
) -> Result<Vec<Verdict>, ReportError> {
    let mut out = Vec::new();
    let models = t.str(col::MODEL)?;
    let point = &claims.seed_point;
    let mean =
        |t: &Table, road: &str, model: &str, metric: &str| mean_at(t, road, model, metric, point);
    let ok_rows = |t: &Table, road: &str, model: &str| ok_rows_at(t, road, model, point);
    for c in &claims.claims {
        t.num(&c.metric)?;
        let roads = &c.roads;
        let involved: Vec<String> = match &c.kind {
            ClaimKind::Value { model, .. } => vec![model.clone()],
            ClaimKind::Reduction {
                model, baseline, ..
            } => vec![model.clone(), baseline.clone()],
            ClaimKind::Lower { pairs } => pairs.iter().flatten().cloned().collect(),
            ClaimKind::Best { .. } => models.iter().flatten().cloned().collect(),
        };
        let mut v = Verdict {
            claim: c.claim.clone(),
            section: c.section.clone(),
            seed: String::new(),
            ours: String::new(),
            spread: String::new(),
            runs: runs_text(t, roads, &involved, point)?,
            verdict: "no data",
            reason: String::new(),
        };
        let differs = |v: &mut Verdict, verdict: &'static str, extra: String| {
            v.verdict = verdict;
            let mut parts: Vec<String> = Vec::new();
            if let Some(r) = &c.reason {
                parts.push(r.clone());
            }
            if !extra.is_empty() {
                parts.push(extra);
            }
            v.reason = parts.join("; ");
        };
        match &c.kind {
            ClaimKind::Value {
                model,
                seed_value,
                seed_unit,
                to_seed_unit,
                tolerance_pct,
                reading,
            } => {
                v.seed = format!("{} {seed_unit}", sig(*seed_value));
                if let Some(ours) = mean(t, &roads[0], model, &c.metric)? {
                    let scaled = ours * to_seed_unit.unwrap_or(1.0);
                    v.ours = format!("{} {seed_unit}", sig(scaled));
                    let values =
                        crate::groups::values_of(t, &ok_rows(t, &roads[0], model)?, &c.metric)?;
                    if let Some(s) = crate::groups::sd(&values) {
                        v.spread = format!(
                            "{} {seed_unit}",
                            crate::groups::sig2(s * to_seed_unit.unwrap_or(1.0))
                        );
                    }
                    let off = 100.0 * (scaled - seed_value) / seed_value.abs();
                    if off.abs() <= *tolerance_pct {
                        v.verdict = "reproduced";
                    } else {
                        let extra = match reading {
                            Some(rd) => {
                                let theirs = seed_value * rd.factor / to_seed_unit.unwrap_or(1.0);
                                let off2 = 100.0 * (ours - theirs) / theirs.abs();
                                format!(
                                    "x{}: with {} the seed's value is {} and ours is {:+.1} % from it",
                                    1.0 / rd.factor,
                                    rd.assumes,
                                    sig(theirs),
                                    off2
                                )
                            }
                            None => format!(
                                "ours is {off:+.1} % from the seed's (tolerance {tolerance_pct} %)"
                            ),
                        };
                        differs(&mut v, "differs", extra);
                    }
                }
            }
            ClaimKind::Reduction {
                model,
                baseline,
                seed_value,
                tolerance_points,
            } => {
                v.seed = format!("{seed_value:.1} %");
                // The report's improvement: run by run against the baseline's run on the
                // same road realisation, then the mean.
                let base = ok_rows(t, &roads[0], baseline)?;
                let ours = ok_rows(t, &roads[0], model)?;
                let paired = crate::groups::paired_values(t, &ours, &base, &c.metric, axes)?;
                if let Some(red) = crate::report::mean(&paired) {
                    v.ours = format!("{red:.1} %");
                    if let Some(s) = crate::groups::sd(&paired) {
                        v.spread = format!("{s:.1} points");
                    }
                    if (red - seed_value).abs() <= *tolerance_points {
                        v.verdict = "reproduced";
                    } else {
                        differs(
                            &mut v,
                            "differs",
                            format!(
                                "{:+.1} points from the seed's (tolerance {tolerance_points})",
                                red - seed_value
                            ),
                        );
                    }
                }
            }
            ClaimKind::Lower { pairs } => {
                v.seed = pairs
                    .iter()
                    .map(|[a, b]| format!("{a} < {b}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let mut shown = Vec::new();
                let mut spreads = Vec::new();
                let mut failed = Vec::new();
                let mut complete = true;
                for road in roads {
                    for [a, b] in pairs {
                        match (mean(t, road, a, &c.metric)?, mean(t, road, b, &c.metric)?) {
                            (Some(x), Some(y)) => {
                                let where_ = if roads.len() > 1 {
                                    format!("{road}: ")
                                } else {
                                    String::new()
                                };
                                shown.push(format!("{where_}{} vs {}", sig(x), sig(y)));
                                spreads.push(format!(
                                    "{where_}{} vs {}",
                                    sd_text_at(t, road, a, &c.metric, point)?,
                                    sd_text_at(t, road, b, &c.metric, point)?
                                ));
                                if x >= y {
                                    failed.push(format!(
                                        "{where_}{a} {} >= {b} {}",
                                        sig(x),
                                        sig(y)
                                    ));
                                }
                            }
                            _ => complete = false,
                        }
                    }
                }
                if complete {
                    v.ours = shown.join("; ");
                    v.spread = spread_list(&spreads);
                    if failed.is_empty() {
                        v.verdict = "holds";
                    } else {
                        differs(&mut v, "does not hold", failed.join(", "));
                    }
                }
            }
            ClaimKind::Best { models: best } => {
                v.seed = format!("lowest: {}", best.join(" or "));
                let mut all: Vec<String> = Vec::new();
                for m in models.iter().flatten() {
                    if !all.contains(m) {
                        all.push(m.clone());
                    }
                }
                let mut shown = Vec::new();
                let mut spreads = Vec::new();
                let mut failed = Vec::new();
                for road in roads {
                    let mut lowest: Option<(String, f64)> = None;
                    for m in &all {
                        if let Some(x) = mean(t, road, m, &c.metric)? {
                            if lowest.as_ref().is_none_or(|(_, y)| x < *y) {
                                lowest = Some((m.clone(), x));
                            }
                        }
                    }
                    if let Some((m, x)) = lowest {
                        let where_ = if roads.len() > 1 {
                            format!("{road}: ")
                        } else {
                            String::new()
                        };
                        shown.push(format!("{where_}{m} ({})", sig(x)));
                        spreads.push(format!(
                            "{where_}{}",
                            sd_text_at(t, road, &m, &c.metric, point)?
                        ));
                        if !best.contains(&m) {
                            failed.push(format!("{where_}{m} is lowest"));
                        }
                    }
                }
                if !shown.is_empty() {
                    v.ours = format!("lowest: {}", shown.join("; "));
                    v.spread = spread_list(&spreads);
                    if failed.is_empty() {
                        v.verdict = "holds";
                    } else {
                        differs(&mut v, "does not hold", failed.join(", "));
                    }
                }
            }
        }
        out.push(v);
    }
    Ok(out)
}

/// The "Claims" section of the report.
pub(crate) fn claims_section(md: &mut String, verdicts: &[Verdict], file: &Path) {
    let _ = writeln!(md, "## Claims\n");
    let count = |v: &str| verdicts.iter().filter(|x| x.verdict == v).count();
    let _ = writeln!(
        md,
        "The seed's claims, one by one, from `{}`: the seed's value, ours (the mean over the \
         ok runs of the model on the road; `sd` is the standard deviation across those runs, \
         the random-road replicates, in points for a reduction; `n_ok/n` counts the runs of \
         the claim's models) and a verdict. {} reproduced, {} differ, {} hold, \
         {} do not hold.\n",
        file.display(),
        count("reproduced"),
        count("differs"),
        count("holds"),
        count("does not hold")
    );
    let _ = writeln!(
        md,
        "| claim | section | seed | ours | sd | n_ok/n | verdict | reason |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    for v in verdicts {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            v.claim,
            v.section,
            v.seed,
            if v.ours.is_empty() { "-" } else { &v.ours },
            if v.spread.is_empty() { "-" } else { &v.spread },
            v.runs,
            v.verdict,
            v.reason
        );
    }
    let _ = writeln!(md);
}
