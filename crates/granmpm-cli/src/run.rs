//! The run loop: steps, outputs, checkpoints, interruption.

use crate::progress::Progress;
use crate::Failure;
use granmpm_constitutive::Phase;
use granmpm_io::checkpoint::{self, Checkpoint};
use granmpm_io::{OutputLengths, Outputs, Scenario};
use granmpm_solver::Simulation;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// What a run writes and where, besides its simulation.
pub struct Job {
    pub total_steps: u64,
    pub scenario: Scenario,
    pub scenario_path: PathBuf,
    pub out: PathBuf,
    /// Set when resuming: how far the outputs had got.
    pub resume: Option<OutputLengths>,
}

/// How a run ended, when it did not fail.
pub enum Ended {
    Finished,
    Interrupted(PathBuf),
}

fn checkpoint_path(out: &Path, step: u64) -> PathBuf {
    out.join(format!("checkpoint_{step:08}.bin"))
}

fn save<const D: usize>(
    job: &Job,
    sim: &Simulation<D>,
    outputs: &mut Outputs<D>,
) -> Result<PathBuf, Failure> {
    let lengths = outputs.lengths().map_err(|e| Failure::Run(e.into()))?;
    let path = checkpoint_path(&job.out, sim.step_count());
    let cp = Checkpoint {
        scenario: job.scenario.clone(),
        scenario_path: job.scenario_path.clone(),
        total_steps: job.total_steps,
        state: sim.state(),
        outputs: lengths,
    };
    checkpoint::write(&path, &cp).map_err(|e| Failure::Run(e.into()))?;
    tracing::info!(path = %path.display(), "checkpoint written");
    Ok(path)
}

/// Take `sim` to the job's last step, writing outputs and checkpoints; stop
/// early (with a checkpoint) when `interrupted` is set.
pub fn execute<const D: usize>(
    mut sim: Simulation<D>,
    job: &Job,
    interrupted: &AtomicBool,
) -> Result<Ended, Failure> {
    let spec = &job.scenario.output;
    let mut outputs = Outputs::<D>::create(&job.out, &spec.files, job.resume.as_ref())
        .map_err(|e| Failure::Run(e.into()))?;
    let first = sim.step_count();
    let mut writing = Duration::ZERO;
    // The run's wall time includes every output it writes, the first too.
    let start = Instant::now();
    if job.resume.is_none() {
        let t = Instant::now();
        outputs.write(&sim).map_err(|e| Failure::Run(e.into()))?;
        writing += t.elapsed();
    }
    let momentum0 = sim.total_momentum();
    let scale: f64 = (0..sim.points().len())
        .map(|p| sim.points().mass(p) * sim.points().velocity(p).norm())
        .sum();
    let mut progress = Progress::new(first, job.total_steps);
    while sim.step_count() < job.total_steps {
        if let Err(e) = sim.step() {
            progress.finish();
            // Keep what was written up to the last good step.
            let _ = outputs.lengths();
            return Err(Failure::Run(anyhow::Error::new(e).context(format!(
                "the run stopped; outputs up to step {} are in {}",
                sim.step_count(),
                job.out.display()
            ))));
        }
        let step = sim.step_count();
        let last = step == job.total_steps;
        if step.is_multiple_of(spec.every) || last {
            let t = Instant::now();
            outputs.write(&sim).map_err(|e| Failure::Run(e.into()))?;
            writing += t.elapsed();
        }
        let stop = interrupted.load(Ordering::SeqCst);
        if (spec.checkpoint_every > 0 && step.is_multiple_of(spec.checkpoint_every)) || last || stop
        {
            let t = Instant::now();
            let path = save(job, &sim, &mut outputs)?;
            writing += t.elapsed();
            if stop && !last {
                progress.finish();
                return Ok(Ended::Interrupted(path));
            }
        }
        progress.update(step);
    }
    progress.finish();
    let wall = start.elapsed().as_secs_f64();
    let steps = sim.step_count() - first;
    let n = sim.points().len();
    let gas = (0..n)
        .filter(|&p| sim.points().phase(p) == Phase::Gas)
        .count();
    let drift = (sim.total_momentum() - momentum0).norm() / scale.max(f64::MIN_POSITIVE);
    println!(
        "granmpm: {steps} steps in {wall:.2} s ({:.3e} point-steps/s)",
        (steps as f64 * n as f64) / wall.max(1e-9)
    );
    println!(
        "         {} velocity fields and {gas} gas points of {n} at the end; momentum drift {drift:.2e} (relative to sum m|v|)",
        sim.field_count()
    );
    println!(
        "         writing output: {:.2} s ({:.1} % of the run); results in {}",
        writing.as_secs_f64(),
        100.0 * writing.as_secs_f64() / wall.max(1e-9),
        job.out.display()
    );
    Ok(Ended::Finished)
}
