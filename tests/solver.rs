//! The explicit step beyond the paper's experiments: free flight, the
//! update schemes, boundary conditions, errors, the multi-field store at
//! scale, determinism, and the same code in 2D.

use granmpm_constitutive::{DensitySwitch, LinearElastic, MaterialModel, StressFree};
use granmpm_grid::{Grid, ShapeFunction, SupportError};
use granmpm_math::Vector;
use granmpm_solver::{
    MaterialPoint, MaterialPoints, Simulation, SimulationConfig, SolverError, UpdateScheme,
};
use granmpm_validation::paper::{experiment, paper_grid, table_1_material, DT, EXPERIMENT_1};

/// The material points of the paper's experiment 1 (from its scenario file).
fn experiment_1_points() -> MaterialPoints<1> {
    experiment(EXPERIMENT_1, ShapeFunction::Mpm, false, None, None)
        .unwrap()
        .simulation
        .points()
        .clone()
}

const SCHEMES: [UpdateScheme; 3] = [UpdateScheme::Usl, UpdateScheme::Usf, UpdateScheme::Musl];

fn points1(list: &[(f64, f64, f64, f64)]) -> MaterialPoints<1> {
    let mut m = MaterialPoints::new();
    for &(x, l, rho, v) in list {
        m.push(MaterialPoint::new([x], [l], rho, [v], 0)).unwrap();
    }
    m
}

/// Every scheme conserves momentum (no gravity, no fixed nodes) and keeps
/// point 3 in free flight with fields, over 1000 steps of experiment 1.
/// 1e-12 relative as in the paper experiments.
#[test]
fn every_scheme_conserves_momentum_and_free_flight() {
    for shape in ShapeFunction::ALL {
        for scheme in SCHEMES {
            for fields in [false, true] {
                let pts = experiment_1_points();
                let config = SimulationConfig::new(shape, DT)
                    .with_scheme(scheme)
                    .with_velocity_fields(fields);
                let mut sim =
                    Simulation::new(config, paper_grid(0.01), vec![table_1_material()], pts)
                        .unwrap();
                let p0 = sim.total_momentum()[0];
                for _ in 0..1000 {
                    sim.step().unwrap();
                    let drift = (sim.total_momentum()[0] - p0).abs();
                    assert!(
                        drift <= 1e-12 * p0.abs(),
                        "{shape:?} {scheme:?} fields {fields}: {drift:e}"
                    );
                }
                if fields {
                    assert_eq!(sim.points().velocity(2)[0], 0.5, "{shape:?} {scheme:?}");
                }
            }
        }
    }
}

/// USL, USF and MUSL discretise the same equations and differ by O(dt): at a
/// fixed time (4 ms of experiment 1, cpGIMP, no fields) the difference of
/// USF and MUSL from USL halves when dt halves. Measured ratios are 0.520,
/// 0.510, 0.505 (approaching 1/2 from above); [0.45, 0.55] admits that
/// pre-asymptotic drift and rejects any other order (second order: 0.25,
/// no convergence: 1).
#[test]
fn schemes_converge_to_each_other_at_first_order() {
    let run = |scheme, refine: u32| {
        let pts = experiment_1_points();
        let dt = DT / refine as f64;
        let config = SimulationConfig::new(ShapeFunction::Cpgimp, dt)
            .with_scheme(scheme)
            .with_velocity_fields(false);
        let mut sim =
            Simulation::new(config, paper_grid(0.01), vec![table_1_material()], pts).unwrap();
        sim.run(200 * refine as u64).unwrap();
        sim.points().velocity(1)[0]
    };
    for scheme in [UpdateScheme::Usf, UpdateScheme::Musl] {
        let d: Vec<f64> = [1, 2, 4, 8]
            .iter()
            .map(|&r| (run(scheme, r) - run(UpdateScheme::Usl, r)).abs())
            .collect();
        for w in d.windows(2) {
            let ratio = w[1] / w[0];
            assert!(
                (0.45..=0.55).contains(&ratio),
                "{scheme:?}: differences {d:?}"
            );
        }
    }
}

