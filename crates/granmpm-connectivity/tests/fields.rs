//! Velocity-field assignment against a brute-force flood fill (the paper's
//! algorithm, all pairs), on thousands of random configurations.

use granmpm_connectivity::{
    critical_volume, ConnectivityError, DomainOfInteraction, FieldAssigner,
};
use granmpm_math::Vector;
use proptest::prelude::*;

/// The paper's flood fill: point 0 starts field 0, every point reached
/// through overlaps joins it; the first point left starts the next field.
fn flood_fill<const D: usize>(domains: &[DomainOfInteraction<D>]) -> (usize, Vec<u32>) {
    let n = domains.len();
    let mut field = vec![u32::MAX; n];
    let mut count = 0;
    for start in 0..n {
        if field[start] != u32::MAX {
            continue;
        }
        field[start] = count;
        let mut stack = vec![start];
        while let Some(p) = stack.pop() {
            for q in 0..n {
                if field[q] == u32::MAX && domains[p].overlaps(&domains[q]) {
                    field[q] = count;
                    stack.push(q);
                }
            }
        }
        count += 1;
    }
    (count as usize, field)
}

fn check<const D: usize>(domains: &[DomainOfInteraction<D>]) -> Result<(), TestCaseError> {
    let mut fields = Vec::new();
    let count = FieldAssigner::new().assign(domains, &mut fields).unwrap();
    let (bcount, bfields) = flood_fill(domains);
    prop_assert_eq!(count, bcount);
    prop_assert_eq!(fields, bfields);
    Ok(())
}

/// 1D segments on a lattice of 1/64 (exact in binary), so that touching
/// segments really touch: clustered, sparse, touching and nested all occur.
fn segments() -> impl Strategy<Value = Vec<DomainOfInteraction<1>>> {
    let seg = (0i32..400, 1i32..24).prop_map(|(c, w)| {
        let (c, w) = (c as f64 / 64.0, w as f64 / 64.0);
        DomainOfInteraction::new(Vector::new([c]), Vector::new([w]))
    });
    prop::collection::vec(seg, 0..120)
}

/// Clustered: a few cluster centres with jittered members.
fn clustered() -> impl Strategy<Value = Vec<DomainOfInteraction<1>>> {
    (
        prop::collection::vec(-50.0..50.0f64, 1..6),
        prop::collection::vec((0usize..6, -1.0..1.0f64, 0.01..0.3f64), 1..200),
    )
        .prop_map(|(centres, members)| {
            members
                .into_iter()
                .map(|(k, dx, w)| {
                    DomainOfInteraction::new(
                        Vector::new([centres[k % centres.len()] + dx]),
                        Vector::new([w]),
                    )
                })
                .collect()
        })
}

fn boxes2() -> impl Strategy<Value = Vec<DomainOfInteraction<2>>> {
    let b = ((0i32..64, 0i32..64), (1i32..8, 1i32..8)).prop_map(|((x, y), (w, h))| {
        DomainOfInteraction::new(
            Vector::new([x as f64 / 8.0, y as f64 / 8.0]),
            Vector::new([w as f64 / 16.0, h as f64 / 16.0]),
        )
    });
    prop::collection::vec(b, 0..150)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn matches_flood_fill_on_lattice_segments(d in segments()) { check(&d)?; }

    #[test]
    fn matches_flood_fill_on_clusters(d in clustered()) { check(&d)?; }

    #[test]
    fn matches_flood_fill_on_2d_boxes(d in boxes2()) { check(&d)?; }
}

#[test]
fn touching_is_not_overlapping() {
    let a = DomainOfInteraction::new(Vector::new([0.0]), Vector::new([0.5]));
    let b = DomainOfInteraction::new(Vector::new([1.0]), Vector::new([0.5]));
    assert!(!a.overlaps(&b));
    let mut f = Vec::new();
    assert_eq!(FieldAssigner::new().assign(&[a, b], &mut f), Ok(2));
    // Nested: one inside another overlaps.
    let c = DomainOfInteraction::new(Vector::new([0.1]), Vector::new([0.1]));
    assert_eq!(FieldAssigner::new().assign(&[a, b, c], &mut f), Ok(2));
    assert_eq!(f, vec![0, 1, 0]);
    // Corner contact in 2D is not an overlap either.
    let p = DomainOfInteraction::new(Vector::new([0.0, 0.0]), Vector::new([0.5, 0.5]));
    let q = DomainOfInteraction::new(Vector::new([1.0, 1.0]), Vector::new([0.5, 0.5]));
    assert!(!p.overlaps(&q));
}

#[test]
fn labels_follow_storage_order_whatever_the_history() {
    // Fields are numbered by their first point: the result of a call does
    // not depend on previous calls (the assigner keeps a sorted order).
    let d = |x: f64| DomainOfInteraction::segment(x, 1.0);
    let mut a = FieldAssigner::new();
    let mut f = Vec::new();
    a.assign(&[d(10.0), d(0.0), d(0.5), d(20.0)], &mut f)
        .unwrap();
    assert_eq!(f, vec![0, 1, 1, 2]);
    a.assign(&[d(0.0), d(20.0), d(10.0), d(10.5)], &mut f)
        .unwrap();
    assert_eq!(f, vec![0, 1, 2, 2]);
    assert_eq!(FieldAssigner::new().assign::<1>(&[], &mut f), Ok(0));
    assert!(f.is_empty());
}

#[test]
fn one_dimensional_domain_of_interaction_has_the_critical_volume() {
    // The paper's point 3: length 0.011, density 1300, rho_c 1400.
    let vc = critical_volume(0.011 * 1300.0, 1400.0).unwrap();
    let d =
        DomainOfInteraction::from_particle_domain(Vector::new([0.0295]), Vector::new([0.0055]), vc);
    assert_eq!(d, DomainOfInteraction::segment(0.0295, vc));
    assert!((d.volume() - 0.0102142857142857).abs() < 1e-15);
    // 2D: a square of side 0.01 scaled to V_c = 1.5e-4 keeps its aspect ratio.
    let d2 = DomainOfInteraction::from_particle_domain(
        Vector::new([0.0, 0.0]),
        Vector::new([0.005, 0.01]),
        1.5e-4,
    );
    assert!((d2.volume() - 1.5e-4).abs() < 1e-18);
    let side = d2.upper - d2.lower;
    assert!((side[1] / side[0] - 2.0).abs() < 1e-12);
}

#[test]
fn bad_input_names_the_point_or_quantity() {
    let good = DomainOfInteraction::segment(0.0, 1.0);
    let bad = DomainOfInteraction::segment(f64::NAN, 1.0);
    let mut f = Vec::new();
    assert_eq!(
        FieldAssigner::new().assign(&[good, good, bad], &mut f),
        Err(ConnectivityError::NotFinite { point: 2 })
    );
    assert_eq!(
        critical_volume(1.0, 0.0),
        Err(ConnectivityError::NotPositive {
            quantity: "critical_density",
            value: 0.0
        })
    );
    assert!(matches!(
        critical_volume(f64::NAN, 1.0),
        Err(ConnectivityError::NotPositive {
            quantity: "mass",
            ..
        })
    ));
}

#[test]
fn a_large_gas_cloud_is_one_field_per_point() {
    // 100,000 points whose domains of interaction are separated by gaps.
    let domains: Vec<_> = (0..100_000)
        .map(|i| DomainOfInteraction::segment(i as f64, 0.9))
        .collect();
    let mut f = Vec::new();
    assert_eq!(FieldAssigner::new().assign(&domains, &mut f), Ok(100_000));
    assert!(f.iter().enumerate().all(|(i, &k)| k as usize == i));
}
