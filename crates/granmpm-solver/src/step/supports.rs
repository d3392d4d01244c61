//! Phase: the supports (shape function weights and gradients) of every point.

use super::CHUNK;
use crate::support_store::{Layout, SupportStore};
use crate::{CodePath, Integrator, SimulationConfig};
use granmpm_grid::{Grid, PointSupports, ShapeFunction, SupportError};
use granmpm_math::{Tensor, Vector};
use rayon::prelude::*;

/// Where the supports go, and how they are held: original MPM's cells and
/// the other tensor products' per-axis factors where only the explicit
/// phases read them on the fastest code path; every entry otherwise (CPDI,
/// the implicit step's system, the generic path the tests compare with).
pub(crate) fn layout<const D: usize>(config: &SimulationConfig<D>) -> Layout {
    let shape = config.shape_function;
    let formed_where_read =
        config.integrator == Integrator::Explicit && config.code_path == CodePath::Fastest;
    match shape {
        ShapeFunction::Mpm if formed_where_read => Layout::Cells,
        _ if formed_where_read && shape.is_tensor_product() => Layout::Factors,
        _ => Layout::Entries,
    }
}

/// Step 0: the supports of every point (into `store`, the one thing
/// written) for its position and particle domain, of `shape` on `grid` in
/// `layout` (pushed as `code_path` says), chunk by chunk of [`CHUNK`]
/// points, each into its own store; on the rayon pool with `pool`, the
/// chunks then computed in any order, each where it is kept, so the
/// supports are the same whatever the thread count. With each chunk's node
/// bounds on the pool (what the slots cut the nodes of one field by). An
/// error names the first point (by index) whose support left the grid, as
/// on one thread.
pub(crate) fn compute_supports<const D: usize>(
    store: &mut SupportStore<D>,
    (layout, shape, code_path): (Layout, ShapeFunction, CodePath),
    grid: &Grid<D>,
    position: &[Vector<D>],
    domain: &[Tensor<D>],
    pool: bool,
) -> Result<(), (usize, SupportError)> {
    let n = position.len();
    let bound = store.per_point_bound;
    let bounds = match layout {
        Layout::Entries => {
            let push = match code_path {
                CodePath::Fastest => ShapeFunction::push_support::<D>,
                CodePath::Generic => ShapeFunction::push_support_generic::<D>,
            };
            let stores = store.start_entries(n, bound);
            fill_chunks(stores, n, pool, |p, out| {
                push(shape, grid, &position[p], &domain[p], out)
            })
        }
        Layout::Factors => {
            let stores = store.start_factors(n, per_axis_bound::<D>(bound));
            fill_chunks(stores, n, pool, |p, out| {
                shape.push_factors(grid, &position[p], &domain[p], out)
            })
        }
        Layout::Cells => {
            let stores = store.start_cells(n);
            fill_chunks(stores, n, pool, |p, out| out.push(grid, &position[p]))
        }
    }?;
    store.chunk_nodes.clear();
    if pool {
        store.chunk_nodes.extend(bounds);
    }
    store.finish();
    Ok(())
}

/// Nodes along an axis to reserve for supports of `entries` entries.
fn per_axis_bound<const D: usize>(entries: usize) -> usize {
    ((entries.max(1) as f64).powf(1.0 / D as f64).ceil() as usize).max(2)
}

/// Fill chunk `c` of `stores` with points `c * CHUNK..` by `push`, on the
/// pool with `pool`; per chunk its node bounds (on the pool only, else
/// none), or the first point, in point order, whose support failed.
fn fill_chunks<const D: usize, S: PointSupports<D> + Send>(
    stores: &mut [S],
    n: usize,
    pool: bool,
    push: impl Fn(usize, &mut S) -> Result<(), SupportError> + Sync,
) -> Result<Vec<(u32, u32)>, (usize, SupportError)> {
    let fill = |(c, store): (usize, &mut S)| {
        for p in c * CHUNK..((c + 1) * CHUNK).min(n) {
            push(p, store).map_err(|cause| (p, cause))?;
        }
        // The chunk's node bounds (used on the pool), while its supports
        // are in cache.
        Ok(if pool {
            store.node_bounds()
        } else {
            (u32::MAX, 0)
        })
    };
    if pool {
        let all: Vec<_> = stores.par_iter_mut().enumerate().map(fill).collect();
        all.into_iter().collect()
    } else {
        stores.iter_mut().enumerate().map(fill).collect()
    }
}
