//! `granmpm run` and `granmpm resume` over MPI ranks: under `mpirun` with
//! more than one rank, in a build with the `mpi` feature, the run goes to
//! granmpm-mpi ([`granmpm_mpi::run`]): the same outputs and checkpoints,
//! the same bits as one process. Without the feature there are never
//! several ranks.

use crate::run::Ended;
use crate::Failure;
use granmpm_io::Scenario;
use std::path::Path;
use std::sync::atomic::AtomicI32;

/// The ranks of an MPI job of more than one process.
#[cfg(feature = "mpi")]
pub(crate) struct Ranks {
    /// MPI is finalised when the universe is dropped, after the run.
    _universe: granmpm_mpi::mpi::environment::Universe,
    world: granmpm_mpi::mpi::topology::SimpleCommunicator,
}

/// Without the `mpi` feature: no ranks, ever.
#[cfg(not(feature = "mpi"))]
pub(crate) enum Ranks {}

#[cfg(not(feature = "mpi"))]
impl Ranks {
    pub(crate) fn several() -> Option<Self> {
        None
    }

    pub(crate) fn run(
        &self,
        _: usize,
        _: Scenario,
        _: (&Path, &Path, bool),
        _: &AtomicI32,
    ) -> Result<Ended, Failure> {
        match *self {}
    }

    pub(crate) fn resume(
        &self,
        _: &Path,
        _: Option<&Path>,
        _: &AtomicI32,
    ) -> Result<Ended, Failure> {
        match *self {}
    }
}

#[cfg(feature = "mpi")]
impl Ranks {
    /// The job's ranks, if MPI starts and there are more than one (a
    /// `granmpm` started without `mpirun` is one rank: the usual run).
    pub(crate) fn several() -> Option<Self> {
        use granmpm_mpi::mpi::traits::*;
        let universe = granmpm_mpi::mpi::initialize()?;
        let world = universe.world();
        (world.size() > 1).then_some(Self {
            _universe: universe,
            world,
        })
    }

    /// `granmpm run` over the ranks (`how`: the scenario's path, the
    /// output folder, `--overwrite`); a signal in `stop` ends it with a
    /// checkpoint.
    pub(crate) fn run(
        &self,
        d: usize,
        scenario: Scenario,
        how: (&Path, &Path, bool),
        stop: &AtomicI32,
    ) -> Result<Ended, Failure> {
        use granmpm_mpi::mpi::traits::*;
        use granmpm_mpi::run::run_scenario;
        let world = self.world.duplicate();
        let result = match d {
            1 => run_scenario::<1>(world, scenario, how, stop),
            2 => run_scenario::<2>(world, scenario, how, stop),
            _ => run_scenario::<3>(world, scenario, how, stop),
        };
        self.finish(result)
    }

    /// `granmpm resume` over the ranks.
    pub(crate) fn resume(
        &self,
        path: &Path,
        out: Option<&Path>,
        stop: &AtomicI32,
    ) -> Result<Ended, Failure> {
        use granmpm_mpi::mpi::traits::*;
        let result = granmpm_mpi::run::resume(self.world.duplicate(), path, out, stop);
        self.finish(result)
    }

    fn finish(
        &self,
        result: Result<granmpm_mpi::run::RunSummary, granmpm_mpi::MpiError>,
    ) -> Result<Ended, Failure> {
        use granmpm_mpi::mpi::traits::*;
        use granmpm_mpi::MpiError;
        let root = self.world.rank() == 0;
        match result {
            Ok(granmpm_mpi::run::RunSummary {
                interrupted: Some((signal, checkpoint)),
                ..
            }) => match checkpoint {
                Some(checkpoint) => Ok(Ended::Interrupted { checkpoint, signal }),
                // Rank 0 says where the checkpoint is.
                None => Err(Failure::Quiet((128 + signal) as u8)),
            },
            Ok(s) => {
                if root {
                    say!(
                        "granmpm: {} steps on {} MPI ranks in {:.2} s; results in {}",
                        s.steps,
                        s.ranks,
                        s.seconds,
                        s.out.display()
                    );
                }
                Ok(Ended::Finished)
            }
            // The lowest rank that found the input at fault says why (rank
            // 0 where every rank read the same input); a rank stopped by
            // another's failure says nothing, rank 0 which one failed.
            Err(e)
                if !root
                    && matches!(
                        e,
                        MpiError::OtherRank { .. } | MpiError::OtherRankInput { .. }
                    ) =>
            {
                Err(Failure::Quiet(if e.is_input() { 2 } else { 1 }))
            }
            Err(e) if e.is_input() => Err(Failure::Input(e.into())),
            Err(e) => Err(Failure::Run(e.into())),
        }
    }
}
