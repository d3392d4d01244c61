//! The rigid bodies in the ParaView series: `bodies_<step>.vtp`, each
//! body's surface where it is at the step, and `bodies.pvd`.
//!
//! A surface is drawn as what ParaView shows of it: in 1D its points
//! (vertices), in 2D its outline (a polyline, closed round a bounded shape),
//! in 3D triangles. An unbounded surface (a half-space's plane, a
//! cylinder) is drawn as far as the grid's diagonal each way from the point
//! nearest the grid's centre. The file is ASCII (a few hundred numbers),
//! with the body's index as cell data, so that `granmpm plot` reads the
//! outlines back too ([`read_outlines`]).

use super::num;
use granmpm_grid::Grid;
use granmpm_math::Vector;
use granmpm_solver::rigid_body::{box_triangles, Pose, Shape};
use granmpm_solver::RigidBody;

/// Segments of a circle's outline, and of a cylinder round its axis.
const ROUND: usize = 64;

/// Bands of latitude of a sphere's triangles (twice as many of longitude).
const LATITUDES: usize = 12;

/// The cells of a surface: single points, polylines or triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Verts,
    Lines,
    Polys,
}

/// The bodies' surfaces at one step, world coordinates padded to 3D.
#[derive(Debug, Default)]
struct Surfaces {
    points: Vec<[f64; 3]>,
    /// Per cell: its body and its points.
    cells: Vec<(usize, Vec<usize>)>,
}

impl Surfaces {
    /// Add one cell of body `body`, its points `ys` in the body's frame.
    fn add<const D: usize>(&mut self, body: usize, pose: &Pose<D>, ys: &[Vector<D>]) {
        let first = self.points.len();
        for y in ys {
            let x = pose.origin + pose.rotation.mul_vector(y);
            self.points
                .push(std::array::from_fn(|a| if a < D { x[a] } else { 0.0 }));
        }
        self.cells.push((body, (first..first + ys.len()).collect()));
    }
}

/// A unit vector perpendicular to the unit `n` (3D).
fn perpendicular(n: &Vector<3>) -> Vector<3> {
    let axis = (0..3)
        .min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap_or(0);
    let e = Vector::<3>::unit(axis);
    let u = e - *n * n.dot(&e);
    u * (1.0 / u.norm())
}

/// `v` as a 3-vector (for `D = 3`: itself).
fn lift<const D: usize>(v: &Vector<D>) -> Vector<3> {
    Vector::new(std::array::from_fn(|a| if a < D { v[a] } else { 0.0 }))
}

/// A 3-vector as a `D`-vector (for `D = 3`: itself).
fn lower<const D: usize>(v: &Vector<3>) -> Vector<D> {
    Vector::new(std::array::from_fn(|a| v[a]))
}

/// The grid's box seen from a body's frame, which bounds what is drawn of
/// an unbounded surface.
struct Frame<const D: usize> {
    /// The grid's centre.
    centre: Vector<D>,
    /// The grid's diagonal.
    reach: f64,
    /// 2D: the grid's corners, counterclockwise.
    corners: Vec<Vector<D>>,
}

/// The part of the line `p + s t` inside the convex polygon `corners`
/// (counterclockwise), as its two ends; `None` when it misses it.
fn clip<const D: usize>(
    p: &Vector<D>,
    t: &Vector<D>,
    corners: &[Vector<D>],
) -> Option<[Vector<D>; 2]> {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for (k, c) in corners.iter().enumerate() {
        let e = corners[(k + 1) % corners.len()] - *c;
        // The inward normal of a counterclockwise edge: its left.
        let m = lower::<D>(&Vector::new([-e[1], e[0], 0.0]));
        let (rate, at) = (m.dot(t), m.dot(&(*p - *c)));
        if rate.abs() <= f64::EPSILON * e.norm() * t.norm() {
            if at < 0.0 {
                return None;
            }
        } else if rate > 0.0 {
            lo = lo.max(-at / rate);
        } else {
            hi = hi.min(-at / rate);
        }
    }
    (lo < hi).then(|| [*p + *t * lo, *p + *t * hi])
}

