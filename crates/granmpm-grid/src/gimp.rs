//! GIMP's supports (uGIMP and cpGIMP): the hat averaged over an
//! axis-aligned particle domain, per axis in 1D, as products over the axes
//! in 2D and 3D.

use crate::factors::{AxisFactor, FactorSupports};
use crate::shape::{check_axis, floor_i64, push_nonzero, tensor_product, MAX_DOMAIN_CELLS};
use crate::{hat, hat_antiderivative, Grid, NodeWeight, SupportError, Supports};
use granmpm_math::Vector;

/// The nodes `first..=last` that a GIMP domain of half-length `lh` cells
/// centred at `xi` (in cells from the origin) may give a weight along `axis`:
/// checked before any weight is computed, so that a domain too wide, or one
/// that reaches beyond the grid, is an error whatever its size.
#[inline(always)]
fn gimp_nodes(
    xi: f64,
    lh: f64,
    axis: usize,
    last_node: usize,
    periodic: bool,
) -> Result<(i64, i64), SupportError> {
    let fits = 2.0 * lh <= MAX_DOMAIN_CELLS;
    if !fits {
        return Err(SupportError::DomainTooWide {
            axis,
            cells: 2.0 * lh,
        });
    }
    let on_grid = xi.abs() < 1e15;
    if !on_grid {
        return Err(SupportError::OutsideGrid {
            axis,
            node_index: if xi < 0.0 { i64::MIN } else { i64::MAX },
            last_node,
        });
    }
    // The nodes strictly inside xi -+ (lh + 1) have a weight (their hats
    // overlap the domain); the two at the ends at most a gradient of
    // round-off, and they are tried too (a nonzero one outside the grid is
    // an error where it is met).
    let first = floor_i64(xi - lh - 1.0);
    let last = -floor_i64(-(xi + lh + 1.0));
    if !periodic && (first + 1 < 0 || last - 1 > last_node as i64) {
        // The first node outside, counting up.
        let node_index = if first + 1 < 0 {
            first + 1
        } else {
            (first + 1).max(last_node as i64 + 1)
        };
        return Err(SupportError::OutsideGrid {
            axis,
            node_index,
            last_node,
        });
    }
    Ok((first, last))
}

/// Whether the domain `[a, b]` (in cells from a node, `a <= b`) misses
/// the node's hat: then its weight and derivative are exactly zero (both
/// antiderivatives 0, or both 1; both hats 0), and they need not be computed.
#[inline(always)]
fn beyond_hat(a: f64, b: f64) -> bool {
    b <= -1.0 || a >= 1.0
}

/// The 1D GIMP weights of a domain of half-length `l` centred at `x`
/// along `axis` (`last_node` its last node, `periodic` whether it wraps):
/// `visit(k, S, G)` for each node `k` with a non-zero weight `S` or
/// derivative per unit length `G`, in ascending order, `S = (h / 2l)
/// [Phi(b) - Phi(a)]`, `G = [N(b) - N(a)] / 2l` with `[a, b]` the domain in
/// cells from the node; the first error of `visit` stops it.
#[inline(always)]
fn axis_nodes<const D: usize>(
    grid: &Grid<D>,
    x: f64,
    l: f64,
    axis: usize,
    mut visit: impl FnMut(i64, f64, f64) -> Result<(), SupportError>,
) -> Result<(), SupportError> {
    let (h, inv_h, origin) = (grid.spacing(), grid.inv_spacing(), grid.origin()[axis]);
    let xi = (x - origin) * inv_h;
    let lh = l * inv_h;
    let periodic = grid.is_periodic(axis);
    let last_node = grid.cells()[axis];
    if !periodic && 2.0 * lh <= 1.0 {
        // `gimp_nodes`'s checks without its two floors: `floor(z) + 1 < 0`
        // exactly when `z < -1`, `ceil(w) - 1 > n` exactly when `w > n + 1`;
        // only a point that fails them takes it (for its error).
        if !(xi.abs() < 1e15 && xi - lh - 1.0 >= -1.0 && xi + lh + 1.0 <= (last_node + 1) as f64) {
            gimp_nodes(xi, lh, axis, last_node, periodic)?;
        }
        return short_domain(xi, lh, l, h, visit);
    }
    let (first, last) = gimp_nodes(xi, lh, axis, last_node, periodic)?;
    let inv_2l = 0.5 / l;
    let scale = h * inv_2l;
    for k in first..=last {
        let xk = origin + h * k as f64;
        let a = (x - l - xk) * inv_h;
        let b = (x + l - xk) * inv_h;
        if beyond_hat(a, b) {
            continue;
        }
        let s = scale * (hat_antiderivative(b) - hat_antiderivative(a));
        let g = (hat(b) - hat(a)) * inv_2l;
        if s != 0.0 || g != 0.0 {
            visit(k, s, g)?;
        }
    }
    Ok(())
}

