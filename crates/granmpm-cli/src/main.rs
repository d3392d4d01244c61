//! `granmpm`: run, check and resume granmpm scenarios.
//!
//!     granmpm run SCENARIO [--out DIR] [--variant V] [--velocity-fields on|off]
//!     granmpm check SCENARIO
//!     granmpm resume CHECKPOINT [--out DIR]
//!
//! Exit codes: 0 success, 2 bad input (the message names the key, the
//! material or the point), 1 a run that failed (the message names the point
//! and the step), 130 interrupted by Ctrl-C (after writing a checkpoint).
//! `RUST_LOG` controls the log on standard error.
#![allow(clippy::print_stdout, clippy::print_stderr)]

mod progress;
mod run;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use granmpm_grid::ShapeFunction;
use granmpm_io::{checkpoint, Scenario};
use run::{execute, Ended, Job};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// What went wrong, and so which exit code.
pub enum Failure {
    /// The scenario, the checkpoint or the command line is at fault (exit 2).
    Input(anyhow::Error),
    /// The run itself failed (exit 1).
    Run(anyhow::Error),
}

#[derive(Parser)]
#[command(
    name = "granmpm",
    version,
    about = "Material Point Method with velocity fields for granular flow"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum Variant {
    Mpm,
    Ugimp,
    Cpgimp,
    Cpdi,
}

