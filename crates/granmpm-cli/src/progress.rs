//! Progress of a run: a bar with rate and ETA on a terminal, plain lines
//! otherwise; nothing for a run that ends within a second.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// A run shows progress only once it has taken this long.
const QUIET: Duration = Duration::from_secs(1);

/// Reports how far a run has got.
pub struct Progress {
    first: u64,
    total: u64,
    start: Instant,
    terminal: bool,
    /// The bar, once shown (on a terminal).
    bar: Option<ProgressBar>,
    /// When not on a terminal: a line every tenth of the run or every 30 s.
    last_line: Instant,
    last_tenth: u64,
}

impl Progress {
    /// Progress from step `first` to step `total`.
    pub fn new(first: u64, total: u64) -> Self {
        let now = Instant::now();
        Self {
            first,
            total,
            start: now,
            terminal: std::io::stderr().is_terminal(),
            bar: None,
            last_line: now,
            last_tenth: first * 10 / total.max(1),
        }
    }

    /// The run has taken `step` steps.
    pub fn update(&mut self, step: u64) {
        if self.start.elapsed() < QUIET {
            return;
        }
        if self.terminal {
            let (first, total) = (self.first, self.total);
            let bar = self.bar.get_or_insert_with(|| {
                let bar = ProgressBar::new(total);
                bar.set_style(
                    ProgressStyle::with_template(
                        "{elapsed_precise} [{wide_bar}] {pos}/{len} steps, {per_sec}, ETA {eta}",
                    )
                    .expect("a valid template")
                    .progress_chars("=> "),
                );
                bar.set_position(first);
                bar
            });
            bar.set_position(step);
            return;
        }
        let tenth = step * 10 / self.total.max(1);
        if tenth > self.last_tenth || self.last_line.elapsed() > Duration::from_secs(30) {
            self.last_tenth = tenth;
            self.last_line = Instant::now();
            let rate = (step - self.first) as f64 / self.start.elapsed().as_secs_f64().max(1e-9);
            let eta = (self.total - step) as f64 / rate.max(1e-9);
            tell!(
                "step {step}/{} ({:.0} %), {rate:.0} steps/s, ETA {eta:.0} s",
                self.total,
                100.0 * step as f64 / self.total.max(1) as f64
            );
        }
    }

    /// The run stopped.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
    }
}
