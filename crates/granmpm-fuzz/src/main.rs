//! `granmpm-fuzz`: a structure-aware fuzzer, on stable Rust, for the
//! scenario reader and builder and the checkpoint reader. Run it with
//! `cargo xtask fuzz`.
//!
//!     granmpm-fuzz [--target scenario|checkpoint|all] [--runs N] [--seed S] [--out DIR]
//!                  [--memory MB|process|beyond-process]
//!
//! The scenario target starts from every file of `tests/scenarios/` (the
//! bad-file catalog, the paper's experiments, the validation set-ups) and
//! mutates numbers, strings, arrays, lines and tables (`mutate.rs`); each
//! input is parsed and, when it parses, written back and read again (the
//! same scenario, the same text), then built in its own dimension, with a
//! memory limit of 256 MB so that no input can exhaust the machine (with
//! `--memory process`, the limit the process has; with `--memory
//! beyond-process`, four times it: run under a small `ulimit -v`, an input
//! that the estimate lets through and whose allocation then fails must be
//! an error, not an abort); a
//! scenario that builds with at most 2000 points is stepped three steps, its
//! mass (the same bits) and, where nothing acts from outside, its momentum
//! (to round-off) checked, and its checkpoint encoded, decoded and encoded
//! again to the same bytes (`oracle.rs`). The
//! checkpoint target starts from checkpoints of a few of those scenarios
//! after some steps and flips bits, edits the length fields, cuts and
//! inserts bytes, half the time setting the checksum right again; each input
//! is decoded in every dimension and, when it decodes, rebuilt into a
//! simulation. A panic is a failure: each distinct one (by its place in
//! the code) is saved to `DIR/<target>/` with the input that made it, and the
//! run exits 1. The same seed gives the same inputs. With
//! `GRANMPM_FUZZ_TRACE=FILE` every input is written to FILE before it runs,
//! so that an abort (out of memory, a stack overflow) leaves its input there.
#![allow(clippy::print_stdout, clippy::print_stderr)]

mod mutate;
mod oracle;
mod rng;

use granmpm_io::checkpoint::{self, Checkpoint};
use granmpm_io::{OutputLengths, Scenario};
use granmpm_solver::Simulation;
use rng::Rng;
use std::collections::BTreeMap;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

/// The place and message of the last panic, set by the panic hook.
static LAST_PANIC: Mutex<Option<(String, String)>> = Mutex::new(None);

/// The memory a set-up may take (its estimate): 256 MB by default, or
/// with `--memory process` what the process may take (its `ulimit -v`, its
/// cgroup, the machine), read once.
static MEMORY_LIMIT: std::sync::OnceLock<Option<u64>> = std::sync::OnceLock::new();

fn memory_limit() -> Option<u64> {
    *MEMORY_LIMIT.get().unwrap_or(&Some(256 << 20))
}

fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios")
}

/// Every scenario file under `tests/scenarios/`, as (name, text).
fn scenario_seeds() -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut dirs = vec![scenario_dir()];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "toml") {
                if let Ok(text) = std::fs::read_to_string(&path) {
                    out.push((path.display().to_string(), text));
                }
            }
        }
    }
    out.sort();
    out
}

/// Parse a scenario, check its text round trip, build it in its dimension
/// and, when it builds, step it and check its mass, momentum and
/// checkpoint (`oracle.rs`).
fn scenario_target(text: &str) {
    let path = scenario_dir().join("fuzz.toml");
    let Ok(s) = Scenario::from_toml(text, &path) else {
        return;
    };
    oracle::text_round_trip(&s, &path);
    let Ok(d) = s.check_dimension(&path) else {
        return;
    };
    match d {
        1 => build_and_step::<1>(&s, &path),
        2 => build_and_step::<2>(&s, &path),
        _ => build_and_step::<3>(&s, &path),
    }
}

fn build_and_step<const D: usize>(s: &Scenario, path: &Path) {
    if let Ok(setup) = s.build_within::<D>(path, memory_limit()) {
        oracle::step_and_check(s, path, setup);
    }
}

