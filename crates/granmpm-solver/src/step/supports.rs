//! Phase: the supports (shape function weights and gradients) of every point.

use super::CHUNK;
use crate::{CodePath, Simulation, SolverError};
use granmpm_constitutive::ConstitutiveModel;
use granmpm_grid::{ShapeFunction, SupportError, Supports};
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
        let pts = &self.points;
        let grid = &self.grid;
        let push = match self.code_path {
            CodePath::Fastest => ShapeFunction::push_support::<D>,
            CodePath::Generic => ShapeFunction::push_support_generic::<D>,
        };
        let step = self.step;
        let n = pts.len();
        let pool = self.on_pool();
        let stores = self.supports.start(n, self.support_bound);
        let fill = |(c, supports): (usize, &mut Supports<D>)| {
            for p in c * CHUNK..((c + 1) * CHUNK).min(n) {
                push(shape, grid, &pts.position[p], &pts.domain[p], supports)
                    .map_err(|cause| (p, cause))?;
            }
            // The chunk's node bounds (used on the pool), while its entries
            // are in cache.
            if !pool {
                return Ok((u32::MAX, 0));
            }
            Ok(supports
                .entries()
                .iter()
                .fold((u32::MAX, 0), |(least, end), e| {
                    (least.min(e.node), end.max(e.node + 1))
                }))
        };
        // The first error in point order, on the pool as on one thread.
        let bounds: Result<Vec<(u32, u32)>, (usize, SupportError)> = if pool {
            let all: Vec<_> = stores.par_iter_mut().enumerate().map(fill).collect();
            all.into_iter().collect()
        } else {
            stores.iter_mut().enumerate().map(fill).collect()
        };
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
