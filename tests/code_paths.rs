//! One code path: where 1D keeps a direct path for speed (GIMP supports
//! without the product over axes, velocity fields by a sort and sweep), the
//! 1D validation cases give the same bits on the generic code that 2D and
//! 3D run, so that what the suite validates is what 2D and 3D run.

use granmpm_solver::CodePath;
use granmpm_validation::{cases, Context};

/// Every case of the quick suite with 1D runs in it, run on both paths:
/// every measured number and every plotted point, compared through their
/// shortest round-trip decimal forms (so equal text means equal bits). (In
/// 2D and 3D the two paths are one.)
#[test]
fn every_1d_validation_case_gives_the_same_bits_on_the_generic_path() {
    let one_d: Vec<_> = cases()
        .into_iter()
        .filter(|c| c.dimensions.contains(&1))
        .collect();
    assert!(one_d.len() >= 10, "the 1D cases: {}", one_d.len());
    for case in one_d {
        let fastest = CodePath::Fastest.scope(|| (case.run)(&mut Context::new(true)));
        let generic = CodePath::Generic.scope(|| (case.run)(&mut Context::new(true)));
        assert!(!fastest.checks.is_empty(), "{}", case.name);
        assert_eq!(
            format!("{fastest:?}"),
            format!("{generic:?}"),
            "{}: the generic path differs",
            case.name
        );
    }
}

/// The scope sets the path of the simulations made inside it, and only those.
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
    assert_eq!(CodePath::Generic.scope(build), CodePath::Generic);
    assert_eq!(build(), CodePath::Fastest);
}