/// Checkpoints of the seed scenarios that build and run a few steps.
fn checkpoint_seeds(scenarios: &[(String, String)]) -> Vec<(String, Vec<u8>)> {
    fn encode<const D: usize>(s: &Scenario, path: &Path) -> Option<Vec<u8>> {
        let mut setup = s.build_within::<D>(path, memory_limit()).ok()?;
        let steps = setup.steps.min(3);
        setup.simulation.run(steps).ok()?;
        let cp = Checkpoint {
            scenario: s.clone(),
            scenario_path: path.to_path_buf(),
            total_steps: setup.steps,
            state: setup.simulation.state(),
            outputs: OutputLengths::default(),
            pieces: Vec::new(),
        };
        checkpoint::encode(&cp).ok()
    }
    let mut out = Vec::new();
    for (name, text) in scenarios {
        let path = PathBuf::from(name);
        let Ok(s) = Scenario::from_toml(text, &path) else {
            continue;
        };
        if s.points.len() + s.blocks.len() + s.disks.len() > 6 {
            continue; // Small states only: the fuzzer decodes them a million times.
        }
        let bytes = match s.dimension {
            1 => encode::<1>(&s, &path),
            2 => encode::<2>(&s, &path),
            3 => encode::<3>(&s, &path),
            _ => None,
        };
        if let Some(b) = bytes.filter(|b| b.len() < 200_000) {
            out.push((name.clone(), b));
        }
    }
    out
}

/// Decode a checkpoint in every dimension and rebuild its simulation.
fn checkpoint_target(bytes: &[u8]) {
    fn one<const D: usize>(bytes: &[u8]) {
        if let Ok(cp) = checkpoint::decode::<D>(Path::new("fuzz.bin"), bytes) {
            if let Ok(mut sim) = Simulation::from_state(cp.state) {
                let _ = sim.step();
            }
        }
    }
    one::<1>(bytes);
    one::<2>(bytes);
    one::<3>(bytes);
}

/// What a run found.
struct Findings {
    runs: u64,
    /// Each distinct panic (by place) with its message and the input.
    crashes: BTreeMap<String, (String, Vec<u8>)>,
}

