//! The grid's cells split into rectangular blocks, one per part (an MPI
//! rank), balanced by a weight per cell (its material points), by recursive
//! coordinate bisection: a block of `n` parts is cut across its longest
//! axis where the weight on the lower side comes nearest to
//! `floor(n / 2) / n` of the block's, each side at least `min_width` cells
//! wide, and each side split again for its share of the parts. The same
//! weights give the same blocks, in the same order, on every machine.

use thiserror::Error;

/// A rectangular block of cells: cell `c` is in it when `lower[a] <= c[a] <
/// upper[a]` along every axis `a`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellBlock<const D: usize> {
    /// The first cell along each axis.
    pub lower: [usize; D],
    /// One past the last cell along each axis.
    pub upper: [usize; D],
}

impl<const D: usize> CellBlock<D> {
    /// Its cells along axis `a`.
    pub fn width(&self, a: usize) -> usize {
        self.upper[a] - self.lower[a]
    }

    /// Whether cell `c` is in it.
    pub fn contains(&self, c: [usize; D]) -> bool {
        (0..D).all(|a| self.lower[a] <= c[a] && c[a] < self.upper[a])
    }
}

/// A decomposition that cannot be made.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum DecompositionError {
    /// No parts asked for.
    #[error("a decomposition needs at least one part")]
    NoParts,
    /// The weights are not one per cell.
    #[error("{given} cell weights for a grid of {cells} cells")]
    Weights {
        /// The weights given.
        given: usize,
        /// The grid's cells.
        cells: usize,
    },
    /// A block of the bisection cannot be cut into blocks `min_width` cells
    /// wide along any axis for its share of the parts.
    #[error(
        "{parts} parts do not fit the grid: a block of {cells:?} cells would have to be split \
         into {share} parts at least {min_width} cells wide"
    )]
    TooManyParts {
        /// The parts asked for.
        parts: usize,
        /// The block that cannot be split.
        cells: Vec<usize>,
        /// The parts it was to hold.
        share: usize,
        /// The narrowest a block may be.
        min_width: usize,
    },
}

/// Split a grid of `cells` cells per axis into `parts` blocks, balancing
/// `weights` (one per cell, x fastest: cell `c` at `c[0] + cells[0] (c[1] +
/// cells[1] c[2])`), every block at least `min_width` cells wide along every
/// axis (as wide as a point's support reaches, so that a block's ghost
/// layers hold every node its points touch). The blocks tile the grid.
pub fn bisect<const D: usize>(
    cells: [usize; D],
    weights: &[u64],
    parts: usize,
    min_width: usize,
) -> Result<Vec<CellBlock<D>>, DecompositionError> {
    if parts == 0 {
        return Err(DecompositionError::NoParts);
    }
    let count: usize = cells.iter().product();
    if weights.len() != count {
        return Err(DecompositionError::Weights {
            given: weights.len(),
            cells: count,
        });
    }
    let min_width = min_width.max(1);
    let whole = CellBlock {
        lower: [0; D],
        upper: cells,
    };
    let mut blocks = Vec::with_capacity(parts);
    split(whole, parts, parts, min_width, cells, weights, &mut blocks)?;
    Ok(blocks)
}

/// The summed weight of each slab of `block` across axis `a` (one per cell
/// along `a`).
fn slabs<const D: usize>(
    block: &CellBlock<D>,
    a: usize,
    cells: [usize; D],
    weights: &[u64],
) -> Vec<u64> {
    let mut sums = vec![0u64; block.width(a)];
    let mut c = block.lower;
    loop {
        let mut index = 0;
        for k in (0..D).rev() {
            index = index * cells[k] + c[k];
        }
        sums[c[a] - block.lower[a]] += weights[index];
        // The next cell of the block, x fastest.
        let mut k = 0;
        loop {
            if k == D {
                return sums;
            }
            c[k] += 1;
            if c[k] < block.upper[k] {
                break;
            }
            c[k] = block.lower[k];
            k += 1;
        }
    }
}

