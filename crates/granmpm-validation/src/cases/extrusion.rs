//! 1D problems laid along each axis of a 2D and a 3D grid, one layer of
//! points across: the 2D and 3D code must reproduce the 1D runs.

use super::{build, regrid, scenario, stopped};
use crate::paper::{scenario_dir, RunError};
use crate::{Case, CaseResult, Check, Context, Kind};
use granmpm_grid::ShapeFunction;
use granmpm_io::{FixedSpec, Scenario};
use granmpm_math::Vector;
use granmpm_solver::Simulation;
use std::f64::consts::PI;

/// The case.
pub const CASE: Case = Case {
    name: "extrusion",
    title: "1D problems laid along x, y and z of 2D and 3D grids reproduce the 1D runs",
    about: "The vibrating bar (`vibrating-bar.toml` on 32 cells, v0 = 0.1, two periods) and the paper's experiment 1 \
without fields (`paper/experiment-1.toml`, 2000 steps), each laid along every axis of a 2D and a 3D grid: one \
cell and one layer of points across, each point as wide as the cell, Poisson's ratio 0 and the lateral faces \
fixed in their normal direction. The D-dimensional code then solves the 1D equations: with nu = 0 plane \
strain and 3D Hooke give sigma_xx = E eps_xx, the lateral nodal momenta are held at zero, and the weights \
across are exact binary fractions. Asserted, every variant, every step and point: the axial displacement, \
velocity and stress equal the 1D run's to 1e-12 of the run's largest value of each (the 2D/3D masses and \
volumes carry the cross-section, a rounding of relative 1e-16 per step), and the lateral velocity stays \
exactly zero. The 2D and 3D runs take the generic code, which the 1D runs skip (the GIMP supports' direct 1D \
path): this case ties the two together.",
    dimensions: &[1, 2, 3],
    run,
};

/// Lay a 1D scenario along axis `axis` of a `D`-dimensional grid: one cell
/// of the 1D spacing across, every point a cell wide, nu = 0, and the
/// lateral faces fixed in their normal direction.
pub(crate) fn extrude<const D: usize>(one: &Scenario, axis: usize) -> Scenario {
    const AXES: [&str; 3] = ["x", "y", "z"];
    let h = one.grid.spacing;
    let spread = |along: f64, across: f64| -> Vec<f64> {
        (0..D)
            .map(|k| if k == axis { along } else { across })
            .collect()
    };
    let mut s = one.clone();
    s.dimension = D;
    s.grid.origin = spread(one.grid.origin[0], 0.0);
    s.grid.cells = (0..D)
        .map(|k| if k == axis { one.grid.cells[0] } else { 1 })
        .collect();
    s.gravity = one.gravity.as_ref().map(|g| spread(g[0], 0.0));
    for m in &mut s.materials {
        if let Some((_, nu)) = m.model.elastic_mut() {
            *nu = Some(0.0);
        }
    }
    for p in &mut s.points {
        p.centre = spread(p.centre[0], 0.5 * h);
        p.size = spread(p.size[0], h);
        p.velocity = p.velocity.as_ref().map(|v| spread(v[0], 0.0));
    }
    for b in &mut s.blocks {
        b.lower = spread(b.lower[0], 0.0);
        b.upper = spread(b.upper[0], h);
        b.points_per_cell = (0..D)
            .map(|k| if k == axis { b.points_per_cell[0] } else { 1 })
            .collect();
        b.velocity = b.velocity.as_ref().map(|v| spread(v[0], 0.0));
        b.velocity_gradient = b.velocity_gradient.as_ref().map(|g| {
            (0..D)
                .map(|r| spread(if r == axis { g[0][0] } else { 0.0 }, 0.0))
                .collect()
        });
    }
    for f in &mut s.fixed {
        if let Some(face) = &f.face {
            f.face = Some(face.replacen('x', AXES[axis], 1));
        }
        f.lower = f.lower.as_ref().map(|l| spread(l[0], -1e9));
        f.upper = f.upper.as_ref().map(|u| spread(u[0], 1e9));
        f.axes = Some(vec![AXES[axis].to_string()]);
    }
    for (k, name) in AXES.iter().enumerate().take(D) {
        if k != axis {
            for side in ["-", "+"] {
                s.fixed.push(FixedSpec {
                    face: Some(format!("{name}{side}")),
                    lower: None,
                    upper: None,
                    axes: Some(vec![name.to_string()]),
                    friction: None,
                    normal: None,
                });
            }
        }
    }
    s
}

/// One step of one point: axial displacement, velocity and stress.
type Axial = [f64; 3];

/// The axial history of every point at every step, and whether the lateral
/// velocity stayed exactly zero.
fn history<const D: usize>(
    mut sim: Simulation<D>,
    axis: usize,
    steps: u64,
) -> Result<(Vec<Vec<Axial>>, bool), RunError> {
    let mut out = Vec::with_capacity(steps as usize);
    let mut lateral_zero = true;
    for _ in 0..steps {
        sim.step()?;
        let p = sim.points();
        out.push(
            (0..p.len())
                .map(|k| {
                    let v = p.velocity(k);
                    lateral_zero &= (0..D).all(|j| j == axis || v[j] == 0.0);
                    [p.displacement(k)[axis], v[axis], p.stress(k)[(axis, axis)]]
                })
                .collect(),
        );
    }
    Ok((out, lateral_zero))
}

