//! Phase: grid to particle (velocity, position, velocity gradient).

use super::CHUNK;
use crate::nodal::{EntrySlots, NodalFields, NodalValues};
use crate::support_store::{with_chunks, Chunks};
use crate::Simulation;
use granmpm_constitutive::ConstitutiveModel;
use granmpm_grid::{EntryVisitor, Grid, NodeWeight, PointSupports};
use granmpm_math::{Tensor, Vector};
use rayon::prelude::*;

/// What the gather reads of the grid: each entry's slot, the slots' values
/// (with their inverse masses prepared), each slot's grid node and each
/// grid node's fixed axes.
#[derive(Clone, Copy)]
struct NodalView<'a, const D: usize> {
    slots: EntrySlots<'a>,
    values: &'a [NodalValues<D>],
    slot_node: &'a [u32],
    fixed: &'a [u8],
}

impl<'a, const D: usize> NodalView<'a, D> {
    /// The view of `nodal` for a gather, its inverse masses prepared for
    /// `threshold` (on the pool with `pool`), with the grid nodes' `fixed` axes.
    fn prepared(
        nodal: &'a mut NodalFields<D>,
        fixed: &'a [u8],
        threshold: f64,
        pool: bool,
    ) -> Self {
        nodal.prepare_inverse_mass(threshold, pool);
        let nodal = &*nodal;
        Self {
            slots: nodal.entry_slots(),
            values: &nodal.values,
            slot_node: &nodal.slot_node,
            fixed,
        }
    }

    /// Point `p`'s sums over its support: the acceleration `sum S F/m`, the
    /// velocity `sum S P/m` and, with `GRADIENT`, `L_p` ([`VelocityGradient`],
    /// finished with the velocity `point_velocity` gives it).
    ///
    /// The point is point `i` of a chunk's `store`, whose entries are
    /// numbered from `base` (`Chunks::chunk`): the loops over points go
    /// chunk by chunk.
    #[inline(always)]
    fn point<const GRADIENT: bool, S: PointSupports<D>>(
        &self,
        (base, store): (usize, &S),
        i: usize,
    ) -> (Vector<D>, Vector<D>, VelocityGradient<D>) {
        let mut sums = PointSums::<D, GRADIENT> {
            nodal: self,
            acceleration: Vector::zeros(),
            velocity: Vector::zeros(),
            gradient: VelocityGradient::new(),
        };
        store.visit_from(i, base, &mut sums);
        (sums.acceleration, sums.velocity, sums.gradient)
    }
}

/// One point's sums over its support, added to as the support is visited.
struct PointSums<'n, const D: usize, const GRADIENT: bool> {
    nodal: &'n NodalView<'n, D>,
    acceleration: Vector<D>,
    velocity: Vector<D>,
    gradient: VelocityGradient<D>,
}

impl<const D: usize, const GRADIENT: bool> EntryVisitor<D> for PointSums<'_, D, GRADIENT> {
    #[inline(always)]
    fn entry(&mut self, e: usize, w: &NodeWeight<D>) {
        let s = self.nodal.slots.of(e, w);
        let node = &self.nodal.values[s];
        let inv_m = node.inverse_mass;
        // Not NaN: the mass is above the threshold.
        if !inv_m.is_nan() {
            self.acceleration += node.force * (w.weight * inv_m);
            let v = node.momentum * inv_m;
            self.velocity += v * w.weight;
            if GRADIENT {
                self.gradient.add(&v, &w.gradient);
            }
        } else if GRADIENT {
            let fixed = self.nodal.fixed[self.nodal.slot_node[s] as usize];
            self.gradient.skip(&w.gradient, fixed);
        }
    }
}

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
        let nodal = NodalView::prepared(&mut self.nodal, &self.fixed, self.mass_threshold, pool);
        let pts = &mut self.points;
        let n = pts.len();
        let motion = Motion {
            position: &mut pts.position[..n],
            velocity: &mut pts.velocity[..n],
            gradient: &mut self.velocity_gradient[..n],
        };
        let grid = &self.grid;
        with_chunks!(self.supports, |supports| {
            if gradient {
                motion.gather::<true, _>(&nodal, &supports, grid, dt, pool);
            } else {
                motion.gather::<false, _>(&nodal, &supports, grid, dt, pool);
            }
        });
    }

    /// `L_p = sum (P_if / m_if) (x) G` from the current nodal momentum
    /// ([`VelocityGradient`]), in chunks of points as
    /// [`Simulation::gather_motion`].
    pub(super) fn gather_gradient(&mut self) {
        let pool = self.on_pool();
        let nodal = NodalView::prepared(&mut self.nodal, &self.fixed, self.mass_threshold, pool);
        let n = self.points.len();
        let velocity = &self.points.velocity[..n];
        let grad = &mut self.velocity_gradient[..n];
        with_chunks!(self.supports, |supports| {
            let body = |(c, grad): (usize, &mut [Tensor<D>])| {
                let chunk = supports.chunk(c);
                for (i, grad) in grad.iter_mut().enumerate() {
                    let (_, _, l) = nodal.point::<true, _>(chunk, i);
                    *grad = l.finish(&velocity[c * CHUNK + i]);
                }
            };
            if pool {
                grad.par_chunks_mut(CHUNK).enumerate().for_each(body);
            } else {
                grad.chunks_mut(CHUNK).enumerate().for_each(body);
            }
        });
    }
}

/// What the motion gather writes: each point's position, velocity and
/// velocity gradient.
struct Motion<'a, const D: usize> {
    position: &'a mut [Vector<D>],
    velocity: &'a mut [Vector<D>],
    gradient: &'a mut [Tensor<D>],
}

impl<const D: usize> Motion<'_, D> {
    /// [`Simulation::gather_motion`] over these points.
    fn gather<const GRADIENT: bool, S: PointSupports<D> + Sync>(
        self,
        nodal: &NodalView<'_, D>,
        supports: &Chunks<'_, D, S>,
        grid: &Grid<D>,
        dt: f64,
        pool: bool,
    ) {
        let periodic = grid.periodic().contains(&true);
        type Chunk<'a, const D: usize> = (
            usize,
            (
                (&'a mut [Vector<D>], &'a mut [Vector<D>]),
                &'a mut [Tensor<D>],
            ),
        );
        let body = |(c, ((position, velocity), grad)): Chunk<'_, D>| {
            let chunk = supports.chunk(c);
            for i in 0..position.len() {
                let (acceleration, nodal_velocity, l) = nodal.point::<GRADIENT, _>(chunk, i);
                velocity[i] += acceleration * dt;
                position[i] += nodal_velocity * dt;
                if periodic {
                    grid.wrap_position(&mut position[i]);
                }
                if GRADIENT {
                    grad[i] = l.finish(&velocity[i]);
                }
            }
        };
        let Motion {
            position,
            velocity,
            gradient,
        } = self;
        if pool {
            position
                .par_chunks_mut(CHUNK)
                .zip(velocity.par_chunks_mut(CHUNK))
                .zip(gradient.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(body);
        } else {
            position
                .chunks_mut(CHUNK)
                .zip(velocity.chunks_mut(CHUNK))
                .zip(gradient.chunks_mut(CHUNK))
                .enumerate()
                .for_each(body);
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
