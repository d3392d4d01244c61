//! A stress-free point in free flight under gravity.

use super::stopped;
use crate::paper::{paper_grid, table_1_material, DT};
use crate::{Case, CaseResult, Check, Context, Plot, Series};
use granmpm_grid::ShapeFunction;
use granmpm_math::Vector;
use granmpm_solver::{MaterialPoint, MaterialPoints, Simulation, SimulationConfig};

/// The case.
pub const CASE: Case = Case {
    name: "free-flight",
    title: "a stress-free point under gravity follows the discrete ballistic path",
    about: "A lone gaseous point (1300 < 1400 kg/m3) thrown at 0.3 m/s under g = -9.81 m/s2, 1000 steps of \
2e-5 s, every variant, fields on. The update adds g dt to v and the new v dt to x, so \
x_n = x_0 + v_0 t_n + g dt^2 n (n + 1) / 2 exactly; the bound, 1e-12 relative to x_n, leaves room for \
1000 roundings. A point of a gas cloud whose domains of interaction do not overlap (19 points 2 cm apart, every \
point its own field) must fly the same path, bit for bit.",
    run,
};

const X0: f64 = -0.1;
const V0: f64 = 0.3;
const G: f64 = -9.81;
const STEPS: u64 = 1000;
const CLOUD: usize = 19;
const TRACED: usize = 4;

fn exact(n: u64) -> f64 {
    let n = n as f64;
    X0 + V0 * n * DT + G * DT * DT * n * (n + 1.0) / 2.0
}

fn simulation(
    shape: ShapeFunction,
    cloud: bool,
) -> Result<Simulation<1>, granmpm_solver::SolverError> {
    let mut pts = MaterialPoints::new();
    if cloud {
        // 19 points 2 cm apart; the traced one (index 4) at X0. Speeds differ
        // by at most 0.1 m/s, so over 0.02 s no gap (2 cm - V_c = 0.98 cm)
        // closes: every point stays its own field.
        for k in 0..CLOUD {
            let x = if k == TRACED {
                X0
            } else {
                -0.18 + 0.02 * k as f64
            };
            let v = if k == TRACED {
                V0
            } else {
                0.2 + 0.1 * (k % 3) as f64 / 2.0
            };
            pts.push(MaterialPoint::new([x], [0.011], 1300.0, [v], 0))?;
        }
    } else {
        pts.push(MaterialPoint::new([X0], [0.011], 1300.0, [V0], 0))?;
    }
    let config = SimulationConfig::new(shape, DT).with_gravity(Vector::new([G]));
    Simulation::new(config, paper_grid(0.01), vec![table_1_material()], pts)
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
        let (lone, cloud) = match (simulation(shape, false), simulation(shape, true)) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(e), _) | (_, Err(e)) => {
                out.checks.push(stopped(shape.name(), "set-up", &e));
                continue;
            }
        };
        let (mut lone, mut cloud) = (lone, cloud);
        let mut worst: f64 = 0.0;
        let mut identical = true;
        let mut fields = usize::MAX;
        let mut errors = Vec::new();
        for n in 1..=STEPS {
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
            shape.name(),
            "max relative error of x_n",
            worst,
            1e-12,
        ));
        out.checks.push(Check::holds(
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
            "bit-identical; 19 fields",
            identical && fields == CLOUD,
        ));
        plot.push(Series::line(shape.name(), errors));
    }
    out.plots.push(plot);
    out
}
