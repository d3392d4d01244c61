//! The material points of a scenario: one by one, blocks, disks, spheres,
//! polygons and CSV files, with their initial velocities; and the check
//! that no two particle domains overlap.

use super::build::{Ctx, AXES};
use super::schema::*;
use crate::ScenarioError;
use granmpm_connectivity::{Bounds, BroadPhase};
use granmpm_grid::Grid;
use granmpm_math::{Tensor, Vector};
use granmpm_solver::{MaterialPoint, MaterialPoints, SolverError};
use std::path::PathBuf;

/// The keys every filled body shares, whatever its shape.
struct BodyKeys<'a> {
    material: &'a str,
    points_per_cell: &'a [usize],
    velocity: &'a Option<Vec<f64>>,
    velocity_gradient: &'a Option<Vec<Vec<f64>>>,
    angular_velocity: &'a Option<AngularVelocity>,
    rotation_centre: &'a Option<Vec<f64>>,
}

macro_rules! body_keys {
    ($spec:expr) => {
        BodyKeys {
            material: &$spec.material,
            points_per_cell: &$spec.points_per_cell,
            velocity: &$spec.velocity,
            velocity_gradient: &$spec.velocity_gradient,
            angular_velocity: &$spec.angular_velocity,
            rotation_centre: &$spec.rotation_centre,
        }
    };
}

/// The initial velocity of a body: `v0 + G x`, plus `W (x - c)` for a spin
/// `omega` (`W` its skew tensor, `W r = omega x r`).
struct Motion<const D: usize> {
    velocity: Vector<D>,
    gradient: Tensor<D>,
    spin: Option<(Tensor<D>, Vector<D>)>,
}

impl<const D: usize> Motion<D> {
    fn at(&self, x: &Vector<D>) -> Vector<D> {
        let v = self.velocity + self.gradient.mul_vector(x);
        match &self.spin {
            Some((w, c)) => v + w.mul_vector(&(*x - *c)),
            None => v,
        }
    }

    /// The gradient of that velocity, `G + W`.
    fn gradient(&self) -> Tensor<D> {
        match &self.spin {
            Some((w, _)) => self.gradient + *w,
            None => self.gradient,
        }
    }
}

/// Sub-cell centres `anchor + (first + j + 1/2) sub`, `j_a = 0..count[a]`,
/// first axis fastest.
struct Lattice<const D: usize> {
    anchor: Vector<D>,
    first: [i64; D],
    sub: Vector<D>,
    count: [usize; D],
}

impl<const D: usize> Lattice<D> {
    fn total(&self) -> usize {
        self.count.iter().product()
    }

    fn centre(&self, k: usize) -> Vector<D> {
        let mut r = k;
        Vector::new(std::array::from_fn(|a| {
            let j = r % self.count[a];
            r /= self.count[a];
            self.anchor[a] + ((self.first[a] + j as i64) as f64 + 0.5) * self.sub[a]
        }))
    }

    /// The grid-aligned lattice (anchored at the grid's origin) over the
    /// sub-cells whose centres lie in `[lower, upper]`; an error for `label`
    /// when that is more sub-cells along an axis than can be counted.
    fn of_grid(
        ctx: &Ctx,
        label: &str,
        grid: &Grid<D>,
        sub: Vector<D>,
        lower: Vector<D>,
        upper: Vector<D>,
    ) -> Result<Self, ScenarioError> {
        let origin = grid.origin();
        let mut first = [0i64; D];
        let mut count = [0usize; D];
        for a in 0..D {
            let lo = ((lower[a] - origin[a]) / sub[a] - 0.5).ceil();
            let hi = ((upper[a] - origin[a]) / sub[a] - 0.5).floor();
            let countable = lo.abs() < 2f64.powi(52) && hi.abs() < 2f64.powi(52);
            if !countable || hi - lo > u32::MAX as f64 {
                return Err(ctx.key(
                    label,
                    format!(
                        "spans {:.3e} sub-cells along {}: too many",
                        hi - lo,
                        AXES[a]
                    ),
                ));
            }
            first[a] = lo as i64;
            count[a] = if hi >= lo { (hi - lo) as usize + 1 } else { 0 };
        }
        Ok(Self {
            anchor: origin,
            first,
            sub,
            count,
        })
    }
}

