//! The implicit integrators in 2D: the two disks, explicit against Newmark,
//! and the large-deformation column in plane strain against its 1D twin.

use super::disks::{centre_of_mass_velocity, shared};
use super::{build, label, scenario, stopped};
use crate::movie::{By, Recorder};
use crate::paper::RunError;
use crate::{fit, Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_io::Scenario;
use granmpm_math::Vector;
use granmpm_solver::{Integrator, Simulation};
use std::path::{Path, PathBuf};

/// The case.
pub const CASE: Case = Case {
    name: "implicit-2d",
    title: "implicit steps in 2D: the two disks and the plane-strain column",
    about: "The implicit step of the `implicit` case on a 2D grid (`D x D` blocks of slot pairs, velocity fields \
as separate systems).

- **Two disks, explicit against Newmark** (`two-disks.toml`, the `two-disks` case's disks, fields on, 3 s): \
the scenario's explicit step (musl) and Newmark at the same dt = 4e-3, 2e-3 and 1e-3 s (0.09 to 0.023 of \
h / c). Both converge to the one semi-discrete solution as dt falls (the same grid, points, velocity fields \
and constitutive update), so the largest RMS distance between their point positions, over the disk radius, \
falls with dt through the collision: asserted to fall by at least 1.5 each time dt halves (the explicit step \
is first order in dt, Newmark second: 2 is expected), but for original MPM, whose gradients jump as points \
cross cells (the semi-discrete forces are not smooth, so no rate follows), asserted only to fall (a ratio \
above 1). The distance is taken until the first step at which either run's disks no longer share a field: \
parting is an event in the positions (the domains of interaction cease to overlap), the two runs part a few \
steps apart (recorded), and in between a rim point moves with the other disk in one run only, a jump in its \
velocity of the disks' relative speed; the largest distance over the whole 3 s is recorded beside, as are the \
steps of parting and disk 1's velocity at 3 s in both runs. Asserted: both runs merge at the same step (both \
move the disks in free flight until their domains of interaction meet).
- **Plane-strain large-deformation column** (`large-deformation-column-2d.toml`): the `implicit` case's \
column (H0 = 50 m, rho0 = 80, E = 10 kPa, nu = 0, neo-Hookean, g = 10 ramped over 40 quasi-static steps) two \
cells wide, the sides on rollers, 2 x 2 points per cell, 16 cells tall. With nu = 0 and rollers nothing moves \
sideways and every column of points is the 1D column: each row of grid nodes carries the 1D solution (each \
point's shape functions along x sum to one), so the 2D run equals the 1D run on the same cells but for the \
round-off: the sums of a 2D node row are the 1D sums split between \
node columns, so the two runs take the same Newton iterations (asserted equal) and differ only by the order \
of their sums. Asserted at round-off (1e-12, over 40 load steps): the largest difference of sigma_yy at a \
point from the 1D run's at the same reference height, over rho0 g H0, of the vertical displacement, over H0, \
and the largest sideways displacement, over H0.",
    dimensions: &[2],
    run,
};

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    disks(ctx, &mut out);
    plane_strain_column(ctx, &mut out);
    out
}

/// The two runs of the disks at one dt, side by side.
struct Pair {
    /// Largest RMS distance of the point positions (m) until either run's
    /// disks part, and over the whole run.
    until_parting: f64,
    whole_run: f64,
    /// The steps at which the disks first share a field, and first no
    /// longer do after that: explicit, Newmark.
    merge: [Option<u64>; 2],
    part: [Option<u64>; 2],
    /// Centre-of-mass velocity of the first disk at the end: explicit, Newmark.
    com: [Vector<2>; 2],
    /// (t, distance) after every step.
    history: Vec<(f64, f64)>,
    /// The Newmark run's points by velocity field, when asked for.
    frames: Option<Recorder>,
}

/// The disks' scenario in `shape`, with `integrator`, at `dt`.
fn disks_at(
    s: &Scenario,
    path: &Path,
    shape: ShapeFunction,
    dt: f64,
    integrator: Integrator,
) -> Result<(Simulation<2>, u64, usize), RunError> {
    let mut s = s.clone();
    s.variant = shape;
    s.velocity_fields = true;
    s.integrator = integrator;
    if integrator != Integrator::Explicit {
        // The file's scheme orders the explicit step; an implicit one has none.
        s.scheme = None;
    }
    s.dt = dt;
    let setup = build::<2>(&s, path)?;
    let split = setup
        .origins
        .iter()
        .position(|o| o.starts_with("disks[1]"))
        .unwrap_or(0);
    Ok((setup.simulation, setup.steps, split))
}

