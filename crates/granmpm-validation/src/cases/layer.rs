//! An infinite layer on a slope: the set-up the chute and slope cases share.
//!
//! A block `H` deep and 4 cells long on a grid periodic along x, its base
//! the three lowest node layers (fixed, or a box the scenario names), and
//! gravity tilted by the slope angle. [`regrid`] puts the layer on cells of
//! `H / n`; [`incline`] sets the slope.

use granmpm_io::Scenario;
use granmpm_solver::Simulation;

/// The cells along the slope (the period is 4 h).
const CELLS_ALONG: usize = 4;

/// The layer's depth `H` (m): the top of its block.
pub(crate) fn depth(s: &Scenario) -> f64 {
    s.blocks[0].upper[1]
}

/// Put the layer on cells of `H / n`, two ghost layers below its base, with
/// `dt = cfl h / c` (c the P-wave speed of the first material).
pub(crate) fn regrid(s: &mut Scenario, n: usize, cfl: f64) {
    let height = depth(s);
    let h = height / n as f64;
    let length = CELLS_ALONG as f64 * h;
    s.grid.spacing = h;
    s.grid.origin = vec![0.0, -2.0 * h];
    s.grid.cells = vec![CELLS_ALONG, n + 6];
    s.blocks[0].lower = vec![0.0, 0.0];
    s.blocks[0].upper = vec![length, height];
    for f in &mut s.fixed {
        f.lower = Some(vec![0.0, -2.0 * h]);
        f.upper = Some(vec![length, 0.0]);
    }
    s.dt = super::wave_dt(s, h, cfl);
}

/// Tilt gravity of magnitude `g` to the slope `theta` (degrees): `g (sin, -cos)`.
pub(crate) fn incline(s: &mut Scenario, g: f64, theta: f64) {
    let t = theta.to_radians();
    s.gravity = Some(vec![g * t.sin(), -g * t.cos()]);
}

/// The slope (degrees) and magnitude of a scenario's gravity.
pub(crate) fn slope_of(s: &Scenario) -> (f64, f64) {
    let g = s.gravity.as_deref().unwrap_or(&[0.0, 0.0]);
    (g[0].atan2(-g[1]).to_degrees(), g[0].hypot(g[1]))
}

/// The displacement along the slope from `before` to `after`, taken
/// across the seam the short way (the period is `period`).
pub(crate) fn along(before: f64, after: f64, period: f64) -> f64 {
    (after - before + 0.5 * period).rem_euclid(period) - 0.5 * period
}

/// The period along the slope of a layer's simulation.
pub(crate) fn period(sim: &Simulation<2>) -> f64 {
    sim.grid().spacing() * sim.grid().cells()[0] as f64
}

/// The mean velocity along the slope.
pub(crate) fn mean_velocity(sim: &Simulation<2>) -> f64 {
    let p = sim.points();
    let (mut mv, mut m) = (0.0, 0.0);
    for k in 0..p.len() {
        mv += p.mass(k) * p.velocity(k)[0];
        m += p.mass(k);
    }
    mv / m
}
