//! A column under its own weight.

use super::{build, regrid, scenario, stopped};
use crate::paper::RunError;
use crate::{Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_io::Scenario;

/// The case.
pub const CASE: Case = Case {
    name: "column",
    title: "a column under self-weight, with local damping",
    about: "Height H = 0.1 m, rho = 1800, E = 1 MPa, nu = 0, g = 9.81, base fixed, 5 points per cell, cells of \
0.01, 0.005, 0.0025 m with dt = 1e-5, 5e-6, 2.5e-6 s, 0.2 s. Analytic stress -rho g (H - Y) at each point's \
reference height Y (-1765.8 Pa at the base); `tests/scenarios/validation/column.toml`. Gravity switched on at t = 0 makes the column ring (first \
period 4 H / c = 17 ms), so the case uses local (Cundall) damping: every nodal force is reduced by \
alpha |f| sign(v), alpha = 0.05.

An independent implementation of the reference step (its figures as issue 3 quotes them) gets, at 0.2 s, a profile RMS error of about 3.3, 2.4 \
and 2.2 % of rho g H on the three grids (uGIMP/cpGIMP). Asserted: the damped profile error at most 4, 3 and \
3 % on the three grids for uGIMP, cpGIMP and CPDI. Original MPM is reported, as is the undamped run, which \
still swings by hundreds of Pa. The lowest-point stress stands beside the exact value at that point \
(-1748, -1757, -1761 Pa) and beside one published MPM code (-1680.2, -1724.6, -1746.8 Pa, as issue 3 quotes them).

In 3D (`column-3d.toml`): the same column as a box one cell across with 2 x 2 x 5 points per cell, now with \
nu = 0.3, on roller sides (each side face fixed in its normal direction), damped as above, on the same grids. \
At rest the vertical stress is still -rho g (H - Z) (equilibrium alone fixes it) and the lateral stresses are \
nu / (1 - nu) sigma_zz. The rollers make it a 1D problem in uniaxial strain, whose modulus is the constrained \
M = E (1 - nu) / ((1 + nu) (1 - 2 nu)) = 1.35 E: the wave is faster and the column still rings at 0.2 s (its \
error, about 10 % at 0.2 s, is 2.8 % at 0.4 s and 1 s). So the 3D column is held against its 1D twin, the 1D \
column with E = M: asserted, every variant and grid, its profile RMS error at or below the twin's (up to \
round-off, 1e-9 relative), and sigma_xx = nu / (1 - nu) sigma_zz at every point to 1e-9 of rho g H (the rate \
form gives exactly that ratio while the lateral strain is zero). The error beside the 1D case's with E is \
recorded.",
    dimensions: &[1, 3],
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
    /// The largest |sigma_xx - nu / (1 - nu) sigma_zz| (Pa; 0 in 1D).
    lateral: f64,
}

/// `column.toml` (1D) or `column-3d.toml` (3D, the vertical axis z) on
/// cells of `h` with time step `dt` and local damping `alpha`. In 3D the box
/// stays one cell across.
fn simulate<const D: usize>(
    shape: ShapeFunction,
    h: f64,
    dt: f64,
    alpha: f64,
) -> Result<Outcome, RunError> {
    let (scenario, path) = scenario(if D == 1 { "column" } else { "column-3d" })?;
    simulate_scenario::<D>(scenario, &path, shape, h, dt, alpha)
}

/// The column `scenario` (1D, or 3D with the vertical axis z) on cells of `h`.
fn simulate_scenario<const D: usize>(
    mut scenario: Scenario,
    path: &std::path::Path,
    shape: ShapeFunction,
    h: f64,
    dt: f64,
    alpha: f64,
) -> Result<Outcome, RunError> {
    let up = D - 1;
    let height = scenario.blocks[0].upper[up];
    let rho = scenario.blocks[0].density;
    let g = -scenario.gravity.as_ref().map_or(0.0, |g| g[up]);
    scenario.variant = shape;
    scenario.dt = dt;
    scenario.local_damping = alpha;
    if D == 1 {
        regrid(&mut scenario, h, (0.0, height), (1, 2));
    } else {
        scenario.grid.spacing = h;
        scenario.grid.origin[up] = -h;
        scenario.grid.cells[up] = (height / h).round() as usize + 3;
        for k in 0..up {
            scenario.blocks[0].upper[k] = h;
        }
    }
    let setup = build::<D>(&scenario, path)?;
    let (mut sim, steps) = (setup.simulation, setup.steps);
    let every = (steps / 2000).max(1);
    let mut lowest = Vec::new();
    for k in 0..steps {
        sim.step()?;
        if k % every == 0 {
            lowest.push((sim.time(), sim.points().stress(0)[(up, up)]));
        }
    }
    let p = sim.points();
    let profile = (0..p.len())
        .map(|k| {
            let y = p.initial_position(k)[up];
            (y, p.stress(k)[(up, up)], -rho * g * (height - y))
        })
        .collect();
    // The lateral stress against nu / (1 - nu) of the vertical one (3D).
    let nu = scenario.materials[0]
        .elastic()
        .and_then(|e| e.1)
        .unwrap_or(0.0);
    let lateral = (0..p.len())
        .map(|k| {
            let s = p.stress(k);
            (s[(0, 0)] - nu / (1.0 - nu) * s[(up, up)]).abs()
        })
        .fold(0.0, f64::max);
    Ok(Outcome {
        profile,
        lowest,
        rho_g_h: rho * g * height,
        lateral,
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
    let mut error_plot = Plot::new(
        "column-profile-error",
        "Column: stress minus -rho g (H - Y) at 0.2 s, h = 0.005 m (damped)",
        "reference height Y (m)",
        "stress error (Pa)",
    )
    .legend(Legend::UpperRight);
    let mut history = Plot::new(
        "column-lowest",
        "Column: stress of the lowest point, h = 0.01 m",
        "time t (s)",
        "stress (Pa)",
    );
    let mut exact_lowest = Vec::new();
    // The damped 1D profile error per variant and grid, for the 3D column.
    let mut one_d = Vec::new();
    for shape in ShapeFunction::ALL {
        for (i, &(h, dt)) in grids.iter().enumerate() {
            for alpha in [0.05, 0.0] {
                let variant = format!(
                    "{} h = {h}{}",
                    shape.name(),
                    if alpha > 0.0 { "" } else { " undamped" }
                );
                ctx.progress(&format!("column {variant}"));
                let o = match simulate::<1>(shape, h, dt, alpha) {
                    Ok(o) => o,
                    Err(e) => {
                        out.checks.push(stopped(&variant, "run", &e));
                        continue;
                    }
                };
                let err = rms_percent(&o);
                let (_, low, exact) = o.profile[0];
                if alpha > 0.0 {
                    one_d.push((shape, i, err));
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
                            Kind::Reference,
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
                    // The variants differ by less than the markers: their
                    // errors tell them apart.
                    error_plot.push(Series::line(
                        shape.name(),
                        o.profile.iter().map(|x| (x.0, x.1 - x.2)).collect(),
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
    out.plots = vec![profile_plot, error_plot, history];
    // The 3D column and its 1D twin: the 1D column with the constrained
    // modulus M = E (1 - nu) / ((1 + nu) (1 - 2 nu)), the same problem.
    let twin = scenario("column-3d").and_then(|(three, _)| {
        let (mut one, path) = scenario("column")?;
        let e = three.materials[0].elastic().map_or(f64::NAN, |e| e.0);
        let nu = three.materials[0]
            .elastic()
            .and_then(|e| e.1)
            .unwrap_or(0.0);
        if let Some((one_e, _)) = one.materials[0].model.elastic_mut() {
            *one_e = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
        }
        Ok((one, path))
    });
    let (twin, twin_path) = match twin {
        Ok(t) => t,
        Err(e) => {
            out.checks.push(stopped("3D", "set-up", &e));
            return out;
        }
    };
    for &(shape, i, err_1d) in &one_d {
        let (h, dt) = grids[i];
        let variant = format!("{} 3D h = {h}", shape.name());
        ctx.progress(&format!("column {variant}"));
        let runs = (
            simulate::<3>(shape, h, dt, 0.05),
            simulate_scenario::<1>(twin.clone(), &twin_path, shape, h, dt, 0.05),
        );
        match runs {
            (Ok(o), Ok(t)) => {
                let (err, err_twin) = (rms_percent(&o), rms_percent(&t));
                out.checks.push(Check::record(
                    &variant,
                    "profile RMS error (% of rho g H)",
                    err,
                    3,
                    &format!("1D with E: {err_1d:.2}"),
                ));
                out.checks.push(Check::at_most(
                    Kind::Consistency,
                    &variant,
                    "at most the 1D twin's (with M), +1e-9 for round-off",
                    err,
                    err_twin * (1.0 + 1e-9),
                    3,
                ));
                out.checks.push(Check::roundoff(
                    Kind::Reference,
                    &variant,
                    "max |sigma_xx - nu/(1-nu) sigma_zz| / (rho g H)",
                    o.lateral / o.rho_g_h,
                    1e-9,
                ));
            }
            (Err(e), _) | (_, Err(e)) => out.checks.push(stopped(&variant, "run", &e)),
        }
    }
    out
}
