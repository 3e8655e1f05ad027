//! `sweep`: massively parallel parameter sweeps of quarter-car suspension models.
//!
//! Stages: clap parses the arguments, [`quarter_sweep::Spec`] checks the YAML,
//! [`quarter_sweep::Plan`] expands it, [`quarter_sweep::run`] simulates and writes Parquet;
//! `plot` and `report` read a results directory with [`quarter_sweep_report`].

mod stiffness;

use anyhow::Context;
use clap::{Parser, Subcommand};
use quarter_sweep::{
    check_output_dir, check_report, printable, printable_lines, worker_threads, Plan, RunError,
    RunOptions, Shard, Spec, DEFAULT_BATCH_SIZE, DEFAULT_CHECKPOINT_RUNS,
};
use quarter_sweep_io::columns as col;
use quarter_sweep_report::{
    plot, sensitivity, write_report, PlotKind, PlotRequest, Results, SensitivityRequest, TimeRange,
};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Parser, Debug)]
#[command(
    name = "sweep",
    version,
    about = "Massively parallel parameter sweeps of quarter-car suspension models",
    after_help = "Examples:\n  sweep check sweeps/pressure_vs_zeta.yaml\n  sweep run sweeps/pressure_vs_zeta.yaml\n  sweep run sweeps/paper.yaml --out out/paper --threads 2\n  sweep report out/paper"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The flags of a run, shared by `sweep run` and `sweep evaluate`.