/// Split `block` into `n` blocks appended to `out` (lower side first).
fn split<const D: usize>(
    block: CellBlock<D>,
    n: usize,
    parts: usize,
    min_width: usize,
    cells: [usize; D],
    weights: &[u64],
    out: &mut Vec<CellBlock<D>>,
) -> Result<(), DecompositionError> {
    if n == 1 {
        out.push(block);
        return Ok(());
    }
    let (low, high) = (n / 2, n - n / 2);
    // How many blocks `min_width` wide a block holds at most, as a lattice:
    // a side that cannot hold its share of the parts makes a cut a dead end.
    let capacity = |b: &CellBlock<D>| -> usize {
        (0..D)
            .map(|a| b.width(a) / min_width)
            .fold(1usize, |c, w| c.saturating_mul(w))
    };
    // On each axis that can be cut, the cut after `k` slabs (each side at
    // least `min_width`) whose lower weight is nearest `low / n` of the
    // total (with no weight at all, whose width is); of those the nearest
    // among the cuts whose sides can hold their shares (any cut if none
    // can), ties to the longer axis, then the first axis, then the lower cut.
    let mut chosen: Option<(bool, u128, usize, usize)> = None;
    for axis in (0..D).filter(|&a| block.width(a) >= 2 * min_width) {
        let sums = slabs(&block, axis, cells, weights);
        let total: u64 = sums.iter().sum();
        let width = sums.len();
        let mut below = 0u64;
        for k in 1..width {
            below += sums[k - 1];
            if k < min_width || width - k < min_width {
                continue;
            }
            let miss = if total == 0 {
                (k as i128 * n as i128 - (width * low) as i128).unsigned_abs()
            } else {
                (below as i128 * n as i128 - total as i128 * low as i128).unsigned_abs()
            };
            let (mut lower, mut upper) = (block, block);
            lower.upper[axis] = block.lower[axis] + k;
            upper.lower[axis] = block.lower[axis] + k;
            let dead_end = capacity(&lower) < low || capacity(&upper) < high;
            // The total is the block's on every axis, so the misses compare
            // across axes (with no weight at all they count cells).
            let better = match chosen {
                None => true,
                Some((d, m, a, _)) => {
                    (!dead_end && d)
                        || (dead_end == d
                            && (miss < m || (miss == m && block.width(axis) > block.width(a))))
                }
            };
            if better {
                chosen = Some((dead_end, miss, axis, k));
            }
        }
    }
    let (_, _, axis, k) = chosen.ok_or_else(|| DecompositionError::TooManyParts {
        parts,
        cells: (0..D).map(|a| block.width(a)).collect(),
        share: n,
        min_width,
    })?;
    let cut = block.lower[axis] + k;
    let mut lower = block;
    lower.upper[axis] = cut;
    let mut upper = block;
    upper.lower[axis] = cut;
    split(lower, low, parts, min_width, cells, weights, out)?;
    split(upper, high, parts, min_width, cells, weights, out)
}