/// A polygon's signed area and centroid (the shoelace formulas).
fn area_and_centroid(v: &[Vector<2>]) -> (f64, Vector<2>) {
    let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..v.len() {
        let (p, q) = (v[i], v[(i + 1) % v.len()]);
        let cross = p[0] * q[1] - q[0] * p[1];
        area += cross;
        cx += (p[0] + q[0]) * cross;
        cy += (p[1] + q[1]) * cross;
    }
    let area = 0.5 * area;
    (area, Vector::new([cx / (6.0 * area), cy / (6.0 * area)]))
}

/// Whether the closed segments `p1 p2` and `q1 q2` meet.
fn segments_meet(p1: Vector<2>, p2: Vector<2>, q1: Vector<2>, q2: Vector<2>) -> bool {
    let orient = |a: Vector<2>, b: Vector<2>, c: Vector<2>| {
        ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).signum()
    };
    let on = |a: Vector<2>, b: Vector<2>, c: Vector<2>| {
        c[0] >= a[0].min(b[0])
            && c[0] <= a[0].max(b[0])
            && c[1] >= a[1].min(b[1])
            && c[1] <= a[1].max(b[1])
    };
    let (d1, d2) = (orient(q1, q2, p1), orient(q1, q2, p2));
    let (d3, d4) = (orient(p1, p2, q1), orient(p1, p2, q2));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    (d1 == 0.0 && on(q1, q2, p1))
        || (d2 == 0.0 && on(q1, q2, p2))
        || (d3 == 0.0 && on(p1, p2, q1))
        || (d4 == 0.0 && on(p1, p2, q2))
}

/// Whether `x` lies inside the polygon `v`, by the even-odd rule (a ray
/// along +x; each edge counts for the half-open range of its y).
fn inside_polygon(v: &[Vector<2>], x: &Vector<2>) -> bool {
    let mut inside = false;
    for i in 0..v.len() {
        let (p, q) = (v[i], v[(i + 1) % v.len()]);
        if (p[1] > x[1]) != (q[1] > x[1]) {
            let at = p[0] + (x[1] - p[1]) / (q[1] - p[1]) * (q[0] - p[0]);
            if x[0] < at {
                inside = !inside;
            }
        }
    }
    inside
}

/// The points being made, with where each was defined; with `affine`, the
/// filled bodies' velocity gradients as the points' affine velocities.
struct Maker<'c, 'p, const D: usize> {
    ctx: &'c Ctx<'p>,
    points: MaterialPoints<D>,
    origins: Vec<String>,
    affine: bool,
    /// Keep only the points of ids `r, r + n, ...` (`Some((r, n))`): a
    /// share of a run over ranks; the others are checked and dropped.
    share: Option<(u64, u64)>,
    /// The global id of the next point.
    next: u64,
    /// The global ids of the points kept, with a share.
    ids: Vec<u64>,
    /// Where the points dropped are checked.
    scratch: MaterialPoints<D>,
}

impl<const D: usize> Maker<'_, '_, D> {
    /// Make the next point (checked, whether it is kept or not): its index
    /// among those kept, if it is.
    fn push(
        &mut self,
        p: MaterialPoint<D>,
        origin: String,
    ) -> Result<Option<usize>, ScenarioError> {
        let id = self.next as usize;
        self.next += 1;
        let kept = self.share.is_none_or(|(r, n)| id as u64 % n == r);
        let store = if kept {
            &mut self.points
        } else {
            self.scratch.clear();
            &mut self.scratch
        };
        store.push(p).map_err(|e| match e {
            SolverError::BadPoint {
                field,
                requirement,
                value,
                ..
            } => {
                let field = if field == "length" { "size" } else { field };
                self.ctx.point(
                    id,
                    &origin,
                    format!(
                        "{field} must be {requirement}, got {}",
                        granmpm_math::Number(value)
                    ),
                )
            }
            other => self.ctx.point(id, &origin, other.to_string()),
        })?;
        if !kept {
            return Ok(None);
        }
        if self.share.is_some() {
            self.ids.push(id as u64);
        }
        self.origins.push(origin);
        Ok(Some(self.points.len() - 1))
    }

