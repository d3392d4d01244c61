//! End-to-end tests of the `granmpm` command.

use assert_cmd::Command;
use granmpm_io::Scenario;
use std::path::{Path, PathBuf};

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios")
}

fn granmpm() -> Command {
    Command::cargo_bin("granmpm").expect("the binary is built")
}

/// `granmpm ARGS`, which must succeed.
fn ok(args: &[&str]) {
    granmpm().args(args).assert().success();
}

/// `granmpm run SCENARIO --out OUT`, which must succeed.
fn run_to(scenario: &Path, out: &Path) {
    ok(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Rows of points.csv as (step, id, field, x, vx).
fn rows(csv: &str) -> Vec<(u64, usize, u32, f64, f64)> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (s, i, f, x, v) = (col("step"), col("id"), col("field"), col("x"), col("vx"));
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[s].parse().unwrap(),
                c[i].parse().unwrap(),
                c[f].parse().unwrap(),
                c[x].parse().unwrap(),
                c[v].parse().unwrap(),
            )
        })
        .collect()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
    }
}

/// Experiment 1 from its scenario file: the outputs carry the numbers the
/// paper tests assert, and they read back to the library's bits.
#[test]
fn run_writes_the_outputs_of_experiment_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e1");
    let scenario = scenarios().join("paper/experiment-1.toml");
    run_to(&scenario, &out);
    let csv = read(&out.join("points.csv"));
    let rows = rows(&csv);
    assert_eq!(
        rows.len(),
        41 * 5,
        "41 output steps (every 50 of 2000, and step 0) of 5 points"
    );
    // Point 3 (id 2) flies free at 0.5 m/s until its field merges at step 1352.
    for &(step, id, _, _, vx) in &rows {
        if id == 2 && step <= 1350 {
            assert_eq!(vx, 0.5, "step {step}");
        }
    }
    let end = rows.iter().find(|r| r.0 == 2000 && r.1 == 2).unwrap();
    assert!((end.4 - 0.5).abs() > 0.1);
    // The same run through the library: the CSV holds its exact bits.
    let s = Scenario::load(&scenario).unwrap();
    let mut setup = s.build::<1>(&scenario).unwrap();
    setup.simulation.run(setup.steps).unwrap();
    for p in 0..5 {
        let r = rows.iter().find(|r| r.0 == 2000 && r.1 == p).unwrap();
        assert_eq!(
            r.3.to_bits(),
            setup.simulation.points().position(p)[0].to_bits()
        );
        assert_eq!(
            r.4.to_bits(),
            setup.simulation.points().velocity(p)[0].to_bits()
        );
    }
    let summary = read(&out.join("summary.csv"));
    assert_eq!(summary.lines().count(), 42);
    assert!(summary.starts_with("step,time,fields,gas_points,kinetic_energy,strain_energy,px\n"));
    let pvd = read(&out.join("points.pvd"));
    assert_eq!(pvd.matches("<DataSet").count(), 41);
    assert!(out.join("points_00002000.vtp").exists());
    for step in [500, 1000, 1500, 2000] {
        assert!(out.join(format!("checkpoint_{step:08}.bin")).exists());
    }
    assert!(!std::fs::read_dir(&out).unwrap().any(|e| e
        .unwrap()
        .path()
        .extension()
        .is_some_and(|x| x == "tmp")));
}

#[test]
fn check_prints_a_summary() {
    let scenario = scenarios().join("paper/experiment-1.toml");
    let out = granmpm()
        .args(["check", scenario.to_str().unwrap()])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("valid 1D scenario"), "{text}");
    assert!(text.contains("5 material points"), "{text}");
    assert!(text.contains("2000 steps"), "{text}");
    assert!(text.contains("memory of the simulation"), "{text}");
}

