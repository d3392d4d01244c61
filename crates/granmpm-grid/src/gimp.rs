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
    let (first, last) = gimp_nodes(xi, lh, axis, grid.cells()[axis], grid.is_periodic(axis))?;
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

/// GIMP as per-axis factors ([`FactorSupports`]): each axis's 1D weights,
/// with the flat offsets of their nodes; along a periodic axis two wrapped
/// nodes that are one are merged, as in [`push_gimp`]. The point is left
/// open (the caller checks and closes it); `counts` gets the nodes per axis.
pub(crate) fn push_gimp_factors<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    half_lengths: &Vector<D>,
    out: &mut FactorSupports<D>,
    counts: &mut [usize; D],
) -> Result<(), SupportError> {
    let strides = grid.strides();
    for axis in 0..D {
        let l = half_lengths[axis];
        if l <= 0.0 {
            return Err(SupportError::DegenerateDomain(l));
        }
        let stride = strides[axis] as u32;
        let periodic = grid.is_periodic(axis);
        // Only a periodic axis needs the list (to merge wrapped nodes).
        let mut list = periodic.then_some(AxisList::EMPTY);
        let mut count = 0;
        axis_nodes(grid, position[axis], l, axis, |k, s, g| {
            let index = check_axis(grid, axis, k)?;
            if let Some(list) = &mut list {
                list.push((index, s, g));
            } else {
                out.push_factor(AxisFactor {
                    offset: index as u32 * stride,
                    weight: s,
                    derivative: g,
                });
                count += 1;
            }
            Ok(())
        })?;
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
    }
    Ok(())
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
