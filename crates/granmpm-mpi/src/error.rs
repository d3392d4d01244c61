//! The crate's error type.

use granmpm_io::{CheckpointError, FolderError, OutputError, ScenarioError};
use granmpm_solver::SolverError;

/// What can go wrong in a run over ranks.
#[derive(Debug, thiserror::Error)]
pub enum MpiError {
    /// The ranks cannot share the grid out.
    #[error("{ranks} ranks: {reason}")]
    TooManyRanks {
        /// The rank count asked for.
        ranks: usize,
        /// Why not.
        reason: String,
    },
    /// Something a run over ranks does not implement yet.
    #[error("not implemented over MPI ranks: {what} ({instead})")]
    Unsupported {
        /// What was asked for.
        what: &'static str,
        /// What to do instead.
        instead: &'static str,
    },
    /// The step failed on this rank.
    #[error("rank {rank}: {error}{}", point_id.map(|id| format!(" (point {id} of the run)")).unwrap_or_default())]
    Solver {
        /// The rank it failed on.
        rank: usize,
        /// The solver's error (a point index in it is this rank's).
        error: SolverError,
        /// The point it names as the one-rank run numbers it, where known.
        point_id: Option<u64>,
    },
    /// Another rank failed; this one stopped with it.
    #[error(
        "rank {rank} stopped: rank {failed} failed at step {step} (its message is in its log)"
    )]
    OtherRank {
        /// This rank.
        rank: usize,
        /// The lowest rank that failed.
        failed: usize,
        /// The step.
        step: u64,
    },
    /// The points a rank was given are not a share of a run
    /// ([`crate::RankSimulation::from_parts`]).
    #[error("rank {rank}: the points given are not a share of the run: {reason}")]
    Share {
        /// This rank.
        rank: usize,
        /// What is wrong with them.
        reason: String,
    },
    /// Material points sent between ranks could not be encoded or decoded.
    #[error("rank {rank}: material points from rank {from} could not be decoded: {message}")]
    Exchange {
        /// This rank.
        rank: usize,
        /// The sender.
        from: usize,
        /// What bincode reported.
        message: String,
    },
    /// A message larger than MPI's counts hold.
    #[error("rank {rank}: {bytes} bytes for one message: over MPI's 2^31 - 1")]
    MessageTooLarge {
        /// This rank.
        rank: usize,
        /// The bytes it needed.
        bytes: usize,
    },
    /// The scenario could not be read or set up.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The output folder cannot take the run.
    #[error(transparent)]
    Folder(#[from] FolderError),
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A checkpoint could not be read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// A checkpoint could not be written.
    #[error("writing a checkpoint: {0}")]
    CheckpointWrite(CheckpointError),
    /// Another rank failed on input; this one stopped with it.
    #[error(
        "rank {rank} stopped: rank {failed} found the input at fault (its message is in its log)"
    )]
    OtherRankInput {
        /// This rank.
        rank: usize,
        /// The lowest rank that failed.
        failed: usize,
    },
}

impl MpiError {
    /// Whether the input is at fault (a scenario, checkpoint, folder or
    /// set-up the ranks refuse), as opposed to the run failing.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Self::TooManyRanks { .. }
                | Self::Unsupported { .. }
                | Self::Scenario(_)
                | Self::Folder(_)
                | Self::Checkpoint(_)
                | Self::OtherRankInput { .. }
        ) || matches!(self, Self::Solver { error, .. } if !error.is_breakdown())
    }
}
