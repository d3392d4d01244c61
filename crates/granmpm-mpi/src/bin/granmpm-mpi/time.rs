//! `granmpm-mpi time`: the steps over the ranks (or of the plain
//! simulation), timed, with what the ranks sent.

use anyhow::{bail, Context, Result};
use granmpm_io::Scenario;
use granmpm_mpi::RankSimulation;
use mpi::collective::SystemOperation;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct TimeArgs {
    /// The scenario (TOML).
    scenario: PathBuf,
    /// Steps to time (default: the scenario's).
    #[arg(long)]
    steps: Option<u64>,
    /// Time the plain simulation on this process instead (no ranks, no
    /// ghosts: what a run over ranks costs beside it).
    #[arg(long)]
    plain: bool,
}

/// `granmpm-mpi time`: the steps over the ranks, timed.
pub(crate) fn time(args: &TimeArgs, world: SimpleCommunicator) -> Result<ExitCode> {
    let scenario = Scenario::load(&args.scenario)?;
    match scenario.dimension {
        1 => time_in::<1>(args, &scenario, world),
        2 => time_in::<2>(args, &scenario, world),
        3 => time_in::<3>(args, &scenario, world),
        d => bail!("dimension {d}: 1, 2 or 3"),
    }
}

fn time_in<const D: usize>(
    args: &TimeArgs,
    scenario: &Scenario,
    world: SimpleCommunicator,
) -> Result<ExitCode> {
    let setup = scenario
        .build::<D>(&args.scenario)
        .with_context(|| format!("setting up {}", args.scenario.display()))?;
    let steps = args.steps.unwrap_or(setup.steps).max(1);
    let (rank, size) = (world.rank(), world.size() as usize);
    if args.plain {
        let mut sim = setup.simulation;
        sim.step()?;
        let start = std::time::Instant::now();
        for _ in 1..steps {
            sim.step()?;
        }
        let wall = start.elapsed().as_secs_f64();
        if rank == 0 {
            eprintln!(
                "plain, one process: {} material points: {:.4e} s per step over {} steps",
                sim.points().len(),
                wall / (steps - 1).max(1) as f64,
                steps - 1
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let comm = world.duplicate();
    let mut ranks = RankSimulation::new(world, setup.simulation)?;
    // The first step builds the scratch (pair search, slots): not timed.
    ranks.step()?;
    let before = ranks.traffic();
    comm.barrier();
    let start = std::time::Instant::now();
    for _ in 1..steps {
        ranks.step()?;
    }
    comm.barrier();
    let wall = start.elapsed().as_secs_f64();
    let timed = (steps - 1).max(1) as f64;
    let after = ranks.traffic();
    let mine = [
        (after.bytes_sent - before.bytes_sent) as f64 / timed,
        (after.messages_sent - before.messages_sent) as f64 / timed,
        (after.communication - before.communication).as_secs_f64() / timed,
        (after.rebuilds - before.rebuilds) as f64,
    ];
    let mut largest = [0.0f64; 4];
    comm.all_reduce_into(&mine[..], &mut largest[..], SystemOperation::max());
    let counts = ranks.counts();
    if rank == 0 {
        eprintln!(
            "{size} ranks, {} material points ({:?} per rank at the end): {:.4e} s per step over {} steps; \
             per step and rank at most {:.0} bytes in {:.1} messages sent and {:.4e} s in MPI calls; \
             a rank made its store again at most {} times",
            counts.iter().sum::<usize>(),
            counts,
            wall / timed,
            steps - 1,
            largest[0],
            largest[1],
            largest[2],
            largest[3]
        );
    }
    Ok(ExitCode::SUCCESS)
}
