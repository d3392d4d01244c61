//! Phase: the supports (shape function weights and gradients) of every point.

use super::CHUNK;
use crate::support_store::Layout;
use crate::{CodePath, Integrator, Simulation, SolverError};
use granmpm_constitutive::ConstitutiveModel;
use granmpm_grid::{PointSupports, ShapeFunction, SupportError};
use rayon::prelude::*;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// The supports of every point, for the current positions and domains,
    /// chunk by chunk of [`CHUNK`] points, each into its own store
    /// ([`SupportStore`](crate::support_store::SupportStore)); on the rayon
    /// pool for a large set ([`Simulation::set_pool_min_points`]), the
    /// chunks then computed in any order, each where it is kept, so the
    /// supports are the same whatever the thread count. With each chunk's
    /// node bounds (`chunk_nodes`, what the scatter cuts the slots of one
    /// field by). An error names the first point (by index) that left the
    /// grid, as on one thread.
    pub(crate) fn compute_supports(&mut self) -> Result<(), SolverError> {
        let shape = self.config.shape_function;
        let n = self.points.len();
        let pool = self.on_pool();
        // Where only the explicit phases read the supports: original MPM's
        // cells, the other tensor products' per-axis factors; every entry
        // otherwise (CPDI, the implicit step's system, the generic path the
        // tests compare with).
        let formed_where_read = self.config.integrator == Integrator::Explicit
            && self.config.code_path == CodePath::Fastest;
        let layout = match shape {
            ShapeFunction::Mpm if formed_where_read => Layout::Cells,
            _ if formed_where_read && shape.is_tensor_product() => Layout::Factors,
            _ => Layout::Entries,
        };
        let (pts, grid) = (&self.points, &self.grid);
        let bounds = match layout {
            Layout::Entries => {
                let push = match self.config.code_path {
                    CodePath::Fastest => ShapeFunction::push_support::<D>,
                    CodePath::Generic => ShapeFunction::push_support_generic::<D>,
                };
                let stores = self.supports.start_entries(n, self.support_bound);
                fill_chunks(stores, n, pool, |p, out| {
                    push(shape, grid, &pts.position[p], &pts.domain[p], out)
                })
            }
            Layout::Factors => {
                let per_axis = per_axis_bound::<D>(self.support_bound);
                let stores = self.supports.start_factors(n, per_axis);
                fill_chunks(stores, n, pool, |p, out| {
                    shape.push_factors(grid, &pts.position[p], &pts.domain[p], out)
                })
            }
            Layout::Cells => {
                let stores = self.supports.start_cells(n);
                fill_chunks(stores, n, pool, |p, out| out.push(grid, &pts.position[p]))
            }
        };
        let step = self.step;
        let bounds =
            bounds.map_err(|(point, cause)| SolverError::PointLeftGrid { point, step, cause })?;
        self.chunk_nodes.clear();
        if pool {
            self.chunk_nodes.extend(bounds);
        }
        self.supports.finish();
        Ok(())
    }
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
