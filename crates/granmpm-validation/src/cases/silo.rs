//! Discharge of a flat-bottomed silo against Beverloo's law.

use super::{build, parallel, scenario, stopped};
use crate::movie::{By, Recorder};
use crate::paper::RunError;
use crate::{fit, Case, CaseResult, Check, Context, Kind, Legend, Measured, Plot, Series};
use granmpm_constitutive::Phase;
use granmpm_io::Scenario;

/// The case.
pub const CASE: Case = Case {
    name: "silo",
    title: "silo and hopper discharge: the mass flow rate follows Beverloo's law",
    about: "`silo.toml`: a flat-bottomed silo L = 0.2 m wide filled 0.2 m deep with glass beads (mu(I) inside the \
density switch, the chute's constants, E = 1 MPa, rho = 1470 kg/m3), walls of friction 0.3, a floor without \
slip with a central orifice of width D, a catch floor 0.3 m below, uGIMP with fields, cells of 5 mm, dt = 0.5 h \
/ c, 0.7 s (quick: 0.45 s). D = 0.02, 0.03, 0.04 and 0.05 m (4 to 10 cells). The mass flow rate W (kg/s per \
metre of silo depth) is the least-squares slope of the mass below the floor against time over t in [0.2 s, \
end], after the start-up; the fill height stays above about 2 D (the widest orifice at 0.7 s), where the rate hardly depends on it. \
Fitted to W = C' (D - D0)^b by least squares in the logarithms with D0 free, and, with b = 3/2, to W = C rho \
sqrt(g) (D - k d)^(3/2) (W^(2/3) is then linear in D). Asserted: the fitted exponent b in [1.3, 1.7] (Beverloo's \
3/2 in 2D); for each D, the discharge steady, as Beverloo's law has it (the rate does not depend on the fill \
height while it stays above about 2 D): the discharged mass at every sample of the window within 2 / sqrt(N) \
of the window's discharge from its fitted line, N the points discharged in the window (points of equal mass \
leave one by one, so a steady discharge departs from its line by the order of 1 / sqrt(N) of it; a rate that \
doubled across the window would depart by 1/18 of it, 5.6 %, more than the bound for the widest orifice); and the total mass of the points the same at the end as at the start, to \
round-off (1e-12: no point is lost or made). Recorded: C and k d. A known gap: Beverloo's k (1 to 3 grain \
diameters). The orifice's edge nodes are wall nodes without slip, which stop the grains about a cell in from \
each edge: k d comes out near 2 h, a property of the grid rather than of the 0.5 mm grains (Beverloo's k of \
about 1.5 would give 0.75 mm). `silo-surfaces.toml` makes the floor two rigid boxes (no slip) whose \
inner ends, the orifice's edges, lie off the node lines (the orifice centred at x = 0.1012), on cells \
of 5 mm and 2.5 mm (quick: 5 mm), with the same rows and fits. A known gap: k d converged with the \
grid, its change from 5 mm to 2.5 mm within 20 %; with surfaces k d is about 0.65 h on both grids \
(3.3 and 1.6 mm in the run of 2026-12-18) while C is the same to 0.1 %: the local mu(I) continuum \
carries no length that would set k d (the grain diameter enters only through the inertial number), \
so the orifice's effective narrowing is the grid's, however its edges are drawn. Another known gap \
with surfaces: the fitted exponent b in [1.3, 1.7], which the floor of wall nodes meets (asserted \
above); with surfaces the rate grows faster than D^(3/2) on 5 mm cells (b = 1.72 in the run of 2026-12-18, \
the narrowest orifice 4 cells across) and within the range on 2.5 mm cells (1.54). `hopper.toml`, a wedge \
hopper (rigid polygon walls at 30 degrees from the vertical, friction 0.3, the orifice D = 0.03 m \
with its edges off the node lines, filled 0.15 m deep), is run to 0.45 s (it empties at about \
0.6 s) with the same steadiness and mass rows; recorded: its rate over the flat silo's with the floor \
of surfaces at the same D and h (a hopper discharges faster; the hopper-angle correction of \
Beverloo's law is not yet compared). Recorded too: the most velocity fields and gas points during \
the discharge (the jet below the orifice is the gaseous state, its disconnected groups each a field).",
    dimensions: &[2],
    run,
};

/// The orifice widths (m).
const ORIFICES: [f64; 4] = [0.02, 0.03, 0.04, 0.05];

/// The frames of the hopper's movie, evenly in time.
const MOVIE_FRAMES: u64 = 40;

/// The hopper's orifice (m), as in `hopper.toml`.
const HOPPER_ORIFICE: f64 = 0.03;

/// When the flow rate starts to be measured (s).
const START: f64 = 0.2;

