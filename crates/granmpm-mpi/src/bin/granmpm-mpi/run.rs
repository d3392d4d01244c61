//! `granmpm-mpi run` and `granmpm-mpi resume`: [`granmpm_mpi::run`] from
//! the command line.

use anyhow::{bail, Result};
use granmpm_io::Scenario;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicI32;

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// The scenario (TOML).
    scenario: PathBuf,
    /// The output folder (default: the scenario's name with `.out`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the outputs of an earlier run in the folder.
    #[arg(long)]
    overwrite: bool,
}

#[derive(clap::Args)]
pub(crate) struct ResumeArgs {
    /// A checkpoint of `granmpm run`, `granmpm resume` or of this command.
    checkpoint: PathBuf,
    /// The output folder (default: the checkpoint's).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub(crate) fn run(args: &RunArgs, world: SimpleCommunicator) -> Result<ExitCode> {
    let scenario = Scenario::load(&args.scenario)?;
    let path = &args.scenario;
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = path
            .file_stem()
            .map_or("granmpm".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("{stem}.out"))
    });
    let rank = world.rank();
    // No signal handler here: a signal ends the ranks (`granmpm run` under
    // mpirun checkpoints first).
    let never = AtomicI32::new(0);
    let how = (path.as_path(), out.as_path(), args.overwrite);
    let summary = match scenario.check_dimension(path)? {
        1 => granmpm_mpi::run::run_scenario::<1>(world, scenario, how, &never)?,
        2 => granmpm_mpi::run::run_scenario::<2>(world, scenario, how, &never)?,
        3 => granmpm_mpi::run::run_scenario::<3>(world, scenario, how, &never)?,
        d => bail!("dimension {d}: 1, 2 or 3"),
    };
    report(rank, &summary);
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn resume(args: &ResumeArgs, world: SimpleCommunicator) -> Result<ExitCode> {
    let rank = world.rank();
    let never = AtomicI32::new(0);
    let summary = granmpm_mpi::run::resume(world, &args.checkpoint, args.out.as_deref(), &never)?;
    report(rank, &summary);
    Ok(ExitCode::SUCCESS)
}

fn report(rank: i32, s: &granmpm_mpi::run::RunSummary) {
    if rank == 0 {
        eprintln!(
            "granmpm-mpi: {} steps on {} ranks in {:.2} s; results in {}",
            s.steps,
            s.ranks,
            s.seconds,
            s.out.display()
        );
    }
}
