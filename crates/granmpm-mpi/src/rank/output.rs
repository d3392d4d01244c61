//! What a rank writes of its own points: its piece of a checkpoint.

use super::RankSimulation;
use crate::error::MpiError;
use granmpm_constitutive::ConstitutiveModel;
use granmpm_io::checkpoint::{self, CheckpointPiece, PiecePoints};
use std::path::Path;

impl<const D: usize, M: ConstitutiveModel<D>> RankSimulation<D, M> {
    /// Write this rank's own points, in global-id order with their field
    /// names, as its piece of the checkpoint to be written at `checkpoint`
    /// ([`checkpoint::write_piece`]): every piece, rank by rank, on rank 0,
    /// once every rank's is whole (`None` on the others). Collective.
    pub fn write_checkpoint_piece(
        &self,
        checkpoint: &Path,
    ) -> Result<Option<Vec<CheckpointPiece>>, MpiError> {
        let (rank, step) = (self.comm.rank, self.sim.step_count());
        let own = self.own();
        let written = self
            .sim
            .points()
            .select(&own)
            .map_err(|e| self.solver_error(e))
            .and_then(|points| {
                let piece = PiecePoints {
                    ids: own.iter().map(|&i| self.held.ids[i]).collect(),
                    field_names: own.iter().map(|&i| self.held.names[i]).collect(),
                    points,
                };
                checkpoint::write_piece(checkpoint, rank, &piece).map_err(MpiError::CheckpointWrite)
            })
            .and_then(|entry| {
                bincode::serialize(&entry).map_err(|e| MpiError::Exchange {
                    rank,
                    from: rank,
                    message: e.to_string(),
                })
            });
        let entry = self.comm.agree(written, step)?;
        let Some(entries) = self.comm.gather_bytes(&entry)? else {
            return Ok(None);
        };
        let decoded: Result<Vec<CheckpointPiece>, MpiError> = entries
            .iter()
            .enumerate()
            .map(|(from, bytes)| {
                bincode::deserialize(bytes).map_err(|e| MpiError::Exchange {
                    rank,
                    from,
                    message: e.to_string(),
                })
            })
            .collect();
        decoded.map(Some)
    }
}
