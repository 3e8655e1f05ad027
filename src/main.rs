//! `sweep`: massively parallel parameter sweeps of quarter-car suspension models.
//!
//! Stages: clap parses the arguments, [`quarter_sweep::Spec`] checks the YAML,
//! [`quarter_sweep::Plan`] expands it, [`quarter_sweep::run`] simulates and writes Parquet.

use anyhow::Context;
use clap::{Parser, Subcommand};
use quarter_sweep::{check_report, Plan, RunOptions, Spec, DEFAULT_BATCH_SIZE};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "sweep",
    version,
    about = "Massively parallel parameter sweeps of quarter-car suspension models",
    after_help = "Examples:\n  sweep check sweeps/pressure_vs_zeta.yaml\n  sweep run sweeps/pressure_vs_zeta.yaml\n  sweep run sweeps/paper.yaml --out out/paper --threads 2"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate every run of a spec and write DIR/results.parquet.
    #[command(
        after_help = "Examples:\n  sweep run sweeps/pressure_vs_zeta.yaml\n  sweep run sweeps/smoke.yaml --out /tmp/smoke --threads 1 --quiet\n\nOutput: DIR/results.parquet (one row per run) and, when the spec has `record`\nfilters, DIR/timeseries.parquet. Files appear only when complete."
    )]
    Run {
        /// The YAML spec.
        spec: PathBuf,
        /// Output directory [default: out/<spec name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads; 0 means all cores.
        #[arg(long, value_name = "N", default_value_t = 0)]
        threads: usize,
        /// Cars per batch (results are identical for any value).
        #[arg(long, value_name = "N", default_value_t = DEFAULT_BATCH_SIZE, hide = true)]
        batch_size: u64,
        /// No progress bar and no summary.
        #[arg(long)]
        quiet: bool,
    },
    /// Validate a spec; print the grid size, a time estimate and air-spring sanity figures.
    #[command(after_help = "Example:\n  sweep check sweeps/pressure_vs_zeta.yaml")]
    Check {
        /// The YAML spec.
        spec: PathBuf,
        /// Threads assumed by the time estimate; 0 means all cores.
        #[arg(long, value_name = "N", default_value_t = 0)]
        threads: usize,
    },
}

fn cores(threads: usize) -> usize {
    if threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        threads
    }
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
        eprintln!("Error: {err:#}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match cli.command {
        Command::Check { spec, threads } => {
            let spec = Spec::load(&spec)?;
            let plan = Plan::new(spec);
            write!(stdout, "{}", check_report(&plan, cores(threads)))?;
        }
        Command::Run {
            spec,
            out,
            threads,
            batch_size,
            quiet,
        } => {
            let spec = Spec::load(&spec)?;
            let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(&spec.name));
            let plan = Plan::new(spec);
            let opts = RunOptions {
                out_dir: out_dir.clone(),
                threads,
                batch_size,
                progress: !quiet && std::io::stderr().is_terminal(),
            };
            let summary = quarter_sweep::run(&plan, &opts)
                .with_context(|| format!("running {}", plan.spec.file))?;
            if !quiet {
                let flagged: Vec<String> = summary
                    .status_counts
                    .iter()
                    .skip(1)
                    .filter(|(_, n)| *n > 0)
                    .map(|(k, n)| format!("{n} {k}"))
                    .collect();
                writeln!(
                    stdout,
                    "{} runs: {} ok{}; {:.2} s wall on {} thread(s), {:.3e} car-steps/s",
                    summary.runs,
                    summary.status_counts[0].1,
                    if flagged.is_empty() {
                        String::new()
                    } else {
                        format!(", flagged: {}", flagged.join(", "))
                    },
                    summary.wall_s,
                    summary.threads,
                    summary.car_steps_per_s()
                )?;
                writeln!(stdout, "results: {}", summary.results_path.display())?;
                if let Some(ts) = &summary.timeseries_path {
                    writeln!(stdout, "time series: {}", ts.display())?;
                }
            }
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
