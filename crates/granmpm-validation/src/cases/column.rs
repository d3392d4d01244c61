//! A column under its own weight.

use super::{build, regrid, scenario, stopped};
use crate::paper::RunError;
use crate::{Case, CaseResult, Check, Context, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;

/// The case.
pub const CASE: Case = Case {
    name: "column",
    title: "a column under self-weight, with local damping",
    about: "Height H = 0.1 m, rho = 1800, E = 1 MPa, nu = 0, g = 9.81, base fixed, 5 points per cell, cells of \
0.01, 0.005, 0.0025 m with dt = 1e-5, 5e-6, 2.5e-6 s, 0.2 s. Analytic stress -rho g (H - Y) at each point's \
reference height Y (-1765.8 Pa at the base); `tests/scenarios/validation/column.toml`. Gravity switched on at t = 0 makes the column ring (first \
period 4 H / c = 17 ms), so the case uses local (Cundall) damping: every nodal force is reduced by \
alpha |f| sign(v), alpha = 0.05.

An independent implementation of the reference step gets, at 0.2 s, a profile RMS error of about 3.3, 2.4 \
and 2.2 % of rho g H on the three grids (uGIMP/cpGIMP). Asserted: the damped profile error at most 4, 3 and \
3 % on the three grids for uGIMP, cpGIMP and CPDI. Original MPM is reported, as is the undamped run, which \
still swings by hundreds of Pa. The lowest-point stress stands beside the exact value at that point \
(-1748, -1757, -1761 Pa) and beside one published MPM code (-1680.2, -1724.6, -1746.8 Pa).",
    dimensions: &[1],
    run,
};

const PUBLISHED: [f64; 3] = [-1680.2, -1724.6, -1746.8];
const BOUNDS: [f64; 3] = [4.0, 3.0, 3.0];

struct Outcome {
    /// (Y, stress, exact) at the end.
    profile: Vec<(f64, f64, f64)>,
    /// (t, stress of the lowest point).
    lowest: Vec<(f64, f64)>,
    /// rho g H, the scale of the profile error.
    rho_g_h: f64,
}

/// `column.toml` on cells of `h` with time step `dt` and local damping `alpha`.
fn simulate(shape: ShapeFunction, h: f64, dt: f64, alpha: f64) -> Result<Outcome, RunError> {
    let (mut scenario, path) = scenario("column")?;
    let height = scenario.blocks[0].upper[0];
    let rho = scenario.blocks[0].density;
    let g = -scenario.gravity.as_ref().map_or(0.0, |g| g[0]);
    scenario.variant = shape;
    scenario.dt = dt;
    scenario.local_damping = alpha;
    regrid(&mut scenario, h, (0.0, height), (1, 2));
    let setup = build::<1>(&scenario, &path)?;
    let (mut sim, steps) = (setup.simulation, setup.steps);
    let every = (steps / 2000).max(1);
    let mut lowest = Vec::new();
    for k in 0..steps {
        sim.step()?;
        if k % every == 0 {
            lowest.push((sim.time(), sim.points().stress(0)[(0, 0)]));
        }
    }
    let p = sim.points();
    let profile = (0..p.len())
        .map(|k| {
            let y = p.initial_position(k)[0];
            (y, p.stress(k)[(0, 0)], -rho * g * (height - y))
        })
        .collect();
    Ok(Outcome {
        profile,
        lowest,
        rho_g_h: rho * g * height,
    })
}

fn rms_percent(o: &Outcome) -> f64 {
    let n = o.profile.len() as f64;
    let ms = o
        .profile
        .iter()
        .map(|(_, s, e)| (s - e) * (s - e))
        .sum::<f64>()
        / n;
    100.0 * ms.sqrt() / o.rho_g_h
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let grids: &[(f64, f64)] = if ctx.quick {
        &[(0.01, 1e-5)]
    } else {
        &[(0.01, 1e-5), (0.005, 5e-6), (0.0025, 2.5e-6)]
    };
    let mut profile_plot = Plot::new(
        "column-profile",
        "Column: stress profile at 0.2 s, h = 0.005 m (damped)",
        "reference height Y (m)",
        "stress (Pa)",
    )
    .legend(Legend::UpperLeft);
    let mut history = Plot::new(
        "column-lowest",
        "Column: stress of the lowest point, h = 0.01 m",
        "time t (s)",
        "stress (Pa)",
    );
    let mut exact_lowest = Vec::new();
    for shape in ShapeFunction::ALL {
        for (i, &(h, dt)) in grids.iter().enumerate() {
            for alpha in [0.05, 0.0] {
                let variant = format!(
                    "{} h = {h}{}",
                    shape.name(),
                    if alpha > 0.0 { "" } else { " undamped" }
                );
                ctx.progress(&format!("column {variant}"));
                let o = match simulate(shape, h, dt, alpha) {
                    Ok(o) => o,
                    Err(e) => {
                        out.checks.push(stopped(&variant, "run", &e));
                        continue;
                    }
                };
                let err = rms_percent(&o);
                let (_, low, exact) = o.profile[0];
                if alpha > 0.0 {
                    if shape == ShapeFunction::Mpm {
                        out.checks.push(Check::record(
                            &variant,
                            "profile RMS error (% of rho g H)",
                            err,
                            2,
                            "",
                        ));
                    } else {
                        out.checks.push(Check::at_most(
                            &variant,
                            "profile RMS error (% of rho g H)",
                            err,
                            BOUNDS[i],
                            2,
                        ));
                    }
                    out.checks.push(Check::record(
                        &variant,
                        "lowest-point stress (Pa)",
                        low,
                        4,
                        &format!("exact {:.0}, published code {}", exact, PUBLISHED[i]),
                    ));
                } else {
                    let tail = o
                        .lowest
                        .iter()
                        .filter(|(t, _)| *t > 0.2 - 0.017)
                        .map(|x| x.1);
                    let swing = tail.clone().fold(f64::NEG_INFINITY, f64::max)
                        - tail.fold(f64::INFINITY, f64::min);
                    out.checks.push(Check::record(
                        &variant,
                        "lowest-point swing over the last 17 ms (Pa)",
                        swing,
                        3,
                        "",
                    ));
                }
                if h == 0.005 && alpha > 0.0 {
                    if profile_plot.series.is_empty() {
                        profile_plot.push(Series::dashed(
                            "exact -rho g (H - Y)",
                            o.profile.iter().map(|x| (x.0, x.2)).collect(),
                        ));
                    }
                    profile_plot.push(Series::markers(
                        shape.name(),
                        o.profile.iter().map(|x| (x.0, x.1)).collect(),
                    ));
                }
                if h == 0.01 && matches!(shape, ShapeFunction::Cpgimp) {
                    history.push(Series::line(
                        format!("cpgimp {}", if alpha > 0.0 { "damped" } else { "undamped" }),
                        o.lowest.clone(),
                    ));
                    let end = o.lowest.last().map_or(0.0, |l| l.0);
                    exact_lowest = vec![(0.0, exact), (end, exact)];
                }
            }
        }
    }
    history.push(Series::dashed("exact at the lowest point", exact_lowest));
    out.plots = vec![profile_plot, history];
    out
}
