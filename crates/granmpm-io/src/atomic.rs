//! Files written whole or not at all.

use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` through a temporary file in the same folder,
/// synced, then renamed over `path`: a crash or an interruption never leaves
/// a truncated `path` behind.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}
