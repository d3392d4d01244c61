//! A rotating drum half full of glass beads: the surface's steady angle,
//! the flowing layer's depth, and the torque on the drum.

use super::{build, scenario};
use crate::movie::{By, Recorder};
use crate::paper::RunError;
use crate::{Case, CaseResult, Check, Context, Kind, Legend, Measured, Plot, Series};
use granmpm_constitutive::Phase;
use granmpm_io::Scenario;
use granmpm_solver::Simulation;

/// The case.
pub const CASE: Case = Case {
    name: "drum",
    title: "a rotating drum half full of mu(I) glass beads: the surface's steady angle and flowing layer",
    about: "`drum.toml`: a hollow rigid disk of radius R = 0.1 m (no slip, friction inf) turning \
counterclockwise at 1 rad/s (Froude number omega^2 R / g = 0.0102, the rolling regime), half full of \
collapse.toml's glass beads (mu(I) inside the density switch: mu_s = tan 20.9, mu_2 = tan 32.8, \
I0 = 0.279, d = 0.5 mm) at rest at t = 0, uGIMP, fields on, 2 x 2 points per cell, dt = 0.5 h / c, for \
3 s, on cells of R/10 and R/20 (quick: R/10). The drum lifts the material until its surface flows; \
from 1.5 s on (a steady state: sampled every 0.05 s) the surface is a line fitted by least squares to \
the top point of each cell-wide column over the middle 1.2 R, and its angle is averaged. Asserted: \
the angle lies between 20.9 and 32.8 degrees, the angles between which these glass beads flow \
steadily on a rough incline and on a heap (Pouliquen 1999; Jop, Forterre & Pouliquen 2005, whose \
mu(I) constants these are: a steady surface flow on a bed at rest runs at a friction between mu_s \
and mu_2); and the drum carries the material's weight: over the same steps, the mean moment the material exerts on the drum \
about its axis equals -g M x_cm minus the material's change of angular momentum per unit time, to \
3 % (the balance of angular momentum; the grid's transfer does not conserve angular momentum exactly, \
and x_cm is sampled). Recorded: the flowing layer's depth on the normal through the surface's middle \
(where the velocity along the surface changes sign: the bed below turns with the drum), over R; how \
the angle changes from R/10 to R/20. Known gaps (the granular-fidelity issue): the share of gas points \
(below rho_c) at the end against 5 %: the flowing layer dilates the points and the bed never \
compacts them again, as in the collapse's deposits; and with it the angle is not steady: its mean \
over 2.25-3 s against 1.5-2.25 s, within 1 degree for a steady flow, falls as the material turns to \
gas (on R/20 by 1.5 degrees in the run of 2026-12-18). Quasi-2D experiments (glass beads between \
glass plates) measure angles a few degrees higher than this plane-strain continuum can, from the \
side walls' friction (Taberlet et al. 2003); that comparison is left to a 3D run.",
    dimensions: &[2],
    run,
};

/// The angles of steady flow of the glass beads, in degrees: atan mu_s and
/// atan mu_2 of the material (Jop, Forterre & Pouliquen 2005).
const STEADY_ANGLES: (f64, f64) = (20.9, 32.8);

/// From when the flow is steady (s).
const STEADY_FROM: f64 = 1.5;

/// The interval between samples (s).
const SAMPLE: f64 = 0.05;

/// The largest share of gas points a bed of dense flow may hold.
const DENSE: f64 = 0.05;

/// What one run measured.
struct Outcome {
    /// (t, surface angle in degrees) at each sample from the start.
    angles: Vec<(f64, f64)>,
    /// The mean angle over the first and the second half of the steady
    /// samples.
    halves: (f64, f64),
    /// The flowing layer's depth over R, averaged over the steady samples.
    depth: f64,
    /// The mean moment the material exerts on the drum, and what the
    /// balance of angular momentum says it is.
    moment: (f64, f64),
    /// The share of gas points at the end.
    gas_share: f64,
    /// The points by phase at [`MOVIE_FRAMES`] moments (the coarsest run's).
    frames: Option<Recorder>,
}

/// The frames of the movie, evenly in time.
const MOVIE_FRAMES: u64 = 90;

