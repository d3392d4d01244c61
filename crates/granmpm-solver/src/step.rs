//! The explicit step: USL (the reference), USF and MUSL.

use crate::{CodePath, Simulation, SolverError, UpdateScheme};
use granmpm_connectivity::{scaled_half_lengths, Bounds, DomainOfInteraction};
use granmpm_constitutive::{ConstitutiveModel, Kinematics};
use granmpm_grid::ShapeFunction;
use granmpm_math::{Tensor, Vector};
use std::time::Instant;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// Take one step with the configured [`UpdateScheme`].
    ///
    /// The supports, the velocity fields and the slots are made before any
    /// state changes (supports first: they do not depend on the fields), so
    /// an error there (a point leaving the grid) leaves the simulation as it was. A non-finite state found after the update is
    /// reported naming the point and the step.
    pub fn step(&mut self) -> Result<(), SolverError> {
        let t0 = Instant::now();
        self.compute_supports()?;
        let t1 = Instant::now();
        self.assign_fields()?;
        let t2 = Instant::now();
        self.nodal.build(
            self.grid.node_count(),
            &self.supports,
            &self.points.field,
            self.field_count,
        );
        self.timings.supports += t1 - t0;
        self.timings.fields += t2 - t1;
        match self.config.scheme {
            UpdateScheme::Usl => {
                self.scatter::<true, true, true>();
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
                self.scatter::<true, true, false>();
                self.fix_momentum();
                let t3 = Instant::now();
                self.gather_gradient();
                self.update_stress()?;
                let t4 = Instant::now();
                self.scatter::<false, false, true>();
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
                self.scatter::<true, true, true>();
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
        tracing::trace!(
            step = self.step,
            fields = self.field_count,
            slots = self.nodal.slot_count(),
            "step"
        );
        self.step += 1;
        Ok(())
    }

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

    /// Step 2, the scatter to the slots of each point's support, with what
    /// the flags ask for: `m_if += S m_p` (`MASS`), `P_if += S m_p v_p`
    /// (`MOMENTUM`), `F_if += -V_p sigma_p G + S m_p (g + b_p)` (`FORCE`).
    /// USL scatters all three; USF the mass and momentum, then the forces
    /// after the stress update; MUSL re-projects the momentum alone.
    fn scatter<const MASS: bool, const MOMENTUM: bool, const FORCE: bool>(&mut self) {
        let pts = &self.points;
        let n = pts.len();
        let (mass, velocity, volume, state) = (
            &pts.mass[..n],
            &pts.velocity[..n],
            &pts.volume[..n],
            &pts.state[..n],
        );
        let body = &pts.body_acceleration[..n];
        let (offsets, entries) = (self.supports.offsets(), self.supports.entries());
        let slots = &self.nodal.entry_slot[..entries.len()];
        let values = &mut self.nodal.values;
        let g = self.config.gravity;
        for p in 0..n {
            let (lo, hi) = (offsets[p], offsets[p + 1]);
            let m = mass[p];
            let mv = velocity[p] * m;
            let vs = state[p].stress * volume[p];
            let mg = (g + body[p]) * m;
            for (w, &s) in entries[lo..hi].iter().zip(&slots[lo..hi]) {
                let node = &mut values[s as usize];
                if MASS {
                    node.mass += w.weight * m;
                }
                if MOMENTUM {
                    node.momentum += mv * w.weight;
                }
                if FORCE {
                    node.force += mg * w.weight - vs.mul_vector(&w.gradient);
                }
            }
        }
    }

    /// MUSL: `P_if = sum S m_p v_p` from the updated point velocities.
    fn rescatter_momentum(&mut self) {
        self.nodal
            .values
            .iter_mut()
            .for_each(|v| v.momentum = Vector::zeros());
        self.scatter::<false, true, false>();
    }

    /// Step 3: local damping if asked (`F_if -= alpha |F_if| sign(v_if)`, per
    /// axis, with `v_if = P_if / m_if` before the update), `P_if += F_if dt`,
    /// then `P_if = F_if = 0` along fixed axes, then the walls' contact.
    fn integrate_nodes(&mut self) {
        let dt = self.config.dt;
        let alpha = self.config.local_damping;
        if alpha > 0.0 {
            let threshold = self.mass_threshold;
            for v in &mut self.nodal.values {
                if v.mass > threshold {
                    for k in 0..D {
                        let direction = v.momentum[k];
                        if direction != 0.0 {
                            v.force[k] -= alpha * v.force[k].abs() * direction.signum();
                        }
                    }
                }
            }
        }
        for v in &mut self.nodal.values {
            v.momentum += v.force * dt;
        }
        self.apply_fixed(true);
        self.apply_walls(true);
    }

    /// `P_if = 0` (and with `force`, `F_if = 0`) along the fixed axes of every slot.
    fn apply_fixed(&mut self, force: bool) {
        if !self.has_fixed {
            return;
        }
        let nodal = &mut self.nodal;
        for (v, &node) in nodal.values.iter_mut().zip(&nodal.slot_node) {
            let mask = self.fixed[node as usize];
            for k in 0..D {
                if mask >> k & 1 == 1 {
                    v.momentum[k] = 0.0;
                    if force {
                        v.force[k] = 0.0;
                    }
                }
            }
        }
    }

    /// `P_if = 0` along fixed axes (before a gradient is taken in USF and MUSL).
    fn fix_momentum(&mut self) {
        self.apply_fixed(false);
        self.apply_walls(false);
    }

    /// Step 4: `v_p += sum S F/m dt`, `x_p += sum S P/m dt` (brought back
    /// into the grid across a periodic seam), and with
    /// `gradient` also `L_p = sum (P/m) (x) G`, over the nodes with `m_if`
    /// above the threshold ([`VelocityGradient`]).
    fn gather_motion(&mut self, gradient: bool) {
        let dt = self.config.dt;
        let threshold = self.mass_threshold;
        let (offsets, entries) = (self.supports.offsets(), self.supports.entries());
        let slots = &self.nodal.entry_slot[..entries.len()];
        let values = &self.nodal.values;
        let (slot_node, fixed) = (&self.nodal.slot_node, &self.fixed);
        let pts = &mut self.points;
        let n = pts.len();
        let (position, velocity) = (&mut pts.position[..n], &mut pts.velocity[..n]);
        let grad = &mut self.velocity_gradient[..n];
        let (grid, periodic) = (&self.grid, self.grid.periodic().contains(&true));
        for p in 0..n {
            let (lo, hi) = (offsets[p], offsets[p + 1]);
            let mut acceleration = Vector::<D>::zeros();
            let mut nodal_velocity = Vector::<D>::zeros();
            let mut l = VelocityGradient::new();
            for (w, &s) in entries[lo..hi].iter().zip(&slots[lo..hi]) {
                let node = &values[s as usize];
                if node.mass > threshold {
                    let inv_m = 1.0 / node.mass;
                    acceleration += node.force * (w.weight * inv_m);
                    let v = node.momentum * inv_m;
                    nodal_velocity += v * w.weight;
                    if gradient {
                        l.add(&v, &w.gradient);
                    }
                } else if gradient {
                    l.skip(&w.gradient, fixed[slot_node[s as usize] as usize]);
                }
            }
            velocity[p] += acceleration * dt;
            position[p] += nodal_velocity * dt;
            if periodic {
                grid.wrap_position(&mut position[p]);
            }
            if gradient {
                grad[p] = l.finish(&velocity[p]);
            }
        }
    }

    /// `L_p = sum (P_if / m_if) (x) G` from the current nodal momentum
    /// ([`VelocityGradient`]).
    fn gather_gradient(&mut self) {
        let threshold = self.mass_threshold;
        let (offsets, entries) = (self.supports.offsets(), self.supports.entries());
        let slots = &self.nodal.entry_slot[..entries.len()];
        let values = &self.nodal.values;
        let (slot_node, fixed) = (&self.nodal.slot_node, &self.fixed);
        let n = self.points.len();
        let velocity = &self.points.velocity[..n];
        let grad = &mut self.velocity_gradient[..n];
        for p in 0..n {
            let (lo, hi) = (offsets[p], offsets[p + 1]);
            let mut l = VelocityGradient::new();
            for (w, &s) in entries[lo..hi].iter().zip(&slots[lo..hi]) {
                let node = &values[s as usize];
                if node.mass > threshold {
                    l.add(&(node.momentum * (1.0 / node.mass)), &w.gradient);
                } else {
                    l.skip(&w.gradient, fixed[slot_node[s as usize] as usize]);
                }
            }
            grad[p] = l.finish(&velocity[p]);
        }
    }

    /// Steps 5 and 6: deformation gradient, volume, particle domain, then the
    /// constitutive update at `rho = m / V`; checks the point's state is finite.
    fn update_stress(&mut self) -> Result<(), SolverError> {
        let dt = self.config.dt;
        let shape = self.config.shape_function;
        let follows = shape.domain_follows_deformation();
        let step = self.step;
        let pts = &mut self.points;
        let n = pts.len();
        let grad = &self.velocity_gradient[..n];
        let (f_all, v0, volume_all) = (
            &mut pts.deformation_gradient[..n],
            &pts.initial_volume[..n],
            &mut pts.volume[..n],
        );
        let (domain, domain0) = (&mut pts.domain[..n], &pts.initial_domain[..n]);
        let (mass, material, state) = (&pts.mass[..n], &pts.material[..n], &mut pts.state[..n]);
        let (position, velocity) = (&pts.position[..n], &pts.velocity[..n]);
        for p in 0..n {
            let l = grad[p];
            let f = (Tensor::identity() + l * dt) * f_all[p];
            f_all[p] = f;
            let volume = v0[p] * f.determinant();
            volume_all[p] = volume;
            if follows {
                domain[p] = shape.deformed_domain(&domain0[p], &f);
            }
            let kinematics = Kinematics {
                velocity_gradient: l,
                deformation_gradient: f,
                dt,
                density: mass[p] / volume,
            };
            self.materials[material[p] as usize].update(&kinematics, &mut state[p]);
            // One test on a sum catches any NaN or infinity (they propagate
            // through it); only then find which quantity it was.
            let sum = position[p].0.iter().sum::<f64>()
                + velocity[p].0.iter().sum::<f64>()
                + state[p].stress.0.iter().flatten().sum::<f64>()
                + state[p].stress_zz;
            if !(sum.is_finite() && volume.is_finite()) {
                return Err(SolverError::NonFinite {
                    point: p,
                    step,
                    quantity: pts.first_non_finite(p),
                });
            }
            if volume <= 0.0 {
                return Err(SolverError::InvertedVolume {
                    point: p,
                    step,
                    volume,
                });
            }
        }
        Ok(())
    }

    /// USF ends with the motion update: check it is finite.
    fn check_motion(&self) -> Result<(), SolverError> {
        let pts = &self.points;
        for p in 0..pts.len() {
            let sum = pts.position[p].0.iter().sum::<f64>() + pts.velocity[p].0.iter().sum::<f64>();
            if !sum.is_finite() {
                return Err(SolverError::NonFinite {
                    point: p,
                    step: self.step,
                    quantity: pts.first_non_finite(p),
                });
            }
        }
        Ok(())
    }
}

/// The velocity gradient `L_p = sum_i v_i (x) G_ip` of one point, as it is
/// gathered.
///
/// A node whose mass is below the threshold has no velocity to speak of: it
/// is skipped, and its velocity is taken to be the point's own, `v_p`, but
/// zero along the node's fixed axes (which the boundary condition sets,
/// whatever the mass). The gradients skipped then still sum with the others
/// to zero, and a uniform motion gives no velocity gradient. (Leaving such a
/// node out altogether would add `-v_p (x) G_skipped`: a point that sits on
/// a grid line, whose weight at the node across the line is ~1e-14, would
/// see a gradient of order `|v| / h` in a rigid translation.)
struct VelocityGradient<const D: usize> {
    l: Tensor<D>,
    /// Per velocity component `a`: the sum of the skipped gradients at nodes
    /// free along `a`.
    skipped: Option<[Vector<D>; D]>,
}

impl<const D: usize> VelocityGradient<D> {
    #[inline(always)]
    fn new() -> Self {
        Self {
            l: Tensor::zeros(),
            skipped: None,
        }
    }

    #[inline(always)]
    fn add(&mut self, v: &Vector<D>, gradient: &Vector<D>) {
        self.l += Tensor::outer(v, gradient);
    }

    /// A node below the mass threshold, with its fixed-axes mask.
    #[inline(always)]
    fn skip(&mut self, gradient: &Vector<D>, fixed: u8) {
        let sums = self.skipped.get_or_insert([Vector::zeros(); D]);
        for (a, sum) in sums.iter_mut().enumerate() {
            if fixed >> a & 1 == 0 {
                *sum += *gradient;
            }
        }
    }

    #[inline(always)]
    fn finish(mut self, point_velocity: &Vector<D>) -> Tensor<D> {
        if let Some(sums) = self.skipped {
            for (a, sum) in sums.iter().enumerate() {
                for b in 0..D {
                    self.l[(a, b)] += point_velocity[a] * sum[b];
                }
            }
        }
        self.l
    }
}
