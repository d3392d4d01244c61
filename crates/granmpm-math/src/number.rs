//! Numbers in messages.

use std::fmt;

/// A number as an error message shows it: as Rust prints it when of
/// moderate size, in scientific notation when very large or very small
/// (`1e200`, not two hundred digits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Number(pub f64);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x.is_finite() && x != 0.0 && !(1e-4..1e9).contains(&x.abs()) {
            write!(f, "{x:e}")
        } else {
            write!(f, "{x}")
        }
    }
}
