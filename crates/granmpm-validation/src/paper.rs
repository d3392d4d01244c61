//! The paper's three 1D experiments, loaded from their scenario files in
//! `tests/scenarios/paper/` (so that the tests, the examples, the validation
//! suite and `granmpm run` share one written set-up), and the recording
//! helpers of the tests.
//!
//! Units: m, s, kg, Pa; 1D with unit cross-section, so a point's volume is its
//! length and its mass is density times length. Material for all: the
//! paper's table 1, E = 100 kPa and a density switch at rho_c = 1400 kg/m^3;
//! dt = 2e-5 s; grid nodes at -0.2 + k h covering [-0.2, 0.2]; no gravity,
//! no fixed nodes.
//!
//! ```
//! use granmpm_grid::ShapeFunction;
//! use granmpm_validation::paper::{experiment, EXPERIMENT_1};
//! let mut setup = experiment(EXPERIMENT_1, ShapeFunction::Mpm, true, None, None).unwrap();
//! setup.simulation.run(10).unwrap();
//! assert_eq!(setup.simulation.points().velocity(2)[0], 0.5);
//! ```

use granmpm_constitutive::{DensitySwitch, LinearElastic, MaterialModel};
use granmpm_grid::{Grid, ShapeFunction};
use granmpm_io::{Scenario, ScenarioError, Setup};
use granmpm_math::Vector;
use granmpm_solver::{Simulation, SolverError};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The paper's time step (s), table 1.
pub const DT: f64 = 2e-5;
/// Young's modulus of table 1 (Pa).
pub const YOUNGS_MODULUS: f64 = 1.0e5;
/// Critical density of table 1 (kg/m^3).
pub const CRITICAL_DENSITY: f64 = 1400.0;

/// Experiment 1 (figures 3-5): `tests/scenarios/paper/experiment-1.toml`.
pub const EXPERIMENT_1: &str = "experiment-1";
/// Experiment 2 (figures 6-7): `tests/scenarios/paper/experiment-2.toml`.
pub const EXPERIMENT_2: &str = "experiment-2";
/// Experiment 3 (figure 8): `tests/scenarios/paper/experiment-3.toml`.
pub const EXPERIMENT_3: &str = "experiment-3";
/// The grid spacings of experiment 2 (m).
pub const EXPERIMENT_2_SPACINGS: [f64; 4] = [0.02, 0.01, 0.008, 0.005];
/// Experiment 3's group A: the first two points of its scenario file.
pub const EXPERIMENT_3_A: Range<usize> = 0..2;
/// Experiment 3's group B: the last three points.
pub const EXPERIMENT_3_B: Range<usize> = 2..5;

/// The folder of the project's scenario files.
pub fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios")
}

/// The paper's experiment `name` in variant `shape`, with velocity fields
/// on or off; on a grid of spacing `spacing` over [-0.2, 0.2] if given; with
/// only the points of `points` (by their order in the file) if given.
pub fn experiment(
    name: &str,
    shape: ShapeFunction,
    velocity_fields: bool,
    spacing: Option<f64>,
    points: Option<Range<usize>>,
) -> Result<Setup<1>, ScenarioError> {
    let path = scenario_dir().join("paper").join(format!("{name}.toml"));
    let mut scenario = Scenario::load(&path)?;
    scenario.variant = shape;
    scenario.velocity_fields = velocity_fields;
    if let Some(h) = spacing {
        scenario.grid.spacing = h;
        scenario.grid.cells = vec![(0.4 / h).round() as usize];
    }
    if let Some(range) = points {
        scenario.points = scenario.points[range].to_vec();
    }
    let mut setup = scenario.build::<1>(&path)?;
    crate::code_path::apply(&mut setup.simulation);
    Ok(setup)
}

/// A set-up that could not be made from its scenario file, or a run that stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario file is missing or not valid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The run stopped.
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// A run given to a worker thread left no result (the thread panicked).
    #[error("the worker thread running it left no result")]
    Worker,
}

impl RunError {
    /// Whether the run broke down during a step ([`SolverError::is_breakdown`]).
    pub fn is_breakdown(&self) -> bool {
        matches!(self, RunError::Solver(e) if e.is_breakdown())
    }

    /// What stopped the run, with its point and step but without the
    /// digits of the value that broke (which round-off moves), for the
    /// table and its snapshot.
    pub fn summary(&self) -> String {
        use granmpm_grid::SupportError;
        match self {
            RunError::Solver(SolverError::PointLeftGrid { point, step, cause }) => {
                let what = match cause {
                    SupportError::OutsideGrid { axis, .. } => {
                        format!("its support leaves the grid along axis {axis}")
                    }
                    SupportError::NotFinite => "its position is not finite".into(),
                    SupportError::DegenerateDomain(_) => "its particle domain is degenerate".into(),
                    SupportError::DomainTooWide { axis, .. } => {
                        format!("its particle domain is too wide along axis {axis}")
                    }
                    SupportError::WeightsLost { .. } => "its support's weights are lost".into(),
                    SupportError::NotTensorProduct => "its support has no per-axis factors".into(),
                };
                format!("material point {point} at step {step}: {what}")
            }
            RunError::Solver(SolverError::InvertedVolume { point, step, .. }) => {
                format!(
                    "material point {point} at step {step}: its volume became negative (inverted)"
                )
            }
            other => other.to_string(),
        }
    }
}

/// Run [`experiment`] for its scenario's steps, recording point `watched`
/// (see [`record`]).
pub fn recorded(
    name: &str,
    shape: ShapeFunction,
    velocity_fields: bool,
    spacing: Option<f64>,
    watched: usize,
) -> Result<Vec<Sample>, RunError> {
    let mut setup = experiment(name, shape, velocity_fields, spacing, None)?;
    Ok(record(&mut setup.simulation, watched, setup.steps)?)
}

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

/// One recorded step of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Steps taken when recorded.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// Velocity of the watched point (m/s; its x component).
    pub velocity: f64,
    /// Displacement of the watched point from its start (m; its x component).
    pub displacement: f64,
    /// Number of points in the watched point's field during the last step.
    pub field_size: usize,
    /// Total momentum (kg m/s, per unit cross-section in 1D; its x component).
    pub momentum: f64,
}

impl Sample {
    /// The watched point of `sim` now, its displacement from `x0` (the x
    /// components in 2D and 3D).
    pub fn of<const D: usize>(sim: &Simulation<D>, watched: usize, x0: f64) -> Self {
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
    }
}

/// Run `steps` steps and record point `watched` before the first step and
/// after every step (in 2D and 3D, the x components).
pub fn record<const D: usize>(
    sim: &mut Simulation<D>,
    watched: usize,
    steps: u64,
) -> Result<Vec<Sample>, SolverError> {
    let x0 = sim.points().position(watched)[0];
    let mut out = Vec::with_capacity(steps as usize + 1);
    out.push(Sample::of(sim, watched, x0));
    for _ in 0..steps {
        sim.step()?;
        out.push(Sample::of(sim, watched, x0));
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
