//! A stress-free point in free flight under gravity.

use super::{build, scenario, stopped};
use crate::paper::RunError;
use crate::{Case, CaseResult, Check, Context, Kind, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_io::Setup;
use granmpm_math::Vector;

/// The case.
pub const CASE: Case = Case {
    name: "free-flight",
    title: "a stress-free point under gravity follows the discrete ballistic path",
    about: "A lone gaseous point (1300 < 1400 kg/m3) thrown at 0.3 m/s under g = -9.81 m/s2, 1000 steps of \
2e-5 s, every variant, fields on (`tests/scenarios/validation/free-flight.toml`). The update adds g dt to v \
and the new v dt to x, so x_n = x_0 + v_0 t_n + g dt^2 n (n + 1) / 2 exactly; the bound, 1e-12 relative to \
x_n, leaves room for 1000 roundings. A point of a gas cloud whose domains of interaction do not overlap \
(`free-flight-cloud.toml`: 19 points 2 cm apart, every point its own field) must fly the same path, bit \
for bit.

In 2D and 3D (`free-flight-2d.toml`, `free-flight-3d.toml`): a block of gas at 1000 kg/m3 (200 and 768 \
points, 2 points per cell per axis) thrown with a spin (v = v0 + omega x (x - c)) under an oblique gravity, \
every variant, fields on. The domains of interaction are (1000 / 1400)^(1/D) of the particle domains, so \
every point is its own field (asserted at every step), and every point must follow the same discrete \
path, |x_n - exact| / |exact| <= 1e-12 (Euclidean norms), although neighbours share grid nodes.",
    dimensions: &[1, 2, 3],
    run,
};

/// The traced point of `free-flight-cloud.toml` (its CSV file's fifth row).
const TRACED: usize = 4;

/// The lone point and the cloud, from their scenario files, in variant `shape`.
fn simulations(shape: ShapeFunction) -> Result<(Setup<1>, Setup<1>), RunError> {
    let (mut lone, lone_path) = scenario("free-flight")?;
    let (mut cloud, cloud_path) = scenario("free-flight-cloud")?;
    lone.variant = shape;
    cloud.variant = shape;
    Ok((build(&lone, &lone_path)?, build(&cloud, &cloud_path)?))
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let mut plot = Plot::new(
        "free-flight",
        "Free flight: position error against the discrete ballistic path",
        "step n",
        "|x_n - exact| / |exact|",
    );
    for shape in ShapeFunction::ALL {
        ctx.progress(&format!("free-flight {}", shape.name()));
        let (lone, cloud) = match simulations(shape) {
            Ok(s) => s,
            Err(e) => {
                out.checks.push(stopped(shape.name(), "set-up", &e));
                continue;
            }
        };
        let (steps, cloud_size) = (lone.steps, cloud.simulation.points().len());
        let (mut lone, mut cloud) = (lone.simulation, cloud.simulation);
        let (x0, v0) = (lone.points().position(0)[0], lone.points().velocity(0)[0]);
        let (g, dt) = (lone.config().gravity[0], lone.config().dt);
        let exact = |n: u64| {
            let n = n as f64;
            x0 + v0 * n * dt + g * dt * dt * n * (n + 1.0) / 2.0
        };
        let mut worst: f64 = 0.0;
        let mut identical = true;
        let mut fields = usize::MAX;
        let mut errors = Vec::new();
        for n in 1..=steps {
            if let Err(e) = lone.step().and_then(|_| cloud.step()) {
                out.checks.push(stopped(shape.name(), "run", &e));
                break;
            }
            let x = exact(n);
            let err = (lone.points().position(0)[0] - x).abs() / x.abs();
            worst = worst.max(err);
            errors.push((n as f64, err.max(1e-18)));
            identical &= cloud.points().position(TRACED) == lone.points().position(0)
                && cloud.points().velocity(TRACED) == lone.points().velocity(0);
            fields = fields.min(cloud.field_count());
        }
        out.checks.push(Check::roundoff(
            Kind::Reference,
            shape.name(),
            "max relative error of x_n",
            worst,
            1e-12,
        ));
        out.checks.push(Check::holds(
            Kind::Consistency,
            shape.name(),
            "cloud point flies the same path",
            format!(
                "{}; at least {fields} fields",
                if identical {
                    "bit-identical"
                } else {
                    "differs"
                }
            ),
            &format!("bit-identical; {cloud_size} fields"),
            identical && fields == cloud_size,
        ));
        plot.push(Series::line(shape.name(), errors));
    }
    cloud::<2>(ctx, "free-flight-2d", &mut out, &mut plot);
    cloud::<3>(ctx, "free-flight-3d", &mut out, &mut plot);
    out.plots.push(plot);
    out
}

/// A block of gas in `D` dimensions, every variant: every point on its
/// discrete ballistic path, and every point its own field at every step.
fn cloud<const D: usize>(ctx: &mut Context, name: &str, out: &mut CaseResult, plot: &mut Plot) {
    for shape in ShapeFunction::ALL {
        let variant = format!("{} {D}D", shape.name());
        ctx.progress(&format!("{name} {}", shape.name()));
        let setup = scenario(name).and_then(|(mut s, path)| {
            s.variant = shape;
            build::<D>(&s, &path)
        });
        let setup = match setup {
            Ok(s) => s,
            Err(e) => {
                out.checks.push(stopped(&variant, "set-up", &e));
                continue;
            }
        };
        let (steps, mut sim) = (setup.steps, setup.simulation);
        let n = sim.points().len();
        let x0: Vec<Vector<D>> = sim.points().positions().to_vec();
        let v0: Vec<Vector<D>> = sim.points().velocities().to_vec();
        let (g, dt) = (sim.config().gravity, sim.config().dt);
        let mut worst: f64 = 0.0;
        let mut fewest = usize::MAX;
        let mut errors = Vec::new();
        for k in 1..=steps {
            if let Err(e) = sim.step() {
                out.checks.push(stopped(&variant, "run", &e));
                break;
            }
            let kf = k as f64;
            let mut step_worst: f64 = 0.0;
            for p in 0..n {
                let exact = x0[p] + v0[p] * (kf * dt) + g * (dt * dt * kf * (kf + 1.0) / 2.0);
                let err = (sim.points().position(p) - exact).norm() / exact.norm();
                step_worst = step_worst.max(err);
            }
            worst = worst.max(step_worst);
            fewest = fewest.min(sim.field_count());
            errors.push((kf, step_worst.max(1e-18)));
        }
        out.checks.push(Check::roundoff(
            Kind::Reference,
            &variant,
            "max relative error of x_n, every point",
            worst,
            1e-12,
        ));
        out.checks.push(Check::equal(
            Kind::Reference,
            &variant,
            "fewest velocity fields in a step",
            fewest as i64,
            n as i64,
        ));
        if shape == ShapeFunction::Cpdi {
            plot.push(Series::line(format!("cpdi {D}D (worst point)"), errors));
        }
    }
}
