//! Errors of the grid crate.

use thiserror::Error;

/// A grid that cannot be made.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum GridError {
    /// The grid spacing must be finite and positive.
    #[error("grid spacing must be finite and > 0, got {0}")]
    BadSpacing(f64),
    /// The origin must be finite.
    #[error("grid origin component {axis} is not finite ({value})")]
    BadOrigin {
        /// The offending axis.
        axis: usize,
        /// Its value.
        value: f64,
    },
    /// Every axis needs at least one cell.
    #[error("grid axis {axis} has no cells")]
    NoCells {
        /// The offending axis.
        axis: usize,
    },
    /// The number of grid nodes does not fit the node index type.
    #[error("grid has too many nodes ({0}); at most u32::MAX are supported")]
    TooManyNodes(u128),
}

/// Why the support of a material point cannot be computed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SupportError {
    /// The support reaches a grid node beyond the grid.
    #[error("support leaves the grid along axis {axis} (needs node index {node_index}, valid 0..={last_node})")]
    OutsideGrid {
        /// The axis along which the support leaves the grid.
        axis: usize,
        /// The node index along that axis that the support needs (may be negative).
        node_index: i64,
        /// The last valid node index along that axis.
        last_node: usize,
    },
    /// The position or the particle domain has a component that is not finite.
    #[error("position or particle domain is not finite")]
    NotFinite,
    /// The particle domain has no volume (or an inverted one), so CPDI's gradient is undefined.
    #[error("particle domain is degenerate (determinant of its half-axes {0} is not > 0)")]
    DegenerateDomain(f64),
}
