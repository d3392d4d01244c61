//! Where the time of the steps goes.

use std::time::Duration;

/// Wall time spent in each phase of the steps taken so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTimings {
    /// Assigning velocity fields (domains of interaction, sweep, labels).
    pub fields: Duration,
    /// Shape functions: the supports of every point.
    pub supports: Duration,
    /// The (grid node, velocity field) pairs of the step: the slots.
    pub slots: Duration,
    /// The scatter to the slots.
    pub scatter: Duration,
    /// The nodal update and boundary conditions.
    pub grid: Duration,
    /// The gather to the points.
    pub gather: Duration,
    /// Deformation, volume, particle domain and the constitutive update.
    pub stress: Duration,
    /// Implicit steps: the residual and tangent (every point's update and
    /// consistent tangent, the assembly), and the line search.
    pub assemble: Duration,
    /// Implicit steps: the sparse LU factorisations and solves.
    pub solve: Duration,
}

impl StepTimings {
    /// The sum of all phases.
    pub fn total(&self) -> Duration {
        self.fields
            + self.supports
            + self.slots
            + self.scatter
            + self.grid
            + self.gather
            + self.stress
            + self.assemble
            + self.solve
    }
}