/// [`axis_nodes`] for a domain of at most a cell (`2 lh <= 1`) on a bounded
/// axis, in closed form: with `e` the cell of the domain's lower end and
/// `[A, B]` the domain in cells from node `e` (`0 <= A < 1`, `B = A + 2 lh`,
/// `q = max(0, B - 1)` the part past node `e + 1`, `B' = min(B, 1)`), the
/// hats integrated over it give
///
/// - node `e`: `S = [(1 - A)^2 - (1 - B')^2] / (4 lh)`, `G = [max(0, 1 - B) - (1 - A)] / 2l`;
/// - node `e + 1`: `S = [B'^2 - A^2 + 1 - (1 - q)^2] / (4 lh)`, `G = [1 - |B - 1| - A] / 2l`;
/// - node `e + 2`: `S = q^2 / (4 lh)`, `G = q / 2l`;
///
/// (the weights sum to `(B - A) / 2 lh = 1`), the nodes with a non-zero
/// weight or gradient visited in order. The same values as the loop over
/// candidate nodes to round-off, without its per-node branches (which
/// piece of the antiderivative a node falls in changes from point to point,
/// and the mispredicted branches were most of the support phase's time).
#[inline(always)]
fn short_domain(
    xi: f64,
    lh: f64,
    l: f64,
    h: f64,
    mut visit: impl FnMut(i64, f64, f64) -> Result<(), SupportError>,
) -> Result<(), SupportError> {
    let lower = xi - lh;
    let e = floor_i64(lower);
    let a = lower - e as f64;
    let b = a + 2.0 * lh;
    // One division: 1 / (4 lh) = (h / 2) / (2 l).
    let inv_2l = 0.5 / l;
    let inv_4lh = 0.5 * h * inv_2l;
    let q = (b - 1.0).max(0.0);
    let b1 = b.min(1.0);
    let weights = [
        ((1.0 - a) * (1.0 - a) - (1.0 - b1) * (1.0 - b1)) * inv_4lh,
        (b1 * b1 - a * a + (1.0 - (1.0 - q) * (1.0 - q))) * inv_4lh,
        q * q * inv_4lh,
    ];
    let gradients = [
        ((1.0 - b).max(0.0) - (1.0 - a)) * inv_2l,
        (1.0 - (b - 1.0).abs() - a) * inv_2l,
        q * inv_2l,
    ];
    for j in 0..3 {
        let (s, g) = (weights[j], gradients[j]);
        if s != 0.0 || g != 0.0 {
            visit(e + j as i64, s, g)?;
        }
    }
    Ok(())
}

/// [`axis_nodes`] into `list`, each node's index wrapped on a periodic
/// axis; the first node beyond the grid is an error.
#[inline]
fn axis_weights<const D: usize>(
    grid: &Grid<D>,
    x: f64,
    l: f64,
    axis: usize,
    list: &mut AxisList,
) -> Result<(), SupportError> {
    axis_nodes(grid, x, l, axis, |k, s, g| {
        list.push((check_axis(grid, axis, k)?, s, g));
        Ok(())
    })
}

