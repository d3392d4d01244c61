//! A scenario over the ranks with the outputs and checkpoints of
//! `granmpm run` (the `mpi` feature): what `granmpm-mpi run` and, built
//! with its `mpi` feature, `granmpm run` under `mpirun` do. Every rank sets
//! the run up and steps its part; at an output step the points come to
//! rank 0 in global-id order, which makes the whole run's simulation from
//! them (a mirror) and writes it with granmpm-io's writers, so the files are
//! those of a one-process run. A checkpoint is the one-process format: it
//! resumes on any number of ranks, or on one process with `granmpm resume`.

use crate::error::MpiError;
use crate::rank::{Gathered, RankSimulation};
use granmpm_io::checkpoint::{self, Checkpoint};
use granmpm_io::{OutputLengths, Outputs, RunFolder, Scenario};
use granmpm_solver::{Simulation, SimulationState};
use mpi::collective::SystemOperation;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI32, Ordering};
use std::time::Instant;

/// How a run over ranks ended.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Steps taken by this run (not counting those before a resume).
    pub steps: u64,
    /// The ranks.
    pub ranks: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// The output folder.
    pub out: PathBuf,
    /// Stopped early by this signal (set in `stop` on any rank), after a
    /// checkpoint: its path on rank 0 (`None` on the others).
    pub interrupted: Option<(i32, Option<PathBuf>)>,
}

/// `result` where it is fine on every rank; this rank's error where it
/// failed here, else that rank 0 (the one that writes) or another failed.
/// Collective.
fn agreed<T>(comm: &SimpleCommunicator, result: Result<T, MpiError>) -> Result<T, MpiError> {
    let failed = if result.is_err() {
        comm.rank() as u32
    } else {
        u32::MAX
    };
    let input = result.as_ref().err().is_some_and(MpiError::is_input);
    let mut lowest = u32::MAX;
    comm.all_reduce_into(&failed, &mut lowest, SystemOperation::min());
    let mut any_input = 0u8;
    comm.all_reduce_into(&u8::from(input), &mut any_input, SystemOperation::max());
    match result {
        Ok(_) if lowest != u32::MAX => {
            let (rank, failed) = (comm.rank() as usize, lowest as usize);
            Err(if any_input == 1 {
                MpiError::OtherRankInput { rank, failed }
            } else {
                MpiError::OtherRank {
                    rank,
                    failed,
                    step: 0,
                }
            })
        }
        other => other,
    }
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
    ) -> Result<Self, MpiError> {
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
    fn mirror(&self, gathered: Gathered<D>, step: u64) -> Result<Simulation<D>, MpiError> {
        let labels = gathered.points.fields().to_vec();
        let mut state = self.frame.clone();
        state.points = gathered.points;
        state.step = step;
        let solver = |error| MpiError::Solver {
            rank: 0,
            error,
            point_id: None,
        };
        let mut sim = Simulation::from_state(state).map_err(solver)?;
        sim.set_next_field_labels(&labels).map_err(solver)?;
        sim.set_grid_velocities(&gathered.grid_velocity)
            .map_err(solver)?;
        Ok(sim)
    }

    fn write(&mut self, mirror: &mut Simulation<D>) -> Result<(), MpiError> {
        self.outputs.write(mirror)?;
        Ok(())
    }

    fn checkpoint(&mut self, mirror: &Simulation<D>) -> Result<PathBuf, MpiError> {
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
        checkpoint::write(&path, &cp).map_err(MpiError::CheckpointWrite)?;
        Ok(path)
    }
}

/// Run `scenario` (read from `path`) over the ranks of `world`, writing to
/// `out` (replacing an earlier run's outputs with `overwrite`), as
/// `granmpm run` does on one process. Collective: every rank calls it with
/// the same arguments; rank 0 writes. A signal number stored in `stop` on
/// any rank (a signal handler's) ends the run after the step under way,
/// with a checkpoint.
pub fn run_scenario<const D: usize>(
    world: SimpleCommunicator,
    scenario: Scenario,
    (path, out, overwrite): (&Path, &Path, bool),
    stop: &AtomicI32,
) -> Result<RunSummary, MpiError> {
    let comm = world.duplicate();
    let root = world.rank() == 0;
    // The folder first, on rank 0 (an unusable one stops every rank before
    // the set-up), then the set-up on every rank.
    let folder = root
        .then(|| RunFolder::for_new_run(out, &scenario.input_files(path), overwrite))
        .transpose()
        .map_err(MpiError::from);
    let folder = agreed(&comm, folder)?;
    let setup = agreed(&comm, scenario.build::<D>(path).map_err(MpiError::from))?;
    agreed(&comm, refuse_bodies(&setup.simulation))?;
    let writer = folder
        .map(|mut folder| {
            folder.begin(path, &scenario.output.files)?;
            let job = (scenario.clone(), path.to_path_buf(), setup.steps);
            Writer::new(folder, &setup.simulation, job, None)
        })
        .transpose();
    let writer = agreed(&comm, writer)?;
    let ranks = RankSimulation::new(world, setup.simulation)?;
    drive(
        &comm,
        ranks,
        writer,
        (&scenario, setup.steps, true),
        (out, stop),
    )
}

