//! The implicit integrators: Newmark on the vibrating bar, explicit against
//! implicit, and quasi-static columns, small and large deformation.

use super::vibrating_bar::Bar;
use super::{build, l2_error, regrid, scenario, stopped};
use crate::paper::RunError;
use crate::{fit, Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_io::Scenario;
use granmpm_math::Vector;
use granmpm_solver::{Integrator, Simulation, UpdateScheme};
use std::path::Path;

/// The case.
pub const CASE: Case = Case {
    name: "implicit",
    title: "implicit steps: Newmark and quasi-static",
    about: "Newton-Raphson on the nodal displacement increments, faer's sparse Cholesky or LU, the models' consistent \
tangents (`docs/ARCHITECTURE.md`, the implicit step).

- **Newmark, vibrating bar** (`vibrating-bar.toml`, v_0 = 1e-4, 128 cells, CFL limit h / c = 0.0195 s): \
dt = 1, 0.5, 0.25 s (51, 26 and 13 times the limit; 10, 20, 40 steps a period). The trapezoidal rule is \
second order: its phase error per period is 2 pi (omega dt)^2 / 12 (omega dt = 0.63 to 0.16; 1.3 % at the finest dt, as measured), far \
above the spatial error on 128 cells (were it not, the fitted order would fall short of 2), so the largest L2 displacement error over a \
period falls as dt^2: asserted order >= 1.8 for every variant. Energy over 5 periods at dt = 0.25 s: the \
trapezoidal rule conserves a linear system's energy exactly; here the grid is re-made every step and the \
point velocities are updated as in FLIP, so energy is not a conserved quantity of the scheme. Asserted: the \
largest |E - E_0| / E_0 at most (omega dt)^2 / 4 = 0.6 %, the relative size of the trapezoidal rule's \
period error.
- **Explicit against implicit** (64 cells, cpGIMP; `usl vs newmark`): USL and Newmark at the explicit dt = 0.4, 0.2 and \
0.1 h / c. Both converge to the same semi-discrete solution, so the largest L2 distance between their \
displacements over a period, relative to the exact solution's norm, falls with dt: asserted to fall by at \
least 1.5 each time dt halves (the two are second order here: 4 is expected). The two steps' finite-strain \
terms differ (USL's rate form on the start-of-step gradients, the implicit step's on the current \
configuration) at a relative size of the strain, so the ratios are taken at v_0 = 1e-7 (strain 1e-8); at \
the linear case's v_0 = 1e-4 the distance at 0.1 h / c is recorded beside, near that floor (strain 1e-5).
- **Quasi-static column** (`column.toml`, the `column` case's column: 0.1 m, E = 1 MPa, g = 9.81): one \
load step of the full weight, no damping, on the cells 0.01, 0.005, 0.0025 m. Its stress profile's RMS \
error (% of rho g H) asserted at most the explicit run's with local damping 0.05 at 0.2 s on the same grid \
(which the `column` case bounds).
- **Large-deformation column** (`large-deformation-column.toml`; Coombs & Augarde 2020): H0 = 50 m, rho0 = \
80, E = 10 kPa, nu = 0, neo-Hookean, g = 10 ramped over 40 quasi-static steps; 4 to 64 cells, 2 points \
per cell. The base shortens to 12 % of its length (F = 0.123). In 1D the Cauchy stress at a reference \
height is fixed by equilibrium alone (sigma = -rho0 g (H0 - Y), whatever the law), so its error cannot tell \
a wrong constitutive law; the top point's displacement, the integral of the stretch F - 1 over the \
column, can: a wrong law moves it by tens of percent. Asserted against the exact integral (Simpson's rule \
on the neo-Hookean stretch, 1e-10 m): the top point's displacement for cpGIMP and CPDI within 0.5 % on the \
finest grid of the quick subset (16 cells) and 0.05 % on the full suite's (64 cells): at least first order \
from the grid before (when these bounds were set, cpGIMP's error fell 1.5, 0.75, 0.31, 0.10, 0.046 % from 4 to \
64 cells, and CPDI's was at most 0.15 %); \
original MPM's and uGIMP's, whose cell-crossing errors spoil the stretch, are recorded. Error of the \
stress: the RMS over the points of sigma - (-rho0 g (H0 - Y)) at the reference height Y, over rho0 g H0; its \
fitted order asserted at least 1.3 for cpGIMP and CPDI (measured 1.46 and 1.48 over 4 to 64 cells), at \
least 0.3 for uGIMP (0.48); original MPM's does not fall (cell crossing: an expected failure). The largest \
number of Newton iterations of a load step is recorded.",
    dimensions: &[1],
    run,
};

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    newmark_bar(ctx, &mut out);
    explicit_against_implicit(ctx, &mut out);
    quasi_static_column(ctx, &mut out);
    large_deformation_column(ctx, &mut out);
    out
}

