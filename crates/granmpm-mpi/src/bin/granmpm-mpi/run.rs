//! `granmpm-mpi run` and `granmpm-mpi resume`: a scenario over the ranks
//! with the outputs and checkpoints of `granmpm run`. Every rank sets the
//! run up and steps its part; at an output step the points come to rank 0
//! in global-id order, which rebuilds the whole run's simulation from them
//! (a mirror) and writes it with granmpm-io's writers, so the files are
//! those of a one-process run. A checkpoint is one-process's format: it
//! resumes on any number of ranks, or on one process with `granmpm resume`.

use anyhow::{anyhow, bail, Context, Result};
use granmpm_io::checkpoint::{self, Checkpoint};
use granmpm_io::{OutputLengths, Outputs, RunFolder, Scenario};
use granmpm_mpi::{Gathered, RankSimulation};
use granmpm_solver::{Simulation, SimulationState};
use mpi::collective::SystemOperation;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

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

/// Whether `ok` holds on every rank. Collective.
fn everywhere(comm: &SimpleCommunicator, ok: bool) -> bool {
    let mut all = 0u8;
    comm.all_reduce_into(&u8::from(ok), &mut all, SystemOperation::min());
    all == 1
}

/// `result` where it is fine on every rank; this rank's error where it
/// failed here, else a note that rank 0 failed (rank 0 writes). Collective.
fn agreed<T>(comm: &SimpleCommunicator, result: Result<T>) -> Result<T> {
    if everywhere(comm, result.is_ok()) {
        return result;
    }
    result.and_then(|_| {
        Err(anyhow!(granmpm_mpi::MpiError::OtherRank {
            rank: comm.rank() as usize,
            failed: 0,
            step: 0,
        }))
    })
}

/// Rank 0's part: the folder, the writers, and what the mirror is made of.
struct Writer<const D: usize> {
    folder: RunFolder,
    outputs: Outputs<D>,
    /// The run's state without its points: the mirror's frame.
    frame: SimulationState<D>,
    scenario: Scenario,
    scenario_path: PathBuf,
    total_steps: u64,
}

impl<const D: usize> Writer<D> {
    fn new(
        folder: RunFolder,
        sim: &Simulation<D>,
        (scenario, scenario_path, total_steps): (Scenario, PathBuf, u64),
        resume: Option<&OutputLengths>,
    ) -> Result<Self> {
        let outputs = Outputs::<D>::create(
            folder.dir(),
            folder.run_id(),
            &scenario.output.files,
            (sim.materials(), sim.rigid_bodies()),
            resume,
        )?;
        let mut frame = sim.state();
        frame.points = granmpm_solver::MaterialPoints::new();
        Ok(Self {
            folder,
            outputs,
            frame,
            scenario,
            scenario_path,
            total_steps,
        })
    }

    /// The whole run at `step`, from the points gathered.
    fn mirror(&self, gathered: Gathered<D>, step: u64) -> Result<Simulation<D>> {
        let labels = gathered.points.fields().to_vec();
        let mut state = self.frame.clone();
        state.points = gathered.points;
        state.step = step;
        let mut sim = Simulation::from_state(state)?;
        sim.set_next_field_labels(&labels)?;
        sim.set_grid_velocities(&gathered.grid_velocity)?;
        Ok(sim)
    }

    fn write(&mut self, mirror: &mut Simulation<D>) -> Result<()> {
        self.outputs.write(mirror)?;
        Ok(())
    }

    fn checkpoint(&mut self, mirror: &Simulation<D>) -> Result<PathBuf> {
        let lengths = self.outputs.lengths()?;
        let path = self
            .folder
            .dir()
            .join(format!("checkpoint_{:08}.bin", mirror.step_count()));
        let cp = Checkpoint {
            scenario: self.scenario.clone(),
            scenario_path: self.scenario_path.clone(),
            total_steps: self.total_steps,
            state: mirror.state(),
            outputs: lengths,
        };
        checkpoint::write(&path, &cp)?;
        Ok(path)
    }
}

pub(crate) fn run(args: &RunArgs, world: SimpleCommunicator) -> Result<ExitCode> {
    let scenario = Scenario::load(&args.scenario)?;
    match scenario.check_dimension(&args.scenario)? {
        1 => start::<1>(args, scenario, world),
        2 => start::<2>(args, scenario, world),
        3 => start::<3>(args, scenario, world),
        d => bail!("dimension {d}: 1, 2 or 3"),
    }
}

fn start<const D: usize>(
    args: &RunArgs,
    scenario: Scenario,
    world: SimpleCommunicator,
) -> Result<ExitCode> {
    let comm = world.duplicate();
    let root = world.rank() == 0;
    let path = &args.scenario;
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = path
            .file_stem()
            .map_or("granmpm".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("{stem}.out"))
    });
    // The folder first, on rank 0 (an unusable one stops every rank before
    // the set-up), then the set-up on every rank.
    let folder = root
        .then(|| RunFolder::for_new_run(&out, &scenario.input_files(path), args.overwrite))
        .transpose()
        .map_err(anyhow::Error::from);
    let folder = agreed(&comm, folder)?;
    let setup = agreed(
        &comm,
        scenario
            .build::<D>(path)
            .with_context(|| format!("setting up {}", path.display())),
    )?;
    let refused = refuse_bodies(&setup.simulation);
    agreed(&comm, refused)?;
    let writer = match folder {
        Some(mut folder) => {
            let begun = folder.begin(path, &scenario.output.files);
            let made = begun.map_err(anyhow::Error::from).and_then(|()| {
                Writer::new(
                    folder,
                    &setup.simulation,
                    (scenario.clone(), path.clone(), setup.steps),
                    None,
                )
            });
            Some(agreed(&comm, made)?)
        }
        None => {
            agreed(&comm, Ok(()))?;
            None
        }
    };
    let ranks = RankSimulation::new(world, setup.simulation)?;
    drive(&comm, ranks, writer, (&scenario, setup.steps, true))
}

