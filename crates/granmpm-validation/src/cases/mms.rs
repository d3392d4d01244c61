//! The 1D neo-Hookean manufactured solution with large deformation.

use super::{build, l2_error, regrid, scenario};
use crate::paper::RunError;
use crate::{fit, Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_constitutive::NeoHookean;
use granmpm_grid::ShapeFunction;
use granmpm_io::Scenario;
use granmpm_math::Vector;
use std::f64::consts::PI;
use std::path::PathBuf;

/// The case.
pub const CASE: Case = Case {
    name: "mms",
    title: "manufactured solution with large deformation (1D neo-Hookean)",
    about: "u = G sin(pi X) sin(c pi t), E = 1e7, nu = 0, rho = 1000 (c = 100), length 1, both ends fixed, the \
neo-Hookean solid sigma = lambda ln F / F + mu (F - 1/F). The body force that makes u exact, \
b = (pi^2 u / rho) [lambda (1 - ln F) / F^2 + mu (1 + 1/F^2) - E], is evaluated at each point's reference \
position at the start of each step, with the case's own Lame constants from E and nu (`tests/scenarios/validation/mms.toml`). 2 points per cell, dt = 0.2 h / c, one period (0.02 s). Error: the largest \
over time of sqrt(sum_p V_p0 (u_p - u_exact(X_p, t))^2); order by least squares of log error on log h.

An independent implementation of the reference step (its figures as issue 3 quotes them) measures, at G = 1e-4, order 2.0 at every refinement for \
all four variants up to 128 cells, original MPM losing it at 256 (fitted 1.76 over all six grids; the others \
1.98). At G = 0.05, original MPM diverges (fitted -0.6, cell crossing), uGIMP degrades past 64 cells (fitted \
0.7), cpGIMP gives 2.00 and CPDI 1.98. Asserted: at G = 1e-4 an order >= 1.9 for uGIMP, cpGIMP and CPDI over \
all six grids (2^3 to 2^8 cells) and for original MPM over 2^3 to 2^7; at G = 0.05 >= 1.9 for cpGIMP and CPDI. \
Every other order is recorded, and a run that breaks must stop with an error naming the point and step.",
    dimensions: &[1],
    run,
};

/// The problem as a manufactured-solution scenario (`mms.toml`, and in
/// `mms_nd` `mms-2d.toml` and `mms-3d.toml`) sets it up: the solid, its
/// density and wave speed.
pub(super) struct Mms {
    pub(super) scenario: Scenario,
    pub(super) path: PathBuf,
    pub(super) e: f64,
    pub(super) nu: f64,
    pub(super) rho: f64,
    pub(super) c: f64,
}

impl Mms {
    /// Load `tests/scenarios/validation/<name>.toml`.
    pub(super) fn load(name: &str) -> Result<Self, RunError> {
        let (scenario, path) = scenario(name)?;
        let e = scenario.materials[0].elastic().map_or(f64::NAN, |e| e.0);
        let nu = scenario.materials[0]
            .elastic()
            .and_then(|e| e.1)
            .unwrap_or(0.0);
        // The library's model refuses an E or nu it cannot take; the body
        // force below uses the case's own Lame constants, not its.
        NeoHookean::new(e, nu).map_err(|err| {
            RunError::Scenario(granmpm_io::ScenarioError::Key {
                path: path.clone(),
                key: "materials[0]".into(),
                message: err.to_string(),
            })
        })?;
        let rho = scenario.blocks[0].density;
        Ok(Self {
            scenario,
            path,
            e,
            nu,
            rho,
            c: (e / rho).sqrt(),
        })
    }

    /// The Lame constants from the scenario's E and nu, by the case's own
    /// formula: `lambda = E nu / ((1 + nu) (1 - 2 nu))`, `mu = E / (2 (1 + nu))`.
    pub(super) fn lame(&self) -> (f64, f64) {
        let (e, nu) = (self.e, self.nu);
        (
            e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            e / (2.0 * (1.0 + nu)),
        )
    }

    fn exact_u(&self, g: f64, x: f64, t: f64) -> f64 {
        g * (PI * x).sin() * (self.c * PI * t).sin()
    }

    /// The manufactured body acceleration at reference position `x` and time `t`.
    fn body(&self, g: f64, x: f64, t: f64) -> f64 {
        let (lambda, mu) = self.lame();
        let u = self.exact_u(g, x, t);
        let f = 1.0 + g * PI * (PI * x).cos() * (self.c * PI * t).sin();
        PI * PI * u / self.rho
            * (lambda * (1.0 - f.ln()) / (f * f) + mu * (1.0 + 1.0 / (f * f)) - self.e)
    }

    /// The largest L2 error over the scenario's period on `cells` cells
    /// (one ghost cell each side, dt = 0.2 h / c).
    fn simulate(&self, shape: ShapeFunction, cells: usize, g: f64) -> Result<f64, RunError> {
        let mut scenario = self.scenario.clone();
        scenario.variant = shape;
        let h = 1.0 / cells as f64;
        regrid(&mut scenario, h, (0.0, 1.0), (1, 1));
        scenario.dt = 0.2 * h / self.c;
        let setup = build::<1>(&scenario, &self.path)?;
        let (mut sim, steps) = (setup.simulation, setup.steps);
        let speed = g * self.c * PI;
        sim.points_mut()
            .set_velocities(|_, x| Vector::new([speed * (PI * x[0]).sin()]));
        let mut worst: f64 = 0.0;
        for _ in 0..steps {
            let t = sim.time();
            sim.points_mut()
                .set_body_acceleration(|_, x| Vector::new([self.body(g, x[0], t)]));
            sim.step()?;
            let t = sim.time();
            worst = worst.max(l2_error(&sim, |x| self.exact_u(g, x, t)));
        }
        Ok(worst)
    }
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let mms = match Mms::load("mms") {
        Ok(m) => m,
        Err(e) => {
            out.checks.push(super::stopped("all", "set-up", &e));
            return out;
        }
    };
    let grids: Vec<usize> = if ctx.quick {
        (3..=6).map(|k| 1 << k).collect()
    } else {
        (3..=8).map(|k| 1 << k).collect()
    };
    for g in [1e-4, 0.05] {
        let mut plot = Plot::new(
            &format!("mms-{}", if g < 1e-3 { "small" } else { "large" }),
            &format!("Manufactured solution, G = {g}: error against cell size"),
            "cell size h (m)",
            "max L2 displacement error (m^1.5)",
        )
        .log_log()
        .legend(Legend::LowerRight);
        for shape in ShapeFunction::ALL {
            let variant = format!("{} G = {g}", shape.name());
            let mut hs = Vec::new();
            let mut errs = Vec::new();
            let mut broke = None;
            for &cells in &grids {
                ctx.progress(&format!("mms {variant}, {cells} cells"));
                match mms.simulate(shape, cells, g) {
                    Ok(e) => {
                        hs.push(1.0 / cells as f64);
                        errs.push(e);
                    }
                    Err(e) => {
                        out.checks.push(super::stopped(
                            &format!("{variant}, {cells} cells"),
                            "run",
                            &e,
                        ));
                        broke.get_or_insert(cells);
                    }
                }
            }
            let all = fit::order(&hs, &errs).unwrap_or(f64::NAN);
            let asserted = match (shape, g < 1e-3) {
                (ShapeFunction::Mpm, true) => {
                    // Over 2^3 to 2^7 cells only (cell crossing spoils the finest grid).
                    let k = hs.iter().filter(|&&h| h >= 1.0 / 128.0 - 1e-15).count();
                    let o = fit::order(&hs[..k], &errs[..k]).unwrap_or(f64::NAN);
                    out.checks.push(Check::at_least(
                        Kind::Consistency,
                        &variant,
                        "fitted order, 8 to 128 cells",
                        o,
                        1.9,
                        3,
                    ));
                    false
                }
                (_, true) => true,
                (ShapeFunction::Cpgimp | ShapeFunction::Cpdi, false) => true,
                _ => false,
            };
            let range = format!(
                "fitted order, {} to {} cells",
                grids[0],
                hs.last().map_or(0, |h| (1.0 / h).round() as usize)
            );
            if asserted && broke.is_none() {
                out.checks.push(Check::at_least(
                    Kind::Consistency,
                    &variant,
                    &range,
                    all,
                    1.9,
                    3,
                ));
            } else if asserted {
                out.checks.push(Check::holds(
                    Kind::Consistency,
                    &variant,
                    &range,
                    format!("run broke at {} cells", broke.unwrap_or(0)),
                    ">= 1.9 on every grid",
                    false,
                ));
            } else {
                out.checks.push(Check::record(&variant, &range, all, 3, ""));
            }
            plot.push(Series::markers(
                shape.name(),
                hs.iter().copied().zip(errs.iter().copied()).collect(),
            ));
        }
        let h0 = 1.0 / grids[0] as f64;
        let scale = if g < 1e-3 { 1e-6 } else { 5e-4 };
        plot.push(Series::dashed(
            "slope 2",
            grids
                .iter()
                .map(|&n| {
                    let h = 1.0 / n as f64;
                    (h, scale * (h / h0).powi(2))
                })
                .collect(),
        ));
        out.plots.push(plot);
    }
    out
}
