//! The table, the counts by kind, the known gaps and the markdown report.

use crate::{Check, Kind, Plot};
use std::fmt::Write;

/// What one case produced.
#[derive(Clone, Debug, Default)]
pub struct CaseResult {
    /// The rows of the table.
    pub checks: Vec<Check>,
    /// The charts.
    pub plots: Vec<Plot>,
    /// Movies of runs (animated SVGs), shown after the charts.
    pub movies: Vec<granmpm_plot::Movie>,
    /// Findings worth a sentence in the report.
    pub notes: Vec<String>,
}

impl CaseResult {
    /// Whether no asserted check failed (recorded rows and known gaps
    /// neither pass nor fail).
    pub fn passed(&self) -> bool {
        !self.checks.iter().any(Check::failed)
    }
}

/// A finished case: its identity, result and run time.
#[derive(Clone, Debug)]
pub struct CaseRun {
    /// The case's short name.
    pub name: &'static str,
    /// Its title.
    pub title: &'static str,
    /// What it checks and where each bound comes from (markdown).
    pub about: &'static str,
    /// What it produced.
    pub result: CaseResult,
    /// Wall time (s).
    pub seconds: f64,
}

/// The rows of some runs counted by kind: what the record's headline says.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Rows asserted against an independent reference.
    pub reference: usize,
    /// Of those, the ones that failed.
    pub reference_failed: usize,
    /// Rows asserted against granmpm itself.
    pub consistency: usize,
    /// Of those, the ones that failed.
    pub consistency_failed: usize,
    /// Asserted rows (of either kind) that passed as expected failures.
    pub expected_failures: usize,
    /// Rows recorded with no bound.
    pub recorded: usize,
    /// Known gaps.
    pub gaps: usize,
}

impl Counts {
    /// Count the rows of `runs`.
    pub fn of(runs: &[CaseRun]) -> Self {
        Self::of_checks(runs.iter().flat_map(|r| &r.result.checks))
    }

    /// Count `checks`.
    pub fn of_checks<'a>(checks: impl IntoIterator<Item = &'a Check>) -> Self {
        let mut n = Self::default();
        for c in checks {
            match c.kind {
                Kind::Reference => {
                    n.reference += 1;
                    n.reference_failed += usize::from(!c.pass);
                }
                Kind::Consistency => {
                    n.consistency += 1;
                    n.consistency_failed += usize::from(!c.pass);
                }
                Kind::Recorded => n.recorded += 1,
                Kind::Gap => n.gaps += 1,
            }
            n.expected_failures += usize::from(c.passed() && c.expected_failure);
        }
        n
    }

    /// Asserted rows that failed: what makes the suite fail.
    pub fn failed(&self) -> usize {
        self.reference_failed + self.consistency_failed
    }

    /// Asserted rows that held.
    pub fn passed(&self) -> usize {
        self.reference + self.consistency - self.failed()
    }

    /// The headline, one line per kind.
    pub fn headline(&self) -> String {
        format!(
            "{} asserted against an independent reference: {} passed, {} failed\n\
             {} asserted consistency (granmpm against granmpm, orders of convergence): {} passed, {} failed\n\
             ({} of the passes are expected failures, shown as such)\n\
             {} recorded with no bound (never counted as passed)\n\
             {} known gaps (measured beside the reference they miss)",
            self.reference,
            self.reference - self.reference_failed,
            self.reference_failed,
            self.consistency,
            self.consistency - self.consistency_failed,
            self.consistency_failed,
            self.expected_failures,
            self.recorded,
            self.gaps,
        )
    }
}

/// The known gaps of `runs`, one line each: case, variant, metric, the
/// measured value and the reference it misses.
pub fn known_gaps(runs: &[CaseRun]) -> Vec<String> {
    runs.iter()
        .flat_map(|r| r.result.checks.iter().map(move |c| (r.name, c)))
        .filter(|(_, c)| c.kind == Kind::Gap)
        .map(|(case, c)| {
            format!(
                "{case}, {}: {}: measured {} against {}{}",
                c.variant,
                c.metric,
                c.measured,
                c.expected,
                if c.pass {
                    " (meets it in this run)"
                } else {
                    ""
                }
            )
        })
        .collect()
}

/// The table as aligned plain text: `case variant metric kind measured expected result`.
pub fn table(runs: &[CaseRun]) -> String {
    render(runs, |c| c.measured.to_string())
}

/// The table as snapshots hold it: round-off values shown only as within or
/// out of their bound, so that a snapshot fails on a real change, not on round-off.
pub fn snapshot_table(runs: &[CaseRun]) -> String {
    render(runs, Check::snapshot_value)
}

