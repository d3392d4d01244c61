//! `granmpm`: run, check and resume granmpm scenarios.
//!
//!     granmpm run SCENARIO [--out DIR] [--variant V] [--velocity-fields on|off]
//!     granmpm check SCENARIO
//!     granmpm resume CHECKPOINT [--out DIR]
//!     granmpm plot OUT [--steps S,S,...] [--colour NAME,NAME,...] [--movie]
//!
//! Exit codes: 0 success, 2 bad input (the message names the key, the
//! material or the point; an output folder that cannot be used), 1 a run
//! that failed (the message names the point and the step), and after a
//! checkpoint, 128 + the signal for a run stopped by one: 130 for SIGINT
//! (Ctrl-C), 143 for SIGTERM (`kill`, a scheduler's time limit), 129 for
//! SIGHUP (a closed terminal). A second signal stops the run at once,
//! without waiting for that checkpoint: exit 1, as a failed run (the outputs
//! end at the last whole output step; resume from the last checkpoint
//! written), so that 128 + the signal always means a checkpoint was written.
//! `RUST_LOG` controls the log on standard error;
//! `RAYON_NUM_THREADS` the threads of the step (the same bits at any count).

/// Print a line to standard output. A closed reader (`granmpm check f | head`)
/// drops the rest of the output instead of panicking as `println!` does: the
/// run's results are on disk, and a report nobody reads is no failure.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

/// Print a line to standard error. A closed reader (`granmpm run f 2>&1 |
/// head -c 0`) drops the message instead of panicking as `eprintln!` does:
/// a progress line nobody reads must not stop a run or lose its checkpoint.
macro_rules! tell {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr().lock(), $($arg)*);
    }};
}

mod plot;
mod progress;
mod ranks;
mod run;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use granmpm_grid::ShapeFunction;
use granmpm_io::{checkpoint, RunFolder, Scenario};
use run::{execute, Ended, Job};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::Arc;