/// GIMP: products of 1D weights over the axis-aligned domain.
pub(crate) fn push_gimp<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    half_lengths: &Vector<D>,
    out: &mut Supports<D>,
) -> Result<(), SupportError> {
    let strides = grid.strides();
    let mut lists = [AxisList::EMPTY; D];
    for axis in 0..D {
        let l = half_lengths[axis];
        if l <= 0.0 {
            return Err(SupportError::DegenerateDomain(l));
        }
        let list = &mut lists[axis];
        axis_weights(grid, position[axis], l, axis, list)?;
        if grid.is_periodic(axis) {
            list.merge_wrapped();
        }
        if list.len == 0 {
            return Err(SupportError::WeightsLost { sum: 0.0 });
        }
        for e in &mut list.items[..list.len] {
            e.0 *= strides[axis];
        }
    }
    let mut idx = [0usize; D];
    'outer: loop {
        let node = (0..D).map(|a| lists[a].items[idx[a]].0).sum::<usize>();
        let (weight, gradient) = tensor_product(|a| {
            let (_, s, g) = lists[a].items[idx[a]];
            (s, g)
        });
        push_nonzero(out, node, weight, gradient);
        // Odometer over the per-axis lists.
        for axis in 0..D {
            idx[axis] += 1;
            if idx[axis] < lists[axis].len {
                continue 'outer;
            }
            idx[axis] = 0;
        }
        return Ok(());
    }
}

/// The half-length in cells from which [`short_domain`]'s weights sum to
/// one far inside the weight-sum check's tolerance, so that the check
/// cannot fail and need not be made. The weights are differences of
/// squares of numbers in `[0, 2]`, each within a few ulps, scaled by
/// `1 / (4 lh)`, and they sum to `(B - A) / (2 lh)`, where `B - A = 2 lh`
/// to an ulp of `B <= 2`: the sum is within about `10 eps / lh` of one,
/// 2.2e-12 at `lh = 1e-3` (the test below measures it), against the check's
/// 1e-9. Per axis: the products' sum is within `D` times that.
pub(crate) const SUM_SAFE_HALF_CELLS: f64 = 1e-3;

/// GIMP as per-axis factors ([`FactorSupports`]): each axis's 1D weights,
/// with the flat offsets of their nodes; along a periodic axis two wrapped
/// nodes that are one are merged, as in [`push_gimp`]. The point is left
/// open (the caller checks and closes it); `counts` gets the nodes per axis.
///
/// When every axis took the closed form ([`short_domain`]) with a domain of
/// at least [`SUM_SAFE_HALF_CELLS`], the weights sum to one by the bound
/// there: the least grid node the entries reach and one past the greatest
/// are returned, and the caller need not visit the products to check the
/// sum. Otherwise `None`.
pub(crate) fn push_gimp_factors<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    half_lengths: &Vector<D>,
    out: &mut FactorSupports<D>,
    counts: &mut [usize; D],
) -> Result<Option<(u32, u32)>, SupportError> {
    let strides = grid.strides();
    let inv_h = grid.inv_spacing();
    let (mut safe, mut least, mut most) = (true, 0u32, 0u32);
    for axis in 0..D {
        let l = half_lengths[axis];
        if l <= 0.0 {
            return Err(SupportError::DegenerateDomain(l));
        }
        let stride = strides[axis] as u32;
        let periodic = grid.is_periodic(axis);
        // As `axis_nodes` decides on its closed form.
        let lh = l * inv_h;
        safe &= !periodic && 2.0 * lh <= 1.0 && lh >= SUM_SAFE_HALF_CELLS;
        // Only a periodic axis needs the list (to merge wrapped nodes).
        let mut list = periodic.then_some(AxisList::EMPTY);
        let mut count = 0;
        let (mut first, mut last) = (u32::MAX, 0);
        // Inlined: a call per node cost a fifth of the support phase.
        axis_nodes(
            grid,
            position[axis],
            l,
            axis,
            #[inline(always)]
            |k, s, g| {
                let index = check_axis(grid, axis, k)?;
                if let Some(list) = &mut list {
                    list.push((index, s, g));
                } else {
                    let offset = index as u32 * stride;
                    out.push_factor(AxisFactor {
                        offset,
                        weight: s,
                        derivative: g,
                    });
                    // Ascending on a bounded axis.
                    first = first.min(offset);
                    last = offset;
                    count += 1;
                }
                Ok(())
            },
        )?;
        if let Some(mut list) = list {
            list.merge_wrapped();
            for &(index, s, g) in &list.items[..list.len] {
                out.push_factor(AxisFactor {
                    offset: index as u32 * stride,
                    weight: s,
                    derivative: g,
                });
            }
            count = list.len;
        }
        if count == 0 {
            return Err(SupportError::WeightsLost { sum: 0.0 });
        }
        counts[axis] = count;
        if safe {
            // Every axis so far in closed form, so listed in order.
            least += first;
            most += last;
        }
    }
    Ok(safe.then_some((least, most + 1)))
}