fn render(runs: &[CaseRun], measured: impl Fn(&Check) -> String) -> String {
    let mut rows = vec![[
        "case".to_string(),
        "variant".into(),
        "metric".into(),
        "kind".into(),
        "measured".into(),
        "expected".into(),
        "result".into(),
    ]];
    for r in runs {
        for c in &r.result.checks {
            rows.push([
                r.name.to_string(),
                c.variant.clone(),
                c.metric.clone(),
                c.kind.name().into(),
                measured(c),
                c.expected.clone(),
                c.result().into(),
            ]);
        }
    }
    let mut width = [0usize; 7];
    for row in &rows {
        for (w, cell) in width.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    for row in &rows {
        let line: Vec<String> = row
            .iter()
            .zip(width)
            .map(|(c, w)| format!("{c:<w$}"))
            .collect();
        out += line.join("  ").trim_end();
        out.push('\n');
    }
    out
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The markdown report: the counts by kind, the known gaps, the table, and a
/// section per case with what it checks, its counts, its notes and its plots
/// (SVG files beside the report).
pub fn markdown(runs: &[CaseRun], mode: &str) -> String {
    let counts = Counts::of(runs);
    let mut s = String::new();
    let _ = writeln!(s, "# granmpm validation report\n");
    let _ = writeln!(
        s,
        "Generated by `cargo xtask validate{}`. Every row is one of four kinds, and only the first two \
         pass or fail:\n",
        if mode == "quick" { " --quick" } else { "" }
    );
    let _ = writeln!(
        s,
        "| kind | what its expected value is | rows | passed | failed |\n|---|---|---|---|---|"
    );
    let _ = writeln!(
        s,
        "| reference | an independent reference: analytic or closed form, a conservation law, a published law or \
         experiment, another code's published figure | {} | {} | {} |",
        counts.reference,
        counts.reference - counts.reference_failed,
        counts.reference_failed
    );
    let _ = writeln!(
        s,
        "| consistency | granmpm against granmpm (another dimension, integrator, grid or time step) or an order of \
         convergence | {} | {} | {} |",
        counts.consistency,
        counts.consistency - counts.consistency_failed,
        counts.consistency_failed
    );
    let _ = writeln!(
        s,
        "| recorded | none: a number kept for the report, which cannot fail | {} | | |",
        counts.recorded
    );
    let _ = writeln!(
        s,
        "| known gap | a reference the measured value does not yet meet (below) | {} | | |\n",
        counts.gaps
    );
    let _ = writeln!(
        s,
        "{} of the passes are expected failures (a run the literature expects to break, shown as \"fails, as \
         expected\"). Every case below says what it checks and where each bound and each expected figure comes \
         from; where a case cites \"an independent implementation\", it is a reference step written apart from \
         granmpm, whose figures the project's issues 2 and 3 quote.\n",
        counts.expected_failures
    );
    let gaps = known_gaps(runs);
    let _ = writeln!(s, "## Known gaps\n");
    if gaps.is_empty() {
        let _ = writeln!(s, "None in this run.\n");
    } else {
        let _ = writeln!(
            s,
            "Where granmpm does not yet meet its reference. A gap closes by a fix that turns its row into an \
             asserted one.\n"
        );
        for g in &gaps {
            let _ = writeln!(s, "- {g}");
        }
        s.push('\n');
    }
    let _ = writeln!(s, "## The table\n");
    let _ = writeln!(
        s,
        "| case | variant | metric | kind | measured | expected | result |\n|---|---|---|---|---|---|---|"
    );
    for r in runs {
        for c in &r.result.checks {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                r.name,
                cell(&c.variant),
                cell(&c.metric),
                c.kind.name(),
                cell(&c.measured.to_string()),
                cell(&c.expected),
                if c.failed() { "**FAIL**" } else { c.result() }
            );
        }
    }
    for r in runs {
        let n = Counts::of_checks(&r.result.checks);
        let _ = writeln!(s, "\n## {}: {}\n", r.name, r.title);
        let _ = writeln!(s, "{}\n", r.about.trim());
        let _ = writeln!(
            s,
            "Rows: {} against a reference ({} failed), {} consistency ({} failed), {} recorded, {} known gaps. \
             Run time: {:.1} s.\n",
            n.reference, n.reference_failed, n.consistency, n.consistency_failed, n.recorded, n.gaps, r.seconds
        );
        for note in &r.result.notes {
            let _ = writeln!(s, "- {note}");
        }
        if !r.result.notes.is_empty() {
            s.push('\n');
        }
        for p in &r.result.plots {
            let _ = writeln!(s, "![{}]({}.svg)\n", p.title, p.name);
        }
        for m in &r.result.movies {
            let _ = writeln!(s, "![{} (an animation)]({}.svg)\n", m.title, m.name);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Measured;

    fn run(checks: Vec<Check>) -> CaseRun {
        CaseRun {
            name: "case",
            title: "t",
            about: "a",
            result: CaseResult {
                checks,
                ..Default::default()
            },
            seconds: 0.0,
        }
    }

    #[test]
    fn counts_keep_the_kinds_apart() {
        let runs = [run(vec![
            Check::at_most(Kind::Reference, "v", "m", 1.0, 2.0, 2),
            Check::at_most(Kind::Reference, "v", "m", 3.0, 2.0, 2),
            Check::at_least(Kind::Consistency, "v", "order", 2.0, 1.8, 2),
            Check::record("v", "r", 5.0, 2, ""),
            Check::gap("v", "g", Measured::Integer(9), "7.6 to 9.2", false),
        ])];
        let n = Counts::of(&runs);
        assert_eq!((n.reference, n.reference_failed), (2, 1));
        assert_eq!((n.consistency, n.consistency_failed), (1, 0));
        assert_eq!((n.recorded, n.gaps, n.failed(), n.passed()), (1, 1, 1, 2));
        assert!(!runs[0].result.passed());
        assert_eq!(known_gaps(&runs).len(), 1);
        let md = markdown(&runs, "quick");
        assert!(md.contains("## Known gaps") && md.contains("measured 9 against 7.6 to 9.2"));
        assert!(table(&runs).contains("known gap"));
    }
}