fn disk_pair(
    s: &Scenario,
    path: &Path,
    (shape, dt): (ShapeFunction, f64),
    movie: bool,
) -> Result<Pair, RunError> {
    let (mut a, steps, split) = disks_at(s, path, shape, dt, Integrator::Explicit)?;
    let (mut b, _, _) = disks_at(s, path, shape, dt, Integrator::Newmark)?;
    let mut frames = movie.then(|| Recorder::new(&b, steps, 60, By::Field));
    let (mut merge, mut part) = ([None, None], [None, None]);
    let (mut until_parting, mut whole_run): (f64, f64) = (0.0, 0.0);
    let mut history = Vec::new();
    for _ in 0..steps {
        let step = a.step_count();
        a.step()?;
        b.step()?;
        if let Some(r) = &mut frames {
            r.offer(&b);
        }
        for ((m, p), sim) in merge.iter_mut().zip(&mut part).zip([&a, &b]) {
            let both = shared(sim, split);
            if m.is_none() && both {
                *m = Some(step);
            }
            if m.is_some() && p.is_none() && !both {
                *p = Some(step);
            }
        }
        let (pa, pb) = (a.points(), b.points());
        let n = pa.len();
        let d2: f64 = (0..n)
            .map(|k| {
                let d = pa.position(k) - pb.position(k);
                d.dot(&d)
            })
            .sum();
        let d = (d2 / n as f64).sqrt();
        whole_run = whole_run.max(d);
        if part == [None, None] {
            until_parting = until_parting.max(d);
        }
        history.push((a.time(), d));
    }
    Ok(Pair {
        until_parting,
        whole_run,
        merge,
        part,
        com: [
            centre_of_mass_velocity(&a, 0..split),
            centre_of_mass_velocity(&b, 0..split),
        ],
        history,
        frames,
    })
}

fn disks(ctx: &mut Context, out: &mut CaseResult) {
    let (base, path) = match scenario("two-disks") {
        Ok(s) => s,
        Err(e) => return out.checks.push(stopped("two disks", "set-up", &e)),
    };
    let radius = base.disks.first().map_or(f64::NAN, |d| d.radius);
    let shapes: &[ShapeFunction] = if ctx.quick {
        &[ShapeFunction::Cpgimp]
    } else {
        &ShapeFunction::ALL
    };
    let dts: &[f64] = if ctx.quick {
        &[4e-3, 2e-3]
    } else {
        &[4e-3, 2e-3, 1e-3]
    };
    let mut plot = Plot::new(
        "implicit-2d-disks",
        "Two disks, fields on: RMS distance of explicit (musl) and Newmark positions",
        "time t (s)",
        "RMS distance / radius",
    )
    .legend(Legend::UpperLeft);
    for &shape in shapes {
        let mut gaps = Vec::new();
        for &dt in dts {
            let variant = format!("{} dt {dt:e}", label(shape, true));
            ctx.progress(&format!("implicit-2d {variant}"));
            let movie = shape == shapes[0] && dt == dts[0];
            match disk_pair(&base, &path, (shape, dt), movie) {
                Ok(mut p) => {
                    if let Some(frames) = p.frames.take() {
                        out.movies.push(frames.movie(
                            "implicit-2d-disks-movie",
                            &format!("Two disks, Newmark, {variant}"),
                        ));
                    }
                    out.checks.push(Check::record(
                        &variant,
                        "musl-newmark max RMS distance / radius, until parting",
                        p.until_parting / radius,
                        3,
                        "",
                    ));
                    out.checks.push(Check::record(
                        &variant,
                        "musl-newmark max RMS distance / radius, to 3 s",
                        p.whole_run / radius,
                        3,
                        "",
                    ));
                    let step = |s: Option<u64>| s.map_or("never".to_string(), |s| s.to_string());
                    // Both integrators move the disks in free flight until
                    // their domains of interaction meet: the same step.
                    out.checks.push(Check::holds(
                        Kind::Consistency,
                        &variant,
                        "step the disks merge: musl; newmark",
                        format!("{}; {}", step(p.merge[0]), step(p.merge[1])),
                        "the same step",
                        p.merge[0].is_some() && p.merge[0] == p.merge[1],
                    ));
                    out.checks.push(Check::record_text(
                        &variant,
                        "step the disks part: musl; newmark",
                        format!("{}; {}", step(p.part[0]), step(p.part[1])),
                        "",
                    ));
                    out.checks.push(Check::record_text(
                        &variant,
                        "disk 1's v_x at 3 s (m/s): musl; newmark",
                        format!("{:.4}; {:.4}", p.com[0][0], p.com[1][0]),
                        "",
                    ));
                    if dt == dts[dts.len() - 1] {
                        plot.push(Series::line(
                            shape.name(),
                            p.history.iter().map(|&(t, d)| (t, d / radius)).collect(),
                        ));
                    }
                    gaps.push((dt, p.until_parting));
                }
                Err(e) => out.checks.push(stopped(&variant, "run", &e)),
            }
        }
        // Original MPM: no rate (see the about text), the distance falls.
        let bound = if shape == ShapeFunction::Mpm {
            1.0
        } else {
            1.5
        };
        for pair in gaps.windows(2) {
            out.checks.push(Check::at_least(
                Kind::Consistency,
                &format!(
                    "{} dt {:e} -> {:e}",
                    label(shape, true),
                    pair[0].0,
                    pair[1].0
                ),
                "musl-newmark distance ratio as dt halves, until parting",
                pair[0].1 / pair[1].1,
                bound,
                3,
            ));
        }
        let (dt, gap): (Vec<f64>, Vec<f64>) = gaps.into_iter().unzip();
        if dt.len() > 2 {
            out.checks.push(Check::record(
                &label(shape, true),
                "musl-newmark distance: fitted order in dt, until parting",
                fit::order(&dt, &gap).unwrap_or(f64::NAN),
                3,
                "",
            ));
        }
    }
    out.plots.push(plot);
}

