//! The axis-aligned manufactured solution of Wallstedt & Guilkey (2008) in 2D and 3D.

use super::build;
use super::mms::Mms;
use crate::paper::RunError;
use crate::{fit, Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_math::{Tensor, Vector};
use granmpm_solver::Simulation;
use std::f64::consts::PI;

/// The case.
pub const CASE: Case = Case {
    name: "mms-nd",
    title: "manufactured solution in 2D and 3D (Wallstedt & Guilkey 2008, axis-aligned, neo-Hookean)",
    about: "U_k = A sin(pi X_k) sin(pi (c t + phi_k)), phi = (0, 2/3, 4/3): each displacement component depends on \
its own coordinate, so F = diag(1 + A pi cos(pi X_k) sin(pi (c t + phi_k))) and the neo-Hookean first Piola stress \
is diagonal, P_kk = mu (F_k - 1/F_k) + lambda ln J / F_k. The body force that makes U exact is \
b_k = (pi^2 U_k / rho) [mu (1 + 1/F_k^2) + lambda (1 - ln J) / F_k^2 - E] (c^2 = E / rho), evaluated at each \
point's reference position at the start of each step. `mms-2d.toml` and `mms-3d.toml`: the unit square and cube, \
E = 1e7, nu = 0.3, rho = 1000 (c = 100), each face fixed in its normal direction, 2 points per cell per axis, \
dt = 0.2 h / c, one period (0.02 s), the points set at the initial deformation (V and W are not zero at t = 0) with \
the exact initial velocity. Error: the largest over time of sqrt(sum_p V_p0 |u_p - u_exact(X_p, t)|^2); order by \
least squares of log error on log h, over 4 to 64 cells in 2D and 4 to 16 in 3D (4 to 32 and 4 to 8 in the quick \
subset), at A = 1e-4 and A = 0.05. The body force's Lame constants are the case's own, lambda = E nu / ((1 + nu) \
(1 - 2 nu)) and mu = E / (2 (1 + nu)) from the scenario's E and nu, not the library's. Asserted for cpGIMP and \
CPDI, in 2D and 3D, at both amplitudes (the methods are second order in space; the 1D case measures 2.0 for \
them): the fitted order >= 1.8, and the error's fall at each halving of h at least 2 (first order). The \
explicit step is first order in dt (the `single-point` case measures 0.98) and the body force is taken at the \
start of each step; with dt = 0.2 h / c that time error is first order in h, so the error falls at second \
order while the spatial error dominates and tends to first order as h shrinks: every halving must fall at \
least at first order, which a wrong law or a wrong body force (no convergence, a fall near 1) does not. In the \
quick subset the falls were 3.4 to 4.5 when this bound was set, less on 32 to 64 cells in 2D at A = 1e-4. Original MPM and uGIMP, whose cell-crossing errors spoil the order at A = 0.05, are recorded. A \
run that breaks fails its row, naming the point and step.",
    dimensions: &[2, 3],
    run,
};

const PHASE: [f64; 3] = [0.0, 2.0 / 3.0, 4.0 / 3.0];

impl Mms {
    /// `sin(pi (c t + phi_k))`.
    fn phase(&self, k: usize, t: f64) -> f64 {
        (PI * (self.c * t + PHASE[k])).sin()
    }

    fn u<const D: usize>(&self, a: f64, x: &Vector<D>, t: f64) -> Vector<D> {
        Vector::new(std::array::from_fn(|k| {
            a * (PI * x[k]).sin() * self.phase(k, t)
        }))
    }

    fn velocity<const D: usize>(&self, a: f64, x: &Vector<D>, t: f64) -> Vector<D> {
        Vector::new(std::array::from_fn(|k| {
            a * PI * self.c * (PI * x[k]).sin() * (PI * (self.c * t + PHASE[k])).cos()
        }))
    }

    fn deformation<const D: usize>(&self, a: f64, x: &Vector<D>, t: f64) -> Tensor<D> {
        Tensor::from_diagonal(&Vector::new(std::array::from_fn(|k| {
            1.0 + a * PI * (PI * x[k]).cos() * self.phase(k, t)
        })))
    }

    fn body_nd<const D: usize>(&self, a: f64, x: &Vector<D>, t: f64) -> Vector<D> {
        let (lambda, mu) = self.lame();
        let u = self.u(a, x, t);
        let f = self.deformation(a, x, t).diagonal();
        let ln_j = f.product().ln();
        Vector::new(std::array::from_fn(|k| {
            let fk2 = f[k] * f[k];
            PI * PI * u[k] / self.rho
                * (mu * (1.0 + 1.0 / fk2) + lambda * (1.0 - ln_j) / fk2 - self.e)
        }))
    }

    /// The largest L2 error over the period on `cells` cells per axis.
    fn simulate_nd<const D: usize>(
        &self,
        shape: ShapeFunction,
        cells: usize,
        a: f64,
    ) -> Result<f64, RunError> {
        let mut s = self.scenario.clone();
        s.variant = shape;
        let h = 1.0 / cells as f64;
        s.grid.spacing = h;
        s.grid.origin = vec![-h; D];
        s.grid.cells = vec![cells + 2; D];
        s.dt = 0.2 * h / self.c;
        let setup = build::<D>(&s, &self.path)?;
        let (mut sim, steps): (Simulation<D>, u64) = (setup.simulation, setup.steps);
        sim.set_initial_deformation(|_, x| (x + self.u(a, &x, 0.0), self.deformation(a, &x, 0.0)))?;
        sim.points_mut()
            .set_velocities(|_, x| self.velocity(a, &x, 0.0));
        let mut worst: f64 = 0.0;
        for _ in 0..steps {
            let t = sim.time();
            sim.points_mut()
                .set_body_acceleration(|_, x| self.body_nd(a, &x, t));
            sim.step()?;
            let t = sim.time();
            let p = sim.points();
            let e2: f64 = (0..p.len())
                .map(|k| {
                    let x0 = p.initial_position(k);
                    let d = p.displacement(k) - self.u(a, &x0, t);
                    p.initial_volume(k) * d.dot(&d)
                })
                .sum();
            worst = worst.max(e2.sqrt());
        }
        Ok(worst)
    }
}

fn convergence<const D: usize>(ctx: &mut Context, out: &mut CaseResult) {
    let name = format!("mms-{D}d");
    let mms = match Mms::load(&name) {
        Ok(m) => m,
        Err(e) => {
            out.checks
                .push(super::stopped(&format!("{D}D"), "set-up", &e));
            return;
        }
    };
    let largest = match (D, ctx.quick) {
        (2, false) => 64,
        (2, true) => 32,
        (_, false) => 16,
        (_, true) => 8,
    };
    let grids: Vec<usize> =
        std::iter::successors(Some(4usize), |&n| (n < largest).then_some(2 * n)).collect();
    for a in [1e-4, 0.05] {
        let mut plot = Plot::new(
            &format!("mms-{D}d-{}", if a < 1e-3 { "small" } else { "large" }),
            &format!("Manufactured solution in {D}D, A = {a}: error against cell size"),
            "cell size h (m)",
            "max L2 displacement error",
        )
        .log_log()
        .legend(Legend::LowerRight);
        for shape in ShapeFunction::ALL {
            let variant = format!("{} {D}D A = {a}", shape.name());
            let (mut hs, mut errs) = (Vec::new(), Vec::new());
            let mut broke = None;
            for &cells in &grids {
                ctx.progress(&format!("mms-nd {variant}, {cells} cells"));
                match mms.simulate_nd::<D>(shape, cells, a) {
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
                        break;
                    }
                }
            }
            let order = fit::order(&hs, &errs).unwrap_or(f64::NAN);
            let range = format!(
                "fitted order, {} to {} cells",
                grids[0],
                hs.last().map_or(0, |h| (1.0 / h).round() as usize)
            );
            let asserted = matches!(shape, ShapeFunction::Cpgimp | ShapeFunction::Cpdi);
            if asserted && broke.is_none() {
                for (pair, h) in errs.windows(2).zip(&hs) {
                    out.checks.push(Check::at_least(
                        Kind::Consistency,
                        &variant,
                        &format!(
                            "error's fall, {} to {} cells",
                            (1.0 / h).round(),
                            (2.0 / h).round()
                        ),
                        pair[0] / pair[1],
                        2.0,
                        3,
                    ));
                }
            }
            match (asserted, broke) {
                (true, None) => out.checks.push(Check::at_least(
                    Kind::Consistency,
                    &variant,
                    &range,
                    order,
                    1.8,
                    3,
                )),
                (true, Some(at)) => out.checks.push(Check::holds(
                    Kind::Consistency,
                    &variant,
                    &range,
                    format!("run broke at {at} cells"),
                    ">= 1.8 on every grid",
                    false,
                )),
                (false, _) => out
                    .checks
                    .push(Check::record(&variant, &range, order, 3, "")),
            }
            plot.push(Series::markers(
                shape.name(),
                hs.iter().copied().zip(errs.iter().copied()).collect(),
            ));
            if shape == ShapeFunction::Cpdi && !errs.is_empty() {
                // A slope-2 line through the coarsest CPDI error, for the eye.
                let (h0, e0) = (hs[0], errs[0]);
                plot.push(Series::dashed(
                    "slope 2",
                    hs.iter().map(|&h| (h, e0 * (h / h0).powi(2))).collect(),
                ));
            }
        }
        out.plots.push(plot);
    }
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    convergence::<2>(ctx, &mut out);
    convergence::<3>(ctx, &mut out);
    out
}
