//! A checkpoint's points in pieces: what each rank of a run over MPI ranks
//! writes of its own points, so that no rank holds the whole run's.
//!
//! A piece is a file beside its checkpoint, `checkpoint_<step>.piece<r>.bin`,
//! framed as a checkpoint is (a signature of its own, `GRANMPMp`, the format
//! version, the dimension, the body's length and a CRC-32), its body in
//! bincode: the points' global ids (ascending), the names of their velocity
//! fields (the smallest global id in each) and the points. The checkpoint
//! lists each piece with its point count, length and CRC-32, so a piece
//! from another run or another step is refused by name.

use super::{framed, options, verified_as, Checkpoint};
use crate::{write_atomically, CheckpointError};
use bincode::Options;
use granmpm_solver::MaterialPoints;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

const PIECE_SIGNATURE: &[u8; 8] = b"GRANMPMp";

/// One piece of a checkpoint's points, as the checkpoint lists it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CheckpointPiece {
    /// The file's name, in the checkpoint's folder ([`piece_path`]).
    pub file: String,
    /// The points in it.
    pub points: u64,
    /// Its length (bytes).
    pub bytes: u64,
    /// The CRC-32 of its bytes.
    pub crc: u32,
}

/// What a piece holds: some of the run's points with their global ids, in
/// ascending order, and the names of their velocity fields.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PiecePoints<const D: usize> {
    /// The points' global ids (their index in a one-process run), ascending.
    pub ids: Vec<u64>,
    /// Each point's velocity field, named by the smallest global id in it.
    pub field_names: Vec<u64>,
    /// The points.
    pub points: MaterialPoints<D>,
}

impl<const D: usize> PiecePoints<D> {
    /// What is inconsistent in it: counts that differ, ids not ascending.
    fn check(&self) -> Result<(), String> {
        let n = self.points.len();
        if self.ids.len() != n || self.field_names.len() != n {
            return Err(format!(
                "{n} points, {} ids and {} field names",
                self.ids.len(),
                self.field_names.len()
            ));
        }
        if self.ids.windows(2).any(|w| w[0] >= w[1]) {
            return Err("its ids are not ascending".into());
        }
        Ok(())
    }
}

/// The path of piece `piece` of the checkpoint at `checkpoint`:
/// `checkpoint_00000042.bin` gives `checkpoint_00000042.piece0003.bin`.
pub fn piece_path(checkpoint: &Path, piece: usize) -> PathBuf {
    let stem = checkpoint
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    checkpoint.with_file_name(format!("{stem}.piece{piece:04}.bin"))
}

