//! Impact of two elastic bars.

use super::{build, label, scenario, stopped};
use crate::paper::RunError;
use crate::{Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;

/// The case.
pub const CASE: Case = Case {
    name: "impact",
    title: "impact of two bars",
    about: "E = 1000, rho = 1000 (c = 1), bars filling [0, 0.25] and [0.75, 1] moving at +0.1 and -0.1, cells of \
0.05 (the grid two cells beyond), 3 points per cell, dt = 1e-3, 3.6 s, density switch at rho_c = 990. The exact \
elastic answer: contact at 2.5 s, stress -rho c v = -100 Pa in contact, separation at 3.0 s with the velocities \
reversed (`tests/scenarios/validation/impact.toml`).

An independent implementation of the reference step (its figures as issue 3 quotes them) gives, with fields, a merge of the bars' fields at contact \
and a split at 3.03 s (uGIMP, cpGIMP, CPDI; 3.15 s for original MPM), a rebound speed of about 0.090-0.092 \
(restitution about 0.9) and a peak compressive stress of about -143 to -157 Pa. Without fields it gives a \
rebound of about 0.097-0.099 but a peak stress of about -330 Pa, because the bars push each other through \
shared nodes before they touch. Asserted: momentum zero to round-off (1e-12 of sum m |v|); with fields, the \
split within 2 % of 3.0 s for uGIMP, cpGIMP and CPDI; the with-fields peak stress closer to -100 Pa than the \
without-fields one.",
    dimensions: &[1],
    run,
};

struct Outcome {
    merge: Option<f64>,
    split: Option<f64>,
    rebound: f64,
    peak: f64,
    momentum: f64,
    scale: f64,
    /// (t, v_cm bar 1, v_cm bar 2, stress at the interface of bar 1).
    history: Vec<(f64, f64, f64, f64)>,
}

fn simulate(shape: ShapeFunction, fields: bool) -> Result<Outcome, RunError> {
    let (mut scenario, path) = scenario("impact")?;
    scenario.variant = shape;
    scenario.velocity_fields = fields;
    let setup = build::<1>(&scenario, &path)?;
    let (mut sim, steps) = (setup.simulation, setup.steps);
    // Bar 1 is the first block: its points come first.
    let n1 = setup
        .origins
        .iter()
        .filter(|o| o.starts_with("blocks[0]"))
        .count();
    let n = sim.points().len();
    let mass: f64 = (0..n).map(|p| sim.points().mass(p)).sum::<f64>() / 2.0;
    let scale: f64 = (0..n)
        .map(|p| sim.points().mass(p) * sim.points().velocity(p)[0].abs())
        .sum();
    let mut o = Outcome {
        merge: None,
        split: None,
        rebound: 0.0,
        peak: 0.0,
        momentum: 0.0,
        scale,
        history: Vec::new(),
    };
    for _ in 0..steps {
        let t = sim.time();
        sim.step()?;
        let p = sim.points();
        let together = p.field(n1 - 1) == p.field(n1);
        if fields && together && o.merge.is_none() {
            o.merge = Some(t);
        }
        if fields && !together && o.merge.is_some() && o.split.is_none() {
            o.split = Some(t);
        }
        let v1: f64 = (0..n1).map(|k| p.mass(k) * p.velocity(k)[0]).sum::<f64>() / mass;
        let v2: f64 = (n1..n).map(|k| p.mass(k) * p.velocity(k)[0]).sum::<f64>() / mass;
        o.peak = (0..n).map(|k| p.stress(k)[(0, 0)]).fold(o.peak, f64::min);
        o.momentum = o.momentum.max(sim.total_momentum()[0].abs());
        o.history
            .push((sim.time(), v1, v2, p.stress(n1 - 1)[(0, 0)]));
    }
    o.rebound = -o.history.last().map_or(0.0, |h| h.1);
    Ok(o)
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let mut vel = Plot::new(
        "impact-velocity",
        "Impact: centre-of-mass velocities of the bars, cpGIMP",
        "time t (s)",
        "velocity (m/s)",
    )
    .legend(Legend::MiddleLeft);
    let mut stress = Plot::new(
        "impact-stress",
        "Impact: stress at the interface of bar 1, cpGIMP",
        "time t (s)",
        "stress (Pa)",
    )
    .legend(Legend::LowerLeft);
    for shape in ShapeFunction::ALL {
        let mut peaks = [0.0; 2];
        for fields in [true, false] {
            let variant = label(shape, fields);
            ctx.progress(&format!("impact {variant}"));
            let o = match simulate(shape, fields) {
                Ok(o) => o,
                Err(e) => {
                    out.checks.push(stopped(&variant, "run", &e));
                    continue;
                }
            };
            out.checks.push(Check::roundoff(
                Kind::Reference,
                &variant,
                "max |total momentum| / sum m |v|",
                o.momentum / o.scale,
                1e-12,
            ));
            if fields {
                let split = o.split.unwrap_or(f64::NAN);
                if shape == ShapeFunction::Mpm {
                    out.checks.push(Check::record(
                        &variant,
                        "fields split (s)",
                        split,
                        3,
                        "independent implementation 3.15",
                    ));
                } else {
                    out.checks.push(Check::between(
                        Kind::Reference,
                        &variant,
                        "fields split (s)",
                        split,
                        2.94,
                        3.06,
                        3,
                    ));
                }
                out.checks.push(Check::record(
                    &variant,
                    "fields merge (s)",
                    o.merge.unwrap_or(f64::NAN),
                    3,
                    "exact contact 2.5",
                ));
            }
            out.checks.push(Check::record(
                &variant,
                "rebound speed (m/s)",
                o.rebound,
                3,
                if fields {
                    "about 0.090-0.092"
                } else {
                    "about 0.097-0.099"
                },
            ));
            out.checks.push(Check::record(
                &variant,
                "peak compressive stress (Pa)",
                o.peak,
                3,
                if fields {
                    "about -143 to -157"
                } else {
                    "about -330"
                },
            ));
            peaks[usize::from(!fields)] = o.peak;
            if shape == ShapeFunction::Cpgimp {
                let tag = if fields { "fields" } else { "no fields" };
                vel.push(Series::line(
                    format!("bar 1, {tag}"),
                    o.history.iter().map(|h| (h.0, h.1)).collect(),
                ));
                vel.push(Series::line(
                    format!("bar 2, {tag}"),
                    o.history.iter().map(|h| (h.0, h.2)).collect(),
                ));
                stress.push(Series::line(
                    tag,
                    o.history.iter().map(|h| (h.0, h.3)).collect(),
                ));
            }
        }
        let (with, without) = (peaks[0], peaks[1]);
        out.checks.push(Check::holds(
            Kind::Reference,
            shape.name(),
            "peak stress with fields closer to -100 Pa",
            format!("{with:.0} vs {without:.0} Pa"),
            "|with + 100| < |without + 100|",
            (with + 100.0).abs() < (without + 100.0).abs(),
        ));
    }
    let exact_v = |t: f64, s: f64| {
        if t < 2.5 {
            0.1 * s
        } else if t < 3.0 {
            0.0
        } else {
            -0.1 * s
        }
    };
    let ts: Vec<f64> = (0..=360).map(|k| k as f64 * 0.01).collect();
    vel.push(Series::dashed(
        "bar 1, exact",
        ts.iter().map(|&t| (t, exact_v(t, 1.0))).collect(),
    ));
    vel.push(Series::dashed(
        "bar 2, exact",
        ts.iter().map(|&t| (t, exact_v(t, -1.0))).collect(),
    ));
    stress.push(Series::dashed(
        "exact",
        ts.iter()
            .map(|&t| (t, if (2.5..3.0).contains(&t) { -100.0 } else { 0.0 }))
            .collect(),
    ));
    out.plots = vec![vel, stress];
    out
}
