//! Progress of a run: a bar with rate and ETA on a terminal, plain lines otherwise.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Reports how far a run has got.
pub enum Progress {
    /// An indicatif bar on a terminal.
    Bar(ProgressBar),
    /// A line every tenth of the run or every 30 s, when not a terminal.
    Lines {
        total: u64,
        start: Instant,
        first: u64,
        last_line: Instant,
        last_tenth: u64,
    },
}

impl Progress {
    /// Progress from step `first` to step `total`.
    pub fn new(first: u64, total: u64) -> Self {
        if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(total);
            bar.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{wide_bar}] {pos}/{len} steps, {per_sec}, ETA {eta}",
                )
                .expect("a valid template")
                .progress_chars("=> "),
            );
            bar.set_position(first);
            Progress::Bar(bar)
        } else {
            let now = Instant::now();
            Progress::Lines {
                total,
                start: now,
                first,
                last_line: now,
                last_tenth: first * 10 / total.max(1),
            }
        }
    }

    /// The run has taken `step` steps.
    pub fn update(&mut self, step: u64) {
        match self {
            Progress::Bar(bar) => bar.set_position(step),
            Progress::Lines {
                total,
                start,
                first,
                last_line,
                last_tenth,
            } => {
                let tenth = step * 10 / (*total).max(1);
                if tenth > *last_tenth || last_line.elapsed() > Duration::from_secs(30) {
                    *last_tenth = tenth;
                    *last_line = Instant::now();
                    let rate = (step - *first) as f64 / start.elapsed().as_secs_f64().max(1e-9);
                    let eta = (*total - step) as f64 / rate.max(1e-9);
                    eprintln!(
                        "step {step}/{total} ({:.0} %), {rate:.0} steps/s, ETA {eta:.0} s",
                        100.0 * step as f64 / (*total).max(1) as f64
                    );
                }
            }
        }
    }

    /// The run stopped.
    pub fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish();
        }
    }
}
