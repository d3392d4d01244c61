//! The paper's three 1D experiments, as set-ups shared by the tests, the
//! examples and the validation suite.
//!
//! Units: m, s, kg, Pa; 1D with unit cross-section, so a point's volume is its
//! length and its mass is density times length. Material for all: the
//! paper's table 1, E = 100 kPa and a density switch at rho_c = 1400 kg/m^3;
//! dt = 2e-5 s; grid nodes at -0.2 + k h covering [-0.2, 0.2]; no gravity,
//! no fixed nodes.
//!
//! ```
//! use granmpm_grid::ShapeFunction;
//! let mut sim = granmpm_validation::paper::experiment_1(ShapeFunction::Mpm, true).unwrap();
//! sim.run(10).unwrap();
//! assert_eq!(sim.points().velocity(2)[0], 0.5);
//! ```

use granmpm_constitutive::{DensitySwitch, LinearElastic, MaterialModel};
use granmpm_grid::{Grid, ShapeFunction};
use granmpm_math::Vector;
use granmpm_solver::{MaterialPoint, MaterialPoints, Simulation, SimulationConfig, SolverError};

/// The paper's time step (s).
pub const DT: f64 = 2e-5;
/// Young's modulus of table 1 (Pa).
pub const YOUNGS_MODULUS: f64 = 1.0e5;
/// Critical density of table 1 (kg/m^3).
pub const CRITICAL_DENSITY: f64 = 1400.0;

/// A 1D material point of the experiments: centre, length, density, velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point1 {
    /// Centre (m).
    pub x: f64,
    /// Length (m).
    pub length: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Velocity (m/s).
    pub velocity: f64,
}

const fn pt(x: f64, length: f64, density: f64, velocity: f64) -> Point1 {
    Point1 {
        x,
        length,
        density,
        velocity,
    }
}

/// Experiment 1 (figures 3-5): points 1-2 a solid moving left, point 3 just
/// disconnected moving right, points 4-5 a solid moving left.
pub const EXPERIMENT_1: [Point1; 5] = [
    pt(0.0045, 0.010, 1500.0, -0.20),
    pt(0.0145, 0.010, 1500.0, -0.22),
    pt(0.0295, 0.011, 1300.0, 0.50),
    pt(0.0605, 0.010, 1500.0, -0.25),
    pt(0.0705, 0.010, 1500.0, -0.27),
];
/// Steps of experiment 1 (0.04 s).
pub const EXPERIMENT_1_STEPS: u64 = 2000;

/// Experiment 2 (figures 6-7): two gaseous points 2 cm apart, one moving at the other.
pub const EXPERIMENT_2: [Point1; 2] = [
    pt(0.0031, 0.011, 1300.0, 0.5),
    pt(0.0231, 0.011, 1300.0, 0.0),
];
/// Steps of experiment 2 (0.03 s).
pub const EXPERIMENT_2_STEPS: u64 = 1500;
/// The grid spacings of experiment 2 (m).
pub const EXPERIMENT_2_SPACINGS: [f64; 4] = [0.02, 0.01, 0.008, 0.005];

/// Experiment 3 (figure 8), group A: two solid points moving right.
pub const EXPERIMENT_3_A: [Point1; 2] = [
    pt(0.005, 0.010, 1500.0, 0.05),
    pt(0.015, 0.010, 1500.0, 0.04),
];
/// Experiment 3, group B: three solid points moving left, beyond a gap.
pub const EXPERIMENT_3_B: [Point1; 3] = [
    pt(0.031, 0.010, 1500.0, -0.03),
    pt(0.041, 0.010, 1500.0, -0.02),
    pt(0.051, 0.010, 1500.0, -0.04),
];
/// Steps of experiment 3.
pub const EXPERIMENT_3_STEPS: u64 = 2500;

/// The material of table 1: a density switch at 1400 kg/m^3 around E = 100 kPa.
pub fn table_1_material() -> MaterialModel {
    let solid = LinearElastic::new(YOUNGS_MODULUS, 0.0).expect("table 1 is valid");
    DensitySwitch::new(CRITICAL_DENSITY, solid)
        .expect("table 1 is valid")
        .into()
}

