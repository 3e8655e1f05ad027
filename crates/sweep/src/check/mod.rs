//! `sweep check`: what a spec will do, before it runs.

mod budget;
mod contact;

use crate::plan::Plan;
use quarter_sweep_analysis::{LinearQuarterCar, MetricConfig};
use quarter_sweep_engine::{run_metrics, Job};
use quarter_sweep_model::laws::{Air, Air2, Linear, LqrDesign};
use quarter_sweep_model::{
    AirSpring, AirSpringParams, CarParams, ControlMode, DamperKind, ModelKind, Param, Road,
    RoadKind, SpringKind, GRAVITY_M_S2,
};
use std::fmt::Write;
use std::time::Instant;

/// Measures single-thread car-steps per second of `model` on this machine: a short run of
/// 64 cars x 4000 steps through the same chunk kernel and accumulators as `sweep run`.
pub fn estimate_car_steps_per_s(model: ModelKind, control: ControlMode) -> f64 {
    let road = Road::Sine {
        amplitude_m: 0.02,
        frequency_hz: 1.5,
    }
    .profile(1e-3, 4000);
    let cars = vec![CarParams::default(); 64];
    let config = MetricConfig {
        dt_s: 1e-3,
        warmup_steps: 0,
        step: None,
    };
    let started = Instant::now();
    let lanes = run_metrics(&Job {
        model,
        cars: &cars,
        road: &road,
        control,
        metrics: &config,
    });
    let elapsed = started.elapsed().as_secs_f64().max(1e-9);
    std::hint::black_box(lanes);
    64.0 * 4000.0 / elapsed
}

/// Peak suspension compression per metre of step amplitude that `sweep check` assumes
/// (measured on the seed car: 1.17 air_passive, 1.65 air_skyhook).
const PEAK_COMPRESSION_PER_AMPLITUDE: f64 = 1.7;

/// `sweep check` warns above this much time series (uncompressed: run_id, 8 f64 columns
/// and a bool per step point, 81 bytes).
pub const RECORD_WARN_BYTES: f64 = 1e9;

