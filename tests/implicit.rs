//! The implicit integrators (Newmark, quasi-static) at the solver's API:
//! free flight, a column under its own weight, errors that leave the state
//! as it was, velocity fields as separate systems, the symbolic
//! factorisation reused.

use granmpm_constitutive::{DensitySwitch, LinearElastic, MaterialModel, NeoHookean};
use granmpm_grid::{Grid, ShapeFunction};
use granmpm_math::Vector;
use granmpm_solver::{
    Integrator, MaterialPoint, MaterialPoints, Simulation, SimulationConfig, SolverError,
};

fn switch(e: f64, rho_c: f64) -> MaterialModel {
    MaterialModel::from(DensitySwitch::new(rho_c, LinearElastic::new(e, 0.3).unwrap()).unwrap())
}

/// A 1D column `[0, h]` of `cells` cells, 2 points per cell, fixed at 0,
/// under gravity, with `model`.
fn column(
    integrator: Integrator,
    shape: ShapeFunction,
    cells: usize,
    model: MaterialModel,
    dt: f64,
) -> Simulation<1> {
    let (h, rho) = (1.0, 1000.0);
    let dx = h / cells as f64;
    let grid = Grid::<1>::new(Vector::new([-dx]), dx, [cells + 3]).unwrap();
    let mut points = MaterialPoints::new();
    for k in 0..2 * cells {
        let x = (k as f64 + 0.5) * dx / 2.0;
        points
            .push(MaterialPoint::new([x], [dx / 2.0], rho, [0.0], 0))
            .unwrap();
    }
    let mut config = SimulationConfig::new(shape, dt)
        .with_velocity_fields(false)
        .with_gravity(Vector::new([-10.0]))
        .with_integrator(integrator);
    config.allow_dt_above_cfl = true;
    let mut sim = Simulation::new(config, grid, vec![model], points).unwrap();
    // The node at 0 (node 1) holds the column.
    sim.fix_node(1, [true]).unwrap();
    sim
}

/// A gas point alone in its velocity field, thrown upward under gravity,
/// with Newmark at twice the explicit limit (h / c = 1.05 ms): the
/// predictor `dt v + dt^2 g / 2` is the exact motion and its residual is
/// zero to round-off, so the point follows the parabola to round-off (1e-12
/// m over 50 steps).
#[test]
fn newmark_free_flight_is_exactly_ballistic() {
    for shape in ShapeFunction::ALL {
        let grid = Grid::<2>::new(Vector::new([-1.0, -1.0]), 0.1, [20, 20]).unwrap();
        let mut points = MaterialPoints::new();
        // Solid block (density above rho_c) far from a gas point.
        points
            .push(MaterialPoint::new(
                [-0.5, -0.5],
                [0.05, 0.05],
                1500.0,
                [0.0, 0.0],
                0,
            ))
            .unwrap();
        points
            .push(MaterialPoint::new(
                [0.3, 0.0],
                [0.05, 0.05],
                1300.0,
                [0.2, 0.5],
                0,
            ))
            .unwrap();
        let dt = 2e-3;
        let mut config = SimulationConfig::new(shape, dt)
            .with_gravity(Vector::new([0.0, -10.0]))
            .with_integrator(Integrator::Newmark);
        config.allow_dt_above_cfl = true;
        let mut sim = Simulation::new(config, grid, vec![switch(1e7, 1400.0)], points).unwrap();
        sim.run(50).unwrap();
        let t = sim.time();
        let exact = [0.3 + 0.2 * t, 0.5 * t - 5.0 * t * t];
        let x = sim.points().position(1);
        for a in 0..2 {
            assert!(
                (x[a] - exact[a]).abs() <= 1e-12,
                "{shape:?} axis {a}: {} vs {}",
                x[a],
                exact[a]
            );
        }
        assert!((sim.points().velocity(1)[1] - (0.5 - 10.0 * t)).abs() <= 1e-12);
        assert_eq!(sim.implicit_stats().steps, 50);
    }
}

