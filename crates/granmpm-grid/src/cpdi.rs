//! CPDI's supports (Sadeghirad et al. 2011): the hats of the nodes around
//! each corner of the parallelepiped particle domain, averaged over the
//! corners.
//!
//! With `R` the domain's half-axes and `x_c = x_p + R s_c` its `2^D` corners
//! (`s_c` in `{-1, 1}^D`), `S_ip = 2^-D sum_c N_i(x_c)` and
//! `G_ip = R^-T 2^-D sum_c s_c N_i(x_c)`. Each node's sum is taken in corner
//! order, and the entries are kept in the order their nodes are first met.

use crate::shape::{check_axis, floor_i64};
use crate::{Grid, NodeWeight, SupportError, Supports};
use granmpm_math::{Tensor, Vector};

/// Corners held on the stack by the table path: `2^D` for `D <= 3`.
const MOST_CORNERS: usize = 8;

/// Nodes of the table path's box: the `4^3` nodes of a 3D domain whose
/// corners lie in cells at most two apart along each axis (a domain up to
/// two cells wide); `27` for a domain of at most a cell.
const BOX_NODES: usize = 64;

/// CPDI: weights from the hats at the corners of the parallelepiped domain.
///
/// Where the corners' nodes fit a small box of the grid (the rule: a domain
/// of a few cells, away from the edges of a bounded axis, not as long as a
/// periodic one), each node is found in the entries by its place in the box
/// ([`by_table`]); otherwise by a search of the entries made so far
/// ([`by_search`]). Both visit the nodes in the same order and add the same
/// terms: the same entries, bit for bit.
pub(crate) fn push_cpdi<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    half_axes: &Tensor<D>,
    out: &mut Supports<D>,
) -> Result<(), SupportError> {
    let det = half_axes.determinant();
    if det.is_nan() || det <= 0.0 {
        return Err(SupportError::DegenerateDomain(det));
    }
    let inv_t = half_axes
        .inverse()
        .map_err(|_| SupportError::DegenerateDomain(det))?
        .transpose();
    if by_table(grid, position, half_axes, out).is_none() {
        by_search(grid, position, half_axes, out)?;
    }
    // g holds 2^-D sum_c s_k N_i(x_c); the gradient is R^-T g.
    for e in out.open_entries_mut() {
        e.gradient = inv_t.mul_vector(&e.gradient);
    }
    Ok(())
}

/// Corner `c` of the domain: its signs `s` (`s_k = +1` where bit `k` of `c`
/// is set, else `-1`), the cell it lies in along each axis (a corner on the
/// last node of an axis belongs to the last cell) and its fractions there.
#[inline(always)]
fn corner<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    half_axes: &Tensor<D>,
    c: usize,
) -> (Vector<D>, [i64; D], [f64; D]) {
    let s: Vector<D> = Vector::new(std::array::from_fn(|k| {
        if c >> k & 1 == 1 {
            1.0
        } else {
            -1.0
        }
    }));
    let x = *position + half_axes.mul_vector(&s);
    let (inv_h, origin) = (grid.inv_spacing(), grid.origin());
    let mut cell = [0i64; D];
    let mut frac = [0.0; D];
    for axis in 0..D {
        let xi = (x[axis] - origin[axis]) * inv_h;
        let n = grid.cells()[axis] as i64;
        let mut e = floor_i64(xi);
        if e == n && xi == n as f64 {
            e -= 1;
        }
        cell[axis] = e;
        frac[axis] = xi - e as f64;
    }
    (s, cell, frac)
}

/// The hat weight at node `n` of a corner's cell (bit `a` of `n` set: the
/// upper node along axis `a`), from the corner's fractions in the cell: the
/// product over the axes, in axis order.
#[inline(always)]
fn corner_weight<const D: usize>(frac: &[f64; D], n: usize) -> f64 {
    let mut weight = 1.0;
    for (axis, &f) in frac.iter().enumerate() {
        weight *= if n >> axis & 1 == 1 { f } else { 1.0 - f };
    }
    weight
}