/// The vibrating-bar case's bar, stepped by any integrator.
impl Bar {
    /// The bar on `cells` cells in its first mode of velocity amplitude `v0`.
    fn integrated(
        &self,
        shape: ShapeFunction,
        cells: usize,
        dt: f64,
        integrator: Integrator,
        v0: f64,
    ) -> Result<Simulation<1>, RunError> {
        let mut s = self.scenario.clone();
        s.variant = shape;
        regrid(&mut s, self.l / cells as f64, (0.0, self.l), (1, 3));
        s.dt = dt;
        s.integrator = integrator;
        // The reference scheme for the explicit runs; the implicit ones have none.
        s.scheme = (integrator == Integrator::Explicit).then_some(UpdateScheme::Usl);
        let mut sim = build::<1>(&s, &self.path)?.simulation;
        let beta = self.beta;
        sim.points_mut()
            .set_velocities(|_, x| Vector::new([v0 * (beta * x[0]).sin()]));
        Ok(sim)
    }

    /// The exact displacement at `x` and time `t`.
    fn exact(&self, x: f64, t: f64) -> f64 {
        V0 / self.omega * (self.omega * t).sin() * (self.beta * x).sin()
    }

    /// The exact solution's L2 norm at its largest, `(v0 / omega) sqrt(L / 2)`.
    fn scale(&self, v0: f64) -> f64 {
        v0 / self.omega * (self.l / 2.0).sqrt()
    }
}

/// The linear regime of the vibrating-bar case (strain 1e-5).
const V0: f64 = 1e-4;

/// An amplitude where the two steps' finite-strain terms (USL's rate form
/// on the start-of-step gradients, the implicit step's on the current
/// configuration), relative size the strain, 1e-8, are far below their
/// time-discretisation difference.
const V_LINEAR: f64 = 1e-7;

fn newmark_bar(ctx: &mut Context, out: &mut CaseResult) {
    let bar = match Bar::load() {
        Ok(b) => b,
        Err(e) => return out.checks.push(stopped("newmark bar", "set-up", &e)),
    };
    let cells = 128;
    let limit = bar.l / cells as f64 / bar.c;
    let steps_per_period: &[u64] = if ctx.quick { &[10, 20] } else { &[10, 20, 40] };
    let mut plot = Plot::new(
        "implicit-bar-convergence",
        "Newmark, vibrating bar, 128 cells: displacement error against dt",
        "time step dt (s)",
        "max L2 displacement error / exact norm",
    )
    .log_log()
    .legend(Legend::LowerRight);
    for shape in ShapeFunction::ALL {
        let variant = format!("{} newmark", shape.name());
        let (mut dts, mut errors) = (Vec::new(), Vec::new());
        for &n in steps_per_period {
            let dt = bar.period / n as f64;
            ctx.progress(&format!("implicit bar {variant} dt = {dt}"));
            let run = bar
                .integrated(shape, cells, dt, Integrator::Newmark, V0)
                .and_then(|mut sim| {
                    let mut worst: f64 = 0.0;
                    for _ in 0..n {
                        sim.step()?;
                        let t = sim.time();
                        worst = worst.max(l2_error(&sim, |x| bar.exact(x, t)));
                    }
                    Ok(worst / bar.scale(V0))
                });
            match run {
                Ok(e) => {
                    dts.push(dt);
                    errors.push(e);
                    out.checks.push(Check::record(
                        &format!("{variant}, dt = {:.0} x CFL", dt / limit),
                        "relative L2 displacement error",
                        e,
                        3,
                        "",
                    ));
                }
                Err(e) => out.checks.push(stopped(&variant, "run", &e)),
            }
        }
        let order = fit::order(&dts, &errors).unwrap_or(f64::NAN);
        out.checks.push(Check::at_least(
            Kind::Consistency,
            &variant,
            "fitted order in dt (Newmark, second order)",
            order,
            1.8,
            3,
        ));
        plot.push(Series::markers(
            shape.name(),
            dts.into_iter().zip(errors).collect(),
        ));
    }
    // Energy over 5 periods at the finest dt.
    let n = *steps_per_period.last().unwrap_or(&10);
    let dt = bar.period / n as f64;
    let bound = (bar.omega * dt).powi(2) / 4.0;
    let mut energy_plot = Plot::new(
        "implicit-bar-energy",
        "Newmark, vibrating bar, 128 cells: total energy over 5 periods",
        "time t (s)",
        "(E - E0) / E0",
    );
    for shape in ShapeFunction::ALL {
        let variant = format!("{} newmark, dt = {:.0} x CFL", shape.name(), dt / limit);
        let run = bar
            .integrated(shape, cells, dt, Integrator::Newmark, V0)
            .and_then(|mut sim| {
                let energy = |sim: &Simulation<1>| {
                    let p = sim.points();
                    sim.kinetic_energy()
                        + (0..p.len())
                            .map(|k| 0.5 * p.volume(k) * p.stress(k)[(0, 0)].powi(2) / bar.e)
                            .sum::<f64>()
                };
                let e0 = energy(&sim);
                let mut history = Vec::new();
                for _ in 0..5 * n {
                    sim.step()?;
                    history.push((sim.time(), (energy(&sim) - e0) / e0));
                }
                Ok(history)
            });
        match run {
            Ok(history) => {
                let worst = history.iter().map(|h| h.1.abs()).fold(0.0, f64::max);
                out.checks.push(Check::at_most(
                    Kind::Reference,
                    &variant,
                    "max |E - E0| / E0 over 5 periods",
                    worst,
                    bound,
                    2,
                ));
                energy_plot.push(Series::line(shape.name(), history));
            }
            Err(e) => out.checks.push(stopped(&variant, "energy", &e)),
        }
    }
    out.plots.push(plot);
    out.plots.push(energy_plot);
}