/// What went wrong, and so which exit code.
pub enum Failure {
    /// The scenario, the checkpoint or the command line is at fault (exit 2).
    Input(anyhow::Error),
    /// The run itself failed (exit 1).
    Run(anyhow::Error),
    /// Over MPI ranks: another rank failed and said why; this one exits
    /// with the code and no message of its own.
    Quiet(u8),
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
        /// Remove a previous run's files from the output folder, once the
        /// new run's set-up has passed every check (without it, a folder
        /// that holds them is refused); an input of the run is never removed.
        #[arg(long)]
        overwrite: bool,
        /// Refuse a set-up whose estimated memory exceeds this many MB
        /// (default: the memory the machine has available).
        #[arg(long, value_name = "MB")]
        max_memory: Option<u64>,
    },
    /// Parse and check a scenario, and print what it sets up.
    Check {
        /// The scenario file.
        scenario: PathBuf,
    },
    /// Draw a run's outputs as SVG charts into OUT/plots/: the points
    /// coloured by velocity field, 1D trajectories x(t), energies, and the
    /// number of fields and gas points over time.
    Plot {
        /// A run's output folder.
        out: PathBuf,
        /// The output steps whose points to draw (default: the first, middle and last).
        #[arg(long, value_delimiter = ',')]
        steps: Option<Vec<u64>>,
        /// Also colour the points by these, each its own chart
        /// (`<name>-<step>.svg`): any numeric column of the points files
        /// (pressure, density, plastic_strain, vx, grid_vx, ...), `speed`
        /// (the points' own), `grid_speed` (what they moved with), `phase` or `field`
        /// (the fields chart, drawn anyway). 3D runs are drawn as three projections.
        #[arg(long, value_delimiter = ',')]
        colour: Vec<String>,
        /// Also write the run as animated SVGs that a browser plays
        /// (`movie-field.svg`, and `movie-<name>.svg` for each `--colour`):
        /// every output step (at most 120, spread evenly), time shown.
        #[arg(long)]
        movie: bool,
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
        // A closed standard error must not stop a run: the subscriber's own
        // report of a failed write would itself be written there.
        .log_internal_errors(false)
        .init();
    let cli = Cli::parse();
    let stop = Arc::new(AtomicI32::new(0));
    // Only the commands that step a simulation stop at a checkpoint on a
    // signal; `check` and `plot` keep the default (a signal ends them: they
    // have no steps to finish, and a `check` blocked reading a pipe must
    // not ignore SIGTERM).
    let steps = matches!(cli.command, Command::Run { .. } | Command::Resume { .. });
    // Under `mpirun` with more than one rank (the `mpi` feature), the run
    // goes over the ranks (`ranks.rs`); signals then end it as mpirun
    // forwards them.
    let over = if steps { ranks::Ranks::several() } else { None };
    if steps {
        // Over ranks too: mpirun forwards the signal to every rank, which
        // agree on it after the step and checkpoint (Open MPI sends SIGKILL
        // a few seconds after SIGTERM: a checkpoint not written by then is
        // not written at all, never in part).
        watch_signals(stop.clone());
    }
    let result = match cli.command {
        Command::Run {
            scenario,
            out,
            variant,
            velocity_fields,
            overwrite,
            max_memory,
        } => run_scenario(
            &scenario,
            RunOptions {
                out,
                variant,
                velocity_fields,
                overwrite,
                max_memory: max_memory.map(|mb| mb.saturating_mul(1 << 20)),
            },
            &stop,
            over.as_ref(),
        ),
        Command::Check { scenario } => check(&scenario).map(|_| Ended::Finished),
        Command::Plot {
            out,
            steps,
            colour,
            movie,
        } => plot::plot(&out, steps, &colour, movie).map(|files| {
            for f in files {
                say!("{}", f.display());
            }
            Ended::Finished
        }),
        Command::Resume { checkpoint, out } => match &over {
            Some(ranks) => ranks.resume(&checkpoint, out.as_deref(), &stop),
            None => resume(&checkpoint, out, &stop),
        },
    };
    match result {
        Ok(Ended::Finished) => ExitCode::SUCCESS,
        Ok(Ended::Interrupted { checkpoint, signal }) => {
            tell!(
                "granmpm: stopped; resume with `granmpm resume {}`",
                checkpoint.display()
            );
            ExitCode::from((128 + signal) as u8)
        }
        Err(Failure::Input(e)) => {
            tell!("granmpm: error: {}", error_text(&e));
            ExitCode::from(2)
        }
        Err(Failure::Run(e)) => {
            tell!("granmpm: run failed: {}", error_text(&e));
            ExitCode::from(1)
        }
        Err(Failure::Quiet(code)) => ExitCode::from(code),
    }
}

/// An error and its causes as one line, `context: error: cause`, leaving
/// out a cause whose text the line already holds: the library's errors
/// write what the system said into their own message and also give it as
/// their source, which `{:#}` would print twice.
fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let cause = cause.to_string();
        if text.is_empty() {
            text = cause;
        } else if !text.contains(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}

/// SIGINT, SIGTERM and SIGHUP: the first sets `stop` to the signal, so that
/// the run writes a checkpoint after its step and stops; a second stops at
/// once, exit 1 (no checkpoint was waited for).
fn watch_signals(stop: Arc<AtomicI32>) {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        tracing::warn!(
            "signals cannot be watched: a stop signal ends the run without a checkpoint"
        );
        return;
    };
    std::thread::spawn(move || {
        for signal in signals.forever() {
            let name = match signal {
                SIGINT => "SIGINT",
                SIGTERM => "SIGTERM",
                _ => "SIGHUP",
            };
            if stop.swap(signal, Ordering::SeqCst) != 0 {
                tell!(
                    "granmpm: {name} again, stopping now without the checkpoint \
                     (the outputs end at a whole output step; resume from the last checkpoint written)"
                );
                std::process::exit(1);
            }
            tell!("granmpm: {name}; writing a checkpoint and stopping after this step (again to stop at once)");
        }
    });
}