/// The entries by a search of those made so far, corner by corner, node
/// by node: any domain, any grid. A node with a weight beyond the grid is
/// an error (the last axis it is beyond).
fn by_search<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    half_axes: &Tensor<D>,
    out: &mut Supports<D>,
) -> Result<(), SupportError> {
    let corners = 1usize << D;
    let inv_corners = 1.0 / corners as f64;
    let strides = grid.strides();
    for c in 0..corners {
        let (s, cell, frac) = corner(grid, position, half_axes, c);
        for n in 0..corners {
            let mut node = 0usize;
            let mut outside = None;
            for axis in 0..D {
                let k = cell[axis].saturating_add((n >> axis & 1) as i64);
                match check_axis(grid, axis, k) {
                    Ok(k) => node += k * strides[axis],
                    Err(e) => outside = Some(e),
                }
            }
            let weight = corner_weight(&frac, n);
            if weight == 0.0 {
                continue;
            }
            if let Some(e) = outside {
                return Err(e);
            }
            let entries = out.open_entries_mut();
            match entries.iter_mut().find(|e| e.node as usize == node) {
                Some(e) => add(e, weight * inv_corners, s),
                None => out.push_entry(entry(node, weight * inv_corners, s)),
            }
        }
    }
    Ok(())
}

/// The entries with each node found by its place in the box of nodes the
/// corners' cells span, `None` (nothing pushed) where that box does not
/// serve: more than [`BOX_NODES`] nodes, a node beyond a bounded axis (the
/// search then finds the error, or passes over it if its weight is zero),
/// the box as long as a periodic axis (two of its nodes would be one), or
/// `D > 3`.
fn by_table<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    half_axes: &Tensor<D>,
    out: &mut Supports<D>,
) -> Option<()> {
    let corners = 1usize << D;
    if corners > MOST_CORNERS {
        return None;
    }
    let mut at = [(Vector::zeros(), [0i64; D], [0.0; D]); MOST_CORNERS];
    for (c, at) in at[..corners].iter_mut().enumerate() {
        *at = corner(grid, position, half_axes, c);
    }
    // The box: nodes lowest[a]..=highest cell + 1 along each axis (`span`
    // of them), node k's place sum_a (k_a - lowest[a]) * step[a].
    let mut lowest = [0i64; D];
    let mut step = [0usize; D];
    let mut size = 1usize;
    for axis in 0..D {
        let cells = at[..corners].iter().map(|(_, cell, _)| cell[axis]);
        let (low, high) = cells.fold((i64::MAX, i64::MIN), |(l, h), k| (l.min(k), h.max(k)));
        let span = high.checked_add(1)?.checked_sub(low)?.checked_add(1)?;
        let last = grid.cells()[axis] as i64;
        let fits = if grid.is_periodic(axis) {
            span <= last
        } else {
            low >= 0 && high < last
        };
        if !fits {
            return None;
        }
        lowest[axis] = low;
        step[axis] = size;
        size = size.checked_mul(span as usize)?;
        if size > BOX_NODES {
            return None;
        }
    }
    // Every node is on the grid (wrapped along a periodic axis), and two
    // places of the box are two nodes. Per corner and axis, the flat offsets
    // of the lower and upper node, and their places.
    let strides = grid.strides();
    let mut nodes = [[[(0usize, 0usize); 2]; D]; MOST_CORNERS];
    for ((_, cell, _), nodes) in at[..corners].iter().zip(&mut nodes) {
        for axis in 0..D {
            for (up, node) in nodes[axis].iter_mut().enumerate() {
                let k = cell[axis] + up as i64;
                let offset = grid.wrap_index(axis, k)? * strides[axis];
                *node = (offset, (k - lowest[axis]) as usize * step[axis]);
            }
        }
    }
    let inv_corners = 1.0 / corners as f64;
    // Each node's entry (its index + 1; 0: none yet).
    let mut table = [0u8; BOX_NODES];
    let start = out.entries().len();
    for ((s, _, frac), nodes) in at[..corners].iter().zip(&nodes) {
        let weights = corner_weights(frac);
        for (n, &weight) in weights[..corners].iter().enumerate() {
            if weight == 0.0 {
                continue;
            }
            let (mut node, mut place) = (0usize, 0usize);
            for (axis, &[lower, upper]) in nodes.iter().enumerate() {
                let (offset, at) = if n >> axis & 1 == 1 { upper } else { lower };
                node += offset;
                place += at;
            }
            match table[place] {
                0 => {
                    out.push_entry(entry(node, weight * inv_corners, *s));
                    table[place] = (out.entries().len() - start) as u8;
                }
                i => add(
                    &mut out.open_entries_mut()[i as usize - 1],
                    weight * inv_corners,
                    *s,
                ),
            }
        }
    }
    Some(())
}