#[test]
fn fixed_nodes_hold_in_every_field() {
    // A stressed solid bar next to the fixed left end of the grid: the
    // fixed node's momentum and force are zero in every field.
    let grid = Grid::<1>::new(Vector::new([0.0]), 0.01, [10]).unwrap();
    let pts = points1(&[
        (0.0025, 0.005, 1500.0, -0.1),
        (0.0075, 0.005, 1500.0, -0.1),
        (0.05, 0.011, 1300.0, 0.0),
    ]);
    let config = SimulationConfig::new(ShapeFunction::Mpm, DT);
    let mut sim = Simulation::new(config, grid, vec![table_1_material()], pts).unwrap();
    assert_eq!(sim.fix_face(0, false, [true]).unwrap(), 1);
    assert_eq!(
        sim.fix_node(11, [true]),
        Err(SolverError::NoSuchNode {
            node: 11,
            count: 11
        })
    );
    for step in 0..200 {
        sim.step().unwrap();
        // In contact with the wall (the first ~170 steps) the bar is compressed.
        if step < 150 {
            assert!(sim.points().stress(0)[(0, 0)] < 0.0, "step {step}");
        }
        let nodal = sim.nodal();
        for s in 0..nodal.slot_count() {
            if nodal.slot(s).0 == 0 {
                assert_eq!(nodal.momentum(s)[0], 0.0);
            }
        }
    }
    // ... then it rebounds, as an elastic bar does.
    assert!(sim.points().velocity(0)[0] > -0.1);
    assert_eq!(sim.field_count(), 2);
}

#[test]
fn a_point_leaving_the_grid_is_an_error_naming_it_and_the_step() {
    // Point 1 (index 1) flies right at 1 m/s from 0.17 m on the [-0.2, 0.2] grid.
    let pts = points1(&[(0.0, 0.011, 1300.0, 0.0), (0.17, 0.011, 1300.0, 1.0)]);
    for shape in ShapeFunction::ALL {
        let config = SimulationConfig::new(shape, DT);
        let mut sim = Simulation::new(
            config,
            paper_grid(0.01),
            vec![table_1_material()],
            pts.clone(),
        )
        .unwrap();
        let err = sim.run(10_000).unwrap_err();
        let SolverError::PointLeftGrid { point, step, cause } = &err else {
            panic!("{err}")
        };
        assert_eq!(*point, 1);
        assert!(matches!(cause, SupportError::OutsideGrid { axis: 0, .. }));
        // Nothing of the failed step was applied: the state is the one after
        // the step that carried the point's support beyond the grid's end, 0.2 m.
        assert_eq!(sim.step_count(), *step);
        let x = sim.points().position(1)[0];
        assert!((x - 0.2).abs() < 0.02, "{shape:?}: {x}");
        let fields = sim.points().fields().to_vec();
        sim.step().unwrap_err();
        assert_eq!(
            sim.points().position(1)[0],
            x,
            "a failed step changes nothing"
        );
        assert_eq!(sim.points().fields(), &fields[..]);
        let msg = err.to_string();
        assert!(
            msg.contains("material point 1") && msg.contains(&format!("step {step}")),
            "{msg}"
        );
    }
}