/// The options of `granmpm run`.
struct RunOptions {
    out: Option<PathBuf>,
    variant: Option<Variant>,
    velocity_fields: Option<OnOff>,
    overwrite: bool,
    max_memory: Option<u64>,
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
    options: RunOptions,
    stop: &AtomicI32,
    over: Option<&ranks::Ranks>,
) -> Result<Ended, Failure> {
    let mut scenario = load(path)?;
    if let Some(v) = options.variant {
        scenario.variant = match v {
            Variant::Mpm => ShapeFunction::Mpm,
            Variant::Ugimp => ShapeFunction::Ugimp,
            Variant::Cpgimp => ShapeFunction::Cpgimp,
            Variant::Cpdi => ShapeFunction::Cpdi,
        };
    }
    if let Some(f) = options.velocity_fields {
        scenario.velocity_fields = matches!(f, OnOff::On);
    }
    let out = options.out.unwrap_or_else(|| {
        let stem = path
            .file_stem()
            .map_or("granmpm".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("{stem}.out"))
    });
    let d = scenario
        .check_dimension(path)
        .map_err(|e| Failure::Input(e.into()))?;
    if let Some(ranks) = over {
        return ranks.run(d, scenario, (path, &out, options.overwrite), stop);
    }
    // The folder first: an unusable one is an error before any set-up; but
    // nothing in it is removed or written until the set-up has passed.
    let inputs = scenario.input_files(path);
    let folder = RunFolder::for_new_run(&out, &inputs, options.overwrite)
        .map_err(|e| Failure::Input(e.into()))?;
    let max_memory = options
        .max_memory
        .or_else(granmpm_io::memory::available_bytes);
    by_dimension!(d, start(scenario, path, folder, max_memory, stop))
}

fn start<const D: usize>(
    scenario: Scenario,
    path: &Path,
    mut folder: RunFolder,
    max_memory: Option<u64>,
    stop: &AtomicI32,
) -> Result<Ended, Failure> {
    // The points' origins only serve set-up errors: drop them before the run.
    let granmpm_io::Setup {
        simulation, steps, ..
    } = set_up::<D>(&scenario, path, max_memory)?;
    // Everything that can refuse the run has been checked: only now does
    // --overwrite remove the previous run's files.
    folder
        .begin(path, &scenario.output.files)
        .map_err(|e| Failure::Input(e.into()))?;
    let job = Job {
        total_steps: steps,
        scenario,
        scenario_path: path.to_path_buf(),
        folder,
        resume: None,
    };
    execute(simulation, &job, stop)
}

/// Set-ups of at least this many material points say what they are doing.
const LARGE_SET_UP: u128 = 100_000;

/// Build the scenario, saying how long that took when it was long.
fn set_up<const D: usize>(
    scenario: &Scenario,
    path: &Path,
    max_memory: Option<u64>,
) -> Result<granmpm_io::Setup<D>, Failure> {
    let start = std::time::Instant::now();
    let mut progress = |stage: granmpm_io::SetupStage| match stage {
        granmpm_io::SetupStage::Planned { points, bytes, .. } if points >= LARGE_SET_UP => {
            tell!(
                "granmpm: setting up {points} material points (about {:.1} MB)...",
                bytes as f64 / 1e6
            )
        }
        granmpm_io::SetupStage::PointsMade if start.elapsed().as_secs_f64() > 1.0 => tell!(
            "granmpm: points made and checked for overlaps in {:.1} s; computing their supports...",
            start.elapsed().as_secs_f64()
        ),
        _ => {}
    };
    let setup = scenario
        .build_reporting::<D>(path, max_memory, &mut progress)
        .map_err(|e| Failure::Input(e.into()))?;
    let seconds = start.elapsed().as_secs_f64();
    if seconds > 1.0 {
        tell!(
            "granmpm: set up {} material points and {} grid nodes in {seconds:.1} s",
            setup.simulation.points().len(),
            setup.simulation.grid().node_count()
        );
    }
    Ok(setup)
}

