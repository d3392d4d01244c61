//! Phase: the supports (shape function weights and gradients) of every point.

use super::CHUNK;
use crate::{CodePath, Simulation, SolverError};
use granmpm_constitutive::ConstitutiveModel;
use granmpm_grid::{ShapeFunction, SupportError, Supports};
use rayon::prelude::*;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// The supports of every point, for the current positions and domains.
    /// On the rayon pool for a large set ([`Simulation::set_pool_min_points`]):
    /// each chunk of [`CHUNK`] points into a support store of its own, then
    /// the stores joined in point order (their entries copied on the pool),
    /// so the supports are the same
    /// whatever the thread count, with each chunk's node bounds
    /// (`chunk_nodes`, what the scatter cuts the slots of one field by); an error names the first point (by index)
    /// that left the grid, as on one thread.
    pub(crate) fn compute_supports(&mut self) -> Result<(), SolverError> {
        let shape = self.config.shape_function;
        let pts = &self.points;
        let grid = &self.grid;
        let push = match self.code_path {
            CodePath::Fastest => ShapeFunction::push_support::<D>,
            CodePath::Generic => ShapeFunction::push_support_generic::<D>,
        };
        let step = self.step;
        let left =
            |point: usize, cause: SupportError| SolverError::PointLeftGrid { point, step, cause };
        let n = pts.len();
        self.chunk_nodes.clear();
        if !self.on_pool() {
            self.supports.clear();
            for p in 0..n {
                push(
                    shape,
                    grid,
                    &pts.position[p],
                    &pts.domain[p],
                    &mut self.supports,
                )
                .map_err(|cause| left(p, cause))?;
            }
            return Ok(());
        }
        let chunks = n.div_ceil(CHUNK);
        self.support_chunks.resize_with(chunks, Supports::new);
        let bounds = self.support_chunks[..chunks]
            .par_iter_mut()
            .enumerate()
            .map(|(c, supports)| {
                supports.clear();
                for p in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    push(shape, grid, &pts.position[p], &pts.domain[p], supports)
                        .map_err(|cause| (p, cause))?;
                }
                // The chunk's node bounds, while its entries are in cache.
                Ok(supports
                    .entries()
                    .iter()
                    .fold((u32::MAX, 0), |(least, end), e| {
                        (least.min(e.node), end.max(e.node + 1))
                    }))
            })
            .collect::<Vec<Result<(u32, u32), (usize, SupportError)>>>();
        for r in bounds {
            match r {
                Ok(nodes) => self.chunk_nodes.push(nodes),
                Err((p, cause)) => return Err(left(p, cause)),
            }
        }
        self.supports
            .join_parts(&self.support_chunks[..chunks])
            .into_par_iter()
            .for_each(|(to, from)| to.copy_from_slice(from));
        Ok(())
    }
}
