//! granmpm's task runner, run as `cargo xtask <command>` (an alias in
//! `.cargo/config.toml`). It has no dependencies and shells out to `cargo`
//! for every build, so it compiles in a second.
//!
//! Commands:
//! * `validate [--full] [--case PATTERN] [--record]`: build (the optimised
//!   dev profile that `cargo test` shares), run the validation suite (its
//!   quick subset unless `--full`; `--record` runs the full suite), then
//!   every insta snapshot test; non-zero exit if anything fails.
//! * `fuzz [--runs N] [--target scenario|checkpoint|all] [--seed S]`: the
//!   structure-aware fuzzer of the scenario and checkpoint readers (the
//!   `fuzz` profile: optimised, overflow checks on); non-zero exit if any
//!   input makes them panic; then a tenth as many scenario inputs under
//!   `ulimit -v` (1 GiB), where a failed allocation must be an error.
//! * `bench [--quick]`: the benchmarks (`cargo bench`): the 1D step against
//!   the C loop, velocity fields, threads and Taichi in 2D and 3D, and the
//!   implicit step on a 2D quasi-static column, and the step's cost and
//!   memory per point from 1e3 to 1e7 points (with a 1e7-point 2D run's peak
//!   memory); each prints its ratios or figures, measured in the same run.
//! * `bench-mpi [--reps N] [--ranks K]`: strong scaling over MPI ranks: the
//!   1e6-point 2D step (`crates/granmpm-mpi/benches/scaling-2d.toml`) as a
//!   plain simulation, on 1 rank and on K (default 2), one thread each, in
//!   turn N times (default 3), with the ratios run by run; needs a system
//!   MPI (`.ci/run` says which packages).
//! * `kill [--python PATH]`: a 190,000-point run killed at 50 moments, every
//!   output folder read by pandas and VTK's reader (the ignored test of
//!   `crates/granmpm-cli/tests/kill.rs`; `cargo test` runs it at 7,600 points).
#![allow(clippy::print_stdout)]

use std::process::{Command, ExitCode};
use std::time::Instant;

const USAGE: &str = "\
usage: cargo xtask <command>

commands:
  validate [--full] [--case PATTERN] [--record]
      run the validation suite and the snapshot tests (one optimised build, shared with cargo test);
      by default the quick subset: every case on its coarse grids (a few minutes; what CI runs)
      --full           every resolution (12-28 minutes on 2 cores; the validation record)
      --case PATTERN   only the cases whose name contains PATTERN
      --record         run the full suite and copy its table and plots into docs/validation.md and
                       docs/validation/
  fuzz [--runs N] [--target scenario|checkpoint|all] [--seed S]
      fuzz the scenario reader and builder and the checkpoint reader (optimised, overflow checks on);
      N inputs per target (default 1000000, about three minutes each), then N/10 scenario inputs
      under ulimit -v 1 GiB (an allocation that fails must be an error, not an abort); crashes go
      to target/fuzz/
  bench [--quick]
      the benchmarks: the 1D step against the plain C loop, velocity fields in 2D and 3D, the step on
      every thread, 2D against Taichi's MLS-MPM where Python can import taichi
      ($GRANMPM_TAICHI_PYTHON), and the implicit step's Newton iterations, assembly and
      sparse-LU time on a 2D quasi-static column, the step's cost and bytes per point as the
      points grow (1D to 1e7, 2D and 3D to 1e6, every variant) and a 1e7-point 2D cpGIMP run's
      peak memory; --quick: the smaller sizes (a few minutes)
  bench-mpi [--reps N] [--ranks K]
      strong scaling over MPI ranks: the 1e6-point 2D step as a plain simulation, on 1 rank and on K
      (default 2), one thread each, in turn N times (default 3), the time per step and its ratios run
      by run, the bytes and messages a rank sends per step and its time in MPI calls; needs mpirun
      and MPI's headers
  kill [--python PATH]
      a 190,000-point run killed (SIGKILL) at 50 moments, every output folder then read by pandas and
      VTK's vtkXMLPolyDataReader: whole output steps only (about ten minutes, 3 GB of disk at the
      most); PATH is a Python that imports pandas and vtk (default python3)
  help
      this text";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("validate") => validate(&args[1..]),
        Some("fuzz") => fuzz(&args[1..]),
        Some("bench") => bench(&args[1..]),
        Some("bench-mpi") => bench_mpi(&args[1..]),
        Some("kill") => kill(&args[1..]),
        Some("help") | Some("--help") | Some("-h") | None => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("xtask: unknown command `{other}`\n\n{USAGE}");
            ExitCode::from(2)
        }
    }
}

