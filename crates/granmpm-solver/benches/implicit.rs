//! The implicit integrator's cost: a 2D quasi-static column under its own
//! weight, as the points grow.
//!
//!     cargo bench -p granmpm-solver --bench implicit            # 1e4, 1e5, 1e6 points
//!     cargo bench -p granmpm-solver --bench implicit -- quick   # 1e4 and 1e5 only
//!
//! (The LU rows stop at 1e5 points: at 1e6 faer's LU took all 24 GiB.)
//!
//! The column: plane strain, E = 10 MPa, nu = 0.3, rho = 2000, twice as
//! tall as wide, linear elastic (hypoelastic: the Jaumann rate and the
//! current configuration make its tangent non-symmetric once stressed, so
//! faer's LU solves it) or neo-Hookean (hyperelastic: a symmetric positive
//! definite tangent, faer's Cholesky), 2 x 2 points per cell, cpGIMP, one velocity
//! field, base fixed, sides on rollers, gravity 10 m/s^2 ramped over 2
//! quasi-static load steps (the second step starts from the first's
//! equilibrium). Per size: the Newton iterations per step, the time per step
//! in the residual and tangent (every point's update and consistent
//! tangent, the assembly) and in faer's sparse Cholesky or LU
//! (factorisations and solves), the degrees of freedom and stored entries,
//! and the heap the simulation holds after the run (with the Cholesky
//! factor's values, kept for the next factorisation; faer's LU is freed
//! after each solve). One thread (faer runs sequentially in this build). Where every
//! factorisation is a Cholesky, the flops it took (AMD's count for the
//! ordering) and the solve time per flop: the solve's time grows no faster
//! than its cost while that figure does not grow.
#![allow(missing_docs, clippy::print_stdout)]

use granmpm_constitutive::{LinearElastic, MaterialModel, NeoHookean};
use granmpm_grid::{Grid, ShapeFunction};
use granmpm_math::Vector;
use granmpm_solver::{Integrator, MaterialPoint, MaterialPoints, Simulation, SimulationConfig};
use std::time::Instant;

/// A column of about `n` points of `model`.
fn column(n: usize, model: MaterialModel) -> Simulation<2> {
    // width w cells, height 2w cells, 4 points per cell: 8 w^2 points.
    let w = ((n as f64 / 8.0).sqrt().round() as usize).max(2);
    let h = 1.0 / w as f64;
    let grid = Grid::<2>::new(Vector::new([-h, -h]), h, [w + 2, 2 * w + 3]).expect("grid");
    let mut points = MaterialPoints::with_capacity(8 * w * w);
    for j in 0..4 * w {
        for i in 0..2 * w {
            let x = [(i as f64 + 0.5) * h / 2.0, (j as f64 + 0.5) * h / 2.0];
            points
                .push(MaterialPoint::new(
                    x,
                    [h / 2.0, h / 2.0],
                    2000.0,
                    [0.0, 0.0],
                    0,
                ))
                .expect("point");
        }
    }
    let config = SimulationConfig::new(ShapeFunction::Cpgimp, 1.0)
        .with_velocity_fields(false)
        .with_gravity(Vector::new([0.0, -10.0]))
        .with_integrator(Integrator::QuasiStatic)
        .with_gravity_ramp(2);
    let mut sim = Simulation::new(config, grid, vec![model], points).expect("simulation");
    let node = |i: usize, j: usize| sim.grid().node_index([i, j]).expect("a node of the grid");
    let (mut base, mut sides) = (Vec::new(), Vec::new());
    for i in 0..=w + 2 {
        // The base (y = 0) and the ghost row below it hold.
        base.extend([node(i, 0), node(i, 1)]);
    }
    for j in 0..=2 * w + 3 {
        // The column's sides (x = 0 and x = 1) are rollers.
        sides.extend([node(1, j), node(w + 1, j)]);
    }
    for n in base {
        sim.fix_node(n, [true, true]).expect("base");
    }
    for n in sides {
        sim.fix_node(n, [true, false]).expect("roller");
    }
    sim
}

/// The most points the LU rows run at: at 1e6 points (525,000 dofs)
/// faer's LU of this column, ordered by COLAMD, did not fit in 24 GiB.
const LU_MOST: usize = 100_000;

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let sizes: &[usize] = if quick {
        &[10_000, 100_000]
    } else {
        &[10_000, 100_000, 1_000_000]
    };
    println!(
        "granmpm implicit: 2D quasi-static column (cpGIMP, plane strain), 2 load steps, one thread"
    );
    println!(
        "{:>13} {:>9} {:>9} {:>11} {:>11} {:>12} {:>12} {:>13} {:>10} {:>11}",
        "model, solver",
        "points",
        "dofs",
        "nonzeros",
        "newton/st",
        "assemble s/st",
        "solve s/st",
        "solve us/dof",
        "bytes/pt",
        "stress err"
    );
    let models = [
        (
            "linear, LU",
            MaterialModel::from(LinearElastic::new(1e7, 0.3).expect("model")),
        ),
        (
            "neo-Hookean",
            MaterialModel::from(NeoHookean::new(1e7, 0.3).expect("model")),
        ),
    ];
    for &n in sizes {
        for (name, model) in &models {
            if n > LU_MOST && name.ends_with("LU") {
                println!(
                    "{name:>13} {n:>9} points: not run (faer's LU fill at 1e6 points took the \
                     machine's 24 GiB and the run was killed; Cholesky's fits)"
                );
                continue;
            }
            let mut sim = column(n, *model);
            let t = Instant::now();
            sim.run(2).expect("the column reaches equilibrium");
            let wall = t.elapsed().as_secs_f64();
            let stats = sim.implicit_stats();
            let timings = sim.timings();
            let steps = stats.steps as f64;
            let solve = timings.solve.as_secs_f64() / steps;
            let p = sim.points();
            // The vertical stress against -rho g (H - y) at the reference height
            // (rollers: uniaxial strain, equilibrium alone fixes it).
            let worst = (0..p.len())
                .map(|k| {
                    (p.stress(k)[(1, 1)] + 2000.0 * 10.0 * (2.0 - p.initial_position(k)[1])).abs()
                })
                .fold(0.0, f64::max)
                / (2000.0 * 10.0 * 2.0);
            println!(
                "{:>13} {:>9} {:>9} {:>11} {:>11.1} {:>12.3} {:>12.3} {:>13.3} {:>10} {:>11.2e}",
                name,
                p.len(),
                stats.dofs,
                stats.nonzeros,
                stats.iterations as f64 / steps,
                timings.assemble.as_secs_f64() / steps,
                solve,
                1e6 * solve / stats.dofs as f64,
                sim.allocated_bytes() / p.len(),
                worst
            );
            println!(
            "{:>13} {:>9} points: {wall:.2} s for the 2 steps in all; {} of {} factorisations Cholesky",
            name,
            p.len(),
            stats.cholesky_factorisations,
            stats.numeric_factorisations
        );
            if stats.cholesky_factorisations == stats.numeric_factorisations {
                // Every solve a Cholesky: its time against its flop count.
                let flops = stats.cholesky_flops as f64;
                println!(
                    "{:>13} {:>9} points: {:.3} Gflop per Cholesky (mean), solve time / flops = {:.3} ns",
                    name,
                    p.len(),
                    flops * 1e-9 / stats.cholesky_factorisations as f64,
                    1e9 * timings.solve.as_secs_f64() / flops
                );
            }
        }
    }
}
