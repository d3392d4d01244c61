//! Internal variables through the solver: a model keeps as many as it
//! names (no cap), each point its own row, on one thread and on several,
//! and a saved state that keeps too few is refused by name.

use granmpm_constitutive::{ConstitutiveModel, Kinematics, MaterialState, Phase};
use granmpm_grid::ShapeFunction;
use granmpm_solver::{
    MaterialPoint, MaterialPoints, Simulation, SimulationConfig, SimulationState, SolverError,
};
use granmpm_validation::paper::paper_grid;

const NAMES: [&str; 6] = ["steps", "time", "strain", "density", "point", "spare"];

/// A stress-free model that counts: the steps it took, the time, the summed
/// volumetric strain increment `tr(L) dt`, the density of its last update,
/// and (from the initial density, which is unique per point here) which
/// point it is. `names` of [`NAMES`] are its internal variables; the rows
/// beyond the fourth hold the initial density.
#[derive(Clone, Debug)]
struct Tally {
    names: usize,
}

impl ConstitutiveModel<1> for Tally {
    fn initial_state(&self, _: f64) -> MaterialState<1> {
        MaterialState::unstressed(Phase::Solid)
    }
    fn update(&self, k: &Kinematics<1>, _: &mut MaterialState<1>, internal: &mut [f64]) {
        assert_eq!(
            internal.len(),
            self.names,
            "a slice of the model's own length"
        );
        if self.names == 0 {
            return;
        }
        internal[0] += 1.0;
        internal[1] += k.dt;
        internal[2] += k.velocity_gradient[(0, 0)] * k.dt;
        internal[3] = k.density;
        for x in &mut internal[4..] {
            if *x == 0.0 {
                *x = k.density;
            }
        }
    }
    fn wave_speed(&self, _: f64) -> f64 {
        0.0
    }
    fn internal_variables(&self) -> &'static [&'static str] {
        &NAMES[..self.names]
    }
}

const DT: f64 = 1e-4;

/// `n` points on [-0.15, 0.15] squeezed towards the middle (`v = -x`),
/// materials alternating: 0 keeps five internal variables, 1 none.
fn squeezed(n: usize) -> Simulation<1, Tally> {
    let mut pts = MaterialPoints::new();
    let h = 0.3 / n as f64;
    for p in 0..n {
        let x = -0.15 + (p as f64 + 0.5) * h;
        let rho = 1000.0 + p as f64;
        pts.push(MaterialPoint::new([x], [h], rho, [-x], p % 2))
            .unwrap();
    }
    let config = SimulationConfig::new(ShapeFunction::Mpm, DT).with_velocity_fields(false);
    let materials = vec![Tally { names: 5 }, Tally { names: 0 }];
    Simulation::new(config, paper_grid(0.01), materials, pts).unwrap()
}

/// Five internal variables (more than any built-in model keeps): after 50
/// steps each point of material 0 has taken 50 steps, over 50 dt (summed:
/// to 50 roundings of 1e-16), its last density is the point's own (the
/// same bits), and its fifth variable is its own initial density, so no
/// row is another point's; material 1's points keep a row of zeros.
#[test]
fn a_model_keeps_as_many_internal_variables_as_it_names() {
    let mut sim = squeezed(40);
    assert_eq!(sim.points().internal_width(), 5);
    sim.run(50).unwrap();
    let pts = sim.points();
    for p in 0..pts.len() {
        let row = pts.internal(p);
        if pts.material(p) == 1 {
            assert_eq!(row, [0.0; 5], "point {p}");
            continue;
        }
        assert_eq!(row[0], 50.0, "point {p}");
        assert!((row[1] / (50.0 * DT) - 1.0).abs() < 1e-14, "point {p}");
        assert_eq!(row[3], pts.density(p), "point {p}");
        // The squeeze compresses every point: tr(L) dt summed is negative.
        assert!(row[2] < 0.0, "point {p}");
        // Its first update was at its initial density (to the volume's
        // change over one step, dt |L| = 1e-4).
        assert!(
            (row[4] / (1000.0 + p as f64) - 1.0).abs() < 2e-4,
            "point {p}"
        );
    }
}

/// More than one chunk of points (512) updated on a pool of three threads
/// gives the same internal variables, bit for bit, as one thread.
#[test]
fn internal_variables_are_the_same_bits_on_several_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = squeezed(1500);
            sim.set_pool_min_points(if threads == 1 { usize::MAX } else { 0 });
            sim.run(20).unwrap();
            (0..sim.points().len())
                .flat_map(|p| sim.points().internal(p).to_vec())
                .map(f64::to_bits)
                .collect::<Vec<_>>()
        })
    };
    let one = run(1);
    assert!(one.iter().any(|&b| b != 0));
    assert_eq!(one, run(3));
}

/// A saved state whose points keep fewer internal variables than a model
/// names is refused by name (the material and both counts), not run into
/// an index out of bounds.
#[test]
fn a_state_with_too_few_internal_variables_is_refused() {
    let sim = squeezed(8);
    let SimulationState { materials, .. } = sim.state();
    assert_eq!(materials.len(), 2);
    let mut state = sim.state();
    state.materials = vec![Tally { names: 5 }, Tally { names: 6 }];
    match Simulation::from_state(state) {
        Err(
            e @ SolverError::TooFewInternal {
                width: 5,
                material: 1,
                needs: 6,
            },
        ) => assert!(e.to_string().contains("material 1's model names 6"), "{e}"),
        other => panic!("{:?}", other.map(|_| ())),
    }
}
