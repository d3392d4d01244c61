//! Phase: deformation, volume, particle domain and the constitutive update.

use super::CHUNK;
use crate::{MaterialPoints, SolverError};
use granmpm_constitutive::{ConstitutiveModel, Kinematics, MaterialState};
use granmpm_grid::ShapeFunction;
use granmpm_math::Tensor;
use rayon::prelude::*;

/// What stopped the update of a point.
enum Failure {
    NonFinite,
    Inverted(f64),
}

/// Steps 5 and 6: from each point's velocity gradient `grad` over `dt`, its
/// deformation gradient, volume, particle domain (as `shape` evolves it),
/// then its material's update at `rho = m / V`: writes the points'
/// deformation gradients, volumes, domains, states and internal variables
/// (of each material, `internal_counts` of them), reads their masses,
/// initial volumes and domains and materials; checks each point's state is
/// finite. In chunks of points, on the rayon pool with `pool` (each point's
/// update is its own, so the bits do not depend on the threads); a failure
/// names the first failing point in storage order, at step `step`.
pub(super) fn update_stress<const D: usize, M: ConstitutiveModel<D>>(
    (materials, internal_counts): (&[M], &[usize]),
    (shape, dt, step): (ShapeFunction, f64, u64),
    grad: &[Tensor<D>],
    pts: &mut MaterialPoints<D>,
    pool: bool,
) -> Result<(), SolverError> {
    let follows = shape.domain_follows_deformation();
    let n = pts.len();
    let grad = &grad[..n];
    let (f_all, v0, volume_all) = (
        &mut pts.deformation_gradient[..n],
        &pts.initial_volume[..n],
        &mut pts.volume[..n],
    );
    let (domain, domain0) = (&mut pts.domain[..n], &pts.initial_domain[..n]);
    let (mass, material, state) = (&pts.mass[..n], &pts.material[..n], &mut pts.state[..n]);
    let (position, velocity) = (&pts.position[..n], &pts.velocity[..n]);
    // The internal variables of each chunk of points (empty slices when no
    // material keeps any).
    let width = pts.internal_width;
    let internal: Vec<&mut [f64]> = if width == 0 {
        (0..n.div_ceil(CHUNK)).map(|_| Default::default()).collect()
    } else {
        pts.internal[..n * width]
            .chunks_mut(CHUNK * width)
            .collect()
    };
    type Chunk<'a, const D: usize> = (
        usize,
        (
            (
                ((&'a mut [Tensor<D>], &'a mut [f64]), &'a mut [Tensor<D>]),
                &'a mut [MaterialState<D>],
            ),
            &'a mut [f64],
        ),
    );
    let body = |(c, ((((f_all, volume_all), domain), state), internal)): Chunk<'_, D>| {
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
            let m = material[p] as usize;
            let start = i * width;
            let internal = &mut internal[start..start + internal_counts[m]];
            materials[m].update(&kinematics, &mut state[i], internal);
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
            .zip(internal)
            .enumerate()
            .filter_map(body)
            .min_by_key(|(p, _)| *p)
    } else {
        f_all
            .chunks_mut(CHUNK)
            .zip(volume_all.chunks_mut(CHUNK))
            .zip(domain.chunks_mut(CHUNK))
            .zip(state.chunks_mut(CHUNK))
            .zip(internal)
            .enumerate()
            .find_map(body)
    };
    match failure {
        None => Ok(()),
        Some((point, Failure::NonFinite)) => Err(SolverError::NonFinite {
            point,
            step,
            quantity: pts.first_non_finite(point),
        }),
        Some((point, Failure::Inverted(volume))) => Err(SolverError::InvertedVolume {
            point,
            step,
            volume,
        }),
    }
}

/// USF ends with the motion update: check the points' positions and
/// velocities are finite (at step `step`).
pub(super) fn check_motion<const D: usize>(
    pts: &MaterialPoints<D>,
    step: u64,
) -> Result<(), SolverError> {
    for p in 0..pts.len() {
        let sum = pts.position[p].0.iter().sum::<f64>() + pts.velocity[p].0.iter().sum::<f64>();
        if !sum.is_finite() {
            return Err(SolverError::NonFinite {
                point: p,
                step,
                quantity: pts.first_non_finite(p),
            });
        }
    }
    Ok(())
}
