//! The ParaView files this crate writes, read back: a `.vtp` file's arrays,
//! and a step written in pieces (`.pvtp`) joined into the arrays one file
//! of the whole run holds, for the tests and tools that check them.

use crate::OutputError;
use base64::Engine as _;
use std::path::Path;

/// One array of a `.vtp` file, as written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VtkArray {
    /// Its name (`id`, `velocity`, `position`, `connectivity`, ...).
    pub name: String,
    /// Its VTK type (`Int64`, `Float64`, ...).
    pub kind: String,
    /// Components per point.
    pub components: usize,
    /// Its values' bytes, little-endian.
    pub bytes: Vec<u8>,
}

impl VtkArray {
    /// Bytes per value of its type.
    fn width(&self) -> usize {
        match self.kind.as_str() {
            "Int64" | "UInt64" | "Float64" => 8,
            "Int32" | "UInt32" | "Float32" => 4,
            "Int16" | "UInt16" => 2,
            _ => 1,
        }
    }
}

fn invalid(path: &Path, message: String) -> OutputError {
    OutputError {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, message),
    }
}

/// The value of attribute `name` in the XML tag `tag`.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

/// Every array of the `.vtp` file `path` (inline binary, as this crate
/// writes them), in file order.
pub fn read_vtp(path: &Path) -> Result<Vec<VtkArray>, OutputError> {
    use base64::engine::general_purpose::STANDARD;
    let text = std::fs::read_to_string(path).map_err(|source| OutputError {
        path: path.to_path_buf(),
        source,
    })?;
    let mut arrays = Vec::new();
    let mut rest = text.as_str();
    while let Some(at) = rest.find("<DataArray ") {
        rest = &rest[at..];
        let close = rest
            .find('>')
            .ok_or_else(|| invalid(path, "a tag not closed".into()))?;
        let tag = &rest[..close];
        let end = rest
            .find("</DataArray>")
            .ok_or_else(|| invalid(path, "an array not closed".into()))?;
        let data = &rest[close + 1..end];
        let field = |name| {
            attribute(tag, name).ok_or_else(|| invalid(path, format!("an array without {name}")))
        };
        let (name, kind) = (field("Name")?, field("type")?);
        let components = field("NumberOfComponents")?
            .parse()
            .map_err(|_| invalid(path, format!("{name}: a count that is not a number")))?;
        // The byte count (a UInt64, 12 characters of base64), then the data.
        let decode = |s: &str| {
            STANDARD
                .decode(s)
                .map_err(|e| invalid(path, format!("{name}: {e}")))
        };
        let count = data
            .get(..12)
            .ok_or_else(|| invalid(path, format!("{name}: no byte count")))?;
        let count = decode(count)?;
        let count = u64::from_le_bytes(
            count
                .get(..8)
                .and_then(|c| c.try_into().ok())
                .ok_or_else(|| invalid(path, format!("{name}: a short byte count")))?,
        ) as usize;
        let mut bytes = decode(&data[12..])?;
        if bytes.len() < count {
            return Err(invalid(
                path,
                format!("{name}: {} of {count} bytes", bytes.len()),
            ));
        }
        bytes.truncate(count);
        arrays.push(VtkArray {
            name: name.to_string(),
            kind: kind.to_string(),
            components,
            bytes,
        });
        rest = &rest[end..];
    }
    Ok(arrays)
}

