//! The mu(I) rheology of dense granular flow, as an elastoplastic solid
//! (Dunatunga & Kamrin 2015).

use crate::full_stress::{elastic_trial, split, store_full_stress};
use crate::{
    positive, ConstitutiveModel, Kinematics, LinearElastic, MaterialState, ModelError, Phase,
};
use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// A dense granular solid with the mu(I) friction law (Jop, Forterre &
/// Pouliquen 2006) in the return of Dunatunga & Kamrin (2015).
///
/// `mu(I) = mu_s + (mu_2 - mu_s) / (I0 / I + 1)` with the inertial number
/// `I = gamma_dot_p d / sqrt(p / rho_s)` (`d` the grain diameter, `rho_s`
/// the grain density). Each step: the hypoelastic Jaumann trial stress
/// `T_tr = T + dt (2G D + lambda tr(D) I + W T - T W)`, `p_tr = -tr(T_tr)/3`,
/// `tau_tr = |dev T_tr| / sqrt(2)`. If `p_tr <= 0`, `T = 0` (the grains lose
/// contact). If `tau_tr <= mu_s p_tr` the step is elastic. Otherwise the
/// plastic shear rate `gamma_dot_p = (tau_tr - tau) / (G dt)` and
/// `tau = mu(I) p_tr` together give `tau^2 - B tau + H = 0` with
/// `S0 = mu_s p`, `S2 = mu_2 p`, `alpha = G I0 dt sqrt(p / rho_s) / d`,
/// `B = S2 + tau_tr + alpha`, `H = S2 tau_tr + S0 alpha`; `tau` is its
/// smaller root (in `[S0, min(S2, tau_tr)]`) and `T = (tau / tau_tr) dev T_tr - p I`.
///
/// Internal variables: `inertial_number` (of the last step) and
/// `plastic_strain` (`sum (tau_tr - tau) / G`). Defined in 2D (plane
/// strain) and 3D. Wrap it in a [`crate::DensitySwitch`] for the gas below
/// the critical density.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MuISpec", into = "MuISpec")]
pub struct MuI {
    elastic: LinearElastic,
    mu_s: f64,
    mu_2: f64,
    i0: f64,
    grain_diameter: f64,
    grain_density: f64,
}

/// The serialised form, checked on the way in.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MuISpec {
    elastic: LinearElastic,
    mu_s: f64,
    mu_2: f64,
    i0: f64,
    grain_diameter: f64,
    grain_density: f64,
}

impl TryFrom<MuISpec> for MuI {
    type Error = ModelError;
    fn try_from(s: MuISpec) -> Result<Self, ModelError> {
        Self::new(
            s.elastic,
            s.mu_s,
            s.mu_2,
            s.i0,
            s.grain_diameter,
            s.grain_density,
        )
    }
}

impl From<MuI> for MuISpec {
    fn from(m: MuI) -> Self {
        Self {
            elastic: m.elastic,
            mu_s: m.mu_s,
            mu_2: m.mu_2,
            i0: m.i0,
            grain_diameter: m.grain_diameter,
            grain_density: m.grain_density,
        }
    }
}

impl MuI {
    /// A mu(I) solid: `elastic` moduli, `0 < mu_s < mu_2`, `I0 > 0`, grain
    /// diameter `d > 0` (m) and grain density `rho_s > 0` (kg/m^3).
    pub fn new(
        elastic: LinearElastic,
        mu_s: f64,
        mu_2: f64,
        i0: f64,
        grain_diameter: f64,
        grain_density: f64,
    ) -> Result<Self, ModelError> {
        positive("mu_s", mu_s)?;
        positive("mu_2", mu_2)?;
        if mu_2 <= mu_s {
            return Err(ModelError::OutOfRange {
                parameter: "mu_2",
                value: mu_2,
                range: "(mu_s, infinity): above the static friction mu_s",
            });
        }
        Ok(Self {
            elastic,
            mu_s,
            mu_2,
            i0: positive("i0", i0)?,
            grain_diameter: positive("grain_diameter", grain_diameter)?,
            grain_density: positive("grain_density", grain_density)?,
        })
    }

    /// Glass beads (Jop, Forterre & Pouliquen 2006): `mu_s = 0.3819`,
    /// `mu_2 = 0.6435`, `I0 = 0.279`, `rho_s = 2450 kg/m^3`, with the
    /// `elastic` moduli and grain diameter `d`.
    pub fn glass_beads(elastic: LinearElastic, grain_diameter: f64) -> Result<Self, ModelError> {
        Self::new(elastic, 0.3819, 0.6435, 0.279, grain_diameter, 2450.0)
    }

