//! The paper's experiment 1 in 2D.

use super::{build, label, stopped};
use crate::movie::{By, Recorder};
use crate::paper::{first_shared_field_step, scenario_dir, RunError, Sample};
use crate::{Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_io::Scenario;

/// The case.
pub const CASE: Case = Case {
    name: "paper-1-2d",
    title: "experiment 1 in 2D: a disconnected square between two solids",
    about: "The paper's five points as squares in one row on a 1 cm grid (`paper/experiment-1-2d.toml`: side = the \
1D length, plane strain, nu = 0, 2000 steps of 2e-5 s). In 2D a domain of interaction is the particle domain \
scaled by sqrt(rho / rho_c) per axis, so point 3 (1300 kg/m3) reaches further than in 1D and the solids \
(1500 kg/m3) less far; the step at which point 3's field first holds another point is measured, per \
variant. Asserted, with fields: point 3's velocity is (0.5, 0) exactly (a bound of 1e-12) until that step, \
and the step comes within the run (the solids move towards it). Without fields, the step at which its velocity \
first changes is recorded: in uGIMP, cpGIMP and CPDI at once (its domain shares nodes with the solids'), in \
original MPM when a solid reaches a node of its cell.",
    dimensions: &[2],
    run,
};

/// What a 2D run recorded: point 3 after every step, its |v_y| after every
/// step, and (when asked for) the points by velocity field.
type Recorded = (Vec<Sample>, Vec<f64>, Option<Recorder>);

/// The 2D experiment in `shape`, fields on or off, with a `movie` or not.
fn recorded_2d(shape: ShapeFunction, fields: bool, movie: bool) -> Result<Recorded, RunError> {
    let path = scenario_dir().join("paper").join("experiment-1-2d.toml");
    let mut scenario = Scenario::load(&path)?;
    scenario.variant = shape;
    scenario.velocity_fields = fields;
    let setup = build::<2>(&scenario, &path)?;
    let mut sim = setup.simulation;
    let x0 = sim.points().position(WATCHED)[0];
    let mut samples = vec![Sample::of(&sim, WATCHED, x0)];
    let mut lateral = vec![sim.points().velocity(WATCHED)[1].abs()];
    let mut frames = movie.then(|| Recorder::new(&sim, setup.steps, 50, By::Field));
    for _ in 0..setup.steps {
        sim.step()?;
        samples.push(Sample::of(&sim, WATCHED, x0));
        lateral.push(sim.points().velocity(WATCHED)[1].abs());
        if let Some(r) = &mut frames {
            r.offer(&sim);
        }
    }
    Ok((samples, lateral, frames))
}

/// Point 3, the disconnected one.
const WATCHED: usize = 2;

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let mut plot = Plot::new(
        "paper-1-2d-velocity",
        "Experiment 1 in 2D: velocity of point 3",
        "time t (s)",
        "v_x of point 3 (m/s)",
    )
    .legend(Legend::LowerLeft);
    for shape in ShapeFunction::ALL {
        for fields in [true, false] {
            let variant = label(shape, fields);
            ctx.progress(&format!("paper-1-2d {variant}"));
            let movie = shape == ShapeFunction::Ugimp && fields;
            let (samples, lateral) = match recorded_2d(shape, fields, movie) {
                Ok((samples, lateral, frames)) => {
                    if let Some(frames) = frames {
                        out.movies.push(frames.movie(
                            "paper-1-2d-movie",
                            &format!("Experiment 1 in 2D, {variant}"),
                        ));
                    }
                    (samples, lateral)
                }
                Err(e) => {
                    out.checks.push(stopped(&variant, "run", &e));
                    continue;
                }
            };
            if fields {
                let merge = first_shared_field_step(&samples);
                out.checks.push(Check::holds(
                    Kind::Reference,
                    &variant,
                    "first step point 3 shares a field",
                    merge.map_or("never".to_string(), |m| format!("step {m}")),
                    "within the 2000 steps",
                    merge.is_some(),
                ));
                let upto = merge.map_or(samples.len() - 1, |m| m as usize);
                let dv = samples[..=upto]
                    .iter()
                    .zip(&lateral)
                    .map(|(x, vy)| (x.velocity - 0.5).abs().max(*vy))
                    .fold(0.0, f64::max);
                out.checks.push(Check::roundoff(
                    Kind::Reference,
                    &variant,
                    "max |v3 - (0.5, 0)| before then (m/s)",
                    dv,
                    1e-12,
                ));
            } else {
                let first = samples
                    .windows(2)
                    .find(|w| w[1].velocity != w[0].velocity)
                    .map(|w| w[0].step);
                out.checks.push(Check::record_count(
                    &variant,
                    "first step v3 changes",
                    first.map_or(-1, |s| s as i64),
                ));
            }
            out.checks.push(Check::roundoff(
                Kind::Reference,
                &variant,
                "max |v3_y| over the run (m/s; by symmetry about the row)",
                lateral.iter().fold(0.0, |m: f64, v| m.max(*v)),
                1e-12,
            ));
            if matches!(shape, ShapeFunction::Mpm | ShapeFunction::Cpgimp) {
                plot.push(Series::line(
                    variant.clone(),
                    samples.iter().map(|s| (s.time, s.velocity)).collect(),
                ));
            }
        }
    }
    out.plots.push(plot);
    out
}