/// Write `points` as piece `piece` of the checkpoint to be written at
/// `checkpoint` (through a temporary file, synced, then renamed): what the
/// checkpoint lists of it.
pub fn write_piece<const D: usize>(
    checkpoint: &Path,
    piece: usize,
    points: &PiecePoints<D>,
) -> Result<CheckpointPiece, CheckpointError> {
    let path = piece_path(checkpoint, piece);
    let invalid = |message: String| CheckpointError::Invalid {
        path: path.clone(),
        message,
    };
    points.check().map_err(invalid)?;
    let body = options()
        .serialize(points)
        .map_err(|e| invalid(e.to_string()))?;
    let bytes = framed(PIECE_SIGNATURE, D, &body);
    write_atomically(&path, &bytes).map_err(|source| CheckpointError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(CheckpointPiece {
        file: path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        points: points.points.len() as u64,
        bytes: bytes.len() as u64,
        crc: crc32fast::hash(&bytes),
    })
}

/// Read `piece` of the checkpoint at `checkpoint` (in its folder), checked
/// against what the checkpoint lists: its length, its checksum, its frame,
/// its point count and the order of its ids.
pub fn read_piece<const D: usize>(
    checkpoint: &Path,
    piece: &CheckpointPiece,
) -> Result<PiecePoints<D>, CheckpointError> {
    let plain = Path::new(&piece.file).file_name() == Some(piece.file.as_ref());
    let path = checkpoint.with_file_name(&piece.file);
    let invalid = |message: String| CheckpointError::Invalid {
        path: path.clone(),
        message,
    };
    if !plain {
        return Err(invalid(format!(
            "the checkpoint names a piece {:?} outside its folder",
            piece.file
        )));
    }
    let bytes = std::fs::read(&path).map_err(|source| CheckpointError::Io {
        path: path.clone(),
        source,
    })?;
    if bytes.len() as u64 != piece.bytes || crc32fast::hash(&bytes) != piece.crc {
        return Err(invalid(format!(
            "not the piece {} lists ({} bytes, the checkpoint says {})",
            checkpoint.display(),
            bytes.len(),
            piece.bytes
        )));
    }
    let d = verified_as(PIECE_SIGNATURE, &path, &bytes)?;
    if d != D {
        return Err(invalid(format!("the piece is {d}D, not {D}D")));
    }
    let points: PiecePoints<D> = options()
        .with_limit(bytes.len() as u64)
        .deserialize(&bytes[super::HEADER..])
        .map_err(|e| CheckpointError::Corrupt {
            path: path.clone(),
            message: e.to_string(),
        })?;
    points.check().map_err(invalid)?;
    if points.points.len() as u64 != piece.points {
        return Err(invalid(format!(
            "{} points, the checkpoint says {}",
            points.points.len(),
            piece.points
        )));
    }
    Ok(points)
}

/// The points of `pieces` of `checkpoint` (read beside `path`, the
/// checkpoint's file) joined in global-id order: every piece for one
/// process ([`assemble`]), a share of them for a rank of a run over ranks.
pub fn join_pieces<'a, const D: usize>(
    path: &Path,
    checkpoint: &Checkpoint<D>,
    pieces: impl Iterator<Item = &'a CheckpointPiece>,
) -> Result<PiecePoints<D>, CheckpointError> {
    let invalid = |message: String| CheckpointError::Invalid {
        path: path.to_path_buf(),
        message,
    };
    // The state's store of no points: its internal variables per point.
    let mut all = checkpoint.state.points.clone();
    let (mut ids, mut names) = (Vec::new(), Vec::new());
    for piece in pieces {
        let p = read_piece::<D>(path, piece)?;
        all.append(&p.points)
            .map_err(|e| invalid(format!("{}: {e}", piece.file)))?;
        ids.extend(p.ids);
        names.extend(p.field_names);
    }
    let mut order: Vec<usize> = (0..ids.len()).collect();
    order.sort_unstable_by_key(|&i| ids[i]);
    Ok(PiecePoints {
        ids: order.iter().map(|&i| ids[i]).collect(),
        field_names: order.iter().map(|&i| names[i]).collect(),
        points: all.select(&order).map_err(|e| invalid(e.to_string()))?,
    })
}

/// Put the points of `checkpoint`'s pieces (read beside `path`, the
/// checkpoint's file) into its state, in global-id order, their fields
/// numbered by first appearance as one process numbers them; nothing to do
/// for a checkpoint without pieces. The ids must be those of one run,
/// `0..n` each once.
pub fn assemble<const D: usize>(
    path: &Path,
    checkpoint: &mut Checkpoint<D>,
) -> Result<(), CheckpointError> {
    if checkpoint.pieces.is_empty() {
        return Ok(());
    }
    let invalid = |message: String| CheckpointError::Invalid {
        path: path.to_path_buf(),
        message,
    };
    let mut joined = join_pieces(path, checkpoint, checkpoint.pieces.iter())?;
    if let Some(k) = (0..joined.ids.len()).find(|&k| joined.ids[k] != k as u64) {
        return Err(invalid(format!(
            "its pieces do not hold the points 0..{} each once (point {k} is missing or repeated)",
            joined.ids.len()
        )));
    }
    joined
        .points
        .set_field_labels(&granmpm_connectivity::dense_labels(&joined.field_names))
        .map_err(|e| invalid(e.to_string()))?;
    checkpoint.state.points = joined.points;
    checkpoint.pieces.clear();
    Ok(())
}
