//! Errors of the I/O crate: one enum per operation.

use std::path::PathBuf;
use thiserror::Error;

/// A scenario that cannot be read or is not valid. Every message names the
/// file and the key, the material or the material point at fault.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The scenario file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// Not valid TOML, or not of the scenario's shape: an unknown key, a
    /// wrong type, a missing field. The message has the line and column.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The scenario file.
        path: PathBuf,
        /// The TOML parser's message, with line and column.
        message: String,
    },
    /// A value that is not valid, named by its key.
    #[error("{}: {key}: {message}", path.display())]
    Key {
        /// The scenario file.
        path: PathBuf,
        /// The key, as a TOML path (`grid.spacing`, `materials[1].youngs_modulus`).
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A set-up that would need more memory than there is.
    #[error("{}: the set-up would need about {} ({points} material points at most, {nodes} grid nodes), more than the {} allowed (the memory this process may take: the least of what the machine has available, what its address-space limit (ulimit -v) and its cgroup leave; or --max-memory)", path.display(), show_bytes(*bytes), show_bytes(*limit as u128))]
    TooLarge {
        /// The scenario file.
        path: PathBuf,
        /// The material points it defines, at most.
        points: u128,
        /// Its grid nodes.
        nodes: u128,
        /// The estimated peak memory (bytes).
        bytes: u128,
        /// The limit (bytes).
        limit: u64,
    },
    /// An array of the set-up that could not be allocated (the estimate
    /// passed, or `--max-memory` allowed it, and the allocation failed).
    #[error("{}: {message}", path.display())]
    OutOfMemory {
        /// The scenario file.
        path: PathBuf,
        /// What could not be allocated, and its size.
        message: String,
    },
    /// A material point that is not valid.
    #[error("{}: material point {point} ({origin}): {message}", path.display())]
    Point {
        /// The scenario file.
        path: PathBuf,
        /// The point's id (its index in the order the scenario defines points, from 0).
        point: usize,
        /// Where the scenario defines it (`points[3]`, `blocks[0] point 12`, `p.csv line 5`).
        origin: String,
        /// What is wrong.
        message: String,
    },
}

/// How many bytes, in words (`1.2 GB`).
pub(crate) fn show_bytes(bytes: u128) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else {
        format!("{:.1} MB", b / 1e6)
    }
}

/// An output folder that cannot hold this run.
#[derive(Debug, Error)]
pub enum FolderError {
    /// The folder cannot be made or read, or a file in it written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The folder or the file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The path exists and is not a folder.
    #[error("{}: not a folder", path.display())]
    NotAFolder {
        /// The path.
        path: PathBuf,
    },
    /// Another granmpm run holds the folder.
    #[error("{}: another granmpm run is writing into this folder; wait for it, or choose another --out", path.display())]
    Busy {
        /// The folder.
        path: PathBuf,
    },
    /// The folder holds a previous run's files.
    #[error("{}: holds a previous run's files ({}); choose another --out, or give --overwrite to remove them", path.display(), files.join(", "))]
    Used {
        /// The folder.
        path: PathBuf,
        /// The run files found.
        files: Vec<String>,
    },
    /// An input of the run lies in the output folder under a name the run
    /// writes: the run would overwrite (or `--overwrite` remove) it.
    #[error("{}: is an input of this run, in its output folder under a name the run writes; move it, or choose another --out", path.display())]
    InputInFolder {
        /// The input file.
        path: PathBuf,
    },
    /// Files with a run's names that no granmpm run's manifest names:
    /// `--overwrite` never removes a file granmpm did not write.
    #[error("{}: holds files with the names of a run's outputs that no granmpm run here wrote ({}); --overwrite removes only a previous run's own files: move them, or choose another --out", path.display(), files.join(", "))]
    NotARunsFiles {
        /// The folder.
        path: PathBuf,
        /// The files.
        files: Vec<String>,
    },
    /// The folder holds another run's outputs than the checkpoint's.
    #[error("{}: holds the outputs of another run than this checkpoint's; resume into its own folder, or give --out a new one", path.display())]
    OtherRun {
        /// The folder.
        path: PathBuf,
    },
    /// The folder holds outputs but no manifest to say whose, and no CSV
    /// file the checkpoint can recognise.
    #[error("{}: holds outputs but no granmpm-run.lock (deleted?) to say which run's, and no points.csv or summary.csv to recognise them by; resume with --out naming a new folder", path.display())]
    Unclaimed {
        /// The folder.
        path: PathBuf,
    },
    /// An output file no longer begins with what the checkpoint recorded.
    #[error("{}: is not the file this checkpoint was written beside (it is shorter, or was changed); resume with --out a new folder", path.display())]
    Changed {
        /// The file.
        path: PathBuf,
    },
}

/// An output file that cannot be written.
#[derive(Debug, Error)]
#[error("{}: cannot write: {source}", path.display())]
pub struct OutputError {
    /// The file.
    pub path: PathBuf,
    /// What the system said.
    pub source: std::io::Error,
}

/// A checkpoint that cannot be written or read.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// The file cannot be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The checkpoint file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The file does not start with granmpm's checkpoint signature.
    #[error("{}: not a granmpm checkpoint", path.display())]
    Foreign {
        /// The file.
        path: PathBuf,
    },
    /// The file was written by a newer granmpm.
    #[error("{}: checkpoint format {found} is newer than this granmpm reads (format {supported})", path.display())]
    Newer {
        /// The file.
        path: PathBuf,
        /// Its format version.
        found: u32,
        /// The newest this build reads.
        supported: u32,
    },
    /// The file was written in an older format, which this build cannot read.
    #[error("{}: checkpoint format {found} is older than this granmpm reads (format {supported}); rerun the scenario", path.display())]
    Older {
        /// The file.
        path: PathBuf,
        /// Its format version.
        found: u32,
        /// The one this build reads.
        supported: u32,
    },
    /// The file is truncated or corrupt.
    #[error("{}: truncated or corrupt checkpoint: {message}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What the decoder said.
        message: String,
    },
    /// The state in the file does not make a valid simulation.
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}
