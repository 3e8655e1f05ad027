//! Where the seed's reductions and orderings would hold: in a sweep over the parameters
//! (sweeps/paper_where.yaml), each reduction claim, and each pair of each ordering claim
//! (its model's reduction against the other's, which must be positive), evaluated on every
//! configuration of its model, stated as counts, ranges and the parameter values where it
//! is reproduced or holds, with a heat map of the reduction that rings the seed's point.

use crate::claims::{at_point, ClaimKind, Claims};
use crate::data::Table;
use crate::groups::{paired_values, pairs, sd, Groups};
use crate::plot::{heatmap_of_cells, label};
use crate::report::sig;
use crate::ReportError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Parses `key=value` into its parts (value as a number).
fn kv(pair: &str) -> Option<(&str, f64)> {
    let (k, v) = pair.split_once('=')?;
    Some((k, v.parse().ok()?))
}

/// One scan of the section: `model` against `baseline` on `road`, configuration by
/// configuration.
struct Target<'a> {
    /// The bullet's name: the claim's, with the pair (and the road) of an ordering.
    claim: String,
    metric: &'a str,
    road: &'a str,
    model: &'a str,
    baseline: &'a str,
    /// `(seed value %, tolerance in points)` of a reduction; `None` for an ordering,
    /// which holds where the model's metric is below the baseline's (a reduction > 0).
    seed: Option<(f64, f64)>,
    /// The heat map's file name.
    file: String,
}

/// Every reduction claim, and each pair and road of every ordering (`lower`) claim.
fn targets(claims: &Claims) -> Vec<Target<'_>> {
    let mut out = Vec::new();
    for (n, c) in claims.claims.iter().enumerate() {
        match &c.kind {
            ClaimKind::Reduction {
                model,
                baseline,
                seed_value,
                tolerance_points,
            } => out.push(Target {
                claim: c.claim.clone(),
                metric: &c.metric,
                road: &c.roads[0],
                model,
                baseline,
                seed: Some((*seed_value, *tolerance_points)),
                file: format!("where_{n}.png"),
            }),
            ClaimKind::Lower { pairs } => {
                for road in &c.roads {
                    for (k, [a, b]) in pairs.iter().enumerate() {
                        let on = if c.roads.len() > 1 {
                            format!(" on {road}")
                        } else {
                            String::new()
                        };
                        out.push(Target {
                            claim: format!("{}: {a} < {b}{on}", c.claim),
                            metric: &c.metric,
                            road,
                            model: a,
                            baseline: b,
                            seed: None,
                            file: format!(
                                "where_{n}_{}{k}.png",
                                road.replace(' ', "_").to_lowercase()
                            ),
                        });
                    }
                }
            }
            ClaimKind::Value { .. } | ClaimKind::Best { .. } => {}
        }
    }
    out
}