#[test]
fn set_up_errors_are_typed_and_name_what_is_wrong() {
    let grid = paper_grid(0.01);
    let mat = vec![table_1_material()];
    let cfg = SimulationConfig::<1>::new(ShapeFunction::Mpm, DT);
    // dt above the CFL limit h / c = 0.01 / sqrt(1e5 / 1500) = 1.22e-3 s.
    let err = Simulation::new(
        SimulationConfig {
            dt: 2e-3,
            ..cfg.clone()
        },
        grid.clone(),
        mat.clone(),
        points1(&[(0.0, 0.01, 1500.0, 0.0)]),
    )
    .unwrap_err();
    let SolverError::DtAboveCfl { limit, .. } = err else {
        panic!("{err}")
    };
    assert!((limit - 0.01 / (1e5f64 / 1500.0).sqrt()).abs() < 1e-15);
    // ... unless overridden.
    let over = SimulationConfig {
        dt: 2e-3,
        allow_dt_above_cfl: true,
        ..cfg.clone()
    };
    assert!(Simulation::new(
        over,
        grid.clone(),
        mat.clone(),
        points1(&[(0.0, 0.01, 1500.0, 0.0)])
    )
    .is_ok());
    assert_eq!(
        Simulation::new(
            SimulationConfig {
                dt: -1.0,
                ..cfg.clone()
            },
            grid.clone(),
            mat.clone(),
            MaterialPoints::new()
        )
        .unwrap_err(),
        SolverError::BadTimeStep(-1.0)
    );
    // A material that does not exist.
    let mut pts = points1(&[(0.0, 0.01, 1500.0, 0.0)]);
    pts.push(MaterialPoint::new([0.05], [0.01], 1500.0, [0.0], 3))
        .unwrap();
    assert_eq!(
        Simulation::new(cfg.clone(), grid.clone(), mat.clone(), pts).unwrap_err(),
        SolverError::UnknownMaterial {
            point: 1,
            material: 3,
            count: 1
        }
    );
    // Velocity fields need a critical density.
    let elastic: MaterialModel = LinearElastic::new(1e5, 0.0).unwrap().into();
    assert_eq!(
        Simulation::new(
            cfg.clone(),
            grid.clone(),
            vec![elastic],
            points1(&[(0.0, 0.01, 1500.0, 0.0)])
        )
        .unwrap_err(),
        SolverError::NoCriticalDensity { material: 0 }
    );
    // ... and without fields it is fine, as is a stress-free gas.
    assert!(Simulation::new(
        cfg.clone().with_velocity_fields(false),
        grid.clone(),
        vec![elastic],
        points1(&[(0.0, 0.01, 1500.0, 0.0)])
    )
    .is_ok());
    let gas: MaterialModel = StressFree.into();
    assert!(Simulation::new(
        cfg.clone().with_velocity_fields(false),
        grid.clone(),
        vec![gas],
        points1(&[(0.0, 0.01, 1500.0, 0.0)])
    )
    .is_ok());
    // A point outside the grid at the start.
    let err = Simulation::new(
        cfg.clone(),
        grid.clone(),
        mat.clone(),
        points1(&[(0.0, 0.01, 1500.0, 0.0), (0.3, 0.01, 1500.0, 0.0)]),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            SolverError::PointLeftGrid {
                point: 1,
                step: 0,
                ..
            }
        ),
        "{err}"
    );
    // Bad point values name the point and the field.
    let mut pts = points1(&[(0.0, 0.01, 1500.0, 0.0)]);
    assert_eq!(
        pts.push(MaterialPoint::new([0.0], [0.01], -5.0, [0.0], 0)),
        Err(SolverError::BadPoint {
            point: 1,
            field: "density",
            requirement: "finite and > 0",
            value: -5.0
        })
    );
    assert!(matches!(
        pts.push(MaterialPoint::new([f64::NAN], [0.01], 1.0, [0.0], 0)),
        Err(SolverError::BadPoint {
            field: "position",
            ..
        })
    ));
    assert!(matches!(
        pts.push(MaterialPoint::new([0.0], [0.0], 1.0, [0.0], 0)),
        Err(SolverError::BadPoint {
            field: "length",
            ..
        })
    ));
    assert!(matches!(
        pts.push(MaterialPoint::new([0.0], [0.01], 1.0, [f64::INFINITY], 0)),
        Err(SolverError::BadPoint {
            field: "velocity",
            ..
        })
    ));
    assert_eq!(pts.len(), 1);
}

#[test]
fn a_blow_up_stops_with_the_point_and_step() {
    // dt far above the CFL limit, forced: the solid bar blows up, and the
    // run stops with a clear error instead of carrying NaN on.
    let grid = paper_grid(0.01);
    let pts = points1(&[
        (0.0, 0.01, 1500.0, 0.1),
        (0.01, 0.01, 1500.0, -0.1),
        (0.02, 0.01, 1500.0, 0.1),
    ]);
    let config = SimulationConfig {
        allow_dt_above_cfl: true,
        dt: 0.02,
        ..SimulationConfig::new(ShapeFunction::Mpm, 0.02)
    }
    .with_velocity_fields(false);
    let elastic: MaterialModel = LinearElastic::new(1e5, 0.0).unwrap().into();
    let mut sim = Simulation::new(config, grid, vec![elastic], pts).unwrap();
    let err = sim.run(1000).unwrap_err();
    assert!(err.is_breakdown(), "{err}");
    assert!(err.to_string().contains("material point"), "{err}");
}

