//! Velocity fields along periodic axes against a brute-force flood fill
//! that tries every shift by whole periods.

mod oracle;

use granmpm_connectivity::{
    ConnectivityError, DomainOfInteraction, FieldAssigner, PairSearch, Periodicity,
};
use granmpm_math::{Tensor, Vector};
use oracle::periodic_flood_fill;
use proptest::prelude::*;

/// The period range: [0.5, 0.5 + 4) on every periodic axis.
const LOWER: f64 = 0.5;
const PERIOD: f64 = 4.0;

fn check<const D: usize>(
    domains: &[DomainOfInteraction<D>],
    periodic: [bool; D],
) -> Result<(), TestCaseError> {
    let period = periodic.map(|p| p.then_some(PERIOD));
    let (count, expect) = periodic_flood_fill(domains, period);
    for search in [PairSearch::Fastest, PairSearch::Binning] {
        let mut assigner = FieldAssigner::with_search(search);
        assigner.set_periodicity(Periodicity {
            lower: Vector::splat(LOWER),
            period,
        });
        let mut fields = Vec::new();
        // Twice: the second call may keep the first's candidate list.
        for _ in 0..2 {
            let n = assigner.assign(domains, &mut fields).unwrap();
            prop_assert_eq!(n, count, "{:?}", search);
            prop_assert_eq!(&fields, &expect, "{:?}", search);
        }
    }
    Ok(())
}

/// Boxes on a lattice of 1/8 with centres anywhere in the period (many near
/// a seam or a corner), half-sides up to 0.75.
fn lattice_boxes<const D: usize>() -> impl Strategy<Value = Vec<DomainOfInteraction<D>>> {
    let one = (
        prop::array::uniform::<_, D>(0i32..32),
        prop::array::uniform::<_, D>(1i32..12),
    )
        .prop_map(|(c, w)| {
            DomainOfInteraction::aligned_box(
                Vector::new(std::array::from_fn(|k| LOWER + c[k] as f64 / 8.0)),
                Vector::new(std::array::from_fn(|k| w[k] as f64 / 16.0)),
            )
        });
    prop::collection::vec(one, 0..60)
}

/// Sheared and rotated parallelepipeds (CPDI), centres anywhere in the period.
fn parallelepipeds<const D: usize>() -> impl Strategy<Value = Vec<DomainOfInteraction<D>>> {
    let one = (
        prop::array::uniform::<_, D>(0.0..PERIOD),
        prop::array::uniform::<_, D>(0.05..0.6f64),
        -1.5..1.5f64,
    )
        .prop_map(|(c, l, shear)| {
            let mut r = Tensor::<D>::from_diagonal(&Vector::new(l));
            if D >= 2 {
                r[(0, 1)] = shear * l[1];
            }
            DomainOfInteraction::parallelepiped(Vector::new(c.map(|x| LOWER + x)), r)
        });
    prop::collection::vec(one, 0..40)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn periodic_1d_matches_the_flood_fill(d in lattice_boxes::<1>()) {
        check(&d, [true])?;
    }

    #[test]
    fn periodic_2d_boxes_match_the_flood_fill(d in lattice_boxes::<2>(), x in any::<bool>(), y in any::<bool>()) {
        check(&d, [x, y])?;
    }

    #[test]
    fn periodic_3d_boxes_match_the_flood_fill(d in lattice_boxes::<3>(), axes in prop::array::uniform3(any::<bool>())) {
        check(&d, axes)?;
    }

    #[test]
    fn periodic_parallelepipeds_match_the_flood_fill(d in parallelepipeds::<2>(), x in any::<bool>()) {
        check(&d, [x, true])?;
    }

    #[test]
    fn periodic_3d_parallelepipeds_match_the_flood_fill(d in parallelepipeds::<3>()) {
        check(&d, [true, true, false])?;
    }
}

/// Two boxes that meet only across the corner of a doubly periodic square,
/// neither reaching past both seams: each box's image across its own seam
/// meets the other's.
#[test]
fn boxes_meet_across_a_corner() {
    let a = DomainOfInteraction::aligned_box(Vector::new([4.3, 4.35]), Vector::new([0.25, 0.1]));
    let b = DomainOfInteraction::aligned_box(Vector::new([0.55, 0.5]), Vector::new([0.05, 0.1]));
    let mut assigner = FieldAssigner::<2>::new();
    let mut fields = Vec::new();
    assert_eq!(assigner.assign(&[a, b], &mut fields).unwrap(), 2);
    assigner.set_periodicity(Periodicity {
        lower: Vector::splat(LOWER),
        period: [Some(PERIOD); 2],
    });
    assert_eq!(assigner.assign(&[a, b], &mut fields).unwrap(), 1);
    assert_eq!(fields, [0, 0]);
}

#[test]
fn a_domain_as_wide_as_the_period_is_an_error() {
    let wide = DomainOfInteraction::aligned_box(Vector::new([2.5]), Vector::new([2.0]));
    let mut assigner = FieldAssigner::<1>::new();
    assigner.set_periodicity(Periodicity {
        lower: Vector::splat(LOWER),
        period: [Some(PERIOD)],
    });
    let err = assigner.assign(&[wide], &mut Vec::new()).unwrap_err();
    assert!(matches!(
        err,
        ConnectivityError::WiderThanPeriod {
            point: 0,
            axis: 0,
            ..
        }
    ));
}
