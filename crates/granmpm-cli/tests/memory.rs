//! Memory the process may not take: a set-up beyond the limits is refused
//! before it is made (issue 22, item 10).

use std::path::Path;

/// `granmpm run SCENARIO` under `ulimit -v LIMIT` (KiB) with `extra`
/// arguments: the exit code and the standard error.
fn run_limited(scenario: &Path, limit_kib: u64, extra: &str) -> (Option<i32>, String) {
    let out = scenario.with_extension("out");
    let status = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {limit_kib}; exec '{}' run '{}' --out '{}' {extra}",
            env!("CARGO_BIN_EXE_granmpm"),
            scenario.display(),
            out.display()
        ))
        .output()
        .unwrap();
    (
        status.status.code(),
        String::from_utf8_lossy(&status.stderr).into_owned(),
    )
}

/// Under an address-space limit (`ulimit -v 4000000`, 4.1 GB) a set-up
/// estimated at 11.4 GB (a 1D grid of 2e8 cells) is refused before it is
/// made, exit 2, naming the limit (before: the estimate read only the
/// machine's available memory, and the run aborted with "memory allocation
/// failed", exit 134).
#[test]
fn a_set_up_beyond_the_address_space_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("big.toml");
    std::fs::write(
        &scenario,
        r#"
        dimension = 1
        variant = "cpgimp"
        velocity_fields = false
        dt = 1e-5
        steps = 10
        grid = { origin = [-1.0], spacing = 0.01, cells = [200000000] }
        [[materials]]
        name = "sand"
        model = "linear-elastic"
        youngs_modulus = 1e5
        [[blocks]]
        material = "sand"
        lower = [0.0]
        upper = [1.0]
        points_per_cell = [2]
        density = 1500
    "#,
    )
    .unwrap();
    let (code, stderr) = run_limited(&scenario, 4_000_000, "");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("11.4 GB") && stderr.contains("ulimit -v"),
        "{stderr}"
    );
}