/// 100,000 disconnected points, each its own velocity field: the nodal
/// store holds one slot per (grid node, field) pair in use (two per point
/// in original MPM) and its memory is a small multiple of those pairs plus
/// the grid, not nodes x fields (which would be 2e5 x 1e5 slots).
#[test]
fn a_cloud_of_100k_disconnected_points_runs_with_memory_per_pair() {
    let n = 100_000;
    let h = 0.01;
    let grid = Grid::<1>::new(Vector::new([0.0]), h, [2 * n + 2]).unwrap();
    let mut pts = MaterialPoints::new();
    for k in 0..n {
        let x = (2 * k + 1) as f64 * h + 0.3 * h;
        pts.push(MaterialPoint::new(
            [x],
            [0.011],
            1300.0,
            [if k % 2 == 0 { 0.1 } else { -0.1 }],
            0,
        ))
        .unwrap();
    }
    for shape in [ShapeFunction::Mpm, ShapeFunction::Cpgimp] {
        let config = SimulationConfig::new(shape, DT);
        let mut sim =
            Simulation::new(config, grid.clone(), vec![table_1_material()], pts.clone()).unwrap();
        sim.run(5).unwrap();
        assert_eq!(sim.field_count(), n);
        let slots = sim.nodal().slot_count();
        let per_point = if shape == ShapeFunction::Mpm { 2 } else { 3 };
        assert_eq!(slots, per_point * n, "{shape:?}");
        // Slots: 2 u32 + mass + 2 vectors = 32 bytes; entries: 4 bytes; the
        // grid-sized arrays 8 bytes per node; field index arrays 12 bytes per point.
        let bound = 2 * (32 * slots + 4 * slots + 8 * grid.node_count() + 12 * n);
        assert!(
            sim.nodal().allocated_bytes() <= bound,
            "{} > {bound}",
            sim.nodal().allocated_bytes()
        );
        assert_eq!(sim.points().velocity(0)[0], 0.1);
    }
}