/// The workspace's root folder.
fn root() -> &'static std::path::Path {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
}

/// Run `cargo` with `args` from the workspace root; report how long it took.
fn cargo(what: &str, args: &[&str], envs: &[(&str, &str)]) -> bool {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let root = root();
    println!("==> {what}: cargo {}", args.join(" "));
    let start = Instant::now();
    let status = Command::new(cargo)
        .args(args)
        .envs(envs.iter().copied())
        .current_dir(root)
        .status();
    let ok = matches!(status, Ok(s) if s.success());
    println!(
        "==> {what}: {} in {:.1} s",
        if ok { "ok" } else { "FAILED" },
        start.elapsed().as_secs_f64()
    );
    ok
}

fn kill(args: &[String]) -> ExitCode {
    let python = match args {
        [] => "python3".to_string(),
        [flag, path] if flag == "--python" => path.clone(),
        _ => {
            eprintln!("xtask kill: unknown option `{}`\n\n{USAGE}", args.join(" "));
            return ExitCode::from(2);
        }
    };
    let imports = Command::new(&python)
        .args(["-c", "import pandas, vtk"])
        .output();
    match imports {
        Ok(o) if o.status.success() => {}
        Ok(o) => {
            eprintln!(
                "xtask kill: `{python}` cannot import pandas and vtk ({}); \
                 `python3 -m venv V && V/bin/pip install pandas vtk`, then --python V/bin/python",
                String::from_utf8_lossy(&o.stderr).trim()
            );
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("xtask kill: cannot run `{python}`: {e}");
            return ExitCode::from(2);
        }
    }
    let run = [
        "test",
        "-p",
        "granmpm-cli",
        "--test",
        "kill",
        "--",
        "--ignored",
        "--nocapture",
        "at_the_issues_size",
    ];
    if cargo(
        "kill test at 190,000 points",
        &run,
        &[("GRANMPM_KILL_PYTHON", &python)],
    ) {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

fn bench(args: &[String]) -> ExitCode {
    let quick = match args {
        [] => false,
        [flag] if flag == "--quick" => true,
        _ => {
            eprintln!(
                "xtask bench: unknown option `{}`\n\n{USAGE}",
                args.join(" ")
            );
            return ExitCode::from(2);
        }
    };
    let mut ok = true;
    for name in [
        "step", "fields", "implicit", "scaling", "contact", "transfer",
    ] {
        let mut run = vec!["bench", "-p", "granmpm-solver", "--bench", name];
        if quick {
            run.extend(["--", "quick"]);
        }
        ok &= cargo(&format!("bench {name}"), &run, &[]);
    }
    if !quick {
        // The 1e7-point 2D run in a process of its own, for its peak memory.
        let run = [
            "bench",
            "-p",
            "granmpm-solver",
            "--bench",
            "scaling",
            "--",
            "large",
        ];
        ok &= cargo("bench scaling -- large", &run, &[]);
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

fn bench_mpi(args: &[String]) -> ExitCode {
    let (mut reps, mut ranks) = (3usize, 2usize);
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let value = it.next().and_then(|v| v.parse::<usize>().ok());
        match (flag.as_str(), value) {
            ("--reps", Some(n)) if n > 0 => reps = n,
            ("--ranks", Some(k)) if k > 1 => ranks = k,
            _ => {
                eprintln!(
                    "xtask bench-mpi: bad option `{}`\n\n{USAGE}",
                    args.join(" ")
                );
                return ExitCode::from(2);
            }
        }
    }
    let build = [
        "build",
        "--release",
        "-p",
        "granmpm-mpi",
        "--features",
        "mpi",
    ];
    if !cargo("build granmpm-mpi", &build, &[]) {
        return ExitCode::FAILURE;
    }
    let root = root();
    let bin = root.join("target/release/granmpm-mpi");
    let scenario = root.join("crates/granmpm-mpi/benches/scaling-2d.toml");
    let open_mpi = Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("Open MPI"));
    // The time per step a run reports ("... 1.2e-1 s per step ..."); 0
    // ranks: the plain simulation on one process.
    let run = |n: usize| -> Option<(f64, String)> {
        let plain = n == 0;
        let n = n.max(1);
        let mut cmd = if open_mpi {
            let mut c = Command::new("mpirun");
            c.args([
                "--oversubscribe",
                "--bind-to",
                "none",
                "-np",
                &n.to_string(),
            ])
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
            c
        } else {
            let mut c = Command::new("mpiexec");
            c.args(["-n", &n.to_string()]);
            c
        };
        cmd.arg(&bin).arg("time").arg(&scenario);
        if plain {
            cmd.arg("--plain");
        }
        let out = cmd.env("RAYON_NUM_THREADS", "1").output().ok()?;
        let text = String::from_utf8_lossy(&out.stderr).trim().to_string();
        if !out.status.success() {
            eprintln!("xtask bench-mpi: {n} ranks failed: {text}");
            return None;
        }
        let before = text.split(" s per step").next()?;
        let t = before.rsplit(' ').next()?.parse().ok()?;
        Some((t, text))
    };
    let (mut over_one, mut over_plain) = (Vec::new(), Vec::new());
    for rep in 1..=reps {
        let (Some((plain, t0)), Some((one, t1)), Some((many, tk))) = (run(0), run(1), run(ranks))
        else {
            return ExitCode::FAILURE;
        };
        for t in [t0, t1, tk] {
            println!("rep {rep}: {t}");
        }
        println!(
            "rep {rep}: time per step, 1 rank / {ranks} ranks {:.3}, plain / {ranks} ranks {:.3}, 1 rank / plain {:.3}",
            one / many,
            plain / many,
            one / plain
        );
        over_one.push(one / many);
        over_plain.push(plain / many);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        format!(
            "{:.3} (range {:.3}-{:.3})",
            v[v.len() / 2],
            v[0],
            v[v.len() - 1]
        )
    };
    println!(
        "speed-up on {ranks} ranks, median of {reps} runs in turn: over 1 rank {}, over the plain simulation {}",
        median(&mut over_one),
        median(&mut over_plain)
    );
    ExitCode::SUCCESS
}

/// The fuzzer's build, for `cargo run` and `cargo build` alike.
const FUZZ_BUILD: [&str; 7] = [
    "--profile",
    "fuzz",
    "--quiet",
    "-p",
    "granmpm-fuzz",
    "--bin",
    "granmpm-fuzz",
];

fn fuzz(args: &[String]) -> ExitCode {
    let mut pass_on: Vec<&str> = Vec::new();
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            flag @ ("--runs" | "--target" | "--seed") if i + 1 < args.len() => {
                pass_on.extend([flag, args[i + 1].as_str()]);
                i += 1;
            }
            other => {
                eprintln!("xtask fuzz: unknown or incomplete option `{other}`\n\n{USAGE}");
                return ExitCode::from(2);
            }
        }
        i += 1;
    }
    let mut run = vec!["run"];
    run.extend(FUZZ_BUILD);
    run.push("--");
    run.extend(&pass_on);
    let targets_scenarios = !pass_on
        .windows(2)
        .any(|w| w[0] == "--target" && w[1] == "checkpoint");
    let mut ok = cargo("fuzz", &run, &[]);
    if targets_scenarios {
        ok &= fuzz_under_address_limit(&pass_on);
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// Where cargo puts the builds: `CARGO_TARGET_DIR` (relative to where
/// cargo was run, as cargo reads it), else the workspace's `target/`.
fn target_dir() -> std::path::PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR").map(std::path::PathBuf::from) {
        Some(dir) if dir.is_relative() => std::env::current_dir().unwrap_or_default().join(dir),
        Some(dir) => dir,
        None => root().join("target"),
    }
}

