//! From a scenario to a simulation: every check, every error named.

use super::schema::*;
use crate::ScenarioError;
use granmpm_constitutive::{
    DensitySwitch, LinearElastic, MaterialModel, ModelError, NeoHookean, StressFree,
};
use granmpm_grid::{Grid, GridError};
use granmpm_math::Vector;
use granmpm_solver::{MaterialPoint, MaterialPoints, Simulation, SimulationConfig, SolverError};
use std::path::{Path, PathBuf};

/// A scenario made into a simulation, ready to run.
#[derive(Debug)]
pub struct Setup<const D: usize> {
    /// The simulation at step 0.
    pub simulation: Simulation<D>,
    /// Steps to take.
    pub steps: u64,
    /// Where each point was defined, by id (`points[3]`, `blocks[0] point 12`, ...).
    pub origins: Vec<String>,
}

/// Errors made while checking one scenario file.
struct Ctx<'a> {
    path: &'a Path,
}

impl Ctx<'_> {
    fn key(&self, key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Key {
            path: self.path.to_path_buf(),
            key: key.into(),
            message: message.into(),
        }
    }

    fn point(&self, point: usize, origin: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Point {
            path: self.path.to_path_buf(),
            point,
            origin: origin.to_string(),
            message: message.into(),
        }
    }

    /// A `D`-vector from a list, checked for length and finiteness.
    fn vector<const D: usize>(&self, key: &str, v: &[f64]) -> Result<Vector<D>, ScenarioError> {
        if v.len() != D {
            return Err(self.key(
                key,
                format!(
                    "has {} components; the scenario's dimension is {D}",
                    v.len()
                ),
            ));
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(self.key(
                format!("{key}[{k}]"),
                format!("must be finite, got {}", v[k]),
            ));
        }
        Ok(Vector::new(std::array::from_fn(|k| v[k])))
    }

    fn positive(&self, key: &str, value: f64) -> Result<f64, ScenarioError> {
        if !value.is_finite() {
            Err(self.key(key, format!("must be finite, got {value}")))
        } else if value <= 0.0 {
            Err(self.key(key, format!("must be > 0, got {value}")))
        } else {
            Ok(value)
        }
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

impl Scenario {
    /// Check the scenario and make its simulation in dimension `D` (which
    /// must be the scenario's). `path` names the file in messages; CSV point
    /// files are read relative to it.
    pub fn build<const D: usize>(&self, path: &Path) -> Result<Setup<D>, ScenarioError> {
        let ctx = Ctx { path };
        if self.dimension != D {
            return Err(ctx.key(
                "dimension",
                format!("is {}, but this build was asked for {D}", self.dimension),
            ));
        }
        let dt = ctx.positive("dt", self.dt)?;
        let steps = match (self.steps, self.end_time) {
            (Some(_), Some(_)) => {
                return Err(ctx.key("steps", "give either steps or end_time, not both"))
            }
            (None, None) => return Err(ctx.key("steps", "missing: give steps or end_time")),
            (Some(0), None) => return Err(ctx.key("steps", "must be >= 1")),
            (Some(n), None) => n,
            (None, Some(t)) => {
                let t = ctx.positive("end_time", t)?;
                (t / dt).round().max(1.0) as u64
            }
        };
        let gravity = match &self.gravity {
            Some(g) => ctx.vector::<D>("gravity", g)?,
            None => Vector::zeros(),
        };
        if !(0.0..1.0).contains(&self.local_damping) {
            return Err(ctx.key(
                "local_damping",
                format!("must lie in [0, 1), got {}", self.local_damping),
            ));
        }
        if self.output.every == 0 {
            return Err(ctx.key("output.every", "must be >= 1"));
        }
        let grid = self.grid::<D>(&ctx)?;
        let materials = self.materials::<D>(&ctx)?;
        let (points, origins) = self.points::<D>(&ctx, &grid)?;
        check_overlaps(&ctx, &points, &origins)?;
        let config = SimulationConfig {
            shape_function: self.variant,
            velocity_fields: self.velocity_fields,
            scheme: self.scheme,
            dt,
            gravity,
            allow_dt_above_cfl: self.allow_dt_above_cfl,
            local_damping: self.local_damping,
        };
        let mut simulation = Simulation::new(config, grid.clone(), materials, points)
            .map_err(|e| self.solver_error(&ctx, &origins, e))?;
        self.fix_nodes(&ctx, &grid, &mut simulation)?;
        Ok(Setup {
            simulation,
            steps,
            origins,
        })
    }

    fn grid<const D: usize>(&self, ctx: &Ctx) -> Result<Grid<D>, ScenarioError> {
        let origin = ctx.vector::<D>("grid.origin", &self.grid.origin)?;
        let spacing = ctx.positive("grid.spacing", self.grid.spacing)?;
        if self.grid.cells.len() != D {
            return Err(ctx.key(
                "grid.cells",
                format!(
                    "has {} entries; the scenario's dimension is {D}",
                    self.grid.cells.len()
                ),
            ));
        }
        let cells: [usize; D] = std::array::from_fn(|k| self.grid.cells[k]);
        Grid::new(origin, spacing, cells).map_err(|e| match e {
            GridError::NoCells { axis } => ctx.key(format!("grid.cells[{axis}]"), "must be >= 1"),
            other => ctx.key("grid", other.to_string()),
        })
    }

    fn materials<const D: usize>(&self, ctx: &Ctx) -> Result<Vec<MaterialModel>, ScenarioError> {
        if self.materials.is_empty() {
            return Err(ctx.key("materials", "the scenario defines no material"));
        }
        let mut out = Vec::new();
        for (i, m) in self.materials.iter().enumerate() {
            let key = |k: &str| format!("materials[{i}].{k}");
            if self.materials[..i].iter().any(|o| o.name == m.name) {
                return Err(ctx.key(key("name"), format!("\"{}\" is defined twice", m.name)));
            }
            let model_error = |e: ModelError| match e {
                ModelError::NotFinite { parameter, value } => {
                    ctx.key(key(parameter), format!("must be finite, got {value}"))
                }
                ModelError::NotPositive { parameter, value } => {
                    ctx.key(key(parameter), format!("must be > 0, got {value}"))
                }
                ModelError::PoissonRatio(nu) => ctx.key(
                    key("poisson_ratio"),
                    format!("must lie in (-1, 0.5), got {nu}"),
                ),
            };
            let needs = |k: &str, v: Option<f64>| {
                v.ok_or_else(|| {
                    ctx.key(
                        key(k),
                        format!("missing: model \"{}\" needs it", m.model.name()),
                    )
                })
            };
            let refuse = |k: &str, given: bool| {
                if given {
                    Err(ctx.key(key(k), format!("model \"{}\" takes no {k}", m.model.name())))
                } else {
                    Ok(())
                }
            };
            let poisson = || match (m.poisson_ratio, D) {
                (Some(nu), _) => Ok(nu),
                (None, 1) => Ok(0.0),
                (None, _) => Err(ctx.key(key("poisson_ratio"), format!("missing: needed in {D}D"))),
            };
            let model: MaterialModel = match m.model {
                ModelKind::LinearElastic | ModelKind::NeoHookean => {
                    refuse("critical_density", m.critical_density.is_some())?;
                    refuse("no_tension", m.no_tension.is_some())?;
                    let e = needs("youngs_modulus", m.youngs_modulus)?;
                    if m.model == ModelKind::LinearElastic {
                        LinearElastic::new(e, poisson()?)
                            .map_err(model_error)?
                            .into()
                    } else {
                        NeoHookean::new(e, poisson()?).map_err(model_error)?.into()
                    }
                }
                ModelKind::StressFree => {
                    refuse("youngs_modulus", m.youngs_modulus.is_some())?;
                    refuse("poisson_ratio", m.poisson_ratio.is_some())?;
                    refuse("critical_density", m.critical_density.is_some())?;
                    refuse("no_tension", m.no_tension.is_some())?;
                    StressFree.into()
                }
                ModelKind::DensitySwitch => {
                    let e = needs("youngs_modulus", m.youngs_modulus)?;
                    let rho_c = needs("critical_density", m.critical_density)?;
                    let solid = LinearElastic::new(e, poisson()?).map_err(model_error)?;
                    DensitySwitch::new(rho_c, solid)
                        .map_err(model_error)?
                        .with_no_tension(m.no_tension.unwrap_or(false))
                        .into()
                }
            };
            out.push(model);
        }
        Ok(out)
    }

    fn material_index(&self, ctx: &Ctx, key: &str, name: &str) -> Result<usize, ScenarioError> {
        self.materials
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| {
                let known: Vec<&str> = self.materials.iter().map(|m| m.name.as_str()).collect();
                ctx.key(
                    key,
                    format!(
                        "no material named \"{name}\" (the materials are: {})",
                        known.join(", ")
                    ),
                )
            })
    }

    fn points<const D: usize>(
        &self,
        ctx: &Ctx,
        grid: &Grid<D>,
    ) -> Result<(MaterialPoints<D>, Vec<String>), ScenarioError> {
        let mut points = MaterialPoints::new();
        let mut origins = Vec::new();
        let mut push = |points: &mut MaterialPoints<D>, p: MaterialPoint<D>, origin: String| {
            let id = points.len();
            points.push(p).map_err(|e| match e {
                SolverError::BadPoint {
                    field,
                    requirement,
                    value,
                    ..
                } => {
                    let field = if field == "length" { "size" } else { field };
                    ctx.point(
                        id,
                        &origin,
                        format!("{field} must be {requirement}, got {value}"),
                    )
                }
                other => ctx.point(id, &origin, other.to_string()),
            })?;
            origins.push(origin);
            Ok::<(), ScenarioError>(())
        };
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
            push(&mut points, point, format!("points[{i}]"))?;
        }
        for (i, b) in self.blocks.iter().enumerate() {
            let key = |k: &str| format!("blocks[{i}].{k}");
            let material = self.material_index(ctx, &key("material"), &b.material)?;
            let lower = ctx.vector::<D>(&key("lower"), &b.lower)?;
            let upper = ctx.vector::<D>(&key("upper"), &b.upper)?;
            let velocity = match &b.velocity {
                Some(v) => ctx.vector::<D>(&key("velocity"), v)?,
                None => Vector::zeros(),
            };
            let gradient = match &b.velocity_gradient {
                None => granmpm_math::Tensor::<D>::zeros(),
                Some(rows) => {
                    if rows.len() != D {
                        return Err(ctx.key(
                            key("velocity_gradient"),
                            format!("has {} rows; the scenario's dimension is {D}", rows.len()),
                        ));
                    }
                    let mut t = granmpm_math::Tensor::<D>::zeros();
                    for (r, row) in rows.iter().enumerate() {
                        let v =
                            ctx.vector::<D>(&format!("{}[{r}]", key("velocity_gradient")), row)?;
                        for c in 0..D {
                            t[(r, c)] = v[c];
                        }
                    }
                    t
                }
            };
            if b.points_per_cell.len() != D {
                return Err(ctx.key(
                    key("points_per_cell"),
                    format!(
                        "has {} entries; the scenario's dimension is {D}",
                        b.points_per_cell.len()
                    ),
                ));
            }
            let mut count = [0usize; D];
            let mut sub = Vector::<D>::zeros();
            for a in 0..D {
                if b.points_per_cell[a] == 0 {
                    return Err(ctx.key(format!("{}[{a}]", key("points_per_cell")), "must be >= 1"));
                }
                if upper[a] <= lower[a] {
                    return Err(ctx.key(
                        key("upper"),
                        format!(
                            "must lie above lower along {} ({} <= {})",
                            AXES[a], upper[a], lower[a]
                        ),
                    ));
                }
                sub[a] = grid.spacing() / b.points_per_cell[a] as f64;
                let n = (upper[a] - lower[a]) / sub[a];
                if (n - n.round()).abs() > 1e-6 * n.max(1.0) {
                    return Err(ctx.key(
                        key("upper"),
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
            let total: usize = count.iter().product();
            for k in 0..total {
                let mut r = k;
                let position = Vector::new(std::array::from_fn(|a| {
                    let j = r % count[a];
                    r /= count[a];
                    lower[a] + (j as f64 + 0.5) * sub[a]
                }));
                let point = MaterialPoint {
                    position,
                    lengths: sub,
                    density: b.density,
                    velocity: velocity + gradient.mul_vector(&position),
                    material,
                };
                push(&mut points, point, format!("blocks[{i}] point {k}"))?;
            }
        }
        for (i, c) in self.points_csv.iter().enumerate() {
            let key = |k: &str| format!("points_csv[{i}].{k}");
            let material = self.material_index(ctx, &key("material"), &c.material)?;
            let file = ctx.path.parent().unwrap_or(Path::new(".")).join(&c.file);
            for (line, p) in read_points_csv::<D>(ctx, &key("file"), &file)? {
                let point = MaterialPoint { material, ..p };
                push(&mut points, point, format!("{} line {line}", c.file))?;
            }
        }
        if points.is_empty() {
            return Err(ctx.key(
                "points",
                "the scenario defines no material point (give points, blocks or points_csv)",
            ));
        }
        Ok((points, origins))
    }

    fn fix_nodes<const D: usize>(
        &self,
        ctx: &Ctx,
        grid: &Grid<D>,
        sim: &mut Simulation<D>,
    ) -> Result<(), ScenarioError> {
        for (i, f) in self.fixed.iter().enumerate() {
            let key = |k: &str| format!("fixed[{i}].{k}");
            let mut axes = [true; D];
            if let Some(list) = &f.axes {
                axes = [false; D];
                for name in list {
                    let a = AXES[..D].iter().position(|x| x == name).ok_or_else(|| {
                        ctx.key(
                            key("axes"),
                            format!(
                                "\"{name}\" is not an axis of a {D}D scenario (use {})",
                                AXES[..D].join(", ")
                            ),
                        )
                    })?;
                    axes[a] = true;
                }
            }
            let at_fault = |e: SolverError| ctx.key(format!("fixed[{i}]"), e.to_string());
            match (&f.face, &f.lower, &f.upper) {
                (Some(face), None, None) => {
                    let (a, upper) = parse_face(face, D).ok_or_else(|| {
                        ctx.key(
                            key("face"),
                            format!(
                                "\"{face}\" is not a face of a {D}D grid (use {})",
                                faces(D).join(", ")
                            ),
                        )
                    })?;
                    sim.fix_face(a, upper, axes).map_err(at_fault)?;
                }
                (None, Some(lo), Some(hi)) => {
                    let (lo, hi) = (
                        ctx.vector::<D>(&key("lower"), lo)?,
                        ctx.vector::<D>(&key("upper"), hi)?,
                    );
                    let tol = 1e-9 * grid.spacing();
                    let nodes: Vec<usize> = (0..grid.node_count())
                        .filter(|&n| {
                            let x = grid.node_position(n);
                            (0..D).all(|a| x[a] >= lo[a] - tol && x[a] <= hi[a] + tol)
                        })
                        .collect();
                    if nodes.is_empty() {
                        return Err(ctx.key(format!("fixed[{i}]"), "selects no grid node"));
                    }
                    for n in nodes {
                        sim.fix_node(n, axes).map_err(at_fault)?;
                    }
                }
                _ => {
                    return Err(ctx.key(
                        format!("fixed[{i}]"),
                        "give either face, or lower and upper",
                    ))
                }
            }
        }
        Ok(())
    }

    /// A solver error at set-up, as a scenario error naming the key or the point.
    fn solver_error(&self, ctx: &Ctx, origins: &[String], e: SolverError) -> ScenarioError {
        let origin = |p: usize| origins.get(p).cloned().unwrap_or_default();
        match e {
            SolverError::PointLeftGrid { point, cause, .. } => ctx.point(point, &origin(point), format!("outside the grid: {cause}")),
            SolverError::DtAboveCfl { dt, limit } => ctx.key(
                "dt",
                format!("{dt} exceeds the CFL limit h / c = {limit:.6e} s (set allow_dt_above_cfl = true to override)"),
            ),
            SolverError::NoCriticalDensity { material } => ctx.key(
                format!("materials[{material}].model"),
                format!(
                    "velocity fields are on, and material \"{}\" has no critical density: use model = \"density-switch\" or velocity_fields = false",
                    self.materials[material].name
                ),
            ),
            SolverError::Unsupported(what) => ctx.key("variant", format!("not implemented: {what}")),
            other => ctx.key("scenario", other.to_string()),
        }
    }
}

fn faces(d: usize) -> Vec<String> {
    AXES[..d]
        .iter()
        .flat_map(|a| [format!("{a}-"), format!("{a}+")])
        .collect()
}

fn parse_face(face: &str, d: usize) -> Option<(usize, bool)> {
    let (axis, sign) = face.split_at(face.len().checked_sub(1)?);
    let a = AXES[..d].iter().position(|x| *x == axis)?;
    match sign {
        "-" => Some((a, false)),
        "+" => Some((a, true)),
        _ => None,
    }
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

/// Particle domains that overlap with positive measure (beyond round-off of
/// the block fill) cannot be meant: an error naming both points.
fn check_overlaps<const D: usize>(
    ctx: &Ctx,
    points: &MaterialPoints<D>,
    origins: &[String],
) -> Result<(), ScenarioError> {
    let n = points.len();
    let half = |p: usize| points.domain(p).diagonal();
    let lo = |p: usize, a: usize| points.position(p)[a] - half(p)[a];
    let hi = |p: usize, a: usize| points.position(p)[a] + half(p)[a];
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| lo(a, 0).total_cmp(&lo(b, 0)));
    let mut active: Vec<usize> = Vec::new();
    for &j in &order {
        active.retain(|&a| hi(a, 0) > lo(j, 0));
        for &a in &active {
            let overlap = (0..D).all(|k| {
                let tol = 1e-9 * (half(a)[k].min(half(j)[k]));
                hi(a, k).min(hi(j, k)) - lo(a, k).max(lo(j, k)) > tol
            });
            if overlap {
                let (p, q) = (a.min(j), a.max(j));
                return Err(ctx.point(
                    q,
                    &origins[q],
                    format!(
                        "its particle domain overlaps that of material point {p} ({})",
                        origins[p]
                    ),
                ));
            }
        }
        active.push(j);
    }
    Ok(())
}