#[test]
fn same_input_same_bits() {
    let run = || {
        let mut sim = experiment(EXPERIMENT_1, ShapeFunction::Cpdi, false, Some(0.008), None)
            .unwrap()
            .simulation;
        sim.run(1500).unwrap();
        (0..5)
            .map(|p| {
                (
                    sim.points().position(p)[0].to_bits(),
                    sim.points().stress(p)[(0, 0)].to_bits(),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

/// The same code in 2D: a block of solid and a disconnected point, velocity
/// fields on in every variant (CPDI with parallelogram domains of
/// interaction). Momentum is conserved to round-off (1e-12 relative) and the
/// disconnected point flies free.
#[test]
fn two_dimensions_run_with_the_same_code() {
    let grid = Grid::<2>::new(Vector::new([0.0, 0.0]), 0.01, [20, 20]).unwrap();
    let solid = DensitySwitch::new(1400.0, LinearElastic::new(1e5, 0.3).unwrap()).unwrap();
    for shape in ShapeFunction::ALL {
        let mut pts = MaterialPoints::<2>::new();
        for i in 0..6 {
            for j in 0..6 {
                let x = [0.05 + 0.005 * i as f64, 0.05 + 0.005 * j as f64];
                pts.push(MaterialPoint::new(
                    x,
                    [0.005, 0.005],
                    1500.0,
                    [0.1 - 0.04 * j as f64, 0.05 * i as f64],
                    0,
                ))
                .unwrap();
            }
        }
        pts.push(MaterialPoint::new(
            [0.15, 0.15],
            [0.0075, 0.0075],
            1300.0,
            [0.2, -0.1],
            0,
        ))
        .unwrap();
        let fields = true;
        let config = SimulationConfig::new(shape, DT).with_velocity_fields(fields);
        let mut sim =
            Simulation::new(config, grid.clone(), vec![MaterialModel::from(solid)], pts).unwrap();
        let p0 = sim.total_momentum();
        sim.run(300).unwrap();
        let p = sim.total_momentum();
        for k in 0..2 {
            assert!(
                (p[k] - p0[k]).abs() <= 1e-12 * p0.norm(),
                "{shape:?}: {p:?} vs {p0:?}"
            );
        }
        if fields {
            assert_eq!(
                sim.points().velocity(36),
                Vector::new([0.2, -0.1]),
                "{shape:?}"
            );
            assert_eq!(sim.field_count(), 2);
        }
    }
}

/// An initial deformation sets the position, the deformation gradient, the
/// volume, the particle domain as the variant evolves it, and a
/// hyperelastic stress; it is refused once the run has started.
#[test]
fn an_initial_deformation_sets_the_kinematics_and_the_stress() {
    use granmpm_constitutive::NeoHookean;
    use granmpm_math::Tensor;
    let grid = Grid::<2>::new(Vector::new([0.0, 0.0]), 0.01, [20, 20]).unwrap();
    let model = NeoHookean::new(1e5, 0.3).unwrap();
    let f = Tensor::new([[1.05, 0.02], [-0.01, 0.97]]);
    for shape in ShapeFunction::ALL {
        let mut pts = MaterialPoints::<2>::new();
        pts.push(MaterialPoint::new(
            [0.1, 0.1],
            [0.005, 0.005],
            1000.0,
            [0.0, 0.0],
            0,
        ))
        .unwrap();
        let config = SimulationConfig::new(shape, 1e-5).with_velocity_fields(false);
        let mut sim =
            Simulation::new(config, grid.clone(), vec![MaterialModel::from(model)], pts).unwrap();
        sim.set_initial_deformation(|_, x| (x + Vector::new([0.001, -0.002]), f))
            .unwrap();
        let p = sim.points();
        assert_eq!(p.position(0), Vector::new([0.101, 0.098]));
        assert_eq!(p.initial_position(0), Vector::new([0.1, 0.1]));
        assert_eq!(p.deformation_gradient(0), f);
        assert!((p.volume(0) - 0.005 * 0.005 * f.determinant()).abs() < 1e-20);
        assert_eq!(p.stress(0), model.stress(&f));
        assert_eq!(p.stress_zz(0), model.stress_zz(&f));
        let r0 = Tensor::from_diagonal(&Vector::splat(0.0025));
        assert_eq!(p.domain(0), shape.deformed_domain(&r0, &f));
        sim.step().unwrap();
        assert_eq!(
            sim.set_initial_deformation(|_, x| (x, f)),
            Err(SolverError::AlreadyStarted { step: 1 })
        );
    }
}

/// A point whose support is lost during a run stops it with an error that
/// names the point and the step, in every variant: thrown across the grid
/// by a body force (before, GIMP's node range overflowed into an empty
/// support, and the point flew on without moving and without an error).
#[test]
fn a_point_thrown_off_the_grid_mid_run_is_an_error() {
    for shape in ShapeFunction::ALL {
        let mut pts = MaterialPoints::<2>::new();
        pts.push(MaterialPoint::new(
            [0.05, 0.05],
            [0.005, 0.005],
            1300.0,
            [0.0, 0.0],
            0,
        ))
        .unwrap();
        let grid = Grid::<2>::new(Vector::new([0.0, 0.0]), 0.01, [10, 10]).unwrap();
        let material = DensitySwitch::new(1400.0, LinearElastic::new(1e5, 0.3).unwrap()).unwrap();
        let config = SimulationConfig::new(shape, 1e-5);
        let mut sim =
            Simulation::new(config, grid, vec![MaterialModel::from(material)], pts).unwrap();
        sim.step().unwrap();
        sim.points_mut()
            .set_body_acceleration(|_, _| Vector::new([1e200, 0.0]));
        sim.step().unwrap();
        let e = sim.step().unwrap_err();
        assert!(
            matches!(
                e,
                SolverError::PointLeftGrid {
                    point: 0,
                    step: 2,
                    ..
                } | SolverError::NonFinite { point: 0, .. }
            ),
            "{shape:?}: {e}"
        );
        assert!(e.is_breakdown(), "{shape:?}: {e}");
    }
}

/// A set-up whose initial velocity moves a point by less than its
/// coordinate resolves is refused naming the point (before, a gas point at
/// 9.9e6 m moving 4e-5 m/s stayed put for 1000 steps while its velocity read
/// 4e-5; at 1e6 m, 4e-6 m/s moved it 1.455 times as far as it should go).
/// Near the origin the same motion is accepted; at rest too; and a resumed
/// state is not checked (a body at rest carries round-off velocities).
#[test]
fn a_motion_the_coordinates_cannot_resolve_is_refused_at_set_up() {
    let gas: MaterialModel = StressFree.into();
    let build = |origin: f64, v: f64| {
        let grid = Grid::new(Vector::new([origin]), 0.01, [40]).unwrap();
        let points = points1(&[(origin + 0.2, 0.005, 1.0, v)]);
        let config = SimulationConfig::new(ShapeFunction::Mpm, 2e-5).with_velocity_fields(false);
        Simulation::new(config, grid, vec![gas], points)
    };
    for (origin, v) in [(9.9e6, 4e-5), (1e6, 4e-6), (0.0, 1e-14)] {
        match build(origin, v) {
            Err(SolverError::BadPoint {
                point: 0,
                field: "velocity",
                value,
                ..
            }) => assert_eq!(value, v),
            other => panic!("origin {origin}, v {v}: {other:?}"),
        }
    }
    // Round-off beside a faster point is left alone (a mode shape's
    // `v0 sin(pi)`), far from the origin too.
    let grid = Grid::new(Vector::new([9.9e6]), 0.01, [40]).unwrap();
    let points = points1(&[
        (9.9e6 + 0.1, 0.005, 1.0, 0.1),
        (9.9e6 + 0.2, 0.005, 1.0, 1.2e-17),
    ]);
    let config = SimulationConfig::new(ShapeFunction::Mpm, 2e-5).with_velocity_fields(false);
    assert!(Simulation::new(config.clone(), grid.clone(), vec![gas], points).is_ok());
    // So is a slow point of a wave, below 1e-3 of the fastest (4e-5 is 4e-4
    // of 0.1 m/s); at 1e-2 of it (1e-3 m/s, 2e-8 m a step, 11 ulps) it is
    // refused.
    for (slow, refused) in [(4e-5, false), (1e-3, true)] {
        let points = points1(&[
            (9.9e6 + 0.1, 0.005, 1.0, 0.1),
            (9.9e6 + 0.2, 0.005, 1.0, slow),
        ]);
        let made = Simulation::new(config.clone(), grid.clone(), vec![gas], points);
        assert_eq!(made.is_err(), refused, "{slow}");
    }
    // Resolved: near the origin, or at rest.
    let near = build(0.0, 4e-5).unwrap();
    assert!(build(9.9e6, 0.0).is_ok());
    // It moves as it should: 1000 steps of 8e-10 m.
    let mut sim = near;
    sim.run(1000).unwrap();
    let moved = sim.points().position(0)[0] - 0.2;
    assert!((moved - 1000.0 * 4e-5 * 2e-5).abs() < 1e-12, "{moved}");
    // A resumed state with the unresolved motion is taken as it is.
    let grid = Grid::new(Vector::new([9.9e6]), 0.01, [40]).unwrap();
    let state = granmpm_solver::SimulationState {
        config: SimulationConfig::new(ShapeFunction::Mpm, 2e-5).with_velocity_fields(false),
        fixed: vec![0; grid.node_count()],
        grid,
        materials: vec![gas],
        points: points1(&[(9.9e6 + 0.2, 0.005, 1.0, 4e-5)]),
        step: 10,
        walls: Vec::new(),
        rigid_bodies: Vec::new(),
        body_load_sums: Default::default(),
    };
    assert!(Simulation::from_state(state).is_ok());
}
