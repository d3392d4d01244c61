//! A column under its own weight.

use super::{fill, stopped};
use crate::{Case, CaseResult, Check, Context, Legend, Plot, Series};
use granmpm_constitutive::{LinearElastic, MaterialModel};
use granmpm_grid::{Grid, ShapeFunction};
use granmpm_math::Vector;
use granmpm_solver::{MaterialPoints, Simulation, SimulationConfig, SolverError};

/// The case.
pub const CASE: Case = Case {
    name: "column",
    title: "a column under self-weight, with local damping",
    about: "Height H = 0.1 m, rho = 1800, E = 1 MPa, nu = 0, g = 9.81, base fixed, 5 points per cell, cells of \
0.01, 0.005, 0.0025 m with dt = 1e-5, 5e-6, 2.5e-6 s, 0.2 s. Analytic stress -rho g (H - Y) at each point's \
reference height Y (-1765.8 Pa at the base). Gravity switched on at t = 0 makes the column ring (first \
period 4 H / c = 17 ms), so the case uses local (Cundall) damping: every nodal force is reduced by \
alpha |f| sign(v), alpha = 0.05.

An independent implementation of the reference step gets, at 0.2 s, a profile RMS error of about 3.3, 2.4 \
and 2.2 % of rho g H on the three grids (uGIMP/cpGIMP). Asserted: the damped profile error at most 4, 3 and \
3 % on the three grids for uGIMP, cpGIMP and CPDI. Original MPM is reported, as is the undamped run, which \
still swings by hundreds of Pa. The lowest-point stress stands beside the exact value at that point \
(-1748, -1757, -1761 Pa) and beside one published MPM code (-1680.2, -1724.6, -1746.8 Pa).",
    run,
};

const H: f64 = 0.1;
const RHO: f64 = 1800.0;
const G: f64 = 9.81;
const PUBLISHED: [f64; 3] = [-1680.2, -1724.6, -1746.8];
const BOUNDS: [f64; 3] = [4.0, 3.0, 3.0];

struct Outcome {
    /// (Y, stress, exact) at the end.
    profile: Vec<(f64, f64, f64)>,
    /// (t, stress of the lowest point).
    lowest: Vec<(f64, f64)>,
}

fn simulate(shape: ShapeFunction, h: f64, dt: f64, alpha: f64) -> Result<Outcome, SolverError> {
    let mut pts = MaterialPoints::new();
    fill(&mut pts, (0.0, H), h, 5, RHO, |_| 0.0, 0)?;
    let material: MaterialModel = LinearElastic::new(1.0e6, 0.0)
        .expect("E = 1 MPa is valid")
        .into();
    let config = SimulationConfig::new(shape, dt)
        .with_velocity_fields(false)
        .with_gravity(Vector::new([-G]))
        .with_local_damping(alpha);
    let cells = (H / h).round() as usize + 3;
    let grid = Grid::new(Vector::new([-h]), h, [cells]).expect("a valid grid");
    let mut sim = Simulation::new(config, grid, vec![material], pts)?;
    sim.fix_node(0, [true])?;
    sim.fix_node(1, [true])?;
    let steps = (0.2 / dt).round() as u64;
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
            (y, p.stress(k)[(0, 0)], -RHO * G * (H - y))
        })
        .collect();
    Ok(Outcome { profile, lowest })
}

fn rms_percent(profile: &[(f64, f64, f64)]) -> f64 {
    let n = profile.len() as f64;
    let ms = profile
        .iter()
        .map(|(_, s, e)| (s - e) * (s - e))
        .sum::<f64>()
        / n;
    100.0 * ms.sqrt() / (RHO * G * H)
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
                let err = rms_percent(&o.profile);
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
                }
            }
        }
    }
    history.push(Series::dashed(
        "exact at the lowest point",
        vec![(0.0, -RHO * G * (H - 0.001)), (0.2, -RHO * G * (H - 0.001))],
    ));
    out.plots = vec![profile_plot, history];
    out
}