fn explicit_against_implicit(ctx: &mut Context, out: &mut CaseResult) {
    let bar = match Bar::load() {
        Ok(b) => b,
        Err(e) => {
            return out
                .checks
                .push(stopped("explicit against implicit", "set-up", &e))
        }
    };
    let cells = 64;
    let limit = bar.l / cells as f64 / bar.c;
    let shape = ShapeFunction::Cpgimp;
    let mut gaps = Vec::new();
    for (cfl, v0) in [(0.1, V0), (0.4, V_LINEAR), (0.2, V_LINEAR), (0.1, V_LINEAR)] {
        let dt = cfl * limit;
        let variant = format!("usl vs newmark {cfl} h/c v0 {v0:e}");
        ctx.progress(&format!("implicit {variant}"));
        let steps = (bar.period / dt).round() as u64;
        let runs = bar
            .integrated(shape, cells, dt, Integrator::Explicit, v0)
            .and_then(|a| {
                Ok((
                    a,
                    bar.integrated(shape, cells, dt, Integrator::Newmark, v0)?,
                ))
            })
            .and_then(|(mut a, mut b)| {
                let mut worst: f64 = 0.0;
                for _ in 0..steps {
                    a.step()?;
                    b.step()?;
                    let (pa, pb) = (a.points(), b.points());
                    let d2: f64 = (0..pa.len())
                        .map(|k| {
                            let d = pa.position(k)[0] - pb.position(k)[0];
                            pa.initial_volume(k) * d * d
                        })
                        .sum();
                    worst = worst.max(d2.sqrt());
                }
                Ok(worst / bar.scale(v0))
            });
        match runs {
            Ok(gap) => {
                if v0 == V_LINEAR {
                    gaps.push((cfl, gap));
                }
                out.checks.push(Check::record(
                    &variant,
                    "max L2 distance / exact norm",
                    gap,
                    3,
                    "",
                ));
            }
            Err(e) => out.checks.push(stopped(&variant, "run", &e)),
        }
    }
    for pair in gaps.windows(2) {
        out.checks.push(Check::at_least(
            Kind::Consistency,
            &format!("usl vs newmark, {} -> {} h/c", pair[0].0, pair[1].0),
            "distance ratio when dt halves",
            pair[0].1 / pair[1].1,
            1.5,
            3,
        ));
    }
}

