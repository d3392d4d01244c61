//! An output folder holds one run: locked while it runs, refused when it
//! holds another run's files, checked before a resume touches them.

use crate::{FolderError, OutputFile, OutputLengths};
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The file that names a folder's run and is held locked while it runs.
pub const MANIFEST: &str = "granmpm-run.lock";

/// Whether `name` is one of the files a run writes into its folder (or the
/// temporary file of one of them).
pub fn is_run_file(name: &str) -> bool {
    name.strip_suffix(".tmp").unwrap_or(name) == MANIFEST
        || matches(
            name,
            &written_by(&[OutputFile::Points, OutputFile::Summary, OutputFile::Vtk]),
        )
}

/// The names (with `*` for a step number) of the files a run with the
/// outputs `files` writes: what its manifest records, and all that a later
/// `--overwrite` may remove. Checkpoints are always written.
pub fn written_by(files: &[OutputFile]) -> Vec<&'static str> {
    let mut names = Vec::new();
    for f in files {
        names.extend_from_slice(match f {
            OutputFile::Points => &["points_*.csv"][..],
            OutputFile::Summary => &["summary.csv"][..],
            OutputFile::Vtk => &[
                "points.pvd",
                "points_*.vtp",
                "points_*.pvtp",
                "bodies.pvd",
                "bodies_*.vtp",
            ][..],
        });
    }
    names.push("checkpoint_*.bin");
    names
}

/// Whether `name` (or the file whose temporary it is) matches one of
/// `patterns`, each a name with at most one `*`.
fn matches(name: &str, patterns: &[impl AsRef<str>]) -> bool {
    let name = name.strip_suffix(".tmp").unwrap_or(name);
    patterns.iter().any(|p| match p.as_ref().split_once('*') {
        Some((head, tail)) => {
            name.len() >= head.len() + tail.len() && name.starts_with(head) && name.ends_with(tail)
        }
        None => name == p.as_ref(),
    })
}

