//! One row of the validation table.

use granmpm_plot::significant;
use std::fmt;

/// A measured value, with the digits that carry meaning.
#[derive(Clone, Debug, PartialEq)]
pub enum Measured {
    /// A real number shown to `digits` significant digits.
    Number {
        /// The value.
        value: f64,
        /// Significant digits that carry meaning (the table and snapshots show these).
        digits: usize,
    },
    /// A count or step number.
    Integer(i64),
    /// A description (a run that stopped, a list of steps).
    Text(String),
}

impl fmt::Display for Measured {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Measured::Number { value, digits } => f.write_str(&significant(*value, *digits)),
            Measured::Integer(i) => write!(f, "{i}"),
            Measured::Text(t) => f.write_str(t),
        }
    }
}

/// One claim of a validation case, measured: a row of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// The variant and setting it concerns (`cpgimp`, `mpm fields`, `all`...).
    pub variant: String,
    /// What is measured.
    pub metric: String,
    /// The measured value.
    pub measured: Measured,
    /// The expected value or the bound, as text.
    pub expected: String,
    /// Whether the claim holds.
    pub pass: bool,
    /// The value is round-off (a conservation error, an exact-zero check):
    /// snapshots show only whether it is within its bound, never its digits.
    pub roundoff: bool,
    /// A failure that the literature expects (original MPM breaking on a fine
    /// grid, cpGIMP's box collapsing under rotation): when it happens as
    /// expected the check passes, and the table says "fails, as expected".
    pub expected_failure: bool,
}

impl Check {
    fn number(
        variant: &str,
        metric: &str,
        value: f64,
        digits: usize,
        expected: String,
        pass: bool,
    ) -> Self {
        Self {
            variant: variant.into(),
            metric: metric.into(),
            measured: Measured::Number { value, digits },
            expected,
            pass,
            roundoff: false,
            expected_failure: false,
        }
    }

    /// Passes when `value <= bound` (the bound shown to at least 2 and at
    /// most `digits` significant digits, as many as the value).
    pub fn at_most(variant: &str, metric: &str, value: f64, bound: f64, digits: usize) -> Self {
        let expected = format!("<= {}", significant(bound, digits.max(2)));
        Self::number(variant, metric, value, digits, expected, value <= bound)
    }

    /// A run that the literature expects to fail: passes when it failed as
    /// expected (`failed`), and shows as "fails, as expected".
    pub fn expected_failure(
        variant: &str,
        metric: &str,
        seen: impl Into<String>,
        expected: &str,
        failed: bool,
    ) -> Self {
        Self {
            expected_failure: true,
            ..Self::holds(variant, metric, seen, expected, failed)
        }
    }

    /// The result column: `pass`, `FAIL`, or `fails, as expected`.
    pub fn result(&self) -> &'static str {
        match (self.pass, self.expected_failure) {
            (true, true) => "fails, as expected",
            (true, false) => "pass",
            (false, _) => "FAIL",
        }
    }

    /// Passes when `value <= bound`, a bound at round-off level (the value
    /// is shown in the table, never in snapshots).
    pub fn roundoff(variant: &str, metric: &str, value: f64, bound: f64) -> Self {
        Self {
            roundoff: true,
            ..Self::at_most(variant, metric, value, bound, 2)
        }
    }

    /// The measured value as snapshots show it: `within bound` for round-off values.
    pub fn snapshot_value(&self) -> String {
        if self.roundoff {
            if self.pass {
                "within bound".into()
            } else {
                "OUT OF BOUND".into()
            }
        } else {
            self.measured.to_string()
        }
    }

    /// Passes when `value >= bound`.
    pub fn at_least(variant: &str, metric: &str, value: f64, bound: f64, digits: usize) -> Self {
        let expected = format!(">= {}", significant(bound, 3));
        Self::number(variant, metric, value, digits, expected, value >= bound)
    }

    /// Passes when `|value - expected| <= tolerance`.
    pub fn within(
        variant: &str,
        metric: &str,
        value: f64,
        expected: f64,
        tolerance: f64,
        digits: usize,
    ) -> Self {
        let text = format!(
            "{} +- {}",
            significant(expected, digits),
            significant(tolerance, 1)
        );
        Self::number(
            variant,
            metric,
            value,
            digits,
            text,
            (value - expected).abs() <= tolerance,
        )
    }

    /// Passes when `lo <= value <= hi`.
    pub fn between(
        variant: &str,
        metric: &str,
        value: f64,
        lo: f64,
        hi: f64,
        digits: usize,
    ) -> Self {
        let text = format!("{} to {}", significant(lo, digits), significant(hi, digits));
        Self::number(
            variant,
            metric,
            value,
            digits,
            text,
            (lo..=hi).contains(&value),
        )
    }

    /// A number recorded for the report, with no bound (always passes).
    pub fn record(variant: &str, metric: &str, value: f64, digits: usize, note: &str) -> Self {
        let expected = if note.is_empty() {
            "recorded".to_string()
        } else {
            format!("recorded ({note})")
        };
        Self::number(variant, metric, value, digits, expected, true)
    }

    /// A count or step number recorded for the report, with no bound (always passes).
    pub fn record_count(variant: &str, metric: &str, value: i64) -> Self {
        Self {
            variant: variant.into(),
            metric: metric.into(),
            measured: Measured::Integer(value),
            expected: "recorded".into(),
            pass: true,
            roundoff: false,
            expected_failure: false,
        }
    }

    /// Passes when the integer equals `expected`.
    pub fn equal(variant: &str, metric: &str, value: i64, expected: i64) -> Self {
        Self {
            variant: variant.into(),
            metric: metric.into(),
            measured: Measured::Integer(value),
            expected: format!("= {expected}"),
            pass: value == expected,
            roundoff: false,
            expected_failure: false,
        }
    }

    /// A claim that holds or not, with a description of what was seen.
    pub fn holds(
        variant: &str,
        metric: &str,
        seen: impl Into<String>,
        expected: &str,
        pass: bool,
    ) -> Self {
        Self {
            variant: variant.into(),
            metric: metric.into(),
            measured: Measured::Text(seen.into()),
            expected: expected.into(),
            pass,
            roundoff: false,
            expected_failure: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(significant(0.0107142, 3), "0.0107");
        assert_eq!(significant(1352.0, 4), "1352");
        assert_eq!(significant(1.98765, 3), "1.99");
        assert_eq!(significant(-1748.06, 4), "-1748");
        assert_eq!(significant(3.2e-14, 2), "3.2e-14");
        assert_eq!(significant(-1e-20, 1), "-1e-20");
        assert_eq!(significant(-0.0000001, 2), "-1.0e-7");
        assert_eq!(significant(5e-4, 3), "0.000500");
        assert_eq!(significant(-0.0004, 1), "-0.0004");
        assert_eq!(significant(0.0, 3), "0");
    }

    #[test]
    fn bounds() {
        assert!(Check::at_most("a", "m", 1.0, 1.0, 2).pass);
        assert!(!Check::at_most("a", "m", 1.1, 1.0, 2).pass);
        assert!(Check::within("a", "m", 0.00166, 0.0016, 1e-4, 2).pass);
        assert!(!Check::within("a", "m", 0.00171, 0.0016, 1e-4, 2).pass);
        assert!(!Check::equal("a", "m", 1351, 1352).pass);
    }
}
