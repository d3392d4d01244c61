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

/// The keys of a TOML value, nested ones too, each by its bare name.
fn keys(value: &toml::Value, out: &mut std::collections::BTreeSet<String>) {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                out.insert(k.clone());
                keys(v, out);
            }
        }
        toml::Value::Array(a) => a.iter().for_each(|v| keys(v, out)),
        _ => {}
    }
}

/// Every key the shipped scenarios hold, as the schema writes them back
/// (`to_toml` writes every key that has a value, the defaults too), is
/// documented in docs/scenarios.md: named in backticks there, or inside
/// the inline table of its row (`{ half_lengths = [..] }`).
#[test]
fn every_key_of_the_shipped_scenarios_is_documented() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let docs = std::fs::read_to_string(root.join("../docs/scenarios.md")).unwrap();
    let mut found = std::collections::BTreeSet::new();
    for dir in ["scenarios/paper", "scenarios/validation", "scenarios/bench"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let text = Scenario::load(&path).unwrap().to_toml();
                keys(&toml::from_str(&text).unwrap(), &mut found);
            }
        }
    }
    assert!(found.len() >= 60, "{} keys: {found:?}", found.len());
    let missing: Vec<&String> = found
        .iter()
        .filter(|k| {
            !(docs.contains(&format!("`{k}`"))
                || docs.contains(&format!("`[{k}]`"))
                || docs.contains(&format!("`[[{k}]]`"))
                || docs.contains(&format!("`{k} ="))
                || docs.contains(&format!("{{ {k} =")))
        })
        .collect();
    assert!(missing.is_empty(), "not in docs/scenarios.md: {missing:?}");
}

/// The other direction: every key a table row of docs/scenarios.md names
/// (its first column, one or more keys in backticks) is a field of the
/// schema (`pub key:` in the scenario's spec structs or the solver's Newton
/// settings, or a serde rename to it), so the reference documents no key
/// that is not read.
#[test]
fn every_documented_key_is_a_key_of_the_schema() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let docs = std::fs::read_to_string(root.join("../docs/scenarios.md")).unwrap();
    // The scenario's spec structs, and the solver's settings that it reads
    // as they are (`[newton]`).
    let dir = root.join("../crates/granmpm-io/src/scenario");
    let mut schema: String = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect();
    schema +=
        &std::fs::read_to_string(root.join("../crates/granmpm-solver/src/config.rs")).unwrap();
    let mut documented = std::collections::BTreeSet::new();
    for line in docs.lines().filter(|l| l.starts_with("| `")) {
        let first = line.split('|').nth(1).unwrap_or("");
        for key in first.split('`').skip(1).step_by(2) {
            documented.insert(key.to_string());
        }
    }
    assert!(documented.len() >= 60, "{documented:?}");
    let unknown: Vec<&String> = documented
        .iter()
        .filter(|k| {
            !(schema.contains(&format!("pub {k}:"))
                || schema.contains(&format!("pub r#{k}:"))
                || schema.contains(&format!("rename = \"{k}\"")))
        })
        .collect();
    assert!(
        unknown.is_empty(),
        "documented but not in the schema: {unknown:?}"
    );
}
