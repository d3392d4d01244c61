//! Phase: velocity fields from the domains of interaction.

use crate::{Simulation, SolverError};
use granmpm_connectivity::{scaled_half_lengths, Bounds, DomainOfInteraction};
use granmpm_constitutive::ConstitutiveModel;
use granmpm_grid::ShapeFunction;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// Step 1: velocity fields from the domains of interaction, or one field.
    /// Called after the supports succeeded, so positions are finite.
    pub(crate) fn assign_fields(&mut self) -> Result<(), SolverError> {
        let n = self.points.len();
        if !self.config.velocity_fields {
            self.points.field.clear();
            self.points.field.resize(n, 0);
            self.field_count = usize::from(n > 0);
            return Ok(());
        }
        // On the pool, the proof that the last fields hold (the whole cost
        // of a step whose fields do not change) runs in ranges of points; it
        // is exact, so the fields are those of the pass in storage order.
        let pool = self.on_pool();
        self.assigner.set_pool(pool);
        let pts = &self.points;
        let on_error = |cause| SolverError::Connectivity {
            step: self.step,
            cause,
        };
        let count = match self.config.shape_function {
            // The initial particle domain: the domain of interaction keeps its size.
            ShapeFunction::Mpm | ShapeFunction::Ugimp => {
                let (x, l) = (&self.points.position, &self.fixed_interaction);
                self.assigner.assign_boxes_with(
                    n,
                    |p| Bounds {
                        lower: x[p] - l[p],
                        upper: x[p] + l[p],
                    },
                    &mut self.points.field,
                )
            }
            // The current box, half-lengths r0_i F_ii.
            ShapeFunction::Cpgimp => {
                let (x, domain, side) = (
                    &self.points.position,
                    &self.points.domain,
                    &self.critical_half_side,
                );
                self.assigner.assign_boxes_with(
                    n,
                    |p| {
                        let l = scaled_half_lengths(domain[p].diagonal(), side[p]);
                        Bounds {
                            lower: x[p] - l,
                            upper: x[p] + l,
                        }
                    },
                    &mut self.points.field,
                )
            }
            // The current parallelepiped, half-axes F R0.
            ShapeFunction::Cpdi => {
                self.domains.clear();
                self.domains.extend((0..n).map(|p| {
                    DomainOfInteraction::scaled_parallelepiped(
                        pts.position[p],
                        pts.domain[p],
                        self.critical_volume[p],
                    )
                }));
                self.assigner.assign(&self.domains, &mut self.points.field)
            }
        };
        self.field_count = count.map_err(on_error)?;
        Ok(())
    }
}
