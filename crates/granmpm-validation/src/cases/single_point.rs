//! Single point vibration (Buzzi, Pedroso & Giacomini 2008).

use super::{build, scenario, stopped};
use crate::paper::RunError;
use crate::{fit, Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};

/// The case.
pub const CASE: Case = Case {
    name: "single-point",
    title: "single point vibration in one element (original MPM)",
    about: "One element of length 1, left node fixed, E = 4 pi^2, rho = 1, one point at 0.5 with mass 1 and \
volume 1, v_0 = 0.1, 2 s (Buzzi, Pedroso & Giacomini 2008; `tests/scenarios/validation/single-point.toml`). The closed form v = v_0 cos(2 pi t), \
x = 0.5 exp((v_0 / 2 pi) sin(2 pi t)), total energy 0.005, is the small-strain solution of one linear \
element.

The element's own equations keep one more factor: x' = x v, F' = v F, sigma' = E v, v' = -F sigma / m. \
The closed form drops the F = V/V_0 of the internal force, |F - 1| <= v_0 / 2 pi = 1.6 %, so the error \
against it falls linearly with dt only down to that modelling error, about 1.5e-3 m/s. Two things are \
therefore asserted: the errors against an RK4 solution of those equations (step 1/16 of the finest dt) \
fall at a fitted order >= 0.9 (the update is first order; the measured order is 0.97-0.99), and the \
energy E = m v^2 / 2 + V_0 E (F ln F - F + 1), which those equations conserve, drifts by O(dt). \
The errors against the closed form at the specified dt = 0.001 are reported.",
    dimensions: &[1],
    run,
};

/// The problem's parameters, read from `single-point.toml`: E, v_0 and the end time.
struct Problem {
    e: f64,
    v0: f64,
    t_end: f64,
}

fn problem() -> Result<(Problem, granmpm_io::Scenario, std::path::PathBuf), RunError> {
    let (scenario, path) = scenario("single-point")?;
    let e = scenario.materials[0].elastic().map_or(f64::NAN, |e| e.0);
    let v0 = scenario.points[0].velocity.as_ref().map_or(0.0, |v| v[0]);
    let t_end = scenario.end_time.unwrap_or(f64::NAN);
    Ok((Problem { e, v0, t_end }, scenario, path))
}

/// The element's equations, integrated by RK4 with step `h`: `(t, x, v)` samples every `every` steps.
fn reference(pb: &Problem, h: f64, every: usize) -> Vec<(f64, f64, f64)> {
    let e = pb.e;
    let rhs = |y: [f64; 4]| [y[0] * y[1], -y[3] * y[2], e * y[1], y[1] * y[3]];
    let mut y = [0.5, pb.v0, 0.0, 1.0];
    let steps = (pb.t_end / h).round() as usize;
    let mut out = vec![(0.0, y[0], y[1])];
    for k in 1..=steps {
        let add = |a: [f64; 4], b: [f64; 4], s: f64| std::array::from_fn(|i| a[i] + s * b[i]);
        let k1 = rhs(y);
        let k2 = rhs(add(y, k1, 0.5 * h));
        let k3 = rhs(add(y, k2, 0.5 * h));
        let k4 = rhs(add(y, k3, h));
        y = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        if k % every == 0 {
            out.push((k as f64 * h, y[0], y[1]));
        }
    }
    out
}

struct Errors {
    v_closed: f64,
    x_closed: f64,
    v_ref: f64,
    x_ref: f64,
    energy: f64,
    history: Vec<(f64, f64, f64, f64)>,
}

