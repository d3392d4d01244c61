//! Errors raised when a model is made.

use granmpm_math::Number;
use thiserror::Error;

/// A model parameter that is out of range.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ModelError {
    /// A parameter that must be finite is not.
    #[error("{parameter} must be finite, got {}", Number(*value))]
    NotFinite {
        /// The parameter's name (`youngs_modulus`, `critical_density`, ...).
        parameter: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter that must be > 0 is not.
    #[error("{parameter} must be > 0, got {}", Number(*value))]
    NotPositive {
        /// The parameter's name.
        parameter: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter outside its range.
    #[error("{parameter} must lie in {range}, got {}", Number(*value))]
    OutOfRange {
        /// The parameter's name.
        parameter: &'static str,
        /// The value given.
        value: f64,
        /// The range it must lie in, in words.
        range: &'static str,
    },
    /// Poisson's ratio outside (-1, 0.5).
    #[error("poisson_ratio must lie in (-1, 0.5), got {}", Number(*.0))]
    PoissonRatio(f64),
}