/// Writes the section (nothing when no reduction or ordering claim's model has several
/// configurations) and its figures into `fig_dir`; returns the figure files.
pub(crate) fn where_section(
    md: &mut String,
    claims: &Claims,
    t: &Table,
    g: &Groups,
    axes: &[String],
    fig_dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut body = String::new();
    let mut figures = Vec::new();
    for target in targets(claims) {
        let Target {
            claim,
            metric,
            road,
            model,
            baseline,
            seed,
            file,
        } = target;
        // The reduction's sign the claim asks for (an ordering: the model below).
        let seed_value = &seed.map_or(1.0, |s| s.0);
        let Some(cells) = g.cells.get(&(road.to_string(), model.to_string())) else {
            continue;
        };
        if cells.len() < 2 {
            continue;
        }
        let base_cells = g.cells.get(&(road.to_string(), baseline.to_string()));
        // (configuration, reduction) of every configuration with a paired baseline.
        let mut found: Vec<(&str, f64, bool, Option<f64>)> = Vec::new();
        for cell in cells {
            // The baseline's configuration that shares this one's values; a baseline with
            // parameters of its own (linear_skyhook's zeta_sky against air_passive) is
            // taken at the seed's point.
            let mine = pairs(&cell.config);
            let mut base: Vec<_> = base_cells
                .into_iter()
                .flatten()
                .filter(|b| pairs(&b.config).iter().all(|p| mine.contains(p)))
                .collect();
            if base.is_empty() {
                base = base_cells
                    .into_iter()
                    .flatten()
                    .filter(|b| {
                        b.ok.first()
                            .is_some_and(|&r| at_point(t, r, &claims.seed_point))
                    })
                    .collect();
            }
            if base.len() != 1 {
                continue;
            }
            let paired = paired_values(t, &cell.ok, &base[0].ok, metric, axes)?;
            if let Some(v) = crate::report::mean(&paired) {
                let seed = cell
                    .ok
                    .first()
                    .is_some_and(|&r| at_point(t, r, &claims.seed_point));
                found.push((cell.config.as_str(), v, seed, sd(&paired)));
            }
        }
        if found.is_empty() {
            continue;
        }
        let total = found.len();
        let reproduced: Vec<&(&str, f64, bool, Option<f64>)> = found
            .iter()
            .filter(|f| match seed {
                Some((value, tolerance)) => (f.1 - value).abs() <= tolerance,
                None => f.1 > 0.0,
            })
            .collect();
        let positive = found.iter().filter(|f| f.1 > 0.0).count();
        let (lo, hi) = found
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
                (a.min(f.1), b.max(f.1))
            });
        let best = found
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("non-empty");
        let at_seed = found.iter().find(|f| f.2);
        let at_seed_text =
            at_seed.map_or("not in the sweep".to_string(), |f| format!("{:.1} %", f.1));
        match seed {
            Some((seed_value, tolerance_points)) => {
                let _ = writeln!(
                    body,
                    "- **{claim}** ({}, seed {seed_value:.1} %; ours at the seed's point {at_seed_text}): \
                     reproduced (within {tolerance_points} points) in {} of {total} configurations of \
                     {model}; the reduction ranges {lo:.1} to {hi:.1} %, is positive in {positive} of \
                     {total}, and is largest ({:.1} %) at {}.",
                    label(metric),
                    reproduced.len(),
                    best.1,
                    best.0,
                );
            }
            None => {
                let verdict = match at_seed {
                    Some(f) if f.1 > 0.0 => {
                        format!("at the seed's point it holds ({model} {:.1} % lower)", f.1)
                    }
                    Some(f) => format!(
                        "at the seed's point it does not hold ({model} {:.1} % higher)",
                        -f.1
                    ),
                    None => "the seed's point is not in the sweep".to_string(),
                };
                let _ = writeln!(
                    body,
                    "- **{claim}** ({}, {road}; the seed: {model} below {baseline}; \
                     {verdict}): holds in {} of {total} configurations of {model}; \
                     the reduction against {baseline} ranges {lo:.1} to {hi:.1} %, and is largest \
                     ({:.1} %) at {}.",
                    label(metric),
                    reproduced.len(),
                    best.1,
                    best.0,
                );
            }
        }
        if !reproduced.is_empty() {
            // The values of each axis at which it is reproduced.
            let mut keys: Vec<&str> = Vec::new();
            for f in &found {
                for p in pairs(f.0) {
                    if let Some((k, _)) = kv(p) {
                        if !keys.contains(&k) {
                            keys.push(k);
                        }
                    }
                }
            }
            let mut parts = Vec::new();
            for k in &keys {
                let values = |set: &[&(&str, f64, bool, Option<f64>)]| {
                    let mut v: Vec<f64> = set
                        .iter()
                        .flat_map(|f| pairs(f.0))
                        .filter_map(kv)
                        .filter(|(key, _)| key == k)
                        .map(|(_, v)| v)
                        .collect();
                    v.sort_by(f64::total_cmp);
                    v.dedup();
                    v
                };
                let all: Vec<&(&str, f64, bool, Option<f64>)> = found.iter().collect();
                let (here, every) = (values(&reproduced), values(&all));
                if here != every {
                    let list: Vec<String> = here.iter().map(|v| sig(*v)).collect();
                    parts.push(format!("{k} in {{{}}}", list.join(", ")));
                }
            }
            if !parts.is_empty() {
                let _ = writeln!(
                    body,
                    "  {} only where {} (of the values swept).",
                    if seed.is_some() {
                        "Reproduced"
                    } else {
                        "Holds"
                    },
                    parts.join("; ")
                );
            }
        }
        // The heat map over the first two axes, the others at the seed's point.
        let mut keys: Vec<String> = Vec::new();
        for f in &found {
            for p in pairs(f.0) {
                if let Some((k, _)) = kv(p) {
                    if !keys.iter().any(|x| x == k) {
                        keys.push(k.to_string());
                    }
                }
            }
        }
        let prefer = ["v0_m3", "p0_pa"];
        keys.sort_by_key(|k| prefer.iter().position(|p| p == k).unwrap_or(prefer.len()));
        if keys.len() >= 2 {
            let (kx, ky) = (&keys[0], &keys[1]);
            let others: Vec<(String, f64)> = claims
                .seed_point
                .iter()
                .filter(|(k, _)| k != kx && k != ky)
                .cloned()
                .collect();
            let on_plane = |config: &str| {
                pairs(config).iter().filter_map(|p| kv(p)).all(|(k, v)| {
                    k == kx || k == ky || others.iter().all(|(o, ov)| o != k || *ov == v)
                })
            };
            let coord = |config: &str, key: &str| {
                pairs(config)
                    .iter()
                    .filter_map(|p| kv(p))
                    .find(|(k, _)| *k == key)
                    .map(|(_, v)| v)
            };
            let mut xs: Vec<f64> = found.iter().filter_map(|f| coord(f.0, kx)).collect();
            let mut ys: Vec<f64> = found.iter().filter_map(|f| coord(f.0, ky)).collect();
            xs.sort_by(f64::total_cmp);
            xs.dedup();
            ys.sort_by(f64::total_cmp);
            ys.dedup();
            let mut grid = vec![vec![None; xs.len()]; ys.len()];
            let mut spreads = vec![vec![None; xs.len()]; ys.len()];
            for f in found.iter().filter(|f| on_plane(f.0)) {
                if let (Some(x), Some(y)) = (coord(f.0, kx), coord(f.0, ky)) {
                    let i = xs.iter().position(|v| *v == x).expect("listed");
                    let j = ys.iter().position(|v| *v == y).expect("listed");
                    grid[j][i] = Some(f.1);
                    spreads[j][i] = f.3;
                }
            }
            let point = |k: &str| {
                claims
                    .seed_point
                    .iter()
                    .find(|(p, _)| p == k)
                    .map(|(_, v)| *v)
            };
            let mark = point(kx).zip(point(ky));
            // In words: along the first axis, at the seed's value of the second (and of the
            // others), where the reduction has the claim's sign.
            if let Some(y_seed) = point(ky) {
                if let Some(j) = ys.iter().position(|v| *v == y_seed) {
                    let line: Vec<(f64, f64)> = xs
                        .iter()
                        .zip(&grid[j])
                        .filter_map(|(x, v)| v.map(|v| (*x, v)))
                        .collect();
                    let sign_ok = |v: f64| (v > 0.0) == (*seed_value > 0.0);
                    let good: Vec<f64> =
                        line.iter().filter(|p| sign_ok(p.1)).map(|p| p.0).collect();
                    let text = if line.is_empty() {
                        None
                    } else if good.is_empty() {
                        Some(format!("at no {kx} swept"))
                    } else if good.len() == line.len() {
                        Some(format!("at every {kx} swept"))
                    } else if line
                        .iter()
                        .skip_while(|p| !sign_ok(p.1))
                        .all(|p| sign_ok(p.1))
                    {
                        Some(format!("for {kx} >= {}", sig(good[0])))
                    } else if line.iter().take_while(|p| sign_ok(p.1)).count() == good.len() {
                        Some(format!("for {kx} <= {}", sig(good[good.len() - 1])))
                    } else {
                        let list: Vec<String> = good.iter().map(|v| sig(*v)).collect();
                        Some(format!("for {kx} in {{{}}}", list.join(", ")))
                    };
                    if let Some(text) = text {
                        let stiffness =
                            air_stiffness_side(model, kx, &good, &line, claims, (ky, y_seed))
                                .map(|s| format!(" ({s})"))
                                .unwrap_or_default();
                        let _ = writeln!(
                            body,
                            "  {model} {} {baseline} on {} (a reduction {} 0) {text}{stiffness}, at {ky} = {} and the seed's other values.",
                            if *seed_value > 0.0 { "beats" } else { "trails" },
                            label(metric),
                            if *seed_value > 0.0 { ">" } else { "<" },
                            sig(y_seed)
                        );
                    }
                }
            }
            let fixed: Vec<String> = others
                .iter()
                .map(|(k, v)| format!("{k}={}", sig(*v)))
                .collect();

            figures.extend(heatmap_of_cells(
                &fig_dir.join(&file),
                match seed {
                    Some(_) => format!(
                        "{claim}: reduction vs {baseline} (%, mean ±sd{}), {road}",
                        crate::plot::spread_range(&spreads)
                    ),
                    // The claim's name is long: the pair and the metric say it.
                    None => format!(
                        "{model} < {baseline}? reduction in {metric} (%, mean ±sd{}), {road}",
                        crate::plot::spread_range(&spreads)
                    ),
                },
                (label(kx), label(ky), "reduction (%)".to_string()),
                xs,
                ys,
                (grid, spreads),
                mark,
            )?);
            let _ = writeln!(
                body,
                "\n  ![{}](figures/{file})\n\n  *{}: the reduction over {kx} x {ky} at {}; the ring is the seed's point; a cell's `±` is the standard deviation of the run-by-run reduction across its replicates; blank cells have no ok run.*\n",
                claim,
                claim,
                if fixed.is_empty() { "every other value".to_string() } else { fixed.join(", ") }
            );
        }
    }
    if !body.is_empty() {
        let _ = writeln!(md, "## Where the claims hold\n");
        let point: Vec<String> = claims
            .seed_point
            .iter()
            .map(|(k, v)| format!("{k}={}", sig(*v)))
            .collect();
        let _ = writeln!(
            md,
            "Each reduction claim, and each pair of each ordering claim (the first model's \
             reduction against the second's, which must be positive for the ordering to hold), \
             on every configuration of its model swept here (the report's paired improvement \
             against the baseline's matching configuration); the seed's point is {}.\n",
            if point.is_empty() {
                "not given".to_string()
            } else {
                point.join(", ")
            }
        );
        md.push_str(&body);
        let _ = writeln!(md);
    }
    Ok(figures)
}

