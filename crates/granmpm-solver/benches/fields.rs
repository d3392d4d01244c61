//! What velocity fields cost in 2D and 3D: the step with fields off and on,
//! and the field assignment's time per point, as the points grow.
//!
//!     cargo bench -p granmpm-solver --bench fields            # 1e4, 1e5, 1e6 points
//!     cargo bench -p granmpm-solver --bench fields -- quick   # 1e4 and 1e5 only
//!
//! Cases, in 2D and 3D, uGIMP and cpGIMP: a dense block (2 points per cell
//! per axis, a density switch at rho_c = 1400 around a solid at 1500 kg/m3,
//! so the whole block is one velocity field) in a smooth shear, and a fully
//! disconnected cloud (one point in every other cell along each axis, at a
//! quarter of the critical density: every point its own field). Each figure
//! is the median of 5 repetitions, one thread. "fields share" is
//! `(t_on - t_off) / t_on`, what turning fields on adds to the step;
//! "assign/pt" is the field assignment alone (domains of interaction, broad
//! phase, union-find, labels) per point.
#![allow(missing_docs, clippy::print_stdout)]

use granmpm_constitutive::{DensitySwitch, LinearElastic, MaterialModel};
use granmpm_grid::{Grid, ShapeFunction};
use granmpm_math::Vector;
use granmpm_solver::{MaterialPoint, MaterialPoints, Simulation, SimulationConfig};
use std::time::Instant;

const REPS: usize = 5;

#[derive(Clone, Copy, PartialEq)]
enum Layout {
    Block,
    Cloud,
}

/// About `n` points in `D` dimensions.
fn build<const D: usize>(
    n: usize,
    layout: Layout,
    fields: bool,
    shape: ShapeFunction,
) -> Simulation<D> {
    let (e, rho_c) = (1e5, 1400.0);
    let side = (n as f64).powf(1.0 / D as f64).round() as usize;
    let h = 0.01;
    let mut pts = MaterialPoints::new();
    let cells;
    let count = side.pow(D as u32);
    match layout {
        Layout::Block => {
            cells = side / 2 + 4;
            for k in 0..count {
                let mut r = k;
                let x: [f64; D] = std::array::from_fn(|_| {
                    let j = r % side;
                    r /= side;
                    2.0 * h + (j as f64 + 0.5) * h / 2.0
                });
                let v: [f64; D] =
                    std::array::from_fn(|a| if a == 0 { 0.01 * x[D - 1] } else { 0.0 });
                pts.push(MaterialPoint::new(x, [h / 2.0; D], 1500.0, v, 0))
                    .unwrap();
            }
        }
        Layout::Cloud => {
            cells = 2 * side + 4;
            for k in 0..count {
                let mut r = k;
                let x: [f64; D] = std::array::from_fn(|_| {
                    let j = r % side;
                    r /= side;
                    (2 * j + 2) as f64 * h + 0.5 * h
                });
                let v: [f64; D] =
                    std::array::from_fn(|a| if (k + a) % 2 == 0 { 0.01 } else { -0.01 });
                pts.push(MaterialPoint::new(x, [0.2 * h; D], 0.25 * rho_c, v, 0))
                    .unwrap();
            }
        }
    }
    let grid = Grid::new(Vector::zeros(), h, [cells; D]).unwrap();
    let material: MaterialModel = DensitySwitch::new(rho_c, LinearElastic::new(e, 0.3).unwrap())
        .unwrap()
        .into();
    let dt = 0.2 * h / (2.0 * e / 1500.0_f64).sqrt();
    let config = SimulationConfig::new(shape, dt).with_velocity_fields(fields);
    Simulation::new(config, grid, vec![material], pts).unwrap()
}

/// Median seconds per step, and the field assignment's seconds per step.
fn measure<const D: usize>(
    n: usize,
    layout: Layout,
    fields: bool,
    shape: ShapeFunction,
) -> (usize, f64, f64) {
    let mut sim = build::<D>(n, layout, fields, shape);
    let points = sim.points().len();
    let steps = (2_000_000 / points as u64).clamp(2, 200);
    sim.run(2).unwrap();
    let before = sim.timings();
    let mut per_step = Vec::new();
    for _ in 0..REPS {
        let t = Instant::now();
        sim.run(steps).unwrap();
        per_step.push(t.elapsed().as_secs_f64() / steps as f64);
    }
    per_step.sort_by(f64::total_cmp);
    let assign =
        (sim.timings().fields - before.fields).as_secs_f64() / (REPS as u64 * steps) as f64;
    (points, per_step[REPS / 2], assign)
}

fn table<const D: usize>(sizes: &[usize]) {
    for &n in sizes {
        for (layout, name) in [(Layout::Block, "block"), (Layout::Cloud, "cloud")] {
            for shape in [ShapeFunction::Ugimp, ShapeFunction::Cpgimp] {
                let (points, off, _) = measure::<D>(n, layout, false, shape);
                let (_, on, assign) = measure::<D>(n, layout, true, shape);
                println!(
                    "{D}D {points:>9} {name:<6} {:<7} {:>12.3e} {:>12.3e} {:>12.1}% {:>12.1}",
                    shape.name(),
                    points as f64 / off,
                    points as f64 / on,
                    100.0 * (on - off) / on,
                    1e9 * assign / points as f64,
                );
            }
        }
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let sizes: &[usize] = if quick {
        &[10_000, 100_000]
    } else {
        &[10_000, 100_000, 1_000_000]
    };
    println!(
        "granmpm velocity fields in 2D and 3D, {} logical CPUs, one thread; median of {REPS} repetitions",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!(
        "{:<2} {:>9} {:<6} {:<7} {:>12} {:>12} {:>13} {:>12}",
        "D",
        "points",
        "layout",
        "variant",
        "off pt-st/s",
        "on pt-st/s",
        "fields share",
        "assign ns/pt"
    );
    table::<2>(sizes);
    table::<3>(sizes);
}