    /// A point on every sub-cell of the body's lattice that it holds.
    /// Returns how many were made.
    fn fill(&mut self, body: &Body<D>) -> Result<usize, ScenarioError> {
        let mut made = 0;
        let gradient = body.motion.gradient();
        for k in 0..body.lattice.total() {
            let position = body.lattice.centre(k);
            if !body.holds(&position) {
                continue;
            }
            let point = MaterialPoint {
                position,
                lengths: body.lattice.sub,
                density: body.density,
                velocity: body.motion.at(&position),
                material: body.material,
            };
            let kept = self.push(point, format!("{} point {made}", body.label))?;
            if let Some(k) = kept.filter(|_| self.affine && gradient != Tensor::zeros()) {
                // What APIC starts from.
                let id = self.next as usize - 1;
                self.points
                    .set_initial_affine_velocity(k, gradient)
                    .map_err(|e| self.ctx.point(id, &self.origins[k], e.to_string()))?;
            }
            made += 1;
        }
        Ok(made)
    }
}

/// What a filled body is, for the test of which sub-cells it holds.
enum Shape<const D: usize> {
    /// A block: every sub-cell of its lattice.
    Block,
    /// A disk or sphere: the sub-cell centres strictly inside.
    Ball { centre: Vector<D>, radius2: f64 },
    /// A polygon (2D): the sub-cell centres inside by the even-odd rule.
    Polygon(Vec<Vector<2>>),
}

/// A filled body, checked, before any point of it is made.
struct Body<const D: usize> {
    label: String,
    material: usize,
    density: f64,
    motion: Motion<D>,
    lattice: Lattice<D>,
    shape: Shape<D>,
}

impl<const D: usize> Body<D> {
    fn holds(&self, x: &Vector<D>) -> bool {
        match &self.shape {
            Shape::Block => true,
            Shape::Ball { centre, radius2 } => {
                let d = *x - *centre;
                d.dot(&d) < *radius2
            }
            Shape::Polygon(v) => inside_polygon(v, &Vector::new([x[0], x[1]])),
        }
    }

    /// At most this many points (the sub-cells of its lattice).
    fn most(&self) -> u128 {
        self.lattice.count.iter().map(|&c| c as u128).product()
    }
}

/// The material points a scenario defines, checked and counted before any
/// is made, so that their memory can be sized first.
pub(super) struct PointPlan<const D: usize> {
    single: Vec<(MaterialPoint<D>, String)>,
    bodies: Vec<Body<D>>,
    csv: Vec<(MaterialPoint<D>, String)>,
}

impl<const D: usize> PointPlan<D> {
    /// At most this many points.
    pub(super) fn most(&self) -> u128 {
        self.single.len() as u128
            + self.csv.len() as u128
            + self.bodies.iter().map(Body::most).sum::<u128>()
    }

    /// The widest particle domain along any axis (m).
    pub(super) fn widest(&self) -> f64 {
        let single = self
            .single
            .iter()
            .chain(&self.csv)
            .map(|(p, _)| p.lengths.max_abs());
        let bodies = self.bodies.iter().map(|b| b.lattice.sub.max_abs());
        single.chain(bodies).fold(0.0, f64::max)
    }

