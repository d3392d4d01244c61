//! A run killed with SIGKILL at any moment leaves whole output steps only
//! (issue 22, item 1): every file a reader opens is whole. Before, one
//! `points.csv` grew by one `write` per output step, and Linux may end a
//! large write part-way when a fatal signal arrives: a pandas reader then
//! found a step cut mid-row (3 of 8 kills at 190,000 points).
//!
//! This test kills a smaller run (7,600 points: a 0.8 MB points file and a
//! 1 MB ParaView file per output step, 150 output steps in about 1.4 s) at
//! 50 moments spread over its first 0.9 s and checks every file with a
//! strict reader of its own. `cargo xtask kill` does the same at
//! the issue's size and reads the folders with pandas and VTK's reader.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The issue's 1D cpGIMP block (linear elastic, stretching at 0.01 1/s),
/// with `per_cell` points a cell over 3800 cells: outputs every 2 steps,
/// checkpoints every 50.
fn scenario(dir: &Path, per_cell: usize, steps: u64) -> PathBuf {
    let text = format!(
        r#"
        dimension = 1
        variant = "cpgimp"
        dt = 1e-5
        steps = {steps}
        velocity_fields = false
        grid = {{ origin = [-1.0], spacing = 0.01, cells = [4200] }}
        [[materials]]
        name = "block"
        model = "linear-elastic"
        youngs_modulus = 1e5
        [[blocks]]
        material = "block"
        lower = [0.0]
        upper = [38.0]
        points_per_cell = [{per_cell}]
        density = 1000
        velocity_gradient = [[0.01]]
        [output]
        every = 2
        checkpoint_every = 50
        files = ["points", "summary", "vtk"]
        "#
    );
    let path = dir.join("block.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A small, fixed sequence of pseudo-random numbers in [0, 1).
struct Moments(u64);

impl Moments {
    fn next(&mut self) -> f64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    n.sort();
    n
}

/// Every file a reader would open in `out` is whole, for a run of `n`
/// points; `Err` says which is not and why.
fn check_folder(out: &Path, n: usize) -> Result<(), String> {
    let step_of = |name: &str, suffix| granmpm_io::step_of_file(name, "points_", suffix);
    let mut point_steps = Vec::new();
    let mut header: Option<String> = None;
    for name in names(out) {
        let path = out.join(&name);
        if let Some(step) = step_of(&name, ".csv") {
            let text = std::fs::read_to_string(&path).map_err(|e| format!("{name}: {e}"))?;
            check_points_csv(&text, step, n, &mut header).map_err(|e| format!("{name}: {e}"))?;
            point_steps.push(step);
        } else if step_of(&name, ".vtp").is_some() {
            let text = std::fs::read_to_string(&path).map_err(|e| format!("{name}: {e}"))?;
            if !text.ends_with("</VTKFile>\n")
                || !text.contains(&format!("<Piece NumberOfPoints=\"{n}\""))
            {
                return Err(format!("{name}: not a whole file of {n} points"));
            }
        }
    }
    let summary = out.join("summary.csv");
    if summary.exists() {
        let text = std::fs::read_to_string(&summary).unwrap();
        if !text.ends_with('\n') {
            return Err("summary.csv ends mid-row".into());
        }
        let mut lines = text.lines();
        let width = lines.next().unwrap().split(',').count();
        let mut previous = None;
        for line in lines {
            let values: Vec<&str> = line.split(',').collect();
            let step: u64 = values[0]
                .parse()
                .map_err(|_| format!("summary.csv: {line}"))?;
            if values.len() != width
                || values.iter().any(|v| v.parse::<f64>().is_err())
                || previous.is_some_and(|p| p >= step)
                || !point_steps.contains(&step)
            {
                return Err(format!(
                    "summary.csv: row of step {step} is not whole, or not after the last, or has no points file"
                ));
            }
            previous = Some(step);
        }
    }
    let pvd = out.join("points.pvd");
    if pvd.exists() {
        let text = std::fs::read_to_string(&pvd).unwrap();
        if !text.trim_end().ends_with("</VTKFile>") {
            return Err("points.pvd is not whole".into());
        }
        for listed in text.split("file=\"").skip(1) {
            let file = listed.split('"').next().unwrap();
            if !out.join(file).is_file() {
                return Err(format!("points.pvd lists {file}, which is not there"));
            }
        }
    }
    Ok(())
}

/// A points file of step `step`: the header (the same as every other
/// file's), then `n` rows, ids 0..n in order, every value a number but the
/// phase.
fn check_points_csv(
    text: &str,
    step: u64,
    n: usize,
    header: &mut Option<String>,
) -> Result<(), String> {
    if !text.ends_with('\n') {
        return Err("ends mid-row".into());
    }
    let mut lines = text.lines();
    let head = lines.next().ok_or("empty")?;
    if header.get_or_insert_with(|| head.to_string()) != head {
        return Err("its header is not the other files'".into());
    }
    let width = head.split(',').count();
    let phase = head.split(',').position(|c| c == "phase").unwrap();
    let mut rows = 0;
    for (k, line) in lines.enumerate() {
        let values: Vec<&str> = line.split(',').collect();
        let whole = values.len() == width
            && values[0] == step.to_string()
            && values[2] == k.to_string()
            && values
                .iter()
                .enumerate()
                .all(|(i, v)| i == phase || v.parse::<f64>().is_ok_and(f64::is_finite));
        if !whole {
            return Err(format!("row {k} is not whole: {line}"));
        }
        rows += 1;
    }
    if rows != n {
        return Err(format!("{rows} rows of {n}"));
    }
    Ok(())
}

/// What pandas and VTK's own reader find in each folder named on the
/// command line (`python3 SCRIPT N FOLDER...`): every points file is `N`
/// rows of its step, ids in order, no missing value; `summary.csv` has no
/// missing value and its steps rise, each with its points file; every
/// `.vtp` that `points.pvd` lists reads with `N` points and no VTK error.
const PYTHON_READERS: &str = r#"
import glob, os, sys, xml.etree.ElementTree as ET
import numpy as np, pandas as pd, vtk
n = int(sys.argv[1])
class Errors:
    def __init__(self): self.seen = []
    def __call__(self, caller, event): self.seen.append(event)
for out in sys.argv[2:]:
    steps = []
    for f in sorted(glob.glob(os.path.join(out, "points_*.csv"))):
        step = int(os.path.basename(f)[7:-4])
        df = pd.read_csv(f)
        assert len(df) == n, (f, len(df))
        assert (df["step"] == step).all(), f
        assert (df["id"].to_numpy() == np.arange(n)).all(), f
        assert not df.isna().any().any(), f
        steps.append(step)
    summary = os.path.join(out, "summary.csv")
    if os.path.exists(summary):
        s = pd.read_csv(summary)
        assert not s.isna().any().any(), summary
        assert s["step"].is_monotonic_increasing, summary
        assert set(s["step"]) <= set(steps), summary
    pvd = os.path.join(out, "points.pvd")
    if os.path.exists(pvd):
        for d in ET.parse(pvd).getroot().iter("DataSet"):
            reader = vtk.vtkXMLPolyDataReader()
            errors = Errors()
            reader.AddObserver("ErrorEvent", errors)
            reader.GetExecutive().AddObserver("ErrorEvent", errors)
            reader.SetFileName(os.path.join(out, d.get("file")))
            reader.Update()
            assert not errors.seen, d.get("file")
            assert reader.GetOutput().GetNumberOfPoints() == n, d.get("file")
print("pandas and VTK read", len(sys.argv) - 2, "folders whole")
"#;

/// Kill `kills` runs of the block (`per_cell` points a cell, `steps` steps)
/// at moments spread over the first `window` seconds of each; check every
/// folder with [`check_folder`], and with `python` (pandas and VTK) too when
/// given. Returns the last folder, kept for a resume.
fn kill_runs(
    dir: &Path,
    (per_cell, steps): (usize, u64),
    window: f64,
    kills: usize,
    python: Option<&str>,
) -> PathBuf {
    let scenario = scenario(dir, per_cell, steps);
    let n = 3800 * per_cell;
    let script = dir.join("readers.py");
    std::fs::write(&script, PYTHON_READERS).unwrap();
    let mut moments = Moments(0x9e37_79b9_7f4a_7c15);
    let mut checked = 0;
    let mut last_out: Option<PathBuf> = None;
    for kill in 0..kills {
        let out = dir.join(format!("kill-{kill}"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_granmpm"))
            .args(["run", scenario.to_str().unwrap(), "--out"])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let started = Instant::now();
        let at = Duration::from_secs_f64(window * moments.next());
        std::thread::sleep(at.saturating_sub(started.elapsed()));
        // A run that ended before its kill (a fast machine) leaves its
        // folder to be checked all the same.
        let _ = child.kill();
        child.wait().unwrap();
        if out.exists() {
            if let Err(e) = check_folder(&out, n) {
                panic!("killed at {at:?}: {e}");
            }
            if let Some(python) = python {
                let read = Command::new(python)
                    .arg(&script)
                    .arg(n.to_string())
                    .arg(&out)
                    .output()
                    .unwrap();
                assert!(
                    read.status.success(),
                    "killed at {at:?}: {}",
                    String::from_utf8_lossy(&read.stderr)
                );
            }
            checked += 1;
        }
        if let Some(previous) = last_out.replace(out) {
            let _ = std::fs::remove_dir_all(previous);
        }
    }
    assert!(
        checked >= kills * 4 / 5,
        "only {checked} of {kills} runs had begun their outputs"
    );
    last_out.unwrap()
}

/// 50 kills over the first 0.9 s of a 7,600-point run of about 1.4 s;
/// then the last one resumed to its end.
#[test]
fn a_run_killed_at_fifty_moments_leaves_whole_steps_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let out = kill_runs(dir.path(), (2, 300), 0.9, 50, None);
    let n = 3800 * 2;
    // The last killed run resumes from its last checkpoint, after which its
    // folder is whole again, to the run's end.
    let checkpoint = names(&out)
        .into_iter()
        .filter(|n| n.starts_with("checkpoint_") && n.ends_with(".bin"))
        .max();
    if let Some(checkpoint) = checkpoint {
        let resumed = Command::new(env!("CARGO_BIN_EXE_granmpm"))
            .args(["resume"])
            .arg(out.join(checkpoint))
            .output()
            .unwrap();
        assert!(
            resumed.status.success(),
            "{}",
            String::from_utf8_lossy(&resumed.stderr)
        );
        check_folder(&out, n).unwrap();
        assert!(out.join("points_00000300.csv").exists());
    }
}

/// The issue's size: 190,000 points (a 19 MB points file and a 25 MB
/// `.vtp` per output step), 50 kills over the first 12 s of a run of about
/// 15 s, every folder read by pandas and VTK's `vtkXMLPolyDataReader` as
/// well. About ten minutes and 3 GB of disk at the most: run by `cargo
/// xtask kill`, which names the Python (with pandas and vtk) in
/// `GRANMPM_KILL_PYTHON`.
#[test]
#[ignore = "ten minutes; run by `cargo xtask kill`"]
fn at_the_issues_size_pandas_and_vtk_read_whole_steps_after_every_kill() {
    let python = std::env::var("GRANMPM_KILL_PYTHON")
        .expect("GRANMPM_KILL_PYTHON names a Python that imports pandas and vtk");
    let dir = tempfile::tempdir().unwrap();
    kill_runs(dir.path(), (50, 100), 12.0, 50, Some(&python));
}