/// Resume the run of the checkpoint at `path` over the ranks of `world`,
/// writing to `out` (default: the checkpoint's folder); `stop` as for
/// [`run_scenario`]. Collective.
pub fn resume(
    world: SimpleCommunicator,
    path: &Path,
    out: Option<&Path>,
    stop: &AtomicI32,
) -> Result<RunSummary, MpiError> {
    let (d, bytes) = checkpoint::open(path)?;
    match d {
        1 => resume_in::<1>(world, (path, &bytes), out, stop),
        2 => resume_in::<2>(world, (path, &bytes), out, stop),
        3 => resume_in::<3>(world, (path, &bytes), out, stop),
        _ => Err(MpiError::Unsupported {
            what: "a checkpoint of a dimension other than 1, 2 or 3",
            instead: "resume it with the granmpm that wrote it",
        }),
    }
}

fn resume_in<const D: usize>(
    world: SimpleCommunicator,
    (path, bytes): (&Path, &[u8]),
    out: Option<&Path>,
    stop: &AtomicI32,
) -> Result<RunSummary, MpiError> {
    let comm = world.duplicate();
    let root = world.rank() == 0;
    let cp = checkpoint::decode::<D>(path, bytes)?;
    let out = out.map_or_else(
        || {
            path.parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
        },
        Path::to_path_buf,
    );
    let sim = Simulation::from_state(cp.state).map_err(|error| MpiError::Solver {
        rank: comm.rank() as usize,
        error,
        point_id: None,
    })?;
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
        tracing::info!(
            step = sim.step_count(),
            of = cp.total_steps,
            ranks = comm.size(),
            "resuming"
        );
    }
    let ranks = RankSimulation::new(world, sim)?;
    drive(
        &comm,
        ranks,
        writer,
        (&cp.scenario, cp.total_steps, false),
        (&out, stop),
    )
}

/// Rigid bodies are refused in a run over ranks: the loads they feel, which
/// their outputs carry, are sums over every rank's nodes.
fn refuse_bodies<const D: usize>(sim: &Simulation<D>) -> Result<(), MpiError> {
    if sim.rigid_bodies().is_empty() {
        Ok(())
    } else {
        Err(MpiError::Unsupported {
            what:
                "rigid bodies in a run (the loads they feel are sums over every rank's grid nodes)",
            instead: "run the scenario on one process with `granmpm run`",
        })
    }
}

/// Step to `total` steps, writing every output step and checkpoint on rank
/// 0 (and step 0 first, for a new run).
fn drive<const D: usize>(
    comm: &SimpleCommunicator,
    mut ranks: RankSimulation<D>,
    mut writer: Option<Writer<D>>,
    (scenario, total, new): (&Scenario, u64, bool),
    (out, stop): (&Path, &AtomicI32),
) -> Result<RunSummary, MpiError> {
    let (every, checkpoint_every) = (scenario.output.every, scenario.output.checkpoint_every);
    let start = Instant::now();
    let first = ranks.step_count();
    let mut report = Instant::now();
    // Gather the points and write what this step asks for (collective);
    // the checkpoint's path on rank 0.
    let mut output = |ranks: &RankSimulation<D>, write: bool, save: bool| {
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
                    return Ok(Some(path));
                }
                Ok(None)
            })(),
            _ => Ok(None),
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
        // A signal on any rank stops every rank after this step.
        let mut signal = 0;
        comm.all_reduce_into(
            &stop.load(Ordering::SeqCst),
            &mut signal,
            SystemOperation::max(),
        );
        let save = save || signal != 0;
        let checkpoint = if write || save {
            output(&ranks, write, save)?
        } else {
            None
        };
        if signal != 0 && !last {
            return Ok(RunSummary {
                steps: ranks.step_count() - first,
                ranks: comm.size() as usize,
                seconds: start.elapsed().as_secs_f64(),
                out: out.to_path_buf(),
                interrupted: Some((signal, checkpoint)),
            });
        }
        if comm.rank() == 0 && (report.elapsed().as_secs_f64() > 10.0 || last) {
            report = Instant::now();
            tracing::info!(step, of = total, "stepping");
        }
    }
    Ok(RunSummary {
        steps: ranks.step_count() - first,
        ranks: comm.size() as usize,
        seconds: start.elapsed().as_secs_f64(),
        out: out.to_path_buf(),
        interrupted: None,
    })
}