/// [`corner_weight`] of every node of the cell, `n < 2^D <= MOST_CORNERS`,
/// by products shared between the nodes (node `n`'s product over the axes
/// before `a` is the same for the nodes that differ from it only in the bits
/// from `a` on): the same products, in the same order of the axes, so the
/// same bits, with half the multiplications.
#[inline(always)]
fn corner_weights<const D: usize>(frac: &[f64; D]) -> [f64; MOST_CORNERS] {
    let mut weights = [1.0; MOST_CORNERS];
    for (axis, &f) in frac.iter().enumerate() {
        let half = 1 << axis;
        for i in 0..half {
            weights[i + half] = weights[i] * f;
            weights[i] *= 1.0 - f;
        }
    }
    weights
}

/// A node's first term: weight `w`, gradient sum `s w`.
#[inline(always)]
fn entry<const D: usize>(node: usize, w: f64, s: Vector<D>) -> NodeWeight<D> {
    NodeWeight {
        node: node as u32,
        weight: w,
        gradient: s * w,
    }
}

/// A node's next term.
#[inline(always)]
fn add<const D: usize>(e: &mut NodeWeight<D>, w: f64, s: Vector<D>) {
    e.weight += w;
    e.gradient += s * w;
}

#[cfg(test)]
mod tests {
    use super::{by_search, by_table};
    use crate::{Grid, Supports};
    use granmpm_math::{Tensor, Vector};
    use proptest::prelude::*;

    /// The entries of one point by either path, as bits, or `None` where
    /// the path declines (the table) or fails (the search).
    fn bits<const D: usize>(
        grid: &Grid<D>,
        x: &Vector<D>,
        r: &Tensor<D>,
        table: bool,
    ) -> Option<Vec<(u32, u64, Vec<u64>)>> {
        let mut out = Supports::new();
        if table {
            by_table(grid, x, r, &mut out)?;
        } else {
            by_search(grid, x, r, &mut out).ok()?;
        }
        out.finish_point();
        let bits = out.point(0).iter().map(|e| {
            let g = e.gradient.0.iter().map(|g| g.to_bits()).collect();
            (e.node, e.weight.to_bits(), g)
        });
        Some(bits.collect())
    }

    /// Where the table serves, it gives the search's entries bit for bit,
    /// in the same order; returns whether it served.
    fn same_entries<const D: usize>(grid: &Grid<D>, x: Vector<D>, r: Tensor<D>) -> bool {
        let table = bits(grid, &x, &r, true);
        if let Some(table) = &table {
            assert_eq!(
                Some(table),
                bits(grid, &x, &r, false).as_ref(),
                "x {x:?}, R {r:?}"
            );
        }
        table.is_some()
    }