/// Room for the nodes a GIMP support spans along an axis: `last - first + 1`
/// of [`gimp_nodes`] is at most `2 lh + 5` (`ceil` and `floor` of
/// `xi -+ (lh + 1)`, each at most a unit beyond), with
/// `2 lh <= MAX_DOMAIN_CELLS`; one to spare.
const AXIS_NODES: usize = MAX_DOMAIN_CELLS as usize + 6;

/// One axis's 1D GIMP weights: (node index along the axis, then its flat
/// offset; weight; derivative), on the stack.
#[derive(Clone, Copy)]
struct AxisList {
    items: [(usize, f64, f64); AXIS_NODES],
    len: usize,
}

impl AxisList {
    const EMPTY: Self = AxisList {
        items: [(0, 0.0, 0.0); AXIS_NODES],
        len: 0,
    };

    #[inline(always)]
    fn push(&mut self, item: (usize, f64, f64)) {
        self.items[self.len] = item;
        self.len += 1;
    }

    /// Along a periodic axis shorter than a support, two of its (wrapped)
    /// nodes can be one: sum their weights and derivatives into the first,
    /// so that every node appears once.
    fn merge_wrapped(&mut self) {
        let mut i = 0;
        while i < self.len {
            let mut j = i + 1;
            while j < self.len {
                if self.items[j].0 == self.items[i].0 {
                    let (_, s, g) = self.items[j];
                    self.items.copy_within(j + 1..self.len, j);
                    self.len -= 1;
                    self.items[i].1 += s;
                    self.items[i].2 += g;
                } else {
                    j += 1;
                }
            }
            i += 1;
        }
    }
}

