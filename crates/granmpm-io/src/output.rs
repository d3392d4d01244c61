//! Output files: `points.csv`, `summary.csv`, and a ParaView time series.

use crate::scenario::OutputFile;
use crate::{AtomicFile, OutputError};
use base64::Engine as _;
use granmpm_constitutive::Phase;
use granmpm_solver::Simulation;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

const AXES: [&str; 3] = ["x", "y", "z"];

/// How far the outputs had got: what a checkpoint records, so that a resumed
/// run cuts the CSV files back to it and writes the same bytes again.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OutputLengths {
    /// Bytes of `points.csv`.
    pub points_csv: u64,
    /// Bytes of `summary.csv`.
    pub summary_csv: u64,
    /// `(step, time)` of every ParaView file written.
    pub vtk_steps: Vec<(u64, f64)>,
}

struct CsvFile {
    path: PathBuf,
    writer: BufWriter<File>,
    length: u64,
}

impl CsvFile {
    /// A new file with `header`; or, resuming, the existing one cut back to
    /// `length` (a folder without the file starts it anew, from the resumed step).
    fn open(path: PathBuf, header: &str, resume: Option<u64>) -> Result<Self, OutputError> {
        let err = |source| OutputError {
            path: path.clone(),
            source,
        };
        let (file, length) = match resume {
            Some(length) if path.exists() => {
                let mut f = OpenOptions::new().write(true).open(&path).map_err(err)?;
                f.set_len(length).map_err(err)?;
                std::io::Seek::seek(&mut f, std::io::SeekFrom::End(0)).map_err(err)?;
                (f, length)
            }
            _ => {
                let mut f = File::create(&path).map_err(err)?;
                f.write_all(header.as_bytes()).map_err(err)?;
                (f, header.len() as u64)
            }
        };
        Ok(Self {
            writer: BufWriter::with_capacity(1 << 20, file),
            path,
            length,
        })
    }

    /// Append bytes (whole rows, a block per output step).
    fn append(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        self.writer.write_all(bytes).map_err(|source| OutputError {
            path: self.path.clone(),
            source,
        })?;
        self.length += bytes.len() as u64;
        Ok(())
    }

    fn flush(&mut self) -> Result<(), OutputError> {
        self.writer.flush().map_err(|source| OutputError {
            path: self.path.clone(),
            source,
        })
    }
}

/// The output files of a run, in one folder.
pub struct Outputs<const D: usize> {
    dir: PathBuf,
    points: Option<CsvFile>,
    summary: Option<CsvFile>,
    vtk: Option<Vec<(u64, f64)>>,
    row: String,
}

/// Append `x` in the shortest form that reads back to the same bits.
#[inline]
fn num(out: &mut String, x: f64) {
    let mut b = ryu::Buffer::new();
    out.push_str(if x.is_finite() {
        b.format_finite(x)
    } else if x.is_nan() {
        "NaN"
    } else if x > 0.0 {
        "inf"
    } else {
        "-inf"
    });
}

/// A stress component: `(i, j)` of the stress tensor, or the out-of-plane
/// `sigma_zz` of plane strain.
#[derive(Clone, Copy)]
enum Component {
    Tensor(usize, usize),
    OutOfPlane,
}

/// The stress columns written for dimension `D`, by name: `sxx` (1D); `sxx,
/// syy, sxy, szz` (2D, `szz` the out-of-plane stress of plane strain); `sxx,
/// syy, szz, sxy, sxz, syz` (3D).
fn stress_columns(d: usize) -> &'static [(&'static str, Component)] {
    use Component::{OutOfPlane, Tensor as T};
    match d {
        1 => &[("sxx", T(0, 0))],
        2 => &[
            ("sxx", T(0, 0)),
            ("syy", T(1, 1)),
            ("sxy", T(0, 1)),
            ("szz", OutOfPlane),
        ],
        _ => &[
            ("sxx", T(0, 0)),
            ("syy", T(1, 1)),
            ("szz", T(2, 2)),
            ("sxy", T(0, 1)),
            ("sxz", T(0, 2)),
            ("syz", T(1, 2)),
        ],
    }
}

/// Component `c` of point `k`'s stress.
fn stress_of<const D: usize>(
    pts: &granmpm_solver::MaterialPoints<D>,
    k: usize,
    c: Component,
) -> f64 {
    match c {
        Component::Tensor(i, j) => pts.stress(k)[(i, j)],
        Component::OutOfPlane => pts.stress_zz(k),
    }
}