/// Resuming from any checkpoint gives the uninterrupted run's files, byte for byte.
#[test]
fn resume_is_bit_identical_from_every_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    let scenario = scenarios().join("paper/experiment-1.toml");
    ok(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        full.to_str().unwrap(),
        "--variant",
        "cpdi",
    ]);
    for step in [500, 1000, 1500] {
        let again = dir.path().join(format!("from-{step}"));
        copy_dir(&full, &again);
        let cp = again.join(format!("checkpoint_{step:08}.bin"));
        granmpm()
            .args(["resume", cp.to_str().unwrap()])
            .assert()
            .success();
        for file in [
            "points.csv",
            "summary.csv",
            "points.pvd",
            "points_00002000.vtp",
            "checkpoint_00002000.bin",
        ] {
            assert!(
                std::fs::read(full.join(file)).unwrap() == std::fs::read(again.join(file)).unwrap(),
                "{file} differs after resuming at {step}"
            );
        }
    }
    // Resumed into a new folder, the outputs continue there from the checkpoint on.
    let elsewhere = dir.path().join("elsewhere");
    let cp = full.join("checkpoint_00001500.bin");
    ok(&[
        "resume",
        cp.to_str().unwrap(),
        "--out",
        elsewhere.to_str().unwrap(),
    ]);
    let rows = rows(&read(&elsewhere.join("points.csv")));
    assert_eq!(
        rows.first().map(|r| r.0),
        Some(1550),
        "the first rows after the checkpoint"
    );
    // The state at the end is the same (the checkpoints differ only in the
    // output lengths they record).
    let last = |path: &Path| {
        read(path)
            .lines()
            .filter(|l| l.starts_with("2000,"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(
        last(&full.join("points.csv")),
        last(&elsewhere.join("points.csv"))
    );
}

/// A long run stopped by SIGINT writes a checkpoint and stops cleanly
/// (exit 130); resumed, it ends exactly as the uninterrupted run.
#[test]
fn interruption_writes_a_checkpoint_and_resume_finishes_identically() {
    let dir = tempfile::tempdir().unwrap();
    // 760 gaseous points, each its own velocity field, for 20000 steps: long
    // enough (about a second) to be interrupted.
    let text = r#"
        dimension = 1
        variant = "cpgimp"
        dt = 2e-5
        steps = 20000
        grid = { origin = [-0.2], spacing = 0.001, cells = [400] }
        [[materials]]
        name = "sand"
        model = "density-switch"
        youngs_modulus = 1e5
        critical_density = 1400
        [[blocks]]
        material = "sand"
        lower = [-0.19]
        upper = [0.19]
        points_per_cell = [2]
        density = 1300
        velocity = [0.02]
        [output]
        every = 5000
        files = ["points", "summary"]
    "#;
    let scenario = dir.path().join("long.toml");
    std::fs::write(&scenario, text).unwrap();
    let full = dir.path().join("full");
    run_to(&scenario, &full);
    let cut = dir.path().join("cut");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_granmpm"))
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            cut.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once the run has started (its step-0 output is written after
    // the Ctrl-C handler is installed).
    let started = std::time::Instant::now();
    while !cut.join("summary.csv").exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(100));
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("resume with"), "{stderr}");
    let checkpoint = std::fs::read_dir(&cut)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "bin"))
        .expect("a checkpoint was written");
    assert!(
        !checkpoint.ends_with("checkpoint_00020000.bin"),
        "the run was interrupted before its end"
    );
    granmpm()
        .args(["resume", checkpoint.to_str().unwrap()])
        .assert()
        .success();
    for file in ["summary.csv", "points.csv", "checkpoint_00020000.bin"] {
        assert!(
            std::fs::read(full.join(file)).unwrap() == std::fs::read(cut.join(file)).unwrap(),
            "{file} differs"
        );
    }
}

#[test]
fn every_bad_scenario_exits_2_with_its_message() {
    let dir = scenarios().join("bad");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let expected = Scenario::load(&path)
            .and_then(|s| s.validate(&path))
            .expect_err("bad")
            .to_string();
        let out = granmpm()
            .args(["check", path.to_str().unwrap()])
            .assert()
            .code(2)
            .get_output()
            .stderr
            .clone();
        let stderr = String::from_utf8(out).unwrap();
        assert!(stderr.contains(&expected), "{}: {stderr}", path.display());
        granmpm()
            .args([
                "run",
                path.to_str().unwrap(),
                "--out",
                "/nonexistent/never-written",
            ])
            .assert()
            .code(2);
        count += 1;
    }
    assert!(count >= 25);
}

#[test]
fn a_failing_run_exits_1_naming_the_point_and_the_step() {
    let dir = tempfile::tempdir().unwrap();
    let text = read(&scenarios().join("paper/experiment-2.toml"))
        .replace("steps = 1500", "steps = 100000")
        .replace("velocity = [0.5]", "velocity = [5.0]");
    let scenario = dir.path().join("flies-off.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = dir.path().join("out");
    let stderr = granmpm()
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(1)
        .get_output()
        .stderr
        .clone();
    let stderr = String::from_utf8(stderr).unwrap();
    assert!(
        stderr.contains("material point ") && stderr.contains(" at step "),
        "{stderr}"
    );
    assert_eq!(
        stderr.matches("support leaves the grid").count(),
        1,
        "the cause is said once: {stderr}"
    );
    assert!(stderr.contains("support leaves the grid"), "{stderr}");
    // What was written up to the failure is there and whole.
    assert!(read(&out.join("summary.csv")).lines().count() > 1);
}

#[test]
fn bad_checkpoints_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let scenario = scenarios().join("paper/experiment-3.toml");
    run_to(&scenario, &out);
    let good = std::fs::read(out.join("checkpoint_00002500.bin")).unwrap();
    let cases: [(&str, Vec<u8>, &str); 6] = [
        (
            "foreign.bin",
            b"hello, not a checkpoint".to_vec(),
            "not a granmpm checkpoint",
        ),
        (
            "truncated.bin",
            good[..good.len() / 2].to_vec(),
            "truncated or corrupt",
        ),
        (
            "newer.bin",
            {
                let mut b = good.clone();
                b[8] = 99;
                b
            },
            "checkpoint format 99 is newer",
        ),
        (
            "older.bin",
            {
                let mut b = good.clone();
                b[8] = 1;
                b
            },
            "checkpoint format 1 is older",
        ),
        (
            "version-0.bin",
            {
                let mut b = good.clone();
                b[8] = 0;
                b
            },
            "checkpoint format 0 is older",
        ),
        ("empty.bin", Vec::new(), "not a granmpm checkpoint"),
    ];
    for (name, bytes, message) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let stderr = granmpm()
            .args(["resume", path.to_str().unwrap()])
            .assert()
            .code(2)
            .get_output()
            .stderr
            .clone();
        let stderr = String::from_utf8(stderr).unwrap();
        assert!(stderr.contains(message), "{name}: {stderr}");
    }
    granmpm()
        .args(["resume", dir.path().join("missing.bin").to_str().unwrap()])
        .assert()
        .code(2);
}
