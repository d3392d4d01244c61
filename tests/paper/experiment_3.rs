//! Experiment 3 (the paper's figure 8): a gap inside the solid. With
//! velocity fields, two solid groups separated by a gap do not interact at
//! all: the run of both equals, bit for bit, the runs of each alone.
#![allow(clippy::print_stdout)]

use granmpm_grid::ShapeFunction;
use granmpm_solver::Simulation;
use granmpm_tests::*;

fn sim(shape: ShapeFunction, fields: bool, points: &[Point1]) -> Simulation<1> {
    paper_simulation(shape, fields, 0.01, points).unwrap()
}

/// Whether point `p` of `both` has the very same state as point `q` of `alone`.
fn same(both: &Simulation<1>, p: usize, alone: &Simulation<1>, q: usize) -> bool {
    let (a, b) = (both.points(), alone.points());
    a.position(p) == b.position(q)
        && a.velocity(p) == b.velocity(q)
        && a.stress(p) == b.stress(q)
        && a.volume(p) == b.volume(q)
        && a.phase(p) == b.phase(q)
}

/// Steps over which A+B matched A alone and B alone bit for bit, and
/// whether (with fields on) a step with an A-B shared field was reached.
fn compare(shape: ShapeFunction, fields: bool) -> (u64, bool) {
    let both_points: Vec<Point1> = EXPERIMENT_3_A
        .iter()
        .chain(&EXPERIMENT_3_B)
        .copied()
        .collect();
    let mut both = sim(shape, fields, &both_points);
    let mut a = sim(shape, fields, &EXPERIMENT_3_A);
    let mut b = sim(shape, fields, &EXPERIMENT_3_B);
    let na = EXPERIMENT_3_A.len();
    for step in 0..EXPERIMENT_3_STEPS {
        both.step().unwrap();
        a.step().unwrap();
        b.step().unwrap();
        let f = both.points().fields();
        if fields && f[..na].iter().any(|x| f[na..].contains(x)) {
            return (step, true);
        }
        let equal = (0..na).all(|p| same(&both, p, &a, p))
            && (0..EXPERIMENT_3_B.len()).all(|q| same(&both, na + q, &b, q));
        if !equal {
            return (step, false);
        }
    }
    (EXPERIMENT_3_STEPS, false)
}

#[test]
fn with_fields_a_gap_means_no_interaction_at_all() {
    for shape in ShapeFunction::ALL {
        let (steps, merged) = compare(shape, true);
        println!("{shape:?} with fields: identical for {steps} steps (fields merged: {merged})");
        // Identical for the whole run, or until A and B first share a field.
        assert!(
            merged || steps == EXPERIMENT_3_STEPS,
            "{shape:?}: runs differ at step {steps} before any merge"
        );
    }
}

#[test]
fn without_fields_the_groups_feel_each_other_through_the_grid() {
    for shape in ShapeFunction::ALL {
        let (steps, _) = compare(shape, false);
        println!("{shape:?} without fields: first difference at step {steps}");
        assert!(
            steps < EXPERIMENT_3_STEPS,
            "{shape:?}: no difference without fields"
        );
    }
}

/// Momentum (15 kg/m2 x (0.05 + 0.04 - 0.03 - 0.02 - 0.04) = 0) is zero: to 1e-12 kg m/s absolute.
#[test]
fn momentum_is_conserved() {
    for shape in ShapeFunction::ALL {
        for fields in [false, true] {
            let both_points: Vec<Point1> = EXPERIMENT_3_A
                .iter()
                .chain(&EXPERIMENT_3_B)
                .copied()
                .collect();
            let mut s = sim(shape, fields, &both_points);
            let samples = record(&mut s, 0, EXPERIMENT_3_STEPS).unwrap();
            let drift = samples.iter().map(|x| x.momentum.abs()).fold(0.0, f64::max);
            assert!(
                drift <= 1e-12,
                "{shape:?} fields {fields}: |P| up to {drift:e}"
            );
        }
    }
}