/// The plane-strain column on `cells` cells in `shape`, and its 1D twin.
fn columns(
    shape: ShapeFunction,
    cells: usize,
    (s1, path1): &(Scenario, PathBuf),
    (s2, path2): &(Scenario, PathBuf),
) -> Result<(Simulation<2>, Simulation<1>), RunError> {
    let (mut s1, mut s2) = (s1.clone(), s2.clone());
    let height = s1.blocks[0].upper[0];
    let h = height / cells as f64;
    for (s, d) in [(&mut s1, 1), (&mut s2, 2)] {
        s.variant = shape;
        s.grid.spacing = h;
        // One ghost cell below the base, two above the top; in 2D one each
        // side of the column's two cells.
        let mut origin = vec![-h];
        let mut grid_cells = vec![cells + 3];
        if d == 2 {
            origin.insert(0, -h);
            grid_cells.insert(0, 4);
        }
        s.grid.origin = origin;
        s.grid.cells = grid_cells;
    }
    // The column two cells wide; the rollers at its sides (x = 0 and 2 h)
    // and the ghost columns beyond.
    let width = s2.blocks[0].upper[0];
    s2.blocks[0].upper = vec![2.0 * h, height];
    for f in &mut s2.fixed {
        if let Some(lower) = f.lower.as_mut().filter(|l| l[0] == width) {
            lower[0] = 2.0 * h;
        }
    }
    let two = build::<2>(&s2, path2)?;
    let one = build::<1>(&s1, path1)?;
    let (mut sim2, mut sim1) = (two.simulation, one.simulation);
    sim2.run(two.steps)?;
    sim1.run(one.steps)?;
    Ok((sim2, sim1))
}

fn plane_strain_column(ctx: &mut Context, out: &mut CaseResult) {
    let scenarios = match (
        scenario("large-deformation-column"),
        scenario("large-deformation-column-2d"),
    ) {
        (Ok(one), Ok(two)) => (one, two),
        (Err(e), _) | (_, Err(e)) => {
            return out
                .checks
                .push(stopped("plane-strain column", "set-up", &e))
        }
    };
    let s1 = &scenarios.0 .0;
    let height = s1.blocks[0].upper[0];
    let rho = s1.blocks[0].density;
    let g = -s1.gravity.as_ref().map_or(0.0, |g| g[0]);
    let cells = 16;
    for shape in ShapeFunction::ALL {
        let variant = format!("{} plane strain, {cells} cells", shape.name());
        ctx.progress(&format!("implicit-2d {variant}"));
        let (sim2, sim1) = match columns(shape, cells, &scenarios.0, &scenarios.1) {
            Ok(s) => s,
            Err(e) => {
                out.checks.push(stopped(&variant, "run", &e));
                continue;
            }
        };
        let (p2, p1) = (sim2.points(), sim1.points());
        // The 1D points by reference height (2 per cell, distinct heights).
        let twin = |y: f64| {
            (0..p1.len())
                .min_by(|&a, &b| {
                    (p1.initial_position(a)[0] - y)
                        .abs()
                        .total_cmp(&(p1.initial_position(b)[0] - y).abs())
                })
                .unwrap_or(0)
        };
        let (mut stress, mut displacement, mut sideways): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for k in 0..p2.len() {
            let j = twin(p2.initial_position(k)[1]);
            stress = stress.max((p2.stress(k)[(1, 1)] - p1.stress(j)[(0, 0)]).abs());
            displacement = displacement.max((p2.displacement(k)[1] - p1.displacement(j)[0]).abs());
            sideways = sideways.max(p2.displacement(k)[0].abs());
        }
        // Round-off: each 2D node row's sums are the 1D sums split between
        // node columns, so both runs take the same Newton iterations (checked)
        // and differ by the order of their sums, over 40 load steps.
        out.checks.push(Check::roundoff(
            Kind::Consistency,
            &variant,
            "max |sigma_yy - 1D sigma| / (rho0 g H0)",
            stress / (rho * g * height),
            1e-12,
        ));
        out.checks.push(Check::roundoff(
            Kind::Consistency,
            &variant,
            "max |u_y - 1D u| / H0",
            displacement / height,
            1e-12,
        ));
        out.checks.push(Check::roundoff(
            Kind::Reference,
            &variant,
            "max |u_x| / H0 (rollers, nu = 0: none)",
            sideways / height,
            1e-12,
        ));
        out.checks.push(Check::equal(
            Kind::Consistency,
            &variant,
            "Newton iterations, all load steps (= the 1D run's)",
            sim2.implicit_stats().iterations as i64,
            sim1.implicit_stats().iterations as i64,
        ));
    }
}
