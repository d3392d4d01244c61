//! Uniform stretch of a bar until it disconnects.

use super::{build, regrid, scenario, stopped};
use crate::paper::RunError;
use crate::{Case, CaseResult, Check, Context, Kind, Plot, Series};
use granmpm_constitutive::Phase;
use granmpm_grid::ShapeFunction;

/// The case.
pub const CASE: Case = Case {
    name: "stretch",
    title: "uniform stretch: a bar disconnects at the critical density",
    about: "A bar of length 1 m centred on 0 (rho_0 = 1500, rho_c = 1400 kg/m3, E = 100 kPa, 2 points per \
cell, dt = 2e-5 s) given v = 10 x (1/s): `tests/scenarios/validation/stretch.toml`. The unloading waves from its free ends (c = 8.2 m/s) have not \
reached its middle half when it disconnects, near t = 7.1 ms.

- cpGIMP keeps the stretch uniform: every point of the middle half must turn gas at the same step on the \
2, 1 and 0.5 cm grids. An independent implementation of the reference step (issue 3 quotes it) gives step 357, at \
V/V_0 = 1.0716, just past rho_0/rho_c = 1.0714. Its velocity field must split off at the next step: \
every middle point alone in its field.
- In the other variants the first disconnections relieve the tension and the break localises. Every point \
that turns gas must do so at the first step its own V/V_0 exceeds rho_0/rho_c (after localisation one \
step can overshoot by much more than the nominal 2e-4 increment). The report gives where and when it \
breaks.",
    dimensions: &[1],
    run,
};

struct Outcome {
    /// Steps run.
    steps: u64,
    /// Per point: the step it first turned gas, and the first step its V/V_0 exceeded the ratio.
    first_gas: Vec<Option<u64>>,
    first_over: Vec<Option<u64>>,
    /// V/V_0 of each point at its first gas step.
    ratio_at_gas: Vec<f64>,
    /// Per point: alone in its field at the step after it turned gas.
    alone_next: Vec<bool>,
    x0: Vec<f64>,
}

fn simulate(shape: ShapeFunction, h: f64) -> Result<Outcome, RunError> {
    let (mut scenario, path) = scenario("stretch")?;
    scenario.variant = shape;
    let origin = scenario.grid.origin[0];
    regrid(&mut scenario, h, (origin, -origin), (0, 0));
    let setup = build::<1>(&scenario, &path)?;
    let (mut sim, steps) = (setup.simulation, setup.steps);
    let n = sim.points().len();
    // rho_0 / rho_c: V / V_0 beyond it means below the critical density.
    let ratio =
        scenario.blocks[0].density / scenario.materials[0].critical_density().unwrap_or(f64::NAN);
    let x0: Vec<f64> = (0..n).map(|p| sim.points().position(p)[0]).collect();
    let mut o = Outcome {
        steps,
        first_gas: vec![None; n],
        first_over: vec![None; n],
        ratio_at_gas: vec![0.0; n],
        alone_next: vec![false; n],
        x0,
    };
    for step in 0..steps {
        sim.step()?;
        let pts = sim.points();
        // Field sizes of this step are those assigned at its start; a point
        // that turned gas in the previous step must now be alone.
        let mut size = vec![0usize; sim.field_count()];
        for &f in pts.fields() {
            size[f as usize] += 1;
        }
        for p in 0..n {
            if step > 0 && o.first_gas[p] == Some(step - 1) {
                o.alone_next[p] = size[pts.field(p) as usize] == 1;
            }
            let r = pts.volume(p) / pts.initial_volume(p);
            if o.first_over[p].is_none() && r > ratio {
                o.first_over[p] = Some(step);
            }
            if o.first_gas[p].is_none() && pts.phase(p) == Phase::Gas {
                o.first_gas[p] = Some(step);
                o.ratio_at_gas[p] = r;
            }
        }
    }
    Ok(o)
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let grids: &[f64] = if ctx.quick {
        &[0.02, 0.01]
    } else {
        &[0.02, 0.01, 0.005]
    };
    let mut plot = Plot::new(
        "stretch",
        "Uniform stretch: step at which each point turns gas",
        "initial position X (m)",
        "step",
    );
    for shape in ShapeFunction::ALL {
        for &h in grids {
            let variant = format!("{} h = {} cm", shape.name(), h * 100.0);
            ctx.progress(&format!("stretch {variant}"));
            let o = match simulate(shape, h) {
                Ok(o) => o,
                Err(e) => {
                    out.checks.push(stopped(&variant, "run", &e));
                    continue;
                }
            };
            let middle: Vec<usize> = (0..o.x0.len()).filter(|&p| o.x0[p].abs() < 0.25).collect();
            let consistent = (0..o.x0.len())
                .all(|p| o.first_gas[p].is_none() || o.first_gas[p] == o.first_over[p]);
            out.checks.push(Check::holds(
                Kind::Reference,
                &variant,
                "each point turns gas when its V/V0 first exceeds 1.0714",
                if consistent {
                    "yes, every point".to_string()
                } else {
                    "no".to_string()
                },
                "every point",
                consistent,
            ));
            let gas: Vec<usize> = (0..o.x0.len())
                .filter(|&p| o.first_gas[p].is_some())
                .collect();
            if shape == ShapeFunction::Cpgimp {
                let steps: Vec<Option<u64>> = middle.iter().map(|&p| o.first_gas[p]).collect();
                let same = steps.iter().all(|&s| s == steps[0]);
                let step = steps[0].map_or(-1, |s| s as i64);
                out.checks.push(Check::holds(
                    Kind::Reference,
                    &variant,
                    "middle half turns gas at one step",
                    if same {
                        format!("all at step {step}")
                    } else {
                        "no".into()
                    },
                    "all at one step",
                    same,
                ));
                out.checks.push(Check::equal(
                    Kind::Reference,
                    &variant,
                    "step the middle half turns gas",
                    step,
                    357,
                ));
                let r = middle
                    .iter()
                    .map(|&p| o.ratio_at_gas[p])
                    .fold(0.0, f64::max);
                out.checks.push(Check::within(
                    Kind::Reference,
                    &variant,
                    "V/V0 at that step",
                    r,
                    1.0716,
                    1e-4,
                    5,
                ));
                let split = middle.iter().all(|&p| o.alone_next[p]);
                out.checks.push(Check::holds(
                    Kind::Reference,
                    &variant,
                    "middle points alone in their fields at the next step",
                    if split { "all" } else { "not all" },
                    "all",
                    split,
                ));
            } else if let Some(first) = gas.iter().filter_map(|&p| o.first_gas[p]).min() {
                let at: Vec<String> = gas
                    .iter()
                    .filter(|&&p| o.first_gas[p] == Some(first))
                    .map(|&p| format!("{:.4}", o.x0[p]))
                    .collect();
                out.notes.push(format!(
                    "{variant}: first break at step {first}, at X = {} m; {} of {} middle points turn gas within {} steps.",
                    at.join(", "),
                    middle.iter().filter(|&&p| o.first_gas[p].is_some()).count(),
                    middle.len(),
                    o.steps
                ));
                out.checks.push(Check::record(
                    &variant,
                    "first step a point turns gas",
                    first as f64,
                    3,
                    "localises",
                ));
            }
            if h == 0.01 {
                let pts: Vec<(f64, f64)> = gas
                    .iter()
                    .map(|&p| (o.x0[p], o.first_gas[p].unwrap_or(0) as f64))
                    .collect();
                plot.push(Series::markers(shape.name(), pts));
            }
        }
    }
    out.plots.push(plot);
    out
}