#[derive(clap::Args, Debug, Clone, Copy)]
struct RunFlags {
    /// Worker threads; 0 means all cores.
    #[arg(long, value_name = "N", default_value_t = 0)]
    threads: usize,
    /// Cars per batch (results are identical for any value).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_BATCH_SIZE, hide = true)]
    batch_size: u64,
    /// Run only part K of N of the plan (consecutive runs of about 1/N of the
    /// cost), writing DIR/results-shard-K-of-N.parquet; the N shards together are the
    /// whole sweep, read as one table from DIR.
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
    /// Finish the unfinished sweep saved for DIR (after a crash, kill or Ctrl-C):
    /// only the missing runs are simulated, and the results equal an uninterrupted
    /// run's. Refused if DIR was started with another spec. With nothing saved it runs
    /// the whole sweep; with the results already complete it does nothing.
    #[arg(long)]
    resume: bool,
    /// Seal progress after every RUNS finished runs (and at least every 1e9
    /// car-steps) in the checkpoint beside DIR.
    #[arg(long, value_name = "RUNS", default_value_t = DEFAULT_CHECKPOINT_RUNS,
          value_parser = clap::value_parser!(u64).range(1..=1_048_576))]
    checkpoint_every: u64,
    /// No progress bar and no summary.
    #[arg(long)]
    quiet: bool,
    /// Allow more than 4 threads per available core (never more than 1024).
    #[arg(long)]
    oversubscribe: bool,
    /// Replace another spec's dataset in DIR (its results, time series and report,
    /// or shards of another layout) with this run's; without it DIR is refused.
    #[arg(long)]
    force: bool,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate every run of a spec and write DIR/results.parquet.
    #[command(
        after_help = "Examples:\n  sweep run sweeps/pressure_vs_zeta.yaml\n  sweep run sweeps/smoke.yaml --out /tmp/smoke --threads 1 --quiet\n  sweep run sweeps/paper.yaml --out out/paper --shard 2/3\n\nOutput: DIR/results.parquet (one row per run) and, when the spec has `record`\nfilters, DIR.timeseries/results.parquet beside DIR (DIR holds only results tables, so\nevery Parquet reader reads it as one table). Files appear only when complete.\n\nProgress is sealed as the sweep goes in a hidden checkpoint beside DIR\n(PARENT/.NAME.sweep-partial, outside DIR so readers never see it). After a crash,\nkill or Ctrl-C, the same command with --resume simulates only the missing runs."
    )]
    Run {
        /// The YAML spec.
        spec: PathBuf,
        /// Output directory [default: out/<spec name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        flags: RunFlags,
    },
    /// Draw a figure from a results directory, as PNG or SVG (by the file name).
    #[command(
        after_help = "Kinds:\n  heatmap      METRIC over two swept axes (--x, --y), colour bar with units\n  line         METRIC against one swept axis (--x), one line per --by (default model)\n  timeseries   x_s, a_s, tire force of the recorded runs of one road (--road), the\n               whole run or --t-range START,END (or `event`), two points per pixel\n               column (each column's min and max)\n  improvement  percent reduction of each --metric relative to --baseline, per road\n  pareto       --x (default rms_acc_m_s2) against --y (default rms_tire_force_n, or\n               dlc), one colour per --by (default model), one panel and one\n               front per road, non-dominated runs highlighted and written to\n               <figure>.csv\n  sensitivity  Sobol' indices S1 and ST per parameter with 95 % intervals, from\n               DIR.sensitivity.parquet (`sweep sensitivity` writes it; --metric picks one)\n  stiffness    the air2 spring's |K(f)| and loss angle, 0.1-100 Hz, linearised at\n               rest, one line per orifice diameter of the sweep's air2 runs\n\nWhere several runs share a point (replicates), their mean is drawn.\n\nExamples:\n  sweep plot out/pressure_vs_zeta heatmap --metric rms_acc_m_s2 --x p0_pa --y zeta_sky \\\n      --filter model=air_skyhook --out heatmap.svg\n  sweep plot out/paper timeseries --road step --out step.png\n  sweep plot out/paper improvement --out improvement.png\n  sweep plot out/pressure_vs_zeta pareto --y dlc --out pareto.png"
    )]
    Plot {
        /// The results directory (what `sweep run --out` wrote).
        dir: PathBuf,
        /// heatmap, line, timeseries, improvement, pareto, sensitivity or stiffness.
        #[arg(value_parser = ["heatmap", "line", "timeseries", "improvement", "pareto", "sensitivity", "stiffness"])]
        kind: String,
        /// The metric (heatmap, line; repeatable for improvement).
        #[arg(long, value_name = "COLUMN")]
        metric: Vec<String>,
        /// Horizontal axis (heatmap, line; pareto: the comfort metric, default
        /// rms_acc_m_s2).
        #[arg(long, value_name = "COLUMN")]
        x: Option<String>,
        /// Vertical axis (heatmap; pareto: the road-holding metric, default
        /// rms_tire_force_n, e.g. dlc).
        #[arg(long, value_name = "COLUMN")]
        y: Option<String>,
        /// One line per value of this column (line).
        #[arg(long, value_name = "COLUMN", default_value = "model")]
        by: String,
        /// Road kind of the time series (timeseries) [default: the first recorded].
        #[arg(long)]
        road: Option<String>,
        /// Only START..END seconds of the time series (timeseries), e.g. `0.5,3.5`; or
        /// `event`: from 0.5 s before the road profile leaves zero (a step, a bump) to 3 s
        /// after it [default: the whole run].
        #[arg(long, value_name = "START,END")]
        t_range: Option<String>,
        /// Baseline model (improvement).
        #[arg(long, default_value = "linear_passive")]
        baseline: String,
        /// Keep only rows where COLUMN equals VALUE (repeatable).
        #[arg(long, value_name = "COLUMN=VALUE")]
        filter: Vec<String>,
        /// The figure file, .png or .svg [default: DIR.report/figures/KIND.png].
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Width in pixels.
        #[arg(long, default_value_t = 900)]
        width: u32,
        /// Height in pixels.
        #[arg(long, default_value_t = 650)]
        height: u32,
    },
    /// Write DIR.report/report.md with the seed study's tables and figures
    /// (DIR.report/figures/).
    #[command(
        after_help = "Example:\n  sweep run sweeps/paper.yaml --out out/paper && sweep report out/paper --claims docs/paper/claims.yaml"
    )]
    Report {
        /// The results directory.
        dir: PathBuf,
        /// A claims file (YAML, e.g. docs/paper/claims.yaml): adds a "Claims" table with
        /// the seed's value, ours and a verdict for each claim.
        #[arg(long, value_name = "FILE")]
        claims: Option<PathBuf>,
    },
    /// Run a table of points from an outside sampler (SALib, scipy.stats.qmc, OpenTURNS,
    /// pymoo): each row's parameters on every road and model of the base spec, in input
    /// order, with sample_id the row.
    #[command(
        after_help = "POINTS is a .csv (a header of spec keys, one point per line) or a .parquet table\n(numeric columns named by spec key): `p0_pa` or `air_spring.p0_pa`. Every value must be\nin its parameter's range; an unknown column, a missing value or a value out of range is\nan error naming the row and the column. The base spec gives everything else (roads,\nmodels, simulation, the other parameters) and may not also give a column's parameter.\n\nExamples:\n  sweep evaluate points.csv --base sweeps/smoke.yaml --out out/points\n  python -c \"from scipy.stats import qmc; ...\" > points.csv && sweep evaluate points.csv --base base.yaml"
    )]
    Evaluate {
        /// The points table (.csv or .parquet).
        points: PathBuf,
        /// The spec that gives the roads, models and the parameters the points do not.
        #[arg(long, value_name = "SPEC")]
        base: PathBuf,
        /// Output directory [default: out/<points file stem>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        flags: RunFlags,
    },
    /// First-order and total Sobol' indices of a Saltelli sweep, per group, with bootstrap
    /// 95 % intervals: printed and written to DIR.sensitivity.parquet.
    #[command(
        after_help = "The estimators are SALib's `analyze.sobol` without second order (Saltelli 2010 first\norder, Jansen total), on the metric standardised per group; the intervals are +-1.96\nstandard deviations of the estimates over --bootstrap resamples of the base points.\nEvery group must hold all N (d + 2) runs of the design (read a sharded sweep whole).\n\nExamples:\n  sweep run sweeps/sensitivity.yaml --out out/sensitivity\n  sweep sensitivity out/sensitivity --metric rms_acc_wk_m_s2 --metric dlc\n  sweep sensitivity out/sensitivity --metric rms_acc_m_s2 --by model,road\n  sweep plot out/sensitivity sensitivity --out sensitivity.png"
    )]
    Sensitivity {
        /// The results directory of a `design: {kind: saltelli}` sweep.
        dir: PathBuf,
        /// The metric column (repeatable).
        #[arg(long, value_name = "COLUMN", required = true)]
        metric: Vec<String>,
        /// Group keys, comma-separated [default: model, road and every other column
        /// that identifies a run and varies].
        #[arg(long, value_name = "COLUMNS", value_delimiter = ',')]
        by: Option<Vec<String>>,
        /// Bootstrap resamples for the intervals (0: none).
        #[arg(long, value_name = "N", default_value_t = 1000,
              value_parser = clap::value_parser!(u64).range(0..=100_000))]
        bootstrap: u64,
    },
    /// Validate a spec; print the grid size, a time estimate and air-spring sanity figures.
    #[command(after_help = "Example:\n  sweep check sweeps/pressure_vs_zeta.yaml")]
    Check {
        /// The YAML spec.
        spec: PathBuf,
        /// Threads assumed by the time estimate; 0 means all cores.
        #[arg(long, value_name = "N", default_value_t = 0)]
        threads: usize,
        /// The output directory `sweep run` would write (checked: it must be writable,
        /// and on its parent's file system) [default: out/<spec name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

fn main() {
    let cli = Cli::parse();
    if let Err(err) = run(cli) {
        if err
            .chain()
            .filter_map(|e| e.downcast_ref::<std::io::Error>())
            .any(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
        {
            std::process::exit(0);
        }
        // A file name or a quoted spec line may hold terminal escape codes: never raw.
        eprintln!("Error: {}", printable_lines(&message(&err)));
        std::process::exit(1);
    }
}

/// The error and its causes, each said once: the library's messages already include their
/// cause's text, which `{:#}` would repeat.
fn message(err: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if !out.contains(&text) {
            if !out.is_empty() {
                out.push_str(": ");
            }
            out.push_str(&text);
        }
    }
    out
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match cli.command {
        Command::Plot {
            dir,
            kind,
            metric,
            x,
            y,
            by,
            road,
            t_range,
            baseline,
            filter,
            out,
            width,
            height,
        } => {
            let results = Results::load(&dir)?;
            let need = |v: Option<String>, flag: &str| {
                v.with_context(|| format!("`sweep plot {kind}` needs --{flag} COLUMN"))
            };
            let one_metric = || -> anyhow::Result<String> {
                match metric.as_slice() {
                    [m] => Ok(m.clone()),
                    [] => anyhow::bail!("`sweep plot {kind}` needs --metric COLUMN"),
                    _ => anyhow::bail!("`sweep plot {kind}` takes one --metric"),
                }
            };
            let plot_kind = match kind.as_str() {
                "heatmap" => PlotKind::Heatmap {
                    metric: one_metric()?,
                    x: need(x, "x")?,
                    y: need(y, "y")?,
                },
                "line" => PlotKind::Line {
                    metric: one_metric()?,
                    x: need(x, "x")?,
                    by,
                },
                "timeseries" => PlotKind::Timeseries {
                    road,
                    t_range: match t_range.as_deref() {
                        None => None,
                        Some("event") => Some(TimeRange::Event),
                        Some(text) => {
                            let parsed = text.split_once(',').and_then(|(a, b)| {
                                Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?))
                            });
                            let (a, b) = parsed.with_context(|| {
                                format!("--t-range {text}: expected START,END in seconds (e.g. 0.5,3.5) or `event`")
                            })?;
                            Some(TimeRange::Seconds(a, b))
                        }
                    },
                },
                "improvement" => PlotKind::Improvement {
                    baseline,
                    metrics: if metric.is_empty() {
                        [col::RMS_ACC_M_S2, col::RMS_DISP_M, col::RMS_TIRE_FORCE_N]
                            .map(String::from)
                            .to_vec()
                    } else {
                        metric
                    },
                },
                "sensitivity" => PlotKind::Sensitivity {
                    metric: match metric.as_slice() {
                        [] => None,
                        [m] => Some(m.clone()),
                        _ => anyhow::bail!("`sweep plot sensitivity` takes at most one --metric"),
                    },
                },
                "stiffness" => PlotKind::Stiffness {
                    cars: stiffness::air2_cars(&results, &dir, &filter)?,
                },
                _ => PlotKind::Pareto {
                    x: x.unwrap_or_else(|| col::RMS_ACC_M_S2.into()),
                    y: y.unwrap_or_else(|| col::RMS_TIRE_FORCE_N.into()),
                    by: Some(by),
                },
            };
            let filters = filter
                .iter()
                .map(|f| {
                    f.split_once('=')
                        .map(|(k, v)| (k.to_string(), v.to_string()))
                        .with_context(|| format!("--filter {f}: expected COLUMN=VALUE"))
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            let out = out.unwrap_or_else(|| {
                quarter_sweep_io::Layout::new(&dir, None)
                    .figures_dir()
                    .join(format!("{kind}.png"))
            });
            let written = plot(
                &results,
                &PlotRequest {
                    kind: plot_kind,
                    filters,
                    out,
                    size: (width, height),
                },
            )?;
            for w in written {
                writeln!(stdout, "wrote {}", w.display())?;
            }
        }
        Command::Report { dir, claims } => {
            let results = Results::load(&dir)?;
            let claims = match &claims {
                Some(path) => Some((path.as_path(), quarter_sweep_report::Claims::load(path)?)),
                None => None,
            };
            let summary = write_report(&results, claims.as_ref().map(|(p, c)| (*p, c)))?;
            writeln!(
                stdout,
                "wrote {} and {} figure file(s) in {}",
                summary.report.display(),
                summary.figures.len(),
                quarter_sweep_io::Layout::new(&dir, None)
                    .figures_dir()
                    .display()
            )?;
        }
        Command::Sensitivity {
            dir,
            metric,
            by,
            bootstrap,
        } => {
            let results = Results::load(&dir)?;
            let text = results
                .spec
                .as_deref()
                .with_context(|| format!("{}: the results footer holds no spec", dir.display()))?;
            let footer_spec = format!("{} (the spec in its results footer)", dir.display());
            let spec = Spec::parse(&footer_spec, text.as_bytes())?;
            let design = match &spec.design {
                Some(d) if d.kind() == quarter_sweep::DesignKind::Saltelli => d,
                other => anyhow::bail!(
                    "{} is a {} sweep: Sobol' indices need a Saltelli design (`design: {{kind: saltelli, samples: N, parameters: ...}}`)",
                    dir.display(),
                    other.as_ref().map_or("grid", |d| d.kind().name())
                ),
            };
            let request = SensitivityRequest {
                parameters: design.params.iter().map(|p| p.key().to_string()).collect(),
                points: design.points(),
                metrics: metric,
                by,
                bootstrap: bootstrap as usize,
                seed: design.design.seed(),
            };
            let table = sensitivity(&results, &request)?;
            write!(stdout, "{}", table.text())?;
            let path = quarter_sweep_io::Layout::new(&dir, None).sensitivity();
            table.write(&path)?;
            writeln!(stdout, "\nwrote {}", path.display())?;
        }
        Command::Check { spec, threads, out } => {
            let spec = Spec::load(&spec)?;
            let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(&spec.name));
            let plan = Plan::new(spec);
            let threads = worker_threads(threads, true)?;
            write!(stdout, "{}", check_report(&plan, threads))?;
            writeln!(stdout, "{}", printable(&check_output_dir(&out_dir)?))?;
        }
        Command::Run { spec, out, flags } => {
            let spec_path = spec;
            let spec = Spec::load(&spec_path)?;
            let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(&spec.name));
            let again = format!("run {} --out {}", spec_path.display(), out_dir.display());
            execute(Plan::new(spec), out_dir, &flags, &again, &mut stdout)?;
        }
        Command::Evaluate {
            points,
            base,
            out,
            flags,
        } => {
            let table = quarter_sweep::load_points(&points)?;
            let spec = Spec::load(&base)?.with_points(&table)?;
            let stem = points
                .file_stem()
                .map_or_else(|| "points".into(), |s| s.to_string_lossy().into_owned());
            let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(stem));
            let again = format!(
                "evaluate {} --base {} --out {}",
                points.display(),
                base.display(),
                out_dir.display()
            );
            execute(Plan::new(spec), out_dir, &flags, &again, &mut stdout)?;
        }
    }
    Ok(())
}

