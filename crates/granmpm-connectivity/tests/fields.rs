//! Velocity-field assignment against a brute-force flood fill (the paper's
//! algorithm, all pairs), on thousands of random configurations of boxes and
//! parallelepipeds in 1D, 2D and 3D, with both pair searches.

mod oracle;

use granmpm_connectivity::{
    critical_volume, Bounds, ConnectivityError, DomainOfInteraction, FieldAssigner, PairSearch,
};
use granmpm_math::{Tensor, Vector};
use oracle::flood_fill;
use proptest::prelude::*;

fn check<const D: usize>(domains: &[DomainOfInteraction<D>]) -> Result<(), TestCaseError> {
    let (bcount, bfields) = flood_fill(domains);
    for search in [PairSearch::Fastest, PairSearch::Binning] {
        let mut fields = Vec::new();
        let count = FieldAssigner::with_search(search)
            .assign(domains, &mut fields)
            .unwrap();
        prop_assert_eq!(count, bcount, "{:?}", search);
        prop_assert_eq!(&fields, &bfields, "{:?}", search);
    }
    Ok(())
}

/// An axis-aligned box on a lattice of 1/8 (exact in binary), offset by
/// `far` so that coordinates far from the origin are tried too.
fn lattice_box<const D: usize>(far: f64) -> impl Strategy<Value = DomainOfInteraction<D>> {
    (
        prop::array::uniform::<_, D>(0i32..48),
        prop::array::uniform::<_, D>(1i32..8),
    )
        .prop_map(move |(c, w)| {
            DomainOfInteraction::aligned_box(
                Vector::new(std::array::from_fn(|k| far + c[k] as f64 / 8.0)),
                Vector::new(std::array::from_fn(|k| w[k] as f64 / 16.0)),
            )
        })
}

/// Lattice boxes, with a few repeated (identical domains) and a few much
/// larger or much longer than the rest (nested, elongated).
fn boxes<const D: usize>(far: f64) -> impl Strategy<Value = Vec<DomainOfInteraction<D>>> {
    (
        prop::collection::vec(lattice_box::<D>(far), 0..150),
        prop::collection::vec((0usize..150, 0usize..3, 1i32..40), 0..6),
    )
        .prop_map(|(mut v, edits)| {
            for (i, kind, size) in edits {
                if v.is_empty() {
                    break;
                }
                let i = i % v.len();
                let d = v[i];
                match kind {
                    0 => v.push(d), // identical domain
                    1 => {
                        // much larger: others nested inside it
                        v.push(DomainOfInteraction::aligned_box(
                            d.centre(),
                            Vector::splat(size as f64 / 4.0),
                        ))
                    }
                    _ => {
                        // elongated along axis 0
                        let mut l = d.half_axes().diagonal();
                        l[0] *= size as f64;
                        v.push(DomainOfInteraction::aligned_box(d.centre(), l));
                    }
                }
            }
            v
        })
}

/// A CPDI-like parallelepiped: `R = Q S`, a rotation (2D) or a shear of
/// every pair of axes (3D) of a stretched box, aspect ratios up to 50.
fn parallelepiped<const D: usize>() -> impl Strategy<Value = DomainOfInteraction<D>> {
    (
        prop::array::uniform::<_, D>(0.0..6.0f64),
        prop::array::uniform::<_, D>(0.02..1.0f64),
        prop::array::uniform::<_, 3>(-3.0..3.0f64),
        0.0..std::f64::consts::PI,
    )
        .prop_map(|(c, l, shear, angle)| {
            let mut r = Tensor::<D>::from_diagonal(&Vector::new(l));
            // Shear: add multiples of earlier columns to later ones.
            let mut s = 0;
            for j in 1..D {
                for i in 0..j {
                    for row in 0..D {
                        r[(row, j)] += shear[s % 3] * r[(row, i)];
                    }
                    s += 1;
                }
            }
            if D >= 2 {
                let (sin, cos) = angle.sin_cos();
                let mut q = Tensor::<D>::identity();
                q[(0, 0)] = cos;
                q[(0, 1)] = -sin;
                q[(1, 0)] = sin;
                q[(1, 1)] = cos;
                r = q * r;
            }
            DomainOfInteraction::parallelepiped(Vector::new(c), r)
        })
}

