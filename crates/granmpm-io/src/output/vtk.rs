//! The ParaView time series: `points_<step>.vtp` (or, written in pieces by
//! a run over ranks, `points_<step>.pvtp` listing `points_<step>.piece<r>.vtp`)
//! and `points.pvd`.

use super::{num, stress_columns, stress_of, InternalColumns, PointsView};
use base64::Engine as _;
use granmpm_constitutive::Phase;
use std::io::Write;

/// The arrays a `.vtp` file holds, as a `.pvtp` file lists them: the point
/// data (type, name, components), then the points'.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VtkArrays {
    point_data: Vec<(&'static str, String, usize)>,
    points: Vec<(&'static str, String, usize)>,
}

/// A `.vtp` file being written, and the arrays it holds.
struct Vtp<'w, W: Write> {
    out: &'w mut W,
    arrays: VtkArrays,
    /// Listing the points' arrays (else the point data's, or none).
    in_points: Option<bool>,
}

impl<W: Write> Vtp<'_, W> {
    /// One inline binary VTK XML array of `N`-byte values: the byte count
    /// (UInt64) and the data, each base64-encoded, one after the other;
    /// streamed, never held whole.
    fn array<const N: usize>(
        &mut self,
        kind: &'static str,
        name: &str,
        components: usize,
        count: usize,
        values: impl Iterator<Item = [u8; N]>,
    ) -> std::io::Result<()> {
        use base64::engine::general_purpose::STANDARD;
        let out = &mut *self.out;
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
        match self.in_points {
            Some(false) => self.arrays.point_data.push((kind, name.into(), components)),
            Some(true) => self.arrays.points.push((kind, name.into(), components)),
            None => {}
        }
        out.write_all(b"</DataArray>\n")
    }
}

