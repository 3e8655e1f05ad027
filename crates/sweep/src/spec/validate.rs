//! Checking a spec's values: ranges (from the registry for car parameters), the rules
//! between parameters, and explicit RK4 stability.

use super::raw::{RawRoad, RawSection, P};
use super::{Axis, Simulation, MAX_RUNS, RK4_STABILITY_LIMIT};
use crate::error::{Loc, SpecError};
use crate::param::Values;
use quarter_sweep_analysis::LinearQuarterCar;
use quarter_sweep_model::{
    with_laws, CarParams, DamperLaw, ModelKind, Order, Param, Section, SpringLaw, RELATIONS,
};
use serde_saphyr::{Location, Spanned};
use std::fmt;

/// A number as a message shows it: `1e308`, never three hundred digits.
pub(super) struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x != 0.0 && x.is_finite() && !(1e-6..1e16).contains(&x.abs()) {
            write!(f, "{x:e}")
        } else {
            write!(f, "{x}")
        }
    }
}

/// Words as the spec wrote them: `word` or `[a, b]`.
fn words_text(w: &[String]) -> String {
    match w {
        [one] => one.clone(),
        _ => format!("[{}]", w.join(", ")),
    }
}

pub(super) fn loc(file: &str, l: &Location) -> Loc {
    let line = l.line();
    Loc {
        file: file.to_string(),
        line: (line > 0).then_some(line),
        column: (line > 0).then_some(l.column()),
    }
}

/// Range rule for a numeric key.
#[derive(Clone, Copy)]
pub(super) enum Rule {
    Positive,
    NonNegative,
    NonZero,
    Range(f64, f64),
    /// A registry parameter's range, with its reason.
    Registry(quarter_sweep_model::Range, &'static str),
}

impl Rule {
    pub fn ok(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Rule::Positive => v > 0.0,
                Rule::NonNegative => v >= 0.0,
                Rule::NonZero => v != 0.0,
                Rule::Range(lo, hi) => (lo..=hi).contains(&v),
                Rule::Registry(r, _) => r.contains(v),
            }
    }
    pub fn describe(self) -> String {
        match self {
            Rule::Positive => "a finite number > 0".into(),
            Rule::NonNegative => "a finite number >= 0".into(),
            Rule::NonZero => "a finite number other than 0".into(),
            Rule::Range(lo, hi) => format!("a finite number in [{lo}, {hi}]"),
            Rule::Registry(r, "") => r.describe(),
            Rule::Registry(r, why) => format!("{} ({why})", r.describe()),
        }
    }
}

pub(super) struct Checker<'a> {
    pub file: &'a str,
}

