//! `summary.csv`: a table that grows by one row per output step, held in
//! memory and published whole, so that a reader never sees part of a row.

use super::write_whole;
use crate::OutputError;
use std::path::PathBuf;

/// A CSV file whose text is held here and written whole (a temporary file
/// renamed over it) each time it is published: a run killed at any moment
/// leaves the last published text, every row of it whole. An appended file
/// could not promise that: Linux may end a `write` part-way, between two
/// pages, when a fatal signal arrives.
pub(super) struct PublishedCsv {
    path: PathBuf,
    text: String,
    /// How many bytes of `text` the file on disk holds.
    published: usize,
}

impl PublishedCsv {
    /// A new file holding `header`; or, resuming, the existing one checked to
    /// begin with `length` bytes of checksum `crc` and cut back to them (a
    /// folder without the file starts it anew, from the resumed step). The
    /// file is published at once (no file at all when even that fails: a
    /// full disk).
    pub(super) fn open(
        path: PathBuf,
        header: &str,
        resume: Option<(u64, u32)>,
    ) -> Result<Self, OutputError> {
        let err = |source| OutputError {
            path: path.clone(),
            source,
        };
        let text = match resume {
            Some((length, expected)) if path.exists() => {
                let mut text = std::fs::read_to_string(&path).map_err(err)?;
                let kept = usize::try_from(length)
                    .ok()
                    .filter(|&l| text.is_char_boundary(l))
                    .filter(|&l| crc32fast::hash(&text.as_bytes()[..l]) == expected)
                    .ok_or_else(|| {
                        err(std::io::Error::other(
                            "it does not begin with what the checkpoint recorded",
                        ))
                    })?;
                text.truncate(kept);
                text
            }
            _ => header.to_string(),
        };
        let mut csv = Self {
            path,
            text,
            published: usize::MAX,
        };
        csv.publish()?;
        Ok(csv)
    }

    /// Add one output step's row (published later, by [`Self::publish`]).
    pub(super) fn push(&mut self, row: &str) {
        self.text.push_str(row);
    }

    /// Write the whole text over the file, unless it holds it already. On
    /// failure the file keeps what it held.
    pub(super) fn publish(&mut self) -> Result<(), OutputError> {
        if self.published != self.text.len() {
            write_whole(&self.path, &self.text)?;
            self.published = self.text.len();
        }
        Ok(())
    }

    /// The length of its text and the CRC-32 of it: what a checkpoint
    /// records (publish first, so that the file holds them).
    pub(super) fn lengths(&self) -> (u64, u32) {
        (
            self.text.len() as u64,
            crc32fast::hash(self.text.as_bytes()),
        )
    }
}