    /// The elastic moduli.
    pub fn elastic(&self) -> &LinearElastic {
        &self.elastic
    }

    /// `(mu_s, mu_2, I0)`.
    pub fn friction(&self) -> (f64, f64, f64) {
        (self.mu_s, self.mu_2, self.i0)
    }

    /// Grain diameter `d` (m).
    pub fn grain_diameter(&self) -> f64 {
        self.grain_diameter
    }

    /// Grain density `rho_s` (kg/m^3).
    pub fn grain_density(&self) -> f64 {
        self.grain_density
    }

    /// The friction coefficient `mu(I)`.
    pub fn mu(&self, inertial_number: f64) -> f64 {
        if inertial_number <= 0.0 {
            return self.mu_s;
        }
        self.mu_s + (self.mu_2 - self.mu_s) / (self.i0 / inertial_number + 1.0)
    }

    /// The inertial number `I = gamma_dot d / sqrt(p / rho_s)` of shear rate
    /// `gamma_dot` at pressure `p > 0`.
    pub fn inertial_number(&self, shear_rate: f64, pressure: f64) -> f64 {
        shear_rate * self.grain_diameter / (pressure / self.grain_density).sqrt()
    }

    /// Return the full trial stress `t_tr` over `dt`: the stress, the
    /// plastic shear strain increment `(tau_tr - tau) / G` and the inertial
    /// number of the step.
    pub fn return_map(&self, t_tr: &Tensor<3>, dt: f64) -> (Tensor<3>, f64, f64) {
        let (p, s_tr, tau_tr) = split(t_tr);
        if p <= 0.0 {
            return (Tensor::zeros(), 0.0, 0.0);
        }
        if tau_tr <= self.mu_s * p {
            return (*t_tr, 0.0, 0.0);
        }
        let (_, g) = self.elastic.lame();
        let (s0, s2) = (self.mu_s * p, self.mu_2 * p);
        let alpha = g * self.i0 * dt * (p / self.grain_density).sqrt() / self.grain_diameter;
        let b = s2 + tau_tr + alpha;
        let h = s2 * tau_tr + s0 * alpha;
        // The smaller root, in the form without cancellation; B^2 - 4H > 0
        // when tau_tr > S0 (it is (S2 - tau_tr)^2 + alpha^2 + 2 alpha (S2 - 2 S0 + tau_tr)).
        let tau = 2.0 * h / (b + (b * b - 4.0 * h).max(0.0).sqrt());
        let plastic = (tau_tr - tau) / g;
        let stress = s_tr * (tau / tau_tr) - Tensor::identity() * p;
        (stress, plastic, self.inertial_number(plastic / dt, p))
    }
}

impl<const D: usize> ConstitutiveModel<D> for MuI {
    fn initial_state(&self, _density: f64) -> MaterialState<D> {
        MaterialState::unstressed(Phase::Solid)
    }

    fn update(&self, k: &Kinematics<D>, state: &mut MaterialState<D>, internal: &mut [f64]) {
        let t_tr = elastic_trial(&self.elastic, state, k);
        let (stress, plastic, inertial) = self.return_map(&t_tr, k.dt);
        store_full_stress(&stress, state);
        internal[0] = inertial;
        internal[1] += plastic;
        state.phase = Phase::Solid;
    }

    fn wave_speed(&self, density: f64) -> f64 {
        (self.elastic.p_wave_modulus(3) / density).sqrt()
    }

    /// The elastic energy of the stress, as for [`LinearElastic`].
    fn strain_energy(&self, state: &MaterialState<D>, f: &Tensor<D>, v: f64, v0: f64) -> f64 {
        ConstitutiveModel::<D>::strain_energy(&self.elastic, state, f, v, v0)
    }

    fn internal_variables(&self) -> &'static [&'static str] {
        &["inertial_number", "plastic_strain"]
    }

    /// Zero stress and inertial number; the plastic strain is kept.
    fn release(&self, state: &mut MaterialState<D>, internal: &mut [f64], phase: Phase) {
        state.release_stress(phase);
        internal[0] = 0.0;
    }

    fn supports_dimension(&self) -> bool {
        D >= 2
    }
}