fn mixed<const D: usize>() -> impl Strategy<Value = Vec<DomainOfInteraction<D>>> {
    prop::collection::vec(
        prop_oneof![
            3 => parallelepiped::<D>(),
            1 => (prop::array::uniform::<_, D>(0.0..6.0f64), prop::array::uniform::<_, D>(0.05..0.8f64))
                .prop_map(|(c, l)| DomainOfInteraction::aligned_box(Vector::new(c), Vector::new(l))),
        ],
        0..80,
    )
}

/// 1D segments on a lattice of 1/64 (exact in binary), so that touching
/// segments really touch: clustered, sparse, touching and nested all occur.
fn segments() -> impl Strategy<Value = Vec<DomainOfInteraction<1>>> {
    let seg = (0i32..400, 1i32..24).prop_map(|(c, w)| {
        let (c, w) = (c as f64 / 64.0, w as f64 / 64.0);
        DomainOfInteraction::aligned_box(Vector::new([c]), Vector::new([w]))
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
                    DomainOfInteraction::aligned_box(
                        Vector::new([centres[k % centres.len()] + dx]),
                        Vector::new([w]),
                    )
                })
                .collect()
        })
}

/// Boxes of two sizes 100 apart, a fifth of them large: too many large
/// boxes to test one by one, so the cells are sized for the largest.
fn bimodal<const D: usize>() -> impl Strategy<Value = Vec<DomainOfInteraction<D>>> {
    prop::collection::vec(
        (prop::array::uniform::<_, D>(0i32..400), 0u8..5).prop_map(|(c, kind)| {
            let half = if kind == 0 { 0.5 } else { 0.005 };
            DomainOfInteraction::aligned_box(
                Vector::new(std::array::from_fn(|k| c[k] as f64 / 64.0)),
                Vector::splat(half),
            )
        }),
        0..200,
    )
}

