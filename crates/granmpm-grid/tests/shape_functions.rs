//! Properties of the shape functions of the four variants.
//!
//! Tolerances: every identity below is exact in real arithmetic and is
//! evaluated as a sum of at most a few dozen terms of order one (weights) or
//! order 1/l (gradients), so round-off is a few 1e-16 times the number of
//! terms times the amplification h/(2l) <= 10 of the GIMP formula: 1e-12
//! (relative to the natural scale of each quantity) is above that by a wide
//! margin and far below any real error, which is of order one.

use granmpm_grid::{hat, Grid, ShapeFunction, SupportError, Supports, MAX_DOMAIN_CELLS};
use granmpm_math::{Tensor, Vector};
use proptest::prelude::*;

const TOL: f64 = 1e-12;

fn grid1() -> Grid<1> {
    Grid::new(Vector::new([-0.2]), 0.01, [40]).unwrap()
}

fn support1(shape: ShapeFunction, x: f64, l: f64) -> Vec<(usize, f64, f64)> {
    let mut s = Supports::new();
    shape
        .push_support(&grid1(), &Vector::new([x]), &Tensor::new([[l]]), &mut s)
        .unwrap();
    s.point(0)
        .iter()
        .map(|e| (e.node as usize, e.weight, e.gradient[0]))
        .collect()
}

/// Points well inside the grid, half-lengths from 0.05 h to 3 h (cpGIMP under
/// strong stretch reaches domains longer than a cell).
fn point1() -> impl Strategy<Value = (f64, f64)> {
    (-0.1..0.1f64, 0.0005..0.03f64)
}