/// What one discharge measured.
struct Outcome {
    /// The points by phase at [`MOVIE_FRAMES`] moments (the hopper's run).
    frames: Option<Recorder>,
    /// Mass flow rate (kg/s per m).
    rate: f64,
    /// (t, mass below the floor).
    history: Vec<(f64, f64)>,
    /// Most velocity fields at a sampled step.
    fields: usize,
    /// Most gas points at a sampled step.
    gas: usize,
    /// The largest distance of the discharged mass from its fitted line over
    /// the measuring window, over the mass discharged in the window.
    nonlinearity: f64,
    /// The points discharged in the window (its discharge over a point's mass).
    discharged_points: f64,
    /// |sum of the point masses at the end - at the start| / at the start.
    mass_change: f64,
}

/// What the floor is.
#[derive(Clone, Copy, PartialEq)]
enum Floor {
    /// `silo.toml`: wall nodes (the first two `[[fixed]]` entries), the
    /// orifice's edges on node lines.
    Nodes,
    /// `silo-surfaces.toml`: two rigid boxes, the orifice's edges off the
    /// node lines, on cells of the file's `h / refine`.
    Surfaces { refine: usize },
    /// `hopper.toml`: a wedge hopper, its walls at 30 degrees from the
    /// vertical down to an orifice of the file's width (0.03 m), run to
    /// 0.45 s (it empties at about 0.6 s).
    Hopper,
}

impl Floor {
    /// How the table names it.
    fn name(self, h: f64) -> String {
        match self {
            Floor::Nodes => "wall nodes".into(),
            Floor::Surfaces { refine } => {
                format!("surfaces, h = {} mm", 1e3 * h / refine as f64)
            }
            Floor::Hopper => "hopper 30 deg".into(),
        }
    }
}

/// One discharge: the orifice's width and the floor.
#[derive(Clone, Copy)]
struct Spec {
    d: f64,
    floor: Floor,
}

/// The silo of `s` with an orifice of width `d` in its floor: between the
/// first two `[[fixed]]` entries (wall nodes, the orifice in the middle), or
/// between the first two rigid bodies (boxes, the orifice about the middle
/// of the gap between them in the file) on cells refined `refine` times;
/// the hopper as its file has it, run to 0.45 s.
fn set_up(s: &mut Scenario, spec: Spec, quick: bool) {
    let d = spec.d;
    match spec.floor {
        Floor::Nodes => {
            let width = s.blocks[0].upper[0];
            if let Some(u) = s.fixed[0].upper.as_mut() {
                u[0] = 0.5 * (width - d);
            }
            if let Some(l) = s.fixed[1].lower.as_mut() {
                l[0] = 0.5 * (width + d);
            }
        }
        Floor::Surfaces { refine } => {
            let edge = |b: &granmpm_io::RigidBodySpec, side: f64| {
                let (o, h) = (b.origin.as_ref(), b.cuboid.as_ref());
                o.map_or(0.0, |o| o[0]) + side * h.map_or(0.0, |h| h.half_lengths[0])
            };
            let (outer_left, outer_right) = (
                edge(&s.rigid_bodies[0], -1.0),
                edge(&s.rigid_bodies[1], 1.0),
            );
            let centre = 0.5 * (edge(&s.rigid_bodies[0], 1.0) + edge(&s.rigid_bodies[1], -1.0));
            let (l, r) = (centre - 0.5 * d, centre + 0.5 * d);
            for (body, (from, to)) in s
                .rigid_bodies
                .iter_mut()
                .zip([(outer_left, l), (r, outer_right)])
            {
                if let Some(b) = &mut body.cuboid {
                    b.half_lengths[0] = 0.5 * (to - from);
                }
                if let Some(o) = &mut body.origin {
                    o[0] = 0.5 * (from + to);
                }
            }
            s.grid.spacing /= refine as f64;
            s.grid.cells = s.grid.cells.iter().map(|c| c * refine).collect();
            s.dt /= refine as f64;
        }
        Floor::Hopper => s.end_time = Some(0.45),
    }
    if quick {
        s.end_time = Some(0.45);
    }
}

