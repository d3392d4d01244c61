//! An elastic disk in rigid rotation.

use super::{build, scenario, stopped};
use crate::movie::{Recorder, INITIAL_X};
use crate::paper::RunError;
use crate::{fit, Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_math::Vector;

/// The case.
pub const CASE: Case = Case {
    name: "spinning-disk",
    title: "an elastic disk in rigid rotation keeps its angular momentum and gains little stress",
    about: "`spinning-disk.toml`: radius R = 0.2 m, E = 1 MPa, nu = 0.3, rho = 1000 kg/m3, linear elastic in rate \
form with the Jaumann rate, spinning at omega = 1 rad/s about its centre, no gravity, one revolution, 2 x 2 points \
per cell; cells of 0.05, 0.025 and 0.0125 m with dt = 0.01 h s (0.37 of the CFL limit). A rigid rotation has \
sym(L) = 0 and so, with an objective rate, no stress: what stress appears is the centrifugal load (the disk starts \
unstressed, so it breathes about the steady state, at most twice its static peak (3 + nu') rho omega^2 R^2 / 8 = \
17 Pa, nu' = nu / (1 - nu) in plane strain) plus the discretisation's own error: the nodal velocities that the \
points map to the grid reproduce a rotation only to O(h) near the rim, which strains the rim points. Measured per \
grid: the largest over time of the RMS over points of |sigma| (Frobenius norm, sigma_zz included), the largest \
|sigma| of any point, and the drift of the angular momentum over the revolution. Asserted for uGIMP and CPDI: the \
angular-momentum drift falls at order >= 1.5 with h (the transfers' error; measured near 2), and the RMS stress \
falls with every refinement. cpGIMP's domain, half-lengths r0_i F_ii, shrinks to nothing as the rotation nears a \
quarter turn (F_xx = cos theta): it must stop with a degenerate-domain error before the half turn, as expected. \
Original MPM is an expected failure: its cell-crossing noise in so stiff a disk inverts a point early, and the \
run must stop with an error naming the point and step (were it to run, its stress is recorded).",
    dimensions: &[2],
    run,
};

/// What one run measured.
struct Outcome {
    /// Largest RMS |sigma| over the points at any sampled step (Pa).
    rms_stress: f64,
    /// Largest |sigma| of any point at any sampled step (Pa).
    max_stress: f64,
    /// |L_z(T) - L_z(0)| / L_z(0).
    angular_drift: f64,
    /// (t, RMS |sigma|) at the sampled steps.
    history: Vec<(f64, f64)>,
    /// The points coloured by their initial x, when asked for.
    frames: Option<Recorder>,
}

/// The movie's frames, and the run it shows.
const MOVIE_FRAMES: u64 = 40;
const MOVIE_SPACING: f64 = 0.025;

fn angular_momentum(sim: &granmpm_solver::Simulation<2>, centre: Vector<2>) -> f64 {
    let p = sim.points();
    (0..p.len())
        .map(|k| {
            let (r, v) = (p.position(k) - centre, p.velocity(k));
            p.mass(k) * (r[0] * v[1] - r[1] * v[0])
        })
        .sum()
}

fn simulate(shape: ShapeFunction, h: f64, movie: bool) -> Result<Outcome, RunError> {
    let (mut s, path) = scenario("spinning-disk")?;
    s.variant = shape;
    s.dt = 0.01 * h;
    s.grid.spacing = h;
    let cells = (1.0 / h).round() as usize;
    s.grid.cells = vec![cells, cells];
    let centre = Vector::new([s.disks[0].centre[0], s.disks[0].centre[1]]);
    let setup = build::<2>(&s, &path)?;
    let (steps, mut sim) = (setup.steps, setup.simulation);
    let l0 = angular_momentum(&sim, centre);
    let every = (steps / 400).max(1);
    let (mut rms_stress, mut max_stress) = (0.0_f64, 0.0_f64);
    let mut history = Vec::new();
    let mut frames = movie.then(|| Recorder::new(&sim, steps, MOVIE_FRAMES, INITIAL_X));
    for k in 0..steps {
        sim.step()?;
        if let Some(r) = &mut frames {
            r.offer(&sim);
        }
        if k % every == 0 || k + 1 == steps {
            let p = sim.points();
            let norms: Vec<f64> = (0..p.len())
                .map(|j| {
                    let s = p.stress(j);
                    (s.double_dot(&s) + p.stress_zz(j).powi(2)).sqrt()
                })
                .collect();
            let rms = (norms.iter().map(|x| x * x).sum::<f64>() / norms.len() as f64).sqrt();
            rms_stress = rms_stress.max(rms);
            max_stress = norms.iter().fold(max_stress, |m, &x| m.max(x));
            history.push((sim.time(), rms));
        }
    }
    Ok(Outcome {
        rms_stress,
        max_stress,
        angular_drift: (angular_momentum(&sim, centre) - l0).abs() / l0,
        history,
        frames,
    })
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let grids: &[f64] = if ctx.quick {
        &[0.05, 0.025]
    } else {
        &[0.05, 0.025, 0.0125]
    };
    let mut plot = Plot::new(
        "spinning-disk",
        "Spinning disk: RMS stress over one revolution",
        "time t (s)",
        "RMS |sigma| over the points (Pa)",
    )
    .legend(Legend::UpperRight);
    for shape in [ShapeFunction::Ugimp, ShapeFunction::Cpdi] {
        let (mut hs, mut drifts, mut rms) = (Vec::new(), Vec::new(), Vec::new());
        for &h in grids {
            let variant = format!("{} h = {h}", shape.name());
            ctx.progress(&format!("spinning-disk {variant}"));
            let movie = shape == ShapeFunction::Ugimp && h == MOVIE_SPACING;
            match simulate(shape, h, movie) {
                Ok(o) => {
                    if let Some(frames) = o.frames {
                        out.movies.push(frames.movie(
                            "spinning-disk-movie",
                            &format!("Spinning disk, one revolution, {variant} m"),
                        ));
                    }
                    out.checks.push(Check::record(
                        &variant,
                        "largest RMS |sigma| (Pa)",
                        o.rms_stress,
                        3,
                        "",
                    ));
                    out.checks.push(Check::record(
                        &variant,
                        "largest |sigma| of a point (Pa)",
                        o.max_stress,
                        3,
                        "",
                    ));
                    out.checks.push(Check::record(
                        &variant,
                        "angular momentum drift over the revolution (relative)",
                        o.angular_drift,
                        2,
                        "",
                    ));
                    hs.push(h);
                    drifts.push(o.angular_drift);
                    rms.push(o.rms_stress);
                    if h == grids[grids.len() - 1] {
                        plot.push(Series::line(format!("{variant} m"), o.history));
                    }
                }
                Err(e) => out.checks.push(stopped(&variant, "run", &e)),
            }
        }
        let variant = shape.name();
        if hs.len() == grids.len() {
            out.checks.push(Check::at_least(
                Kind::Consistency,
                variant,
                "order of the angular-momentum drift in h",
                fit::order(&hs, &drifts).unwrap_or(f64::NAN),
                1.5,
                3,
            ));
            let falls = rms.windows(2).all(|w| w[1] < w[0]);
            out.checks.push(Check::holds(
                Kind::Consistency,
                variant,
                "RMS stress on refinement",
                rms.iter()
                    .map(|x| format!("{x:.0}"))
                    .collect::<Vec<_>>()
                    .join(", ")
                    + " Pa",
                "falls with every halving of h",
                falls,
            ));
        }
    }
    // cpGIMP: the box r0_i F_ii collapses near a quarter turn.
    ctx.progress("spinning-disk cpgimp");
    let h = grids[0];
    let (seen, pass) = match simulate(ShapeFunction::Cpgimp, h, false) {
        Ok(_) => ("ran a whole revolution".to_string(), false),
        Err(e) => {
            let text = e.summary();
            let step = match &e {
                RunError::Solver(granmpm_solver::SolverError::PointLeftGrid {
                    step,
                    cause,
                    ..
                }) => matches!(cause, granmpm_grid::SupportError::DegenerateDomain(_))
                    .then_some(*step),
                _ => None,
            };
            let angle = step.map(|s| (s + 1) as f64 * 0.01 * h);
            let pass = angle.is_some_and(|a| a < std::f64::consts::PI);
            let seen = match angle {
                Some(a) => format!("stops at {:.0} degrees: {text}", a.to_degrees()),
                None => format!("stops: {text}"),
            };
            (seen, pass)
        }
    };
    out.checks.push(Check::expected_failure(
        Kind::Reference,
        &format!("cpgimp h = {h}"),
        "run",
        seen,
        "stops: degenerate domain before a half turn",
        pass,
    ));
    ctx.progress("spinning-disk mpm");
    let variant = format!("mpm h = {h}");
    match simulate(ShapeFunction::Mpm, h, false) {
        Ok(o) => out.checks.push(Check::record(
            &variant,
            "largest RMS |sigma| (Pa)",
            o.rms_stress,
            3,
            "",
        )),
        // Cell crossing in so stiff a disk inverts a point early (see `about`).
        Err(e) => out.checks.push(Check::expected_failure(
            Kind::Reference,
            &variant,
            "run",
            format!("stops: {}", e.summary()),
            "stops, naming the point and step (cell crossing)",
            e.is_breakdown(),
        )),
    }
    out.plots.push(plot);
    out
}