/// The address-space limit of the fuzzer's second pass (`ulimit -v`, KiB):
/// 1 GiB, of which the set-ups get what the process's size and its worker
/// threads' reserve leave (about 880 MB on two cores).
const FUZZ_ADDRESS_SPACE_KIB: u64 = 1 << 20;

/// The fuzzer's second pass: the scenario target on a tenth of the inputs,
/// under `ulimit -v` with the set-ups' limit taken from the process, so
/// that an allocation the estimate lets through and the limit refuses is
/// met; an abort (not a panic) fails the pass and leaves its input named.
fn fuzz_under_address_limit(pass_on: &[&str]) -> bool {
    let mut build = vec!["build"];
    build.extend(FUZZ_BUILD);
    if !cargo("fuzz build", &build, &[]) {
        return false;
    }
    let binary = target_dir().join("fuzz").join("granmpm-fuzz");
    let mut args: Vec<String> = Vec::new();
    let mut runs = 1_000_000u64;
    let mut k = 0;
    while k < pass_on.len() {
        match pass_on[k] {
            "--runs" => runs = pass_on[k + 1].parse().unwrap_or(runs),
            "--seed" => args.extend(["--seed".into(), pass_on[k + 1].to_string()]),
            _ => {}
        }
        k += 2;
    }
    let runs = (runs / 10).max(1);
    let trace = target_dir()
        .join("fuzz")
        .join("address-space-last-input.toml");
    let command = format!(
        "ulimit -v {FUZZ_ADDRESS_SPACE_KIB} && exec '{}' --target scenario --memory process --runs {runs} {}",
        binary.display(),
        args.join(" ")
    );
    println!("==> fuzz under ulimit -v {FUZZ_ADDRESS_SPACE_KIB}: {runs} scenario inputs");
    let start = Instant::now();
    let status = Command::new("sh")
        .args(["-c", &command])
        .env("GRANMPM_FUZZ_TRACE", &trace)
        .current_dir(root())
        .status();
    let ok = matches!(status, Ok(s) if s.success());
    println!(
        "==> fuzz under ulimit -v: {} in {:.1} s",
        if ok { "ok" } else { "FAILED" },
        start.elapsed().as_secs_f64()
    );
    if let Ok(s) = status {
        if s.code() != Some(0) && s.code() != Some(1) {
            println!(
                "    the fuzzer died ({s}); the input it was running: {}",
                trace.display()
            );
        }
    }
    ok
}

