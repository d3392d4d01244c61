//! The supports of the tensor-product variants (original MPM, uGIMP,
//! cpGIMP) held as their per-axis factors, and the one way every store of
//! supports is read ([`PointSupports`]).
//!
//! A tensor-product support is the product of one 1D list per axis: node
//! `(i_0, ..., i_{D-1})` has the weight `prod_a s_a(i_a)` and the gradient
//! `(g_b(i_b) prod_{a != b} s_a(i_a))_b`. Storing the `D` lists (a 2D cpGIMP
//! point of at most a cell: 6 factors, 120 bytes) instead of the products
//! (9 entries, 288 bytes) cuts what the support phase writes and what the
//! scatter and the gather read back by more than half; the products are
//! formed where they are used, in the order [`ShapeFunction::push_support`]
//! forms them, so both stores give the same entries bit for bit.
//!
//! [`ShapeFunction::push_support`]: crate::ShapeFunction::push_support

use crate::{NodeWeight, Supports};
use granmpm_math::Vector;
use std::ops::Range;

/// What is done with each entry of a support as it is visited.
///
/// A closure `FnMut(number, &entry)` is one; a hot loop implements it on a
/// struct of its sums with an `#[inline(always)]` method, which (unlike a
/// closure's body) is sure to be inlined into the products' loops.
pub trait EntryVisitor<const D: usize> {
    /// Entry number `e`, which is `w`.
    fn entry(&mut self, e: usize, w: &NodeWeight<D>);
}

impl<const D: usize, F: FnMut(usize, &NodeWeight<D>)> EntryVisitor<D> for F {
    #[inline(always)]
    fn entry(&mut self, e: usize, w: &NodeWeight<D>) {
        self(e, w)
    }
}

/// Reading a store of supports: point by point, each point's entries in
/// order with their numbers (the numbers per-entry lists are keyed by).
///
/// [`Supports`] holds the entries themselves, [`FactorSupports`] their
/// per-axis factors; both visit the same entries, in the same order, with
/// the same bits.
pub trait PointSupports<const D: usize> {
    /// Number of points stored.
    fn point_count(&self) -> usize;

    /// The numbers of point `p`'s entries: `entry_range(p).end ==
    /// entry_range(p + 1).start`. An entry of zero weight and zero gradient
    /// may have a number that [`PointSupports::visit`] never gives.
    fn entry_range(&self, p: usize) -> Range<usize>;

    /// `v.entry(number, entry)` for each entry of point `p` with a non-zero
    /// weight or gradient, in order.
    #[inline(always)]
    fn visit(&self, p: usize, v: &mut impl EntryVisitor<D>) {
        self.visit_from(p, 0, v);
    }

    /// [`PointSupports::visit`] with `first` added to every number (the
    /// entries before this store's, where several stores are read as one).
    fn visit_from(&self, p: usize, first: usize, v: &mut impl EntryVisitor<D>);

    /// The least grid node the entries reach and one past the greatest
    /// (`(u32::MAX, 0)` if there are none).
    fn node_bounds(&self) -> (u32, u32);
}

impl<const D: usize> PointSupports<D> for Supports<D> {
    #[inline(always)]
    fn point_count(&self) -> usize {
        Supports::point_count(self)
    }

    #[inline(always)]
    fn entry_range(&self, p: usize) -> Range<usize> {
        self.range(p)
    }

    #[inline(always)]
    fn visit_from(&self, p: usize, first: usize, v: &mut impl EntryVisitor<D>) {
        let range = self.range(p);
        for (e, w) in (first + range.start..).zip(&self.entries()[range]) {
            v.entry(e, w);
        }
    }

    fn node_bounds(&self) -> (u32, u32) {
        self.entries()
            .iter()
            .fold((u32::MAX, 0), |(least, end), e| {
                (least.min(e.node), end.max(e.node + 1))
            })
    }
}

/// One node of a per-axis list: its flat offset (index along the axis
/// times the axis's stride, so that a node's number is the sum of its
/// axes' offsets), the 1D weight `s` and its derivative per unit length `g`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AxisFactor {
    pub(crate) offset: u32,
    pub(crate) weight: f64,
    pub(crate) derivative: f64,
}

