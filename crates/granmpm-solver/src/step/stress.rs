//! Phase: deformation, volume, particle domain and the constitutive update.

use crate::{Simulation, SolverError};
use granmpm_constitutive::{ConstitutiveModel, Kinematics};
use granmpm_math::Tensor;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// Steps 5 and 6: deformation gradient, volume, particle domain, then the
    /// constitutive update at `rho = m / V`; checks the point's state is finite.
    pub(super) fn update_stress(&mut self) -> Result<(), SolverError> {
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