fn validate(args: &[String]) -> ExitCode {
    let mut pass_on: Vec<&str> = Vec::new();
    let mut full = false;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            // The default; kept so that older scripts still run.
            "--quick" => {}
            "--full" => full = true,
            "--record" => {
                full = true;
                pass_on.push("--record");
            }
            "--case" if i + 1 < args.len() => {
                pass_on.extend(["--case", args[i + 1].as_str()]);
                i += 1;
            }
            other => {
                eprintln!("xtask validate: unknown or incomplete option `{other}`\n\n{USAGE}");
                return ExitCode::from(2);
            }
        }
        i += 1;
    }
    if !full {
        pass_on.push("--quick");
    }
    let start = Instant::now();
    let root = root();
    // One build of the suite and of the snapshot tests together: built
    // apart, the tests' dev-dependencies unify the features of shared
    // crates differently (bitflags, regex-automata) and faer's chain is
    // built twice (measured: 130 s more from a fresh clone).
    let snapshot_tests = [
        "--test",
        "paper",
        "--test",
        "validation",
        "--test",
        "scenarios",
    ];
    let mut build = vec![
        "build",
        "-p",
        "granmpm-validation",
        "-p",
        "granmpm-tests",
        "--bin",
        "granmpm-validate",
    ];
    build.extend(snapshot_tests);
    if !cargo("build", &build, &[]) {
        return ExitCode::FAILURE;
    }
    let target = target_dir();
    let exe = target.join("debug").join("granmpm-validate");
    // A table left by an earlier run is never compared.
    let report_dir = target.join("validation");
    let table = report_dir.join("quick_table.txt");
    let _ = std::fs::remove_file(&table);
    let report_text = report_dir.to_string_lossy().into_owned();
    if args.iter().all(|a| a != "--case") {
        pass_on.extend(["--out", report_text.as_str()]);
    }
    println!(
        "==> validation suite: {} {}",
        exe.display(),
        pass_on.join(" ")
    );
    let t = Instant::now();
    let suite = Command::new(&exe)
        .args(&pass_on)
        .current_dir(root)
        .status()
        .is_ok_and(|s| s.success());
    println!(
        "==> validation suite: {} in {:.1} s",
        if suite { "ok" } else { "FAILED" },
        t.elapsed().as_secs_f64()
    );
    // Every insta snapshot, which must match as committed (never written
    // here). The quick suite's table is the one the suite just wrote (so
    // that the suite runs once); after the full suite the test runs the
    // quick one itself.
    let mut envs = vec![("INSTA_UPDATE", "no"), ("INSTA_FORCE_PASS", "0")];
    let table_text = table.to_string_lossy().into_owned();
    if !full && args.iter().all(|a| a != "--case") {
        envs.push(("GRANMPM_VALIDATION_TABLE", table_text.as_str()));
    }
    let mut test = vec!["test", "-p", "granmpm-tests"];
    test.extend(snapshot_tests);
    let snapshots = cargo("snapshot tests", &test, &envs);
    println!(
        "==> validate ({} suite): suite {}, snapshots {} ({:.1} s); report in target/validation/report.md",
        if full { "full" } else { "quick" },
        if suite { "passed" } else { "FAILED" },
        if snapshots {
            "match"
        } else {
            "CHANGED or FAILED (review with `cargo insta review`)"
        },
        start.elapsed().as_secs_f64()
    );
    if suite && snapshots {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
