//! Discharge of a flat-bottomed silo against Beverloo's law.

use super::{build, parallel, scenario, stopped};
use crate::paper::RunError;
use crate::{fit, Case, CaseResult, Check, Context, Kind, Legend, Measured, Plot, Series};
use granmpm_constitutive::Phase;
use granmpm_io::Scenario;

/// The case.
pub const CASE: Case = Case {
    name: "silo",
    title: "silo discharge: the mass flow rate follows Beverloo's law",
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
about 1.5 would give 0.75 mm). Recorded too: the most velocity fields and gas points during \
the discharge (the jet below the orifice is the gaseous state, its disconnected groups each a field).",
    dimensions: &[2],
    run,
};

/// The orifice widths (m).
const ORIFICES: [f64; 4] = [0.02, 0.03, 0.04, 0.05];

/// When the flow rate starts to be measured (s).
const START: f64 = 0.2;

/// What one discharge measured.
struct Outcome {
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

/// The silo of `s` with an orifice of width `d` in the middle of its floor
/// (the first two `[[fixed]]` entries).
fn set_up(s: &mut Scenario, d: f64, quick: bool) {
    let width = s.blocks[0].upper[0];
    if let Some(u) = s.fixed[0].upper.as_mut() {
        u[0] = 0.5 * (width - d);
    }
    if let Some(l) = s.fixed[1].lower.as_mut() {
        l[0] = 0.5 * (width + d);
    }
    if quick {
        s.end_time = Some(0.45);
    }
}

fn simulate(
    base: &Scenario,
    path: &std::path::Path,
    d: f64,
    quick: bool,
) -> Result<Outcome, RunError> {
    let mut s = base.clone();
    set_up(&mut s, d, quick);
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
    while sim.time() < end - 0.5 * s.dt {
        sim.step()?;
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
    let (base, path) = match scenario("silo") {
        Ok(s) => s,
        Err(e) => {
            out.checks.push(stopped("silo", "scenario", &e));
            return out;
        }
    };
    let quick = ctx.quick;
    for d in ORIFICES {
        ctx.progress(&format!("silo D = {d} m"));
    }
    let results = parallel(&ORIFICES, |&d| simulate(&base, &path, d, quick));
    let mut discharged = Plot::new(
        "silo-discharge",
        "Silo: mass through the orifice",
        "time t (s)",
        "mass below the floor (kg per m)",
    )
    .legend(Legend::UpperLeft);
    let (mut widths, mut rates) = (Vec::new(), Vec::new());
    for (&d, r) in ORIFICES.iter().zip(results) {
        let variant = format!("D = {d} m");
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
                widths.push(d);
                rates.push(o.rate);
            }
            Err(e) => out.checks.push(stopped(&variant, "run", &e)),
        }
    }
    if widths.len() == ORIFICES.len() {
        let (d0, b, _) =
            fit::shifted_power(&widths, &rates).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        out.checks.push(Check::between(
            Kind::Reference,
            "all D",
            "fitted exponent b of W = C' (D - D0)^b",
            b,
            1.3,
            1.7,
            3,
        ));
        out.checks
            .push(Check::record("all D", "its shift D0 (m)", d0, 2, ""));
        let m = &base.materials;
        let rho = base.blocks[0].density;
        let g = base.gravity.as_ref().map_or(9.81, |g| g[1].abs());
        let grain = m[0].grain_diameter.unwrap_or(f64::NAN);
        let two_thirds: Vec<f64> = rates.iter().map(|w| w.powf(2.0 / 3.0)).collect();
        if let Some((slope, intercept)) = fit::line(&widths, &two_thirds) {
            let kd = -intercept / slope;
            out.checks.push(Check::record(
                "all D, b = 3/2",
                "Beverloo's C; k d (m)",
                slope.powf(1.5) / (rho * g.sqrt()),
                3,
                &format!(
                    "k d = {kd:.2e} m = {:.2} h = {:.1} d",
                    kd / base.grid.spacing,
                    kd / grain
                ),
            ));
            out.checks.push(Check::gap(
                "all D, b = 3/2",
                "Beverloo's k (k d over the grain diameter d)",
                Measured::Number {
                    value: kd / grain,
                    digits: 3,
                },
                "1 to 3 (Beverloo 1961; the orifice's edge nodes set k d near 2 h)",
                (1.0..=3.0).contains(&(kd / grain)),
            ));
        }
    }
    let mut law = Plot::new(
        "silo-beverloo",
        "Silo: flow rate against orifice width",
        "orifice width D (m)",
        "mass flow rate W (kg/s per m)",
    )
    .legend(Legend::UpperLeft);
    law.push(Series::markers(
        "measured",
        widths.iter().copied().zip(rates.iter().copied()).collect(),
    ));
    if let Some((d0, b, c)) = fit::shifted_power(&widths, &rates) {
        let curve = (0..=40)
            .map(|k| {
                let d = d0 + (0.055 - d0) * k as f64 / 40.0;
                (d, c * (d - d0).max(0.0).powf(b))
            })
            .collect();
        law.push(Series::dashed(format!("C' (D - D0)^{b:.2}"), curve));
    }
    out.plots.push(discharged);
    out.plots.push(law);
    out
}
