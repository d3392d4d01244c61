//! Errors of the solver.

use granmpm_connectivity::ConnectivityError;
use granmpm_grid::SupportError;
use granmpm_math::Number;
use thiserror::Error;

/// Why a simulation cannot be made or cannot go on. Every message is
/// complete on its own (the underlying cause is part of it, not a separate
/// `source`), so it reads once in an error chain.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SolverError {
    /// A material point given with a bad value.
    #[error("material point {point}: {field} must be {requirement}, got {}", Number(*value))]
    BadPoint {
        /// Index of the point, in the order points were added.
        point: usize,
        /// Which input (`position`, `length`, `density`, `velocity`).
        field: &'static str,
        /// What it must be.
        requirement: &'static str,
        /// The value given.
        value: f64,
    },
    /// A material point refers to a material that does not exist.
    #[error(
        "material point {point} uses material {material}, but only {count} materials are defined"
    )]
    UnknownMaterial {
        /// Index of the point.
        point: usize,
        /// The material index it names.
        material: usize,
        /// How many materials there are.
        count: usize,
    },
    /// Velocity fields need a critical density for every material in use.
    #[error("velocity fields are on, but material {material} has no critical density (use a density switch)")]
    NoCriticalDensity {
        /// Index of the material.
        material: usize,
    },
    /// A material whose model is not defined in the simulation's dimension.
    #[error("material {material}'s model is not defined in {dimension}D (the plastic models need 2D or 3D)")]
    ModelDimension {
        /// Index of the material.
        material: usize,
        /// The simulation's dimension.
        dimension: usize,
    },
    /// A wall's friction coefficient is negative or NaN.
    #[error("a wall's friction coefficient must be >= 0 (infinity for no slip), got {}", Number(*.0))]
    BadFriction(f64),
    /// A rigid body given with a bad value.
    #[error("rigid body {body}: it needs {requirement}")]
    BadRigidBody {
        /// Index of the body, in the order bodies were added.
        body: usize,
        /// What it needs.
        requirement: &'static str,
    },
    /// The time step is not finite and positive.
    #[error("time step dt must be finite and > 0, got {}", Number(*.0))]
    BadTimeStep(f64),
    /// The time step exceeds the CFL limit.
    #[error("time step dt = {} exceeds the CFL limit h / c = {}, a bound that is necessary, not sufficient (set allow_dt_above_cfl to override)", Number(*dt), Number(*limit))]
    DtAboveCfl {
        /// The time step given.
        dt: f64,
        /// The CFL limit `h / c_max`.
        limit: f64,
    },
    /// Gravity has a component that is not finite.
    #[error("gravity component {axis} is not finite")]
    BadGravity {
        /// The offending axis.
        axis: usize,
    },
    /// Local damping outside [0, 1).
    #[error("local damping alpha must lie in [0, 1), got {}", Number(*.0))]
    BadDamping(f64),
    /// A PIC share outside [0, 1].
    #[error("the PIC fraction alpha must lie in [0, 1], got {}", Number(*.0))]
    BadPicFraction(f64),
    /// The APIC transfer with what it does not go with: MUSL's re-projection
    /// or a PIC share (APIC's velocity is the grid's already).
    #[error("the APIC transfer {requirement}")]
    BadTransfer {
        /// What it needs.
        requirement: &'static str,
    },
    /// Side walls that cannot be: a friction below 0, a width not above 0
    /// (or either not finite), or a run that is not plane strain (2D:
    /// `parameter` is then `dimension`, `value` the run's).
    #[error("side_walls.{parameter} must be {requirement}, got {}", Number(*.value))]
    BadSideWalls {
        /// `friction`, `width` or `dimension`.
        parameter: &'static str,
        /// What it must be.
        requirement: &'static str,
        /// The value given.
        value: f64,
    },
    /// A fixed node that does not exist.
    #[error("grid node {node} does not exist (the grid has {count} nodes)")]
    NoSuchNode {
        /// The node index given.
        node: usize,
        /// How many nodes the grid has.
        count: usize,
    },
    /// The support of a material point left the grid (or its position is no longer finite).
    #[error("material point {point} at step {step}: {cause}")]
    PointLeftGrid {
        /// Index of the point.
        point: usize,
        /// The step that could not be taken (counted from 0).
        step: u64,
        /// What the shape function reported.
        cause: SupportError,
    },
    /// A material point's state became non-finite during a step.
    #[error("material point {point} at step {step}: {quantity} is not finite")]
    NonFinite {
        /// Index of the point.
        point: usize,
        /// The step that produced it (counted from 0).
        step: u64,
        /// Which quantity (`position`, `velocity`, `stress`, `volume`).
        quantity: &'static str,
    },
    /// A material point's volume became zero or negative (the point is inverted).
    #[error("material point {point} at step {step}: volume became {} (not > 0), the point is inverted", Number(*volume))]
    InvertedVolume {
        /// Index of the point.
        point: usize,
        /// The step that produced it (counted from 0).
        step: u64,
        /// The volume reached.
        volume: f64,
    },
    /// Velocity fields could not be assigned.
    #[error("at step {step}: {cause}")]
    Connectivity {
        /// The step (counted from 0).
        step: u64,
        /// What the connectivity crate reported.
        cause: ConnectivityError,
    },
    /// A saved state whose fixed-node mask does not match its grid.
    #[error("the fixed-node mask has {len} entries, the grid has {nodes} nodes")]
    FixedMask {
        /// Entries in the mask.
        len: usize,
        /// Nodes of the grid.
        nodes: usize,
    },
    /// A saved store of material points whose arrays differ in length.
    #[error("the material points' {array} has {len} entries, their positions {points}")]
    InconsistentPoints {
        /// The array at fault.
        array: &'static str,
        /// Its length.
        len: usize,
        /// The number of positions.
        points: usize,
    },
    /// A saved store of material points whose internal variables are not
    /// `width` per point.
    #[error(
        "the material points' internal variables have {len} entries, not {width} for each of {points} points"
    )]
    InconsistentInternal {
        /// The entries kept.
        len: usize,
        /// The internal variables per point.
        width: usize,
        /// The number of points.
        points: usize,
    },
    /// A saved store of material points that keeps fewer internal
    /// variables per point than a material's model names.
    #[error(
        "the material points keep {width} internal variables each, but material {material}'s model names {needs}"
    )]
    TooFewInternal {
        /// The internal variables per point.
        width: usize,
        /// The material whose model names more.
        material: usize,
        /// How many it names.
        needs: usize,
    },
    /// An initial condition set after the run has started.
    #[error("initial conditions are set before the first step; the run is at step {step}")]
    AlreadyStarted {
        /// The steps taken.
        step: u64,
    },
    /// The Newton iteration of an implicit step failed; the state is as it
    /// was before the step.
    #[error("step {step}: the implicit step failed at Newton iteration {iteration} (relative residual {}): {reason}", Number(*residual))]
    NewtonFailed {
        /// The step that could not be taken (counted from 0).
        step: u64,
        /// Newton iterations (linear solves) done when it failed.
        iteration: u32,
        /// The residual's norm over its reference at that point.
        residual: f64,
        /// What went wrong.
        reason: &'static str,
    },
    /// A quasi-static step with a velocity field that has neither stiffness
    /// nor inertia at a grid node (its points there carry no stress: a gas).
    #[error("step {step}: velocity field {field} has no stiffness at grid node {node} (its points there are stress-free, a gas) and a quasi-static step has no inertia to hold it; use integrator = \"newmark\"")]
    NoStiffness {
        /// The step (counted from 0).
        step: u64,
        /// The velocity field.
        field: u32,
        /// The grid node.
        node: usize,
    },
    /// A Newton setting out of range.
    #[error("newton.{parameter} must be {requirement}, got {}", Number(*value))]
    BadNewtonSetting {
        /// The setting.
        parameter: &'static str,
        /// What it must be.
        requirement: &'static str,
        /// The value given.
        value: f64,
    },
    /// Something the implicit integrators do not implement.
    #[error("not implemented: {what} with an implicit integrator ({instead})")]
    NotImplicit {
        /// What was asked for.
        what: &'static str,
        /// What to do instead.
        instead: &'static str,
    },
    /// A material point index that is not in the store.
    #[error("material point {point} does not exist (the store has {count} points)")]
    NoSuchPoint {
        /// The index given.
        point: usize,
        /// How many points the store has.
        count: usize,
    },
    /// Two stores of material points that cannot be joined.
    #[error("the material points cannot be joined: {0}")]
    MismatchedPoints(&'static str),
    /// Velocity field labels given from outside that do not fit the points.
    #[error("velocity field labels: {what} (the simulation has {points} material points)")]
    BadFieldLabels {
        /// What is wrong with them.
        what: &'static str,
        /// How many points the simulation has.
        points: usize,
    },
    /// A combination this version does not implement.
    #[error("not implemented: {0}")]
    Unsupported(&'static str),
    /// An array sized by the set-up that could not be allocated.
    #[error("cannot allocate {:.0} MB for the {what}: over the memory this process may take (ulimit -v, the cgroup's limit, or the machine's memory); take fewer material points or grid nodes", *.bytes as f64 / 1e6)]
    OutOfMemory {
        /// What the array holds.
        what: &'static str,
        /// The bytes it needed.
        bytes: u64,
    },
}

impl SolverError {
    /// The material point the error names, if it names one (its index in
    /// the simulation's store).
    pub fn point(&self) -> Option<usize> {
        match self {
            Self::BadPoint { point, .. }
            | Self::UnknownMaterial { point, .. }
            | Self::PointLeftGrid { point, .. }
            | Self::NonFinite { point, .. }
            | Self::InvertedVolume { point, .. }
            | Self::NoSuchPoint { point, .. } => Some(*point),
            _ => None,
        }
    }

    /// Whether the error is a run breaking down during a step (a point left
    /// the grid, became non-finite or inverted), as opposed to a bad set-up.
    pub fn is_breakdown(&self) -> bool {
        matches!(
            self,
            Self::PointLeftGrid { .. }
                | Self::NonFinite { .. }
                | Self::InvertedVolume { .. }
                | Self::NewtonFailed { .. }
                | Self::NoStiffness { .. }
        )
    }
}