/// The source problems: the scenario, the steps, and the initial axial
/// velocity as a function of the reference position (None: the file's).
struct Source {
    name: &'static str,
    scenario: Scenario,
    path: std::path::PathBuf,
    steps: u64,
    mode: Option<(f64, f64)>,
}

fn sources() -> Result<Vec<Source>, RunError> {
    let (mut bar, bar_path) = scenario("vibrating-bar")?;
    let (length, cells) = (bar.blocks[0].upper[0], 32);
    let c = (bar.materials[0].elastic().map_or(f64::NAN, |e| e.0) / bar.blocks[0].density).sqrt();
    let h = length / cells as f64;
    regrid(&mut bar, h, (0.0, length), (1, 3));
    bar.dt = 0.1 * h / c;
    let period = 4.0 * length / c;
    let bar_steps = (2.0 * period / bar.dt).round() as u64;
    let exp_path = scenario_dir().join("paper").join("experiment-1.toml");
    let mut exp = Scenario::load(&exp_path)?;
    exp.velocity_fields = false;
    let exp_steps = exp.steps.unwrap_or(2000);
    Ok(vec![
        Source {
            name: "vibrating bar",
            scenario: bar,
            path: bar_path,
            steps: bar_steps,
            mode: Some((0.1, PI / (2.0 * length))),
        },
        Source {
            name: "experiment 1",
            scenario: exp,
            path: exp_path,
            steps: exp_steps,
            mode: None,
        },
    ])
}

/// Build `scenario` in `D` with the source's initial velocity along `axis`.
fn simulation<const D: usize>(
    source: &Source,
    scenario: &Scenario,
    axis: usize,
) -> Result<Simulation<D>, RunError> {
    let mut sim = build::<D>(scenario, &source.path)?.simulation;
    if let Some((v0, beta)) = source.mode {
        sim.points_mut().set_velocities(|_, x| {
            Vector::new(std::array::from_fn(|k| {
                if k == axis {
                    v0 * (beta * x[axis]).sin()
                } else {
                    0.0
                }
            }))
        });
    }
    Ok(sim)
}

/// The largest difference from the 1D history, each quantity relative to
/// its largest magnitude in the 1D run.
fn worst_difference(one: &[Vec<Axial>], other: &[Vec<Axial>]) -> f64 {
    let mut scale = [0.0_f64; 3];
    for step in one {
        for q in step {
            for k in 0..3 {
                scale[k] = scale[k].max(q[k].abs());
            }
        }
    }
    let mut worst: f64 = 0.0;
    for (a, b) in one.iter().zip(other) {
        for (qa, qb) in a.iter().zip(b) {
            for k in 0..3 {
                worst = worst.max((qa[k] - qb[k]).abs() / scale[k].max(f64::MIN_POSITIVE));
            }
        }
    }
    if one.len() != other.len() {
        f64::INFINITY
    } else {
        worst
    }
}

fn compare<const D: usize>(
    ctx: &mut Context,
    source: &Source,
    shape: ShapeFunction,
    reference: &[Vec<Axial>],
    out: &mut CaseResult,
) {
    const AXES: [&str; 3] = ["x", "y", "z"];
    for axis in 0..D {
        let variant = format!(
            "{} {} along {} ({D}D)",
            shape.name(),
            source.name,
            AXES[axis]
        );
        ctx.progress(&format!("extrusion {variant}"));
        let mut s = extrude::<D>(&source.scenario, axis);
        s.variant = shape;
        match simulation::<D>(source, &s, axis).and_then(|sim| history(sim, axis, source.steps)) {
            Ok((h, lateral_zero)) => {
                out.checks.push(Check::roundoff(
                    Kind::Consistency,
                    &variant,
                    "largest difference from the 1D run (relative)",
                    worst_difference(reference, &h),
                    1e-12,
                ));
                out.checks.push(Check::holds(
                    Kind::Consistency,
                    &variant,
                    "lateral velocity",
                    if lateral_zero { "exactly 0" } else { "not 0" },
                    "exactly 0",
                    lateral_zero,
                ));
            }
            Err(e) => out.checks.push(stopped(&variant, "run", &e)),
        }
    }
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let sources = match sources() {
        Ok(s) => s,
        Err(e) => {
            out.checks.push(stopped("all", "set-up", &e));
            return out;
        }
    };
    for source in &sources {
        for shape in ShapeFunction::ALL {
            let mut one = source.scenario.clone();
            one.variant = shape;
            let reference = match simulation::<1>(source, &one, 0)
                .and_then(|sim| history(sim, 0, source.steps))
            {
                Ok((h, _)) => h,
                Err(e) => {
                    out.checks.push(stopped(
                        &format!("{} {}", shape.name(), source.name),
                        "1D run",
                        &e,
                    ));
                    continue;
                }
            };
            compare::<2>(ctx, source, shape, &reference, &mut out);
            compare::<3>(ctx, source, shape, &reference, &mut out);
        }
    }
    out
}
