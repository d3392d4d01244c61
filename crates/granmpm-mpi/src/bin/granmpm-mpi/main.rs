//! `granmpm-mpi`: granmpm over the ranks of `mpirun`.
//!
//! `granmpm-mpi check SCENARIO` runs the scenario over the ranks and, on
//! rank 0 beside them, on one process, and compares every material point's
//! state bit for bit every `--every` steps and at the end: exit status 0
//! when every comparison holds, 1 at the first that does not (naming the
//! point, the quantity and the step), 2 on any other error.
//! `granmpm-mpi time SCENARIO` times the steps over the ranks alone.
//!
//! ```sh
//! cargo build --release -p granmpm-mpi --features mpi
//! mpirun -np 3 target/release/granmpm-mpi check tests/scenarios/validation/two-disks.toml --steps 200
//! ```

mod check;
mod run;
mod time;

use check::CheckArgs;
use clap::Parser;
use mpi::traits::*;
use run::{ResumeArgs, RunArgs};
use std::process::ExitCode;
use time::TimeArgs;

#[derive(Parser)]
#[command(about = "granmpm over MPI ranks (run under mpirun)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Run a scenario over the ranks and on one process beside them (on
    /// rank 0), and compare every material point bit for bit.
    Check(CheckArgs),
    /// Run a scenario over the ranks and report the time per step, the
    /// bytes and messages each rank sent and its time in MPI calls.
    Time(TimeArgs),
    /// Run a scenario over the ranks, writing its outputs and checkpoints
    /// as `granmpm run` does (rank 0 writes them; the checkpoints resume on
    /// any number of ranks, or with `granmpm resume` on one process).
    Run(RunArgs),
    /// Resume a run from a checkpoint, on any number of ranks.
    Resume(ResumeArgs),
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let Some(universe) = mpi::initialize() else {
        eprintln!("error: MPI could not be initialised (is this run under mpirun?)");
        return ExitCode::from(2);
    };
    let world = universe.world();
    let (rank, size) = (world.rank(), world.size());
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check(args) => check::check(args, world, size),
        Command::Time(args) => time::time(args, world),
        Command::Run(args) => run::run(args, world),
        Command::Resume(args) => run::resume(args, world),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            // The lowest rank that found the input at fault says why (rank
            // 0 where every rank read the same input); a rank stopped by
            // another's failure says nothing, rank 0 which one failed.
            let quiet = e.downcast_ref::<granmpm_mpi::MpiError>().is_some_and(|e| {
                matches!(
                    e,
                    granmpm_mpi::MpiError::OtherRank { .. }
                        | granmpm_mpi::MpiError::OtherRankInput { .. }
                )
            });
            if !quiet || rank == 0 {
                eprintln!("error: {e:#}");
            }
            ExitCode::from(2)
        }
    }
}