/// Two-point Gauss quadrature on each piece between grid nodes: exact for the
/// piecewise-linear hat, so it is an independent evaluation of the GIMP
/// weight (1/2l) int N_i and gradient (1/2l) int N_i'.
fn gimp_by_quadrature(x: f64, l: f64, node_x: f64, h: f64) -> (f64, f64) {
    let (a, b) = (x - l, x + l);
    let mut cuts = vec![a, b];
    for k in -3..=3 {
        let c = node_x + k as f64 * h;
        if c > a && c < b {
            cuts.push(c);
        }
    }
    cuts.sort_by(f64::total_cmp);
    let g = 0.5 / 3f64.sqrt();
    let (mut s, mut d) = (0.0, 0.0);
    for w in cuts.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        let (mid, half) = (0.5 * (lo + hi), hi - lo);
        for q in [mid - g * half, mid + g * half] {
            let xi = (q - node_x) / h;
            s += 0.5 * half * hat(xi);
            let slope = if xi.abs() < 1.0 {
                -xi.signum() / h
            } else {
                0.0
            };
            d += 0.5 * half * slope;
        }
    }
    (s / (2.0 * l), d / (2.0 * l))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn partition_of_unity_and_zero_gradient_sum((x, l) in point1()) {
        for shape in ShapeFunction::ALL {
            let sup = support1(shape, x, l);
            let s: f64 = sup.iter().map(|e| e.1).sum();
            let g: f64 = sup.iter().map(|e| e.2).sum();
            prop_assert!((s - 1.0).abs() < TOL, "{shape:?}: sum S = {s}");
            let gscale = 1.0 / l.min(0.01);
            prop_assert!(g.abs() < TOL * gscale, "{shape:?}: sum G = {g}");
        }
    }

    #[test]
    fn linear_field_is_reproduced((x, l) in point1(), a in -3.0..3.0f64, b in -3.0..3.0f64) {
        let grid = grid1();
        for shape in ShapeFunction::ALL {
            let sup = support1(shape, x, l);
            let field = |n: usize| a + b * grid.node_position(n)[0];
            let value: f64 = sup.iter().map(|e| e.1 * field(e.0)).sum();
            let slope: f64 = sup.iter().map(|e| e.2 * field(e.0)).sum();
            prop_assert!((value - (a + b * x)).abs() < TOL * 4.0, "{shape:?}: {value} vs {}", a + b * x);
            prop_assert!((slope - b).abs() < TOL * 4.0 / l.min(0.01) * 0.01, "{shape:?}: {slope} vs {b}");
        }
    }

    #[test]
    fn gimp_equals_quadrature_and_support_is_exact((x, l) in point1()) {
        let grid = grid1();
        for shape in [ShapeFunction::Ugimp, ShapeFunction::Cpgimp] {
            let sup = support1(shape, x, l);
            for node in 0..grid.node_count() {
                let (sq, gq) = gimp_by_quadrature(x, l, grid.node_position(node)[0], 0.01);
                let found = sup.iter().find(|e| e.0 == node);
                match found {
                    Some(&(_, s, g)) => {
                        prop_assert!((s - sq).abs() < TOL, "node {node}: S {s} vs {sq}");
                        prop_assert!((g - gq).abs() < TOL / l, "node {node}: G {g} vs {gq}");
                    }
                    None => prop_assert!(sq == 0.0 && gq == 0.0, "node {node} missing: S {sq} G {gq}"),
                }
            }
            let mut nodes: Vec<usize> = sup.iter().map(|e| e.0).collect();
            nodes.dedup();
            prop_assert_eq!(nodes.len(), sup.len(), "a node appears twice");
        }
    }

    /// The 1D direct path gives the generic path's bits, entries and errors,
    /// for every variant, also for supports that leave the grid.
    #[test]
    fn the_1d_direct_path_is_the_generic_path((x, l) in (-0.25..0.25f64, 0.0005..0.03f64)) {
        for shape in ShapeFunction::ALL {
            let (mut fast, mut generic) = (Supports::new(), Supports::new());
            let (x, r) = (Vector::new([x]), Tensor::new([[l]]));
            let a = shape.push_support(&grid1(), &x, &r, &mut fast);
            let b = shape.push_support_generic(&grid1(), &x, &r, &mut generic);
            prop_assert_eq!(&a, &b);
            prop_assert_eq!(fast.entries(), generic.entries());
            prop_assert_eq!(fast.offsets(), generic.offsets());
        }
    }

    #[test]
    fn mpm_and_cpdi_supports_are_exact((x, l) in point1()) {
        let grid = grid1();
        let h = 0.01;
        for node in 0..grid.node_count() {
            let xi = grid.node_position(node)[0];
            // Original MPM: the hat at the point.
            let s_mpm = hat((x - xi) / h);
            // CPDI: the mean of the hats at the two ends, gradient their difference over 2l.
            let (na, nb) = (hat((x - l - xi) / h), hat((x + l - xi) / h));
            for (shape, s_ref, g_ref) in [
                (ShapeFunction::Mpm, s_mpm, if s_mpm > 0.0 { -((x - xi).signum()) / h } else { 0.0 }),
                (ShapeFunction::Cpdi, 0.5 * (na + nb), (nb - na) / (2.0 * l)),
            ] {
                let sup = support1(shape, x, l);
                match sup.iter().find(|e| e.0 == node) {
                    Some(&(_, s, g)) => {
                        prop_assert!((s - s_ref).abs() < TOL, "{shape:?} node {node}: S {s} vs {s_ref}");
                        prop_assert!((g - g_ref).abs() < TOL / l, "{shape:?} node {node}: G {g} vs {g_ref}");
                    }
                    None => prop_assert!(s_ref == 0.0 && g_ref == 0.0, "{shape:?} node {node} missing"),
                }
            }
        }
    }
}

#[test]
fn gimp_with_domain_longer_than_a_cell() {
    // l = 2.5 h: the support spans 7 nodes, and the centre weight is
    // (h/2l) (Phi(2.5) - Phi(-2.5)) restricted to one hat = h/2l = 0.2.
    let sup = support1(ShapeFunction::Cpgimp, 0.0, 0.025);
    assert_eq!(sup.len(), 7);
    let centre = sup.iter().find(|e| e.0 == 20).unwrap();
    assert!((centre.1 - 0.2).abs() < 1e-15);
    assert_eq!(centre.2, 0.0);
}