/// `text` with control characters (terminal escape codes among them) written as `\u{..}`.
pub fn printable(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_unicode().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// [`printable`] but for line breaks and tabs, which stay: for multi-line messages
/// (errors on stderr) that may quote a file name or a spec's text.
pub fn printable_lines(text: &str) -> String {
    text.split('\n')
        .map(|line| {
            line.split('\t')
                .map(printable)
                .collect::<Vec<_>>()
                .join("\t")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Runs of each model of the spec on each road kind, in [`RoadKind::ALL`] order.
fn runs_per_model_and_road(plan: &Plan) -> Vec<(ModelKind, [u64; 4])> {
    plan.spec
        .models
        .iter()
        .map(|&model| {
            let mut row = [0u64; 4];
            for g in plan.groups.iter().filter(|g| g.model == model) {
                let k = RoadKind::ALL
                    .iter()
                    .position(|k| *k == plan.case(g).kind)
                    .unwrap_or(0);
                row[k] += g.runs;
            }
            (model, row)
        })
        .collect()
}

/// The figures of [`check_report`] as values (for callers that want data, not text).
#[derive(Clone, Debug, PartialEq)]
pub struct CheckFigures {
    /// Runs of each model on each road kind (`step`, `bump`, `sine`, `iso8608`).
    pub runs: Vec<(ModelKind, [u64; 4])>,
    /// Runs in the sweep.
    pub total_runs: u64,
    /// Road realisations generated.
    pub road_realisations: usize,
    /// Car-steps simulated.
    pub car_steps: u128,
    /// Runs that get a time series.
    pub recorded_runs: u64,
    /// Estimated bytes of the results file.
    pub results_bytes: f64,
    /// Estimated bytes of the time-series file.
    pub timeseries_bytes: f64,
    /// Estimated bytes on the output's file system at the peak.
    pub peak_disk_bytes: f64,
    /// Estimated resident memory at the peak.
    pub peak_memory_bytes: f64,
    /// Estimated wall time on the given threads, s.
    pub estimated_s: f64,
}

/// The figures `sweep check` prints, on `threads` threads (the time estimate simulates
/// a sample batch of each model, as the report does).
pub fn check_figures(plan: &Plan, threads: usize) -> CheckFigures {
    let needs = budget::needs(plan, threads);
    CheckFigures {
        runs: runs_per_model_and_road(plan),
        total_runs: plan.total_runs(),
        road_realisations: plan.spec.road_cases.len(),
        car_steps: plan.total_car_steps(),
        recorded_runs: plan
            .groups
            .iter()
            .filter(|g| g.record)
            .map(|g| g.runs)
            .sum(),
        results_bytes: needs.results_bytes,
        timeseries_bytes: needs.timeseries_bytes,
        peak_disk_bytes: needs.peak_disk_bytes,
        peak_memory_bytes: needs.peak_memory_bytes,
        estimated_s: budget::seconds(plan, threads, &needs),
    }
}

/// The text `sweep check` prints.
pub fn check_report(plan: &Plan, threads: usize) -> String {
    let spec = &plan.spec;
    let sim = &spec.simulation;
    let mut s = String::new();
    // A file name may hold terminal escape codes: shown escaped, never sent raw.
    let _ = writeln!(
        s,
        "spec {} ({}): valid",
        printable(&spec.file),
        printable(&spec.name)
    );
    // The window per road kind: from warmup_s on the stationary roads, the whole run on
    // step and bump.
    let stationary = spec.road_cases.iter().any(|r| r.kind.is_stationary());
    let event = spec.road_cases.iter().any(|r| !r.kind.is_stationary());
    let window = match (stationary, event) {
        (true, false) => format!("metrics from {} s", sim.warmup_s),
        (true, true) => format!(
            "metrics from {} s on sine and iso8608 roads, over the whole run on step and bump",
            sim.warmup_s
        ),
        _ => "metrics over the whole run (step and bump roads)".to_string(),
    };
    let _ = writeln!(
        s,
        "simulation: dt {} s, {} s ({} steps), {window}, control {}, seed {}",
        sim.dt_s,
        sim.duration_s,
        sim.n_steps,
        sim.control.name(),
        sim.seed
    );
    let kinds = RoadKind::ALL.map(|k| k.name());
    let _ = writeln!(s, "\nruns per model and road:");
    let _ = writeln!(
        s,
        "  {:<22}{:>10}{:>10}{:>10}{:>10}{:>12}",
        "model", kinds[0], kinds[1], kinds[2], kinds[3], "total"
    );
    for (model, row) in runs_per_model_and_road(plan) {
        let total: u64 = row.iter().sum();
        let _ = writeln!(
            s,
            "  {:<22}{:>10}{:>10}{:>10}{:>10}{:>12}",
            model.name(),
            row[0],
            row[1],
            row[2],
            row[3],
            total
        );
    }
    let _ = writeln!(
        s,
        "total: {} runs on {} road realisations, {:.3e} car-steps",
        plan.total_runs(),
        spec.road_cases.len(),
        plan.total_car_steps() as f64
    );
    if let Some(d) = &plan.spec.design {
        let design = &d.design;
        let per = if d.kind() == quarter_sweep_design::DesignKind::Saltelli {
            format!(" x (d + 2 = {})", d.params.len() + 2)
        } else {
            String::new()
        };
        let ranges: Vec<String> = d
            .params
            .iter()
            .zip(design.bounds())
            .map(|(p, b)| {
                let log = if b.scale == quarter_sweep_design::Scale::Log {
                    ", log"
                } else {
                    ""
                };
                format!("{} in [{}, {}{log}]", p.key(), b.min, b.max)
            })
            .collect();
        let _ = writeln!(
            s,
            "design: {}, {} samples{per} = {} points per model and road realisation{}; sampled: {}",
            d.kind().name(),
            design.samples(),
            design.points(),
            if d.kind() == quarter_sweep_design::DesignKind::Halton {
                String::new()
            } else {
                format!(" (seed {})", design.seed())
            },
            ranges.join(", ")
        );
    }
    if !plan.param_columns.is_empty() {
        let _ = writeln!(s, "swept columns: {}", plan.param_columns.join(", "));
    }
    let recorded: u64 = plan
        .groups
        .iter()
        .filter(|g| g.record)
        .map(|g| g.runs)
        .sum();
    if recorded > 0 {
        let bytes = recorded as f64 * (sim.n_steps as f64 + 1.0) * 81.0;
        let _ = writeln!(
            s,
            "record: {recorded} runs get a time series (about {:.1} MB before compression)",
            bytes / 1e6
        );
        if bytes > RECORD_WARN_BYTES {
            let _ = writeln!(
                s,
                "warning: the record filters would write {:.1} GB of time series (more than \
                 1 GB); narrow them (model, road, replicate) or shorten the runs",
                bytes / 1e9
            );
        }
    }

    let needs = budget::needs(plan, threads);
    let _ = writeln!(
        s,
        "output: results about {}{}; {} on DIR's file system at the peak{}",
        budget::human_bytes(needs.results_bytes),
        if needs.timeseries_bytes > 0.0 {
            format!(
                ", time series about {}",
                budget::human_bytes(needs.timeseries_bytes)
            )
        } else {
            String::new()
        },
        budget::human_bytes(needs.peak_disk_bytes),
        if needs.waves > 1 {
            format!(
                " (the merge: {} sealed parts and the merged files at once)",
                needs.waves
            )
        } else {
            " (one wave: written once, no merge)".to_string()
        }
    );
    let _ = writeln!(
        s,
        "memory: about {} at the peak on {threads} thread(s) (the largest wave: {} runs, {} road \
         realisation(s), {} recorded step points held{})",
        budget::human_bytes(needs.peak_memory_bytes),
        needs.wave.0,
        needs.wave.1,
        needs.wave.2,
        if crate::exec::spool::spools(plan.spec.simulation.n_steps) && !spec.record.is_empty() {
            format!(
                "; recorded runs stream their time series to disk {} step points at a time",
                crate::RECORD_PIECE_POINTS
            )
        } else {
            String::new()
        }
    );
    for w in &spec.warnings {
        let _ = writeln!(s, "warning: {}", printable(w));
    }
    for (i, f) in spec.record.iter().enumerate() {
        let matched = spec
            .road_cases
            .iter()
            .any(|case| spec.models.iter().any(|&m| f.matches(m, case)));
        if !matched {
            let mut what = Vec::new();
            if let Some(m) = f.model {
                what.push(format!("model: {m}"));
            }
            if let Some(r) = f.road {
                what.push(format!("road: {}", r.name()));
            }
            if let Some(c) = f.road_class {
                what.push(format!("road_class: {}", c.letter()));
            }
            if let Some(r) = f.replicate {
                what.push(format!("replicate: {r}"));
            }
            let _ = writeln!(
                s,
                "warning: record filter {} ({{{}}}) matches no run of this sweep: nothing is \
                 recorded for it (is the model in `models` and the road in `roads`?)",
                i + 1,
                what.join(", ")
            );
        }
    }

    let seconds = budget::seconds(plan, threads, &needs);
    let _ = writeln!(
        s,
        "estimated time: {} on {threads} thread(s) (from a sample batch of each model \
         simulated and written here)",
        human_seconds(seconds)
    );

    if spec
        .models
        .iter()
        .any(|m| SpringKind::AIR.contains(&m.spring))
    {
        let _ = writeln!(
            s,
            "\nair spring at dh = 0 (F_air(0) carries the static load by assumption, docs/design.md section 1):"
        );
        let _ = writeln!(
            s,
            "  {:>9} {:>9} {:>8} {:>6} {:>7} {:>9} {:>9} {:>6} {:>10} {:>8} {:>17}",
            Param::P0.key(),
            Param::Pa.key(),
            Param::V0.key(),
            "n",
            Param::H0.key(),
            "m_s kg",
            "F_air0 N",
            "/m_s g",
            "k_air0 N/m",
            "f_body",
            "stroke dh m"
        );
        let get = |p: Param| spec.axes[p as usize].values.clone();
        let combos: Vec<(CarParams, f64)> = {
            let mut v = Vec::new();
            for &p0 in &get(Param::P0) {
                for &pa in &get(Param::Pa) {
                    for &v0 in &get(Param::V0) {
                        for &n in &get(Param::PolytropicN) {
                            for &h0 in &get(Param::H0) {
                                for &ms in &get(Param::SprungMass) {
                                    let car = CarParams::default()
                                        .with(Param::P0, p0)
                                        .with(Param::Pa, pa)
                                        .with(Param::V0, v0)
                                        .with(Param::PolytropicN, n)
                                        .with(Param::H0, h0);
                                    v.push((car, ms));
                                }
                            }
                        }
                    }
                }
            }
            v
        };
        let shown = 12;
        for (air_car, ms) in combos.iter().take(shown) {
            let spring = AirSpring::new(AirSpringParams::of(air_car));
            let load = ms * GRAVITY_M_S2;
            let car = air_car.with(Param::SprungMass, *ms);
            let f_body = LinearQuarterCar::air_linearised(&car)
                .modes()
                .ok()
                .and_then(|m| {
                    m.first()
                        .map(|m| format!("{:.3} Hz", m.natural_frequency_hz))
                })
                .unwrap_or_else(|| "-".into());
            let stroke = spring
                .stroke_m()
                .map(|(lo, hi)| format!("{lo:+.4}..{hi:+.4}"))
                .unwrap_or_else(|| "none (k_air(0) <= 0)".into());
            let _ = writeln!(
                s,
                "  {:>9.4e} {:>9.4e} {:>8.4} {:>6.3} {:>7.4} {:>9.1} {:>9.0} {:>6.2} {:>10.0} {:>8} {:>17}",
                car[Param::P0], car[Param::Pa], car[Param::V0], car[Param::PolytropicN], car[Param::H0], ms, spring.static_force_n(),
                spring.static_force_n() / load, spring.stiffness_n_per_m(0.0), f_body, stroke
            );
        }
        if combos.len() > shown {
            let _ = writeln!(s, "  ... and {} more combinations", combos.len() - shown);
        }
        // A step or bump lifts the wheel before the body follows and the wheel overshoots:
        // measured peak compression on the seed car's step (warm-up 0) is 1.17x the
        // amplitude for air_passive and 1.65x for air_skyhook (c_min = 0, the wheel hop
        // undamped while the valve is off). Warn where 1.7x an amplitude exceeds the
        // compression stroke of some air spring in the grid.
        let (_, min_compression) = smallest_air_stroke_m(combos.iter().map(|(c, _)| c));
        let mut worst: Vec<(String, f64)> = Vec::new();
        for case in &spec.road_cases {
            let lift = match case.road {
                Road::Step { amplitude_m, .. } => Some(("step amplitude_m", amplitude_m.abs())),
                Road::Bump { height_m, .. } => Some(("bump height_m", height_m.abs())),
                Road::Sine { amplitude_m, .. } => Some(("sine amplitude_m", amplitude_m.abs())),
                _ => None,
            };
            if let Some((key, a)) = lift {
                if PEAK_COMPRESSION_PER_AMPLITUDE * a > min_compression
                    && !worst.iter().any(|(k, v)| k == key && *v >= a)
                {
                    worst.retain(|(k, _)| k != key);
                    worst.push((key.to_string(), a));
                }
            }
        }
        for (key, a) in worst {
            let _ = writeln!(
                s,
                "warning: {key} up to {a} m: the suspension compresses up to about \
                 {PEAK_COMPRESSION_PER_AMPLITUDE}x that, beyond the smallest compression stroke \
                 in the grid ({min_compression:.4} m); air-spring runs on it are likely to \
                 leave the stroke (status stroke_exceeded, metrics null)"
            );
        }
    }
    orifice(&mut s, spec);
    lqr_gains(&mut s, spec);
    let warnings = contact::warnings(plan);
    if !warnings.is_empty() {
        let _ = writeln!(s, "\ntire and stroke (linear estimates):");
        for w in warnings {
            let _ = writeln!(s, "{w}");
        }
    }
    s
}

/// The `air2` orifice: its fastest flow mode against RK4 at the spec's dt (a spec past
/// the limit is refused before this: crate::spec::orifice), a warning within a factor 2
/// of it, and the corner frequency where the spring changes from lumped to bag alone.
fn orifice(s: &mut String, spec: &crate::Spec) {
    if !spec.models.iter().any(|m| m.spring == SpringKind::Air2) {
        return;
    }
    let (rate, car) = crate::spec::orifice::fastest_orifice(&spec.axes);
    let dt = spec.simulation.dt_s;
    let limit = crate::spec::RK4_STABILITY_LIMIT;
    let _ = writeln!(s, "\nair2 orifice (linearised at rest):");
    if rate == 0.0 {
        let _ = writeln!(
            s,
            "  the valve is closed in every run (orifice_diameter_m = 0): the bag alone"
        );
        return;
    }
    let _ = writeln!(
        s,
        "  fastest flow mode {rate:.4e} 1/s (orifice_diameter_m = {} m): rate x dt_s = {:.3}, RK4 takes up to {limit} (dt_s <= {:.3e} s)",
        car[Param::OrificeDiameter],
        rate * dt,
        limit / rate
    );
    if rate * dt > 0.5 * limit {
        let _ = writeln!(
            s,
            "warning: air2: the orifice's flow mode is within a factor 2 of explicit RK4's stability limit at dt_s = {dt} (rate x dt_s = {:.3} of {limit}): a slightly wider orifice or a longer step makes the runs unstable (status flow_unstable); dt_s <= {:.3e} s keeps a factor 2",
            rate * dt,
            0.5 * limit / rate
        );
    }
}

/// The clipped-LQR gains at the spec's first value of every axis, one line per `lqr`
/// model, with 12 significant digits (enough to compare with another Riccati solver).
fn lqr_gains(s: &mut String, spec: &crate::Spec) {
    let models: Vec<ModelKind> = spec
        .models
        .iter()
        .copied()
        .filter(|m| m.damper == DamperKind::Lqr)
        .collect();
    if models.is_empty() {
        return;
    }
    let car = crate::spec::first_car(&spec.axes);
    let _ = writeln!(
        s,
        "\nclipped LQR gain K of u = -K x, x = [x_s - x_u, v_s, x_u - z, v_u] (N/m, N s/m, N/m, N s/m), at the first value of every axis:"
    );
    for model in models {
        let design = match model.spring {
            SpringKind::Linear => LqrDesign::of::<Linear>(&car),
            SpringKind::Air => LqrDesign::of::<Air>(&car),
            SpringKind::Air2 => LqrDesign::of::<Air2>(&car),
        };
        let line = match design.gain() {
            Ok(k) => format!(
                "[{:.11e}, {:.11e}, {:.11e}, {:.11e}] (design stiffness {:.11e} N/m)",
                k[0], k[1], k[2], k[3], design.spring_stiffness_n_per_m
            ),
            Err(e) => format!("no gain: {e}"),
        };
        let _ = writeln!(s, "  {:<22}{line}", model.name());
    }
}

/// The smallest extension and compression stroke (both positive, m) of the air springs
/// of `cars`; infinite when none has a valid stroke.
pub(crate) fn smallest_air_stroke_m<'a>(cars: impl Iterator<Item = &'a CarParams>) -> (f64, f64) {
    cars.filter_map(|c| AirSpring::new(AirSpringParams::of(c)).stroke_m())
        .fold((f64::INFINITY, f64::INFINITY), |(ext, comp), (lo, hi)| {
            (ext.min(-lo), comp.min(hi))
        })
}

fn human_seconds(s: f64) -> String {
    if s < 0.05 {
        "under 0.1 s".into()
    } else if s < 10.0 {
        format!("about {s:.1} s")
    } else if s < 120.0 {
        format!("about {s:.0} s")
    } else if s < 7200.0 {
        format!("about {:.0} min", s / 60.0)
    } else {
        format!("about {:.1} h", s / 3600.0)
    }
}
