//! granmpm's files: scenarios in TOML, outputs a user can open, checkpoints.
//!
//! * [`Scenario`]: the TOML scenario format (documented key by key in
//!   `docs/scenarios.md`). [`Scenario::load`] parses it, denying unknown keys,
//!   with line and column in every parse error. [`Scenario::build`] checks
//!   every value and makes the [`Simulation`](granmpm_solver::Simulation);
//!   each error names the key or the material point at fault.
//!   [`Scenario::build_share`] makes one rank's share of the points of a run
//!   over ranks.
//! * [`Outputs`]: `points_<step>.csv` (one row per point, one file per
//!   output step), `summary.csv` (one row per output step) and a ParaView
//!   time series
//!   (`points_<step>.vtp` and `points.pvd`; with rigid bodies, their surfaces
//!   in `bodies_<step>.vtp` and `bodies.pvd`: [`bodies_vtp`]). Numbers
//!   round-trip bit-exact, and a reader finds whole output steps only, even
//!   after a run is killed. A run over ranks writes a step's points through
//!   [`StepRows`] in id order and its ParaView file in pieces
//!   ([`PointColumns::write_vtp_piece`], listed by `points_<step>.pvtp`);
//!   [`same_outputs`] compares two runs' folders.
//! * [`checkpoint`]: the complete state in bincode with a format version,
//!   its points inline or in a piece per rank; resuming from any checkpoint
//!   is bit-identical to the uninterrupted run. One-shot files are written
//!   to a temporary name, then renamed.
//!
//! **Depends on:** `granmpm-math`, `granmpm-grid`, `granmpm-constitutive`,
//! `granmpm-connectivity` (its broad phase checks that particle domains do
//! not overlap; its fields' names number a checkpoint's pieces' fields), `granmpm-solver`, serde, toml, bincode 1.3.3. Never on the CLI.
//!
//! ```
//! use granmpm_io::Scenario;
//! let text = r#"
//!     dimension = 1
//!     variant = "cpgimp"
//!     dt = 2e-5
//!     steps = 10
//!     grid = { origin = [-0.2], spacing = 0.01, cells = [40] }
//!     [[materials]]
//!     name = "sand"
//!     model = "density-switch"
//!     youngs_modulus = 1e5
//!     critical_density = 1400
//!     [[points]]
//!     material = "sand"
//!     centre = [0.0295]
//!     size = [0.011]
//!     density = 1300
//!     velocity = [0.5]
//! "#;
//! let path = std::path::Path::new("example.toml");
//! let mut setup = Scenario::from_toml(text, path)?.build::<1>(path)?;
//! setup.simulation.run(setup.steps)?;
//! assert_eq!(setup.simulation.points().velocity(0)[0], 0.5);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod atomic;
pub mod checkpoint;
mod error;
pub mod memory;
mod output;
mod run_folder;
mod scenario;

pub use atomic::{write_atomically, AtomicFile};
pub use error::{CheckpointError, FolderError, OutputError, ScenarioError};
pub use output::{
    bodies_vtp, bodies_vtp_name, body_outlines, joined_pieces, points_csv_name, read_outlines,
    read_vtp, same_outputs, step_of_file, vtp_piece_name, Outline, OutputLengths, Outputs,
    PointColumns, PointTotals, PointsView, StepRows, VtkArray, VtkArrays,
};
pub use run_folder::{is_run_file, written_by, RunFolder, MANIFEST};
pub use scenario::*;
