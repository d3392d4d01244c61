//! One row of the validation table, and what kind of claim it is.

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

/// What a row's expected value is, and so what its result can prove.
///
/// Only the two asserted kinds pass or fail; the record counts them apart, so
/// that a consistency check is never read as validated physics and a recorded
/// number never as a pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// Asserted against a reference granmpm does not compute: an analytic or
    /// closed-form solution, a conservation law, a published law or
    /// experiment, or another code's published figure.
    Reference,
    /// Asserted against granmpm itself: the same problem in another
    /// dimension, with another integrator, grid, time step or thread count,
    /// or an order of convergence.
    Consistency,
    /// A number recorded for the report, with no bound: it cannot fail.
    Recorded,
    /// A known gap: a measured value that does not yet meet the reference
    /// shown beside it. It does not fail the suite and is never counted as
    /// passed; it closes when a fix turns it into an asserted row.
    Gap,
}

impl Kind {
    /// Every kind, in the order of the record.
    pub const ALL: [Kind; 4] = [
        Kind::Reference,
        Kind::Consistency,
        Kind::Recorded,
        Kind::Gap,
    ];

    /// The word the table's kind column shows.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Reference => "reference",
            Kind::Consistency => "consistency",
            Kind::Recorded => "recorded",
            Kind::Gap => "known gap",
        }
    }

    /// Whether rows of this kind pass or fail.
    pub fn asserted(self) -> bool {
        matches!(self, Kind::Reference | Kind::Consistency)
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
    /// The expected value or the bound, as text (for a gap, the reference).
    pub expected: String,
    /// What the expected value is (reference, consistency, recorded, gap).
    pub kind: Kind,
    /// Whether the claim holds (for a gap: whether the measured value now
    /// meets its reference; for a recorded row, always true).
    pub pass: bool,
    /// The value is round-off (a conservation error, an exact-zero check):
    /// snapshots show only whether it is within its bound, never its digits.
    pub roundoff: bool,
    /// A failure that the literature expects (original MPM breaking on a fine
    /// grid, cpGIMP's box collapsing under rotation): when it happens as
    /// expected the check passes, and the table says "fails, as expected".
    pub expected_failure: bool,
}

/// `value` with the fewest significant digits (up to `most`) that show it
/// exactly, so that a bound or a tolerance prints as it is (`0.025`, not `0.02`).
pub fn shortest(value: f64, most: usize) -> String {
    (1..most)
        .map(|d| significant(value, d))
        .find(|s| {
            s.parse::<f64>()
                .is_ok_and(|v| (v - value).abs() <= 1e-9 * value.abs())
        })
        .unwrap_or_else(|| significant(value, most))
}

impl Check {
    fn number(
        kind: Kind,
        (variant, metric): (&str, &str),
        (value, digits): (f64, usize),
        expected: String,
        pass: bool,
    ) -> Self {
        Self {
            variant: variant.into(),
            metric: metric.into(),
            measured: Measured::Number { value, digits },
            expected,
            kind,
            pass,
            roundoff: false,
            expected_failure: false,
        }
    }

    /// Passes when `value <= bound` (the bound shown as it is, to at most
    /// `digits.max(4)` significant digits).
    pub fn at_most(
        kind: Kind,
        variant: &str,
        metric: &str,
        value: f64,
        bound: f64,
        digits: usize,
    ) -> Self {
        Self::bounded(kind, (variant, metric), (value, digits), "<=", bound)
    }

    /// A row that holds when `value` is on the side `relation` (`<=` or
    /// `>=`) of `bound`, the bound shown as it is (to at most
    /// `digits.max(4)` significant digits).
    fn bounded(
        kind: Kind,
        names: (&str, &str),
        (value, digits): (f64, usize),
        relation: &str,
        bound: f64,
    ) -> Self {
        let holds = if relation == "<=" {
            value <= bound
        } else {
            value >= bound
        };
        let expected = format!("{relation} {}", shortest(bound, digits.max(4)));
        Self::number(kind, names, (value, digits), expected, holds)
    }

    /// Passes when `value >= bound`.
    pub fn at_least(
        kind: Kind,
        variant: &str,
        metric: &str,
        value: f64,
        bound: f64,
        digits: usize,
    ) -> Self {
        Self::bounded(kind, (variant, metric), (value, digits), ">=", bound)
    }