    /// Make the points, in the order: `points`, `blocks`, `disks`,
    /// `spheres`, `polygons`, `points_csv`; and where each was defined. No
    /// two particle domains may overlap (modulo the periods of `grid`).
    /// With `affine` (APIC), each filled body's points start from the
    /// gradient of the velocity it gives them. With `share` `Some((r, n))`,
    /// only the points of ids `r, r + n, ...` are kept (every point is
    /// checked), with their ids, and the overlaps are not tested: the pair
    /// one process names may lie in two shares, and a run over ranks finds
    /// it where its points meet ([`first_overlap`]).
    pub(super) fn make(
        self,
        ctx: &Ctx,
        grid: &Grid<D>,
        affine: bool,
        share: Option<(u64, u64)>,
    ) -> Result<(MaterialPoints<D>, Vec<String>, Vec<u64>), ScenarioError> {
        // The bodies' counts are upper bounds (their lattices' boxes).
        let most = self.most();
        let most = match share {
            Some((_, n)) => most.div_ceil(u128::from(n.max(1))),
            None => most,
        };
        let most = usize::try_from(most).unwrap_or(usize::MAX);
        let mut origins = Vec::new();
        let room = MaterialPoints::try_with_capacity(most).and_then(|points| {
            origins
                .try_reserve_exact(most)
                .map(|()| points)
                .map_err(|_| SolverError::OutOfMemory {
                    what: "material points' origins",
                    bytes: (most as u64).saturating_mul(std::mem::size_of::<String>() as u64),
                })
        });
        let points = room.map_err(|e| ScenarioError::OutOfMemory {
            path: ctx.path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut maker = Maker {
            ctx,
            points,
            origins,
            affine,
            share,
            next: 0,
            ids: Vec::new(),
            scratch: MaterialPoints::new(),
        };
        for (p, origin) in self.single {
            maker.push(p, origin)?;
        }
        for body in &self.bodies {
            let made = maker.fill(body)?;
            if made == 0 {
                let key = match body.shape {
                    Shape::Polygon(_) => format!("{}.vertices", body.label),
                    _ => format!("{}.radius", body.label),
                };
                return Err(ctx.key(
                    key,
                    "encloses no sub-cell centre: make it larger or use more points per cell",
                ));
            }
        }
        for (p, origin) in self.csv {
            maker.push(p, origin)?;
        }
        if maker.next == 0 {
            return Err(ctx.key(
                "points",
                "the scenario defines no material point (give points, blocks, disks, spheres, polygons or points_csv)",
            ));
        }
        if let Some((q, p)) = first_overlap(&maker.points, grid).filter(|_| share.is_none()) {
            return Err(overlap_error(
                ctx,
                (q, &maker.origins[q]),
                (p, &maker.origins[p]),
            ));
        }
        Ok((maker.points, maker.origins, maker.ids))
    }
}

impl Scenario {
    /// Check every point and body of the scenario and count them, making none.
    pub(super) fn plan_points<const D: usize>(
        &self,
        ctx: &Ctx,
        grid: &Grid<D>,
    ) -> Result<PointPlan<D>, ScenarioError> {
        let mut single = Vec::new();
        for (i, p) in self.points.iter().enumerate() {
            let key = |k: &str| format!("points[{i}].{k}");
            let material = self.material_index(ctx, &key("material"), &p.material)?;
            let point = MaterialPoint {
                position: ctx.vector::<D>(&key("centre"), &p.centre)?,
                lengths: ctx.vector::<D>(&key("size"), &p.size)?,
                density: p.density,
                velocity: match &p.velocity {
                    Some(v) => ctx.vector::<D>(&key("velocity"), v)?,
                    None => Vector::zeros(),
                },
                material,
            };
            single.push((point, format!("points[{i}]")));
        }
        let mut bodies = Vec::new();
        for (i, b) in self.blocks.iter().enumerate() {
            let label = format!("blocks[{i}]");
            let lower = ctx.vector::<D>(&format!("{label}.lower"), &b.lower)?;
            let upper = ctx.vector::<D>(&format!("{label}.upper"), &b.upper)?;
            let centre = (lower + upper) * 0.5;
            let (material, sub, motion) = self.body(ctx, &label, &body_keys!(b), grid, centre)?;
            let mut count = [0usize; D];
            for a in 0..D {
                if upper[a] <= lower[a] {
                    return Err(ctx.key(
                        format!("{label}.upper"),
                        format!(
                            "must lie above lower along {} ({} <= {})",
                            AXES[a], upper[a], lower[a]
                        ),
                    ));
                }
                let n = (upper[a] - lower[a]) / sub[a];
                if !n.is_finite() || n > u32::MAX as f64 {
                    return Err(ctx.key(
                        format!("{label}.upper"),
                        format!("holds {n:.3e} sub-cells along {}: too many", AXES[a]),
                    ));
                }
                if (n - n.round()).abs() > 1e-6 * n.max(1.0) {
                    return Err(ctx.key(
                        format!("{label}.upper"),
                        format!(
                            "the extent {} along {} is not a whole number of sub-cells of {} (grid spacing / points per cell)",
                            upper[a] - lower[a],
                            AXES[a],
                            sub[a]
                        ),
                    ));
                }
                count[a] = n.round() as usize;
            }
            bodies.push(Body {
                label,
                material,
                density: b.density,
                motion,
                lattice: Lattice {
                    anchor: lower,
                    first: [0; D],
                    sub,
                    count,
                },
                shape: Shape::Block,
            });
        }
        for (table, balls, dimension) in [("disks", &self.disks, 2), ("spheres", &self.spheres, 3)]
        {
            for (i, b) in balls.iter().enumerate() {
                let label = format!("{table}[{i}]");
                if D != dimension {
                    return Err(ctx.key(
                        label,
                        format!(
                            "{table} are {dimension}D; the scenario's dimension is {D}{}",
                            match D {
                                2 => " (use [[disks]])",
                                3 => " (use [[spheres]])",
                                _ => " (use [[blocks]])",
                            }
                        ),
                    ));
                }
                let centre = ctx.vector::<D>(&format!("{label}.centre"), &b.centre)?;
                let radius = ctx.positive(&format!("{label}.radius"), b.radius)?;
                let (material, sub, motion) =
                    self.body(ctx, &label, &body_keys!(b), grid, centre)?;
                let reach = Vector::splat(radius);
                let lattice =
                    Lattice::of_grid(ctx, &label, grid, sub, centre - reach, centre + reach)?;
                bodies.push(Body {
                    label,
                    material,
                    density: b.density,
                    motion,
                    lattice,
                    shape: Shape::Ball {
                        centre,
                        radius2: radius * radius,
                    },
                });
            }
        }
        for (i, p) in self.polygons.iter().enumerate() {
            let label = format!("polygons[{i}]");
            if D != 2 {
                return Err(ctx.key(
                    label,
                    format!("polygons are 2D; the scenario's dimension is {D}"),
                ));
            }
            let vertices = polygon(ctx, &label, &p.vertices)?;
            let (_, centroid) = area_and_centroid(&vertices);
            let centre = Vector::new(std::array::from_fn(|a| centroid[a]));
            let (material, sub, motion) = self.body(ctx, &label, &body_keys!(p), grid, centre)?;
            let lower = Vector::new(std::array::from_fn(|a| {
                vertices.iter().fold(f64::INFINITY, |m, v| m.min(v[a]))
            }));
            let upper = Vector::new(std::array::from_fn(|a| {
                vertices.iter().fold(f64::NEG_INFINITY, |m, v| m.max(v[a]))
            }));
            let lattice = Lattice::of_grid(ctx, &label, grid, sub, lower, upper)?;
            bodies.push(Body {
                label,
                material,
                density: p.density,
                motion,
                lattice,
                shape: Shape::Polygon(vertices),
            });
        }
        let mut csv = Vec::new();
        for (i, c) in self.points_csv.iter().enumerate() {
            let key = |k: &str| format!("points_csv[{i}].{k}");
            let material = self.material_index(ctx, &key("material"), &c.material)?;
            let file = ctx.beside(&c.file);
            for (line, p) in read_points_csv::<D>(ctx, &key("file"), &file)? {
                csv.push((
                    MaterialPoint { material, ..p },
                    format!("{} line {line}", c.file),
                ));
            }
        }
        Ok(PointPlan {
            single,
            bodies,
            csv,
        })
    }

    /// The keys every body shares: its material, its sub-cell size
    /// `h / points_per_cell` and its initial velocity (a spin about
    /// `rotation_centre`, or about `centre` when that is absent).
    fn body<const D: usize>(
        &self,
        ctx: &Ctx,
        label: &str,
        keys: &BodyKeys,
        grid: &Grid<D>,
        centre: Vector<D>,
    ) -> Result<(usize, Vector<D>, Motion<D>), ScenarioError> {
        let key = |k: &str| format!("{label}.{k}");
        let material = self.material_index(ctx, &key("material"), keys.material)?;
        if keys.points_per_cell.len() != D {
            return Err(ctx.key(
                key("points_per_cell"),
                format!(
                    "has {} entries; the scenario's dimension is {D}",
                    keys.points_per_cell.len()
                ),
            ));
        }
        let mut sub = Vector::<D>::zeros();
        for a in 0..D {
            if keys.points_per_cell[a] == 0 {
                return Err(ctx.key(format!("{}[{a}]", key("points_per_cell")), "must be >= 1"));
            }
            sub[a] = grid.spacing() / keys.points_per_cell[a] as f64;
        }
        let velocity = match keys.velocity {
            Some(v) => ctx.vector::<D>(&key("velocity"), v)?,
            None => Vector::zeros(),
        };
        let gradient = match keys.velocity_gradient {
            None => Tensor::<D>::zeros(),
            Some(rows) => {
                if rows.len() != D {
                    return Err(ctx.key(
                        key("velocity_gradient"),
                        format!("has {} rows; the scenario's dimension is {D}", rows.len()),
                    ));
                }
                let mut t = Tensor::<D>::zeros();
                for (r, row) in rows.iter().enumerate() {
                    let v = ctx.vector::<D>(&format!("{}[{r}]", key("velocity_gradient")), row)?;
                    for c in 0..D {
                        t[(r, c)] = v[c];
                    }
                }
                t
            }
        };
        let spin = match keys.angular_velocity {
            None => {
                if keys.rotation_centre.is_some() {
                    return Err(ctx.key(key("rotation_centre"), "given without angular_velocity"));
                }
                None
            }
            Some(omega) => {
                let w = spin_tensor::<D>(ctx, &key("angular_velocity"), omega)?;
                let c = match keys.rotation_centre {
                    Some(c) => ctx.vector::<D>(&key("rotation_centre"), c)?,
                    None => centre,
                };
                Some((w, c))
            }
        };
        Ok((
            material,
            sub,
            Motion {
                velocity,
                gradient,
                spin,
            },
        ))
    }
}

/// The skew tensor `W` of an angular velocity, `W r = omega x r`.
fn spin_tensor<const D: usize>(
    ctx: &Ctx,
    key: &str,
    omega: &AngularVelocity,
) -> Result<Tensor<D>, ScenarioError> {
    let finite = |w: f64, k: &str| {
        if w.is_finite() {
            Ok(w)
        } else {
            Err(ctx.key(
                k,
                format!("must be finite, got {}", granmpm_math::Number(w)),
            ))
        }
    };
    let mut t = Tensor::<D>::zeros();
    match (D, omega) {
        (2, AngularVelocity::AboutZ(w)) => {
            let w = finite(*w, key)?;
            t[(0, 1)] = -w;
            t[(1, 0)] = w;
        }
        (3, AngularVelocity::Vector(v)) => {
            let w = ctx.vector::<3>(key, v)?;
            t[(0, 1)] = -w[2];
            t[(1, 0)] = w[2];
            t[(0, 2)] = w[1];
            t[(2, 0)] = -w[1];
            t[(1, 2)] = -w[0];
            t[(2, 1)] = w[0];
        }
        (2, AngularVelocity::Vector(_)) => {
            return Err(ctx.key(key, "in 2D the spin is about z: give a number (rad/s)"))
        }
        (3, AngularVelocity::AboutZ(_)) => {
            return Err(ctx.key(key, "in 3D give the spin as [wx, wy, wz] (rad/s)"))
        }
        _ => return Err(ctx.key(key, "a 1D scenario has no rotation")),
    }
    Ok(t)
}

/// The vertices of a polygon, checked: at least 3, of 2 finite components,
/// enclosing an area, no two edges crossing.
fn polygon(ctx: &Ctx, label: &str, vertices: &[Vec<f64>]) -> Result<Vec<Vector<2>>, ScenarioError> {
    let key = format!("{label}.vertices");
    if vertices.len() < 3 {
        return Err(ctx.key(
            key,
            format!("has {} corners; a polygon needs at least 3", vertices.len()),
        ));
    }
    let v = vertices
        .iter()
        .enumerate()
        .map(|(k, x)| ctx.vector::<2>(&format!("{key}[{k}]"), x))
        .collect::<Result<Vec<_>, _>>()?;
    let (area, _) = area_and_centroid(&v);
    if area == 0.0 || area.is_nan() {
        return Err(ctx.key(key, "enclose no area"));
    }
    let n = v.len();
    for i in 0..n {
        for j in i + 1..n {
            // Neighbouring edges share a corner; every other pair must not meet.
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            if segments_meet(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]) {
                return Err(ctx.key(
                    key,
                    format!("edges {i} and {j} meet: the polygon must be simple (no edge crossing another)"),
                ));
            }
        }
    }
    Ok(v)
}

/// Read `x[,y,z],size_x[..],density[,vx..]` rows; the line number of each.
fn read_points_csv<const D: usize>(
    ctx: &Ctx,
    key: &str,
    file: &PathBuf,
) -> Result<Vec<(usize, MaterialPoint<D>)>, ScenarioError> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| ctx.key(key, format!("cannot read {}: {e}", file.display())))?;
    let mut lines = text.lines().enumerate();
    let names: Vec<String> = AXES[..D]
        .iter()
        .map(|a| a.to_string())
        .chain(AXES[..D].iter().map(|a| format!("size_{a}")))
        .chain(["density".to_string()])
        .chain(AXES[..D].iter().map(|a| format!("v{a}")))
        .collect();
    let header: Vec<&str> = match lines.next() {
        Some((_, h)) => h.split(',').map(str::trim).collect(),
        None => return Err(ctx.key(key, format!("{} is empty", file.display()))),
    };
    let with_velocity = header.len() == names.len();
    let expected = if with_velocity {
        &names[..]
    } else {
        &names[..2 * D + 1]
    };
    if header != expected {
        return Err(ctx.key(
            key,
            format!(
                "{}: the header must be `{}` (velocities optional), got `{}`",
                file.display(),
                names.join(","),
                header.join(",")
            ),
        ));
    }
    let mut out = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let line_no = i + 1;
        let values: Result<Vec<f64>, _> =
            line.split(',').map(|v| v.trim().parse::<f64>()).collect();
        let values =
            values.map_err(|e| ctx.key(key, format!("{} line {line_no}: {e}", file.display())))?;
        if values.len() != expected.len() {
            return Err(ctx.key(
                key,
                format!(
                    "{} line {line_no}: {} values, the header has {}",
                    file.display(),
                    values.len(),
                    expected.len()
                ),
            ));
        }
        let v = |k: usize| Vector::<D>::new(std::array::from_fn(|a| values[k + a]));
        out.push((
            line_no,
            MaterialPoint {
                position: v(0),
                lengths: v(D),
                density: values[2 * D],
                velocity: if with_velocity {
                    v(2 * D + 1)
                } else {
                    Vector::zeros()
                },
                material: 0,
            },
        ));
    }
    Ok(out)
}

