//! Experiment 1 (the paper's figures 3-5): a disconnected point between two
//! solids, in the four variants, with and without velocity fields.
#![allow(clippy::print_stdout)]

use granmpm_grid::ShapeFunction;
use granmpm_tests::*;

fn run(shape: ShapeFunction, fields: bool) -> Vec<Sample> {
    let mut sim = experiment_1(shape, fields).unwrap();
    record(&mut sim, 2, EXPERIMENT_1_STEPS).unwrap()
}

/// With fields, point 3 is alone in its field and stress-free: nodal force
/// zero, so its velocity cannot change at all until its field first holds
/// another point. 1e-12 is the bound (the update adds exact zeros).
#[test]
fn with_fields_point_3_flies_free_until_its_field_merges() {
    for (shape, expected) in [
        (ShapeFunction::Mpm, 1352),
        (ShapeFunction::Ugimp, 1352),
        (ShapeFunction::Cpgimp, 1352),
        (ShapeFunction::Cpdi, 1351),
    ] {
        let s = run(shape, true);
        let merge = first_shared_field_step(&s).expect("the fields merge within the run");
        println!("{shape:?}: point 3's field first holds another point at step {merge} (expected {expected})");
        assert_eq!(merge, expected, "{shape:?}");
        // samples[k] is the state after k steps: up to and including the
        // merge step's start, the velocity is the initial one.
        for x in &s[..=merge as usize] {
            assert!(
                (x.velocity - 0.5).abs() <= 1e-12,
                "{shape:?} step {}: v = {}",
                x.step,
                x.velocity
            );
        }
        // ... and the merge does change it (the test can fail).
        assert!((s.last().unwrap().velocity - 0.5).abs() > 0.1, "{shape:?}");
    }
}

/// Original MPM without fields: point 3 shares a node with point 2 at first.
#[test]
fn mpm_without_fields_is_pushed_while_sharing_a_node() {
    let s = run(ShapeFunction::Mpm, false);
    // Steps at which the velocity changes at all.
    let changes: Vec<u64> = s
        .windows(2)
        .filter(|w| w[1].velocity != w[0].velocity)
        .map(|w| w[0].step)
        .collect();
    let early: Vec<u64> = changes.iter().copied().filter(|&k| k < 500).collect();
    let first_late = changes
        .iter()
        .copied()
        .find(|&k| k >= 500)
        .expect("changes again later");
    let rel = (s[60].velocity - 0.5).abs() / 0.5;
    println!(
        "MPM off: early changes at {} steps, last early change at step {:?}, relative change {:.3e}; \
         changes again at step {first_late}",
        early.len(),
        early.last(),
        rel
    );
    // About 0.1 % over the first ~50 steps (the "about": 0.05 to 0.2 %).
    assert!((5e-4..2e-3).contains(&rel), "relative change {rel}");
    assert!(
        *early.last().unwrap() <= 60,
        "early changes end by step ~50"
    );
    // Constant for about 1000 steps, then changing again near step 1053,
    // well before the with-fields run merges at 1352.
    assert_eq!(first_late, 1053);
}

/// GIMP and CPDI without fields: the particle domains keep point 3 coupled
/// to its neighbours: its velocity changes at every step after the first
/// (at step 0 every stress is still zero).
#[test]
fn gimp_and_cpdi_without_fields_never_disconnect() {
    for shape in [
        ShapeFunction::Ugimp,
        ShapeFunction::Cpgimp,
        ShapeFunction::Cpdi,
    ] {
        let s = run(shape, false);
        assert_eq!(
            s[1].velocity, s[0].velocity,
            "{shape:?}: step 0 moves nothing"
        );
        let unchanged: Vec<u64> = s[1..]
            .windows(2)
            .filter(|w| w[1].velocity == w[0].velocity)
            .map(|w| w[0].step)
            .collect();
        assert!(
            unchanged.is_empty(),
            "{shape:?}: velocity unchanged at steps {unchanged:?}"
        );
    }
}

/// The displacement of point 3: the largest difference between original MPM
/// and cpGIMP over the run. The expected values are the issue's "about
/// 0.0107" and "about 0.0016" (an independent implementation of the reference
/// step): the measured value must lie within one unit of the last quoted digit.
#[test]
fn mpm_and_cpgimp_displacements_differ_less_with_fields() {
    for (fields, expected, unit) in [(false, 0.0107, 1e-4), (true, 0.0016, 1e-4)] {
        let a = run(ShapeFunction::Mpm, fields);
        let b = run(ShapeFunction::Cpgimp, fields);
        let d = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x.displacement - y.displacement).abs())
            .fold(0.0, f64::max);
        println!("fields {fields}: max |d_mpm - d_cpgimp| = {d:.6} m (expected about {expected})");
        assert!(
            (d - expected).abs() <= unit,
            "fields {fields}: {d} vs about {expected}"
        );
    }
}

/// No gravity, no fixed nodes: total momentum is conserved. Its scale is
/// |sum m v| = 6.95 kg m/s; 1e-12 relative is the bound (a few
/// thousand steps of round-off in sums of order one).
#[test]
fn momentum_is_conserved() {
    for shape in ShapeFunction::ALL {
        for fields in [false, true] {
            let s = run(shape, fields);
            let p0 = s[0].momentum;
            let drift = s
                .iter()
                .map(|x| (x.momentum - p0).abs())
                .fold(0.0, f64::max);
            assert!(
                drift <= 1e-12 * p0.abs(),
                "{shape:?} fields {fields}: drift {drift:e}"
            );
        }
    }
}

#[test]
fn snapshots() {
    for shape in ShapeFunction::ALL {
        for fields in [false, true] {
            let s = run(shape, fields);
            let name = format!(
                "experiment_1_{}_{}",
                shape.name(),
                if fields { "fields" } else { "no_fields" }
            );
            insta::assert_snapshot!(name, snapshot_table(&s, 50));
        }
    }
}
