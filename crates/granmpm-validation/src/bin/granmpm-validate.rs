//! Run granmpm's validation suite: print the table, write the report and
//! the plots, exit non-zero if any check fails.
//!
//!     granmpm-validate [--quick] [--case PATTERN] [--record] [--out DIR]
//!
//! Usually run through `cargo xtask validate`. Each case is named as it
//! finishes, and every minute the cases still running are named with how
//! long they have run; `RUST_LOG=info` shows the runs inside each case.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use granmpm_validation::{
    cases, execute_all, known_gaps, markdown, table, CaseRun, Context, Counts,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Instant;

const USAGE: &str = "usage: granmpm-validate [--quick] [--case PATTERN] [--record] [--out DIR]

  --quick          the coarse subset (fewer grids), a couple of minutes
  --case PATTERN   only the cases whose name contains PATTERN (repeatable)
  --record         also copy the table and plots into docs/validation.md and docs/validation/
  --out DIR        where to write report.md and the plots (default: target/validation, and
                   target/validation/cases/PATTERN for --case, so the whole suite's report stays)";

struct Options {
    quick: bool,
    patterns: Vec<String>,
    record: bool,
    out: PathBuf,
}

fn workspace_root() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    root.canonicalize().unwrap_or(root)
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        quick: false,
        patterns: Vec::new(),
        record: false,
        out: PathBuf::new(),
    };
    let mut out = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => o.quick = true,
            "--record" => o.record = true,
            "--case" => o
                .patterns
                .push(args.next().ok_or("--case needs a PATTERN")?),
            "--out" => out = Some(PathBuf::from(args.next().ok_or("--out needs a DIR")?)),
            "-h" | "--help" => return Err(String::new()),
            other => return Err(format!("unknown option `{other}`")),
        }
    }
    if o.record && !o.patterns.is_empty() {
        return Err("--record records the whole suite into docs/; drop --case".into());
    }
    // A run of some cases writes its own report, beside the whole suite's.
    o.out = out.unwrap_or_else(|| {
        let base = workspace_root().join("target/validation");
        if o.patterns.is_empty() {
            base
        } else {
            base.join("cases").join(o.patterns.join("+"))
        }
    });
    Ok(o)
}

fn write_report(runs: &[CaseRun], dir: &Path, mode: &str) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    for run in runs {
        for plot in run.result.plots.iter().filter(|p| !p.series.is_empty()) {
            plot.write_svg(&dir.join(format!("{}.svg", plot.name)))
                .map_err(std::io::Error::other)?;
        }
        for movie in &run.result.movies {
            movie
                .write_svg(&dir.join(format!("{}.svg", movie.name)))
                .map_err(std::io::Error::other)?;
        }
    }
    let tmp = dir.join("report.md.tmp");
    std::fs::write(&tmp, markdown(runs, mode))?;
    std::fs::rename(tmp, dir.join("report.md"))
}

/// Copy the report into `docs/`: `docs/validation.md` with its images under `docs/validation/`.
fn record(dir: &Path) -> std::io::Result<()> {
    let docs = workspace_root().join("docs");
    let images = docs.join("validation");
    if images.exists() {
        for entry in std::fs::read_dir(&images)? {
            let path = entry?.path();
            if path.extension().is_some_and(|e| e == "svg") {
                std::fs::remove_file(path)?;
            }
        }
    }
    std::fs::create_dir_all(&images)?;
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.extension().is_some_and(|e| e == "svg") {
            std::fs::copy(&path, images.join(path.file_name().expect("a file")))?;
        }
    }
    let report = std::fs::read_to_string(dir.join("report.md"))?.replace("](", "](validation/");
    std::fs::write(docs.join("validation.md"), report)
}

/// How often the cases still running are named (s).
const HEARTBEAT: u64 = 60;

