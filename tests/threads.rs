//! Results do not depend on the thread count: a 2D granular collapse with
//! velocity fields (mu(I) in the density switch, points turning gas, fields
//! splitting and merging), stepped on a rayon pool of one thread and of two,
//! gives the same bits in every state the points carry; and the same as on
//! the calling thread alone (the path of a small set of points).

use granmpm_io::Scenario;
use granmpm_solver::Simulation;
use std::path::Path;

/// The collapse scenario, stepped `steps` times on a pool of `threads`.
fn run(threads: usize, steps: u64) -> Simulation<2> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/validation/collapse.toml");
    let scenario = Scenario::load(&path).unwrap();
    let mut sim = scenario.build::<2>(&path).unwrap().simulation;
    // Its 3200 points are below the size from which the pool is used: use it
    // from the first point on.
    sim.set_pool_min_points(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| sim.run(steps)).unwrap();
    sim
}

/// Every number a point carries, as bits.
fn bits(sim: &Simulation<2>) -> Vec<u64> {
    let p = sim.points();
    let mut out = Vec::new();
    for k in 0..p.len() {
        let tensors = [p.deformation_gradient(k), p.domain(k), p.stress(k)];
        out.extend(
            p.position(k)
                .0
                .iter()
                .chain(&p.velocity(k).0)
                .map(|x| x.to_bits()),
        );
        out.extend(
            tensors
                .iter()
                .flat_map(|t| t.0.iter().flatten().map(|x| x.to_bits())),
        );
        out.extend([p.volume(k), p.stress_zz(k)].map(f64::to_bits));
        out.extend(p.internal(k).map(f64::to_bits));
        out.push(u64::from(p.field(k)));
    }
    out
}

#[test]
fn a_collapse_with_fields_gives_the_same_bits_on_one_and_two_threads() {
    // 2000 steps: the column has begun to spread and shed gas points (checked
    // below, so that the test sees fields being reassigned).
    let steps = 2000;
    let (one, two) = (run(1, steps), run(2, steps));
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/validation/collapse.toml");
    let mut alone = Scenario::load(&path)
        .unwrap()
        .build::<2>(&path)
        .unwrap()
        .simulation;
    alone.run(steps).unwrap();
    assert!(
        bits(&alone) == bits(&one),
        "the pool's path differs from the calling thread's"
    );
    assert!(one.field_count() > 1, "fields: {}", one.field_count());
    assert_eq!(one.field_count(), two.field_count());
    assert!(
        bits(&one) == bits(&two),
        "the states differ between 1 and 2 threads"
    );
}

/// Points 600 and 1500 (in different chunks of the pool's support phase)
/// move towards the grid's edge: a later step stops with the same
/// error on one thread and on two, naming point 600, the first by index.
#[test]
fn a_point_leaving_the_grid_is_named_alike_on_one_and_two_threads() {
    use granmpm_constitutive::{LinearElastic, MaterialModel};
    use granmpm_grid::{Grid, ShapeFunction};
    use granmpm_math::Vector;
    use granmpm_solver::{MaterialPoint, MaterialPoints, SimulationConfig, SolverError};
    let error = |threads: usize| {
        let grid = Grid::<2>::new(Vector::new([0.0, 0.0]), 0.1, [50, 50]).unwrap();
        let mut points = MaterialPoints::new();
        for k in 0..2000 {
            // Half a cell a step, from 1.5 cells inside the grid's edge:
            // a few steps on, their supports reach past it.
            let (x, v) = if k == 600 || k == 1500 {
                ([4.85, 1.0 + 0.05 * (k / 40) as f64], [50.0, 0.0])
            } else {
                (
                    [1.0 + 0.05 * (k % 40) as f64, 1.0 + 0.05 * (k / 40) as f64],
                    [0.0, 0.0],
                )
            };
            points
                .push(MaterialPoint::new(x, [0.05, 0.05], 1000.0, v, 0))
                .unwrap();
        }
        let mut config =
            SimulationConfig::new(ShapeFunction::Cpgimp, 1e-3).with_velocity_fields(false);
        config.allow_dt_above_cfl = true;
        let model = MaterialModel::from(LinearElastic::new(1e3, 0.3).unwrap());
        let mut sim = Simulation::new(config, grid, vec![model], points).unwrap();
        sim.set_pool_min_points(0);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| sim.run(6)).unwrap_err()
    };
    let (one, two) = (error(1), error(2));
    assert!(
        matches!(one, SolverError::PointLeftGrid { point: 600, .. }),
        "{one:?}"
    );
    assert_eq!(format!("{one:?}"), format!("{two:?}"));
}
