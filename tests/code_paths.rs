//! One code path: where the fastest path has direct kernels (1D GIMP
//! supports without the product over axes, velocity fields by a sort and
//! sweep; tensor-product supports as cells or per-axis factors formed where
//! they are read), the validation cases give the same bits on the generic
//! code (every entry stored, the code every dimension shares), so that what
//! the suite validates is what every path runs.

use granmpm_solver::CodePath;
use granmpm_validation::{cases, on_code_path, Context};

/// Every case of the quick suite with 1D runs in it (some with 2D and 3D
/// runs too), and the 2D and 3D manufactured solutions (every variant, the
/// supports as cells, factors or entries), run on both paths: every
/// measured number and every plotted point, compared through their
/// shortest round-trip decimal forms (so equal text means equal bits).
#[test]
fn every_1d_validation_case_gives_the_same_bits_on_the_generic_path() {
    let one_d: Vec<_> = cases()
        .into_iter()
        .filter(|c| c.dimensions.contains(&1) || c.name == "mms-nd")
        .collect();
    assert!(one_d.len() >= 11, "the cases: {}", one_d.len());
    for case in one_d {
        let fastest = on_code_path(CodePath::Fastest, || (case.run)(&mut Context::new(true)));
        let generic = on_code_path(CodePath::Generic, || (case.run)(&mut Context::new(true)));
        assert!(!fastest.checks.is_empty(), "{}", case.name);
        assert_eq!(
            format!("{fastest:?}"),
            format!("{generic:?}"),
            "{}: the generic path differs",
            case.name
        );
    }
}

/// The harness's choice sets the path of the simulations made inside it,
/// and only those; the library's path is its configuration's.
#[test]
fn the_code_path_scope_applies_inside_it_only() {
    let build = || {
        granmpm_validation::paper::experiment(
            granmpm_validation::paper::EXPERIMENT_1,
            granmpm_grid::ShapeFunction::Cpgimp,
            true,
            None,
            None,
        )
        .unwrap()
        .simulation
        .code_path()
    };
    assert_eq!(build(), CodePath::Fastest);
    assert_eq!(on_code_path(CodePath::Generic, build), CodePath::Generic);
    assert_eq!(build(), CodePath::Fastest);
}