    /// Half-axes `R = scale * entries` (a domain sheared and turned, its
    /// corners up to `D scale` from the centre along an axis), made
    /// right-handed.
    fn domain<const D: usize>(entries: &[f64], scale: f64) -> Tensor<D> {
        let mut r = Tensor::new(std::array::from_fn(|i| {
            std::array::from_fn(|j| entries[i * D + j] * scale)
        }));
        if r.determinant() < 0.0 {
            for i in 0..D {
                r.0[i][0] = -r.0[i][0];
            }
        }
        r
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn the_table_gives_the_search_bits_in_2d(
            x in prop::array::uniform2(-0.3..0.3f64),
            entries in prop::collection::vec(-1.0..1.0f64, 4),
            size in 0.05..0.9f64,
            periodic in any::<[bool; 2]>(),
        ) {
            // 60 cells of 1 cm from -0.3: corners reach past both edges.
            let grid = Grid::new(Vector::new([-0.3; 2]), 0.01, [60, 4])
                .unwrap()
                .with_periodic(periodic)
                .unwrap();
            let x = Vector::new([x[0], -0.3 + 0.04 * (x[1] + 0.3) / 0.6]);
            same_entries(&grid, x, domain::<2>(&entries, 0.01 * size));
        }

        #[test]
        fn the_table_gives_the_search_bits_in_3d(
            x in prop::array::uniform3(-0.1..0.1f64),
            entries in prop::collection::vec(-1.0..1.0f64, 9),
            size in 0.05..0.6f64,
            periodic in any::<[bool; 3]>(),
        ) {
            let grid = Grid::new(Vector::new([-0.1; 3]), 0.01, [20, 20, 3])
                .unwrap()
                .with_periodic(periodic)
                .unwrap();
            let x = Vector::new([x[0], x[1], -0.1 + 0.03 * (x[2] + 0.1) / 0.2]);
            same_entries(&grid, x, domain::<3>(&entries, 0.01 * size));
        }
    }

    #[test]
    fn the_table_serves_domains_of_a_cell_and_declines_the_rest() {
        let grid = Grid::new(Vector::zeros(), 0.01, [20; 3]).unwrap();
        let x = Vector::new([0.1031, 0.0977, 0.1102]);
        // A cube of a cell, turned and sheared: the table.
        let r = Tensor::new([
            [0.005, 0.001, 0.0],
            [-0.001, 0.005, 0.0005],
            [0.0, 0.0, 0.004],
        ]);
        assert!(same_entries(&grid, x, r));
        // Points on grid nodes and cell centres, corners on nodes.
        for x in [[0.1, 0.1, 0.1], [0.105, 0.105, 0.105]] {
            assert!(same_entries(
                &grid,
                Vector::new(x),
                Tensor::identity() * 0.005
            ));
        }
        // Three cells wide: more nodes than the box holds.
        assert!(!same_entries(&grid, x, Tensor::identity() * 0.015));
        // A corner beyond the grid: the search (and its error).
        let edge = Vector::new([0.002, 0.1, 0.1]);
        assert!(!same_entries(&grid, edge, Tensor::identity() * 0.005));
        let mut out = Supports::new();
        assert!(by_search(&grid, &edge, &(Tensor::identity() * 0.005), &mut out).is_err());
        // Along a periodic axis of two cells, a domain of a cell spans as
        // many nodes as the axis has: two of the box's places would be one.
        let short = Grid::new(Vector::zeros(), 0.01, [20, 20, 2])
            .unwrap()
            .with_periodic([false, false, true])
            .unwrap();
        let x = Vector::new([0.1031, 0.0977, 0.0102]);
        assert!(!same_entries(&short, x, Tensor::identity() * 0.005));
    }

    #[test]
    fn the_property_tests_take_both_paths() {
        // The 3D proptest's draws (on bounded axes), from a fixed sequence:
        // most served by the table, some declined, so that the comparison
        // covers the table.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut draw = |lo: f64, hi: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            lo + (hi - lo) * (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let grid = Grid::new(Vector::new([-0.1; 3]), 0.01, [20, 20, 3]).unwrap();
        let served = (0..1000)
            .filter(|_| {
                let x = Vector::new([draw(-0.1, 0.1), draw(-0.1, 0.1), draw(-0.1, -0.07)]);
                let entries: Vec<f64> = (0..9).map(|_| draw(-1.0, 1.0)).collect();
                let r = domain::<3>(&entries, 0.01 * draw(0.05, 0.6));
                same_entries(&grid, x, r)
            })
            .count();
        assert!(
            (300..=950).contains(&served),
            "{served} of 1000 by the table"
        );
    }
}