/// Run `target` on `runs` mutated inputs from `seeds`.
fn fuzz(
    seeds: &[Vec<u8>],
    runs: u64,
    rng: &mut Rng,
    mutate: impl Fn(&mut Rng, &[u8], &[u8]) -> Vec<u8>,
    target: impl Fn(&[u8]),
) -> Findings {
    let mut findings = Findings {
        runs: 0,
        crashes: BTreeMap::new(),
    };
    let start = Instant::now();
    let mut last_report = Instant::now();
    let trace = std::env::var_os("GRANMPM_FUZZ_TRACE").map(PathBuf::from);
    for i in 0..runs {
        let seed = rng.pick(seeds);
        let other = rng.pick(seeds);
        let mut input = seed.clone();
        for _ in 0..1 + rng.below(3) {
            input = mutate(rng, &input, other);
        }
        if let Some(trace) = &trace {
            // Every input, before it runs: an abort (not a panic) leaves the culprit here.
            let _ = std::fs::write(trace, &input);
        }
        *LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()) = None;
        let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| target(&input)));
        findings.runs += 1;
        if outcome.is_err() {
            let (place, message) = LAST_PANIC
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .take()
                .unwrap_or_else(|| ("unknown".into(), "unknown".into()));
            findings
                .crashes
                .entry(place)
                .or_insert((message, input.clone()));
        }
        if last_report.elapsed().as_secs() >= 10 {
            last_report = Instant::now();
            eprintln!(
                "  {} of {runs} inputs, {:.0}/s, {} distinct panics",
                i + 1,
                (i + 1) as f64 / start.elapsed().as_secs_f64(),
                findings.crashes.len()
            );
        }
    }
    findings
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let runs: u64 = value("--runs")
        .and_then(|v| v.parse().ok())
        .unwrap_or(1_000_000);
    let seed: u64 = value("--seed").and_then(|v| v.parse().ok()).unwrap_or(1);
    let target = value("--target").unwrap_or_else(|| "all".into());
    let limit = match value("--memory").as_deref() {
        None => Some(256 << 20),
        Some("process") => granmpm_io::memory::available_bytes(),
        // Four times what the process may take: set-ups that the estimate
        // lets through and the address space cannot hold, so that failed
        // allocations are met (each must be an error).
        Some("beyond-process") => {
            granmpm_io::memory::available_bytes().map(|b| b.saturating_mul(4))
        }
        Some(mb) => match mb.parse::<u64>() {
            Ok(mb) => Some(mb << 20),
            Err(_) => {
                eprintln!(
                    "granmpm-fuzz: --memory takes a number of MB, `process` or `beyond-process`, got `{mb}`"
                );
                return ExitCode::from(2);
            }
        },
    };
    let _ = MEMORY_LIMIT.set(limit);
    if let Some(l) = limit {
        println!("set-ups within {} MB", l >> 20);
    }
    let out = value("--out")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/fuzz"));
    std::panic::set_hook(Box::new(|info| {
        let place = info
            .location()
            .map_or("unknown".into(), |l| format!("{}:{}", l.file(), l.line()));
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        *LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()) = Some((place, message));
    }));
    let scenarios = scenario_seeds();
    let mut failed = false;
    let mut rng = Rng::new(seed);
    let mut report = |name: &str, f: Findings, seconds: f64, ext: &str| {
        println!(
            "{name}: {} inputs in {seconds:.1} s ({:.0}/s), {} distinct panics",
            f.runs,
            f.runs as f64 / seconds,
            f.crashes.len()
        );
        let dir = out.join(name);
        for (k, (place, (message, input))) in f.crashes.iter().enumerate() {
            failed = true;
            let _ = std::fs::create_dir_all(&dir);
            let file = dir.join(format!("crash-{k}.{ext}"));
            let _ = std::fs::write(&file, input);
            println!(
                "  panic at {place}: {message}\n    input: {}",
                file.display()
            );
        }
    };
    if target == "scenario" || target == "all" {
        let seeds: Vec<Vec<u8>> = scenarios
            .iter()
            .map(|(_, t)| t.clone().into_bytes())
            .collect();
        println!(
            "scenario: {} seeds from {}",
            seeds.len(),
            scenario_dir().display()
        );
        let t = Instant::now();
        let f = fuzz(
            &seeds,
            runs,
            &mut rng,
            |rng, input, other| {
                mutate::scenario(
                    rng,
                    &String::from_utf8_lossy(input),
                    &String::from_utf8_lossy(other),
                )
                .into_bytes()
            },
            |input| scenario_target(&String::from_utf8_lossy(input)),
        );
        report("scenario", f, t.elapsed().as_secs_f64(), "toml");
        let n = |c: &std::sync::atomic::AtomicU64| c.load(std::sync::atomic::Ordering::Relaxed);
        println!(
            "  of those, {} built and stepped (mass checked), {} with momentum checked, {} checkpoints \
             round-tripped",
            n(&oracle::STEPPED),
            n(&oracle::MOMENTUM_CHECKED),
            n(&oracle::CHECKPOINTS)
        );
    }
    if target == "checkpoint" || target == "all" {
        let seeds: Vec<Vec<u8>> = checkpoint_seeds(&scenarios)
            .into_iter()
            .map(|(_, b)| b)
            .collect();
        println!("checkpoint: {} seeds", seeds.len());
        let t = Instant::now();
        let f = fuzz(
            &seeds,
            runs,
            &mut rng,
            |rng, input, _| mutate::checkpoint(rng, input),
            checkpoint_target,
        );
        report("checkpoint", f, t.elapsed().as_secs_f64(), "bin");
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
