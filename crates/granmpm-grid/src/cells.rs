//! The supports of original MPM held as each point's cell: per axis the
//! flat offsets of the cell's lower and upper node and the point's fraction
//! across it, 16 bytes an axis; the `2^D` entries are formed where they are
//! read, as Taichi's and the plain C loop's kernels form their weights.

use crate::factors::visit_products;
use crate::shape::mpm_cell;
use crate::{EntryVisitor, Grid, PointSupports, SupportError};
use granmpm_math::Vector;
use std::ops::Range;

/// One axis of a point's cell.
#[derive(Clone, Copy, Debug, PartialEq)]
struct AxisCell {
    /// Flat offset of the lower node (index along the axis times its stride).
    lower: u32,
    /// Flat offset of the upper node (the lower one's neighbour, or node 0
    /// of a periodic axis across its seam).
    upper: u32,
    /// The point's fraction across the cell, `[0, 1]`.
    frac: f64,
}

/// The original-MPM supports of a sequence of material points, as their
/// cells: point `p`'s entries are numbered `p 2^D..(p + 1) 2^D` and are,
/// visited, those of [`ShapeFunction::Mpm`](crate::ShapeFunction::Mpm)'s
/// [`push_support`](crate::ShapeFunction::push_support) bit for bit (the
/// weights `1 - f` and `f` and the derivatives `-1/h` and `1/h` per axis,
/// multiplied in the same order).
#[derive(Clone, Debug)]
pub struct CellSupports<const D: usize> {
    cells: Vec<[AxisCell; D]>,
    /// `1 / h` of the grid the cells were found in.
    inv_spacing: f64,
    /// The least grid node the entries reach and one past the greatest.
    bounds: (u32, u32),
}

impl<const D: usize> Default for CellSupports<D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize> CellSupports<D> {
    /// Empty storage.
    pub fn new() -> Self {
        Self {
            cells: Vec::new(),
            inv_spacing: 0.0,
            bounds: (u32::MAX, 0),
        }
    }

    /// Forget every support, keeping the allocation.
    pub fn clear(&mut self) {
        self.cells.clear();
        self.bounds = (u32::MAX, 0);
    }

    /// Make room for `points` more supports.
    pub fn reserve(&mut self, points: usize) {
        self.cells.reserve(points);
    }

    /// Heap memory held (bytes).
    pub fn allocated_bytes(&self) -> usize {
        self.cells.capacity() * std::mem::size_of::<[AxisCell; D]>()
    }

    /// Number of entries of all points (`2^D` a point, zero ones included).
    pub fn entry_count(&self) -> usize {
        self.cells.len() << D
    }

    /// Append the support of an original-MPM point at `position` in `grid`,
    /// with the checks and errors of [`ShapeFunction::push_support`]
    /// (crate::ShapeFunction::push_support): a non-finite position, or a
    /// cell beyond a bounded axis. Its weights sum to one by construction
    /// (a product of `(1 - f) + f` per axis, within a few ulps of one), so
    /// the weight-sum check of the other variants cannot fail here and is
    /// not made.
    #[inline]
    pub fn push(&mut self, grid: &Grid<D>, position: &Vector<D>) -> Result<(), SupportError> {
        if !position.is_finite() {
            return Err(SupportError::NotFinite);
        }
        let (lower, upper, frac) = mpm_cell(grid, position)?;
        self.inv_spacing = grid.inv_spacing();
        let cell: [AxisCell; D] = std::array::from_fn(|a| AxisCell {
            lower: lower[a] as u32,
            upper: upper[a] as u32,
            frac: frac[a],
        });
        // The least node is the sum of each axis's least offset (the upper
        // one across a periodic seam), the greatest likewise.
        let least = cell.iter().map(|c| c.lower.min(c.upper)).sum::<u32>();
        let most = cell.iter().map(|c| c.lower.max(c.upper)).sum::<u32>();
        self.bounds = (self.bounds.0.min(least), self.bounds.1.max(most + 1));
        self.cells.push(cell);
        Ok(())
    }
}

