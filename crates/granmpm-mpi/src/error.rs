//! The crate's error type.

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
}