/// The experiments' grid: nodes at -0.2 + k h covering [-0.2, 0.2].
pub fn paper_grid(spacing: f64) -> Grid<1> {
    let cells = (0.4 / spacing).round() as usize;
    Grid::new(Vector::new([-0.2]), spacing, [cells]).expect("a valid spacing")
}

/// A simulation of `points` with the table 1 material on the paper grid of
/// spacing `h`, in variant `shape`, with velocity fields on or off.
pub fn paper_simulation(
    shape: ShapeFunction,
    velocity_fields: bool,
    spacing: f64,
    points: &[Point1],
) -> Result<Simulation<1>, SolverError> {
    let config = SimulationConfig::new(shape, DT).with_velocity_fields(velocity_fields);
    Simulation::new(
        config,
        paper_grid(spacing),
        vec![table_1_material()],
        paper_points(points)?,
    )
}

/// The material points of a set-up, all of material 0.
pub fn paper_points(points: &[Point1]) -> Result<MaterialPoints<1>, SolverError> {
    let mut store = MaterialPoints::new();
    for p in points {
        store.push(MaterialPoint::new(
            [p.x],
            [p.length],
            p.density,
            [p.velocity],
            0,
        ))?;
    }
    Ok(store)
}

/// Experiment 1 on the 1 cm grid.
pub fn experiment_1(
    shape: ShapeFunction,
    velocity_fields: bool,
) -> Result<Simulation<1>, SolverError> {
    paper_simulation(shape, velocity_fields, 0.01, &EXPERIMENT_1)
}

/// One recorded step of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Steps taken when recorded.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// Velocity of the watched point (m/s).
    pub velocity: f64,
    /// Displacement of the watched point from its start (m).
    pub displacement: f64,
    /// Number of points in the watched point's field during the last step.
    pub field_size: usize,
    /// Total momentum (kg m/s, per unit cross-section).
    pub momentum: f64,
}

/// Run `steps` steps and record point `watched` before the first step and
/// after every step.
pub fn record(
    sim: &mut Simulation<1>,
    watched: usize,
    steps: u64,
) -> Result<Vec<Sample>, SolverError> {
    let x0 = sim.points().position(watched)[0];
    let sample = |sim: &Simulation<1>| {
        let pts = sim.points();
        let f = pts.field(watched);
        Sample {
            step: sim.step_count(),
            time: sim.time(),
            velocity: pts.velocity(watched)[0],
            displacement: pts.position(watched)[0] - x0,
            field_size: pts.fields().iter().filter(|&&g| g == f).count(),
            momentum: sim.total_momentum()[0],
        }
    };
    let mut out = Vec::with_capacity(steps as usize + 1);
    out.push(sample(sim));
    for _ in 0..steps {
        sim.step()?;
        out.push(sample(sim));
    }
    Ok(out)
}

/// The first step (counted from 0, fields assigned at its start) whose
/// velocity field holds the watched point and another one, if any.
pub fn first_shared_field_step(samples: &[Sample]) -> Option<u64> {
    // samples[k + 1] was taken after step k: its field sizes are those of step k.
    samples
        .iter()
        .skip(1)
        .find(|s| s.field_size > 1)
        .map(|s| s.step - 1)
}

/// A snapshot text: `step velocity displacement` every `every` samples,
/// rounded to 1e-9 (m/s and m).
pub fn snapshot_table(samples: &[Sample], every: usize) -> String {
    let mut s = String::from("step velocity displacement\n");
    for x in samples.iter().step_by(every) {
        s += &format!(
            "{} {:.9} {:.9}\n",
            x.step,
            round9(x.velocity),
            round9(x.displacement)
        );
    }
    s
}

/// Round to 1e-9 and clear a negative zero, so snapshots do not flip on round-off.
pub fn round9(x: f64) -> f64 {
    let r = (x * 1e9).round() / 1e9;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}
