//! granmpm over MPI ranks: domain decomposition with the paper's velocity
//! fields intact across rank boundaries, and the same bits as one rank.
//!
//! The grid's cells are cut into one rectangular block per rank by
//! recursive bisection, balanced by point count ([`Decomposition`]); a rank
//! owns the material points in its block. Each step a rank receives copies
//! of the points within twice the largest reach of its block (four times
//! for USF and MUSL; ghosts: [`largest_reach`]) and runs the ordinary [`Simulation`] step on its own
//! points and the ghosts together, in global-id order: every grid node a
//! point of its own reads then sums the same contributions in the same order
//! as on one rank, so its points come out bit for bit as one rank's, at any
//! rank count. Velocity fields are split per rank and joined across ranks
//! through the points they share, the ranks passing the fields' names to
//! their neighbours until none changes ([`fields`]): the same partition as
//! one rank. The ghosts' own updates are dropped; points that leave a block
//! move to its owner. No rank holds every point: a run starts from each
//! rank's share of the scenario's points, writes its outputs and
//! checkpoints in pieces per rank, and streams the points file's rows to
//! rank 0 in id order.
//!
//! Without the `mpi` feature this crate is the decomposition and the field
//! join alone (no MPI needed to build or test them); with it,
//! `RankSimulation` runs a [`Simulation`] over the ranks of an MPI
//! communicator through the `mpi` crate (rsmpi), `run` runs a scenario
//! with `granmpm run`'s outputs and checkpoints (what `granmpm run` under
//! `mpirun` calls), and the binary `granmpm-mpi` runs, resumes, checks a
//! run against one process bit for bit (`check`) and times it (`time`).
//!
//! **Depends on:** `granmpm-math`, `granmpm-grid`, `granmpm-connectivity`
//! (the fields' names), `granmpm-constitutive`, `granmpm-solver`,
//! `granmpm-io` (scenarios, outputs, checkpoints),
//! serde, bincode 1.3.3, thiserror, tracing; with `mpi`, the `mpi` crate and
//! a system MPI. Only the binaries depend on it (granmpm-cli through its
//! `mpi` feature).
//!
//! ```
//! use granmpm_grid::Grid;
//! use granmpm_math::Vector;
//! use granmpm_mpi::Decomposition;
//! let grid = Grid::new(Vector::new([0.0, 0.0]), 0.1, [8, 4])?;
//! let points: Vec<Vector<2>> = (0..8).map(|i| Vector::new([0.05 + 0.1 * i as f64, 0.05])).collect();
//! let d = Decomposition::bisect(&grid, &points, 2)?;
//! assert_eq!(d.owner(&points[0]), 0);
//! assert_eq!(d.owner(&points[7]), 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! [`Simulation`]: granmpm_solver::Simulation

#[cfg(feature = "mpi")]
mod comm;
mod decomposition;
mod error;
pub mod fields;
mod halo;
#[cfg(feature = "mpi")]
mod rank;
#[cfg(feature = "mpi")]
pub mod run;

/// The command that starts `ranks` ranks of a program on this machine
/// (the program and its arguments are added after): Open MPI's `mpirun`,
/// oversubscribed (more ranks than cores) and allowed as root (containers
/// and CI run as root), where `mpirun --version` names Open MPI; MPICH's
/// `mpiexec` otherwise. What the rank tests and benches launch with.
#[cfg(feature = "mpi")]
pub fn launcher(ranks: usize) -> std::process::Command {
    use std::process::Command;
    let open_mpi = Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("Open MPI"));
    if open_mpi {
        let mut c = Command::new("mpirun");
        c.args(["--oversubscribe", "-np", &ranks.to_string()])
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
        c
    } else {
        let mut c = Command::new("mpiexec");
        c.args(["-n", &ranks.to_string()]);
        c
    }
}

/// The `mpi` crate (rsmpi) this crate runs on, for a binary to initialise
/// MPI with (`granmpm_mpi::mpi::initialize()`).
#[cfg(feature = "mpi")]
pub use mpi;

pub use decomposition::Decomposition;
pub use error::MpiError;
pub use fields::{dense_labels, dense_labels_of, local_names};
pub use halo::largest_reach;
#[cfg(feature = "mpi")]
pub use rank::{Gathered, RankSimulation, Traffic, REBALANCE_ABOVE};