#[test]
fn mpm_point_on_a_node() {
    // On node 20 exactly: weight 1 there, and node 21 enters with weight 0 and gradient 1/h.
    let sup = support1(ShapeFunction::Mpm, 0.0, 0.005);
    assert_eq!(sup, vec![(20, 1.0, -100.0), (21, 0.0, 100.0)]);
    // On the last node: the point belongs to the last cell.
    let sup = support1(ShapeFunction::Mpm, 0.2, 0.005);
    assert_eq!(sup, vec![(39, 0.0, -100.0), (40, 1.0, 100.0)]);
}

#[test]
fn support_leaving_the_grid_is_an_error_and_appends_nothing() {
    let grid = grid1();
    let mut s = Supports::new();
    // A uGIMP point centred 0.5 cm inside the first node needs node -1.
    let r = ShapeFunction::Ugimp.push_support(
        &grid,
        &Vector::new([-0.197]),
        &Tensor::new([[0.005]]),
        &mut s,
    );
    assert_eq!(
        r,
        Err(SupportError::OutsideGrid {
            axis: 0,
            node_index: -1,
            last_node: 40
        })
    );
    assert_eq!(s.point_count(), 0);
    assert!(s.entries().is_empty());
    // Original MPM at the same place is inside.
    ShapeFunction::Mpm
        .push_support(
            &grid,
            &Vector::new([-0.197]),
            &Tensor::new([[0.005]]),
            &mut s,
        )
        .unwrap();
    assert_eq!(s.point_count(), 1);
    let r = ShapeFunction::Cpdi.push_support(
        &grid,
        &Vector::new([0.199]),
        &Tensor::new([[0.005]]),
        &mut s,
    );
    assert!(matches!(
        r,
        Err(SupportError::OutsideGrid { node_index: 41, .. })
    ));
    let r = ShapeFunction::Mpm.push_support(
        &grid,
        &Vector::new([f64::NAN]),
        &Tensor::new([[0.005]]),
        &mut s,
    );
    assert_eq!(r, Err(SupportError::NotFinite));
    let r = ShapeFunction::Cpdi.push_support(
        &grid,
        &Vector::new([0.0]),
        &Tensor::new([[-0.005]]),
        &mut s,
    );
    assert!(matches!(r, Err(SupportError::DegenerateDomain(_))));
    let r = ShapeFunction::Ugimp.push_support(
        &grid,
        &Vector::new([0.0]),
        &Tensor::new([[0.0]]),
        &mut s,
    );
    assert!(matches!(r, Err(SupportError::DegenerateDomain(_))));
    assert_eq!(s.point_count(), 1);
}

#[test]
fn bad_grids_are_errors() {
    use granmpm_grid::GridError;
    assert_eq!(
        Grid::<1>::new(Vector::new([0.0]), 0.0, [4]),
        Err(GridError::BadSpacing(0.0))
    );
    assert!(matches!(
        Grid::<1>::new(Vector::new([0.0]), f64::NAN, [4]),
        Err(GridError::BadSpacing(_))
    ));
    assert_eq!(
        Grid::<2>::new(Vector::new([0.0, 0.0]), 1.0, [4, 0]),
        Err(GridError::NoCells { axis: 1 })
    );
    assert!(matches!(
        Grid::<1>::new(Vector::new([f64::INFINITY]), 1.0, [4]),
        Err(GridError::BadOrigin { axis: 0, .. })
    ));
}

/// The same identities in 2D and 3D: partition of unity, and
/// sum_i x_i (x) G_i = I (a linear field is reproduced with its gradient),
/// for CPDI with a sheared parallelepiped too.
fn check_multi_d<const D: usize>(grid: &Grid<D>, x: Vector<D>, half_axes: Tensor<D>) {
    for shape in ShapeFunction::ALL {
        let r = if shape == ShapeFunction::Cpdi {
            half_axes
        } else {
            Tensor::from_diagonal(&half_axes.diagonal())
        };
        let mut s = Supports::new();
        shape.push_support(grid, &x, &r, &mut s).unwrap();
        let sup = s.point(0);
        let sum: f64 = sup.iter().map(|e| e.weight).sum();
        assert!((sum - 1.0).abs() < TOL, "{shape:?} D={D}: sum S = {sum}");
        let mut centroid = Vector::<D>::zeros();
        let mut grad = Tensor::<D>::zeros();
        for e in sup {
            let xi = grid.node_position(e.node as usize);
            centroid += xi * e.weight;
            grad += Tensor::outer(&xi, &e.gradient);
        }
        for a in 0..D {
            assert!(
                (centroid[a] - x[a]).abs() < TOL,
                "{shape:?} D={D}: centroid {centroid:?}"
            );
            for b in 0..D {
                let expect = if a == b { 1.0 } else { 0.0 };
                assert!(
                    (grad[(a, b)] - expect).abs() < TOL * 10.0,
                    "{shape:?} D={D}: grad {grad:?}"
                );
            }
        }
        let mut nodes: Vec<u32> = sup.iter().map(|e| e.node).collect();
        nodes.sort();
        nodes.dedup();
        assert_eq!(nodes.len(), sup.len());
    }
}

