//! Errors of the grid crate.

use granmpm_math::Number;
use thiserror::Error;

/// A grid that cannot be made.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum GridError {
    /// The grid spacing must be finite and positive.
    #[error("grid spacing must be finite and > 0, got {}", Number(*.0))]
    BadSpacing(f64),
    /// The origin must be finite.
    #[error("grid origin component {axis} is not finite ({})", Number(*value))]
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
    /// The grid's coordinates cannot resolve its cells: its far corner is not
    /// finite, or its spacing is below 1e-9 of the coordinates' magnitude.
    #[error("grid spacing {} cannot be resolved at coordinates of magnitude {} (the spacing must exceed 1e-9 of them, and the grid's far corner must be finite)", Number(*spacing), Number(*magnitude))]
    Unresolvable {
        /// The spacing.
        spacing: f64,
        /// The largest coordinate of the grid.
        magnitude: f64,
    },
    /// The periodic axes of a serialised grid do not match its dimension.
    #[error("grid has {given} periodic-axis flags for its {dimension} axes")]
    PeriodicAxes {
        /// The flags given.
        given: usize,
        /// The grid's dimension.
        dimension: usize,
    },
    /// A periodic axis needs at least two cells.
    #[error("grid axis {axis} is periodic with {cells} cell(s); a periodic axis needs at least 2")]
    PeriodTooShort {
        /// The offending axis.
        axis: usize,
        /// Its cells.
        cells: usize,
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
    /// The particle domain is too wide for a GIMP support (see [`MAX_DOMAIN_CELLS`](crate::MAX_DOMAIN_CELLS)).
    #[error("particle domain is {} cells wide along axis {axis}; GIMP allows at most 16", Number(*cells))]
    DomainTooWide {
        /// The axis.
        axis: usize,
        /// Its width in cells.
        cells: f64,
    },
    /// The weights of the support do not sum to one: the point has lost its
    /// support (a domain too small for its coordinates to resolve, or a
    /// position beyond them).
    #[error(
        "its weights sum to {}, not 1: the coordinates no longer resolve its particle domain", Number(*sum)
    )]
    WeightsLost {
        /// The sum of the weights.
        sum: f64,
    },
    /// CPDI's support is not a tensor product of 1D weights: it has no
    /// per-axis factors ([`ShapeFunction::push_factors`](crate::ShapeFunction::push_factors)).
    #[error("CPDI's support is not a tensor product; store its entries instead")]
    NotTensorProduct,
    /// The particle domain has no volume (or an inverted one), so CPDI's gradient is undefined.
    #[error("particle domain is degenerate (determinant of its half-axes {} is not > 0)", Number(*.0))]
    DegenerateDomain(f64),
}
