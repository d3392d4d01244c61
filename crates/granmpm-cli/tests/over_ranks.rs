//! `granmpm run` and `granmpm resume` under `mpirun` (the `mpi` feature):
//! the files of a one-process run, byte for byte, on 2 ranks, and a resume
//! on 3. Needs a system MPI (`.ci/run` installs Open MPI where missing):
//!
//! ```sh
//! cargo test -p granmpm-cli --features mpi --test over_ranks
//! ```
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const GRANMPM: &str = env!("CARGO_BIN_EXE_granmpm");

/// `granmpm ARGS` on `ranks` ranks, through Open MPI's `mpirun`
/// ([`granmpm_mpi::launcher`]).
fn on_ranks(ranks: usize, args: &[&str]) -> Output {
    let mut cmd = granmpm_mpi::launcher(ranks);
    cmd.arg(GRANMPM).args(args);
    cmd.output()
        .expect("mpirun (or mpiexec) runs: is MPI installed?")
}

/// The points, summary and ParaView files of a folder, by name.
fn output_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let name = p.file_name()?.to_string_lossy().to_string();
            let output = [".csv", ".vtp", ".pvd"].iter().any(|e| name.ends_with(e));
            output.then(|| (name, std::fs::read(&p).unwrap()))
        })
        .collect();
    files.sort();
    files
}

/// The same files with the same bytes, or which one differs.
fn same(expected: &[(String, Vec<u8>)], got: &[(String, Vec<u8>)], what: &str) {
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(expected), names(got), "{what}: the files");
    for ((name, a), (_, b)) in expected.iter().zip(got) {
        assert!(a == b, "{what}: {name} differs");
    }
}

#[test]
fn granmpm_run_under_mpirun_writes_one_process_files() {
    let dir = std::env::temp_dir().join(format!("granmpm-over-ranks-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // The rank tests' collapse (2500 steps, a gaseous front, velocity
    // fields), with a checkpoint every 1000 steps.
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let source = here.join("../granmpm-mpi/tests/scenarios/collapse.toml");
    let mut text = std::fs::read_to_string(source).unwrap();
    text.push_str("\n[output]\nevery = 250\ncheckpoint_every = 1000\n");
    let scenario: PathBuf = dir.join("collapse.toml");
    std::fs::write(&scenario, text).unwrap();
    let s = scenario.to_str().unwrap();

    let one = dir.join("one");
    let status = Command::new(GRANMPM)
        .args(["run", s, "--out", one.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let two = dir.join("two");
    let run = on_ranks(2, &["run", s, "--out", two.to_str().unwrap()]);
    let said = String::from_utf8_lossy(&run.stdout).to_string();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(said.contains("2500 steps on 2 MPI ranks"), "{said}");
    let expected = output_files(&one);
    assert!(expected.len() > 20, "{} files", expected.len());
    same(
        &expected,
        &output_files(&two),
        "2 ranks against one process",
    );

    // Resumed on 3 ranks from the 2-rank run's checkpoint at step 1000: its
    // later files written again, the same.
    let checkpoint = two.join("checkpoint_00001000.bin");
    let resumed = on_ranks(3, &["resume", checkpoint.to_str().unwrap()]);
    let said = String::from_utf8_lossy(&resumed.stdout).to_string();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert!(said.contains("1500 steps on 3 MPI ranks"), "{said}");
    same(&expected, &output_files(&two), "resumed on 3 ranks");
    std::fs::remove_dir_all(&dir).unwrap();
}