/// GIMP in 1D: the entries straight from the 1D weights, without the
/// per-axis lists and the product over axes that `D > 1` needs.
#[inline]
pub(crate) fn gimp_1d<const D: usize>(
    grid: &Grid<D>,
    x: f64,
    l: f64,
    out: &mut Supports<D>,
) -> Result<(), SupportError> {
    if l <= 0.0 {
        return Err(SupportError::DegenerateDomain(l));
    }
    // `push` takes this path only on a non-periodic axis: a round-off end
    // node beyond the grid is an error.
    let last_node = grid.cells()[0];
    axis_nodes(grid, x, l, 0, |k, weight, g| {
        if k < 0 || k > last_node as i64 {
            return Err(SupportError::OutsideGrid {
                axis: 0,
                node_index: k,
                last_node,
            });
        }
        out.push_entry(NodeWeight {
            node: k as u32,
            weight,
            gradient: Vector::splat(g),
        });
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::short_domain;
    use crate::{hat, hat_antiderivative};

    /// The bound [`super::SUM_SAFE_HALF_CELLS`] rests on: from that
    /// half-length up to a whole cell, anywhere in a cell near the origin
    /// and a million cells from it, the closed form's weights sum to one
    /// within `10 eps / lh`, far inside the weight-sum check's 1e-9.
    #[test]
    fn short_domains_of_a_thousandth_of_a_cell_and_more_sum_to_one() {
        let mut state = 3u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let h = 0.01;
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            // Half-lengths log-uniform over [1e-3, 0.5] cells.
            let lh = super::SUM_SAFE_HALF_CELLS * (500f64).powf(next());
            let xi = if i % 2 == 0 { 0.0 } else { 1e6 } + 10.0 * next();
            let mut sum = 0.0;
            short_domain(xi, lh, lh * h, h, |_, s, _| {
                sum += s;
                Ok(())
            })
            .unwrap();
            let bound = 10.0 * f64::EPSILON / lh;
            assert!((sum - 1.0).abs() <= bound, "lh {lh}, xi {xi}: {sum}");
            worst = worst.max((sum - 1.0).abs() * lh / f64::EPSILON);
        }
        // The bound is not loose by orders of magnitude either.
        assert!(worst > 0.1, "{worst}");
        const { assert!(10.0 * f64::EPSILON / super::SUM_SAFE_HALF_CELLS < 1e-9 / 100.0) };
    }

    /// The loop over candidate nodes that [`short_domain`] stands in for:
    /// `(node, S, G)` of every node with a non-zero weight or gradient.
    fn by_candidates(xi: f64, lh: f64, l: f64) -> Vec<(i64, f64, f64)> {
        let mut out = Vec::new();
        let first = (xi - lh - 1.0).floor() as i64;
        let last = (xi + lh + 1.0).ceil() as i64;
        for k in first..=last {
            let (a, b) = (xi - lh - k as f64, xi + lh - k as f64);
            let s = (hat_antiderivative(b) - hat_antiderivative(a)) / (2.0 * lh);
            let g = (hat(b) - hat(a)) / (2.0 * l);
            if s != 0.0 || g != 0.0 {
                out.push((k, s, g));
            }
        }
        out
    }

    /// Domains from 1e-6 of a cell to a whole cell, anywhere in a cell and
    /// with their ends on grid lines: the closed form gives every node the
    /// candidates' loop gives a weight above round-off, with the same weight
    /// and gradient to round-off (a few ulps of 1, or of 1/2l), and a node
    /// the loop gives only round-off (an end on a grid line) is left out or
    /// is round-off too.
    #[test]
    fn the_short_domain_closed_form_is_the_loop_over_candidates() {
        let h = 0.01;
        let mut checked = 0;
        for i in 0..400 {
            for lh in [1e-6, 0.1, 0.25, 0.3, 0.5] {
                // Every eighth centre puts the domain's lower end on a grid line.
                let xi = if i % 8 == 0 {
                    7.0 + (i / 8) as f64 + lh
                } else {
                    7.0 + i as f64 * 0.0173
                };
                let l = lh * h;
                let mut closed = Vec::new();
                short_domain(xi, lh, l, h, |k, s, g| {
                    closed.push((k, s, g));
                    Ok(())
                })
                .unwrap();
                let loop_ = by_candidates(xi, lh, l);
                let roundoff = |s: f64, g: f64| s.abs() < 1e-12 && (g * 2.0 * l).abs() < 1e-12;
                for &(k, s, g) in &loop_ {
                    match closed.iter().find(|c| c.0 == k) {
                        Some(&(_, sc, gc)) => {
                            // Both carry the round-off of the cell coordinate,
                            // eps |xi| cells, through Phi(b) - Phi(a) over the
                            // domain's 2 lh cells (1e-9 for 1e-6 of a cell at
                            // xi = 16), and through the hats' difference.
                            let coordinate = 4.0 * f64::EPSILON * (xi.abs() + 1.0);
                            let tol = coordinate / (2.0 * lh) + 1e-14;
                            assert!(
                                (s - sc).abs() <= tol,
                                "xi {xi} lh {lh} node {k}: S {s} vs {sc}"
                            );
                            assert!(
                                ((g - gc) * 2.0 * l).abs() <= coordinate + 1e-14,
                                "xi {xi} lh {lh} node {k}: G {g} vs {gc}"
                            );
                        }
                        None => assert!(roundoff(s, g), "xi {xi} lh {lh}: node {k} missing"),
                    }
                }
                for &(k, s, g) in &closed {
                    if !loop_.iter().any(|c| c.0 == k) {
                        assert!(roundoff(s, g), "xi {xi} lh {lh}: node {k} extra");
                    }
                }
                let sum: f64 = closed.iter().map(|c| c.1).sum();
                assert!((sum - 1.0).abs() <= 1e-9, "xi {xi} lh {lh}: sum {sum}");
                checked += 1;
            }
        }
        assert_eq!(checked, 2000);
    }
}
