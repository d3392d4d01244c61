//! The consistent tangent of a stress update, for implicit integrators.

use crate::{ConstitutiveModel, Kinematics, MaterialState};
use granmpm_math::Tensor;

/// The derivative of the updated Cauchy stress with respect to the step's
/// displacement-gradient increment `H = L dt`:
///
/// `T[(a, b), (c, d)] = d sigma_ab / d H_cd`,
///
/// where the update sees `L = H / dt`, `F = (I + H) F_n` and
/// `rho = rho_n / det(I + H)`. Stored as `D x D` tensors: `self.0[a][b]` is
/// the tensor `d sigma_ab / d H`. In 2D it is the in-plane stress's
/// derivative (`sigma_zz` enters no in-plane force).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StressTangent<const D: usize>(pub [[Tensor<D>; D]; D]);

impl<const D: usize> StressTangent<D> {
    /// Zero: a stress that does not depend on the motion (a gas).
    pub fn zeros() -> Self {
        Self([[Tensor::zeros(); D]; D])
    }

    /// `d sigma_ab / d H_cd`.
    #[inline]
    pub fn get(&self, a: usize, b: usize, c: usize, d: usize) -> f64 {
        self.0[a][b][(c, d)]
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().flatten().all(Tensor::is_finite)
    }

    /// Isotropic Hooke's law on the symmetric part of `H` (`d sigma =
    /// lambda tr(d eps) I + 2 mu d eps`, `d eps = sym dH`) plus the Jaumann
    /// rotation of `stress` by the skew part (`d sigma += dW sigma - sigma dW`,
    /// `dW = skew dH`); in 1D `E` (uniaxial, `lambda` unused and `mu = E / 2`).
    pub(crate) fn hooke_jaumann(lambda: f64, mu: f64, stress: &Tensor<D>) -> Self {
        let delta = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
        let mut t = Self::zeros();
        for a in 0..D {
            for b in 0..D {
                for c in 0..D {
                    for d in 0..D {
                        let elastic = lambda * delta(a, b) * delta(c, d)
                            + mu * (delta(a, c) * delta(b, d) + delta(a, d) * delta(b, c));
                        // dW_ae / dH_cd = (delta_ac delta_ed - delta_ec delta_ad) / 2.
                        let rotation = 0.5
                            * (delta(a, c) * stress[(d, b)]
                                - delta(a, d) * stress[(c, b)]
                                - stress[(a, c)] * delta(b, d)
                                + stress[(a, d)] * delta(b, c));
                        t.0[a][b][(c, d)] = elastic + rotation;
                    }
                }
            }
        }
        t
    }

    /// The algorithmic tangent of any model by central differences of its
    /// [`ConstitutiveModel::update`] about `kinematics`, from the state
    /// `before` the step with its `internal` variables then:
    /// `(sigma(H + eps E_cd) - sigma(H - eps E_cd)) / 2 eps`
    /// with `eps = 1e-7` (strain). The truncation error is `O(eps^2)` of the
    /// stress's third derivative, the round-off `O(1e-16 |sigma| / eps)`;
    /// across a yield surface's kink the difference straddles it and is
    /// exact to `O(1)` only, so Newton converges more slowly there. For
    /// models with no closed-form tangent (the plastic ones).
    pub fn central_difference<M: ConstitutiveModel<D> + ?Sized>(
        model: &M,
        kinematics: &Kinematics<D>,
        before: &MaterialState<D>,
        internal: &[f64],
    ) -> Self {
        const EPS: f64 = 1e-7;
        let dt = kinematics.dt;
        let h = kinematics.velocity_gradient * dt;
        let a = Tensor::identity() + h;
        let (a_inv, det_a) = match a.inverse() {
            Ok(inv) => (inv, a.determinant()),
            Err(_) => return Self::zeros(),
        };
        let f_start = a_inv * kinematics.deformation_gradient;
        let rho_start = kinematics.density * det_a;
        let mut scratch = internal.to_vec();
        let mut stress_at = |h: Tensor<D>| {
            let a = Tensor::identity() + h;
            let k = Kinematics {
                velocity_gradient: h * (1.0 / dt),
                deformation_gradient: a * f_start,
                dt,
                density: rho_start / a.determinant(),
            };
            let mut s = *before;
            scratch.copy_from_slice(internal);
            model.update(&k, &mut s, &mut scratch);
            s.stress
        };
        let mut t = Self::zeros();
        for c in 0..D {
            for d in 0..D {
                let mut e = Tensor::zeros();
                e[(c, d)] = EPS;
                let diff = (stress_at(h + e) - stress_at(h - e)) * (0.5 / EPS);
                for a in 0..D {
                    for b in 0..D {
                        t.0[a][b][(c, d)] = diff[(a, b)];
                    }
                }
            }
        }
        t
    }
}
