//! The validation suite's quick subset, as `cargo test` runs it: every
//! asserted check must pass, and the table (with each row's kind) (rounded to the digits that carry meaning;
//! round-off values only as within their bound) is an insta snapshot, so a
//! real change in any measured figure fails until reviewed
//! (`cargo insta review`).
//!
//! `cargo xtask validate` has just run the quick suite (and failed if a
//! check did): it names the table that run wrote in
//! `GRANMPM_VALIDATION_TABLE`, and this test compares that table instead
//! of running the suite a second time.
#![allow(clippy::print_stdout)]

#[test]
fn quick_suite_passes_and_matches_its_snapshot() {
    if let Some(path) = std::env::var_os("GRANMPM_VALIDATION_TABLE") {
        let table = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("the suite's table {}: {e}", path.to_string_lossy()));
        insta::assert_snapshot!("validation_quick_table", table);
        return;
    }
    let runs = granmpm_validation::run_cases("", true);
    let table = granmpm_validation::snapshot_table(&runs);
    let failed: Vec<String> = runs
        .iter()
        .flat_map(|r| r.result.checks.iter().map(move |c| (r.name, c)))
        .filter(|(_, c)| c.failed())
        .map(|(case, c)| {
            format!(
                "{case} | {} | {} | {} | expected {}",
                c.variant, c.metric, c.measured, c.expected
            )
        })
        .collect();
    assert!(failed.is_empty(), "failed checks:\n{}", failed.join("\n"));
    insta::assert_snapshot!("validation_quick_table", table);
}
