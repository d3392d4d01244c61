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
