//! granmpm's validation suite: the paper's experiments and the standard MPM
//! verification problems, each compared with its analytic solution, its
//! manufactured solution or the figures of an independent implementation.
//!
//! A [`Case`] runs its simulations and returns a [`CaseResult`]: rows of the
//! table ([`Check`]: variant, metric, measured, expected, pass), charts
//! ([`Plot`], written as SVG) and notes. The binary `granmpm-validate` (run
//! by `cargo xtask validate`) runs the cases, prints the table and writes the
//! report to `target/validation/`. The paper's set-ups live in [`paper`], so
//! that the tests and the examples build them from one place.
//!
//! **Depends on:** every library crate of granmpm, plotters (SVG only),
//! tracing. Nothing of granmpm depends on it but the tests.
//!
//! ```
//! let case = granmpm_validation::cases().into_iter().find(|c| c.name == "free-flight").unwrap();
//! let result = (case.run)(&mut granmpm_validation::Context::new(true));
//! assert!(result.passed());
//! ```

mod cases;
mod check;
mod code_path;
pub mod fit;
mod movie;
pub mod paper;
mod report;

pub use cases::cases;
pub use check::{shortest, Check, Kind, Measured};
pub use code_path::on_code_path;
pub use granmpm_plot::{significant, Legend, Plot, Series, Style};
pub use report::{known_gaps, markdown, snapshot_table, table, CaseResult, CaseRun, Counts};

/// The suite's set-ups, for studies beyond its rows (the example `fidelity`).
pub mod setups {
    use granmpm_io::Scenario;

    /// Set `s` (`tests/scenarios/validation/collapse.toml`) up as the case
    /// `collapse` sets up a column released at once on a plane: `a` times L0
    /// high, on cells of L0 / `n`, velocity fields on or off; the grid long
    /// enough for the run-out, the floor and the wall with their ghost
    /// layers, dt half the wave's cell-crossing time, the end time
    /// max(6 sqrt(H0 / g), 0.8 s).
    pub fn collapse(s: &mut Scenario, a: f64, n: usize, fields: bool) {
        crate::cases::collapse::set_up_plane(s, a, n, fields);
    }
}

/// One validation case.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    /// Short name, used by `--case` (`paper-1`, `mms`, ...).
    pub name: &'static str,
    /// One-line title.
    pub title: &'static str,
    /// What it checks and where each bound comes from (markdown, for the report).
    pub about: &'static str,
    /// The dimensions its simulations run in.
    pub dimensions: &'static [usize],
    /// Run it.
    pub run: fn(&mut Context) -> CaseResult,
}

/// What a case is told: full or quick, and where to report progress.
pub struct Context<'a> {
    /// The coarse subset (fewer grids) instead of the full case.
    pub quick: bool,
    progress: Box<dyn FnMut(&str) + 'a>,
}

impl<'a> Context<'a> {
    /// A context that reports progress through `tracing` at debug level.
    pub fn new(quick: bool) -> Self {
        Self {
            quick,
            progress: Box::new(|m| tracing::debug!("{m}")),
        }
    }

    /// A context that reports progress to `progress`.
    pub fn with_progress(quick: bool, progress: impl FnMut(&str) + 'a) -> Self {
        Self {
            quick,
            progress: Box::new(progress),
        }
    }

    /// Report progress (one run of a case started or finished).
    pub fn progress(&mut self, message: &str) {
        (self.progress)(message);
    }
}

/// Run the cases whose name contains `pattern` (all with `""`), quick or
/// full, and return what each produced with its run time.
pub fn run_cases(pattern: &str, quick: bool) -> Vec<CaseRun> {
    let selected: Vec<Case> = cases()
        .into_iter()
        .filter(|c| c.name.contains(pattern))
        .collect();
    execute_all(&selected, |_| Context::new(quick), |_, _| {})
}

/// Run `cases`, one per core at a time (each case on one thread: a case's
/// results do not depend on what runs beside it; `cases::parallel`),
/// calling `done(k, &run)` as case `k` finishes; the runs in the order of
/// `cases`. `context(k)` makes case `k`'s context.
pub fn execute_all<'a>(
    cases: &[Case],
    context: impl Fn(usize) -> Context<'a> + Sync,
    done: impl Fn(usize, &CaseRun) + Sync,
) -> Vec<CaseRun> {
    let indices: Vec<usize> = (0..cases.len()).collect();
    cases::parallel(&indices, |&k| {
        let run = cases[k].execute(&mut context(k));
        done(k, &run);
        run
    })
    .into_iter()
    .flatten()
    .collect()
}

impl Case {
    /// Run the case in `ctx` and time it.
    pub fn execute(&self, ctx: &mut Context) -> CaseRun {
        let start = std::time::Instant::now();
        let result = (self.run)(ctx);
        CaseRun {
            name: self.name,
            title: self.title,
            about: self.about,
            result,
            seconds: start.elapsed().as_secs_f64(),
        }
    }
}