/// The arrays of the step written in pieces that the `.pvtp` file `path`
/// lists, joined: every point in global-id order (by each piece's `id`
/// array), and the vertices numbered anew, as one `.vtp` file of the whole
/// run holds them (the same bytes as [`read_vtp`] of a one-process run's).
pub fn joined_pieces(path: &Path) -> Result<Vec<VtkArray>, OutputError> {
    let text = std::fs::read_to_string(path).map_err(|source| OutputError {
        path: path.to_path_buf(),
        source,
    })?;
    let mut pieces = Vec::new();
    for tag in text.split("<Piece ").skip(1) {
        let source = attribute(&format!(" {tag}"), "Source")
            .ok_or_else(|| invalid(path, "a piece without its source".into()))?
            .to_string();
        pieces.push(read_vtp(&path.with_file_name(source))?);
    }
    let Some(first) = pieces.first() else {
        return Err(invalid(path, "no pieces".into()));
    };
    let ids = |arrays: &[VtkArray]| -> Result<Vec<i64>, OutputError> {
        let id = arrays
            .iter()
            .find(|a| a.name == "id")
            .ok_or_else(|| invalid(path, "a piece without ids".into()))?;
        Ok(id
            .bytes
            .chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    };
    // Every point: (its id, its piece, its row there).
    let mut order: Vec<(i64, usize, usize)> = Vec::new();
    for (p, arrays) in pieces.iter().enumerate() {
        order.extend(
            ids(arrays)?
                .into_iter()
                .enumerate()
                .map(|(r, id)| (id, p, r)),
        );
    }
    order.sort_unstable();
    let n = order.len();
    let mut joined = Vec::new();
    for (a, array) in first.iter().enumerate() {
        let wide = n > i32::MAX as usize;
        let bytes = match array.name.as_str() {
            "connectivity" if wide => (0..n as i64).flat_map(i64::to_le_bytes).collect(),
            "offsets" if wide => (1..=n as i64).flat_map(i64::to_le_bytes).collect(),
            "connectivity" => (0..n as i32).flat_map(i32::to_le_bytes).collect(),
            "offsets" => (1..=n as i32).flat_map(i32::to_le_bytes).collect(),
            _ => {
                let w = array.width() * array.components;
                let mut bytes = Vec::with_capacity(n * w);
                for &(_, p, r) in &order {
                    let theirs = pieces[p]
                        .get(a)
                        .filter(|b| b.name == array.name)
                        .ok_or_else(|| invalid(path, format!("piece {p} lacks {}", array.name)))?;
                    bytes.extend_from_slice(&theirs.bytes[r * w..(r + 1) * w]);
                }
                bytes
            }
        };
        let kind = match array.name.as_str() {
            "connectivity" | "offsets" if wide => "Int64".to_string(),
            "connectivity" | "offsets" => "Int32".to_string(),
            _ => array.kind.clone(),
        };
        joined.push(VtkArray {
            name: array.name.clone(),
            kind,
            components: array.components,
            bytes,
        });
    }
    Ok(joined)
}

/// Whether the output folder `got` holds what `expected` holds, a step's
/// ParaView file written in pieces by a run over ranks taken as the one
/// file of its points joined ([`joined_pieces`]): every points file and
/// `summary.csv` byte for byte, every step's ParaView points, and the same
/// series (its steps and times). The number of files compared, or the first
/// that differs and how.
pub fn same_outputs(expected: &Path, got: &Path) -> Result<usize, String> {
    let names = |dir: &Path| -> Result<Vec<String>, String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .map_err(|e| format!("{}: {e}", dir.display()))?
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.ends_with(".csv") || n.ends_with(".pvd") || n.ends_with(".vtp"))
            .filter(|n| !n.contains(".piece"))
            .collect();
        names.sort();
        Ok(names)
    };
    let read = |path: &Path| std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()));
    let mut compared = 0;
    for name in names(expected)? {
        let (a, b) = (expected.join(&name), got.join(&name));
        let same = if let Some(stem) = name.strip_suffix(".vtp").filter(|_| !b.exists()) {
            let pieces = got.join(format!("{stem}.pvtp"));
            let joined = joined_pieces(&pieces).map_err(|e| e.to_string())?;
            read_vtp(&a).map_err(|e| e.to_string())? == joined
        } else if name.ends_with(".pvd") {
            // The series names a step's file in pieces `.pvtp`.
            let theirs = String::from_utf8_lossy(&read(&b)?).replace(".pvtp\"", ".vtp\"");
            String::from_utf8_lossy(&read(&a)?) == theirs
        } else {
            read(&a)? == read(&b)?
        };
        if !same {
            return Err(format!("{name} differs"));
        }
        compared += 1;
    }
    let (mine, theirs) = (names(expected)?.len(), names(got)?.len());
    let pieced = std::fs::read_dir(got)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".pvtp"))
        .count();
    if mine != theirs + pieced {
        return Err(format!(
            "{} holds {mine} output files, {} {} and {pieced} in pieces",
            expected.display(),
            got.display(),
            theirs
        ));
    }
    Ok(compared)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attributes_are_found_by_name() {
        let tag = r#"<DataArray type="Int64" Name="id" NumberOfComponents="1""#;
        assert_eq!(attribute(tag, "Name"), Some("id"));
        assert_eq!(attribute(tag, "type"), Some("Int64"));
        assert_eq!(attribute(tag, "format"), None);
    }
}
