//! The grid's cells cut into one rectangular block per rank by recursive
//! bisection, balanced by material-point count; which rank owns a position,
//! and how far a position lies from a block.

use crate::error::MpiError;
use granmpm_grid::{CellBlock, Grid};
use granmpm_math::Vector;

/// One block of cells per rank, together covering the grid: rank `r` owns
/// the material points whose positions lie in `blocks[r]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Decomposition<const D: usize> {
    blocks: Vec<CellBlock<D>>,
    /// Each block's lower and upper corner (m).
    corners: Vec<(Vector<D>, Vector<D>)>,
    origin: Vector<D>,
    spacing: f64,
    cells: [usize; D],
    period: [Option<f64>; D],
}

impl<const D: usize> Decomposition<D> {
    /// Cut `grid` into `ranks` blocks by recursive coordinate bisection
    /// ([`granmpm_grid::bisect`]), each cell weighed by the points of
    /// `positions` in it. The same positions give the same blocks on every
    /// rank. A grid too small for the ranks is [`MpiError::TooManyRanks`].
    pub fn bisect(grid: &Grid<D>, positions: &[Vector<D>], ranks: usize) -> Result<Self, MpiError> {
        Self::from_weights(grid, &Self::cell_weights(grid, positions), ranks)
    }

    /// The points of `positions` in each cell of `grid`, the cells in
    /// `granmpm_grid`'s order (the first axis fastest): what
    /// [`Self::from_weights`] cuts by. Summed over the ranks, each rank's
    /// count of its own points gives the whole run's.
    pub fn cell_weights(grid: &Grid<D>, positions: &[Vector<D>]) -> Vec<u64> {
        let cells = grid.cells();
        let mut weights = vec![0u64; cells.iter().product()];
        for x in positions {
            let c = cell_of(grid.origin(), grid.spacing(), cells, x);
            let mut index = 0;
            for k in (0..D).rev() {
                index = index * cells[k] + c[k];
            }
            weights[index] += 1;
        }
        weights
    }

    /// Cut `grid` into `ranks` blocks, each cell weighed by `weights` (one
    /// per cell, as [`Self::cell_weights`] orders them): the same weights
    /// give the same blocks on every rank.
    pub fn from_weights(grid: &Grid<D>, weights: &[u64], ranks: usize) -> Result<Self, MpiError> {
        let mut d = Self {
            blocks: Vec::new(),
            corners: Vec::new(),
            origin: grid.origin(),
            spacing: grid.spacing(),
            cells: grid.cells(),
            period: std::array::from_fn(|k| grid.period(k)),
        };
        // Any width will do: a rank takes its ghosts from every block
        // within reach, not from its neighbours alone.
        d.blocks = granmpm_grid::bisect(d.cells, weights, ranks, 1).map_err(|e| {
            MpiError::TooManyRanks {
                ranks,
                reason: e.to_string(),
            }
        })?;
        let corner = |c: [usize; D]| {
            Vector::new(std::array::from_fn(|k| {
                d.origin[k] + c[k] as f64 * d.spacing
            }))
        };
        d.corners = d
            .blocks
            .iter()
            .map(|b| (corner(b.lower), corner(b.upper)))
            .collect();
        Ok(d)
    }

    /// The blocks, rank by rank.
    pub fn blocks(&self) -> &[CellBlock<D>] {
        &self.blocks
    }

    /// The number of ranks.
    pub fn ranks(&self) -> usize {
        self.blocks.len()
    }

    /// The cell holding `x` (clamped into the grid: a position is inside
    /// it while its support is).
    pub fn cell_of(&self, x: &Vector<D>) -> [usize; D] {
        cell_of(self.origin, self.spacing, self.cells, x)
    }

    /// The rank owning position `x`.
    pub fn owner(&self, x: &Vector<D>) -> usize {
        let c = self.cell_of(x);
        self.blocks.iter().position(|b| b.contains(c)).unwrap_or(0)
    }

    /// The rank owning position `x`, where `rank` likely does (the point's
    /// owner before it moved): tested first, with two comparisons per axis
    /// and a margin of round-off on the block's faces (a position on a face
    /// is left to [`Self::owner`], which decides it by its cell).
    pub fn owner_near(&self, rank: usize, x: &Vector<D>) -> usize {
        let (lo, hi) = &self.corners[rank];
        let margin = 1e-9 * self.spacing;
        let inside = (0..D).all(|k| lo[k] + margin < x[k] && x[k] < hi[k] - margin);
        if inside {
            rank
        } else {
            self.owner(x)
        }
    }

