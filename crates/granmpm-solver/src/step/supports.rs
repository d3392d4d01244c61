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
    /// whatever the thread count; an error names the first point (by index)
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
        let first_error = self.support_chunks[..chunks]
            .par_iter_mut()
            .enumerate()
            .map(|(c, supports)| {
                supports.clear();
                for p in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    push(shape, grid, &pts.position[p], &pts.domain[p], supports)
                        .map_err(|cause| (p, cause))?;
                }
                Ok(())
            })
            .collect::<Vec<Result<(), (usize, SupportError)>>>()
            .into_iter()
            .find_map(Result::err);
        if let Some((p, cause)) = first_error {
            return Err(left(p, cause));
        }
        self.supports
            .join_parts(&self.support_chunks[..chunks])
            .into_par_iter()
            .for_each(|(to, from)| to.copy_from_slice(from));
        Ok(())
    }
}