#[derive(Clone, Copy, ValueEnum)]
enum OnOff {
    On,
    Off,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario, writing outputs and checkpoints into a folder.
    Run {
        /// The scenario file (TOML; see docs/scenarios.md).
        scenario: PathBuf,
        /// Output folder (default: the scenario's name with `.out`, in the current folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override the scenario's MPM variant.
        #[arg(long, value_enum)]
        variant: Option<Variant>,
        /// Override whether velocity fields are on.
        #[arg(long, value_enum)]
        velocity_fields: Option<OnOff>,
    },
    /// Parse and check a scenario, and print what it sets up.
    Check {
        /// The scenario file.
        scenario: PathBuf,
    },
    /// Continue a run from a checkpoint; the result is bit-identical to the uninterrupted run.
    Resume {
        /// A checkpoint file (`checkpoint_<step>.bin` in a run's output folder).
        checkpoint: PathBuf,
        /// Output folder (default: the checkpoint's folder).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        let _ = ctrlc::set_handler(move || {
            if flag.swap(true, Ordering::SeqCst) {
                eprintln!("granmpm: interrupted twice, stopping now");
                std::process::exit(130);
            }
            eprintln!("granmpm: interrupted; writing a checkpoint and stopping after this step (Ctrl-C again to stop at once)");
        });
    }
    let result = match cli.command {
        Command::Run {
            scenario,
            out,
            variant,
            velocity_fields,
        } => run_scenario(&scenario, out, variant, velocity_fields, &interrupted),
        Command::Check { scenario } => check(&scenario).map(|_| Ended::Finished),
        Command::Resume { checkpoint, out } => resume(&checkpoint, out, &interrupted),
    };
    match result {
        Ok(Ended::Finished) => ExitCode::SUCCESS,
        Ok(Ended::Interrupted(path)) => {
            eprintln!(
                "granmpm: stopped; resume with `granmpm resume {}`",
                path.display()
            );
            ExitCode::from(130)
        }
        Err(Failure::Input(e)) => {
            eprintln!("granmpm: error: {e:#}");
            ExitCode::from(2)
        }
        Err(Failure::Run(e)) => {
            eprintln!("granmpm: run failed: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn load(path: &Path) -> Result<Scenario, Failure> {
    Scenario::load(path).map_err(|e| Failure::Input(e.into()))
}

/// Call `f::<D>()` for the scenario's dimension.
macro_rules! by_dimension {
    ($d:expr, $f:ident ( $($arg:expr),* )) => {
        match $d {
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            _ => $f::<3>($($arg),*),
        }
    };
}

fn run_scenario(
    path: &Path,
    out: Option<PathBuf>,
    variant: Option<Variant>,
    velocity_fields: Option<OnOff>,
    interrupted: &AtomicBool,
) -> Result<Ended, Failure> {
    let mut scenario = load(path)?;
    if let Some(v) = variant {
        scenario.variant = match v {
            Variant::Mpm => ShapeFunction::Mpm,
            Variant::Ugimp => ShapeFunction::Ugimp,
            Variant::Cpgimp => ShapeFunction::Cpgimp,
            Variant::Cpdi => ShapeFunction::Cpdi,
        };
    }
    if let Some(f) = velocity_fields {
        scenario.velocity_fields = matches!(f, OnOff::On);
    }
    let out = out.unwrap_or_else(|| {
        let stem = path
            .file_stem()
            .map_or("granmpm".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("{stem}.out"))
    });
    let d = scenario
        .check_dimension(path)
        .map_err(|e| Failure::Input(e.into()))?;
    by_dimension!(d, start(scenario, path, out, interrupted))
}

fn start<const D: usize>(
    scenario: Scenario,
    path: &Path,
    out: PathBuf,
    interrupted: &AtomicBool,
) -> Result<Ended, Failure> {
    // The points' origins only serve set-up errors: drop them before the run.
    let granmpm_io::Setup {
        simulation, steps, ..
    } = scenario
        .build::<D>(path)
        .map_err(|e| Failure::Input(e.into()))?;
    let job = Job {
        total_steps: steps,
        scenario,
        scenario_path: path.to_path_buf(),
        out,
        resume: None,
    };
    execute(simulation, &job, interrupted)
}

fn resume(path: &Path, out: Option<PathBuf>, interrupted: &AtomicBool) -> Result<Ended, Failure> {
    let d = checkpoint::dimension(path).map_err(|e| Failure::Input(e.into()))?;
    if !(1..=3).contains(&d) {
        return Err(Failure::Input(anyhow::anyhow!(
            "{}: a checkpoint of dimension {d}",
            path.display()
        )));
    }
    let out = out.unwrap_or_else(|| {
        path.parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
    });
    by_dimension!(d, continue_from(path, out, interrupted))
}

fn continue_from<const D: usize>(
    path: &Path,
    out: PathBuf,
    interrupted: &AtomicBool,
) -> Result<Ended, Failure> {
    let cp = checkpoint::read::<D>(path).map_err(|e| Failure::Input(e.into()))?;
    let simulation = granmpm_solver::Simulation::from_state(cp.state)
        .with_context(|| format!("{}: the saved state is not valid", path.display()))
        .map_err(Failure::Input)?;
    eprintln!(
        "granmpm: resuming at step {} of {}",
        simulation.step_count(),
        cp.total_steps
    );
    let job = Job {
        total_steps: cp.total_steps,
        scenario: cp.scenario,
        scenario_path: cp.scenario_path,
        out,
        resume: Some(cp.outputs),
    };
    execute(simulation, &job, interrupted)
}

fn check(path: &Path) -> Result<(), Failure> {
    let scenario = load(path)?;
    let d = scenario
        .check_dimension(path)
        .map_err(|e| Failure::Input(e.into()))?;
    by_dimension!(d, summarise(&scenario, path))
}

fn summarise<const D: usize>(scenario: &Scenario, path: &Path) -> Result<(), Failure> {
    let setup = scenario
        .build::<D>(path)
        .map_err(|e| Failure::Input(e.into()))?;
    let sim = &setup.simulation;
    let grid = sim.grid();
    let n = sim.points().len();
    let bytes = sim.allocated_bytes();
    println!("{}: valid {D}D scenario", path.display());
    println!(
        "  variant {}, velocity fields {}, scheme {}",
        scenario.variant.name(),
        if scenario.velocity_fields {
            "on"
        } else {
            "off"
        },
        scenario.scheme.name()
    );
    println!(
        "  {n} material points, {} materials: {}",
        scenario.materials.len(),
        scenario
            .materials
            .iter()
            .map(|m| format!("{} ({})", m.name, m.model.name()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "  grid: {:?} cells of {} m from {:?}, {} nodes",
        grid.cells(),
        grid.spacing(),
        grid.origin().0,
        grid.node_count()
    );
    println!(
        "  {} steps of {} s (to t = {} s)",
        setup.steps,
        sim.config().dt,
        setup.steps as f64 * sim.config().dt
    );
    println!("  memory of the simulation: {:.1} MB (points, grid masks and the step's scratch, as built)", bytes as f64 / 1e6);
    Ok(())
}