/// The supports of a sequence of material points as per-axis factors:
/// point `p` has `counts[p][a]` nodes along axis `a`, listed axis after
/// axis from `start[p]`; its entries are the products, axis 0 fastest
/// (the order of the grid's node numbers).
#[derive(Clone, Debug)]
pub struct FactorSupports<const D: usize> {
    /// Where each point's lists start in `offsets` and `factors`, and the end.
    start: Vec<usize>,
    /// Nodes along each axis, per point.
    counts: Vec<[u8; D]>,
    /// The number of each point's first entry (its products), and the end.
    entry_start: Vec<usize>,
    /// Per listed node: its flat offset along its axis.
    offsets: Vec<u32>,
    /// Per listed node: `[s, g]`.
    factors: Vec<[f64; 2]>,
    /// The least grid node the entries reach and one past the greatest,
    /// gathered as each point is closed (its entries are visited then, for
    /// the weight sum), so that reading them is not another pass.
    bounds: (u32, u32),
}

impl<const D: usize> Default for FactorSupports<D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize> FactorSupports<D> {
    /// Empty storage.
    pub fn new() -> Self {
        Self {
            start: vec![0],
            counts: Vec::new(),
            entry_start: vec![0],
            offsets: Vec::new(),
            factors: Vec::new(),
            bounds: (u32::MAX, 0),
        }
    }

    /// Forget every support, keeping the allocations.
    pub fn clear(&mut self) {
        self.start.truncate(1);
        self.counts.clear();
        self.entry_start.truncate(1);
        self.offsets.clear();
        self.factors.clear();
        self.bounds = (u32::MAX, 0);
    }

    /// Make room for `points` supports of `per_axis` nodes along each axis.
    pub fn reserve(&mut self, points: usize, per_axis: usize) {
        let listed = points.saturating_mul(per_axis).saturating_mul(D);
        self.start.reserve(points);
        self.counts.reserve(points);
        self.entry_start.reserve(points);
        self.offsets
            .reserve(listed.saturating_sub(self.offsets.len()));
        self.factors
            .reserve(listed.saturating_sub(self.factors.len()));
    }

    /// Heap memory held (bytes).
    pub fn allocated_bytes(&self) -> usize {
        use std::mem::size_of;
        (self.start.capacity() + self.entry_start.capacity()) * size_of::<usize>()
            + self.counts.capacity() * size_of::<[u8; D]>()
            + self.offsets.capacity() * size_of::<u32>()
            + self.factors.capacity() * size_of::<[f64; 2]>()
    }

    /// Number of entries (products) of all points, zero ones included.
    pub fn entry_count(&self) -> usize {
        *self.entry_start.last().unwrap_or(&0)
    }

    /// Append one axis's node to the point being built (axes in order).
    #[inline(always)]
    pub(crate) fn push_factor(&mut self, f: AxisFactor) {
        self.offsets.push(f.offset);
        self.factors.push([f.weight, f.derivative]);
    }

    /// Close the point being built, whose axis `a` has `counts[a]` nodes
    /// and whose entries reach the nodes `bounds` (least, one past the
    /// greatest); `false` (and nothing kept) if a count does not fit its byte.
    #[inline(always)]
    pub(crate) fn finish_point(&mut self, counts: [usize; D], bounds: (u32, u32)) -> bool {
        if counts.iter().any(|&c| c > u8::MAX as usize) {
            self.abandon_point();
            return false;
        }
        self.bounds = (self.bounds.0.min(bounds.0), self.bounds.1.max(bounds.1));
        let products: usize = counts.iter().product();
        self.counts.push(counts.map(|c| c as u8));
        self.start.push(self.offsets.len());
        self.entry_start.push(self.entry_count() + products);
        true
    }

    /// Drop the factors of the point being built (after an error).
    #[inline(always)]
    pub(crate) fn abandon_point(&mut self) {
        let start = *self.start.last().unwrap_or(&0);
        self.offsets.truncate(start);
        self.factors.truncate(start);
    }

    /// The factors of the point being built, axis after axis.
    pub(crate) fn open_factors(&self) -> (&[u32], &[[f64; 2]]) {
        let start = *self.start.last().unwrap_or(&0);
        (&self.offsets[start..], &self.factors[start..])
    }

