//! Phase: deformation, volume, particle domain and the constitutive update.

use super::CHUNK;
use crate::{Simulation, SolverError};
use granmpm_constitutive::{ConstitutiveModel, Kinematics, MaterialState};
use granmpm_math::Tensor;
use rayon::prelude::*;

/// What stopped the update of a point.
enum Failure {
    NonFinite,
    Inverted(f64),
}

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// Steps 5 and 6: deformation gradient, volume, particle domain, then the
    /// constitutive update at `rho = m / V`; checks the point's state is
    /// finite. In chunks of points, on the rayon pool for a large set
    /// ([`Simulation::set_pool_min_points`]; each point's update is its own,
    /// so the bits do not depend on the threads); a failure names the first
    /// failing point in storage order.
    pub(super) fn update_stress(&mut self) -> Result<(), SolverError> {
        let pool = self.on_pool();
        let dt = self.config.dt;
        let shape = self.config.shape_function;
        let follows = shape.domain_follows_deformation();
        let step = self.step;
        let materials = &self.materials;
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
        type Chunk<'a, const D: usize> = (
            usize,
            (
                ((&'a mut [Tensor<D>], &'a mut [f64]), &'a mut [Tensor<D>]),
                &'a mut [MaterialState<D>],
            ),
        );
        let body = |(c, (((f_all, volume_all), domain), state)): Chunk<'_, D>| {
            for i in 0..f_all.len() {
                let p = c * CHUNK + i;
                let l = grad[p];
                let f = (Tensor::identity() + l * dt) * f_all[i];
                f_all[i] = f;
                let volume = v0[p] * f.determinant();
                volume_all[i] = volume;
                if follows {
                    domain[i] = shape.deformed_domain(&domain0[p], &f);
                }
                let kinematics = Kinematics {
                    velocity_gradient: l,
                    deformation_gradient: f,
                    dt,
                    density: mass[p] / volume,
                };
                materials[material[p] as usize].update(&kinematics, &mut state[i]);
                // One test on a sum catches any NaN or infinity (they
                // propagate through it); only then find which quantity.
                let sum = position[p].0.iter().sum::<f64>()
                    + velocity[p].0.iter().sum::<f64>()
                    + state[i].stress.0.iter().flatten().sum::<f64>()
                    + state[i].stress_zz;
                if !(sum.is_finite() && volume.is_finite()) {
                    return Some((p, Failure::NonFinite));
                }
                if volume <= 0.0 {
                    return Some((p, Failure::Inverted(volume)));
                }
            }
            None
        };
        let failure = if pool {
            f_all
                .par_chunks_mut(CHUNK)
                .zip(volume_all.par_chunks_mut(CHUNK))
                .zip(domain.par_chunks_mut(CHUNK))
                .zip(state.par_chunks_mut(CHUNK))
                .enumerate()
                .filter_map(body)
                .min_by_key(|(p, _)| *p)
        } else {
            f_all
                .chunks_mut(CHUNK)
                .zip(volume_all.chunks_mut(CHUNK))
                .zip(domain.chunks_mut(CHUNK))
                .zip(state.chunks_mut(CHUNK))
                .enumerate()
                .find_map(body)
        };
        match failure {
            None => Ok(()),
            Some((point, Failure::NonFinite)) => Err(SolverError::NonFinite {
                point,
                step,
                quantity: self.points.first_non_finite(point),
            }),
            Some((point, Failure::Inverted(volume))) => Err(SolverError::InvertedVolume {
                point,
                step,
                volume,
            }),
        }
    }

    /// USF ends with the motion update: check it is finite.
    pub(super) fn check_motion(&self) -> Result<(), SolverError> {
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