/// The cells of one body's surface, in its frame; `frame` bounds the
/// unbounded ones: a 2D half-space's line clipped to the grid's box (none
/// when it misses it), a 3D plane or cylinder as far as the grid's
/// diagonal each way from the grid's centre.
fn cells<const D: usize>(shape: &Shape<D>, frame: &Frame<D>) -> (Kind, Vec<Vec<Vector<D>>>) {
    let (centre, reach) = (&frame.centre, frame.reach);
    let v2 = |x: f64, y: f64| lower::<D>(&Vector::new([x, y, 0.0]));
    let circle = |r: f64| -> Vec<Vector<D>> {
        (0..=ROUND)
            .map(|k| {
                let a = std::f64::consts::TAU * (k % ROUND) as f64 / ROUND as f64;
                v2(r * a.cos(), r * a.sin())
            })
            .collect()
    };
    match (D, shape) {
        (1, Shape::HalfSpace { .. }) => (Kind::Verts, vec![vec![Vector::zeros()]]),
        (1, Shape::Ball { radius }) => (
            Kind::Verts,
            vec![vec![v2(-radius, 0.0)], vec![v2(*radius, 0.0)]],
        ),
        (1, Shape::Box { half_lengths }) => (
            Kind::Verts,
            vec![
                vec![v2(-half_lengths[0], 0.0)],
                vec![v2(half_lengths[0], 0.0)],
            ],
        ),
        (2, Shape::HalfSpace { normal }) => {
            let t = v2(-normal[1], normal[0]);
            let p = *centre - *normal * centre.dot(normal);
            let inside = clip(&p, &t, &frame.corners);
            (
                Kind::Lines,
                inside.into_iter().map(|e| e.to_vec()).collect(),
            )
        }
        (2, Shape::Ball { radius }) => (Kind::Lines, vec![circle(*radius)]),
        (2, Shape::Box { half_lengths }) => {
            let (a, b) = (half_lengths[0], half_lengths[1]);
            let corners = [(-a, -b), (a, -b), (a, b), (-a, b), (-a, -b)];
            (
                Kind::Lines,
                vec![corners.iter().map(|&(x, y)| v2(x, y)).collect()],
            )
        }
        (2, Shape::Polygon { vertices }) => {
            let mut ring = vertices.clone();
            ring.extend(vertices.first().copied());
            (Kind::Lines, vec![ring])
        }
        (3, Shape::HalfSpace { normal }) => {
            let n = lift(normal);
            let c = lift(centre);
            let p = c - n * c.dot(&n);
            let u = perpendicular(&n);
            let w = Vector::new([
                n[1] * u[2] - n[2] * u[1],
                n[2] * u[0] - n[0] * u[2],
                n[0] * u[1] - n[1] * u[0],
            ]);
            let at = |a: f64, b: f64| lower::<D>(&(p + u * (a * reach) + w * (b * reach)));
            let corners = [at(-1.0, -1.0), at(1.0, -1.0), at(1.0, 1.0), at(-1.0, 1.0)];
            (
                Kind::Polys,
                vec![
                    vec![corners[0], corners[1], corners[2]],
                    vec![corners[0], corners[2], corners[3]],
                ],
            )
        }
        (3, Shape::Ball { radius }) => {
            let at = |i: usize, j: usize| {
                let (lat, lon) = (
                    std::f64::consts::PI * i as f64 / LATITUDES as f64,
                    std::f64::consts::PI * j as f64 / LATITUDES as f64,
                );
                lower::<D>(&Vector::new([
                    radius * lat.sin() * lon.cos(),
                    radius * lat.sin() * lon.sin(),
                    radius * lat.cos(),
                ]))
            };
            let mut triangles = Vec::new();
            for i in 0..LATITUDES {
                for j in 0..2 * LATITUDES {
                    let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
                    if i > 0 {
                        triangles.push(vec![a, b, d]);
                    }
                    if i + 1 < LATITUDES {
                        triangles.push(vec![a, d, c]);
                    }
                }
            }
            (Kind::Polys, triangles)
        }
        (3, Shape::Box { half_lengths }) => {
            let h = lift(half_lengths);
            let triangles = box_triangles([h[0], h[1], h[2]])
                .iter()
                .map(|t| t.iter().map(lower::<D>).collect())
                .collect();
            (Kind::Polys, triangles)
        }
        (3, Shape::Cylinder { axis, radius }) => {
            let a = lift(axis);
            let c = lift(centre);
            let p = a * c.dot(&a);
            let u = perpendicular(&a);
            let w = Vector::new([
                a[1] * u[2] - a[2] * u[1],
                a[2] * u[0] - a[0] * u[2],
                a[0] * u[1] - a[1] * u[0],
            ]);
            let at = |k: usize, end: f64| {
                let t = std::f64::consts::TAU * (k % ROUND) as f64 / ROUND as f64;
                lower::<D>(&(p + a * (end * reach) + (u * t.cos() + w * t.sin()) * *radius))
            };
            let mut triangles = Vec::new();
            for k in 0..ROUND {
                let (a0, a1, b0, b1) = (at(k, -1.0), at(k + 1, -1.0), at(k, 1.0), at(k + 1, 1.0));
                triangles.push(vec![a0, a1, b1]);
                triangles.push(vec![a0, b1, b0]);
            }
            (Kind::Polys, triangles)
        }
        (3, Shape::Mesh { triangles, .. }) => {
            (Kind::Polys, triangles.iter().map(|t| t.to_vec()).collect())
        }
        // A shape the solver refuses in this dimension (checked when the
        // body was added): nothing to draw.
        _ => (Kind::Verts, Vec::new()),
    }
}

