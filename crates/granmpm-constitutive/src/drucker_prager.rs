//! Drucker-Prager elastoplasticity, matched to Mohr-Coulomb in plane strain.

use crate::full_stress::{elastic_trial, split, store_full_stress};
use crate::{ConstitutiveModel, Kinematics, LinearElastic, MaterialState, ModelError, Phase};
use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// Perfectly plastic Drucker-Prager solid: a hypoelastic (Jaumann) trial
/// stress, returned exactly to the cone or its apex.
///
/// With `p = -tr(sigma) / 3` (compression positive) and `tau = sqrt(J2)`,
/// the yield function is `f = tau - eta p - xi c`, the plastic potential
/// `g = tau - eta_psi p`, with the cone matched to Mohr-Coulomb in plane
/// strain: `eta = 3 tan(phi) / sqrt(9 + 12 tan^2(phi))`, `xi = 3 /
/// sqrt(9 + 12 tan^2(phi))`, `eta_psi` the same with the dilatancy angle
/// `psi`. A trial stress with `f > 0` returns along the flow direction by
/// `dgamma = f / (G + K eta eta_psi)`: `tau = tau_tr - G dgamma`,
/// `p = p_tr + K eta_psi dgamma` (dilatancy under confinement raises the pressure); when that would make `tau < 0` it returns
/// to the apex `p = -xi c / eta`, `tau = 0`. A tension cut-off keeps
/// `p >= -t` (`t` the tensile strength, at most the apex's): below it the
/// pressure is `-t` and `tau` at most the cone's there. Cohesionless by
/// default, so a trial stress in tension goes to zero stress.
///
/// Internal variable: `plastic_strain`, the accumulated plastic shear strain
/// `sum (tau_tr - tau) / G`. Defined in 2D (plane strain) and 3D.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DruckerPragerSpec", into = "DruckerPragerSpec")]
pub struct DruckerPrager {
    elastic: LinearElastic,
    friction_angle: f64,
    dilatancy_angle: f64,
    cohesion: f64,
    tensile_strength: f64,
    eta: f64,
    xi: f64,
    eta_psi: f64,
}

/// The serialised form, checked on the way in.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DruckerPragerSpec {
    elastic: LinearElastic,
    /// Degrees.
    friction_angle: f64,
    /// Degrees.
    dilatancy_angle: f64,
    cohesion: f64,
    tensile_strength: Option<f64>,
}

impl TryFrom<DruckerPragerSpec> for DruckerPrager {
    type Error = ModelError;
    fn try_from(s: DruckerPragerSpec) -> Result<Self, ModelError> {
        let m = Self::new(s.elastic, s.friction_angle, s.dilatancy_angle, s.cohesion)?;
        match s.tensile_strength {
            Some(t) => m.with_tensile_strength(t),
            None => Ok(m),
        }
    }
}

impl From<DruckerPrager> for DruckerPragerSpec {
    fn from(m: DruckerPrager) -> Self {
        Self {
            elastic: m.elastic,
            friction_angle: m.friction_angle,
            dilatancy_angle: m.dilatancy_angle,
            cohesion: m.cohesion,
            tensile_strength: Some(m.tensile_strength),
        }
    }
}

/// `3 tan(a) / sqrt(9 + 12 tan^2(a))` and `3 / sqrt(9 + 12 tan^2(a))`, `a` in degrees.
fn plane_strain_match(angle: f64) -> (f64, f64) {
    let t = angle.to_radians().tan();
    let root = (9.0 + 12.0 * t * t).sqrt();
    (3.0 * t / root, 3.0 / root)
}

