//! Checkpoints: the complete state of a run, in one file, read and written
//! here and nowhere else.
//!
//! Layout: the signature `GRANMPM\0` (8 bytes), the format version and the
//! dimension (little-endian `u32` each), then the [`Checkpoint`] in bincode
//! 1.3.3. A foreign, older, newer, truncated or corrupt file is a clear error.

use crate::scenario::Scenario;
use crate::{write_atomically, CheckpointError, OutputLengths};
use bincode::Options;
use granmpm_solver::SimulationState;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The format this build writes and the only one it reads (2: the material
/// state carries the out-of-plane stress of plane strain).
pub const FORMAT_VERSION: u32 = 2;
const SIGNATURE: &[u8; 8] = b"GRANMPM\0";
const HEADER: usize = 16;

/// Everything a resumed run needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint<const D: usize> {
    /// The scenario, as parsed.
    pub scenario: Scenario,
    /// Where it was read from (for messages, and CSV point files).
    pub scenario_path: PathBuf,
    /// Steps the whole run takes.
    pub total_steps: u64,
    /// The simulation.
    pub state: SimulationState<D>,
    /// How far the output files had got.
    pub outputs: OutputLengths,
}

fn options() -> impl Options {
    bincode::DefaultOptions::new()
        .with_fixint_encoding()
        .reject_trailing_bytes()
}

/// Write `checkpoint` to `path` (through a temporary file, then renamed).
pub fn write<const D: usize>(
    path: &Path,
    checkpoint: &Checkpoint<D>,
) -> Result<(), CheckpointError> {
    let io = |source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    };
    let body = options()
        .serialize(checkpoint)
        .map_err(|e| CheckpointError::Corrupt {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    let mut bytes = Vec::with_capacity(HEADER + body.len());
    bytes.extend_from_slice(SIGNATURE);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(D as u32).to_le_bytes());
    bytes.extend_from_slice(&body);
    write_atomically(path, &bytes).map_err(io)
}

/// The dimension of the run saved in `path`, after checking the signature
/// and the format version.
pub fn dimension(path: &Path) -> Result<usize, CheckpointError> {
    let bytes = read_header(path)?;
    Ok(u32::from_le_bytes(bytes[12..16].try_into().expect("16 bytes")) as usize)
}

fn read_header(path: &Path) -> Result<[u8; HEADER], CheckpointError> {
    use std::io::Read;
    let mut f = std::fs::File::open(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut header = [0u8; HEADER];
    let mut got = 0;
    while got < HEADER {
        match f.read(&mut header[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(source) => {
                return Err(CheckpointError::Io {
                    path: path.to_path_buf(),
                    source,
                })
            }
        }
    }
    if got < 8 || &header[..8] != SIGNATURE {
        return Err(CheckpointError::Foreign {
            path: path.to_path_buf(),
        });
    }
    if got < HEADER {
        return Err(CheckpointError::Corrupt {
            path: path.to_path_buf(),
            message: "the header is cut short".into(),
        });
    }
    let version = u32::from_le_bytes(header[8..12].try_into().expect("4 bytes"));
    if version > FORMAT_VERSION {
        return Err(CheckpointError::Newer {
            path: path.to_path_buf(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    if version < FORMAT_VERSION {
        return Err(CheckpointError::Older {
            path: path.to_path_buf(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    Ok(header)
}

/// Read the checkpoint in `path`, of a run in dimension `D`.
pub fn read<const D: usize>(path: &Path) -> Result<Checkpoint<D>, CheckpointError> {
    let d = dimension(path)?;
    if d != D {
        return Err(CheckpointError::Invalid {
            path: path.to_path_buf(),
            message: format!("the run is {d}D, not {D}D"),
        });
    }
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    options()
        .with_limit(bytes.len() as u64)
        .deserialize(&bytes[HEADER..])
        .map_err(|e| CheckpointError::Corrupt {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}
