//! Scenario files: every bad file of the catalog fails with its expected
//! message (an insta snapshot per file), and every good one builds.

use granmpm_io::Scenario;
use std::path::Path;

/// The path as messages show it: relative to `tests/`.
fn relative(path: &Path) -> &Path {
    path.strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .unwrap_or(path)
}

/// Load and check a scenario by its path relative to `tests/` (cargo runs
/// the tests there), so that messages name it the same on every machine.
fn check(path: &Path) -> Result<(), String> {
    let path = relative(path);
    let scenario = Scenario::load(path).map_err(|e| e.to_string())?;
    scenario.validate(path).map_err(|e| e.to_string())
}

#[test]
fn every_bad_scenario_fails_with_its_message() {
    let mut count = 0;
    insta::glob!("scenarios/bad/*.toml", |path| {
        count += 1;
        let message = check(path).expect_err("a bad scenario must be refused");
        insta::assert_snapshot!(message);
    });
    assert!(
        count >= 25,
        "the catalog has {count} bad files, at least 25 expected"
    );
}

#[test]
fn every_good_scenario_builds() {
    let mut count = 0;
    for dir in ["scenarios/paper", "scenarios/validation"] {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                check(&path).unwrap_or_else(|e| panic!("{e}"));
                count += 1;
            }
        }
    }
    assert!(count >= 3);
}

#[test]
fn a_scenario_survives_a_round_trip_through_toml() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper/experiment-1.toml");
    let scenario = Scenario::load(&path).unwrap();
    let again = Scenario::from_toml(&scenario.to_toml(), &path).unwrap();
    assert_eq!(scenario, again);
}