impl<const D: usize> Outputs<D> {
    /// Open the files of `files` in `dir` (made if missing). With `resume`,
    /// the existing files are cut back to the lengths a checkpoint recorded;
    /// in a folder without them, the outputs start anew from the resumed step.
    pub fn create(
        dir: &Path,
        files: &[OutputFile],
        resume: Option<&OutputLengths>,
    ) -> Result<Self, OutputError> {
        std::fs::create_dir_all(dir).map_err(|source| OutputError {
            path: dir.to_path_buf(),
            source,
        })?;
        let axes = &AXES[..D];
        let mut points_header = String::from("step,time,id,field,phase,mass,volume,density");
        for a in axes {
            points_header += &format!(",{a}");
        }
        for a in axes {
            points_header += &format!(",v{a}");
        }
        for (name, _) in stress_columns(D) {
            points_header += &format!(",{name}");
        }
        points_header.push('\n');
        let mut summary_header =
            String::from("step,time,fields,gas_points,kinetic_energy,strain_energy");
        for a in axes {
            summary_header += &format!(",p{a}");
        }
        summary_header.push('\n');
        let has = |f: OutputFile| files.contains(&f);
        let points = has(OutputFile::Points)
            .then(|| {
                CsvFile::open(
                    dir.join("points.csv"),
                    &points_header,
                    resume.map(|r| r.points_csv),
                )
            })
            .transpose()?;
        let summary = has(OutputFile::Summary)
            .then(|| {
                CsvFile::open(
                    dir.join("summary.csv"),
                    &summary_header,
                    resume.map(|r| r.summary_csv),
                )
            })
            .transpose()?;
        let vtk =
            has(OutputFile::Vtk).then(|| resume.map(|r| r.vtk_steps.clone()).unwrap_or_default());
        Ok(Self {
            dir: dir.to_path_buf(),
            points,
            summary,
            vtk,
            row: String::new(),
        })
    }

    /// Write one output step: the current state of `sim`.
    pub fn write(&mut self, sim: &Simulation<D>) -> Result<(), OutputError> {
        let (step, time) = (sim.step_count(), sim.time());
        let pts = sim.points();
        let mut int = itoa::Buffer::new();
        if let Some(file) = &mut self.points {
            let mut prefix = String::new();
            prefix.push_str(int.format(step));
            prefix.push(',');
            num(&mut prefix, time);
            prefix.push(',');
            for k in 0..pts.len() {
                let row = &mut self.row;
                row.clear();
                row.push_str(&prefix);
                row.push_str(int.format(k));
                row.push(',');
                row.push_str(int.format(pts.field(k)));
                row.push(',');
                row.push_str(pts.phase(k).name());
                for x in [pts.mass(k), pts.volume(k), pts.density(k)] {
                    row.push(',');
                    num(row, x);
                }
                for a in 0..D {
                    row.push(',');
                    num(row, pts.position(k)[a]);
                }
                for a in 0..D {
                    row.push(',');
                    num(row, pts.velocity(k)[a]);
                }
                for &(_, c) in stress_columns(D) {
                    row.push(',');
                    num(row, stress_of(pts, k, c));
                }
                row.push('\n');
                file.append(row.as_bytes())?;
            }
        }
        if let Some(file) = &mut self.summary {
            let row = &mut self.row;
            row.clear();
            let gas = (0..pts.len())
                .filter(|&k| pts.phase(k) == Phase::Gas)
                .count();
            row.push_str(int.format(step));
            row.push(',');
            num(row, time);
            row.push(',');
            row.push_str(int.format(sim.field_count()));
            row.push(',');
            row.push_str(int.format(gas));
            for x in [sim.kinetic_energy(), sim.strain_energy()] {
                row.push(',');
                num(row, x);
            }
            let p = sim.total_momentum();
            for a in 0..D {
                row.push(',');
                num(row, p[a]);
            }
            row.push('\n');
            file.append(row.as_bytes())?;
        }
        if let Some(list) = &mut self.vtk {
            let path = self.dir.join(format!("points_{step:08}.vtp"));
            let io = |source| OutputError {
                path: path.clone(),
                source,
            };
            let mut file = AtomicFile::create(&path).map_err(io)?;
            write_vtp(&mut file, sim).map_err(io)?;
            file.commit(false).map_err(io)?;
            list.retain(|&(s, _)| s < step);
            list.push((step, time));
            let path = self.dir.join("points.pvd");
            let io = |source| OutputError {
                path: path.clone(),
                source,
            };
            let mut file = AtomicFile::create(&path).map_err(io)?;
            file.write_all(pvd(list).as_bytes()).map_err(io)?;
            file.commit(false).map_err(io)?;
        }
        Ok(())
    }

