//! Linear elasticity in rate form.

use crate::{
    positive, ConstitutiveModel, Kinematics, MaterialState, ModelError, Phase, StressTangent,
};
use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// Isotropic linear elasticity in rate form.
///
/// With `d_eps = sym(L) dt`:
/// * 1D (uniaxial stress): `sigma <- sigma + E d_eps`, `c = sqrt(E / rho)`;
/// * 2D (plane strain) and 3D: `sigma <- sigma + (W sigma - sigma W) dt + lambda tr(d_eps) I + 2 mu d_eps`
///   with `W = skew(L)` (Jaumann), `lambda = E nu / ((1 + nu)(1 - 2 nu))`,
///   `mu = E / (2 (1 + nu))`, `c = sqrt((lambda + 2 mu) / rho)`. In plane
///   strain `d_eps_zz = 0` and the in-plane spin leaves `sigma_zz` alone:
///   `sigma_zz <- sigma_zz + lambda tr(d_eps)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LinearElasticSpec", into = "LinearElasticSpec")]
pub struct LinearElastic {
    youngs_modulus: f64,
    poisson_ratio: f64,
    /// Lamé's `(lambda, mu)`, formed once from the two above (the update
    /// took them every point-step: four divisions in 2D).
    lame: (f64, f64),
}

/// The serialised form, checked on the way in.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LinearElasticSpec {
    youngs_modulus: f64,
    #[serde(default)]
    poisson_ratio: f64,
}

impl TryFrom<LinearElasticSpec> for LinearElastic {
    type Error = ModelError;
    fn try_from(s: LinearElasticSpec) -> Result<Self, ModelError> {
        Self::new(s.youngs_modulus, s.poisson_ratio)
    }
}

impl From<LinearElastic> for LinearElasticSpec {
    fn from(m: LinearElastic) -> Self {
        Self {
            youngs_modulus: m.youngs_modulus,
            poisson_ratio: m.poisson_ratio,
        }
    }
}

impl LinearElastic {
    /// A linear elastic model with Young's modulus `E > 0` and Poisson's ratio
    /// `nu` in (-1, 0.5) (unused in 1D).
    pub fn new(youngs_modulus: f64, poisson_ratio: f64) -> Result<Self, ModelError> {
        positive("youngs_modulus", youngs_modulus)?;
        if !poisson_ratio.is_finite() {
            return Err(ModelError::NotFinite {
                parameter: "poisson_ratio",
                value: poisson_ratio,
            });
        }
        if !(poisson_ratio > -1.0 && poisson_ratio < 0.5) {
            return Err(ModelError::PoissonRatio(poisson_ratio));
        }
        let (e, nu) = (youngs_modulus, poisson_ratio);
        Ok(Self {
            youngs_modulus,
            poisson_ratio,
            lame: (
                e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
                e / (2.0 * (1.0 + nu)),
            ),
        })
    }

    /// Young's modulus `E`.
    pub fn youngs_modulus(&self) -> f64 {
        self.youngs_modulus
    }

    /// Poisson's ratio `nu`.
    pub fn poisson_ratio(&self) -> f64 {
        self.poisson_ratio
    }

    /// Lamé's parameters `(lambda, mu)`.
    #[inline]
    pub fn lame(&self) -> (f64, f64) {
        self.lame
    }

    /// The stress increment for a strain increment `d_eps`, with the Jaumann
    /// rotation of the current `stress` by the spin of `l` over `dt`.
    pub fn stress_increment<const D: usize>(
        &self,
        stress: &Tensor<D>,
        l: &Tensor<D>,
        dt: f64,
    ) -> Tensor<D> {
        let d_eps = l.symmetric() * dt;
        if D == 1 {
            return d_eps * self.youngs_modulus;
        }
        let (lambda, mu) = self.lame();
        let w = (*l - l.transpose()) * (0.5 * dt);
        let rotation = w * *stress - *stress * w;
        rotation + Tensor::identity() * (lambda * d_eps.trace()) + d_eps * (2.0 * mu)
    }

    /// The P-wave modulus: `E` in 1D, `lambda + 2 mu` otherwise.
    pub fn p_wave_modulus(&self, dimension: usize) -> f64 {
        if dimension == 1 {
            self.youngs_modulus
        } else {
            let (lambda, mu) = self.lame();
            lambda + 2.0 * mu
        }
    }
}

impl<const D: usize> ConstitutiveModel<D> for LinearElastic {
    fn initial_state(&self, _density: f64) -> MaterialState<D> {
        MaterialState::unstressed(Phase::Solid)
    }

    #[inline]
    fn update(&self, k: &Kinematics<D>, state: &mut MaterialState<D>, _internal: &mut [f64]) {
        state.stress += self.stress_increment(&state.stress, &k.velocity_gradient, k.dt);
        if D == 2 {
            let (lambda, _) = self.lame();
            state.stress_zz += lambda * (k.velocity_gradient.symmetric() * k.dt).trace();
        }
        state.phase = Phase::Solid;
    }

    /// Exact: the update is affine in `H = L dt`, `d sigma / d H = C : sym +
    /// (the Jaumann rotation of the stress before the step) : skew`; `E` in 1D.
    fn tangent(
        &self,
        _k: &Kinematics<D>,
        before: &MaterialState<D>,
        _internal: &[f64],
    ) -> StressTangent<D> {
        let (lambda, mu) = if D == 1 {
            (0.0, 0.5 * self.youngs_modulus)
        } else {
            self.lame()
        };
        StressTangent::hooke_jaumann(lambda, mu, &before.stress)
    }

    fn wave_speed(&self, density: f64) -> f64 {
        (self.p_wave_modulus(D) / density).sqrt()
    }

    /// `V sigma : C^-1 : sigma / 2`; in 1D `V sigma^2 / 2E`; in plane
    /// strain with `sigma_zz` in the trace (`eps_zz = 0`).
    fn strain_energy(
        &self,
        state: &MaterialState<D>,
        _f: &Tensor<D>,
        volume: f64,
        _v0: f64,
    ) -> f64 {
        let s = &state.stress;
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        if D == 1 {
            return 0.5 * volume * s[(0, 0)] * s[(0, 0)] / e;
        }
        // eps = ((1 + nu) sigma - nu tr(sigma) I) / E, the trace of the full stress.
        let tr = s.trace() + state.stress_zz;
        let eps = (*s * (1.0 + nu) - Tensor::identity() * (nu * tr)) * (1.0 / e);
        0.5 * volume * s.double_dot(&eps)
    }
}