impl Checker<'_> {
    pub fn invalid(
        &self,
        l: &Location,
        key: &str,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> SpecError {
        SpecError::Invalid {
            loc: loc(self.file, l),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    pub fn file_loc(&self) -> Loc {
        Loc {
            file: self.file.to_string(),
            line: None,
            column: None,
        }
    }

    /// Expands a parameter and checks every value.
    pub fn param(
        &self,
        p: &P,
        key: &str,
        default: f64,
        rule: Rule,
    ) -> Result<(Vec<f64>, Option<Location>), SpecError> {
        let Some(sp) = p else {
            return Ok((vec![default], None));
        };
        let l = &sp.referenced;
        match &sp.value {
            Values::Grid { start, stop, steps } => {
                if *steps == 0 {
                    return Err(self.invalid(l, key, "{steps: 0}", "a grid needs steps >= 1"));
                }
                if *steps == 1 && start != stop {
                    return Err(self.invalid(
                        l,
                        key,
                        format!("{{start: {start}, stop: {stop}, steps: 1}}"),
                        "steps: 1 needs start == stop; use steps >= 2 for a range",
                    ));
                }
                if *steps > MAX_RUNS {
                    return Err(self.invalid(
                        l,
                        key,
                        format!("{{steps: {steps}}}"),
                        format!("at most {MAX_RUNS} steps"),
                    ));
                }
                for v in [start, stop] {
                    if !rule.ok(*v) {
                        return Err(self.invalid(l, key, Num(*v), rule.describe()));
                    }
                }
            }
            Values::List(v) if v.is_empty() => {
                return Err(self.invalid(l, key, "[]", "a non-empty list of numbers"));
            }
            Values::Words(w) => {
                return Err(self.invalid(l, key, words_text(w), rule.describe()));
            }
            _ => {}
        }
        let values = sp.value.values();
        if let Some(bad) = values.iter().find(|v| !rule.ok(**v)) {
            return Err(self.invalid(l, key, Num(*bad), rule.describe()));
        }
        Ok((values, Some(*l)))
    }

    /// Expands a parameter written as words into the registry's word indices.
    pub fn words(
        &self,
        p: &P,
        key: &str,
        def: &quarter_sweep_model::ParamDef,
    ) -> Result<(Vec<f64>, Option<Location>), SpecError> {
        let Some(sp) = p else {
            return Ok((vec![def.default], None));
        };
        let l = &sp.referenced;
        let allowed = || {
            let w: Vec<String> = def.words.iter().map(|w| format!("`{w}`")).collect();
            format!("{}, or a list of them", w.join(" or "))
        };
        let Values::Words(words) = &sp.value else {
            let shown = match &sp.value {
                Values::Scalar(v) => v.to_string(),
                Values::List(v) => format!("{v:?}"),
                g => format!("{g:?}"),
            };
            return Err(self.invalid(l, key, shown, allowed()));
        };
        if words.is_empty() {
            return Err(self.invalid(l, key, "[]", allowed()));
        }
        let mut values = Vec::with_capacity(words.len());
        for w in words {
            match def.value_of_word(w) {
                Some(v) if !values.contains(&v) => values.push(v),
                Some(_) => {
                    return Err(self.invalid(l, key, words_text(words), "each word once"));
                }
                None => return Err(self.invalid(l, key, format!("{w:?}"), allowed())),
            }
        }
        Ok((values, Some(*l)))
    }

    pub fn scalar(
        &self,
        s: &Option<Spanned<f64>>,
        key: &str,
        default: f64,
        rule: Rule,
    ) -> Result<(f64, Option<Location>), SpecError> {
        match s {
            None => Ok((default, None)),
            Some(sp) if rule.ok(sp.value) => Ok((sp.value, Some(sp.referenced))),
            Some(sp) => Err(self.invalid(&sp.referenced, key, Num(sp.value), rule.describe())),
        }
    }
}

/// The car-parameter axes of a spec: every registry parameter, in registry order, with
/// the values its section gives (the default otherwise). `sections` are the spec's
/// sections as written (`(written key, section)`).
/// The sweep's run count from the lengths of its lists and grids alone, before anything is
/// expanded (saturating, so that no product overflows), and the sizes of its axes for the
/// error of a sweep that is too large. It equals [`super::Spec::total_runs`] of the
/// expanded spec.
pub(super) fn count_runs(
    sections: &[(&str, Section, &RawSection)],
    models: &[ModelKind],
    roads: &[RawRoad],
    design_points: u64,
) -> (u128, Vec<(String, u128)>) {
    let n = |p: &P| p.as_ref().map_or(1, |s| u128::from(s.value.len()));
    let mut given = Vec::new();
    for &(written, _, raw) in sections {
        for (key, value) in &raw.0 {
            if let Some(p) = Param::from_key(key) {
                given.push((p, format!("{written}.{key}"), u128::from(value.value.len())));
            }
        }
    }
    let car: u128 = models
        .iter()
        .map(|m| {
            given
                .iter()
                .filter(|(p, _, _)| p.applies_to(*m))
                .fold(u128::from(design_points), |acc, (_, _, len)| {
                    acc.saturating_mul(*len)
                })
        })
        .fold(0u128, u128::saturating_add);
    let road_count = |r: &RawRoad| -> u128 {
        let product = |xs: &[u128]| xs.iter().fold(1u128, |a, x| a.saturating_mul(*x));
        match r {
            RawRoad::Step(s) => product(&[n(&s.amplitude_m), n(&s.t0_s)]),
            RawRoad::Bump(b) => {
                product(&[n(&b.height_m), n(&b.length_m), n(&b.speed_mps), n(&b.t0_s)])
            }
            RawRoad::Sine(s) => product(&[n(&s.amplitude_m), n(&s.frequency_hz)]),
            RawRoad::Iso8608(iso) => {
                let roughness = match &iso.class {
                    Some(cl) => cl.value.0.len() as u128,
                    None => n(&iso.gd_n0_m3),
                };
                let replicates = iso
                    .replicates
                    .as_ref()
                    .map_or(1, |r| u128::from(r.value.max(1)));
                product(&[
                    roughness,
                    n(&iso.speed_mps),
                    n(&iso.cutoff_hz).max(n(&iso.cutoff_cycles_per_m)),
                    replicates,
                ])
            }
        }
    };
    let road_total = roads
        .iter()
        .map(road_count)
        .fold(0u128, u128::saturating_add);
    let mut sizes: Vec<(String, u128)> = given
        .into_iter()
        .filter(|(_, _, len)| *len > 1)
        .map(|(_, key, len)| (key, len))
        .collect();
    if design_points > 1 {
        sizes.push(("design (points)".into(), u128::from(design_points)));
    }
    sizes.push(("roads (realisations)".into(), road_total));
    (car.saturating_mul(road_total), sizes)
}

pub(super) fn axes(
    c: &Checker,
    sections: &[(&str, Section, &RawSection)],
) -> Result<Vec<Axis>, SpecError> {
    let mut given: Vec<(Param, &str, &Spanned<Values>)> = Vec::new();
    for &(written, section, raw) in sections {
        for (key, value) in &raw.0 {
            let l = &value.referenced;
            let Some(p) = Param::from_key(key) else {
                let known: Vec<&str> = Param::ALL
                    .iter()
                    .filter(|p| p.def().section == section)
                    .map(|p| p.key())
                    .collect();
                return Err(c.invalid(
                    l,
                    &format!("{written}.{key}"),
                    "an unknown key",
                    format!("one of {}", known.join(", ")),
                ));
            };
            if p.def().section != section {
                return Err(c.invalid(
                    l,
                    &format!("{written}.{key}"),
                    "in the wrong section",
                    format!("{key} belongs in {}", p.def().section.key()),
                ));
            }
            if given.iter().any(|(q, _, _)| *q == p) {
                return Err(c.invalid(
                    l,
                    &format!("{written}.{key}"),
                    "given twice",
                    "each key once (control: and skyhook: are one section)",
                ));
            }
            given.push((p, written, value));
        }
    }
    let mut out = Vec::with_capacity(Param::COUNT);
    for p in Param::ALL {
        let def = p.def();
        let (written, raw): (&str, P) = match given.iter().find(|(q, _, _)| *q == p) {
            Some((_, w, v)) => (w, Some((*v).clone())),
            None => (def.section.key(), None),
        };
        let key = format!("{written}.{}", def.key);
        let (values, loc) = if def.words.is_empty() {
            c.param(
                &raw,
                &key,
                def.default,
                Rule::Registry(def.range, def.reason),
            )?
        } else {
            c.words(&raw, &key, def)?
        };
        out.push(Axis {
            param: p,
            section_written: written.to_string(),
            values,
            loc,
            designed: false,
        });
    }
    Ok(out)
}

/// The registry's rules between parameters, over the whole grid, for the parameters a
/// model of the spec uses.
pub(super) fn relations(c: &Checker, axes: &[Axis], models: &[ModelKind]) -> Result<(), SpecError> {
    let axis = |p: Param| &axes[p as usize];
    for r in RELATIONS {
        if !models.iter().any(|m| r.left.applies_to(*m)) {
            continue;
        }
        let (l, rt) = (axis(r.left), axis(r.right));
        let label = |v: f64| match r.right_label {
            None => format!("{} = {v}", r.right.key()),
            Some(what) => format!("{what} = {v:.5} {}", r.left.def().unit),
        };
        let why = if r.reason.is_empty() {
            String::new()
        } else {
            format!(" ({})", r.reason)
        };
        let at = l.loc.unwrap_or(Location::UNKNOWN);
        let key = format!("{}.{}", l.section_written, r.left.key());
        match r.order {
            Order::Above => {
                let bound = r.factor * rt.max();
                if l.min() <= bound {
                    return Err(c.invalid(
                        &at,
                        &key,
                        l.min(),
                        format!("{} must exceed {}{why}", r.left.key(), label(bound)),
                    ));
                }
            }
            Order::AtMost => {
                let bound = r.factor * rt.min();
                if l.max() > bound {
                    return Err(c.invalid(
                        &at,
                        &key,
                        l.max(),
                        format!("{} must not exceed {}{why}", r.left.key(), label(bound)),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The corners of the axes of `params` (every combination of their smallest and largest
/// values), on top of `base`.
pub(super) fn corners(axes: &[Axis], params: &[Param], base: CarParams) -> Vec<CarParams> {
    let mut out = vec![base];
    for &p in params {
        let a = &axes[p as usize];
        let (lo, hi) = (a.min(), a.max());
        out = out
            .into_iter()
            .flat_map(|car| {
                if lo == hi {
                    vec![car.with(p, lo)]
                } else {
                    vec![car.with(p, lo), car.with(p, hi)]
                }
            })
            .collect();
    }
    out
}

/// Explicit RK4 stability: the fastest mode of the stiffest, lightest car of each model
/// (the laws give the largest stiffness and damping over the corners of their axes).
/// `x` rounded to 4 significant digits, for messages (`{}` then prints it short).
pub(super) fn sig4(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(3 - x.abs().log10().floor() as i32);
    if scale.is_finite() && scale > 0.0 {
        (x * scale).round() / scale
    } else {
        x
    }
}

pub(super) fn stability(
    c: &Checker,
    axes: &[Axis],
    models: &[ModelKind],
    sim: &Simulation,
    dt_loc: Option<Location>,
) -> Result<(), SpecError> {
    super::orifice::stability(c, axes, models, sim, dt_loc)?;
    let axis = |p: Param| &axes[p as usize];
    for &model in models {
        let worst = super::first_car(axes)
            .with(Param::SprungMass, axis(Param::SprungMass).min())
            .with(Param::UnsprungMass, axis(Param::UnsprungMass).min())
            .with(Param::TireStiffness, axis(Param::TireStiffness).max());
        // The masses and the tire are set to their worst values above.
        let set = [Param::SprungMass, Param::UnsprungMass, Param::TireStiffness];
        let of = |used: &dyn Fn(Param) -> bool| -> Vec<Param> {
            Param::ALL
                .into_iter()
                .filter(|p| used(*p) && !set.contains(p))
                .collect()
        };
        let spring_params = of(&|p| p.def().applies.springs.contains(&model.spring));
        let damper_params = of(&|p| p.def().applies.dampers.contains(&model.damper));
        macro_rules! bounds {
            ($s:ty, $d:ty) => {{
                let k = corners(axes, &spring_params, worst)
                    .iter()
                    .map(<$s as SpringLaw>::max_stiffness_n_per_m)
                    .fold(0.0, f64::max);
                let cd = corners(axes, &damper_params, worst)
                    .iter()
                    .map(<$d as DamperLaw>::max_coefficient_n_s_per_m)
                    .fold(0.0, f64::max);
                (k, cd)
            }};
        }
        let (k, cd) = with_laws!(model, bounds);
        let fastest_of = |car: &CarParams, k: f64, c: f64| {
            let mut lin = LinearQuarterCar::linear(car);
            lin.spring_stiffness_n_per_m = k;
            lin.damping_n_s_per_m = c;
            lin.state_matrix()
                .eigenvalues()
                .map(|v| v.iter().map(|l| l.norm()).fold(0.0, f64::max))
                .unwrap_or(0.0)
        };
        let fastest = |c: f64| fastest_of(&worst, k, c);
        let fast = fastest(cd);
        if fast * sim.dt_s <= RK4_STABILITY_LIMIT {
            continue;
        }
        let dt_max = RK4_STABILITY_LIMIT / fast;
        let param = if model.damper == quarter_sweep_model::DamperKind::Passive {
            Param::Damping
        } else {
            Param::CMax
        };
        // Name what sets the fastest mode: of the tire stiffness, the two masses and the
        // damper's coefficient, the one whose seed default, put in its place, slows that
        // mode the most.
        let slowed = |p: Param| fastest_of(&worst.with(p, p.def().default), k, cd);
        let by_damper = fastest_of(&worst, k, cd.min(param.def().default));
        let (culprit, slowest) = [Param::TireStiffness, Param::UnsprungMass, Param::SprungMass]
            .into_iter()
            .map(|p| (p, slowed(p)))
            .fold((None, f64::INFINITY), |best, (p, f)| {
                if f < best.1 {
                    (Some(p), f)
                } else {
                    best
                }
            });
        let dt_text = format!("dt_s <= {} s", sig4(dt_max));
        if let Some(p) = culprit.filter(|_| slowest < 0.999 * fast && slowest < by_damper) {
            let a = axis(p);
            let value = worst[p];
            // The bound on p that this dt takes, by bisection (in log space) between the
            // seed default and the value given.
            let ok =
                |v: f64| fastest_of(&worst.with(p, v), k, cd) * sim.dt_s <= RK4_STABILITY_LIMIT;
            let default = p.def().default;
            let bound = ok(default).then(|| {
                let (mut good, mut bad) = (default.ln(), value.ln());
                for _ in 0..60 {
                    let mid = 0.5 * (good + bad);
                    if ok(mid.exp()) {
                        good = mid;
                    } else {
                        bad = mid;
                    }
                }
                good.exp()
            });
            let (extreme, op) = if p == Param::TireStiffness {
                ("largest", "<=")
            } else {
                ("smallest", ">=")
            };
            let remedy = match bound {
                Some(b) => format!(
                    "use {} {op} {} at this dt_s, or {dt_text}",
                    p.key(),
                    sig4(b)
                ),
                None => format!("use {dt_text}"),
            };
            let key = format!("{}.{}", a.section_written, p.key());
            let at = a.loc.or(dt_loc).unwrap_or(Location::UNKNOWN);
            return Err(c.invalid(&at, &key, Num(value), format!("{model}: at its {extreme} value in the sweep it sets the fastest mode, |lambda| = {} 1/s, more than explicit RK4 takes at dt_s = {}: {remedy}", sig4(fast), sim.dt_s)));
        }
        if fastest(0.0) * sim.dt_s > RK4_STABILITY_LIMIT {
            // The springs and the tire alone are too stiff for this dt, at values that are
            // not far from the defaults: dt_s is what to change.
            return Err(c.invalid(&dt_loc.unwrap_or(Location::UNKNOWN), "simulation.dt_s", sim.dt_s, format!("{model}: the fastest mode has |lambda| = {} 1/s, so explicit RK4 needs {dt_text}", sig4(fast))));
        }
        // The damper's largest coefficient makes the fastest mode: name it, and the largest
        // coefficient this dt takes (|lambda| grows with c once the damping dominates).
        let (mut lo, mut hi) = (0.0, cd);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if fastest(mid) * sim.dt_s <= RK4_STABILITY_LIMIT {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let key = format!("{}.{}", axis(param).section_written, param.key());
        let at = axis(param).loc.or(dt_loc).unwrap_or(Location::UNKNOWN);
        let lag = if param == Param::CMax {
            " (a valve lag does not relax this: the coefficient reaches its command)"
        } else {
            ""
        };
        return Err(c.invalid(&at, &key, cd, format!("{model}: with the damper at {cd} N s/m the fastest mode has |lambda| = {} 1/s, more than explicit RK4 takes at dt_s = {}: use {} <= {} N s/m at this dt_s, or dt_s <= {} s{lag}", sig4(fast), sim.dt_s, param.key(), sig4(lo), sig4(dt_max))));
    }
    Ok(())
}