/// One step's points (of `view`) as VTK XML PolyData: points as vertices,
/// with their data (`velocity` the points' own, `grid_velocity` the one they
/// moved with). Each array is as wide as its content: every stress component
/// of the dimension (as `sxx`, `syy`, ... scalars; `szz` in 2D too), `gas`
/// as a byte, `field` and the vertex arrays as 32-bit integers when the
/// point count allows. The arrays written, for a `.pvtp` file that lists
/// this file as a piece.
pub(super) fn write_vtp<const D: usize, W: Write>(
    out: &mut W,
    view: &PointsView<'_, D>,
    internal: &InternalColumns,
) -> std::io::Result<VtkArrays> {
    let pts = view.points;
    let n = view.len();
    let at = |r: usize| view.index(r);
    let pad = |v: granmpm_math::Vector<D>| (0..3).map(move |a| if a < D { v[a] } else { 0.0 });
    let f = |x: f64| x.to_le_bytes();
    out.write_all(b"<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n")?;
    writeln!(out, "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">")?;
    out.write_all(b"      <PointData Scalars=\"density\" Vectors=\"velocity\">\n")?;
    let mut vtp = Vtp {
        out,
        arrays: VtkArrays::default(),
        in_points: Some(false),
    };
    vtp.array(
        "Int64",
        "id",
        1,
        n,
        (0..n).map(|r| (view.id(r) as i64).to_le_bytes()),
    )?;
    vtp.array(
        "UInt32",
        "field",
        1,
        n,
        (0..n).map(|r| view.field(r).to_le_bytes()),
    )?;
    vtp.array(
        "UInt8",
        "gas",
        1,
        n,
        (0..n).map(|r| [u8::from(pts.phase(at(r)) == Phase::Gas)]),
    )?;
    vtp.array("Float64", "mass", 1, n, (0..n).map(|r| f(pts.mass(at(r)))))?;
    vtp.array(
        "Float64",
        "volume",
        1,
        n,
        (0..n).map(|r| f(pts.volume(at(r)))),
    )?;
    vtp.array(
        "Float64",
        "density",
        1,
        n,
        (0..n).map(|r| f(pts.density(at(r)))),
    )?;
    vtp.array(
        "Float64",
        "velocity",
        3,
        n,
        (0..n).flat_map(|r| pad(pts.velocity(at(r)))).map(f),
    )?;
    vtp.array(
        "Float64",
        "grid_velocity",
        3,
        n,
        (0..n).flat_map(|r| pad(view.grid_velocity[at(r)])).map(f),
    )?;
    for &(name, c) in stress_columns(D) {
        vtp.array(
            "Float64",
            name,
            1,
            n,
            (0..n).map(|r| f(stress_of(pts, at(r), c))),
        )?;
    }
    vtp.array(
        "Float64",
        "pressure",
        1,
        n,
        (0..n).map(|r| f(pts.pressure(at(r)))),
    )?;
    vtp.array(
        "Float64",
        "shear_stress",
        1,
        n,
        (0..n).map(|r| f(pts.shear_stress(at(r)))),
    )?;
    for (c, name) in internal.names.iter().enumerate() {
        vtp.array(
            "Float64",
            name,
            1,
            n,
            (0..n).map(|r| f(internal.value(pts, at(r), c))),
        )?;
    }
    vtp.out.write_all(b"      </PointData>\n      <Points>\n")?;
    vtp.in_points = Some(true);
    vtp.array(
        "Float64",
        "position",
        3,
        n,
        (0..n).flat_map(|r| pad(pts.position(at(r)))).map(f),
    )?;
    vtp.out.write_all(b"      </Points>\n      <Verts>\n")?;
    vtp.in_points = None;
    if n <= i32::MAX as usize {
        vtp.array(
            "Int32",
            "connectivity",
            1,
            n,
            (0..n as i32).map(i32::to_le_bytes),
        )?;
        vtp.array(
            "Int32",
            "offsets",
            1,
            n,
            (1..=n as i32).map(i32::to_le_bytes),
        )?;
    } else {
        vtp.array(
            "Int64",
            "connectivity",
            1,
            n,
            (0..n as i64).map(i64::to_le_bytes),
        )?;
        vtp.array(
            "Int64",
            "offsets",
            1,
            n,
            (1..=n as i64).map(i64::to_le_bytes),
        )?;
    }
    vtp.out
        .write_all(b"      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n")?;
    Ok(vtp.arrays)
}

/// The `.pvtp` file of a step written in pieces (`pieces`, the files' names,
/// beside it), each holding `arrays`.
pub(super) fn pvtp(arrays: &VtkArrays, pieces: &[String]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"PPolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PPolyData GhostLevel=\"0\">\n    <PPointData Scalars=\"density\" Vectors=\"velocity\">\n");
    let list = |s: &mut String, arrays: &[(&str, String, usize)]| {
        for (kind, name, components) in arrays {
            s.push_str(&format!(
                "      <PDataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{components}\"/>\n"
            ));
        }
    };
    list(&mut s, &arrays.point_data);
    s.push_str("    </PPointData>\n    <PPoints>\n");
    list(&mut s, &arrays.points);
    s.push_str("    </PPoints>\n");
    for piece in pieces {
        s.push_str(&format!("    <Piece Source=\"{piece}\"/>\n"));
    }
    s.push_str("  </PPolyData>\n</VTKFile>\n");
    s
}

/// The name of the ParaView file of output step `step`.
pub(super) fn vtp_name(step: u64) -> String {
    format!("points_{step:08}.vtp")
}

/// The name of the ParaView file of output step `step` written in pieces.
pub(super) fn pvtp_name(step: u64) -> String {
    format!("points_{step:08}.pvtp")
}

/// The name of piece `piece` of output step `step`'s ParaView file.
pub fn vtp_piece_name(step: u64, piece: usize) -> String {
    format!("points_{step:08}.piece{piece:04}.vtp")
}

/// The ParaView collection of the steps written so far (`(time, file)`).
pub(super) fn pvd(steps: impl Iterator<Item = (f64, String)>) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n");
    for (time, file) in steps {
        let mut t = String::new();
        num(&mut t, time);
        s += &format!("    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{file}\"/>\n");
    }
    s += "  </Collection>\n</VTKFile>\n";
    s
}
