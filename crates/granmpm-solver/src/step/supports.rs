//! Phase: the supports (shape function weights and gradients) of every point.

use super::CHUNK;
use crate::{CodePath, Simulation, SolverError};
use granmpm_constitutive::ConstitutiveModel;
use granmpm_grid::{ShapeFunction, SupportError, Supports};
use rayon::prelude::*;

/// Chunks per thread in a wave of the support phase on the pool: enough to
/// balance the threads, few enough that the wave's stores stay in cache.
const CHUNKS_PER_THREAD: usize = 8;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// The supports of every point, for the current positions and domains.
    /// On the rayon pool for a large set ([`Simulation::set_pool_min_points`]):
    /// in waves of a few chunks of [`CHUNK`] points per thread, each chunk
    /// into a store of its own (reused by the next wave, so it stays in
    /// cache and the supports are not held twice), the wave's stores then
    /// appended in point order (copied on the pool), so the supports are
    /// the same whatever the thread count; with each chunk's node bounds
    /// (`chunk_nodes`, what the scatter cuts the slots of one field by). An
    /// error names the first point (by index) that left the grid, as on one
    /// thread.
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
        let support_bound = self.support_bound;
        let wave = (rayon::current_num_threads() * CHUNKS_PER_THREAD).min(chunks);
        self.support_chunks.resize_with(wave, Supports::new);
        let mut join = self.supports.join();
        for first in (0..chunks).step_by(wave) {
            let stores = &mut self.support_chunks[..wave.min(chunks - first)];
            let bounds = stores
                .par_iter_mut()
                .enumerate()
                .map(|(i, supports)| {
                    let c = first + i;
                    supports.clear();
                    let points = c * CHUNK..((c + 1) * CHUNK).min(n);
                    supports.reserve(points.len(), points.len() * support_bound);
                    for p in points {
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
            join.append(stores)
                .into_par_iter()
                .for_each(|(to, from)| to.copy_from_slice(from));
        }
        Ok(())
    }
}