    /// The supports as entries, each point's in the order they are visited.
    pub fn to_entries(&self) -> Supports<D> {
        let mut out = Supports::new();
        for p in 0..self.counts.len() {
            self.visit(p, &mut |_, w: &NodeWeight<D>| out.push_entry(*w));
            out.finish_point();
        }
        out
    }
}

/// `f(number, entry)` for the products of per-axis lists (`counts` nodes
/// along each axis, listed axis after axis in `offsets` and `factors`),
/// axis 0 fastest, numbered from `first`; entries of zero weight and
/// gradient skipped. The products are taken in axis order from the left,
/// as [`tensor_product`](crate::shape) takes them.
#[inline(always)]
pub(crate) fn visit_products<const D: usize>(
    counts: [u8; D],
    offsets: &[u32],
    factors: &[[f64; 2]],
    first: usize,
    v: &mut impl EntryVisitor<D>,
) {
    // A macro, not a closure: a closure here is not always inlined, and a
    // call per entry costs as much as the entry.
    macro_rules! emit {
        ($e:expr, $node:expr, $weight:expr, $gradient:expr) => {{
            let (weight, gradient): (f64, Vector<D>) = ($weight, $gradient);
            if weight != 0.0 || gradient.0.iter().any(|&g| g != 0.0) {
                v.entry(
                    $e,
                    &NodeWeight {
                        node: $node,
                        weight,
                        gradient,
                    },
                );
            }
        }};
    }
    let n: [usize; D] = counts.map(usize::from);
    let mut e = first;
    if D == 1 {
        for i in 0..n[0] {
            let [s, g] = factors[i];
            emit!(e, offsets[i], s, Vector::splat(g));
            e += 1;
        }
    } else if D == 2 {
        let (o0, f0) = (&offsets[..n[0]], &factors[..n[0]]);
        let (o1, f1) = (&offsets[n[0]..], &factors[n[0]..]);
        for j in 0..n[1] {
            let [s1, g1] = f1[j];
            for i in 0..n[0] {
                let [s0, g0] = f0[i];
                let mut gradient = Vector::zeros();
                gradient[0] = g0 * s1;
                gradient[1] = s0 * g1;
                emit!(e, o0[i] + o1[j], s0 * s1, gradient);
                e += 1;
            }
        }
    } else if D == 3 {
        let (a, b) = (n[0], n[0] + n[1]);
        let (o0, f0) = (&offsets[..a], &factors[..a]);
        let (o1, f1) = (&offsets[a..b], &factors[a..b]);
        let (o2, f2) = (&offsets[b..], &factors[b..]);
        for k in 0..n[2] {
            let [s2, g2] = f2[k];
            for j in 0..n[1] {
                let [s1, g1] = f1[j];
                let node = o1[j] + o2[k];
                for i in 0..n[0] {
                    let [s0, g0] = f0[i];
                    let s01 = s0 * s1;
                    let mut gradient = Vector::zeros();
                    gradient[0] = g0 * s1 * s2;
                    gradient[1] = s0 * g1 * s2;
                    gradient[2] = s01 * g2;
                    emit!(e, o0[i] + node, s01 * s2, gradient);
                    e += 1;
                }
            }
        }
    } else {
        // Any other dimension: an odometer over the lists.
        let mut begin = [0usize; D];
        for a in 1..D {
            begin[a] = begin[a - 1] + n[a - 1];
        }
        if n.contains(&0) {
            return;
        }
        let mut idx = [0usize; D];
        'outer: loop {
            let node = (0..D).map(|a| offsets[begin[a] + idx[a]]).sum::<u32>();
            let (weight, gradient) = crate::shape::tensor_product::<D>(|a| {
                let [s, g] = factors[begin[a] + idx[a]];
                (s, g)
            });
            emit!(e, node, weight, gradient);
            e += 1;
            for a in 0..D {
                idx[a] += 1;
                if idx[a] < n[a] {
                    continue 'outer;
                }
                idx[a] = 0;
            }
            return;
        }
    }
}

impl<const D: usize> PointSupports<D> for FactorSupports<D> {
    #[inline(always)]
    fn point_count(&self) -> usize {
        self.counts.len()
    }

