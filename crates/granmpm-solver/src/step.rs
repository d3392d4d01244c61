//! The explicit step: USL (the reference), USF and MUSL.

use crate::{Simulation, SolverError, UpdateScheme};
use granmpm_connectivity::DomainOfInteraction;
use granmpm_constitutive::{ConstitutiveModel, Kinematics};
use granmpm_grid::ShapeFunction;
use granmpm_math::{Tensor, Vector};
use std::time::Instant;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// Take one step with the configured [`UpdateScheme`].
    ///
    /// The fields, the supports and the slots are made before any state
    /// changes, so an error there (a point leaving the grid) leaves the
    /// simulation as it was. A non-finite state found after the update is
    /// reported naming the point and the step.
    pub fn step(&mut self) -> Result<(), SolverError> {
        let t0 = Instant::now();
        self.assign_fields()?;
        let t1 = Instant::now();
        self.compute_supports()?;
        let t2 = Instant::now();
        self.nodal.build(self.grid.node_count(), &self.supports, &self.points.field, self.field_count);
        self.timings.fields += t1 - t0;
        self.timings.supports += t2 - t1;
        match self.config.scheme {
            UpdateScheme::Usl => {
                self.scatter(true);
                let t3 = Instant::now();
                self.integrate_nodes();
                let t4 = Instant::now();
                self.gather_motion(true);
                self.update_stress()?;
                self.timings.scatter += t3 - t2;
                self.timings.grid += t4 - t3;
                self.timings.gather += t4.elapsed();
            }
            UpdateScheme::Usf => {
                self.scatter(false);
                self.fix_momentum();
                let t3 = Instant::now();
                self.gather_gradient();
                self.update_stress()?;
                let t4 = Instant::now();
                self.scatter_forces();
                let t5 = Instant::now();
                self.integrate_nodes();
                let t6 = Instant::now();
                self.gather_motion(false);
                self.check_motion()?;
                self.timings.scatter += (t3 - t2) + (t5 - t4);
                self.timings.grid += t6 - t5;
                self.timings.gather += (t4 - t3) + t6.elapsed();
            }
            UpdateScheme::Musl => {
                self.scatter(true);
                let t3 = Instant::now();
                self.integrate_nodes();
                let t4 = Instant::now();
                self.gather_motion(false);
                // Re-project the updated point momenta, then take the gradient.
                self.rescatter_momentum();
                self.fix_momentum();
                self.gather_gradient();
                self.update_stress()?;
                self.timings.scatter += t3 - t2;
                self.timings.grid += t4 - t3;
                self.timings.gather += t4.elapsed();
            }
        }
        tracing::trace!(step = self.step, fields = self.field_count, slots = self.nodal.slot_count(), "step");
        self.step += 1;
        Ok(())
    }

    /// Step 1: velocity fields from the domains of interaction, or one field.
    fn assign_fields(&mut self) -> Result<(), SolverError> {
        let n = self.points.len();
        if !self.config.velocity_fields {
            self.points.field.clear();
            self.points.field.resize(n, 0);
            self.field_count = usize::from(n > 0);
            return Ok(());
        }
        let follows = self.config.shape_function.domain_follows_deformation();
        let pts = &self.points;
        self.domains.clear();
        self.domains.extend((0..n).map(|p| {
            let domain = if follows { &pts.domain[p] } else { &pts.initial_domain[p] };
            DomainOfInteraction::from_particle_domain(pts.position[p], domain.diagonal(), self.critical_volume[p])
        }));
        self.field_count = self
            .assigner
            .assign(&self.domains, &mut self.points.field)
            .map_err(|source| SolverError::Connectivity { step: self.step, source })?;
        Ok(())
    }

    /// The supports of every point, for the current positions and domains.
    pub(crate) fn compute_supports(&mut self) -> Result<(), SolverError> {
        self.supports.clear();
        let shape = self.config.shape_function;
        let pts = &self.points;
        for p in 0..pts.len() {
            shape
                .push_support(&self.grid, &pts.position[p], &pts.domain[p], &mut self.supports)
                .map_err(|source| SolverError::PointLeftGrid { point: p, step: self.step, source })?;
        }
        Ok(())
    }

    /// Step 2: `m_if += S m_p`, `P_if += S m_p v_p`, and with `forces`
    /// `F_if += -V_p sigma_p G + S m_p g`.
    fn scatter(&mut self, forces: bool) {
        let pts = &self.points;
        let entries = self.supports.entries();
        let nodal = &mut self.nodal;
        let g = self.config.gravity;
        for p in 0..pts.len() {
            let m = pts.mass[p];
            let mv = pts.velocity[p] * m;
            let vs = pts.state[p].stress * pts.volume[p];
            let mg = g * m;
            for e in self.supports.range(p) {
                let w = &entries[e];
                let s = nodal.entry_slot[e] as usize;
                nodal.mass[s] += w.weight * m;
                nodal.momentum[s] += mv * w.weight;
                if forces {
                    nodal.force[s] += mg * w.weight - vs.mul_vector(&w.gradient);
                }
            }
        }
    }

    /// USF: the forces, with the stresses and volumes just updated.
    fn scatter_forces(&mut self) {
        let pts = &self.points;
        let entries = self.supports.entries();
        let nodal = &mut self.nodal;
        let g = self.config.gravity;
        for p in 0..pts.len() {
            let vs = pts.state[p].stress * pts.volume[p];
            let mg = g * pts.mass[p];
            for e in self.supports.range(p) {
                let w = &entries[e];
                let s = nodal.entry_slot[e] as usize;
                nodal.force[s] += mg * w.weight - vs.mul_vector(&w.gradient);
            }
        }
    }

    /// MUSL: `P_if = sum S m_p v_p` from the updated point velocities.
    fn rescatter_momentum(&mut self) {
        let pts = &self.points;
        let entries = self.supports.entries();
        let nodal = &mut self.nodal;
        nodal.momentum.iter_mut().for_each(|m| *m = Vector::zeros());
        for p in 0..pts.len() {
            let mv = pts.velocity[p] * pts.mass[p];
            for e in self.supports.range(p) {
                nodal.momentum[nodal.entry_slot[e] as usize] += mv * entries[e].weight;
            }
        }
    }

    /// Step 3: `P_if += F_if dt`, then `P_if = F_if = 0` along fixed axes.
    fn integrate_nodes(&mut self) {
        let dt = self.config.dt;
        let nodal = &mut self.nodal;
        for (p, f) in nodal.momentum.iter_mut().zip(&nodal.force) {
            *p += *f * dt;
        }
        if self.has_fixed {
            for s in 0..nodal.slot_node.len() {
                let mask = self.fixed[nodal.slot_node[s] as usize];
                for k in 0..D {
                    if mask >> k & 1 == 1 {
                        nodal.momentum[s][k] = 0.0;
                        nodal.force[s][k] = 0.0;
                    }
                }
            }
        }
    }

    /// `P_if = 0` along fixed axes (before a gradient is taken in USF and MUSL).
    fn fix_momentum(&mut self) {
        if !self.has_fixed {
            return;
        }
        let nodal = &mut self.nodal;
        for s in 0..nodal.slot_node.len() {
            let mask = self.fixed[nodal.slot_node[s] as usize];
            for k in 0..D {
                if mask >> k & 1 == 1 {
                    nodal.momentum[s][k] = 0.0;
                }
            }
        }
    }

    /// Step 4: `v_p += sum S F/m dt`, `x_p += sum S P/m dt`, and with
    /// `gradient` also `L_p = sum (P/m) (x) G`, over the nodes with `m_if`
    /// above the threshold.
    fn gather_motion(&mut self, gradient: bool) {
        let dt = self.config.dt;
        let threshold = self.mass_threshold;
        let entries = self.supports.entries();
        let nodal = &self.nodal;
        let pts = &mut self.points;
        for p in 0..pts.len() {
            let mut acceleration = Vector::<D>::zeros();
            let mut velocity = Vector::<D>::zeros();
            let mut l = Tensor::<D>::zeros();
            for e in self.supports.range(p) {
                let w = &entries[e];
                let s = nodal.entry_slot[e] as usize;
                let m = nodal.mass[s];
                if m > threshold {
                    let inv_m = 1.0 / m;
                    acceleration += nodal.force[s] * (w.weight * inv_m);
                    let v = nodal.momentum[s] * inv_m;
                    velocity += v * w.weight;
                    if gradient {
                        l += Tensor::outer(&v, &w.gradient);
                    }
                }
            }
            pts.velocity[p] += acceleration * dt;
            pts.position[p] += velocity * dt;
            if gradient {
                self.velocity_gradient[p] = l;
            }
        }
    }

    /// `L_p = sum (P_if / m_if) (x) G` from the current nodal momentum.
    fn gather_gradient(&mut self) {
        let threshold = self.mass_threshold;
        let entries = self.supports.entries();
        let nodal = &self.nodal;
        for p in 0..self.points.len() {
            let mut l = Tensor::<D>::zeros();
            for e in self.supports.range(p) {
                let s = nodal.entry_slot[e] as usize;
                let m = nodal.mass[s];
                if m > threshold {
                    l += Tensor::outer(&(nodal.momentum[s] * (1.0 / m)), &entries[e].gradient);
                }
            }
            self.velocity_gradient[p] = l;
        }
    }

    /// Steps 5 and 6: deformation gradient, volume, particle domain, then the
    /// constitutive update at `rho = m / V`; checks the point's state is finite.
    fn update_stress(&mut self) -> Result<(), SolverError> {
        let dt = self.config.dt;
        let shape = self.config.shape_function;
        let step = self.step;
        let pts = &mut self.points;
        for p in 0..pts.len() {
            let l = self.velocity_gradient[p];
            let f = (Tensor::identity() + l * dt) * pts.deformation_gradient[p];
            pts.deformation_gradient[p] = f;
            let volume = pts.initial_volume[p] * f.determinant();
            pts.volume[p] = volume;
            match shape {
                ShapeFunction::Mpm | ShapeFunction::Ugimp => {}
                ShapeFunction::Cpgimp => {
                    pts.domain[p] = Tensor::from_diagonal(&f.diagonal().component_mul(&pts.initial_domain[p].diagonal()))
                }
                ShapeFunction::Cpdi => pts.domain[p] = f * pts.initial_domain[p],
            }
            let kinematics = Kinematics { velocity_gradient: l, deformation_gradient: f, dt, density: pts.mass[p] / volume };
            self.materials[pts.material[p] as usize].update(&kinematics, &mut pts.state[p]);
            let bad = if !pts.position[p].is_finite() {
                Some("position")
            } else if !pts.velocity[p].is_finite() {
                Some("velocity")
            } else if !(volume.is_finite() && volume > 0.0) {
                Some("volume")
            } else if !pts.state[p].stress.is_finite() {
                Some("stress")
            } else {
                None
            };
            if let Some(quantity) = bad {
                return Err(SolverError::NonFinite { point: p, step, quantity });
            }
        }
        Ok(())
    }

    /// USF ends with the motion update: check it is finite.
    fn check_motion(&self) -> Result<(), SolverError> {
        let pts = &self.points;
        for p in 0..pts.len() {
            if !pts.position[p].is_finite() {
                return Err(SolverError::NonFinite { point: p, step: self.step, quantity: "position" });
            }
            if !pts.velocity[p].is_finite() {
                return Err(SolverError::NonFinite { point: p, step: self.step, quantity: "velocity" });
            }
        }
        Ok(())
    }
}
