//! The validation cases, in the order of the report.

use crate::{Case, Check};
use granmpm_grid::ShapeFunction;
use granmpm_solver::{MaterialPoint, MaterialPoints, SolverError};

mod column;
mod free_flight;
mod impact;
mod mms;
mod paper_cases;
mod single_point;
mod stretch;
mod vibrating_bar;

/// Every case, in report order.
pub fn cases() -> Vec<Case> {
    vec![
        paper_cases::CASE_1,
        paper_cases::CASE_2,
        paper_cases::CASE_3,
        free_flight::CASE,
        stretch::CASE,
        single_point::CASE,
        vibrating_bar::CASE,
        mms::CASE,
        column::CASE,
        impact::CASE,
    ]
}

/// `mpm`, `cpgimp fields`, `cpdi no fields`, ...
pub(crate) fn label(shape: ShapeFunction, fields: bool) -> String {
    format!(
        "{} {}",
        shape.name(),
        if fields { "fields" } else { "no fields" }
    )
}

/// A run that should not have stopped, as a failed row.
pub(crate) fn stopped(variant: &str, metric: &str, error: &dyn std::fmt::Display) -> Check {
    Check::holds(
        variant,
        metric,
        format!("run stopped: {error}"),
        "runs to the end",
        false,
    )
}

/// The largest `|a_k - a_0|` of a series relative to `|a_0|` (absolute when `a_0 = 0`).
pub(crate) fn drift(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let mut it = values.into_iter();
    let first = it.next().unwrap_or(0.0);
    let d = it.map(|v| (v - first).abs()).fold(0.0, f64::max);
    (d, first.abs())
}

/// Fill `[a, b]` with `per_cell` points per cell of size `h` (centred in
/// equal sub-cells), density `rho`, velocity `v(X)` and material `material`.
pub(crate) fn fill(
    points: &mut MaterialPoints<1>,
    (a, b): (f64, f64),
    h: f64,
    per_cell: usize,
    rho: f64,
    v: impl Fn(f64) -> f64,
    material: usize,
) -> Result<(), SolverError> {
    let l = h / per_cell as f64;
    let n = ((b - a) / l).round() as usize;
    for k in 0..n {
        let x = a + (k as f64 + 0.5) * l;
        points.push(MaterialPoint::new([x], [l], rho, [v(x)], material))?;
    }
    Ok(())
}

/// `sqrt(sum_p V_p0 (u_p - u_exact(X_p))^2)`: the L2 norm of the displacement error.
pub(crate) fn l2_error(sim: &granmpm_solver::Simulation<1>, exact: impl Fn(f64) -> f64) -> f64 {
    let p = sim.points();
    (0..p.len())
        .map(|k| {
            let d = p.displacement(k)[0] - exact(p.initial_position(k)[0]);
            p.initial_volume(k) * d * d
        })
        .sum::<f64>()
        .sqrt()
}