/// The surfaces of `bodies` at time `t`, on `grid` (which bounds the
/// unbounded ones), by kind of cell, in the order the `.vtp` writes them.
fn surfaces<const D: usize>(
    bodies: &[RigidBody<D>],
    grid: &Grid<D>,
    t: f64,
) -> [(Kind, Surfaces); 3] {
    let (lo, hi) = (grid.origin(), grid.upper());
    let reach = (hi - lo).norm();
    let mid = (lo + hi) * 0.5;
    let mut by_kind = [Kind::Verts, Kind::Lines, Kind::Polys].map(|k| (k, Surfaces::default()));
    for (b, body) in bodies.iter().enumerate() {
        let pose = body.motion.pose(t);
        let corners = if D == 2 {
            [
                (lo[0], lo[1]),
                (hi[0], lo[1]),
                (hi[0], hi[1]),
                (lo[0], hi[1]),
            ]
            .iter()
            .map(|&(x, y)| pose.to_body(&lower::<D>(&Vector::new([x, y, 0.0]))))
            .collect()
        } else {
            Vec::new()
        };
        let frame = Frame {
            centre: pose.to_body(&mid),
            reach,
            corners,
        };
        let (kind, parts) = cells(&body.surface.shape, &frame);
        let surfaces = &mut by_kind[kind as usize].1;
        for part in &parts {
            surfaces.add(b, &pose, part);
        }
    }
    by_kind
}