/// The drum of `s` on cells of `R / n`: the grid, the half-disk of points
/// a quarter cell inside the wall, and the step.
fn set_up(s: &mut Scenario, n: usize) -> f64 {
    let radius = s.rigid_bodies[0].ball.as_ref().map_or(0.1, |b| b.radius);
    let h = radius / n as f64;
    s.grid.spacing = h;
    s.grid.origin = vec![-radius - 3.0 * h; 2];
    s.grid.cells = vec![2 * n + 6; 2];
    let r = radius - 0.25 * h;
    let sides = s.polygons[0].vertices.len() - 1;
    s.polygons[0].vertices = (0..=sides)
        .map(|k| {
            let a = std::f64::consts::PI * (1.0 + k as f64 / sides as f64);
            let y = if k == 0 || k == sides {
                0.0
            } else {
                r * a.sin()
            };
            vec![r * a.cos(), y]
        })
        .collect();
    s.dt = super::wave_dt(s, h, 0.5);
    radius
}

/// The surface over the middle `1.2 R`: the line fitted by least squares
/// to the top point of each column of width `h`, as (height at x = 0,
/// slope).
fn surface(sim: &Simulation<2>, radius: f64, h: f64) -> Option<(f64, f64)> {
    let columns = (1.2 * radius / h).round() as usize;
    let mut top = vec![f64::NEG_INFINITY; columns];
    for x in sim.points().positions() {
        let k = ((x[0] + 0.6 * radius) / h).floor();
        if k >= 0.0 && (k as usize) < columns {
            top[k as usize] = top[k as usize].max(x[1]);
        }
    }
    let at: Vec<(f64, f64)> = top
        .iter()
        .enumerate()
        .filter(|(_, y)| y.is_finite())
        .map(|(k, &y)| (-0.6 * radius + (k as f64 + 0.5) * h, y))
        .collect();
    let n = at.len() as f64;
    if n < 3.0 {
        return None;
    }
    let (mx, my) = (
        at.iter().map(|p| p.0).sum::<f64>() / n,
        at.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = at.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = at.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = sxy / sxx;
    Some((my - slope * mx, slope))
}

/// The flowing layer's depth on the normal to the surface `(y0, slope)`
/// through x = 0: the points within a cell of that normal, binned by depth
/// in half cells; the depth of the first bin from the top whose mean
/// velocity down the surface is not positive.
fn layer_depth(sim: &Simulation<2>, (y0, slope): (f64, f64), h: f64) -> Option<f64> {
    let theta = slope.atan();
    let (along, normal) = ([theta.cos(), theta.sin()], [-theta.sin(), theta.cos()]);
    let bin = 0.5 * h;
    let mut sums: Vec<(f64, usize)> = Vec::new();
    let pts = sim.points();
    for (x, v) in pts.positions().iter().zip(pts.velocities()) {
        let r = [x[0], x[1] - y0];
        let depth = -(r[0] * normal[0] + r[1] * normal[1]);
        if (r[0] * along[0] + r[1] * along[1]).abs() > h || depth < 0.0 {
            continue;
        }
        let k = (depth / bin) as usize;
        if sums.len() <= k {
            sums.resize(k + 1, (0.0, 0));
        }
        sums[k].0 -= v[0] * along[0] + v[1] * along[1];
        sums[k].1 += 1;
    }
    let mut flowing = false;
    for (k, &(u, count)) in sums.iter().enumerate() {
        if count == 0 {
            continue;
        }
        if u > 0.0 {
            flowing = true;
        } else if flowing {
            return Some(k as f64 * bin);
        }
    }
    None
}

/// The material's mass, centre of mass along x, and angular momentum about
/// the drum's axis.
fn moments(sim: &Simulation<2>) -> (f64, f64, f64) {
    let pts = sim.points();
    let (mut m, mut mx, mut l) = (0.0, 0.0, 0.0);
    for p in 0..pts.len() {
        let (x, v, mass) = (pts.position(p), pts.velocity(p), pts.mass(p));
        m += mass;
        mx += mass * x[0];
        l += mass * (x[0] * v[1] - x[1] * v[0]);
    }
    (m, mx / m, l)
}

/// One run on cells of R / n, keeping the frames of a movie if `movie`.
fn simulate(
    base: &Scenario,
    path: &std::path::Path,
    n: usize,
    movie: bool,
) -> Result<Outcome, RunError> {
    let mut s = base.clone();
    let radius = set_up(&mut s, n);
    let (h, end) = (s.grid.spacing, s.end_time.unwrap_or(3.0));
    let g = s.gravity.as_ref().map_or(9.81, |g| g[1].abs());
    let mut sim = build::<2>(&s, path)?.simulation;
    let dt = sim.config().dt;
    let every = ((SAMPLE / dt).round() as u64).max(1);
    let first = (STEADY_FROM / dt).round() as u64;
    let (mut angles, mut steady, mut depths) = (Vec::new(), Vec::new(), Vec::new());
    let (mut moment, mut steps, mut xcm, mut samples) = (0.0, 0u64, 0.0, 0u64);
    let (mass, _, mut l_start) = moments(&sim);
    let mut frames =
        movie.then(|| Recorder::new(&sim, (end / dt).round() as u64, MOVIE_FRAMES, By::Phase));
    while sim.time() < end - 0.5 * dt {
        sim.step()?;
        if let Some(r) = &mut frames {
            r.offer(&sim);
        }
        let k = sim.step_count();
        if k == first {
            l_start = moments(&sim).2;
        }
        if k > first {
            moment += sim.body_loads()[0].moment[2];
            steps += 1;
        }
        if k % every == 0 {
            if let Some(line) = surface(&sim, radius, h) {
                let angle = line.1.atan().to_degrees();
                angles.push((sim.time(), angle));
                if k >= first {
                    steady.push(angle);
                    depths.extend(layer_depth(&sim, line, h));
                    xcm += moments(&sim).1;
                    samples += 1;
                }
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let half = steady.len() / 2;
    let (_, _, l_end) = moments(&sim);
    let span = steps as f64 * dt;
    let balance = -g * mass * xcm / samples.max(1) as f64 - (l_end - l_start) / span;
    let p = sim.points();
    let gas = (0..p.len()).filter(|&k| p.phase(k) == Phase::Gas).count();
    Ok(Outcome {
        angles,
        halves: (mean(&steady[..half]), mean(&steady[half..])),
        depth: mean(&depths) / radius,
        moment: (moment / steps.max(1) as f64, balance),
        gas_share: gas as f64 / p.len() as f64,
        frames,
    })
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let (base, path) = match scenario("drum") {
        Ok(s) => s,
        Err(e) => {
            out.checks.push(super::stopped("drum", "scenario", &e));
            return out;
        }
    };
    let grids: &[usize] = if ctx.quick { &[10] } else { &[10, 20] };
    for n in grids {
        ctx.progress(&format!("drum R/{n}"));
    }
    let results = super::parallel(grids, |&n| simulate(&base, &path, n, n == grids[0]));
    let mut plot = Plot::new(
        "drum",
        "Rotating drum: the surface's angle",
        "t (s)",
        "surface angle (degrees)",
    )
    .legend(Legend::LowerRight);
    let (lo, hi) = STEADY_ANGLES;
    let band = |y: f64| Series::dashed(format!("{y} degrees"), vec![(0.0, y), (3.0, y)]);
    plot.push(band(lo));
    plot.push(band(hi));
    let mut steady = Vec::new();
    for (&n, r) in grids.iter().zip(results) {
        let variant = format!("R/{n}, fields");
        match r.unwrap_or(Err(RunError::Worker)) {
            Ok(mut o) => {
                if let Some(frames) = o.frames.take() {
                    out.movies
                        .push(frames.movie("drum-movie", &format!("Rotating drum, R/{n}")));
                }
                let angle = 0.5 * (o.halves.0 + o.halves.1);
                out.checks.push(Check::between(
                    Kind::Reference,
                    &variant,
                    "steady surface angle, 1.5-3 s (degrees)",
                    angle,
                    lo,
                    hi,
                    3,
                ));
                let drift = o.halves.1 - o.halves.0;
                out.checks.push(Check::gap(
                    &variant,
                    "surface angle's drift, mean over 2.25-3 s minus 1.5-2.25 s (degrees)",
                    Measured::Number {
                        value: drift,
                        digits: 2,
                    },
                    "within +-1 (a steady flow; the bed dilates into gas)",
                    drift.abs() <= 1.0,
                ));
                out.checks.push(Check::within(
                    Kind::Reference,
                    &variant,
                    "mean moment on the drum / the balance of angular momentum's",
                    o.moment.0 / o.moment.1,
                    1.0,
                    0.03,
                    3,
                ));
                out.checks.push(Check::record(
                    &variant,
                    "flowing layer depth at the middle / R",
                    o.depth,
                    2,
                    "",
                ));
                out.checks.push(Check::gap(
                    &variant,
                    "share of gas points at the end",
                    Measured::Number {
                        value: o.gas_share,
                        digits: 2,
                    },
                    &format!("<= {DENSE} (a dense bed)"),
                    o.gas_share <= DENSE,
                ));
                plot.push(Series::line(&variant, o.angles));
                steady.push(angle);
            }
            Err(e) => out.checks.push(super::stopped(&variant, "run", &e)),
        }
    }
    if let [coarse, fine] = steady[..] {
        out.checks.push(Check::record(
            "fields",
            "steady angle change from R/10 to R/20 (degrees)",
            fine - coarse,
            2,
            "",
        ));
    }
    out.plots.push(plot);
    out
}
