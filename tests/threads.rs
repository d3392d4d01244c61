//! Results do not depend on the thread count: a 2D granular collapse with
//! velocity fields (mu(I) in the density switch, points turning gas, fields
//! splitting and merging), stepped on a rayon pool of one thread and of two,
//! gives the same bits in every state the points carry; and the same as on
//! the calling thread alone (the path of a small set of points).

use granmpm_io::Scenario;
use granmpm_solver::Simulation;
use std::path::Path;

/// The collapse scenario at 4 x 4 points per cell (12,800 points: 25 chunks
/// of the pool's phases, so that the support phase runs in several waves
/// on two threads, and four ranges of the proof that the last velocity
/// fields hold), ready to step.
fn collapse() -> Simulation<2> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/validation/collapse.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replace("points_per_cell = [2, 2]", "points_per_cell = [4, 4]");
    assert!(text.contains("[4, 4]"), "the scenario's block has changed");
    let scenario = Scenario::from_toml(&text, &path).unwrap();
    scenario.build::<2>(&path).unwrap().simulation
}

/// The collapse, stepped `steps` times on a pool of `threads`.
fn run(threads: usize, steps: u64) -> Simulation<2> {
    let mut sim = collapse();
    // Its points are below the size from which the pool is used: use it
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
    assert_eq!(one.points().len(), 12_800);
    let mut alone = collapse();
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

/// Points move towards the grid's edge: 600 and 9000 (in different chunks
/// of the pool's support phase, and in different waves of it on two
/// threads), or 9000 alone. A later step stops with the same error on one
/// thread and on two, naming the first by index.
#[test]
fn a_point_leaving_the_grid_is_named_alike_on_one_and_two_threads() {
    for (runaways, first) in [(&[600, 9000][..], 600), (&[9000][..], 9000)] {
        let (one, two) = (left_grid(runaways, 1), left_grid(runaways, 2));
        assert!(
            matches!(one, granmpm_solver::SolverError::PointLeftGrid { point, .. } if point == first),
            "{one:?}"
        );
        assert_eq!(format!("{one:?}"), format!("{two:?}"));
    }
}

/// The error of 10,000 points in a block on `threads`, those in `runaways`
/// moving off the grid.
fn left_grid(runaways: &[usize], threads: usize) -> granmpm_solver::SolverError {
    use granmpm_constitutive::{LinearElastic, MaterialModel};
    use granmpm_grid::{Grid, ShapeFunction};
    use granmpm_math::Vector;
    use granmpm_solver::{MaterialPoint, MaterialPoints, SimulationConfig};
    {
        let grid = Grid::<2>::new(Vector::new([0.0, 0.0]), 0.1, [50, 50]).unwrap();
        let mut points = MaterialPoints::new();
        for k in 0..10_000 {
            // Half a cell a step, from 1.5 cells inside the grid's edge:
            // a few steps on, their supports reach past it.
            let (x, v) = if runaways.contains(&k) {
                ([4.85, 1.0 + 0.03 * (k / 100) as f64], [50.0, 0.0])
            } else {
                (
                    [1.0 + 0.03 * (k % 100) as f64, 1.0 + 0.03 * (k / 100) as f64],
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
    }
}