#[test]
fn two_and_three_dimensions() {
    let g2 = Grid::<2>::new(Vector::new([0.0, 0.0]), 0.1, [20, 20]).unwrap();
    check_multi_d(
        &g2,
        Vector::new([1.013, 0.977]),
        Tensor::new([[0.04, 0.013], [-0.01, 0.03]]),
    );
    check_multi_d(
        &g2,
        Vector::new([0.5, 0.5]),
        Tensor::new([[0.16, 0.0], [0.0, 0.02]]),
    );
    let g3 = Grid::<3>::new(Vector::new([0.0, 0.0, 0.0]), 0.1, [10, 10, 10]).unwrap();
    check_multi_d(
        &g3,
        Vector::new([0.513, 0.477, 0.33]),
        Tensor::new([[0.04, 0.01, 0.0], [0.0, 0.03, 0.005], [0.002, 0.0, 0.05]]),
    );
}

#[test]
fn node_numbering_round_trips() {
    let g = Grid::<3>::new(Vector::new([0.0, 1.0, 2.0]), 0.5, [3, 4, 5]).unwrap();
    assert_eq!(g.node_count(), 4 * 5 * 6);
    for n in 0..g.node_count() {
        assert_eq!(g.node_index(g.node_multi_index(n)), Some(n));
    }
    assert_eq!(g.node_index([4, 0, 0]), None);
    assert_eq!(
        g.node_position(g.node_index([1, 2, 3]).unwrap()),
        Vector::new([0.5, 2.0, 3.5])
    );
    assert!(g.contains(&Vector::new([1.5, 3.0, 4.5])));
    assert!(!g.contains(&Vector::new([1.6, 3.0, 4.5])));
}

/// The widest domain a GIMP support may have (`MAX_DOMAIN_CELLS` cells
/// along each axis), at positions on and near nodes and cell centres, and
/// just wider: every support within the room kept per axis, its weights
/// summing to one; one wider is an error, never a panic.
#[test]
fn the_widest_gimp_domains_fit_their_supports() {
    let h = 0.1;
    let grid = Grid::new(Vector::zeros(), h, [60, 60]).unwrap();
    let half = 0.5 * MAX_DOMAIN_CELLS * h;
    for k in 0..200 {
        // Offsets from node 30 that are exact, a unit off, and in between.
        let f = [0.0, 0.5, 1e-16, 1.0 - 1e-16, 0.25, 0.75][k % 6] + (k / 6) as f64 * 0.0301;
        let x = Vector::new([(30.0 + f) * h, (30.0 - f) * h]);
        for shape in [ShapeFunction::Ugimp, ShapeFunction::Cpgimp] {
            let mut s = Supports::new();
            let r = Tensor::from_diagonal(&Vector::new([half, half]));
            shape.push_support(&grid, &x, &r, &mut s).unwrap();
            let sum: f64 = s.point(0).iter().map(|e| e.weight).sum();
            // Round-off of a few hundred products: well within 1e-12.
            assert!((sum - 1.0).abs() < 1e-12, "x {x:?}: sum {sum}");
            let wider = Tensor::from_diagonal(&Vector::new([half * (1.0 + 1e-12), half]));
            assert!(matches!(
                shape.push_support(&grid, &x, &wider, &mut s),
                Err(SupportError::DomainTooWide { axis: 0, .. })
            ));
        }
    }
}