pub(crate) fn resume(args: &ResumeArgs, world: SimpleCommunicator) -> Result<ExitCode> {
    let (d, bytes) = checkpoint::open(&args.checkpoint)?;
    match d {
        1 => continue_from::<1>(args, &bytes, world),
        2 => continue_from::<2>(args, &bytes, world),
        3 => continue_from::<3>(args, &bytes, world),
        d => bail!(
            "{}: a checkpoint of dimension {d}",
            args.checkpoint.display()
        ),
    }
}

fn continue_from<const D: usize>(
    args: &ResumeArgs,
    bytes: &[u8],
    world: SimpleCommunicator,
) -> Result<ExitCode> {
    let comm = world.duplicate();
    let root = world.rank() == 0;
    let path = &args.checkpoint;
    let cp = checkpoint::decode::<D>(path, bytes)?;
    let out = args.out.clone().unwrap_or_else(|| {
        path.parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
    });
    let sim = Simulation::from_state(cp.state)
        .with_context(|| format!("{}: the saved state is not valid", path.display()))?;
    agreed(&comm, refuse_bodies(&sim))?;
    let writer = root
        .then(|| {
            let folder = RunFolder::for_resume(
                &out,
                &cp.scenario_path,
                &cp.scenario.output.files,
                cp.outputs.run_id,
                &cp.outputs,
            )?;
            let job = (
                cp.scenario.clone(),
                cp.scenario_path.clone(),
                cp.total_steps,
            );
            Writer::new(folder, &sim, job, Some(&cp.outputs))
        })
        .transpose();
    let writer = agreed(&comm, writer)?;
    if root {
        eprintln!(
            "granmpm-mpi: resuming at step {} of {} on {} ranks",
            sim.step_count(),
            cp.total_steps,
            comm.size()
        );
    }
    let ranks = RankSimulation::new(world, sim)?;
    drive(&comm, ranks, writer, (&cp.scenario, cp.total_steps, false))
}

/// Rigid bodies are refused over ranks: the loads they feel, which their
/// outputs carry, are sums over every rank's nodes.
fn refuse_bodies<const D: usize>(sim: &Simulation<D>) -> Result<()> {
    if sim.rigid_bodies().is_empty() {
        Ok(())
    } else {
        bail!(
            "not implemented over MPI ranks: rigid bodies (the loads they feel are sums over every \
             rank's grid nodes); run the scenario on one process with `granmpm run`"
        )
    }
}

/// Step to `total` steps, writing every output step and checkpoint on rank
/// 0 (and step 0 first, for a new run).
fn drive<const D: usize>(
    comm: &SimpleCommunicator,
    mut ranks: RankSimulation<D>,
    mut writer: Option<Writer<D>>,
    (scenario, total, new): (&Scenario, u64, bool),
) -> Result<ExitCode> {
    let (every, checkpoint_every) = (scenario.output.every, scenario.output.checkpoint_every);
    let start = Instant::now();
    let first = ranks.step_count();
    let mut report = Instant::now();
    // Gather the points and write what this step asks for (collective).
    let mut output = |ranks: &RankSimulation<D>, write: bool, save: bool| -> Result<()> {
        let gathered = ranks.gather()?;
        let written = match (writer.as_mut(), gathered) {
            (Some(w), Some(g)) => (|| {
                let mut mirror = w.mirror(g, ranks.step_count())?;
                if write {
                    w.write(&mut mirror)?;
                }
                if save {
                    let path = w.checkpoint(&mirror)?;
                    tracing::info!(path = %path.display(), "checkpoint written");
                }
                Ok(())
            })(),
            _ => Ok(()),
        };
        agreed(comm, written)
    };
    if new {
        output(&ranks, true, false)?;
    }
    while ranks.step_count() < total {
        ranks.step()?;
        let step = ranks.step_count();
        let last = step == total;
        let write = step.is_multiple_of(every) || last;
        let save = (checkpoint_every > 0 && step.is_multiple_of(checkpoint_every)) || last;
        if write || save {
            output(&ranks, write, save)?;
        }
        if comm.rank() == 0 && (report.elapsed().as_secs_f64() > 10.0 || last) {
            report = Instant::now();
            eprintln!("granmpm-mpi: step {step} of {total}");
        }
    }
    if comm.rank() == 0 {
        let steps = ranks.step_count() - first;
        let wall = start.elapsed().as_secs_f64();
        let dir = writer
            .as_ref()
            .map(|w| w.folder.dir().display().to_string());
        eprintln!(
            "granmpm-mpi: {steps} steps on {} ranks in {wall:.2} s; results in {}",
            comm.size(),
            dir.unwrap_or_default()
        );
    }
    Ok(ExitCode::SUCCESS)
}
