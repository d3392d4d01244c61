//! Output files: `points.csv`, `summary.csv`, and a ParaView time series.

use crate::scenario::OutputFile;
use crate::{write_atomically, OutputError};
use base64::Engine;
use granmpm_constitutive::Phase;
use granmpm_solver::Simulation;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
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
    /// A new file with `header`, or (resuming) the existing one cut back to `length`.
    fn open(path: PathBuf, header: &str, resume: Option<u64>) -> Result<Self, OutputError> {
        let err = |source| OutputError {
            path: path.clone(),
            source,
        };
        let (file, length) = match resume {
            None => {
                let mut f = File::create(&path).map_err(err)?;
                f.write_all(header.as_bytes()).map_err(err)?;
                (f, header.len() as u64)
            }
            Some(length) => {
                let f = OpenOptions::new().write(true).open(&path).map_err(err)?;
                f.set_len(length).map_err(err)?;
                let mut f = f;
                std::io::Seek::seek(&mut f, std::io::SeekFrom::End(0)).map_err(err)?;
                (f, length)
            }
        };
        Ok(Self {
            writer: BufWriter::with_capacity(1 << 20, file),
            path,
            length,
        })
    }

    /// Append a whole block of rows.
    fn append(&mut self, block: &str) -> Result<(), OutputError> {
        self.writer
            .write_all(block.as_bytes())
            .map_err(|source| OutputError {
                path: self.path.clone(),
                source,
            })?;
        self.length += block.len() as u64;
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
    block: String,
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

/// The stress components written for dimension `D`: `xx` (1D); `xx, yy, xy`
/// (2D); `xx, yy, zz, xy, xz, yz` (3D).
fn stress_components(d: usize) -> &'static [(usize, usize)] {
    match d {
        1 => &[(0, 0)],
        2 => &[(0, 0), (1, 1), (0, 1)],
        _ => &[(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)],
    }
}

impl<const D: usize> Outputs<D> {
    /// Open the files of `files` in `dir` (made if missing). With `resume`,
    /// the existing files are cut back to the lengths a checkpoint recorded.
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
        for &(i, j) in stress_components(D) {
            points_header += &format!(",s{}{}", AXES[i], AXES[j]);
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
            block: String::new(),
        })
    }

    /// Write one output step: the current state of `sim`.
    pub fn write(&mut self, sim: &Simulation<D>) -> Result<(), OutputError> {
        let (step, time) = (sim.step_count(), sim.time());
        let pts = sim.points();
        if let Some(file) = &mut self.points {
            let block = &mut self.block;
            block.clear();
            let prefix = {
                let mut p = String::new();
                let _ = write!(p, "{step},");
                num(&mut p, time);
                p
            };
            for k in 0..pts.len() {
                block.push_str(&prefix);
                let _ = write!(block, ",{k},{},{},", pts.field(k), pts.phase(k).name());
                num(block, pts.mass(k));
                block.push(',');
                num(block, pts.volume(k));
                block.push(',');
                num(block, pts.density(k));
                for a in 0..D {
                    block.push(',');
                    num(block, pts.position(k)[a]);
                }
                for a in 0..D {
                    block.push(',');
                    num(block, pts.velocity(k)[a]);
                }
                let s = pts.stress(k);
                for &(i, j) in stress_components(D) {
                    block.push(',');
                    num(block, s[(i, j)]);
                }
                block.push('\n');
            }
            file.append(block)?;
        }
        if let Some(file) = &mut self.summary {
            let block = &mut self.block;
            block.clear();
            let gas = (0..pts.len())
                .filter(|&k| pts.phase(k) == Phase::Gas)
                .count();
            let _ = write!(block, "{step},");
            num(block, time);
            let _ = write!(block, ",{},{gas},", sim.field_count());
            num(block, sim.kinetic_energy());
            block.push(',');
            num(block, sim.strain_energy());
            let p = sim.total_momentum();
            for a in 0..D {
                block.push(',');
                num(block, p[a]);
            }
            block.push('\n');
            file.append(block)?;
        }
        if let Some(list) = &mut self.vtk {
            let name = format!("points_{step:08}.vtp");
            let path = self.dir.join(&name);
            write_atomically(&path, vtp(sim).as_bytes())
                .map_err(|source| OutputError { path, source })?;
            list.retain(|&(s, _)| s < step);
            list.push((step, time));
            let path = self.dir.join("points.pvd");
            write_atomically(&path, pvd(list).as_bytes())
                .map_err(|source| OutputError { path, source })?;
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

/// Inline binary data of a VTK XML array: the byte count (UInt64) and the
/// data, each base64-encoded, one after the other.
fn binary(bytes: &[u8]) -> String {
    let engine = base64::engine::general_purpose::STANDARD;
    let mut s = engine.encode((bytes.len() as u64).to_le_bytes());
    s += &engine.encode(bytes);
    s
}

fn f64_array(name: &str, components: usize, values: impl Iterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values.flat_map(f64::to_le_bytes).collect();
    format!(
        "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"binary\">{}</DataArray>\n",
        binary(&bytes)
    )
}

fn i64_array(name: &str, values: impl Iterator<Item = i64>) -> String {
    let bytes: Vec<u8> = values.flat_map(i64::to_le_bytes).collect();
    format!(
        "        <DataArray type=\"Int64\" Name=\"{name}\" format=\"binary\">{}</DataArray>\n",
        binary(&bytes)
    )
}

/// One step as VTK XML PolyData: points as vertices, with their data.
fn vtp<const D: usize>(sim: &Simulation<D>) -> String {
    let pts = sim.points();
    let n = pts.len();
    let pad = |v: granmpm_math::Vector<D>| (0..3).map(move |a| if a < D { v[a] } else { 0.0 });
    let stress = (0..n).flat_map(|k| {
        let s = pts.stress(k);
        (0..9).map(move |c| {
            if c / 3 < D && c % 3 < D {
                s[(c / 3, c % 3)]
            } else {
                0.0
            }
        })
    });
    let mut s = String::new();
    s += "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n";
    s += &format!("    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n");
    s += "      <PointData Scalars=\"density\" Vectors=\"velocity\">\n";
    s += &i64_array("id", 0..n as i64);
    s += &i64_array("field", (0..n).map(|k| pts.field(k) as i64));
    s += &i64_array("gas", (0..n).map(|k| i64::from(pts.phase(k) == Phase::Gas)));
    s += &f64_array("mass", 1, (0..n).map(|k| pts.mass(k)));
    s += &f64_array("volume", 1, (0..n).map(|k| pts.volume(k)));
    s += &f64_array("density", 1, (0..n).map(|k| pts.density(k)));
    s += &f64_array("velocity", 3, (0..n).flat_map(|k| pad(pts.velocity(k))));
    s += &f64_array("stress", 9, stress);
    s += "      </PointData>\n      <Points>\n";
    s += &f64_array("position", 3, (0..n).flat_map(|k| pad(pts.position(k))));
    s += "      </Points>\n      <Verts>\n";
    s += &i64_array("connectivity", 0..n as i64);
    s += &i64_array("offsets", 1..=n as i64);
    s += "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    s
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
