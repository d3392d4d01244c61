//! The constitutive-model trait and the per-point data it works on.

use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// Whether a material point is in contact with its neighbours (solid) or
/// disconnected (gas).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Dense material that carries stress.
    #[default]
    Solid,
    /// Disconnected material, below the critical density: zero stress.
    Gas,
}

impl Phase {
    /// `solid` or `gas`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Solid => "solid",
            Phase::Gas => "gas",
        }
    }
}

/// What a model needs to know about a material point's motion over one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics<const D: usize> {
    /// Velocity gradient `L = sum_i v_i (x) G_ip` over the step.
    pub velocity_gradient: Tensor<D>,
    /// Deformation gradient `F` at the end of the step.
    pub deformation_gradient: Tensor<D>,
    /// Time step `dt`.
    pub dt: f64,
    /// Current density `rho = m / V` (at the end of the step).
    pub density: f64,
}

/// The state a model keeps per material point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MaterialState<const D: usize> {
    /// Cauchy stress (tension positive).
    pub stress: Tensor<D>,
    /// Solid or gas.
    pub phase: Phase,
}

/// A constitutive model: updates a material point's state over one step.
///
/// Implement it in any crate; nothing else of granmpm is needed.
pub trait ConstitutiveModel<const D: usize> {
    /// The state of a fresh, unstressed material point at `density`.
    fn initial_state(&self, density: f64) -> MaterialState<D>;

    /// Update `state` over one step with the point's `kinematics`.
    fn update(&self, kinematics: &Kinematics<D>, state: &mut MaterialState<D>);

    /// The fastest wave speed at `density` (for the CFL limit `h / c`); zero for a gas.
    fn wave_speed(&self, density: f64) -> f64;

    /// The strain energy stored in a material point of current volume
    /// `volume` and initial volume `initial_volume` (J); zero unless the
    /// model defines one.
    fn strain_energy(
        &self,
        _state: &MaterialState<D>,
        _deformation_gradient: &Tensor<D>,
        _volume: f64,
        _initial_volume: f64,
    ) -> f64 {
        0.0
    }

    /// The critical density `rho_c` below which the material is a gas, if the model has one.
    fn critical_density(&self) -> Option<f64> {
        None
    }
}