/// An unstressed elastic block (one velocity field) of 4 x 4 points in uniform motion, no
/// gravity, Newmark: the predictor `dt v` is the exact motion, its residual
/// round-off of the block's inertia. The residual is measured against the
/// momentum over the step `m v / dt`, so the step converges at once and
/// the block translates exactly (to 1e-12 m over 20 steps). (Against its
/// first residual alone, a round-off residual could never fall by the
/// tolerance: the two disks failed at step 0 so.)
#[test]
fn newmark_uniform_motion_of_a_block_converges_at_once() {
    for shape in ShapeFunction::ALL {
        let grid = Grid::<2>::new(Vector::new([-1.0, -1.0]), 0.1, [20, 20]).unwrap();
        let mut points = MaterialPoints::new();
        for i in 0..4 {
            for j in 0..4 {
                let x = [
                    -0.2 + 0.05 * (i as f64 + 0.5),
                    -0.2 + 0.05 * (j as f64 + 0.5),
                ];
                points
                    .push(MaterialPoint::new(x, [0.05, 0.05], 1000.0, [0.1, -0.07], 0))
                    .unwrap();
            }
        }
        let dt = 1e-3;
        let config = SimulationConfig::new(shape, dt).with_integrator(Integrator::Newmark);
        let mut sim =
            Simulation::new(config, grid, vec![switch(1e5, 900.0)], points.clone()).unwrap();
        sim.run(20).unwrap();
        let t = sim.time();
        for k in 0..points.len() {
            let (x, x0) = (sim.points().position(k), points.position(k));
            let exact = [x0[0] + 0.1 * t, x0[1] - 0.07 * t];
            for a in 0..2 {
                assert!(
                    (x[a] - exact[a]).abs() <= 1e-12,
                    "{shape:?} point {k} axis {a}"
                );
            }
        }
        assert_eq!(sim.implicit_stats().iterations, 0, "{shape:?}");
    }
}

/// Quasi-static, linear elastic (small strain: rho g H / E = 1e-5), one
/// load step: the stress at each point against `-rho g (H - x)`. The
/// error is the discretisation's (the consistent mass of GIMP smears the
/// load over a cell): bounded by rho g h here, and falling with h.
#[test]
fn quasi_static_column_carries_its_weight_in_one_step() {
    for shape in [
        ShapeFunction::Mpm,
        ShapeFunction::Ugimp,
        ShapeFunction::Cpgimp,
    ] {
        let mut errors = Vec::new();
        for cells in [8, 16, 32] {
            let model = MaterialModel::from(LinearElastic::new(1e9, 0.0).unwrap());
            let mut sim = column(Integrator::QuasiStatic, shape, cells, model, 1.0);
            sim.step().unwrap();
            let stats = sim.implicit_stats();
            // Linear elastic, small strain: Newton converges in a few steps
            // (the geometric terms make it not quite linear).
            assert!(stats.iterations <= 4, "{shape:?} {cells}: {stats:?}");
            let p = sim.points();
            let worst = (0..p.len())
                .map(|k| {
                    let x0 = p.initial_position(k)[0];
                    (p.stress(k)[(0, 0)] + 1000.0 * 10.0 * (1.0 - x0)).abs()
                })
                .fold(0.0, f64::max);
            let h = 1.0 / cells as f64;
            assert!(worst <= 1000.0 * 10.0 * h, "{shape:?} {cells}: {worst}");
            errors.push(worst);
        }
        assert!(errors[2] < errors[0], "{shape:?}: {errors:?}");
    }
}

/// A Newton iteration that cannot converge in the iterations allowed is an
/// error naming the step and the iteration, and leaves the state as it was.
#[test]
fn a_failed_newton_step_names_the_step_and_leaves_the_state() {
    let model = MaterialModel::from(NeoHookean::new(1e4, 0.0).unwrap());
    let sim = column(
        Integrator::QuasiStatic,
        ShapeFunction::Cpgimp,
        8,
        model,
        1.0,
    );
    let mut config = sim.config().clone();
    config.newton.max_iterations = 1;
    let state = sim.state();
    let mut state = state;
    state.config = config;
    let mut sim = Simulation::from_state(state).unwrap();
    let before = sim.state();
    match sim.step() {
        Err(SolverError::NewtonFailed {
            step: 0,
            iteration: 1,
            residual,
            ..
        }) => assert!(residual > 1e-9),
        other => panic!("{other:?}"),
    }
    assert_eq!(sim.state(), before);
}

/// Quasi-static with a gas (stress-free) point: nothing holds it, and the
/// error names its velocity field instead of a singular solve.
#[test]
fn quasi_static_gas_is_an_error_naming_the_field() {
    let grid = Grid::<1>::new(Vector::new([-0.2]), 0.01, [40]).unwrap();
    let mut points = MaterialPoints::new();
    points
        .push(MaterialPoint::new([0.0045], [0.01], 1500.0, [0.0], 0))
        .unwrap();
    points
        .push(MaterialPoint::new([0.1], [0.01], 1300.0, [0.0], 0))
        .unwrap();
    let config = SimulationConfig::new(ShapeFunction::Cpgimp, 1e-3)
        .with_gravity(Vector::new([-10.0]))
        .with_integrator(Integrator::QuasiStatic);
    let mut sim = Simulation::new(config, grid, vec![switch(1e5, 1400.0)], points).unwrap();
    sim.fix_node(20, [true]).unwrap();
    match sim.step() {
        Err(SolverError::NoStiffness { step: 0, field, .. }) => assert_eq!(field, 1),
        other => panic!("{other:?}"),
    }
}

