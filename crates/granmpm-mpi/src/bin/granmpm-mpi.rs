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

use anyhow::{bail, Context, Result};
use clap::Parser;
use granmpm_io::Scenario;
use granmpm_mpi::{dense_labels, RankSimulation, Traffic};
use granmpm_solver::{MaterialPoints, Simulation};
use mpi::collective::SystemOperation;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use std::path::PathBuf;
use std::process::ExitCode;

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
}

#[derive(clap::Args)]
struct CheckArgs {
    /// The scenario (TOML).
    scenario: PathBuf,
    /// Steps to take (default: the scenario's).
    #[arg(long)]
    steps: Option<u64>,
    /// Compare every this many steps (and at the end).
    #[arg(long, default_value_t = 50)]
    every: u64,
    /// Cut the blocks again above this imbalance (largest rank's points
    /// over the mean).
    #[arg(long, default_value_t = granmpm_mpi::REBALANCE_ABOVE)]
    rebalance_above: f64,
    /// Take ghosts within this share of the halo that gives one rank's bits
    /// (below 1 the ranks must drift from one process: a check of the check).
    #[arg(long, default_value_t = 1.0)]
    halo_scale: f64,
}

#[derive(clap::Args)]
struct TimeArgs {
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

/// How a run over ranks came out against one process.
enum Outcome {
    Same {
        steps: u64,
        points: usize,
        /// The most ranks one velocity field's points were owned by, at a
        /// comparison.
        widest_span: usize,
        /// The fewest and most velocity fields at a comparison.
        fields: (usize, usize),
    },
    Differs(String),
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
        Command::Check(args) => check(args, world, size),
        Command::Time(args) => time(args, world),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            // A rank that stopped for another's failure says so once, on
            // rank 0; the failed rank gives its own message.
            let other = matches!(
                e.downcast_ref::<granmpm_mpi::MpiError>(),
                Some(granmpm_mpi::MpiError::OtherRank { .. })
            );
            if !other || rank == 0 {
                eprintln!("error: {e:#}");
            }
            ExitCode::from(2)
        }
    }
}

/// `granmpm-mpi check`: 0 when the bits agree, 1 when they do not.
fn check(args: &CheckArgs, world: SimpleCommunicator, size: i32) -> Result<ExitCode> {
    let rank = world.rank();
    let scenario = Scenario::load(&args.scenario)?;
    let (outcome, traffic) = match scenario.dimension {
        1 => check_in::<1>(args, &scenario, world)?,
        2 => check_in::<2>(args, &scenario, world)?,
        3 => check_in::<3>(args, &scenario, world)?,
        d => bail!("dimension {d}: 1, 2 or 3"),
    };
    match outcome {
        Outcome::Same {
            steps,
            points,
            widest_span,
            fields,
        } => {
            if rank == 0 {
                eprintln!(
                    "same bits: {points} material points, {steps} steps, {size} ranks; \
                     velocity fields: {} to {}, one spanning up to {widest_span} ranks; rank 0 sent {} bytes \
                     in {} messages, received {} ghosts, handed {} points on, made its store again {} times, \
                     the blocks were cut again {} times",
                    fields.0,
                    fields.1,
                    traffic.bytes_sent,
                    traffic.messages_sent,
                    traffic.ghosts_received,
                    traffic.migrated,
                    traffic.rebuilds,
                    traffic.rebalances
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Outcome::Differs(what) => {
            if rank == 0 {
                eprintln!("differs: {what}");
            }
            Ok(ExitCode::from(1))
        }
    }
}

fn check_in<const D: usize>(
    args: &CheckArgs,
    scenario: &Scenario,
    world: SimpleCommunicator,
) -> Result<(Outcome, Traffic)> {
    let setup = scenario
        .build::<D>(&args.scenario)
        .with_context(|| format!("setting up {}", args.scenario.display()))?;
    let steps = args.steps.unwrap_or(setup.steps);
    let is_root = world.rank() == 0;
    let mut one: Option<Simulation<D>> = is_root.then(|| setup.simulation.clone());
    let comm = world.duplicate();
    let mut ranks = RankSimulation::new(world, setup.simulation)?;
    ranks.set_rebalance_above(args.rebalance_above);
    ranks.set_halo_scale(args.halo_scale);
    let (mut points, mut widest_span, mut fields) = (0, 0, (usize::MAX, 0));
    for step in 1..=steps {
        ranks.step()?;
        if let Some(one) = one.as_mut() {
            one.step()?;
        }
        if step % args.every.max(1) == 0 || step == steps {
            widest_span = widest_span.max(ranks.widest_field_span());
            let gathered = ranks.gather()?;
            let mut verdict = String::new();
            if let (Some(one), Some(gathered)) = (one.as_ref(), gathered) {
                points = gathered.len();
                let count = gathered
                    .fields()
                    .iter()
                    .map(|&l| l as usize + 1)
                    .max()
                    .unwrap_or(0);
                fields = (fields.0.min(count), fields.1.max(count));
                if let Some(d) = difference(one.points(), &gathered) {
                    verdict = format!("after step {step}: {d}");
                }
            }
            let mut differs = u8::from(!verdict.is_empty());
            comm.process_at_rank(0).broadcast_into(&mut differs);
            if differs != 0 {
                return Ok((Outcome::Differs(verdict), ranks.traffic()));
            }
        }
    }
    let same = Outcome::Same {
        steps,
        points,
        widest_span,
        fields,
    };
    Ok((same, ranks.traffic()))
}

/// The first difference between one process's points and the gathered
/// ones (fields compared as partitions), or `None` when every bit agrees.
fn difference<const D: usize>(
    one: &MaterialPoints<D>,
    ranks: &MaterialPoints<D>,
) -> Option<String> {
    if one.len() != ranks.len() {
        return Some(format!(
            "{} material points on one process, {} over the ranks",
            one.len(),
            ranks.len()
        ));
    }
    let mut canonical = one.clone();
    let names: Vec<u64> = one.fields().iter().map(|&l| u64::from(l)).collect();
    canonical
        .set_field_labels(&dense_labels(&names))
        .expect("one label per point");
    if &canonical == ranks {
        return None;
    }
    for p in 0..one.len() {
        let checks: [(&str, bool); 8] = [
            ("position", one.position(p) == ranks.position(p)),
            ("velocity", one.velocity(p) == ranks.velocity(p)),
            (
                "volume",
                one.volume(p).to_bits() == ranks.volume(p).to_bits(),
            ),
            (
                "deformation gradient",
                one.deformation_gradient(p) == ranks.deformation_gradient(p),
            ),
            ("stress", one.stress(p) == ranks.stress(p)),
            ("domain", one.domain(p) == ranks.domain(p)),
            ("internal variables", one.internal(p) == ranks.internal(p)),
            ("velocity field", canonical.field(p) == ranks.field(p)),
        ];
        if let Some((what, _)) = checks.iter().find(|(_, same)| !same) {
            return Some(format!(
                "material point {p}: its {what} differs (one process: x = {:?}, v = {:?}; ranks: x = {:?}, v = {:?})",
                one.position(p).0,
                one.velocity(p).0,
                ranks.position(p).0,
                ranks.velocity(p).0
            ));
        }
    }
    Some(
        "a quantity not compared point by point differs (the affine velocities or the phase)"
            .into(),
    )
}

/// `granmpm-mpi time`: the steps over the ranks, timed.
fn time(args: &TimeArgs, world: SimpleCommunicator) -> Result<ExitCode> {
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