/// Lattice boxes and one box 1e18 away: more cells than the lattice can
/// count exactly, so the search falls back to a sweep.
fn spread<const D: usize>() -> impl Strategy<Value = Vec<DomainOfInteraction<D>>> {
    boxes::<D>(0.0).prop_map(|mut v| {
        v.push(DomainOfInteraction::aligned_box(
            Vector::splat(1e18),
            Vector::splat(0.25),
        ));
        v
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn matches_flood_fill_on_two_sizes(d in bimodal::<2>()) { check(&d)?; }

    #[test]
    fn matches_flood_fill_along_a_2d_walk(w in walk::<2>()) { check_walk(w)?; }

    #[test]
    fn matches_flood_fill_along_a_3d_walk(w in walk::<3>()) { check_walk(w)?; }

    #[test]
    fn matches_flood_fill_when_spread_beyond_the_cells(d in spread::<2>()) { check(&d)?; }

    #[test]
    fn matches_flood_fill_on_lattice_segments(d in segments()) { check(&d)?; }

    #[test]
    fn matches_flood_fill_on_clusters(d in clustered()) { check(&d)?; }

    #[test]
    fn matches_flood_fill_on_2d_boxes(d in boxes::<2>(0.0)) { check(&d)?; }

    #[test]
    fn matches_flood_fill_on_3d_boxes(d in boxes::<3>(0.0)) { check(&d)?; }

    /// 100 km from the origin on a 1/8 lattice (still exact in binary).
    #[test]
    fn matches_flood_fill_far_from_the_origin(d in boxes::<2>(1.0e5)) { check(&d)?; }

    #[test]
    fn matches_flood_fill_on_2d_parallelograms(d in mixed::<2>()) { check(&d)?; }

    #[test]
    fn matches_flood_fill_on_3d_parallelepipeds(d in mixed::<3>()) { check(&d)?; }
}

/// A box walk: lattice boxes (1/16 steps, exact in binary) moved by a
/// sequence of small lattice steps, one assigner through the whole walk, so
/// that its kept candidate list and last fields are reused or rebuilt as
/// the boxes move; every step must give the flood fill's fields. The steps
/// are mostly small (the list stays valid: fields kept or joined anew from
/// the candidates) and sometimes large (the list is made again).
fn walk<const D: usize>() -> impl Strategy<Value = (Vec<DomainOfInteraction<D>>, Vec<Vec<[i32; D]>>)>
{
    (1usize..60).prop_flat_map(|n| {
        (
            prop::collection::vec(
                (
                    prop::array::uniform::<_, D>(0i32..64),
                    prop::array::uniform::<_, D>(2i32..9),
                ),
                n,
            ),
            prop::collection::vec(
                prop::collection::vec(prop::array::uniform::<_, D>(-1i32..=1), n),
                1..12,
            ),
        )
            .prop_map(|(boxes, moves)| {
                let domains = boxes
                    .into_iter()
                    .map(|(c, w)| {
                        DomainOfInteraction::aligned_box(
                            Vector::new(std::array::from_fn(|k| c[k] as f64 / 16.0)),
                            Vector::new(std::array::from_fn(|k| w[k] as f64 / 32.0)),
                        )
                    })
                    .collect();
                (domains, moves)
            })
    })
}

fn check_walk<const D: usize>(
    (mut domains, moves): (Vec<DomainOfInteraction<D>>, Vec<Vec<[i32; D]>>),
) -> Result<(), TestCaseError> {
    let mut assigner = FieldAssigner::<D>::with_search(PairSearch::Binning);
    let mut fields = Vec::new();
    for (step, m) in moves.iter().enumerate() {
        // Every third step moves four times as far.
        let scale = if step % 3 == 2 { 4.0 } else { 1.0 } / 256.0;
        for (d, dm) in domains.iter_mut().zip(m) {
            let c = d.centre() + Vector::new(std::array::from_fn(|k| dm[k] as f64 * scale));
            *d = DomainOfInteraction::aligned_box(c, d.half_axes().diagonal());
        }
        let count = assigner.assign(&domains, &mut fields).unwrap();
        let (bcount, bfields) = flood_fill(&domains);
        prop_assert_eq!(count, bcount, "step {}", step);
        prop_assert_eq!(&fields, &bfields, "step {}", step);
    }
    Ok(())
}

/// Touching faces, edges and corners are not overlaps, in every shape; the
/// smallest real overlap is.
#[test]
fn touching_is_not_overlapping() {
    let a = DomainOfInteraction::aligned_box(Vector::new([0.0]), Vector::new([0.5]));
    let b = DomainOfInteraction::aligned_box(Vector::new([1.0]), Vector::new([0.5]));
    assert!(!a.overlaps(&b));
    let mut f = Vec::new();
    assert_eq!(FieldAssigner::new().assign(&[a, b], &mut f), Ok(2));
    // Nested: one inside another overlaps.
    let c = DomainOfInteraction::aligned_box(Vector::new([0.1]), Vector::new([0.1]));
    assert_eq!(FieldAssigner::new().assign(&[a, b, c], &mut f), Ok(2));
    assert_eq!(f, vec![0, 1, 0]);
    // Corner contact in 2D is not an overlap either.
    let p = DomainOfInteraction::aligned_box(Vector::new([0.0, 0.0]), Vector::new([0.5, 0.5]));
    let q = DomainOfInteraction::aligned_box(Vector::new([1.0, 1.0]), Vector::new([0.5, 0.5]));
    assert!(!p.overlaps(&q));
    // Parallelograms with half-axes a1 = (1, 0) and a2 = (0.5, 0.5), shifted
    // by 2 a1, 2 a2, -2 a2 (sharing an edge) and 2 (a1 + a2) (a vertex).
    let r = Tensor::new([[1.0, 0.5], [0.0, 0.5]]);
    let s = DomainOfInteraction::parallelepiped(Vector::new([0.0, 0.0]), r);
    for shift in [[2.0, 0.0], [1.0, 1.0], [-1.0, -1.0], [3.0, 1.0]] {
        let t = DomainOfInteraction::parallelepiped(Vector::new(shift), r);
        assert!(!s.overlaps(&t), "{shift:?}");
        assert!(!t.overlaps(&s), "{shift:?}");
    }
    // Overlapping by 1/1024 of a side along the shared edge.
    let t = DomainOfInteraction::parallelepiped(Vector::new([2.0 - 1.0 / 512.0, 0.0]), r);
    assert!(s.overlaps(&t));
    // A box whose corner is the parallelogram's vertex (1.5, 0.5).
    let corner = DomainOfInteraction::aligned_box(Vector::new([2.0, 1.0]), Vector::splat(0.5));
    assert!(!s.overlaps(&corner) && !corner.overlaps(&s));
    // 3D: cubes sharing a face, an edge, a corner; a sheared brick beside a cube.
    let cube = |c: [f64; 3]| DomainOfInteraction::aligned_box(Vector::new(c), Vector::splat(0.5));
    let unit = cube([0.0; 3]);
    for c in [
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, 1.0, 1.0],
        [0.0, 0.0, -1.0],
    ] {
        let other = cube(c);
        assert!(!unit.overlaps(&other));
        let as_parallelepiped = DomainOfInteraction::parallelepiped(
            Vector::new(c),
            Tensor::from_diagonal(&Vector::splat(0.5)),
        );
        assert!(!unit.overlaps(&as_parallelepiped) && !as_parallelepiped.overlaps(&unit));
    }
    let brick = DomainOfInteraction::parallelepiped(
        Vector::new([1.0, 0.0, 0.0]),
        Tensor::new([[0.5, 0.25, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.5]]),
    );
    // Its lower-x face leans: at s = (-1, -1, *) it reaches x = 0.25, inside the cube.
    assert!(unit.overlaps(&brick));
    let brick_apart = DomainOfInteraction::parallelepiped(
        Vector::new([1.75, 0.0, 0.0]),
        Tensor::new([[0.5, 0.25, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.5]]),
    );
    assert!(!unit.overlaps(&brick_apart) && !brick_apart.overlaps(&unit));
}

/// The separating-axis test against an independent oracle: the radius of
/// the largest ball inside both domains, by linear programming. Positive
/// means a common interior; it must agree wherever the radius is not
/// within round-off of zero.
#[test]
fn separating_axes_agree_with_the_inscribed_ball() {
    use proptest::test_runner::{Config, TestRunner};
    let mut runner = TestRunner::new(Config::with_cases(4000));
    runner
        .run(&(parallelepiped::<2>(), parallelepiped::<2>()), |(a, b)| {
            let radius = oracle::inscribed_radius(&a, &b);
            if radius.abs() > 1e-9 {
                prop_assert_eq!(a.overlaps(&b), radius > 0.0, "radius {}", radius);
                prop_assert_eq!(b.overlaps(&a), radius > 0.0);
            }
            Ok(())
        })
        .unwrap();
    let mut runner = TestRunner::new(Config::with_cases(1500));
    runner
        .run(&(parallelepiped::<3>(), parallelepiped::<3>()), |(a, b)| {
            let radius = oracle::inscribed_radius(&a, &b);
            if radius.abs() > 1e-9 {
                prop_assert_eq!(a.overlaps(&b), radius > 0.0, "radius {}", radius);
                prop_assert_eq!(b.overlaps(&a), radius > 0.0);
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn labels_follow_storage_order_whatever_the_history() {
    // Fields are numbered by their first point: the result of a call does
    // not depend on previous calls (the assigner keeps a sorted order).
    let d = |x: f64| DomainOfInteraction::segment(x, 1.0);
    for search in [PairSearch::Fastest, PairSearch::Binning] {
        let mut a = FieldAssigner::with_search(search);
        let mut f = Vec::new();
        a.assign(&[d(10.0), d(0.0), d(0.5), d(20.0)], &mut f)
            .unwrap();
        assert_eq!(f, vec![0, 1, 1, 2]);
        a.assign(&[d(0.0), d(20.0), d(10.0), d(10.5)], &mut f)
            .unwrap();
        assert_eq!(f, vec![0, 1, 2, 2]);
        assert_eq!(
            FieldAssigner::<1>::with_search(search).assign(&[], &mut f),
            Ok(0)
        );
        assert!(f.is_empty());
    }
}

#[test]
fn a_domain_of_interaction_has_the_critical_volume() {
    // The paper's point 3: length 0.011, density 1300, rho_c 1400. The
    // scaled particle domain is the segment of length V_c, to the bit.
    let vc = critical_volume(0.011 * 1300.0, 1400.0).unwrap();
    let d = DomainOfInteraction::scaled_box(Vector::new([0.0295]), Vector::new([0.0055]), vc);
    assert_eq!(d, DomainOfInteraction::segment(0.0295, vc));
    let e = DomainOfInteraction::scaled_parallelepiped(
        Vector::new([0.0295]),
        Tensor::new([[0.0055]]),
        vc,
    );
    assert_eq!(e, d);
    assert!((d.volume() - 0.0102142857142857).abs() < 1e-15);
    // 2D: a box of 0.01 x 0.02 scaled to V_c = 1.5e-4 keeps its aspect ratio.
    let d2 = DomainOfInteraction::scaled_box(
        Vector::new([0.0, 0.0]),
        Vector::new([0.005, 0.01]),
        1.5e-4,
    );
    assert!((d2.volume() - 1.5e-4).abs() < 1e-18);
    let side = d2.half_axes().diagonal();
    assert!((side[1] / side[0] - 2.0).abs() < 1e-12);
    // 3D CPDI: a sheared parallelepiped scaled to V_c keeps its shape.
    let r = Tensor::new([[0.01, 0.004, 0.0], [0.0, 0.01, 0.002], [0.001, 0.0, 0.02]]);
    let d3 = DomainOfInteraction::scaled_parallelepiped(Vector::zeros(), r, 3e-5);
    assert!((d3.volume() / 3e-5 - 1.0).abs() < 1e-13);
    let k = d3.half_axes()[(0, 1)] / r[(0, 1)];
    for i in 0..3 {
        for j in 0..3 {
            assert!((d3.half_axes()[(i, j)] - k * r[(i, j)]).abs() < 1e-15);
        }
    }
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
    let bad2 = DomainOfInteraction::parallelepiped(
        Vector::new([0.0, 0.0]),
        Tensor::new([[1.0, f64::INFINITY], [0.0, 1.0]]),
    );
    let good2 = DomainOfInteraction::aligned_box(Vector::zeros(), Vector::splat(1.0));
    assert_eq!(
        FieldAssigner::new().assign(&[good2, bad2], &mut f),
        Err(ConnectivityError::NotFinite { point: 1 })
    );
    // A box that turns non-finite after the assigner has made its pair list
    // (the list skips the finiteness pass while the boxes stay inside it).
    let mut assigner = FieldAssigner::<2>::new();
    let mut boxes: Vec<Bounds<2>> = (0..4)
        .map(|k| {
            let c = Vector::new([k as f64, 0.0]);
            Bounds {
                lower: c - Vector::splat(0.6),
                upper: c + Vector::splat(0.6),
            }
        })
        .collect();
    assert_eq!(assigner.assign_boxes(&boxes, &mut f), Ok(1));
    boxes[3].upper[1] = f64::NAN;
    assert_eq!(
        assigner.assign_boxes(&boxes, &mut f),
        Err(ConnectivityError::NotFinite { point: 3 })
    );
    boxes[3].upper[1] = 0.6;
    boxes[1].lower[0] = f64::NEG_INFINITY;
    assert_eq!(
        assigner.assign_boxes(&boxes, &mut f),
        Err(ConnectivityError::NotFinite { point: 1 })
    );
    boxes[1].lower[0] = 0.4;
    assert_eq!(assigner.assign_boxes(&boxes, &mut f), Ok(1));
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
    for search in [PairSearch::Fastest, PairSearch::Binning] {
        let mut f = Vec::new();
        assert_eq!(
            FieldAssigner::with_search(search).assign(&domains, &mut f),
            Ok(100_000)
        );
        assert!(f.iter().enumerate().all(|(i, &k)| k as usize == i));
    }
    // 2D: a 300 x 300 lattice of squares 0.9 apart of side 1 is one field;
    // of side 0.8, one field per point.
    for (side, fields) in [(1.0, 1), (0.8, 90_000)] {
        let domains: Vec<_> = (0..90_000)
            .map(|i| {
                DomainOfInteraction::aligned_box(
                    Vector::new([(i % 300) as f64 * 0.9, (i / 300) as f64 * 0.9]),
                    Vector::splat(side / 2.0),
                )
            })
            .collect();
        let mut f = Vec::new();
        assert_eq!(FieldAssigner::new().assign(&domains, &mut f), Ok(fields));
    }
}

#[test]
fn fields_that_still_hold_are_found_for_points_far_apart_in_storage() {
    // In storage order on one thread, and in ranges on a pool of two (four
    // ranges of the 40,000 boxes, forest edges that cross them).
    far_apart_in_storage(false);
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| far_apart_in_storage(true));
}

fn far_apart_in_storage(pool: bool) {
    // A chain of 40,000 overlapping boxes along x stored in a scrambled
    // order (storage index k at place 7919 k mod n), so that the pairs of
    // the spanning forest join points far apart in storage, beyond the
    // pass's ring of recent boxes. A reused assigner, whose later calls test
    // the last fields, must agree with a fresh one at every call.
    let n = 40_000usize;
    let place = |k: usize| (7919 * k) % n;
    #[derive(Clone, Copy, PartialEq)]
    enum Change {
        None,
        // The box at place j0 with its upper face moved in by 0.12: it
        // parts from its right neighbour (they overlapped by 0.1) and stays
        // inside its reach (no new list is made).
        Shrunk(usize),
        // The box at place j0 taller by 0.2 each way: beyond its reach
        // (the pad is 1/8 of the mean side, 0.125), the fields unchanged.
        Grown(usize),
    }
    let make = |change: Change| -> Vec<DomainOfInteraction<2>> {
        (0..n)
            .map(|k| {
                let j = place(k);
                let mut half = Vector::new([0.5, 0.5]);
                let mut centre = Vector::new([0.9 * j as f64, 0.0]);
                if change == Change::Shrunk(j) {
                    half[0] -= 0.06;
                    centre[0] -= 0.06;
                }
                if change == Change::Grown(j) {
                    half[1] += 0.2;
                }
                DomainOfInteraction::aligned_box(centre, half)
            })
            .collect()
    };
    let mut reused = FieldAssigner::<2>::new();
    reused.set_pool(pool);
    let (mut f, mut fresh) = (Vec::new(), Vec::new());
    // Each call's change, its number of fields, whether the reused assigner
    // keeps its last fields (a join when they may have changed: a split, a
    // merge) and the lists made so far (the first call makes one; a box
    // beyond its reach, another).
    let j0 = n / 2;
    let calls = [
        (Change::None, 1, false, 1),
        (Change::None, 1, true, 1),
        (Change::Shrunk(j0), 2, false, 1),
        (Change::Shrunk(j0), 2, true, 1),
        (Change::None, 1, false, 1),
        (Change::None, 1, true, 1),
        (Change::Grown(j0), 1, false, 2),
        (Change::Grown(j0), 1, true, 2),
    ];
    for (change, expected, kept, rebuilt) in calls {
        let domains = make(change);
        let before = reused.work();
        assert_eq!(reused.assign(&domains, &mut f), Ok(expected));
        let after = reused.work();
        assert_eq!(after.kept - before.kept, u64::from(kept));
        assert_eq!(after.joined - before.joined, u64::from(!kept));
        assert_eq!(after.rebuilt, rebuilt);
        assert_eq!(
            FieldAssigner::new().assign(&domains, &mut fresh),
            Ok(expected)
        );
        assert_eq!(f, fresh);
        if let Change::Shrunk(j0) = change {
            // The points at places up to j0 form one field, the rest the
            // other; fields are numbered by their first point in storage.
            let first = usize::from(place(0) > j0);
            for (k, &field) in f.iter().enumerate() {
                let side = usize::from(place(k) > j0);
                assert_eq!(field as usize, if side == 0 { first } else { 1 - first });
            }
        }
    }
}