/// The stress profile's RMS error against `-rho g (H - Y)`, % of `rho g H`.
fn column_error(sim: &Simulation<1>, rho: f64, g: f64, height: f64) -> f64 {
    let p = sim.points();
    let ms = (0..p.len())
        .map(|k| {
            let y = p.initial_position(k)[0];
            (p.stress(k)[(0, 0)] + rho * g * (height - y)).powi(2)
        })
        .sum::<f64>()
        / p.len() as f64;
    100.0 * ms.sqrt() / (rho * g * height)
}

fn quasi_static_column(ctx: &mut Context, out: &mut CaseResult) {
    let (base, path) = match scenario("column") {
        Ok(s) => s,
        Err(e) => {
            return out
                .checks
                .push(stopped("quasi-static column", "set-up", &e))
        }
    };
    let height = base.blocks[0].upper[0];
    let rho = base.blocks[0].density;
    let g = -base.gravity.as_ref().map_or(0.0, |g| g[0]);
    let grids: &[(f64, f64)] = if ctx.quick {
        &[(0.01, 1e-5)]
    } else {
        &[(0.01, 1e-5), (0.005, 5e-6), (0.0025, 2.5e-6)]
    };
    for shape in ShapeFunction::ALL {
        for &(h, dt) in grids {
            let variant = format!("{} quasi-static h = {h}", shape.name());
            ctx.progress(&format!("implicit {variant}"));
            let run = |integrator: Integrator| -> Result<f64, RunError> {
                let mut s = base.clone();
                s.variant = shape;
                regrid(&mut s, h, (0.0, height), (1, 2));
                s.integrator = integrator;
                if integrator == Integrator::Explicit {
                    s.dt = dt;
                } else {
                    s.local_damping = 0.0;
                    s.end_time = None;
                    s.steps = Some(1);
                    s.dt = 1.0;
                }
                let setup = build::<1>(&s, &path)?;
                let mut sim = setup.simulation;
                sim.run(setup.steps)?;
                Ok(column_error(&sim, rho, g, height))
            };
            match (run(Integrator::QuasiStatic), run(Integrator::Explicit)) {
                (Ok(implicit), Ok(explicit)) => out.checks.push(Check::at_most(
                    Kind::Consistency,
                    &variant,
                    "profile RMS error (% of rho g H), at most damped explicit",
                    implicit,
                    explicit,
                    3,
                )),
                (Err(e), _) | (_, Err(e)) => out.checks.push(stopped(&variant, "run", &e)),
            }
        }
    }
}

/// The large-deformation column's result on one grid.
struct Column {
    /// RMS stress error over rho0 g H0.
    error: f64,
    /// The top point's displacement (m).
    top: f64,
    /// The most Newton iterations of a load step.
    most_iterations: u64,
    /// (Y, sigma) at the end.
    profile: Vec<(f64, f64)>,
}

fn large_column(
    base: &Scenario,
    path: &Path,
    shape: ShapeFunction,
    cells: usize,
) -> Result<Column, RunError> {
    let mut s = base.clone();
    s.variant = shape;
    let height = s.blocks[0].upper[0];
    regrid(&mut s, height / cells as f64, (0.0, height), (1, 2));
    let setup = build::<1>(&s, path)?;
    let mut sim = setup.simulation;
    let mut most_iterations = 0;
    for _ in 0..setup.steps {
        let before = sim.implicit_stats().iterations;
        sim.step()?;
        most_iterations = most_iterations.max(sim.implicit_stats().iterations - before);
    }
    let rho = s.blocks[0].density;
    let g = -s.gravity.as_ref().map_or(0.0, |g| g[0]);
    let p = sim.points();
    let mut ms = 0.0;
    let mut volume = 0.0;
    let mut profile = Vec::new();
    for k in 0..p.len() {
        let y = p.initial_position(k)[0];
        let sigma = p.stress(k)[(0, 0)];
        ms += p.initial_volume(k) * (sigma + rho * g * (height - y)).powi(2);
        volume += p.initial_volume(k);
        profile.push((y, sigma));
    }
    let top = (0..p.len())
        .max_by(|&a, &b| p.initial_position(a)[0].total_cmp(&p.initial_position(b)[0]))
        .map_or(f64::NAN, |k| p.displacement(k)[0]);
    Ok(Column {
        error: (ms / volume).sqrt() / (rho * g * height),
        top,
        most_iterations,
        profile,
    })
}