    /// Passes when `|value - expected| <= tolerance` (the tolerance shown as
    /// it is, to at most 3 significant digits).
    pub fn within(
        kind: Kind,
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
            shortest(tolerance, 3)
        );
        Self::number(
            kind,
            (variant, metric),
            (value, digits),
            text,
            (value - expected).abs() <= tolerance,
        )
    }

    /// Passes when `lo <= value <= hi`.
    pub fn between(
        kind: Kind,
        variant: &str,
        metric: &str,
        value: f64,
        lo: f64,
        hi: f64,
        digits: usize,
    ) -> Self {
        let text = format!("{} to {}", shortest(lo, digits), shortest(hi, digits));
        Self::number(
            kind,
            (variant, metric),
            (value, digits),
            text,
            (lo..=hi).contains(&value),
        )
    }

    /// Passes when the integer equals `expected`.
    pub fn equal(kind: Kind, variant: &str, metric: &str, value: i64, expected: i64) -> Self {
        Self {
            variant: variant.into(),
            metric: metric.into(),
            measured: Measured::Integer(value),
            expected: format!("= {expected}"),
            kind,
            pass: value == expected,
            roundoff: false,
            expected_failure: false,
        }
    }

    /// A claim that holds or not, with a description of what was seen.
    pub fn holds(
        kind: Kind,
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
            kind,
            pass,
            roundoff: false,
            expected_failure: false,
        }
    }

    /// Passes when `value <= bound`, a bound at round-off level (the value
    /// is shown in the table, never in snapshots).
    pub fn roundoff(kind: Kind, variant: &str, metric: &str, value: f64, bound: f64) -> Self {
        Self {
            roundoff: true,
            ..Self::at_most(kind, variant, metric, value, bound, 2)
        }
    }

    /// Passes when `value <= bound`, for a value whose digits are noise far
    /// below the bound (a block at rest moves micrometres against a bound
    /// of centimetres): the table shows the value, snapshots only whether
    /// it holds.
    pub fn well_within(kind: Kind, variant: &str, metric: &str, value: f64, bound: f64) -> Self {
        Self {
            roundoff: true,
            ..Self::at_most(kind, variant, metric, value, bound, 2)
        }
    }

    /// A run that the literature expects to fail: passes when it failed as
    /// expected (`failed`), and shows as "fails, as expected".
    pub fn expected_failure(
        kind: Kind,
        variant: &str,
        metric: &str,
        seen: impl Into<String>,
        expected: &str,
        failed: bool,
    ) -> Self {
        Self {
            expected_failure: true,
            ..Self::holds(kind, variant, metric, seen, expected, failed)
        }
    }

    /// A number recorded for the report, with no bound: kind
    /// [`Kind::Recorded`], never counted as passed.
    pub fn record(variant: &str, metric: &str, value: f64, digits: usize, note: &str) -> Self {
        let expected = if note.is_empty() {
            "no bound".to_string()
        } else {
            format!("no bound ({note})")
        };
        Self::number(
            Kind::Recorded,
            (variant, metric),
            (value, digits),
            expected,
            true,
        )
    }

    /// A count or step number recorded for the report, with no bound.
    pub fn record_count(variant: &str, metric: &str, value: i64) -> Self {
        Self {
            kind: Kind::Recorded,
            expected: "no bound".into(),
            ..Self::equal(Kind::Recorded, variant, metric, value, value)
        }
    }

    /// A description recorded for the report, with no bound.
    pub fn record_text(variant: &str, metric: &str, seen: impl Into<String>, note: &str) -> Self {
        let expected = if note.is_empty() {
            "no bound".to_string()
        } else {
            format!("no bound ({note})")
        };
        Self::holds(Kind::Recorded, variant, metric, seen, &expected, true)
    }

    /// A known gap: `measured` beside the `reference` it does not yet meet
    /// (`meets` says whether it now does, when the row should become an
    /// asserted one). Never counted as passed, never a failure.
    pub fn gap(
        variant: &str,
        metric: &str,
        measured: Measured,
        reference: &str,
        meets: bool,
    ) -> Self {
        Self {
            variant: variant.into(),
            metric: metric.into(),
            measured,
            expected: reference.into(),
            kind: Kind::Gap,
            pass: meets,
            roundoff: false,
            expected_failure: false,
        }
    }

    /// Whether the row is asserted and does not hold: what fails the suite.
    pub fn failed(&self) -> bool {
        self.kind.asserted() && !self.pass
    }

    /// Whether the row is asserted and holds.
    pub fn passed(&self) -> bool {
        self.kind.asserted() && self.pass
    }

    /// The result column: `pass`, `FAIL`, `fails, as expected`, `recorded`,
    /// or for a gap `known gap` (`meets it in this run` where it does).
    pub fn result(&self) -> &'static str {
        match (self.kind, self.pass, self.expected_failure) {
            (Kind::Recorded, _, _) => "recorded",
            (Kind::Gap, false, _) => "known gap",
            (Kind::Gap, true, _) => "meets it in this run",
            (_, true, true) => "fails, as expected",
            (_, true, false) => "pass",
            (_, false, _) => "FAIL",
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
    fn bounds_print_as_they_are() {
        assert_eq!(shortest(0.025, 3), "0.025");
        assert_eq!(shortest(1e-12, 3), "1e-12");
        assert_eq!(shortest(0.0096082, 3), "0.00961");
        let c = Check::within(Kind::Reference, "a", "m", 0.49, 0.5, 0.025, 3);
        assert_eq!(c.expected, "0.500 +- 0.025");
    }

    #[test]
    fn bounds() {
        let r = Kind::Reference;
        assert!(Check::at_most(r, "a", "m", 1.0, 1.0, 2).pass);
        assert!(!Check::at_most(r, "a", "m", 1.1, 1.0, 2).pass);
        assert!(Check::within(r, "a", "m", 0.00166, 0.0016, 1e-4, 2).pass);
        assert!(!Check::within(r, "a", "m", 0.00171, 0.0016, 1e-4, 2).pass);
        assert!(!Check::equal(r, "a", "m", 1351, 1352).pass);
    }

    #[test]
    fn only_asserted_rows_pass_or_fail() {
        let recorded = Check::record("a", "m", 1e9, 2, "");
        assert!(!recorded.passed() && !recorded.failed());
        assert_eq!(recorded.result(), "recorded");
        let gap = Check::gap("a", "m", Measured::Integer(3), "= 2", false);
        assert!(!gap.passed() && !gap.failed());
        assert_eq!(gap.result(), "known gap");
        let failed = Check::at_most(Kind::Consistency, "a", "m", 2.0, 1.0, 2);
        assert!(failed.failed() && !failed.passed());
        let expected = Check::expected_failure(Kind::Reference, "a", "run", "stops", "stops", true);
        assert!(expected.passed());
        assert_eq!(expected.result(), "fails, as expected");
    }
}