/// The largest weight of a block over the mean (1 when balanced; the
/// measure a rebalance is decided by).
pub fn imbalance<const D: usize>(
    blocks: &[CellBlock<D>],
    cells: [usize; D],
    weights: &[u64],
) -> f64 {
    let sums: Vec<u64> = blocks
        .iter()
        .map(|b| slabs(b, 0, cells, weights).iter().sum())
        .collect();
    let total: u64 = sums.iter().sum();
    if total == 0 || blocks.is_empty() {
        return 1.0;
    }
    let mean = total as f64 / blocks.len() as f64;
    sums.iter().copied().max().unwrap_or(0) as f64 / mean
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell of the grid in exactly one block.
    fn tiles<const D: usize>(blocks: &[CellBlock<D>], cells: [usize; D]) -> bool {
        let count: usize = cells.iter().product();
        (0..count).all(|i| {
            let mut c = [0; D];
            let mut rest = i;
            for a in 0..D {
                c[a] = rest % cells[a];
                rest /= cells[a];
            }
            blocks.iter().filter(|b| b.contains(c)).count() == 1
        })
    }

    /// Uniform weights on 64 x 32 cells in 1 to 7 parts: the blocks tile the
    /// grid, and the heaviest is at most one slab (the 32 or 64 cells across
    /// the cut, over the mean's 2048 / n) above the mean at each of the at
    /// most three levels of cuts.
    #[test]
    fn uniform_weights_give_tiling_blocks_of_equal_weight() {
        let cells = [64, 32];
        let weights = vec![1u64; 64 * 32];
        for parts in 1..=7 {
            let blocks = bisect(cells, &weights, parts, 2).unwrap();
            assert_eq!(blocks.len(), parts);
            assert!(tiles(&blocks, cells), "{parts} parts: {blocks:?}");
            let bound = 1.0 + 3.0 * 64.0 / (2048.0 / parts as f64);
            let measured = imbalance(&blocks, cells, &weights);
            assert!(measured <= bound, "{parts} parts: {measured} > {bound}");
            assert!(blocks.iter().all(|b| b.width(0) >= 2 && b.width(1) >= 2));
        }
        // Two parts of a wide grid cut x in half.
        let two = bisect(cells, &weights, 2, 2).unwrap();
        assert_eq!(two[0].upper, [32, 32]);
        assert_eq!(imbalance(&two, cells, &weights), 1.0);
    }

    /// All the weight in a corner column (a collapse's column before it
    /// falls): the cut follows the weight, not the grid, and the parts hold
    /// near equal weights.
    #[test]
    fn the_cuts_follow_the_weight() {
        let cells = [100, 40, 3];
        let mut weights = vec![0u64; 100 * 40 * 3];
        for z in 0..3 {
            for y in 0..40 {
                for x in 0..10 {
                    weights[x + 100 * (y + 40 * z)] = 4;
                }
            }
        }
        let blocks = bisect(cells, &weights, 4, 1).unwrap();
        assert!(tiles(&blocks, cells));
        assert!(
            blocks.iter().filter(|b| b.lower[0] < 10).count() >= 2,
            "{blocks:?}"
        );
        // 1200 cells of weight 4 in four parts: exactly 300 each is possible
        // (the column cut in half across x, each half across y).
        assert_eq!(imbalance(&blocks, cells, &weights), 1.0, "{blocks:?}");
    }

    proptest::proptest! {
        /// Any weights, any parts that fit: the blocks tile the grid, each
        /// at least `min_width` wide, and the same input gives the same
        /// blocks.
        #[test]
        fn any_weights_give_tiling_blocks(
            nx in 4usize..30,
            ny in 4usize..30,
            parts in 1usize..9,
            seed in 0u64..1000,
        ) {
            let cells = [nx, ny];
            let weights: Vec<u64> = (0..nx * ny)
                .map(|i| (i as u64 * 2654435761 + seed * 40503) % 7 * ((i as u64 + seed) % 3))
                .collect();
            match bisect(cells, &weights, parts, 2) {
                Ok(blocks) => {
                    proptest::prop_assert_eq!(blocks.len(), parts);
                    proptest::prop_assert!(tiles(&blocks, cells));
                    proptest::prop_assert!(blocks.iter().all(|b| b.width(0) >= 2 && b.width(1) >= 2));
                    proptest::prop_assert_eq!(bisect(cells, &weights, parts, 2), Ok(blocks));
                }
                Err(e) => proptest::prop_assert!(
                    matches!(e, DecompositionError::TooManyParts { .. }) && parts * 4 > nx * ny / 2,
                    "{e}"
                ),
            }
        }
    }

    #[test]
    fn all_the_weight_in_one_cell_still_leaves_room_for_every_part() {
        // One weighed cell in a row of 40: every cut misses the halves
        // alike; the cuts chosen leave each side cells for its parts.
        let mut weights = vec![0u64; 40];
        weights[17] = 1;
        let blocks = bisect([40], &weights, 4, 1).unwrap();
        assert_eq!(blocks.len(), 4);
        assert!(tiles(&blocks, [40]));
    }

    #[test]
    fn a_grid_too_small_for_the_parts_is_refused() {
        // 8 x 4 cells hold eight blocks of 2 x 2, not nine.
        assert_eq!(bisect([8, 4], &[1; 32], 8, 2).unwrap().len(), 8);
        let e = bisect([8, 4], &[1; 32], 9, 2).unwrap_err();
        assert!(
            matches!(
                e,
                DecompositionError::TooManyParts {
                    parts: 9,
                    min_width: 2,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("9 parts do not fit the grid"), "{e}");
        assert_eq!(
            bisect([8, 4], &[1; 32], 0, 1),
            Err(DecompositionError::NoParts)
        );
        assert_eq!(
            bisect([8, 4], &[1; 31], 2, 1),
            Err(DecompositionError::Weights {
                given: 31,
                cells: 32
            })
        );
        // An empty grid still splits, in proportion to the parts.
        let blocks = bisect([9, 3], &[0; 27], 3, 1).unwrap();
        assert!(tiles(&blocks, [9, 3]));
        assert_eq!(
            blocks.iter().map(|b| b.width(0)).collect::<Vec<_>>(),
            [3, 3, 3]
        );
    }
}
