//! The paper's experiments 1-3 (figures 3-8).

use super::{drift, label, stopped};
use crate::paper::*;
use crate::{Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_solver::Simulation;

/// Experiment 1 (figures 3-5).
pub const CASE_1: Case = Case {
    name: "paper-1",
    title: "a disconnected point between two solids (figures 3-5)",
    about: "Five points on a 1 cm grid: 1-2 a solid moving left, 3 disconnected (1300 < 1400 kg/m3) moving \
right at 0.5 m/s, 4-5 a solid moving left. 2000 steps of 2e-5 s, all four variants, velocity fields on \
and off.

- With fields, point 3 is alone in its field and stress-free, so its nodal force is exactly zero: its \
velocity must stay 0.5 to 1e-12 until its field first holds another point. The step at which that \
happens is compared with an independent implementation of the reference step, whose figures issue 2 quotes (1352; 1351 in CPDI).
- Original MPM without fields: point 3 shares a node with point 2 for the first ~50 steps and is pushed \
by about 0.1 %. It is then constant and changes again at step 1053. Both are the independent \
implementation's figures.
- GIMP and CPDI without fields: the particle domains never disconnect, so the velocity changes at every \
step after step 0 (at step 0 every stress is zero).
- The largest difference of point 3's displacement between MPM and cpGIMP is about 0.0107 m without \
fields and about 0.0016 m with them (the independent implementation). The bound is one unit of the \
last quoted digit.
- Momentum, with no gravity and no fixed nodes: conserved to 1e-12 relative (round-off of sums of order one).",
    dimensions: &[1],
    run: experiment_1_case,
};

/// Experiment 2 (figures 6-7).
pub const CASE_2: Case = Case {
    name: "paper-2",
    title: "grid dependency of two gaseous points (figures 6-7)",
    about: "Two gaseous points 2 cm apart, point 1 moving at point 2 at 0.5 m/s, on grids of 2, 1, 0.8 and \
0.5 cm; original MPM and cpGIMP, fields on and off, 1500 steps.

- Grid spread: the largest, over time, of (max - min over the 2, 1 and 0.8 cm grids) of point 1's \
displacement. The independent implementation gives about 0.0043 m (MPM, no fields), 0.0019 (MPM, fields), \
0.0023 (cpGIMP, no fields), 0.0006 (cpGIMP, fields). The bound is one unit of the last quoted digit.
- With fields, both points fly free until their domains of interaction first overlap, at step 979, \
so all four grids agree to round-off. A path of ~1000 increments of a few ulps of |x| < 0.02 m gives \
the bound 1e-14 m.",
    dimensions: &[1],
    run: experiment_2_case,
};

/// Experiment 3 (figure 8).
pub const CASE_3: Case = Case {
    name: "paper-3",
    title: "a gap inside the solid (figure 8)",
    about: "Two solid groups, A (2 points moving right) and B (3 points moving left), a gap between their \
domains of interaction. 2500 steps on a 1 cm grid, all four variants.

- With fields, the run of A and B together equals, bit for bit, the runs of A alone and of B alone, for \
as long as no domain of interaction of A overlaps one of B. A gap means no interaction at all.
- Without fields, they differ: the groups feel each other through shared grid nodes.",
    dimensions: &[1],
    run: experiment_3_case,
};

fn experiment_1_case(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let mut runs = Vec::new();
    for shape in ShapeFunction::ALL {
        for fields in [false, true] {
            ctx.progress(&format!("paper-1 {}", label(shape, fields)));
            let samples = recorded(EXPERIMENT_1, shape, fields, None, 2);
            match samples {
                Ok(s) => runs.push((shape, fields, s)),
                Err(e) => out.checks.push(stopped(&label(shape, fields), "run", &e)),
            }
        }
    }
    let get = |shape, fields| {
        runs.iter()
            .find(|r| r.0 == shape && r.1 == fields)
            .map(|r| &r.2)
    };
    for (shape, expected) in [
        (ShapeFunction::Mpm, 1352),
        (ShapeFunction::Ugimp, 1352),
        (ShapeFunction::Cpgimp, 1352),
        (ShapeFunction::Cpdi, 1351),
    ] {
        let Some(s) = get(shape, true) else { continue };
        let variant = label(shape, true);
        let merge = first_shared_field_step(s);
        out.checks.push(Check::equal(
            Kind::Reference,
            &variant,
            "first step point 3 shares a field",
            merge.map_or(-1, |m| m as i64),
            expected,
        ));
        let upto = merge.map_or(s.len() - 1, |m| m as usize);
        let dv = s[..=upto]
            .iter()
            .map(|x| (x.velocity - 0.5).abs())
            .fold(0.0, f64::max);
        out.checks.push(Check::roundoff(
            Kind::Reference,
            &variant,
            "max |v3 - 0.5| before then (m/s)",
            dv,
            1e-12,
        ));
    }
    if let Some(s) = get(ShapeFunction::Mpm, false) {
        let variant = label(ShapeFunction::Mpm, false);
        let changes: Vec<u64> = s
            .windows(2)
            .filter(|w| w[1].velocity != w[0].velocity)
            .map(|w| w[0].step)
            .collect();
        let last_early = changes
            .iter()
            .copied()
            .filter(|&k| k < 500)
            .max()
            .unwrap_or(0);
        let next = changes.iter().copied().find(|&k| k >= 500);
        let rel = (s[60].velocity - 0.5).abs() / 0.5;
        out.checks.push(Check::between(
            Kind::Reference,
            &variant,
            "relative change of v3 by step 60",
            rel,
            5e-4,
            2e-3,
            3,
        ));
        out.checks.push(Check::holds(
            Kind::Reference,
            &variant,
            "last step of the early changes",
            format!("step {last_early}"),
            "<= 60",
            last_early <= 60,
        ));
        out.checks.push(Check::equal(
            Kind::Reference,
            &variant,
            "next step v3 changes",
            next.map_or(-1, |k| k as i64),
            1053,
        ));
    }
    for shape in [
        ShapeFunction::Ugimp,
        ShapeFunction::Cpgimp,
        ShapeFunction::Cpdi,
    ] {
        let Some(s) = get(shape, false) else { continue };
        let unchanged = s[1..]
            .windows(2)
            .filter(|w| w[1].velocity == w[0].velocity)
            .count();
        let step0 = s[1].velocity == s[0].velocity;
        out.checks.push(Check::holds(
            Kind::Reference,
            &label(shape, false),
            "v3 changes at every step after step 0",
            format!(
                "unchanged at {unchanged} of 1999 steps; step 0 {}",
                if step0 { "unchanged" } else { "changed" }
            ),
            "0 unchanged; step 0 unchanged",
            unchanged == 0 && step0,
        ));
    }
    for (fields, expected) in [(false, 0.0107), (true, 0.0016)] {
        if let (Some(a), Some(b)) = (
            get(ShapeFunction::Mpm, fields),
            get(ShapeFunction::Cpgimp, fields),
        ) {
            let d = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x.displacement - y.displacement).abs())
                .fold(0.0, f64::max);
            let variant = format!(
                "mpm vs cpgimp {}",
                if fields { "fields" } else { "no fields" }
            );
            out.checks.push(Check::within(
                Kind::Reference,
                &variant,
                "max |d3 difference| (m)",
                d,
                expected,
                1e-4,
                4,
            ));
        }
    }
    let worst = runs
        .iter()
        .map(|(_, _, s)| {
            let (d, scale) = drift(s.iter().map(|x| x.momentum));
            d / scale
        })
        .fold(0.0, f64::max);
    out.checks.push(Check::roundoff(
        Kind::Reference,
        "all",
        "momentum drift (relative)",
        worst,
        1e-12,
    ));
    let t = |s: &Sample| s.time;
    let mut fig4 = Plot::new(
        "paper-1-velocity",
        "Experiment 1: velocity of point 3 (figure 4)",
        "time t (s)",
        "velocity v3 (m/s)",
    )
    .legend(Legend::LowerLeft);
    let mut fig5 = Plot::new(
        "paper-1-displacement",
        "Experiment 1: displacement of point 3 (figure 5)",
        "time t (s)",
        "displacement d3 (m)",
    )
    .legend(Legend::UpperLeft);
    let mut all = Plot::new(
        "paper-1-velocity-all",
        "Experiment 1: velocity of point 3, all variants",
        "time t (s)",
        "velocity v3 (m/s)",
    )
    .legend(Legend::LowerLeft);
    for (shape, fields, s) in &runs {
        let v: Vec<_> = s.iter().map(|x| (t(x), x.velocity)).collect();
        if matches!(shape, ShapeFunction::Mpm | ShapeFunction::Cpgimp) {
            fig4.push(Series::line(label(*shape, *fields), v.clone()));
            fig5.push(Series::line(
                label(*shape, *fields),
                s.iter().map(|x| (t(x), x.displacement)).collect(),
            ));
        }
        all.push(Series::line(label(*shape, *fields), v));
    }
    out.plots = vec![fig4, fig5, all];
    out
}