/// The error for point `q` whose particle domain overlaps that of the
/// earlier point `p` (each with where it was defined).
pub(super) fn overlap_error(
    ctx: &Ctx,
    (q, origin_q): (usize, &str),
    (p, origin_p): (usize, &str),
) -> ScenarioError {
    ctx.point(
        q,
        origin_q,
        format!("its particle domain overlaps that of material point {p} ({origin_p})"),
    )
}

/// Particle domains that overlap with positive measure (beyond round-off of
/// the lattice fill, and of the coordinates themselves) cannot be meant: the
/// lowest-numbered point of `points` that overlaps an earlier one, and the
/// earliest of those, `(later, earlier)`, if any (a set-up refuses them).
/// The pairs come from the connectivity crate's broad phase, at a cost
/// linear in the points. Along a periodic axis of `grid` the test is made
/// modulo the period: each domain with its centre brought into the period,
/// and an image shifted by a period for each seam it crosses, so that two
/// points overlapping across the seam, or coinciding a period apart, are
/// found as in mid-grid.
pub fn first_overlap<const D: usize>(
    points: &MaterialPoints<D>,
    grid: &Grid<D>,
) -> Option<(usize, usize)> {
    let n = points.len();
    let half = |p: usize| points.domain(p).diagonal();
    let centre = |p: usize| {
        let mut x = points.position(p);
        grid.wrap_position(&mut x);
        x
    };
    // Every domain, and its images across the seams it crosses.
    let mut bounds: Vec<Bounds<D>> = Vec::with_capacity(n);
    let mut owner: Vec<usize> = Vec::with_capacity(n);
    for p in 0..n {
        let (x, r) = (centre(p), half(p));
        let mut shifts = vec![Vector::<D>::zeros()];
        for a in 0..D {
            let Some(period) = grid.period(a) else {
                continue;
            };
            let lower = grid.origin()[a];
            let mut across = Vec::new();
            if x[a] - r[a] < lower {
                across.push(period);
            }
            if x[a] + r[a] > lower + period {
                across.push(-period);
            }
            let before = shifts.clone();
            for shift in across {
                shifts.extend(before.iter().map(|s| {
                    let mut s = *s;
                    s[a] = shift;
                    s
                }));
            }
        }
        for s in shifts {
            bounds.push(Bounds {
                lower: x + s - r,
                upper: x + s + r,
            });
            owner.push(p);
        }
    }
    let mut first: Option<(usize, usize)> = None;
    BroadPhase::new().for_each_pair(&bounds, |i: usize, j: usize| {
        let (a, b) = (owner[i].min(owner[j]), owner[i].max(owner[j]));
        if a == b {
            return;
        }
        let overlap = (0..D).all(|k| {
            let scale = centre(a)[k].abs().max(centre(b)[k].abs());
            let tol = 1e-9 * half(a)[k].min(half(b)[k]) + 8.0 * f64::EPSILON * scale;
            bounds[i].upper[k].min(bounds[j].upper[k]) - bounds[i].lower[k].max(bounds[j].lower[k])
                > tol
        });
        if overlap && first.is_none_or(|(q, p)| (b, a) < (q, p)) {
            first = Some((b, a));
        }
    });
    first
}
