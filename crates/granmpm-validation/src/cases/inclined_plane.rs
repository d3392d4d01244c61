//! A block on an inclined plane, the plane a rigid body off the grid lines.

use super::{build, scenario, stopped};
use crate::movie::{Recorder, SPEED};
use crate::{Case, CaseResult, Check, Context, Kind, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_io::Scenario;

/// The case.
pub const CASE: Case = Case {
    name: "inclined-plane",
    title: "a block slides down a rigid plane off the grid lines at g (sin - mu cos), or stays",
    about: "An elastic block (0.1 m x 0.04 m, E = 1e6 Pa, 1000 kg/m3, 2 x 2 points per 1 cm cell, \
`tests/scenarios/validation/inclined-plane.toml`) released at rest on a plane inclined at 27 degrees \
(tan 27 = 0.51, so the plane crosses the cells off every grid line), the plane a rigid body (a \
half-space), uGIMP, cpGIMP and CPDI, fields off. Coulomb contact at the nodes inside the plane gives \
the block the acceleration g (sin - mu cos) down the slope: measured as the change of its mean \
velocity from 0.1 s to 0.4 s (after the landing's bounce), to 1 % (the bound the rigid-bodies issue \
sets; the interval is long beside the landing's elastic bounce, of period about 4 H / c = 4 ms), \
at mu = 0 (4.454 m/s2) and \
0.3 (1.831 m/s2). The mean load on the plane over the same steps is the block's weight across it, \
m g cos, to 1 %. At 20 degrees with mu = 0.5 > tan 20 = 0.36 the block stays: its centre of mass moves \
less than 1 % of the 1.26 m a smooth plane would move it from 0.5 s to 1 s. Before, it creeps: \
after landing (its base is the lattice's staircase, and lands a step at a time) the elastic block \
oscillates and slides at about 0.015 m/s until 0.45 s, when it sticks (the cause is not \
established: a contact slot that separates from the plane meets no friction, which would let the \
oscillation ratchet it down); that creep is recorded, not bounded. The block on a lattice turned \
with the plane (`tests/rigid_bodies.rs`) lands flat and does not creep.",
    dimensions: &[2],
    run,
};

const G: f64 = 9.81;

/// The set-ups: (angle in degrees, friction).
const SLOPES: [(f64, f64); 3] = [(27.0, 0.0), (27.0, 0.3), (20.0, 0.5)];

/// The scenario at `theta` (radians) and friction `mu`: the block's corners
/// and the plane's normal turned to the angle.
fn turned(base: &Scenario, theta: f64, mu: f64, shape: ShapeFunction) -> Scenario {
    let mut s = base.clone();
    s.variant = shape;
    let (along, across) = ([theta.cos(), theta.sin()], [-theta.sin(), theta.cos()]);
    let at = |a: f64, b: f64| vec![along[0] * a + across[0] * b, along[1] * a + across[1] * b];
    s.polygons[0].vertices = vec![
        at(0.3, 0.0025),
        at(0.4, 0.0025),
        at(0.4, 0.0425),
        at(0.3, 0.0425),
    ];
    if let Some(plane) = &mut s.rigid_bodies[0].half_space {
        plane.normal = across.to_vec();
    }
    s.rigid_bodies[0].friction = mu;
    s
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let mut plot = Plot::new(
        "inclined-plane",
        "Inclined plane: the block's mean velocity down the slope",
        "t (s)",
        "velocity down the slope (m/s)",
    );
    let (base, path) = match scenario("inclined-plane") {
        Ok(s) => s,
        Err(e) => {
            out.checks.push(stopped("all", "set-up", &e));
            return out;
        }
    };
    for shape in [
        ShapeFunction::Ugimp,
        ShapeFunction::Cpgimp,
        ShapeFunction::Cpdi,
    ] {
        for (degrees, mu) in SLOPES {
            let theta = degrees.to_radians();
            let variant = format!("{} {degrees} deg mu {mu}", shape.name());
            ctx.progress(&format!("inclined-plane {variant}"));
            let mut turned = turned(&base, theta, mu, shape);
            if G * (theta.sin() - mu * theta.cos()) <= 0.0 {
                turned.end_time = Some(1.0);
            }
            let setup = match build::<2>(&turned, &path) {
                Ok(s) => s,
                Err(e) => {
                    out.checks.push(stopped(&variant, "set-up", &e));
                    continue;
                }
            };
            let (steps, mut sim) = (setup.steps, setup.simulation);
            let m: f64 = (0..sim.points().len()).map(|p| sim.points().mass(p)).sum();
            let down = |sim: &granmpm_solver::Simulation<2>| {
                let p = sim.total_momentum();
                -(p[0] * theta.cos() + p[1] * theta.sin()) / m
            };
            // The centre of mass's position down the slope.
            let centre = |sim: &granmpm_solver::Simulation<2>| {
                let pts = sim.points();
                let s: f64 = (0..pts.len())
                    .map(|p| {
                        pts.mass(p)
                            * (pts.position(p)[0] * theta.cos() + pts.position(p)[1] * theta.sin())
                    })
                    .sum();
                -s / m
            };
            // Sliding: from 0.1 s (after the landing) to the end, 0.4 s.
            // At rest: from 0.5 s to the end, 1 s (before, it creeps; below).
            let sliding = G * (theta.sin() - mu * theta.cos()) > 0.0;
            let from = if sliding { 0.1 } else { 0.5 };
            let first = (from / sim.config().dt).round() as u64;
            let start = centre(&sim);
            let (mut v1, mut t1, mut x1, mut normal, mut summed) = (0.0, 0.0, 0.0, 0.0, 0u64);
            let mut series = Vec::new();
            let mut failed = None;
            // The movie: uGIMP on the rough plane that it slides down.
            let movie = shape == ShapeFunction::Ugimp && (degrees, mu) == SLOPES[1];
            let mut frames = movie.then(|| Recorder::new(&sim, steps, 40, SPEED));
            for n in 1..=steps {
                if let Err(e) = sim.step() {
                    failed = Some(e);
                    break;
                }
                if let Some(r) = &mut frames {
                    r.offer(&sim);
                }
                if n == first {
                    (v1, t1, x1) = (down(&sim), sim.time(), centre(&sim));
                }
                if n > first {
                    let f = sim.body_loads()[0].force;
                    normal -= f[0] * -theta.sin() + f[1] * theta.cos();
                    summed += 1;
                }
                if n % 100 == 0 {
                    series.push((sim.time(), down(&sim)));
                }
            }
            if let Some(e) = failed {
                out.checks.push(stopped(&variant, "run", &e));
                continue;
            }
            if let Some(frames) = frames {
                out.movies.push(frames.movie(
                    "inclined-plane-movie",
                    &format!("Block on an inclined plane, {variant}"),
                ));
            }
            let (v2, t2) = (down(&sim), sim.time());
            let expect = G * (theta.sin() - mu * theta.cos());
            if sliding {
                let a = (v2 - v1) / (t2 - t1);
                out.checks.push(Check::within(
                    Kind::Reference,
                    &variant,
                    "acceleration down the slope (m/s2)",
                    a,
                    expect,
                    0.01 * expect,
                    4,
                ));
            } else {
                out.checks.push(Check::record(
                    &variant,
                    "crept before sticking, to 0.5 s (mm)",
                    1e3 * (x1 - start),
                    2,
                    "the landing's oscillation; cause not established",
                ));
                // What a smooth plane would move it over the same time.
                let free = 0.5 * G * theta.sin() * (t2 * t2 - t1 * t1);
                out.checks.push(Check::well_within(
                    Kind::Reference,
                    &variant,
                    "moved from 0.5 to 1 s / a smooth plane's",
                    (centre(&sim) - x1).abs() / free,
                    0.01,
                ));
            }
            let weight = m * G * theta.cos();
            out.checks.push(Check::within(
                Kind::Reference,
                &variant,
                "mean normal load / m g cos",
                normal / summed.max(1) as f64 / weight,
                1.0,
                0.01,
                4,
            ));
            plot.push(Series::line(&variant, series));
        }
    }
    out.plots.push(plot);
    out
}