/// Newmark on the column with original MPM: the points sit at quarter
/// cells and sag by 1e-5 of a cell, so no support changes and the pattern
/// holds: the symbolic factorisation (Cholesky: the 1D tangent is
/// symmetric, and positive definite with Newmark's mass) is made once and
/// reused for every Newton iteration of every step.
#[test]
fn the_symbolic_factorisation_is_reused_while_the_pattern_holds() {
    let model = MaterialModel::from(LinearElastic::new(1e9, 0.0).unwrap());
    let mut sim = column(Integrator::Newmark, ShapeFunction::Mpm, 16, model, 1e-3);
    sim.run(20).unwrap();
    let stats = sim.implicit_stats();
    assert_eq!(stats.steps, 20);
    assert_eq!(stats.symbolic_factorisations, 1, "{stats:?}");
    assert_eq!(stats.numeric_factorisations, stats.iterations);
    assert_eq!(stats.cholesky_factorisations, stats.iterations);
    assert!(stats.iterations >= 20);
}

/// The implicit integrators refuse what they do not implement.
#[test]
fn walls_and_damping_are_refused_with_an_implicit_integrator() {
    let model = MaterialModel::from(LinearElastic::new(1e9, 0.0).unwrap());
    let mut sim = column(Integrator::Newmark, ShapeFunction::Mpm, 8, model, 1e-3);
    assert!(matches!(
        sim.add_wall(vec![1], 0, true, 0.3),
        Err(SolverError::NotImplicit { what: "walls", .. })
    ));
    let mut state = sim.state();
    state.config.local_damping = 0.1;
    assert!(matches!(
        Simulation::from_state(state),
        Err(SolverError::NotImplicit {
            what: "local damping",
            ..
        })
    ));
}

/// A 2D column one cell wide on rollers (every node fixed in x), with
/// Drucker-Prager (phi = 30 degrees, no cohesion: from zero stress every
/// point starts at the cone's apex, and the load takes the lower points
/// to the cone), two quasi-static load steps: the central-difference
/// tangent of the plastic model lets Newton converge in a few iterations,
/// and equilibrium alone fixes the vertical stress, `-rho g (H - y)` at the
/// reference height, within the discretisation's bound rho g h.
#[test]
fn quasi_static_plane_strain_column_with_drucker_prager() {
    use granmpm_constitutive::DruckerPrager;
    let (h, rho, g) = (0.1, 2000.0, 10.0);
    let cells = 10;
    let grid = Grid::<2>::new(Vector::new([-h, -h]), h, [3, cells + 3]).unwrap();
    let mut points = MaterialPoints::new();
    for j in 0..2 * cells {
        for i in 0..2 {
            let x = [(i as f64 + 0.5) * h / 2.0, (j as f64 + 0.5) * h / 2.0];
            points
                .push(MaterialPoint::new(
                    x,
                    [h / 2.0, h / 2.0],
                    rho,
                    [0.0, 0.0],
                    0,
                ))
                .unwrap();
        }
    }
    let dp = DruckerPrager::new(LinearElastic::new(1e7, 0.3).unwrap(), 30.0, 0.0, 0.0).unwrap();
    let config = SimulationConfig::new(ShapeFunction::Cpgimp, 1.0)
        .with_velocity_fields(false)
        .with_gravity(Vector::new([0.0, -g]))
        .with_integrator(Integrator::QuasiStatic)
        .with_gravity_ramp(2);
    let mut sim = Simulation::new(config, grid, vec![MaterialModel::from(dp)], points).unwrap();
    for node in 0..sim.grid().node_count() {
        sim.fix_node(node, [true, false]).unwrap();
    }
    for i in 0..4 {
        for j in 0..2 {
            let node = sim.grid().node_index([i, j]).unwrap();
            sim.fix_node(node, [true, true]).unwrap();
        }
    }
    sim.run(2).unwrap();
    let stats = sim.implicit_stats();
    assert!(stats.iterations <= 8, "{stats:?}");
    let height = cells as f64 * h;
    let p = sim.points();
    for k in 0..p.len() {
        let y = p.initial_position(k)[1];
        let s = p.stress(k);
        let exact = -rho * g * (height - y);
        assert!(
            (s[(1, 1)] - exact).abs() <= rho * g * h,
            "point {k}: {s:?} vs {exact}"
        );
    }
    // Some points flowed: their lateral stress left the elastic nu / (1 - nu).
    let plastic = (0..p.len())
        .filter(|&k| {
            let s = p.stress(k);
            (s[(0, 0)] - 0.3 / 0.7 * s[(1, 1)]).abs() > 1e-3 * rho * g * height
        })
        .count();
    assert!(plastic > 0, "no point reached the cone");
}
