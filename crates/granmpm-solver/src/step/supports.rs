//! Phase: the supports (shape function weights and gradients) of every point.

use crate::{CodePath, Simulation, SolverError};
use granmpm_constitutive::ConstitutiveModel;
use granmpm_grid::ShapeFunction;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// The supports of every point, for the current positions and domains.
    pub(crate) fn compute_supports(&mut self) -> Result<(), SolverError> {
        self.supports.clear();
        let shape = self.config.shape_function;
        let pts = &self.points;
        let push = match self.code_path {
            CodePath::Fastest => ShapeFunction::push_support::<D>,
            CodePath::Generic => ShapeFunction::push_support_generic::<D>,
        };
        for p in 0..pts.len() {
            push(
                shape,
                &self.grid,
                &pts.position[p],
                &pts.domain[p],
                &mut self.supports,
            )
            .map_err(|cause| SolverError::PointLeftGrid {
                point: p,
                step: self.step,
                cause,
            })?;
        }
        Ok(())
    }
}