/// A fresh run identity: the time and the process, mixed (SplitMix64).
fn new_run_id() -> u64 {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    let mut z = nanos ^ ((std::process::id() as u64) << 32);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The CRC-32 state of the first `length` bytes of `path`; `None` when the
/// file is shorter.
pub(crate) fn prefix_hasher(
    path: &Path,
    length: u64,
) -> std::io::Result<Option<crc32fast::Hasher>> {
    let file = File::open(path)?;
    if file.metadata()?.len() < length {
        return Ok(None);
    }
    let mut hasher = crc32fast::Hasher::new();
    let mut reader = file.take(length);
    let mut buf = vec![0u8; 1 << 20];
    loop {
        let n = reader.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(Some(hasher))
}

/// What a folder's manifest says of the run that last used it.
struct Previous {
    /// Its identity.
    id: Option<u64>,
    /// The names it recorded writing (`None` for a manifest older than
    /// that record).
    writes: Option<Vec<String>>,
}

/// An output folder, locked for one run for as long as this lives.
#[derive(Debug)]
pub struct RunFolder {
    dir: PathBuf,
    run_id: u64,
    /// The manifest, held locked (the lock goes with the process).
    _lock: File,
    /// The folder itself, held locked too (where the system allows it), so
    /// that deleting the manifest does not free the folder for another run.
    _folder_lock: Option<File>,
    /// A previous run's files that `--overwrite` removes, but only at
    /// [`RunFolder::begin`], once everything that can refuse the run has
    /// been checked.
    pending: Vec<String>,
}

impl RunFolder {
    /// The folder, made if missing, and its manifest, locked: an error if
    /// another run holds it. Also what the manifest says of the previous
    /// run: its identity and the names it recorded writing (`None` for a
    /// manifest older than that record).
    fn lock(dir: &Path) -> Result<(File, Option<File>, Previous), FolderError> {
        let io = |source| FolderError::Io {
            path: dir.to_path_buf(),
            source,
        };
        // A file (or a link to one) at the path: say so, not the system's
        // "File exists" from making the folder.
        let not_a_folder = || FolderError::NotAFolder {
            path: dir.to_path_buf(),
        };
        if dir.exists() && !dir.is_dir() {
            return Err(not_a_folder());
        }
        std::fs::create_dir_all(dir).map_err(io)?;
        if !dir.is_dir() {
            return Err(not_a_folder());
        }
        // The folder's own lock first: a run whose manifest was deleted
        // still holds it. (Where a folder cannot be opened as a file, the
        // manifest's lock alone guards it.)
        let folder_lock = File::open(dir).ok();
        if let Some(f) = &folder_lock {
            if f.try_lock().is_err() {
                return Err(FolderError::Busy {
                    path: dir.to_path_buf(),
                });
            }
        }
        let path = dir.join(MANIFEST);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|source| FolderError::Io {
                path: path.clone(),
                source,
            })?;
        if file.try_lock().is_err() {
            return Err(FolderError::Busy {
                path: dir.to_path_buf(),
            });
        }
        let mut text = String::new();
        let _ = file.read_to_string(&mut text);
        let id = text
            .lines()
            .find_map(|l| l.strip_prefix("run = "))
            .and_then(|v| u64::from_str_radix(v.trim(), 16).ok());
        let writes = text
            .lines()
            .find_map(|l| l.strip_prefix("writes = "))
            .map(|v| v.split_whitespace().map(String::from).collect());
        Ok((file, folder_lock, Previous { id, writes }))
    }

    /// The run files already in `dir`, sorted, the manifest aside.
    fn run_files(dir: &Path) -> Result<Vec<String>, FolderError> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .map_err(|source| FolderError::Io {
                path: dir.to_path_buf(),
                source,
            })?
            .flatten()
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| n != MANIFEST && is_run_file(n))
            .collect();
        names.sort();
        Ok(names)
    }

    fn remove(&self, names: &[String]) -> Result<(), FolderError> {
        for name in names {
            let path = self.dir.join(name);
            std::fs::remove_file(&path).map_err(|source| FolderError::Io { path, source })?;
        }
        Ok(())
    }

    /// Record the run's identity, and the names it writes, in the manifest.
    fn write_manifest(
        &mut self,
        scenario: &Path,
        writes: &[OutputFile],
    ) -> Result<(), FolderError> {
        let path = self.dir.join(MANIFEST);
        let io = |source| FolderError::Io {
            path: path.clone(),
            source,
        };
        self._lock.set_len(0).map_err(io)?;
        std::io::Seek::rewind(&mut self._lock).map_err(io)?;
        writeln!(
            self._lock,
            "# granmpm's run in this folder; locked while it runs\nrun = {:016x}\nscenario = {}\n\
             writes = {}",
            self.run_id,
            scenario.display(),
            written_by(writes).join(" ")
        )
        .map_err(io)?;
        self._lock.sync_all().map_err(io)
    }

    /// The folder for a new run of `scenario`, whose input files (the
    /// scenario and the files it reads) are `inputs`: made if missing and
    /// locked (another run in it is an error). Nothing in it is removed or
    /// written here: an input of the run under a name the run writes is an
    /// error naming it; a previous run's files are an error naming them,
    /// unless `overwrite`, which removes them (only them, never an input)
    /// at [`RunFolder::begin`], once the run's set-up has passed every check.
    /// Only files the previous run's manifest names are its files: with
    /// `overwrite`, files with a run's names that no manifest names (no
    /// granmpm run wrote them) are an error naming them, never removed.
    pub fn for_new_run(
        dir: &Path,
        inputs: &[PathBuf],
        overwrite: bool,
    ) -> Result<Self, FolderError> {
        let (lock, folder_lock, Previous { id, writes }) = Self::lock(dir)?;
        let here = dir.canonicalize().map_err(|source| FolderError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        for input in inputs {
            let Ok(input) = input.canonicalize() else {
                continue; // A missing input is the set-up's error to name.
            };
            let name = input.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if input.parent() == Some(here.as_path()) && is_run_file(name) {
                return Err(FolderError::InputInFolder { path: input });
            }
        }
        let old = Self::run_files(dir)?;
        if !old.is_empty() && !overwrite {
            return Err(FolderError::Used {
                path: dir.to_path_buf(),
                files: old,
            });
        }
        let (old, foreign): (Vec<String>, Vec<String>) =
            old.into_iter().partition(|n| match (id, &writes) {
                (None, _) => false,
                // A manifest from before it recorded its names: a granmpm
                // run's, whose files are those with a run's names.
                (Some(_), None) => true,
                (Some(_), Some(w)) => matches(n, w),
            });
        if !foreign.is_empty() {
            return Err(FolderError::NotARunsFiles {
                path: dir.to_path_buf(),
                files: foreign,
            });
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            run_id: new_run_id(),
            _lock: lock,
            _folder_lock: folder_lock,
            pending: old,
        })
    }

    /// Start the new run of `scenario`, which writes the outputs `writes`,
    /// in the folder: remove the previous run's files (`--overwrite`) and
    /// record the run's identity and the names it writes. Call it when
    /// nothing can refuse the run any more.
    pub fn begin(&mut self, scenario: &Path, writes: &[OutputFile]) -> Result<(), FolderError> {
        let pending = std::mem::take(&mut self.pending);
        self.remove(&pending)?;
        self.write_manifest(scenario, writes)
    }

    /// The folder for resuming run `run_id`, whose outputs had reached
    /// `lengths`: locked; holding no run files (the outputs start anew
    /// there), or this run's, whose CSV files begin with the bytes the
    /// checkpoint recorded (their length and checksum). Nothing is written
    /// before these checks pass; then stale temporary files are removed.
    pub fn for_resume(
        dir: &Path,
        scenario: &Path,
        writes: &[OutputFile],
        run_id: u64,
        lengths: &OutputLengths,
    ) -> Result<Self, FolderError> {
        let (lock, folder_lock, Previous { id, .. }) = Self::lock(dir)?;
        let mut folder = Self {
            dir: dir.to_path_buf(),
            run_id,
            _lock: lock,
            _folder_lock: folder_lock,
            pending: Vec::new(),
        };
        let old = Self::run_files(dir)?;
        let outputs: Vec<&String> = old
            .iter()
            .filter(|n| !n.starts_with("checkpoint_"))
            .collect();
        if !outputs.is_empty() {
            // The last points file and the summary, when the run wrote them.
            let mut csv = vec![(
                "summary.csv".to_string(),
                lengths.summary_csv,
                lengths.summary_crc,
            )];
            if let Some(step) = lengths.last_step {
                csv.push((
                    crate::points_csv_name(step),
                    lengths.points_csv,
                    lengths.points_crc,
                ));
            }
            let recognisable = csv.iter().any(|(n, l, _)| *l > 0 && dir.join(n).exists());
            match id {
                Some(id) if id == run_id => {}
                // No manifest (deleted): the outputs are this run's if its
                // CSV files begin with the checkpoint's bytes (below).
                None if recognisable => {}
                None => {
                    return Err(FolderError::Unclaimed {
                        path: dir.to_path_buf(),
                    })
                }
                Some(_) => {
                    return Err(FolderError::OtherRun {
                        path: dir.to_path_buf(),
                    })
                }
            }
            for (name, length, crc) in csv {
                let path = dir.join(name);
                if length == 0 || !path.exists() {
                    continue;
                }
                let found = prefix_hasher(&path, length).map_err(|source| FolderError::Io {
                    path: path.clone(),
                    source,
                })?;
                if found.map(|h| h.finalize()) != Some(crc) {
                    return Err(FolderError::Changed { path });
                }
            }
        }
        let stale: Vec<String> = old.into_iter().filter(|n| n.ends_with(".tmp")).collect();
        folder.remove(&stale)?;
        folder.write_manifest(scenario, writes)?;
        Ok(folder)
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The run's identity, recorded in the manifest and in every checkpoint.
    pub fn run_id(&self) -> u64 {
        self.run_id
    }
}