/// The outlines of `bodies` at time `t` on `grid`: what [`read_outlines`]
/// reads back from their [`bodies_vtp`], the same numbers, without the file.
pub fn body_outlines<const D: usize>(
    bodies: &[RigidBody<D>],
    grid: &Grid<D>,
    t: f64,
) -> Vec<Outline> {
    surfaces(bodies, grid, t)
        .into_iter()
        .flat_map(|(_, s)| {
            let points = s.points;
            s.cells
                .into_iter()
                .map(move |(b, cell)| (b, cell.iter().map(|&k| points[k]).collect()))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The `.vtp` text of `bodies` at time `t`, on `grid` (which bounds the
/// unbounded surfaces): one piece per kind of cell, the body index as cell
/// data `body`.
pub fn bodies_vtp<const D: usize>(bodies: &[RigidBody<D>], grid: &Grid<D>, t: f64) -> String {
    let by_kind = surfaces(bodies, grid, t);
    // One piece per kind of cell there is, so that each holds one kind.
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n",
    );
    for (kind, surfaces) in by_kind.iter().filter(|(_, s)| !s.cells.is_empty()) {
        let n = surfaces.cells.len();
        let count = |k: Kind| if *kind == k { n } else { 0 };
        s += &format!(
            "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
            surfaces.points.len(),
            count(Kind::Verts),
            count(Kind::Lines),
            count(Kind::Polys)
        );
        s += "      <CellData Scalars=\"body\">\n        <DataArray type=\"Int32\" Name=\"body\" format=\"ascii\">";
        s += &join(surfaces.cells.iter().map(|(b, _)| b.to_string()));
        s += "</DataArray>\n      </CellData>\n      <Points>\n        <DataArray type=\"Float64\" Name=\"position\" NumberOfComponents=\"3\" format=\"ascii\">";
        s += &join(surfaces.points.iter().flatten().map(|&x| {
            let mut t = String::new();
            num(&mut t, x);
            t
        }));
        let tag = match kind {
            Kind::Verts => "Verts",
            Kind::Lines => "Lines",
            Kind::Polys => "Polys",
        };
        s += &format!("</DataArray>\n      </Points>\n      <{tag}>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">");
        s += &join(
            surfaces
                .cells
                .iter()
                .flat_map(|(_, c)| c.iter().map(usize::to_string)),
        );
        s += "</DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">";
        s += &join(surfaces.cells.iter().scan(0, |end, (_, c)| {
            *end += c.len();
            Some(end.to_string())
        }));
        s += &format!("</DataArray>\n      </{tag}>\n    </Piece>\n");
    }
    s += "  </PolyData>\n</VTKFile>\n";
    s
}

fn join(items: impl Iterator<Item = String>) -> String {
    items.collect::<Vec<_>>().join(" ")
}

/// The name of the bodies' ParaView file of output step `step`.
pub fn bodies_vtp_name(step: u64) -> String {
    format!("bodies_{step:08}.vtp")
}

/// One body's outline read back from a `bodies_<step>.vtp`: the body's
/// index and its polyline (or its points, or one triangle), `(x, y, z)`
/// each.
pub type Outline = (usize, Vec<[f64; 3]>);

/// The cells of a `bodies_<step>.vtp` this crate wrote, in file order;
/// `None` for text that is not such a file.
pub fn read_outlines(text: &str) -> Option<Vec<Outline>> {
    let mut out = Vec::new();
    for piece in text.split("<Piece ").skip(1) {
        let array = |name: &str| -> Option<Vec<f64>> {
            let from = piece.find(&format!("Name=\"{name}\""))?;
            let body = &piece[from..];
            let start = body.find('>')? + 1;
            let end = body.find("</DataArray>")?;
            body[start..end]
                .split_ascii_whitespace()
                .map(|v| v.parse().ok())
                .collect()
        };
        let (bodies, xs) = (array("body")?, array("position")?);
        let (links, offsets) = (array("connectivity")?, array("offsets")?);
        let mut from = 0;
        for (&b, &end) in bodies.iter().zip(&offsets) {
            let cell = links.get(from..end as usize)?;
            let points = cell
                .iter()
                .map(|&k| {
                    let k = 3 * k as usize;
                    Some([*xs.get(k)?, *xs.get(k + 1)?, *xs.get(k + 2)?])
                })
                .collect::<Option<Vec<_>>>()?;
            out.push((b as usize, points));
            from = end as usize;
        }
    }
    Some(out)
}