impl DruckerPrager {
    /// A Drucker-Prager solid with the `elastic` moduli, friction angle `phi`
    /// in [0, 90) degrees, dilatancy angle `psi` in [0, phi] degrees and
    /// cohesion `c >= 0` (Pa); `phi` and `c` not both zero. The tensile
    /// strength is the apex's, `xi c / eta` (zero without cohesion; `c` with
    /// `phi = 0`, where the cone is a cylinder).
    pub fn new(
        elastic: LinearElastic,
        friction_angle: f64,
        dilatancy_angle: f64,
        cohesion: f64,
    ) -> Result<Self, ModelError> {
        let within = |parameter, value: f64, ok: bool, range: &'static str| {
            if !value.is_finite() {
                Err(ModelError::NotFinite { parameter, value })
            } else if !ok {
                Err(ModelError::OutOfRange {
                    parameter,
                    value,
                    range,
                })
            } else {
                Ok(value)
            }
        };
        let phi = within(
            "friction_angle",
            friction_angle,
            (0.0..90.0).contains(&friction_angle),
            "[0, 90) degrees",
        )?;
        let psi = within(
            "dilatancy_angle",
            dilatancy_angle,
            (0.0..=phi).contains(&dilatancy_angle),
            "[0, friction_angle] degrees",
        )?;
        let c = within(
            "cohesion",
            cohesion,
            cohesion == 0.0 || crate::PARAMETER_RANGE.contains(&cohesion),
            "0 or [1e-100, 1e100] (a positive physical quantity)",
        )?;
        if phi == 0.0 && c == 0.0 {
            return Err(ModelError::OutOfRange {
                parameter: "cohesion",
                value: c,
                range: "> 0 when friction_angle is 0 (else the solid has no strength)",
            });
        }
        let (eta, xi) = plane_strain_match(phi);
        let (eta_psi, _) = plane_strain_match(psi);
        let apex = if eta > 0.0 {
            xi * c / eta
        } else {
            f64::INFINITY
        };
        Ok(Self {
            elastic,
            friction_angle: phi,
            dilatancy_angle: psi,
            cohesion: c,
            tensile_strength: if apex.is_finite() { apex } else { c },
            eta,
            xi,
            eta_psi,
        })
    }

    /// The same solid with tensile strength `t` in [0, the apex's] (Pa).
    pub fn with_tensile_strength(mut self, t: f64) -> Result<Self, ModelError> {
        let apex = self.apex_tension();
        if !t.is_finite() {
            return Err(ModelError::NotFinite {
                parameter: "tensile_strength",
                value: t,
            });
        }
        if !(0.0..=apex).contains(&t) {
            return Err(ModelError::OutOfRange {
                parameter: "tensile_strength",
                value: t,
                range: "[0, xi c / eta], the tension at the cone's apex",
            });
        }
        self.tensile_strength = t;
        Ok(self)
    }

    /// The tension at the cone's apex, `xi c / eta` (infinite for `phi = 0`).
    fn apex_tension(&self) -> f64 {
        if self.eta > 0.0 {
            self.xi * self.cohesion / self.eta
        } else {
            f64::INFINITY
        }
    }

    /// The elastic moduli.
    pub fn elastic(&self) -> &LinearElastic {
        &self.elastic
    }

    /// Friction angle `phi` (degrees).
    pub fn friction_angle(&self) -> f64 {
        self.friction_angle
    }

    /// Dilatancy angle `psi` (degrees).
    pub fn dilatancy_angle(&self) -> f64 {
        self.dilatancy_angle
    }

    /// Cohesion `c` (Pa).
    pub fn cohesion(&self) -> f64 {
        self.cohesion
    }

    /// Tensile strength `t` (Pa): the pressure never goes below `-t`.
    pub fn tensile_strength(&self) -> f64 {
        self.tensile_strength
    }

    /// The cone's slope `eta` and cohesion factor `xi`: `f = tau - eta p - xi c`.
    pub fn cone(&self) -> (f64, f64) {
        (self.eta, self.xi)
    }

    /// The yield function `f = tau - eta p - xi c` at a full stress.
    pub fn yield_function(&self, stress: &Tensor<3>) -> f64 {
        let (p, _, tau) = split(stress);
        tau - self.eta * p - self.xi * self.cohesion
    }

    /// Return the full trial stress `t_tr` to the admissible set; returns the
    /// stress and the plastic shear strain increment `(tau_tr - tau) / G`.
    pub fn return_map(&self, t_tr: &Tensor<3>) -> (Tensor<3>, f64) {
        let (lambda, g) = self.elastic.lame();
        let k = lambda + 2.0 * g / 3.0;
        let (p_tr, s_tr, tau_tr) = split(t_tr);
        let strength = |p: f64| self.eta * p + self.xi * self.cohesion;
        let f = tau_tr - strength(p_tr);
        let (mut p, mut tau) = (p_tr, tau_tr);
        if f > 0.0 {
            let dgamma = f / (g + k * self.eta * self.eta_psi);
            tau = tau_tr - g * dgamma;
            p = p_tr + k * self.eta_psi * dgamma;
            if tau < 0.0 {
                // The apex (reached only with eta > 0: with eta = 0, G dgamma = f <= tau_tr).
                p = -self.apex_tension();
                tau = 0.0;
            }
        }
        if p < -self.tensile_strength {
            p = -self.tensile_strength;
            tau = tau.min(strength(p).max(0.0));
        }
        let scale = if tau_tr > 0.0 { tau / tau_tr } else { 0.0 };
        let stress = s_tr * scale - Tensor::identity() * p;
        (stress, (tau_tr - tau).max(0.0) / g)
    }
}

impl<const D: usize> ConstitutiveModel<D> for DruckerPrager {
    fn initial_state(&self, _density: f64) -> MaterialState<D> {
        MaterialState::unstressed(Phase::Solid)
    }

    fn update(&self, k: &Kinematics<D>, state: &mut MaterialState<D>, internal: &mut [f64]) {
        let t_tr = elastic_trial(&self.elastic, state, k);
        let (stress, plastic) = self.return_map(&t_tr);
        store_full_stress(&stress, state);
        internal[0] += plastic;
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
        &["plastic_strain"]
    }

    fn supports_dimension(&self) -> bool {
        D >= 2
    }
}