fn resume(path: &Path, out: Option<PathBuf>, stop: &AtomicI32) -> Result<Ended, Failure> {
    let (d, bytes) = checkpoint::open(path).map_err(|e| Failure::Input(e.into()))?;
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
    by_dimension!(d, continue_from(path, &bytes, out, stop))
}

/// Resume the run of the checkpoint `bytes` read from `path`.
fn continue_from<const D: usize>(
    path: &Path,
    bytes: &[u8],
    out: PathBuf,
    stop: &AtomicI32,
) -> Result<Ended, Failure> {
    let mut cp = checkpoint::decode::<D>(path, bytes).map_err(|e| Failure::Input(e.into()))?;
    // A run over ranks wrote its points in pieces beside the checkpoint.
    checkpoint::assemble(path, &mut cp).map_err(|e| Failure::Input(e.into()))?;
    let folder = RunFolder::for_resume(
        &out,
        &cp.scenario_path,
        &cp.scenario.output.files,
        cp.outputs.run_id,
        &cp.outputs,
    )
    .map_err(|e| Failure::Input(e.into()))?;
    let simulation = granmpm_solver::Simulation::from_state(cp.state)
        .with_context(|| format!("{}: the saved state is not valid", path.display()))
        .map_err(Failure::Input)?;
    tell!(
        "granmpm: resuming at step {} of {}",
        simulation.step_count(),
        cp.total_steps
    );
    let job = Job {
        total_steps: cp.total_steps,
        scenario: cp.scenario,
        scenario_path: cp.scenario_path,
        folder,
        resume: Some(cp.outputs),
    };
    execute(simulation, &job, stop)
}

fn check(path: &Path) -> Result<(), Failure> {
    let scenario = load(path)?;
    let d = scenario
        .check_dimension(path)
        .map_err(|e| Failure::Input(e.into()))?;
    by_dimension!(d, summarise(&scenario, path))
}

fn summarise<const D: usize>(scenario: &Scenario, path: &Path) -> Result<(), Failure> {
    let setup = set_up::<D>(scenario, path, granmpm_io::memory::available_bytes())?;
    let sim = &setup.simulation;
    let grid = sim.grid();
    let n = sim.points().len();
    say!("{}: valid {D}D scenario", path.display());
    say!(
        "  variant {}, velocity fields {}, {}",
        scenario.variant.name(),
        if scenario.velocity_fields {
            "on"
        } else {
            "off"
        },
        match scenario.integrator {
            // The scheme orders the explicit step; the implicit ones have none.
            granmpm_solver::Integrator::Explicit =>
                format!("scheme {}", scenario.scheme.unwrap_or_default().name()),
            implicit => format!("integrator {}", implicit.name()),
        }
    );
    say!(
        "  {}, {}: {}",
        run::count(n, "material point"),
        run::count(scenario.materials.len(), "material"),
        scenario
            .materials
            .iter()
            .map(|m| format!("{} ({})", m.name, m.model.name()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    say!(
        "  grid: {:?} cells of {} m from {:?}, {} nodes",
        grid.cells(),
        grid.spacing(),
        grid.origin().0,
        grid.node_count()
    );
    say!(
        "  {} steps of {} s (to t = {} s)",
        setup.steps,
        sim.config().dt,
        setup.steps as f64 * sim.config().dt
    );
    say!(
        "  memory: about {:.1} MB at the most (estimated before the set-up; {:.1} MB as built, before the first step)",
        setup.memory as f64 / 1e6,
        sim.allocated_bytes() as f64 / 1e6
    );
    Ok(())
}
