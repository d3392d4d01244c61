//! Insta snapshots of the paper's experiments 1 and 2: point 3's velocity
//! and displacement every 50 steps (experiment 1), point 1's displacement on
//! the four grids every 50 steps (experiment 2), rounded to 1e-9 (m/s, m), one
//! snapshot per variant and setting. The set-ups are the scenario files
//! `tests/scenarios/paper/experiment-1.toml` and `experiment-2.toml`. The claims of the experiments are the
//! validation cases `paper-1` to `paper-3`, asserted by `tests/validation.rs`.
//!
//! Review a changed snapshot with `cargo insta review`.

use granmpm_grid::ShapeFunction;
use granmpm_validation::paper::*;

fn run_1(shape: ShapeFunction, fields: bool) -> Vec<Sample> {
    recorded(EXPERIMENT_1, shape, fields, None, 2).unwrap()
}

fn run_2(shape: ShapeFunction, fields: bool, h: f64) -> Vec<Sample> {
    recorded(EXPERIMENT_2, shape, fields, Some(h), 0).unwrap()
}

#[test]
fn experiment_1_point_3_velocity_and_displacement() {
    for shape in ShapeFunction::ALL {
        for fields in [false, true] {
            let s = run_1(shape, fields);
            let name = format!(
                "experiment_1_{}_{}",
                shape.name(),
                if fields { "fields" } else { "no_fields" }
            );
            insta::assert_snapshot!(name, snapshot_table(&s, 50));
        }
    }
}

#[test]
fn experiment_2_point_1_displacement_on_four_grids() {
    for shape in [ShapeFunction::Mpm, ShapeFunction::Cpgimp] {
        for fields in [false, true] {
            let mut table = String::from("step");
            let runs: Vec<_> = EXPERIMENT_2_SPACINGS
                .iter()
                .map(|&h| run_2(shape, fields, h))
                .collect();
            for h in EXPERIMENT_2_SPACINGS {
                table += &format!(" d_h{}mm", (h * 1000.0).round());
            }
            table.push('\n');
            for k in (0..runs[0].len()).step_by(50) {
                table += &runs[0][k].step.to_string();
                for r in &runs {
                    table += &format!(" {:.9}", round9(r[k].displacement));
                }
                table.push('\n');
            }
            let name = format!(
                "experiment_2_{}_{}",
                shape.name(),
                if fields { "fields" } else { "no_fields" }
            );
            insta::assert_snapshot!(name, table);
        }
    }
}
