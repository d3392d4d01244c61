//! The layering rule, checked over `cargo metadata`: lower crates never
//! import higher ones; the constitutive and connectivity crates stand alone
//! (granmpm-math is the only granmpm crate they may use).

use std::collections::BTreeMap;
use std::process::Command;

/// Every workspace crate's granmpm dependencies (all kinds: normal, dev, build).
fn granmpm_edges() -> BTreeMap<String, Vec<(String, Option<String>)>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut edges = BTreeMap::new();
    for pkg in meta["packages"].as_array().unwrap() {
        let name = pkg["name"].as_str().unwrap().to_string();
        let deps = pkg["dependencies"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|d| d["path"].is_string())
            .map(|d| {
                (
                    d["name"].as_str().unwrap().to_string(),
                    d["kind"].as_str().map(String::from),
                )
            })
            .collect();
        edges.insert(name, deps);
    }
    edges
}

const MATH: &str = "granmpm-math";
const MIDDLE: [&str; 3] = [
    "granmpm-grid",
    "granmpm-constitutive",
    "granmpm-connectivity",
];
const SOLVER: &str = "granmpm-solver";
const IO: &str = "granmpm-io";
const VALIDATION: &str = "granmpm-validation";
/// The charts: a leaf (plotters only), which the CLI and the validation suite use.
const PLOT: &str = "granmpm-plot";
const BELOW_SOLVER: [&str; 4] = [MATH, MIDDLE[0], MIDDLE[1], MIDDLE[2]];
const BELOW_IO: [&str; 5] = [MATH, MIDDLE[0], MIDDLE[1], MIDDLE[2], SOLVER];
const BELOW_TOP: [&str; 7] = [MATH, MIDDLE[0], MIDDLE[1], MIDDLE[2], SOLVER, IO, PLOT];
/// The CLI may also run over MPI ranks (its `mpi` feature).
const BELOW_CLI: [&str; 8] = [
    MATH,
    MIDDLE[0],
    MIDDLE[1],
    MIDDLE[2],
    SOLVER,
    IO,
    PLOT,
    "granmpm-mpi",
];
const BELOW_TESTS: [&str; 8] = [
    MATH, MIDDLE[0], MIDDLE[1], MIDDLE[2], SOLVER, IO, PLOT, VALIDATION,
];

/// Which workspace crates each crate may depend on (normal dependencies;
/// dev-dependencies may reach no higher either). The middle row (grid,
/// constitutive, connectivity) sees only granmpm-math, never each other;
/// the I/O crate sees the solver and below; the CLI and the validation suite
/// see the I/O crate and below, never each other.
const ALLOWED: &[(&str, &[&str])] = &[
    (MATH, &[]),
    (PLOT, &[]),
    ("granmpm-grid", &[MATH]),
    ("granmpm-constitutive", &[MATH]),
    ("granmpm-connectivity", &[MATH]),
    (SOLVER, &BELOW_SOLVER),
    (IO, &BELOW_IO),
    ("granmpm-cli", &BELOW_CLI),
    (VALIDATION, &BELOW_TOP),
    ("granmpm-fuzz", &BELOW_TOP),
    ("granmpm-mpi", &BELOW_TOP),
    ("granmpm-tests", &BELOW_TESTS),
    ("xtask", &[]),
];

#[test]
fn no_forbidden_edge_between_workspace_crates() {
    let edges = granmpm_edges();
    for (name, deps) in &edges {
        let allowed = ALLOWED
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| {
                panic!("crate {name} is not in the layering table of tests/layering.rs")
            })
            .1;
        for (dep, kind) in deps {
            assert!(
                allowed.contains(&dep.as_str()),
                "forbidden edge: {name} depends on {dep} ({})",
                kind.as_deref().unwrap_or("normal")
            );
        }
    }
    // The table names every crate it knows, so a renamed crate is noticed.
    for (n, _) in ALLOWED {
        assert!(
            edges.contains_key(*n),
            "layering table names {n}, which is not in the workspace"
        );
    }
}