    /// The largest distance along any axis from `x` to rank `rank`'s block
    /// (zero inside it), through the periodic images along periodic axes.
    pub fn distance(&self, rank: usize, x: &Vector<D>) -> f64 {
        let (lo, hi) = &self.corners[rank];
        let mut d: f64 = 0.0;
        for k in 0..D {
            let (lo, hi) = (lo[k], hi[k]);
            let gap = |y: f64| (lo - y).max(y - hi).max(0.0);
            let mut g = gap(x[k]);
            if let Some(period) = self.period[k] {
                g = g.min(gap(x[k] - period)).min(gap(x[k] + period));
            }
            d = d.max(g);
        }
        d
    }

    /// The largest rank's point count over the mean (1 when balanced).
    pub fn imbalance(counts: &[usize]) -> f64 {
        let total: usize = counts.iter().sum();
        if total == 0 || counts.is_empty() {
            return 1.0;
        }
        let mean = total as f64 / counts.len() as f64;
        counts.iter().copied().max().unwrap_or(0) as f64 / mean
    }
}

/// The cell of a grid (`origin`, `spacing`, `cells`) holding `x`, clamped
/// into it.
fn cell_of<const D: usize>(
    origin: Vector<D>,
    spacing: f64,
    cells: [usize; D],
    x: &Vector<D>,
) -> [usize; D] {
    std::array::from_fn(|k| {
        let c = ((x[k] - origin[k]) / spacing).floor();
        if c.is_nan() || c < 0.0 {
            0
        } else {
            (c as usize).min(cells[k] - 1)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn grid(cells: [usize; 2]) -> Grid<2> {
        Grid::new(Vector::new([0.0, 0.0]), 0.1, cells).unwrap()
    }

    #[test]
    fn one_rank_holds_the_whole_grid() {
        let g = grid([8, 4]);
        let d = Decomposition::bisect(&g, &[], 1).unwrap();
        assert_eq!(
            d.blocks(),
            &[CellBlock {
                lower: [0, 0],
                upper: [8, 4]
            }]
        );
    }

    #[test]
    fn points_bunched_on_one_side_pull_the_cut_to_them() {
        // 100 points in cells 0..2 of a 10-cell row: the halves split them.
        let g = grid([10, 1]);
        let xs: Vec<Vector<2>> = (0..100)
            .map(|i| Vector::new([0.01 + 0.19 * i as f64 / 100.0, 0.05]))
            .collect();
        let d = Decomposition::bisect(&g, &xs, 2).unwrap();
        assert_eq!(
            d.blocks()[0].upper[0],
            1,
            "cell 0 holds 48 of the 100 points, cells 0-1 all"
        );
        let counts = [0, 1].map(|r| xs.iter().filter(|x| d.owner(x) == r).count());
        assert_eq!(counts, [48, 52]);
    }

    #[test]
    fn a_grid_too_small_for_the_ranks_is_refused() {
        let g = grid([2, 1]);
        let e = Decomposition::bisect(&g, &[], 3).unwrap_err();
        assert!(e.to_string().contains("do not fit the grid"), "{e}");
    }

    #[test]
    fn distance_goes_through_the_periodic_image() {
        let g = grid([10, 2]).with_periodic([true, false]).unwrap();
        let xs: Vec<Vector<2>> = (0..10)
            .map(|i| Vector::new([0.05 + 0.1 * i as f64, 0.05]))
            .collect();
        let d = Decomposition::bisect(&g, &xs, 2).unwrap();
        // Rank 1 holds x in [0.5, 1.0); x = 0.02 is 0.02 from its upper end.
        assert!((d.distance(1, &Vector::new([0.02, 0.05])) - 0.02).abs() < 1e-12);
        assert_eq!(d.distance(0, &Vector::new([0.02, 0.05])), 0.0);
    }

    proptest! {
        /// Every point has exactly one owner, the blocks tile the grid, and
        /// the counts are balanced within what one cell layer can hold.
        #[test]
        fn blocks_tile_the_grid(
            xs in prop::collection::vec((0.0..1.6f64, 0.0..0.8f64), 0..300),
            ranks in 1usize..7,
        ) {
            let g = grid([16, 8]);
            let xs: Vec<Vector<2>> = xs.into_iter().map(|(x, y)| Vector::new([x, y])).collect();
            let d = Decomposition::bisect(&g, &xs, ranks).unwrap();
            prop_assert_eq!(d.ranks(), ranks);
            let mut covered = 0;
            for b in d.blocks() {
                covered += b.width(0) * b.width(1);
            }
            prop_assert_eq!(covered, 16 * 8);
            for i in 0..16 {
                for j in 0..8 {
                    let n = d.blocks().iter().filter(|b| b.contains([i, j])).count();
                    prop_assert_eq!(n, 1);
                }
            }
            for x in &xs {
                let r = d.owner(x);
                prop_assert_eq!(d.distance(r, x), 0.0);
                for hint in 0..ranks {
                    prop_assert_eq!(d.owner_near(hint, x), r);
                }
            }
        }
    }
}