fn simulate(
    base: &Scenario,
    path: &std::path::Path,
    spec: Spec,
    quick: bool,
) -> Result<Outcome, RunError> {
    let mut s = base.clone();
    set_up(&mut s, spec, quick);
    let end = s.end_time.unwrap_or(0.7);
    let below = -0.5 * s.grid.spacing;
    let mut sim = build::<2>(&s, path)?.simulation;
    let total = |sim: &granmpm_solver::Simulation<2>| {
        let p = sim.points();
        (0..p.len()).map(|k| p.mass(k)).sum::<f64>()
    };
    let initial_mass = total(&sim);
    let point_mass = sim.points().mass(0);
    let every = ((end / s.dt) as u64 / 100).max(1);
    let (mut history, mut fields, mut gas) = (Vec::new(), 0, 0);
    let mut frames = matches!(spec.floor, Floor::Hopper)
        .then(|| Recorder::new(&sim, (end / s.dt).round() as u64, MOVIE_FRAMES, By::Phase));
    while sim.time() < end - 0.5 * s.dt {
        sim.step()?;
        if let Some(r) = &mut frames {
            r.offer(&sim);
        }
        if sim.step_count() % every == 0 {
            let p = sim.points();
            let mass: f64 = (0..p.len())
                .filter(|&k| p.position(k)[1] < below)
                .map(|k| p.mass(k))
                .sum();
            history.push((sim.time(), mass));
            fields = fields.max(sim.field_count());
            gas = gas.max((0..p.len()).filter(|&k| p.phase(k) == Phase::Gas).count());
        }
    }
    let (t, m): (Vec<f64>, Vec<f64>) = history.iter().filter(|(t, _)| *t >= START).copied().unzip();
    let (rate, intercept) = fit::line(&t, &m).unwrap_or((f64::NAN, f64::NAN));
    let window = rate * (t.last().unwrap_or(&START) - t.first().unwrap_or(&START));
    let nonlinearity = t
        .iter()
        .zip(&m)
        .map(|(t, m)| (m - (intercept + rate * t)).abs())
        .fold(0.0, f64::max)
        / window;
    Ok(Outcome {
        frames,
        rate,
        history,
        fields,
        gas,
        nonlinearity,
        discharged_points: window / point_mass,
        mass_change: (total(&sim) - initial_mass).abs() / initial_mass,
    })
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let bases = scenario("silo").and_then(|n| Ok((n, scenario("silo-surfaces")?)));
    let bases = bases.and_then(|b| Ok((b, scenario("hopper")?)));
    let (((nodes, nodes_path), (surfaces, surfaces_path)), (hopper, hopper_path)) = match bases {
        Ok(s) => s,
        Err(e) => {
            out.checks.push(stopped("silo", "scenario", &e));
            return out;
        }
    };
    let h = nodes.grid.spacing;
    let quick = ctx.quick;
    let floors: &[Floor] = if quick {
        &[Floor::Nodes, Floor::Surfaces { refine: 1 }]
    } else {
        &[
            Floor::Nodes,
            Floor::Surfaces { refine: 1 },
            Floor::Surfaces { refine: 2 },
        ]
    };
    let mut specs: Vec<Spec> = floors
        .iter()
        .flat_map(|&floor| ORIFICES.map(|d| Spec { d, floor }))
        .collect();
    specs.push(Spec {
        d: HOPPER_ORIFICE,
        floor: Floor::Hopper,
    });
    for spec in &specs {
        ctx.progress(&format!("silo D = {} m, {}", spec.d, spec.floor.name(h)));
    }
    let results = parallel(&specs, |&spec| match spec.floor {
        Floor::Nodes => simulate(&nodes, &nodes_path, spec, quick),
        Floor::Surfaces { .. } => simulate(&surfaces, &surfaces_path, spec, quick),
        Floor::Hopper => simulate(&hopper, &hopper_path, spec, quick),
    });
    let mut discharged = Plot::new(
        "silo-discharge",
        "Silo: mass through the orifice",
        "time t (s)",
        "mass below the floor (kg per m)",
    )
    .legend(Legend::UpperLeft);
    let mut law = Plot::new(
        "silo-beverloo",
        "Silo: flow rate against orifice width",
        "orifice width D (m)",
        "mass flow rate W (kg/s per m)",
    )
    .legend(Legend::UpperLeft);
    let mut results = specs.iter().zip(results);
    let mut kds = Vec::new();
    // The rows of one discharge; its rate when it ran.
    let mut discharge =
        |out: &mut CaseResult, spec: &Spec, r: Option<Result<Outcome, RunError>>| {
            let variant = format!("D = {} m, {}", spec.d, spec.floor.name(h));
            match r.unwrap_or(Err(RunError::Worker)) {
                Ok(o) => {
                    out.checks.push(Check::record(
                        &variant,
                        "mass flow rate W (kg/s per m); most fields, gas points",
                        o.rate,
                        3,
                        &format!("{} fields, {} gas points", o.fields, o.gas),
                    ));
                    out.checks.push(Check::at_most(
                    Kind::Reference,
                    &variant,
                    "discharged mass's largest distance from its line, over the window's discharge",
                    o.nonlinearity,
                    2.0 / o.discharged_points.sqrt(),
                    2,
                ));
                    out.checks.push(Check::roundoff(
                        Kind::Reference,
                        &variant,
                        "total point mass at the end against the start (relative)",
                        o.mass_change,
                        1e-12,
                    ));
                    discharged.push(Series::line(variant, o.history));
                    Some(o.rate)
                }
                Err(e) => {
                    out.checks.push(stopped(&variant, "run", &e));
                    None
                }
            }
        };
    let mut flat = None;
    for &floor in floors {
        let (mut widths, mut rates) = (Vec::new(), Vec::new());
        for (spec, r) in results.by_ref().take(ORIFICES.len()) {
            if let Some(rate) = discharge(&mut out, spec, r) {
                widths.push(spec.d);
                rates.push(rate);
                if floor == (Floor::Surfaces { refine: 1 }) && spec.d == HOPPER_ORIFICE {
                    flat = Some(rate);
                }
            }
        }
        if widths.len() < ORIFICES.len() {
            continue;
        }
        let variant = format!("all D, {}", floor.name(h));
        let (d0, b, c) =
            fit::shifted_power(&widths, &rates).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        let metric = "fitted exponent b of W = C' (D - D0)^b";
        out.checks.push(match floor {
            Floor::Nodes => Check::between(Kind::Reference, &variant, metric, b, 1.3, 1.7, 3),
            Floor::Surfaces { .. } | Floor::Hopper => Check::gap(
                &variant,
                metric,
                Measured::Number {
                    value: b,
                    digits: 3,
                },
                "1.3 to 1.7 (Beverloo's 3/2 in 2D)",
                (1.3..=1.7).contains(&b),
            ),
        });
        out.checks
            .push(Check::record(&variant, "its shift D0 (m)", d0, 2, ""));
        let rho = nodes.blocks[0].density;
        let g = nodes.gravity.as_ref().map_or(9.81, |g| g[1].abs());
        let grain = nodes.materials[0]
            .mu_i()
            .map_or(f64::NAN, |m| m.grain_diameter);
        let cell = match floor {
            Floor::Nodes | Floor::Hopper => h,
            Floor::Surfaces { refine } => h / refine as f64,
        };
        let two_thirds: Vec<f64> = rates.iter().map(|w| w.powf(2.0 / 3.0)).collect();
        if let Some((slope, intercept)) = fit::line(&widths, &two_thirds) {
            let kd = -intercept / slope;
            out.checks.push(Check::record(
                &format!("{variant}, b = 3/2"),
                "Beverloo's C; k d (m)",
                slope.powf(1.5) / (rho * g.sqrt()),
                3,
                &format!(
                    "k d = {kd:.2e} m = {:.2} h = {:.1} d",
                    kd / cell,
                    kd / grain
                ),
            ));
            out.checks.push(Check::gap(
                &format!("{variant}, b = 3/2"),
                "Beverloo's k (k d over the grain diameter d)",
                Measured::Number {
                    value: kd / grain,
                    digits: 3,
                },
                "1 to 3 (Beverloo 1961; k d follows the cell size h: see the case)",
                (1.0..=3.0).contains(&(kd / grain)),
            ));
            if let Floor::Surfaces { .. } = floor {
                kds.push(kd);
            }
        }
        law.push(Series::markers(
            floor.name(h),
            widths.iter().copied().zip(rates.iter().copied()).collect(),
        ));
        if b.is_finite() {
            let curve = (0..=40)
                .map(|k| {
                    let d = d0 + (0.055 - d0) * k as f64 / 40.0;
                    (d, c * (d - d0).max(0.0).powf(b))
                })
                .collect();
            law.push(Series::dashed(
                format!("{}: C' (D - D0)^{b:.2}", floor.name(h)),
                curve,
            ));
        }
    }
    for (spec, mut r) in results {
        if let Some(frames) = r
            .as_mut()
            .and_then(|r| r.as_mut().ok())
            .and_then(|o| o.frames.take())
        {
            out.movies
                .push(frames.movie("hopper-movie", &format!("Hopper, D = {} m", spec.d)));
        }
        if let (Some(rate), Some(flat)) = (discharge(&mut out, spec, r), flat) {
            out.checks.push(Check::record(
                &format!("D = {} m, {}", spec.d, spec.floor.name(h)),
                "its rate over the flat silo's (surfaces, h = 5 mm)",
                rate / flat,
                3,
                "",
            ));
        }
    }
    if let [coarse, fine] = kds[..] {
        let change = (fine - coarse) / coarse;
        out.checks.push(Check::gap(
            "all D, surfaces",
            "k d's change from h = 5 mm to 2.5 mm, relative",
            Measured::Number {
                value: change,
                digits: 2,
            },
            "within +-0.2 (k d converged with the grid)",
            change.abs() <= 0.2,
        ));
    }
    out.plots.push(discharged);
    out.plots.push(law);
    out
}
