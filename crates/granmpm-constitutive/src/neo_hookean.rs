//! Compressible neo-Hookean hyperelasticity.

use crate::{
    ConstitutiveModel, Kinematics, LinearElastic, MaterialState, ModelError, Phase, StressTangent,
};
use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// Compressible neo-Hookean solid, stress from the deformation gradient:
/// `sigma = (mu / J) (F F^T - I) + (lambda ln J / J) I`, `J = det F`;
/// in 1D `sigma = lambda ln F / F + mu (F - 1 / F)`; in 2D (plane strain,
/// `F_zz = 1`) also `sigma_zz = lambda ln J / J`. Lamé's parameters come
/// from `E` and `nu` as for [`LinearElastic`]. The small-strain wave speed is
/// `c = sqrt((lambda + 2 mu) / rho)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LinearElastic", into = "LinearElastic")]
pub struct NeoHookean {
    elastic: LinearElastic,
}

impl TryFrom<LinearElastic> for NeoHookean {
    type Error = ModelError;
    fn try_from(elastic: LinearElastic) -> Result<Self, ModelError> {
        Ok(Self { elastic })
    }
}

impl From<NeoHookean> for LinearElastic {
    fn from(m: NeoHookean) -> Self {
        m.elastic
    }
}

impl NeoHookean {
    /// A neo-Hookean model with Young's modulus `E > 0` and Poisson's ratio `nu` in (-1, 0.5).
    pub fn new(youngs_modulus: f64, poisson_ratio: f64) -> Result<Self, ModelError> {
        Ok(Self {
            elastic: LinearElastic::new(youngs_modulus, poisson_ratio)?,
        })
    }

    /// Lamé's parameters `(lambda, mu)`.
    pub fn lame(&self) -> (f64, f64) {
        self.elastic.lame()
    }

    /// The out-of-plane stress of plane strain (2D) at deformation gradient
    /// `f`: with `F_zz = 1`, `sigma_zz = lambda ln J / J`.
    pub fn stress_zz<const D: usize>(&self, f: &Tensor<D>) -> f64 {
        let (lambda, _) = self.lame();
        let j = f.determinant();
        lambda * j.ln() / j
    }

    /// The Cauchy stress at deformation gradient `f` (any `D`; in 2D the
    /// in-plane components of plane strain).
    pub fn stress<const D: usize>(&self, f: &Tensor<D>) -> Tensor<D> {
        let (lambda, mu) = self.lame();
        let j = f.determinant();
        let b = *f * f.transpose();
        (b - Tensor::identity()) * (mu / j) + Tensor::identity() * (lambda * j.ln() / j)
    }
}

impl<const D: usize> ConstitutiveModel<D> for NeoHookean {
    fn initial_state(&self, _density: f64) -> MaterialState<D> {
        MaterialState::unstressed(Phase::Solid)
    }

    fn update(&self, k: &Kinematics<D>, state: &mut MaterialState<D>, _internal: &mut [f64]) {
        state.stress = self.stress(&k.deformation_gradient);
        if D == 2 {
            state.stress_zz = self.stress_zz(&k.deformation_gradient);
        }
        state.phase = Phase::Solid;
    }

    /// Exact, with `F = A F_n`, `A = I + H`, `J = det F`, `b = F F^T` and
    /// `M = A^-1 b`: `dJ / dH_cd = J A^-1_dc` and
    /// `db_ab / dH_cd = delta_ac M_db + delta_bc M_da`, so
    /// `d sigma_ab / d H_cd = (-(mu / J)(b - I)_ab + lambda (1 - ln J) / J delta_ab) A^-1_dc +
    /// (mu / J) db_ab / dH_cd`.
    fn tangent(
        &self,
        k: &Kinematics<D>,
        _before: &MaterialState<D>,
        _internal: &[f64],
    ) -> StressTangent<D> {
        let (lambda, mu) = self.lame();
        let f = &k.deformation_gradient;
        let a = Tensor::identity() + k.velocity_gradient * k.dt;
        let Ok(a_inv) = a.inverse() else {
            return StressTangent::zeros();
        };
        let j = f.determinant();
        let b = *f * f.transpose();
        let m = a_inv * b;
        let ln_j = j.ln();
        let mut t = StressTangent::zeros();
        for p in 0..D {
            for q in 0..D {
                let delta_pq = if p == q { 1.0 } else { 0.0 };
                let d_sigma_d_j =
                    -(mu / j) * (b[(p, q)] - delta_pq) + lambda * (1.0 - ln_j) / j * delta_pq;
                for c in 0..D {
                    for d in 0..D {
                        let mut db = 0.0;
                        if p == c {
                            db += m[(d, q)];
                        }
                        if q == c {
                            db += m[(d, p)];
                        }
                        t.0[p][q][(c, d)] = d_sigma_d_j * a_inv[(d, c)] + (mu / j) * db;
                    }
                }
            }
        }
        t
    }

    fn wave_speed(&self, density: f64) -> f64 {
        let (lambda, mu) = self.lame();
        ((lambda + 2.0 * mu) / density).sqrt()
    }

    /// `V_0 [mu/2 (tr(F F^T) - D) - mu ln J + lambda/2 (ln J)^2]`.
    fn strain_energy(
        &self,
        _state: &MaterialState<D>,
        f: &Tensor<D>,
        _v: f64,
        initial_volume: f64,
    ) -> f64 {
        let (lambda, mu) = self.lame();
        let ln_j = f.determinant().ln();
        let tr_b = f.double_dot(f);
        initial_volume * (0.5 * mu * (tr_b - D as f64) - mu * ln_j + 0.5 * lambda * ln_j * ln_j)
    }
}