    /// Flush the CSV files and say how far every file has got.
    pub fn lengths(&mut self) -> Result<OutputLengths, OutputError> {
        for f in [&mut self.points, &mut self.summary].into_iter().flatten() {
            f.flush()?;
        }
        Ok(OutputLengths {
            points_csv: self.points.as_ref().map_or(0, |f| f.length),
            summary_csv: self.summary.as_ref().map_or(0, |f| f.length),
            vtk_steps: self.vtk.clone().unwrap_or_default(),
        })
    }
}

/// One inline binary VTK XML array of `N`-byte values: the byte count
/// (UInt64) and the data, each base64-encoded, one after the other;
/// streamed, never held whole.
fn array<W: Write, const N: usize>(
    out: &mut W,
    kind: &str,
    name: &str,
    components: usize,
    count: usize,
    values: impl Iterator<Item = [u8; N]>,
) -> std::io::Result<()> {
    use base64::engine::general_purpose::STANDARD;
    write!(out, "        <DataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"binary\">")?;
    let header = (N * count * components) as u64;
    out.write_all(STANDARD.encode(header.to_le_bytes()).as_bytes())?;
    {
        let mut encoder = base64::write::EncoderWriter::new(&mut *out, &STANDARD);
        for v in values {
            encoder.write_all(&v)?;
        }
        encoder.finish()?;
    }
    out.write_all(b"</DataArray>\n")
}

/// One step as VTK XML PolyData: points as vertices, with their data. Each
/// array is as wide as its content: every stress component of the dimension
/// (as `sxx`, `syy`, ... scalars; `szz` in 2D too), `gas` as a byte, `field` and the vertex
/// arrays as 32-bit integers when the point count allows.
fn write_vtp<const D: usize, W: Write>(out: &mut W, sim: &Simulation<D>) -> std::io::Result<()> {
    let pts = sim.points();
    let n = pts.len();
    let pad = |v: granmpm_math::Vector<D>| (0..3).map(move |a| if a < D { v[a] } else { 0.0 });
    let f = |x: f64| x.to_le_bytes();
    out.write_all(b"<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n")?;
    writeln!(out, "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">")?;
    out.write_all(b"      <PointData Scalars=\"density\" Vectors=\"velocity\">\n")?;
    array(
        out,
        "Int64",
        "id",
        1,
        n,
        (0..n as i64).map(i64::to_le_bytes),
    )?;
    array(
        out,
        "UInt32",
        "field",
        1,
        n,
        (0..n).map(|k| pts.field(k).to_le_bytes()),
    )?;
    array(
        out,
        "UInt8",
        "gas",
        1,
        n,
        (0..n).map(|k| [u8::from(pts.phase(k) == Phase::Gas)]),
    )?;
    array(out, "Float64", "mass", 1, n, (0..n).map(|k| f(pts.mass(k))))?;
    array(
        out,
        "Float64",
        "volume",
        1,
        n,
        (0..n).map(|k| f(pts.volume(k))),
    )?;
    array(
        out,
        "Float64",
        "density",
        1,
        n,
        (0..n).map(|k| f(pts.density(k))),
    )?;
    array(
        out,
        "Float64",
        "velocity",
        3,
        n,
        (0..n).flat_map(|k| pad(pts.velocity(k))).map(f),
    )?;
    for &(name, c) in stress_columns(D) {
        array(
            out,
            "Float64",
            name,
            1,
            n,
            (0..n).map(|k| f(stress_of(pts, k, c))),
        )?;
    }
    out.write_all(b"      </PointData>\n      <Points>\n")?;
    array(
        out,
        "Float64",
        "position",
        3,
        n,
        (0..n).flat_map(|k| pad(pts.position(k))).map(f),
    )?;
    out.write_all(b"      </Points>\n      <Verts>\n")?;
    if n <= i32::MAX as usize {
        array(
            out,
            "Int32",
            "connectivity",
            1,
            n,
            (0..n as i32).map(i32::to_le_bytes),
        )?;
        array(
            out,
            "Int32",
            "offsets",
            1,
            n,
            (1..=n as i32).map(i32::to_le_bytes),
        )?;
    } else {
        array(
            out,
            "Int64",
            "connectivity",
            1,
            n,
            (0..n as i64).map(i64::to_le_bytes),
        )?;
        array(
            out,
            "Int64",
            "offsets",
            1,
            n,
            (1..=n as i64).map(i64::to_le_bytes),
        )?;
    }
    out.write_all(b"      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n")
}

/// The ParaView collection of the steps written so far.
fn pvd(steps: &[(u64, f64)]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n");
    for &(step, time) in steps {
        let mut t = String::new();
        num(&mut t, time);
        s += &format!(
            "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"points_{step:08}.vtp\"/>\n"
        );
    }
    s += "  </Collection>\n</VTKFile>\n";
    s
}