fn simulate(dt: f64, reference: &[(f64, f64, f64)], every: usize) -> Result<Errors, RunError> {
    let (pb, mut scenario, path) = problem()?;
    scenario.dt = dt;
    let setup = build::<1>(&scenario, &path)?;
    let (mut sim, steps) = (setup.simulation, setup.steps as usize);
    let (v0, omega) = (pb.v0, pb.e.sqrt());
    let mut e = Errors {
        v_closed: 0.0,
        x_closed: 0.0,
        v_ref: 0.0,
        x_ref: 0.0,
        energy: 0.0,
        history: Vec::new(),
    };
    for k in 1..=steps {
        sim.step()?;
        let t = k as f64 * dt;
        let p = sim.points();
        let (x, v, f) = (
            p.position(0)[0],
            p.velocity(0)[0],
            p.deformation_gradient(0)[(0, 0)],
        );
        let (vc, xc) = (
            v0 * (omega * t).cos(),
            0.5 * ((v0 / omega) * (omega * t).sin()).exp(),
        );
        let (_, xr, vr) = reference[k * every];
        e.v_closed = e.v_closed.max((v - vc).abs());
        e.x_closed = e.x_closed.max((x - xc).abs());
        e.v_ref = e.v_ref.max((v - vr).abs());
        e.x_ref = e.x_ref.max((x - xr).abs());
        let energy = 0.5 * v * v + pb.e * (f * f.ln() - f + 1.0);
        let exact = 0.5 * v0 * v0;
        e.energy = e.energy.max((energy - exact).abs() / exact);
        e.history.push((t, v, vc, energy));
    }
    Ok(e)
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let dts: &[f64] = if ctx.quick {
        &[0.002, 0.001, 0.0005]
    } else {
        &[0.002, 0.001, 0.0005, 0.00025]
    };
    let h = dts[dts.len() - 1] / 16.0;
    ctx.progress("single-point reference solution");
    let pb = match problem() {
        Ok((pb, _, _)) => pb,
        Err(e) => {
            out.checks.push(stopped("mpm", "set-up", &e));
            return out;
        }
    };
    let reference = reference(&pb, h, 1);
    let mut errors = Vec::new();
    for &dt in dts {
        ctx.progress(&format!("single-point dt = {dt}"));
        match simulate(dt, &reference, (dt / h).round() as usize) {
            Ok(e) => errors.push((dt, e)),
            Err(e) => out
                .checks
                .push(stopped("mpm", &format!("run dt = {dt}"), &e)),
        }
    }
    if errors.len() < dts.len() {
        return out;
    }
    let at = |dt: f64| &errors.iter().find(|e| e.0 == dt).expect("every dt ran").1;
    let main = at(0.001);
    out.checks.push(Check::record(
        "mpm dt = 0.001",
        "max |v - v0 cos 2 pi t| (m/s)",
        main.v_closed,
        3,
        "closed form",
    ));
    out.checks.push(Check::record(
        "mpm dt = 0.001",
        "max |x - x_closed| (m)",
        main.x_closed,
        3,
        "closed form",
    ));
    out.checks.push(Check::record(
        "mpm dt = 0.001",
        "max |E - 0.005| / 0.005",
        main.energy,
        3,
        "",
    ));
    let dt: Vec<f64> = errors.iter().map(|e| e.0).collect();
    for (metric, values) in [
        (
            "fitted order in dt of v error (vs element ODE)",
            errors.iter().map(|e| e.1.v_ref).collect::<Vec<_>>(),
        ),
        (
            "fitted order in dt of x error (vs element ODE)",
            errors.iter().map(|e| e.1.x_ref).collect(),
        ),
        (
            "fitted order in dt of energy drift",
            errors.iter().map(|e| e.1.energy).collect(),
        ),
    ] {
        let order = fit::order(&dt, &values).unwrap_or(f64::NAN);
        out.checks.push(Check::at_least(
            Kind::Consistency,
            "mpm",
            metric,
            order,
            0.9,
            3,
        ));
    }
    let closed_order = fit::order(
        &dt,
        &errors.iter().map(|e| e.1.v_closed).collect::<Vec<_>>(),
    )
    .unwrap_or(f64::NAN);
    out.checks.push(Check::record(
        "mpm",
        "fitted order of v error vs the closed form",
        closed_order,
        2,
        "levels off at the closed form's modelling error",
    ));
    let mut conv = Plot::new(
        "single-point-convergence",
        "Single point: error against dt",
        "time step dt (s)",
        "max error",
    )
    .log_log()
    .legend(Legend::LowerRight);
    conv.push(Series::markers(
        "|v - v_ref| (element ODE), m/s",
        errors.iter().map(|e| (e.0, e.1.v_ref)).collect(),
    ));
    conv.push(Series::markers(
        "|x - x_ref| (element ODE), m",
        errors.iter().map(|e| (e.0, e.1.x_ref)).collect(),
    ));
    conv.push(Series::markers(
        "|v - v_closed| (closed form), m/s",
        errors.iter().map(|e| (e.0, e.1.v_closed)).collect(),
    ));
    conv.push(Series::dashed(
        "slope 1",
        dt.iter().map(|&d| (d, 4.0 * d)).collect(),
    ));
    let mut vel = Plot::new(
        "single-point-velocity",
        "Single point: velocity, dt = 0.001",
        "time t (s)",
        "velocity v (m/s)",
    );
    vel.push(Series::line(
        "MPM",
        main.history.iter().map(|h| (h.0, h.1)).collect(),
    ));
    vel.push(Series::dashed(
        "v0 cos(2 pi t)",
        main.history.iter().map(|h| (h.0, h.2)).collect(),
    ));
    let mut energy = Plot::new(
        "single-point-energy",
        "Single point: total energy, dt = 0.001",
        "time t (s)",
        "energy (J)",
    );
    energy.push(Series::line(
        "MPM",
        main.history.iter().map(|h| (h.0, h.3)).collect(),
    ));
    let exact = 0.5 * pb.v0 * pb.v0;
    energy.push(Series::dashed(
        format!("exact {exact}"),
        vec![(0.0, exact), (pb.t_end, exact)],
    ));
    out.plots = vec![vel, energy, conv];
    out
}