/// The map of running cases, whatever a panicking case left in it.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Every [`HEARTBEAT`] seconds until `finished`, name the cases `running`
/// (their index in `cases`, with when they started) on standard error.
fn heartbeat(
    cases: &[granmpm_validation::Case],
    running: &Mutex<BTreeMap<usize, Instant>>,
    finished: &AtomicBool,
) {
    let mut last = Instant::now();
    while !finished.load(Ordering::Relaxed) {
        std::thread::sleep(std::time::Duration::from_millis(250));
        if last.elapsed().as_secs() < HEARTBEAT {
            continue;
        }
        last = Instant::now();
        let now: Vec<String> = lock(running)
            .iter()
            .map(|(&k, start)| {
                let s = start.elapsed().as_secs();
                format!("{} ({}m {:02}s)", cases[k].name, s / 60, s % 60)
            })
            .collect();
        if !now.is_empty() {
            eprintln!("      ... running: {}", now.join(", "));
        }
    }
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let options = match parse() {
        Ok(o) => o,
        Err(e) => {
            if !e.is_empty() {
                eprintln!("granmpm-validate: {e}\n");
            }
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    let selected: Vec<_> = cases()
        .into_iter()
        .filter(|c| {
            options.patterns.is_empty()
                || options.patterns.iter().any(|p| c.name.contains(p.as_str()))
        })
        .collect();
    if selected.is_empty() {
        eprintln!(
            "granmpm-validate: no case matches {:?}; the cases are: {}",
            options.patterns,
            cases()
                .iter()
                .map(|c| c.name)
                .collect::<Vec<_>>()
                .join(", ")
        );
        return ExitCode::from(2);
    }
    let mode = if options.quick { "quick" } else { "full" };
    eprintln!("granmpm validation, {mode} suite: {} cases", selected.len());
    let start = Instant::now();
    // The cases run side by side, one per core (each on one thread); every
    // minute the cases still running are named, with how long they have run.
    let total = selected.len();
    let running: Mutex<BTreeMap<usize, Instant>> = Mutex::new(BTreeMap::new());
    let finished = AtomicBool::new(false);
    let runs = std::thread::scope(|scope| {
        scope.spawn(|| heartbeat(&selected, &running, &finished));
        let runs = execute_all(
            &selected,
            |k| {
                lock(&running).insert(k, Instant::now());
                Context::with_progress(options.quick, |m| tracing::info!("{m}"))
            },
            |k, run| {
                lock(&running).remove(&k);
                let n = Counts::of_checks(&run.result.checks);
                eprintln!(
                "[{}/{total}] {}: {}\n      {} asserted ({} reference, {} consistency), {}; {} recorded, {} known gaps; {:.1} s",
                k + 1,
                run.name,
                run.title,
                n.reference + n.consistency,
                n.reference,
                n.consistency,
                if n.failed() == 0 {
                    "all pass".to_string()
                } else {
                    format!("{} FAILED", n.failed())
                },
                n.recorded,
                n.gaps,
                run.seconds
            );
            },
        );
        finished.store(true, Ordering::Relaxed);
        runs
    });
    println!("\n{}", table(&runs));
    let counts = Counts::of(&runs);
    if let Err(e) = write_report(&runs, &options.out, mode) {
        eprintln!(
            "granmpm-validate: cannot write the report to {}: {e}",
            options.out.display()
        );
        return ExitCode::FAILURE;
    }
    println!("report: {}", options.out.join("report.md").display());
    // The quick suite's snapshot table, for `tests/validation.rs` to compare
    // without running the suite again (`cargo xtask validate`).
    if options.quick && options.patterns.is_empty() {
        let path = options.out.join("quick_table.txt");
        if let Err(e) = std::fs::write(&path, granmpm_validation::snapshot_table(&runs)) {
            eprintln!("granmpm-validate: cannot write {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    if options.record {
        if let Err(e) = record(&options.out) {
            eprintln!("granmpm-validate: cannot record into docs/: {e}");
            return ExitCode::FAILURE;
        }
        println!("recorded: docs/validation.md, docs/validation/*.svg");
    }
    let gaps = known_gaps(&runs);
    if !gaps.is_empty() {
        println!("\nknown gaps (measured beside the reference they miss; not counted as passed):");
        for g in &gaps {
            println!("- {g}");
        }
    }
    println!("\n{}", counts.headline());
    // The closing line counts the asserted rows only.
    println!(
        "{} passed, {} failed ({:.1} s)",
        counts.passed(),
        counts.failed(),
        start.elapsed().as_secs_f64()
    );
    if counts.failed() == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
