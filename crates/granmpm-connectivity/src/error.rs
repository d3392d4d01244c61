//! Errors of the connectivity crate.

use granmpm_math::Number;
use thiserror::Error;

/// Why velocity fields cannot be assigned, or a domain of interaction made.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ConnectivityError {
    /// A domain of interaction with a non-finite bound.
    #[error("domain of interaction of material point {point} is not finite")]
    NotFinite {
        /// Index of the offending material point.
        point: usize,
    },
    /// A mass, density or volume that must be finite and > 0 is not.
    #[error("{quantity} must be finite and > 0, got {}", Number(*value))]
    NotPositive {
        /// What was given (`mass`, `critical_density`, ...).
        quantity: &'static str,
        /// The value given.
        value: f64,
    },
    /// A domain of interaction as wide as the period of a periodic axis (it
    /// would interact with itself).
    #[error("domain of interaction of material point {point} is {} wide along axis {axis}, not narrower than its period {}", Number(*width), Number(*period))]
    WiderThanPeriod {
        /// Index of the offending material point.
        point: usize,
        /// The periodic axis.
        axis: usize,
        /// The domain's width along it.
        width: f64,
        /// The period.
        period: f64,
    },
    /// More material points than the field labels can count.
    #[error("{0} material points exceed the u32 field labels")]
    TooManyPoints(usize),
}