/// Simulates `plan` into `out_dir` and prints the summary; `again` is the subcommand that
/// started it (for the hint after an interrupt).
fn execute(
    plan: Plan,
    out_dir: PathBuf,
    flags: &RunFlags,
    again: &str,
    stdout: &mut impl Write,
) -> anyhow::Result<()> {
    let RunFlags {
        threads,
        batch_size,
        shard,
        resume,
        checkpoint_every,
        quiet,
        oversubscribe,
        force,
    } = *flags;
    for w in &plan.spec.warnings {
        eprintln!("warning: {}", printable(w));
    }
    // Ctrl-C (and SIGTERM, as a scheduler sends before pre-empting) stops after
    // the batches in flight; a second one exits at once. Sealed work is safe
    // either way: it is only ever renamed into place complete.
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\nStopping: saving the finished runs (Ctrl-C again to quit now)");
    })
    .context("installing the Ctrl-C handler")?;
    let opts = RunOptions {
        out_dir: out_dir.clone(),
        threads,
        batch_size,
        progress: !quiet && std::io::stderr().is_terminal(),
        shard,
        resume,
        checkpoint_runs: checkpoint_every,
        cancel: Some(cancel),
        oversubscribe,
        force,
    };
    let summary = match quarter_sweep::run(&plan, &opts) {
        Err(e @ RunError::Interrupted { .. }) => {
            let shard = shard
                .map(|s| format!(" --shard {}/{}", s.k, s.n))
                .unwrap_or_default();
            // The binary as it was invoked (a path, an alias's target), so the hint
            // can be pasted as it is.
            let argv0 = std::env::args().next().unwrap_or_else(|| "sweep".into());
            eprintln!("{e}.\nTo finish the sweep, run:\n  {argv0} {again}{shard} --resume");
            std::process::exit(130);
        }
        r => r.with_context(|| format!("running {}", plan.spec.file))?,
    };
    if summary.already_complete {
        if !quiet {
            writeln!(
                stdout,
                "{} is already complete for this spec: nothing to do",
                summary.results_path.display()
            )?;
        }
        return Ok(());
    }
    if !quiet {
        if summary.resumed_runs > 0 {
            writeln!(
                stdout,
                "resumed: {} of {} runs were saved, {} simulated now",
                summary.resumed_runs,
                summary.runs,
                summary.runs - summary.resumed_runs
            )?;
        }
        let flagged: Vec<String> = summary
            .status_counts
            .iter()
            .skip(1)
            .filter(|(_, n)| *n > 0)
            .map(|(k, n)| format!("{n} {k}"))
            .collect();
        writeln!(
            stdout,
            "{} runs: {} ok{}; {:.2} s wall on {} thread(s), {:.3e} car-steps/s ({} kernel)",
            summary.runs,
            summary.status_counts[0].1,
            if flagged.is_empty() {
                String::new()
            } else {
                format!(", flagged: {}", flagged.join(", "))
            },
            summary.wall_s,
            summary.threads,
            summary.car_steps_per_s(),
            summary.backend
        )?;
        writeln!(stdout, "results: {}", summary.results_path.display())?;
        if let Some(ts) = &summary.timeseries_path {
            writeln!(stdout, "time series: {}", ts.display())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