/// The exact displacement of the point at reference height `y_top`: the
/// integral from 0 of `F(Y) - 1`, `F` the stretch at which the 1D
/// neo-Hookean stress with nu = 0, `(E / 2)(F - 1/F)`, is `-rho g (H - Y)`
/// (Simpson's rule, 2000 intervals: exact to 1e-10 m here).
fn exact_top_displacement(e: f64, rho: f64, g: f64, height: f64, y_top: f64) -> f64 {
    let stretch = |y: f64| {
        let s = -rho * g * (height - y) / (0.5 * e);
        0.5 * (s + (s * s + 4.0).sqrt())
    };
    let n = 2000;
    let dy = y_top / n as f64;
    let mut sum = stretch(0.0) - 1.0 + stretch(y_top) - 1.0;
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * (stretch(i as f64 * dy) - 1.0);
    }
    sum * dy / 3.0
}

fn large_deformation_column(ctx: &mut Context, out: &mut CaseResult) {
    let (base, path) = match scenario("large-deformation-column") {
        Ok(s) => s,
        Err(e) => {
            return out
                .checks
                .push(stopped("large-deformation column", "set-up", &e))
        }
    };
    let height = base.blocks[0].upper[0];
    let (rho, e) = (
        base.blocks[0].density,
        base.materials[0].elastic().map_or(f64::NAN, |e| e.0),
    );
    let g = -base.gravity.as_ref().map_or(0.0, |g| g[0]);
    let grids: &[usize] = if ctx.quick {
        &[4, 8, 16]
    } else {
        &[4, 8, 16, 32, 64]
    };
    let mut profile_plot = Plot::new(
        "implicit-large-column",
        "Large-deformation column, 16 cells: Cauchy stress at the reference height",
        "reference height Y (m)",
        "stress (Pa)",
    )
    .legend(Legend::UpperLeft);
    profile_plot.push(Series::dashed(
        "exact -rho0 g (H0 - Y)",
        vec![(0.0, -rho * g * height), (height, 0.0)],
    ));
    for shape in ShapeFunction::ALL {
        let (mut hs, mut errors) = (Vec::new(), Vec::new());
        for &cells in grids {
            let variant = format!("{} large column, {cells} cells", shape.name());
            ctx.progress(&format!("implicit {variant}"));
            match large_column(&base, &path, shape, cells) {
                Ok(c) => {
                    let h = height / cells as f64;
                    // The top point sits a quarter cell below H0.
                    let exact = exact_top_displacement(e, rho, g, height, height - h / 4.0);
                    out.checks.push(Check::record(
                        &variant,
                        "RMS stress error / (rho0 g H0)",
                        c.error,
                        3,
                        "",
                    ));
                    let metric = "top point's displacement, relative to the exact";
                    let relative = (c.top - exact).abs() / exact.abs();
                    let finest = cells == grids[grids.len() - 1];
                    let bound = if cells >= 64 { 5e-4 } else { 5e-3 };
                    out.checks.push(
                        if finest && matches!(shape, ShapeFunction::Cpgimp | ShapeFunction::Cpdi) {
                            Check::at_most(Kind::Reference, &variant, metric, relative, bound, 2)
                        } else {
                            Check::record(
                                &variant,
                                metric,
                                relative,
                                2,
                                &format!("{:.3} m against {exact:.3} m", c.top),
                            )
                        },
                    );
                    out.checks.push(Check::record_count(
                        &variant,
                        "most Newton iterations in a load step",
                        c.most_iterations as i64,
                    ));
                    if cells == 16 {
                        profile_plot.push(Series::markers(shape.name(), c.profile));
                    }
                    hs.push(h);
                    errors.push(c.error);
                }
                Err(err) => out.checks.push(stopped(&variant, "run", &err)),
            }
        }
        let order = fit::order(&hs, &errors).unwrap_or(f64::NAN);
        let variant = format!("{} large column", shape.name());
        let metric = "fitted order of the stress error (falls with h)";
        if shape == ShapeFunction::Mpm {
            // Points cross cells as the column shortens to a fraction of
            // its height: original MPM's cell-crossing error does not fall
            // with h.
            out.checks.push(Check::expected_failure(
                Kind::Consistency,
                &variant,
                metric,
                format!("{order:.3}"),
                "does not fall: cell crossing",
                order < 0.5,
            ));
        } else {
            let least = if shape == ShapeFunction::Ugimp {
                0.3
            } else {
                1.3
            };
            out.checks.push(Check::at_least(
                Kind::Consistency,
                &variant,
                metric,
                order,
                least,
                3,
            ));
        }
    }
    out.plots.push(profile_plot);
}