impl<const D: usize> PointSupports<D> for CellSupports<D> {
    #[inline(always)]
    fn point_count(&self) -> usize {
        self.cells.len()
    }

    #[inline(always)]
    fn entry_range(&self, p: usize) -> Range<usize> {
        p << D..(p + 1) << D
    }

    #[inline(always)]
    fn visit_from(&self, p: usize, first: usize, v: &mut impl EntryVisitor<D>) {
        let cell = &self.cells[p];
        let inv_h = self.inv_spacing;
        let mut offsets = [[0u32; 2]; D];
        let mut factors = [[[0.0; 2]; 2]; D];
        for a in 0..D {
            let c = cell[a];
            offsets[a] = [c.lower, c.upper];
            factors[a] = [[1.0 - c.frac, -inv_h], [c.frac, inv_h]];
        }
        visit_products::<D>(
            [2; D],
            offsets.as_flattened(),
            factors.as_flattened(),
            first + (p << D),
            v,
        );
    }

    fn node_bounds(&self) -> (u32, u32) {
        self.bounds
    }
}

#[cfg(test)]
mod tests {
    use super::CellSupports;
    use crate::{Grid, NodeWeight, PointSupports, ShapeFunction, Supports};
    use granmpm_math::{Tensor, Vector};

    /// Points anywhere in and beyond the grid (every fifth coordinate on a
    /// grid line, where entries of zero weight appear), periodic axes or
    /// not: the cells visit the entries `push_support` makes for original
    /// MPM, bit for bit, numbered within their point's range, or fail with
    /// its error; the node bounds are those of the entries.
    fn same_entries<const D: usize>(periodic: [bool; D]) {
        let grid = Grid::new(Vector::splat(-0.3), 0.1, [12; D])
            .unwrap()
            .with_periodic(periodic)
            .unwrap();
        let mut state = 11 + D as u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut entries, mut cells) = (Supports::new(), CellSupports::new());
        let mut errors = 0;
        let r = Tensor::from_diagonal(&Vector::splat(0.02));
        for p in 0..3000 {
            let x: Vector<D> = Vector::new(std::array::from_fn(|_| {
                let u = next();
                if p % 5 == 0 {
                    -0.3 + 0.1 * (u * 13.0).floor()
                } else {
                    -0.35 + 1.3 * u
                }
            }));
            let a = ShapeFunction::Mpm.push_support(&grid, &x, &r, &mut entries);
            let b = cells.push(&grid, &x);
            assert_eq!(a, b, "at {x:?}");
            errors += usize::from(a.is_err());
        }
        let bounded = periodic.contains(&false);
        assert!(errors < 2000 && (errors > 0) == bounded, "{errors}");
        assert_eq!(cells.point_count(), entries.point_count());
        assert_eq!(cells.entry_count(), entries.point_count() << D);
        for p in 0..entries.point_count() {
            let mut visited = Vec::new();
            cells.visit_from(p, 5, &mut |e, w: &NodeWeight<D>| {
                assert!(cells.entry_range(p).contains(&(e - 5)));
                visited.push(*w);
            });
            assert_eq!(visited, entries.point(p), "point {p}");
        }
        assert_eq!(cells.node_bounds(), entries.node_bounds());
    }

    #[test]
    fn cells_visit_the_entries_of_push_support_bit_for_bit() {
        same_entries::<1>([false]);
        same_entries::<1>([true]);
        same_entries::<2>([false, true]);
        same_entries::<3>([true, false, false]);
        same_entries::<4>([false; 4]);
    }

    #[test]
    fn a_non_finite_position_is_refused() {
        let grid = Grid::new(Vector::zeros(), 0.1, [4]).unwrap();
        let mut cells = CellSupports::new();
        assert_eq!(
            cells.push(&grid, &Vector::new([f64::NAN])),
            Err(crate::SupportError::NotFinite)
        );
        assert_eq!(cells.point_count(), 0);
    }
}