/// Where an air-spring model's region along `kx` (an air-spring parameter) is one side of
/// a stiffness: "k_air(0) <= X kN/m" when every value where the claim holds gives a softer
/// air spring at rest than every value where it does not (">=" the other way round), with
/// the seed's point (and `fixed`) for the other parameters. None for other models, other
/// axes, or a region that is not one side of a stiffness. Public for the crate's tests
/// (`tests/claims_where.rs`), not an API.
#[doc(hidden)]
pub fn air_stiffness_side(
    model: &str,
    kx: &str,
    good: &[f64],
    line: &[(f64, f64)],
    claims: &Claims,
    fixed: (&str, f64),
) -> Option<String> {
    use quarter_sweep_model::{
        AirSpring, AirSpringParams, CarParams, ModelKind, Param, Section, SpringKind,
    };
    let kind = ModelKind::from_name(model)?;
    if kind.spring != SpringKind::Air {
        return None;
    }
    let axis = Param::from_key(kx).filter(|p| p.def().section == Section::AirSpring)?;
    let mut car = CarParams::default();
    for (k, v) in claims
        .seed_point
        .iter()
        .map(|(k, v)| (k.as_str(), *v))
        .chain([fixed])
    {
        if let Some(p) = Param::from_key(k) {
            car = car.with(p, v);
        }
    }
    let k_at =
        |x: f64| AirSpring::new(AirSpringParams::of(&car.with(axis, x))).stiffness_n_per_m(0.0);
    let bad: Vec<f64> = line
        .iter()
        .map(|p| p.0)
        .filter(|x| !good.contains(x))
        .collect();
    if good.is_empty() || bad.is_empty() {
        return None;
    }
    let k_good: Vec<f64> = good.iter().map(|&x| k_at(x)).collect();
    let k_bad: Vec<f64> = bad.iter().map(|&x| k_at(x)).collect();
    let (good_lo, good_hi) = (
        k_good.iter().copied().fold(f64::INFINITY, f64::min),
        k_good.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let (bad_lo, bad_hi) = (
        k_bad.iter().copied().fold(f64::INFINITY, f64::min),
        k_bad.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    if good_hi < bad_lo {
        Some(format!("i.e. k_air(0) <= {} kN/m", sig(good_hi / 1e3)))
    } else if good_lo > bad_hi {
        Some(format!("i.e. k_air(0) >= {} kN/m", sig(good_lo / 1e3)))
    } else {
        None
    }
}