/// The largest, over time, of (max over runs - min over runs) of the displacement.
fn spread(runs: &[&Vec<Sample>]) -> f64 {
    (0..runs[0].len())
        .map(|k| {
            let d = runs.iter().map(|r| r[k].displacement);
            d.clone().fold(f64::NEG_INFINITY, f64::max) - d.fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

fn experiment_2_case(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    for shape in [ShapeFunction::Mpm, ShapeFunction::Cpgimp] {
        let mut fig = Plot::new(
            &format!("paper-2-{}", shape.name()),
            &format!(
                "Experiment 2: displacement of point 1, {} (figure 7)",
                shape.name()
            ),
            "time t (s)",
            "displacement d1 (m)",
        )
        .legend(Legend::UpperLeft);
        for (fields, expected) in [
            (
                false,
                if shape == ShapeFunction::Mpm {
                    0.0043
                } else {
                    0.0023
                },
            ),
            (
                true,
                if shape == ShapeFunction::Mpm {
                    0.0019
                } else {
                    0.0006
                },
            ),
        ] {
            let variant = label(shape, fields);
            ctx.progress(&format!("paper-2 {variant}"));
            let mut runs = Vec::new();
            for h in EXPERIMENT_2_SPACINGS {
                match recorded(EXPERIMENT_2, shape, fields, Some(h), 0) {
                    Ok(s) => runs.push((h, s)),
                    Err(e) => out
                        .checks
                        .push(stopped(&variant, &format!("run h = {h}"), &e)),
                }
            }
            if runs.len() < EXPERIMENT_2_SPACINGS.len() {
                continue;
            }
            let coarse: Vec<&Vec<Sample>> = runs[..3].iter().map(|r| &r.1).collect();
            out.checks.push(Check::within(
                Kind::Reference,
                &variant,
                "grid spread, 2/1/0.8 cm (m)",
                spread(&coarse),
                expected,
                1e-4,
                3,
            ));
            if fields {
                let merges: Vec<_> = runs.iter().map(|r| first_shared_field_step(&r.1)).collect();
                let all_979 = merges.iter().all(|&m| m == Some(979));
                let seen: Vec<String> = merges
                    .iter()
                    .map(|m| m.map_or("never".into(), |k| k.to_string()))
                    .collect();
                out.checks.push(Check::holds(
                    Kind::Reference,
                    &variant,
                    "step the domains first overlap, each grid",
                    seen.join(", "),
                    "979 on all",
                    all_979,
                ));
                let before = 979.min(runs[0].1.len() - 1);
                let d = (0..=before)
                    .flat_map(|k| runs[1..].iter().map(move |r| (k, r)))
                    .map(|(k, r)| (r.1[k].displacement - runs[0].1[k].displacement).abs())
                    .fold(0.0, f64::max);
                out.checks.push(Check::roundoff(
                    Kind::Consistency,
                    &variant,
                    "grids differ before step 979 (m)",
                    d,
                    1e-14,
                ));
            }
            let worst = runs
                .iter()
                .map(|r| {
                    let (d, s) = drift(r.1.iter().map(|x| x.momentum));
                    d / s
                })
                .fold(0.0, f64::max);
            out.checks.push(Check::roundoff(
                Kind::Reference,
                &variant,
                "momentum drift (relative)",
                worst,
                1e-12,
            ));
            for (h, s) in &runs {
                let name = format!(
                    "{} h = {} cm",
                    if fields { "fields" } else { "no fields" },
                    h * 100.0
                );
                fig.push(Series::line(
                    name,
                    s.iter().map(|x| (x.time, x.displacement)).collect(),
                ));
            }
        }
        out.plots.push(fig);
    }
    out
}

/// Whether point `p` of `both` has the very same state as point `q` of `alone`.
fn same(both: &Simulation<1>, p: usize, alone: &Simulation<1>, q: usize) -> bool {
    let (a, b) = (both.points(), alone.points());
    a.position(p) == b.position(q)
        && a.velocity(p) == b.velocity(q)
        && a.stress(p) == b.stress(q)
        && a.volume(p) == b.volume(q)
        && a.phase(p) == b.phase(q)
}

fn experiment_3_case(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let na = EXPERIMENT_3_A.len();
    for shape in ShapeFunction::ALL {
        for fields in [true, false] {
            let variant = label(shape, fields);
            ctx.progress(&format!("paper-3 {variant}"));
            let setups = (
                experiment(EXPERIMENT_3, shape, fields, None, None),
                experiment(EXPERIMENT_3, shape, fields, None, Some(EXPERIMENT_3_A)),
                experiment(EXPERIMENT_3, shape, fields, None, Some(EXPERIMENT_3_B)),
            );
            let (Ok(both), Ok(a), Ok(b)) = setups else {
                out.checks.push(Check::holds(
                    Kind::Reference,
                    &variant,
                    "set-up",
                    "failed",
                    "ok",
                    false,
                ));
                continue;
            };
            let steps = both.steps;
            let (mut both, mut a, mut b) = (both.simulation, a.simulation, b.simulation);
            let n = both.points().len();
            let mut identical = steps;
            let mut merged = None;
            let mut paths: Vec<Vec<(f64, f64)>> = vec![Vec::new(); n];
            for step in 0..steps {
                if let Err(e) = both.step().and_then(|_| a.step()).and_then(|_| b.step()) {
                    out.checks.push(stopped(&variant, "run", &e));
                    break;
                }
                for (p, path) in paths.iter_mut().enumerate() {
                    path.push((both.time(), both.points().position(p)[0]));
                }
                let f = both.points().fields();
                if fields && merged.is_none() && f[..na].iter().any(|x| f[na..].contains(x)) {
                    merged = Some(step);
                }
                let equal = (0..na).all(|p| same(&both, p, &a, p))
                    && (0..n - na).all(|q| same(&both, na + q, &b, q));
                if !equal && identical == steps {
                    identical = step;
                }
            }
            if fields {
                let limit = merged.unwrap_or(steps);
                out.checks.push(Check::holds(
                    Kind::Consistency,
                    &variant,
                    "A+B equals A and B alone, bit for bit",
                    format!(
                        "identical for {} steps; A and B {}",
                        identical.min(limit),
                        merged.map_or("never share a field".into(), |m| format!(
                            "share a field from step {m}"
                        ))
                    ),
                    "identical until A and B share a field",
                    identical >= limit,
                ));
                if shape == ShapeFunction::Cpgimp {
                    let mut fig = Plot::new(
                        "paper-3-positions",
                        "Experiment 3: positions of the points, cpGIMP with fields (figure 8)",
                        "time t (s)",
                        "position x (m)",
                    );
                    for (p, path) in paths.into_iter().enumerate() {
                        let group = if p < na {
                            format!("A{}", p + 1)
                        } else {
                            format!("B{}", p - na + 1)
                        };
                        fig.push(Series::line(group, path));
                    }
                    out.plots.push(fig);
                }
            } else {
                out.checks.push(Check::holds(
                    Kind::Consistency,
                    &variant,
                    "A+B differs from A and B alone",
                    if identical < steps {
                        format!("first difference at step {identical}")
                    } else {
                        "never".into()
                    },
                    "differs within the run",
                    identical < steps,
                ));
            }
        }
    }
    out
}
