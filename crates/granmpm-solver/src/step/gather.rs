//! Phase: grid to particle (velocity, position, velocity gradient).

use super::CHUNK;
use crate::Simulation;
use granmpm_constitutive::ConstitutiveModel;
use granmpm_math::{Tensor, Vector};
use rayon::prelude::*;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// Step 4: `v_p += sum S F/m dt`, `x_p += sum S P/m dt` (brought back
    /// into the grid across a periodic seam), and with
    /// `gradient` also `L_p = sum (P/m) (x) G`, over the nodes with `m_if`
    /// above the threshold ([`VelocityGradient`]). In chunks of points, on
    /// the rayon pool for a large set ([`Simulation::set_pool_min_points`]);
    /// each point reads the grid and writes only its own values, so the bits
    /// do not depend on the threads. `1/m` is taken once per slot
    /// (`NodalFields::prepare_inverse_mass`), the same
    /// number each point would take.
    pub(super) fn gather_motion(&mut self, gradient: bool) {
        let pool = self.on_pool();
        let dt = self.config.dt;
        let threshold = self.mass_threshold;
        let supports = &self.supports;
        self.nodal.prepare_inverse_mass(threshold, pool);
        let slots = self.nodal.entry_slots();
        let values = &self.nodal.values;
        let (slot_node, fixed) = (&self.nodal.slot_node, &self.fixed);
        let pts = &mut self.points;
        let n = pts.len();
        let (position, velocity) = (&mut pts.position[..n], &mut pts.velocity[..n]);
        let grad = &mut self.velocity_gradient[..n];
        let (grid, periodic) = (&self.grid, self.grid.periodic().contains(&true));
        type Chunk<'a, const D: usize> = (
            usize,
            (
                (&'a mut [Vector<D>], &'a mut [Vector<D>]),
                &'a mut [Tensor<D>],
            ),
        );
        let body = |(c, ((position, velocity), grad)): Chunk<'_, D>| {
            let (base, store) = supports.chunk_parts(c);
            for i in 0..position.len() {
                let range = store.range(i);
                let lo = base + range.start;
                let entries = &store.entries()[range];
                let mut acceleration = Vector::<D>::zeros();
                let mut nodal_velocity = Vector::<D>::zeros();
                let mut l = VelocityGradient::new();
                for (e, w) in (lo..).zip(entries) {
                    let s = slots.of(e, w);
                    let node = &values[s];
                    let inv_m = node.inverse_mass;
                    // Not NaN: the mass is above the threshold.
                    if !inv_m.is_nan() {
                        acceleration += node.force * (w.weight * inv_m);
                        let v = node.momentum * inv_m;
                        nodal_velocity += v * w.weight;
                        if gradient {
                            l.add(&v, &w.gradient);
                        }
                    } else if gradient {
                        l.skip(&w.gradient, fixed[slot_node[s] as usize]);
                    }
                }
                velocity[i] += acceleration * dt;
                position[i] += nodal_velocity * dt;
                if periodic {
                    grid.wrap_position(&mut position[i]);
                }
                if gradient {
                    grad[i] = l.finish(&velocity[i]);
                }
            }
        };
        if pool {
            position
                .par_chunks_mut(CHUNK)
                .zip(velocity.par_chunks_mut(CHUNK))
                .zip(grad.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(body);
        } else {
            position
                .chunks_mut(CHUNK)
                .zip(velocity.chunks_mut(CHUNK))
                .zip(grad.chunks_mut(CHUNK))
                .enumerate()
                .for_each(body);
        }
    }

    /// `L_p = sum (P_if / m_if) (x) G` from the current nodal momentum
    /// ([`VelocityGradient`]), in chunks of points as
    /// [`Simulation::gather_motion`].
    pub(super) fn gather_gradient(&mut self) {
        let pool = self.on_pool();
        let threshold = self.mass_threshold;
        let supports = &self.supports;
        self.nodal.prepare_inverse_mass(threshold, pool);
        let slots = self.nodal.entry_slots();
        let values = &self.nodal.values;
        let (slot_node, fixed) = (&self.nodal.slot_node, &self.fixed);
        let n = self.points.len();
        let velocity = &self.points.velocity[..n];
        let grad = &mut self.velocity_gradient[..n];
        let body = |(c, grad): (usize, &mut [Tensor<D>])| {
            let (base, store) = supports.chunk_parts(c);
            for (i, grad) in grad.iter_mut().enumerate() {
                let p = c * CHUNK + i;
                let range = store.range(i);
                let lo = base + range.start;
                let entries = &store.entries()[range];
                let mut l = VelocityGradient::new();
                for (e, w) in (lo..).zip(entries) {
                    let s = slots.of(e, w);
                    let node = &values[s];
                    let inv_m = node.inverse_mass;
                    if !inv_m.is_nan() {
                        l.add(&(node.momentum * inv_m), &w.gradient);
                    } else {
                        l.skip(&w.gradient, fixed[slot_node[s] as usize]);
                    }
                }
                *grad = l.finish(&velocity[p]);
            }
        };
        if pool {
            grad.par_chunks_mut(CHUNK).enumerate().for_each(body);
        } else {
            grad.chunks_mut(CHUNK).enumerate().for_each(body);
        }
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
