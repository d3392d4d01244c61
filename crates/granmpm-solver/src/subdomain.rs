//! A simulation as one process's part of a run split over processes: its
//! points swapped for the ones it holds this step (its own and its
//! neighbours' copies), the whole run's largest point mass, and velocity
//! fields resolved over every process. What the step does is unchanged.

use crate::{MaterialPoints, Simulation, SolverError, Transfer};
use granmpm_constitutive::ConstitutiveModel;
use granmpm_math::{Tensor, Vector};

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// Swap the material points for `points` (a store keeping as many
    /// internal variables per point as the materials' models name, carrying
    /// affine velocities under APIC and none under FLIP), as they are mid-run, and return the old ones.
    /// What the step derives per point (critical volumes, domains of
    /// interaction's sizes) is derived anew; the grid, the boundary, the
    /// step count and the nodal-mass threshold are kept. Stepping the result
    /// gives the same bits as a simulation made from a state with these
    /// points ([`Simulation::from_state`]), without the set-up's checks of
    /// the time step.
    pub fn replace_points(
        &mut self,
        points: MaterialPoints<D>,
    ) -> Result<MaterialPoints<D>, SolverError> {
        points.check_consistent()?;
        let n = points.len();
        let needs = self.internal_counts.iter().copied().max().unwrap_or(0);
        if n > 0 && points.internal_width < needs {
            let material = self.internal_counts.iter().position(|&c| c == needs);
            return Err(SolverError::TooFewInternal {
                width: points.internal_width,
                material: material.unwrap_or(0),
                needs,
            });
        }
        let apic = self.config.transfer == Transfer::Apic;
        if n > 0 && apic == points.affine.is_empty() {
            return Err(SolverError::MismatchedPoints(
                "they carry affine velocities exactly when the transfer is APIC",
            ));
        }
        let mut critical_volume = Vec::new();
        for p in 0..n {
            let model = crate::simulation::material_of(&self.materials, &points, p)?;
            if self.config.velocity_fields {
                let material = points.material[p] as usize;
                let rho_c = model
                    .critical_density()
                    .ok_or(SolverError::NoCriticalDensity { material })?;
                critical_volume.push(points.mass[p] / rho_c);
            }
        }
        let mut points = points;
        for x in &mut points.position {
            self.grid.wrap_position(x);
        }
        self.fields.reset_points(
            critical_volume,
            &points.initial_domain,
            self.config.shape_function,
        );
        self.velocity_gradient.clear();
        crate::memory::try_resize(
            &mut self.velocity_gradient,
            n,
            Tensor::zeros(),
            "material points' velocity gradients",
        )?;
        self.grid_velocity.clear();
        crate::memory::try_room(
            &mut self.grid_velocity,
            n,
            "material points' grid velocities",
        )?;
        self.grid_velocity.extend_from_slice(&points.velocity);
        let old = std::mem::replace(&mut self.points, points);
        self.supports_current = false;
        self.bound_supports();
        Ok(old)
    }

    /// Ignore nodal masses below 1e-12 of `mass` in the gather, as a run
    /// whose largest point mass is `mass` does (a simulation sets it from
    /// its own points; a process holding part of a run takes the whole
    /// run's). Refused unless finite and >= 0.
    pub fn set_largest_point_mass(&mut self, mass: f64) -> Result<(), SolverError> {
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(SolverError::BadPoint {
                point: 0,
                field: "largest mass",
                requirement: "finite and >= 0",
                value: mass,
            });
        }
        self.mass_threshold = 1e-12 * mass;
        Ok(())
    }

    /// The velocity fields the next step would assign from the points as
    /// they are (after their supports, which find a point off the grid, and
    /// which the next step then keeps): one label per point, `0..count`.
    pub fn assign_velocity_fields(&mut self) -> Result<&[u32], SolverError> {
        self.fields.given = false;
        self.supports_current = false;
        self.run_phase(crate::step::Phase::Supports)?;
        self.run_phase(crate::step::Phase::Fields)?;
        // The next step's supports are these (until the points change).
        self.supports_current = true;
        Ok(&self.points.field)
    }

    /// Take `labels` (one per point, `0..count` with every label in use
    /// up to the largest) as the next step's velocity fields instead of
    /// assigning them: those of a run split over processes, resolved over
    /// all of them. Refused if their number differs from the points' or a
    /// label is not below the points' count.
    pub fn set_next_field_labels(&mut self, labels: &[u32]) -> Result<(), SolverError> {
        let n = self.points.len();
        if labels.len() != n {
            return Err(SolverError::BadFieldLabels {
                what: "one per point is needed",
                points: n,
            });
        }
        let largest = labels.iter().copied().max();
        if largest.is_some_and(|l| l as usize >= n) {
            return Err(SolverError::BadFieldLabels {
                what: "every label must be below the number of points",
                points: n,
            });
        }
        self.points.field.clear();
        self.points.field.extend_from_slice(labels);
        self.fields.count = largest.map_or(0, |l| l as usize + 1);
        self.fields.given = true;
        Ok(())
    }

    /// Take `velocities` as the velocity each point moved with over the
    /// last step ([`Simulation::grid_velocity`]): what a run split over
    /// processes computed for points it has moved between stores, to write
    /// them. Refused unless one per point.
    pub fn set_grid_velocities(&mut self, velocities: &[Vector<D>]) -> Result<(), SolverError> {
        if velocities.len() != self.points.len() {
            return Err(SolverError::InconsistentPoints {
                array: "grid velocities",
                len: velocities.len(),
                points: self.points.len(),
            });
        }
        self.grid_velocity.clear();
        self.grid_velocity.extend_from_slice(velocities);
        Ok(())
    }

    /// Take `velocity` as the velocity point `p` moved with over the last
    /// step ([`Self::set_grid_velocities`] for one point); no such point is
    /// [`SolverError::NoSuchPoint`].
    pub fn set_grid_velocity(&mut self, p: usize, velocity: Vector<D>) -> Result<(), SolverError> {
        let count = self.points.len();
        let slot = self
            .grid_velocity
            .get_mut(p)
            .ok_or(SolverError::NoSuchPoint { point: p, count })?;
        *slot = velocity;
        Ok(())
    }
}