    #[inline(always)]
    fn entry_range(&self, p: usize) -> Range<usize> {
        self.entry_start[p]..self.entry_start[p + 1]
    }

    #[inline(always)]
    fn visit_from(&self, p: usize, first: usize, v: &mut impl EntryVisitor<D>) {
        let (lo, hi) = (self.start[p], self.start[p + 1]);
        visit_products(
            self.counts[p],
            &self.offsets[lo..hi],
            &self.factors[lo..hi],
            first + self.entry_start[p],
            v,
        );
    }

    fn node_bounds(&self) -> (u32, u32) {
        self.bounds
    }
}

#[cfg(test)]
mod tests {
    use super::{FactorSupports, PointSupports};
    use crate::{Grid, NodeWeight, ShapeFunction, SupportError, Supports};
    use granmpm_math::{Tensor, Vector};

    /// A small deterministic generator (the crate has no dependencies).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Points anywhere in the grid (also on grid lines, where weights of
    /// zero with a gradient appear), with domains from a hundredth of a
    /// cell to three cells, periodic axes or not: the factors visit the
    /// entries `push_support` makes, bit for bit, or fail with its error.
    fn same_entries<const D: usize>(periodic: [bool; D]) {
        let grid = Grid::new(Vector::splat(-0.3), 0.1, [12; D])
            .unwrap()
            .with_periodic(periodic)
            .unwrap();
        let mut rng = Lcg(7 + D as u64);
        for shape in [
            ShapeFunction::Mpm,
            ShapeFunction::Ugimp,
            ShapeFunction::Cpgimp,
        ] {
            let (mut entries, mut factors) = (Supports::new(), FactorSupports::new());
            let mut errors = 0;
            for p in 0..3000 {
                let x: Vector<D> = Vector::new(std::array::from_fn(|_| {
                    let u = rng.next();
                    // Every fifth coordinate on a grid line.
                    if p % 5 == 0 {
                        -0.3 + 0.1 * (u * 12.0).floor()
                    } else {
                        -0.35 + 1.3 * u
                    }
                }));
                let l: Vector<D> = Vector::new(std::array::from_fn(|_| 0.001 + 0.15 * rng.next()));
                let r = Tensor::from_diagonal(&l);
                let a = shape.push_support(&grid, &x, &r, &mut entries);
                let b = shape.push_factors(&grid, &x, &r, &mut factors);
                assert_eq!(a, b, "{shape:?} at {x:?}");
                errors += usize::from(a.is_err());
            }
            // Points beyond a bounded axis fail; most points are inside.
            let bounded = periodic.contains(&false);
            assert!(
                errors < 2000 && (errors > 0) == bounded,
                "{errors} errors of 3000"
            );
            assert_eq!(factors.point_count(), entries.point_count());
            for p in 0..entries.point_count() {
                let mut visited = Vec::new();
                let mut numbers = Vec::new();
                factors.visit(p, &mut |e, w: &NodeWeight<D>| {
                    visited.push(*w);
                    numbers.push(e);
                });
                assert_eq!(visited, entries.point(p), "{shape:?} point {p}");
                let range = factors.entry_range(p);
                assert!(numbers.iter().all(|e| range.contains(e)));
                assert!(numbers.windows(2).all(|w| w[0] < w[1]));
            }
            assert_eq!(factors.to_entries().entries(), entries.entries());
            assert_eq!(factors.node_bounds(), entries.node_bounds());
        }
    }

    #[test]
    fn factors_visit_the_entries_of_push_support_bit_for_bit() {
        same_entries::<1>([false]);
        same_entries::<1>([true]);
        same_entries::<2>([false, false]);
        same_entries::<2>([true, false]);
        same_entries::<3>([false, true, false]);
        same_entries::<4>([false; 4]);
    }

    #[test]
    fn cpdi_has_no_factors() {
        let grid = Grid::new(Vector::zeros(), 0.1, [4, 4]).unwrap();
        let mut out = FactorSupports::new();
        let r = ShapeFunction::Cpdi.push_factors(
            &grid,
            &Vector::splat(0.2),
            &Tensor::from_diagonal(&Vector::splat(0.05)),
            &mut out,
        );
        assert_eq!(r, Err(SupportError::NotTensorProduct));
        assert_eq!(out.point_count(), 0);
    }
}
