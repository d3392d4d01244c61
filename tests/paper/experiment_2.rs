//! Experiment 2 (the paper's figures 6-7): grid dependency of two gaseous
//! points, one moving at the other, on grids of 2, 1, 0.8 and 0.5 cm.
#![allow(clippy::print_stdout)]

use granmpm_grid::ShapeFunction;
use granmpm_tests::*;

fn run(shape: ShapeFunction, fields: bool, h: f64) -> Vec<Sample> {
    let mut sim = paper_simulation(shape, fields, h, &EXPERIMENT_2).unwrap();
    record(&mut sim, 0, EXPERIMENT_2_STEPS).unwrap()
}

/// The largest, over time, of (max over grids - min over grids) of point 1's displacement.
fn spread(runs: &[Vec<Sample>]) -> f64 {
    (0..runs[0].len())
        .map(|k| {
            let d = runs.iter().map(|r| r[k].displacement);
            d.clone().fold(f64::NEG_INFINITY, f64::max) - d.fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// The grid spread on the 2, 1 and 0.8 cm grids. Expected values are the
/// issue's "about" figures (an independent implementation of the reference
/// step) quoted to 1e-4 m: the measured value must lie within one unit of
/// that last quoted digit.
#[test]
fn velocity_fields_reduce_grid_dependency() {
    let mut results = Vec::new();
    for (shape, fields, expected) in [
        (ShapeFunction::Mpm, false, 0.0043),
        (ShapeFunction::Mpm, true, 0.0019),
        (ShapeFunction::Cpgimp, false, 0.0023),
        (ShapeFunction::Cpgimp, true, 0.0006),
    ] {
        let runs: Vec<_> = EXPERIMENT_2_SPACINGS[..3]
            .iter()
            .map(|&h| run(shape, fields, h))
            .collect();
        let s = spread(&runs);
        println!("{shape:?} fields {fields}: grid spread {s:.6} m (expected about {expected})");
        results.push((shape, fields, s, expected));
    }
    for (shape, fields, s, expected) in results {
        assert!(
            (s - expected).abs() <= 1e-4,
            "{shape:?} fields {fields}: spread {s} vs about {expected}"
        );
    }
}

/// With fields, both points fly free until their domains of interaction
/// first overlap (step 979): every grid gives the same path up to round-off.
/// The path is x_0 + sum of ~1000 increments v dt, each rounded to a few ulps
/// of x (|x| < 0.02 m, ulp ~ 3e-18 m): 1e-14 m is far above that round-off
/// and far below any grid effect (1e-4 m and more).
#[test]
fn with_fields_the_runs_agree_on_every_grid_until_the_domains_meet() {
    for shape in [ShapeFunction::Mpm, ShapeFunction::Cpgimp] {
        let runs: Vec<_> = EXPERIMENT_2_SPACINGS
            .iter()
            .map(|&h| run(shape, true, h))
            .collect();
        for r in &runs {
            assert_eq!(first_shared_field_step(r), Some(979), "{shape:?}");
        }
        for k in 0..=979 {
            for r in &runs[1..] {
                let d = (r[k].displacement - runs[0][k].displacement).abs();
                assert!(
                    d <= 1e-14,
                    "{shape:?} after {k} steps: grids differ by {d:e}"
                );
                assert_eq!(r[k].velocity, 0.5);
            }
        }
        // Afterwards the grids do differ (the comparison can fail).
        let last = runs.iter().map(|r| r.last().unwrap().displacement);
        assert!(
            last.clone().fold(f64::NEG_INFINITY, f64::max) - last.fold(f64::INFINITY, f64::min)
                > 1e-5
        );
    }
}

/// No gravity, no fixed nodes: momentum (0.5 * 14.3 kg m/s) is conserved to 1e-12 relative.
#[test]
fn momentum_is_conserved() {
    for shape in [ShapeFunction::Mpm, ShapeFunction::Cpgimp] {
        for fields in [false, true] {
            for h in EXPERIMENT_2_SPACINGS {
                let s = run(shape, fields, h);
                let p0 = s[0].momentum;
                let drift = s
                    .iter()
                    .map(|x| (x.momentum - p0).abs())
                    .fold(0.0, f64::max);
                assert!(
                    drift <= 1e-12 * p0.abs(),
                    "{shape:?} fields {fields} h {h}: {drift:e}"
                );
            }
        }
    }
}

#[test]
fn snapshots() {
    for shape in [ShapeFunction::Mpm, ShapeFunction::Cpgimp] {
        for fields in [false, true] {
            let mut table = String::from("step");
            let runs: Vec<_> = EXPERIMENT_2_SPACINGS
                .iter()
                .map(|&h| run(shape, fields, h))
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
