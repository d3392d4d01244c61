//! The vibrating bar in its first mode.

use super::{build, l2_error, regrid, scenario, stopped};
use crate::paper::RunError;
use crate::{fit, Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_io::Scenario;
use granmpm_math::Vector;
use granmpm_solver::Simulation;
use std::f64::consts::PI;
use std::path::PathBuf;

/// The case.
pub const CASE: Case = Case {
    name: "vibrating-bar",
    title: "a bar vibrating in its first mode",
    about: "Length 25, fixed at 0, free at 25, E = 100, rho = 1 (c = 10), v(X, 0) = v_0 sin(beta X), beta = pi / 50; \
exact u = (v_0 / omega) sin(omega t) sin(beta X), omega = beta c, period 10 s (`tests/scenarios/validation/vibrating-bar.toml`). 2 points per cell, dt = 0.1 h / c. \
Error: the largest over one period of sqrt(sum_p V_p0 (u_p - u_exact(X_p, t))^2); fitted order by least squares \
of log error on log h.

- v_0 = 1e-4 (linear regime), 8 to 128 cells: order >= 1.8 for every variant. An independent implementation (quoted in issue 3) of \
the reference step measures 2.0 for all four, and 1.8 leaves room for the pre-asymptotic coarsest grid.
- v_0 = 0.1, as published examples run it (1 % strain): the linear solution itself is only good to a few 1e-3 \
there, so the errors are recorded, not bounded. The independent implementation sees uGIMP, cpGIMP and CPDI \
level off near 4e-3, while original MPM degrades on fine grids (cell crossing) until points are thrown off the \
grid at 64 cells. A run that breaks must stop with an error naming the point and step.
- Plots: centre-of-mass velocity against its exact curve (2 v_0 cos(omega t) / pi) and the total energy over \
5 periods, 32 cells, v_0 = 0.1.",
    dimensions: &[1],
    run,
};

/// The bar, as `vibrating-bar.toml` sets it up: length, modulus, density,
/// and the first mode's wave number, frequency and period.
/// (The `implicit` case runs the same bar.)
pub(super) struct Bar {
    pub(super) scenario: Scenario,
    pub(super) path: PathBuf,
    pub(super) l: f64,
    pub(super) e: f64,
    pub(super) rho: f64,
    pub(super) c: f64,
    pub(super) beta: f64,
    pub(super) omega: f64,
    pub(super) period: f64,
}

impl Bar {
    pub(super) fn load() -> Result<Self, RunError> {
        let (scenario, path) = scenario("vibrating-bar")?;
        let l = scenario.blocks[0].upper[0];
        let e = scenario.materials[0].elastic().map_or(f64::NAN, |e| e.0);
        let rho = scenario.blocks[0].density;
        let c = (e / rho).sqrt();
        let beta = PI / (2.0 * l);
        let omega = beta * c;
        Ok(Self {
            scenario,
            path,
            l,
            e,
            rho,
            c,
            beta,
            omega,
            period: 2.0 * PI / omega,
        })
    }

    /// The bar on `cells` cells (one ghost cell below 0, three beyond the
    /// free end, dt = 0.1 h / c) in the first mode of amplitude `v0`.
    fn simulation(
        &self,
        shape: ShapeFunction,
        cells: usize,
        v0: f64,
    ) -> Result<Simulation<1>, RunError> {
        let mut scenario = self.scenario.clone();
        scenario.variant = shape;
        let h = self.l / cells as f64;
        regrid(&mut scenario, h, (0.0, self.l), (1, 3));
        scenario.dt = 0.1 * h / self.c;
        let mut sim = build::<1>(&scenario, &self.path)?.simulation;
        let beta = self.beta;
        sim.points_mut()
            .set_velocities(|_, x| Vector::new([v0 * (beta * x[0]).sin()]));
        Ok(sim)
    }
}

/// One sample of a run: time, centre-of-mass velocity, total energy.
type Sample = (f64, f64, f64);

/// The largest L2 displacement error over `periods` periods, and the history.
fn simulate(
    bar: &Bar,
    shape: ShapeFunction,
    cells: usize,
    v0: f64,
    periods: f64,
) -> Result<(f64, Vec<Sample>), RunError> {
    let mut sim = bar.simulation(shape, cells, v0)?;
    let dt = sim.config().dt;
    let steps = (periods * bar.period / dt).round() as u64;
    let (omega, beta) = (bar.omega, bar.beta);
    let total_mass: f64 = (0..sim.points().len()).map(|p| sim.points().mass(p)).sum();
    let mut worst: f64 = 0.0;
    let mut history = Vec::with_capacity(steps as usize);
    for _ in 0..steps {
        sim.step()?;
        let t = sim.time();
        worst = worst.max(l2_error(&sim, |x| {
            v0 / omega * (omega * t).sin() * (beta * x).sin()
        }));
        let p = sim.points();
        let strain: f64 = (0..p.len())
            .map(|k| 0.5 * p.volume(k) * p.stress(k)[(0, 0)].powi(2) / bar.e)
            .sum();
        history.push((
            t,
            sim.total_momentum()[0] / total_mass,
            sim.kinetic_energy() + strain,
        ));
    }
    Ok((worst, history))
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let bar = match Bar::load() {
        Ok(b) => b,
        Err(e) => {
            out.checks.push(stopped("all", "set-up", &e));
            return out;
        }
    };
    let grids: &[usize] = if ctx.quick {
        &[8, 16, 32]
    } else {
        &[8, 16, 32, 64, 128]
    };
    let mut conv = Plot::new(
        "vibrating-bar-convergence",
        "Vibrating bar, v0 = 1e-4: displacement error against cell size",
        "cell size h (m)",
        "max L2 displacement error (m^1.5)",
    )
    .log_log()
    .legend(Legend::LowerRight);
    for shape in ShapeFunction::ALL {
        for v0 in [1e-4, 0.1] {
            let variant = format!("{} v0 = {v0}", shape.name());
            let mut hs = Vec::new();
            let mut errs = Vec::new();
            for &cells in grids {
                ctx.progress(&format!("vibrating-bar {variant}, {cells} cells"));
                match simulate(&bar, shape, cells, v0, 1.0) {
                    Ok((e, _)) => {
                        hs.push(bar.l / cells as f64);
                        errs.push(e);
                        if v0 > 1e-3 {
                            // Relative to the exact solution's norm, (v0 / omega) sqrt(L / 2).
                            let scale = v0 / bar.omega * (bar.l / 2.0).sqrt();
                            out.checks.push(Check::record(
                                &format!("{variant}, {cells} cells"),
                                "relative L2 displacement error",
                                e / scale,
                                2,
                                "",
                            ));
                        }
                    }
                    Err(e) => {
                        let clean = e.is_breakdown();
                        let metric = "run";
                        if v0 > 1e-3 && shape == ShapeFunction::Mpm {
                            // The independent implementation throws points
                            // off the grid here too (cell crossing).
                            out.checks.push(Check::expected_failure(
                                Kind::Reference,
                                &format!("{variant}, {cells} cells"),
                                metric,
                                format!("stops: {}", e.summary()),
                                "stops, naming the point and step",
                                clean,
                            ));
                        } else {
                            out.checks.push(stopped(
                                &format!("{variant}, {cells} cells"),
                                metric,
                                &e,
                            ));
                        }
                    }
                }
            }
            if v0 < 1e-3 {
                let order = fit::order(&hs, &errs).unwrap_or(f64::NAN);
                out.checks.push(Check::at_least(
                    Kind::Consistency,
                    &variant,
                    "fitted order of the displacement error",
                    order,
                    1.8,
                    3,
                ));
                conv.push(Series::markers(
                    shape.name(),
                    hs.iter().copied().zip(errs.iter().copied()).collect(),
                ));
            }
        }
    }
    let h0 = bar.l / grids[0] as f64;
    conv.push(Series::dashed(
        "slope 2",
        grids
            .iter()
            .map(|&n| {
                let h = bar.l / n as f64;
                (h, 2e-5 * (h / h0).powi(2))
            })
            .collect(),
    ));
    let mut vcm = Plot::new(
        "vibrating-bar-velocity",
        "Vibrating bar, v0 = 0.1, 32 cells: centre-of-mass velocity",
        "time t (s)",
        "centre-of-mass velocity (m/s)",
    );
    let mut energy = Plot::new(
        "vibrating-bar-energy",
        "Vibrating bar, v0 = 0.1, 32 cells: total energy over 5 periods",
        "time t (s)",
        "kinetic + strain energy (J)",
    );
    let mut exact = Vec::new();
    for shape in ShapeFunction::ALL {
        ctx.progress(&format!("vibrating-bar {} 5 periods", shape.name()));
        match simulate(&bar, shape, 32, 0.1, 5.0) {
            Ok((_, history)) => {
                if exact.is_empty() {
                    exact = history
                        .iter()
                        .map(|h| (h.0, 0.1 * 2.0 / PI * (bar.omega * h.0).cos()))
                        .collect();
                }
                vcm.push(Series::line(
                    shape.name(),
                    history.iter().map(|h| (h.0, h.1)).collect(),
                ));
                energy.push(Series::line(
                    shape.name(),
                    history.iter().map(|h| (h.0, h.2)).collect(),
                ));
            }
            Err(e) => out.checks.push(stopped(
                &format!("{} v0 = 0.1, 32 cells", shape.name()),
                "5 periods",
                &e,
            )),
        }
    }
    vcm.push(Series::dashed("exact", exact));
    // Exact total energy: rho v0^2 L / 4.
    let exact_energy = bar.rho * 0.1 * 0.1 * bar.l / 4.0;
    energy.push(Series::dashed(
        "exact",
        vec![(0.0, exact_energy), (5.0 * bar.period, exact_energy)],
    ));
    out.plots = vec![conv, vcm, energy];
    out
}
