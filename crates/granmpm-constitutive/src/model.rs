//! The constitutive-model trait and the per-point data it works on.

use crate::StressTangent;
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

/// The stress and phase a model keeps per material point (its internal
/// variables, as many as the model names, are kept beside it: see
/// [`ConstitutiveModel::internal_variables`]).
///
/// The stress is the full Cauchy stress of the dimension's idealisation: in
/// 1D uniaxial stress (`sigma_xx`, the lateral stresses zero); in 2D plane
/// strain, the in-plane components in `stress` and the out-of-plane normal
/// stress `sigma_zz` in `stress_zz` (the shear stresses out of the plane are
/// zero); in 3D all of `stress`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MaterialState<const D: usize> {
    /// Cauchy stress (tension positive); in 2D its in-plane components.
    pub stress: Tensor<D>,
    /// The out-of-plane normal stress `sigma_zz` of plane strain (2D); zero
    /// in 1D and 3D.
    pub stress_zz: f64,
    /// Solid or gas.
    pub phase: Phase,
}

impl<const D: usize> MaterialState<D> {
    /// A point in `phase` carrying no stress.
    pub fn unstressed(phase: Phase) -> Self {
        Self {
            stress: Tensor::zeros(),
            stress_zz: 0.0,
            phase,
        }
    }

    /// Zero the stress (`stress` and `sigma_zz`) and set `phase`.
    pub fn release_stress(&mut self, phase: Phase) {
        self.stress = Tensor::zeros();
        self.stress_zz = 0.0;
        self.phase = phase;
    }

    /// The equivalent shear stress `tau = sqrt(J2) = |dev sigma| / sqrt(2)`
    /// of the full stress (with `sigma_zz` in 2D; uniaxial in 1D, where
    /// `tau = |sigma_xx| / sqrt(3)`).
    pub fn shear_stress(&self) -> f64 {
        let t = crate::full_stress(self);
        let p = -t.trace() / 3.0;
        let dev = t + Tensor::<3>::identity() * p;
        (0.5 * dev.double_dot(&dev)).sqrt()
    }

    /// The pressure `p = -(sigma_xx + sigma_yy + sigma_zz) / 3` of the full
    /// stress (compression positive): `-sigma_xx / 3` in 1D, with `sigma_zz`
    /// in 2D.
    pub fn pressure(&self) -> f64 {
        -(self.stress.trace() + self.stress_zz) / 3.0
    }
}

/// The most internal variables any of `models` names: how many a solver
/// keeps per point for a run of them.
pub fn most_internal_variables<const D: usize, M: ConstitutiveModel<D>>(models: &[M]) -> usize {
    models
        .iter()
        .map(|m| m.internal_variables().len())
        .max()
        .unwrap_or(0)
}

/// A constitutive model: updates a material point's state over one step.
///
/// Implement it in any crate; nothing else of granmpm is needed. It is
/// `Sync`: a solver may update many points with one model on several
/// threads.
///
/// A point's state is its [`MaterialState`] and its internal variables:
/// `internal`, a slice of exactly as many values as the model names in
/// [`ConstitutiveModel::internal_variables`] (empty for a model that keeps
/// none), all zero when the point is made. The solver keeps them, as many
/// per point as its materials need; a model keeps as many as it names.
pub trait ConstitutiveModel<const D: usize>: Sync {
    /// The state of a fresh, unstressed material point at `density`.
    fn initial_state(&self, density: f64) -> MaterialState<D>;

    /// Update `state` and the point's `internal` variables over one step
    /// with its `kinematics`.
    fn update(
        &self,
        kinematics: &Kinematics<D>,
        state: &mut MaterialState<D>,
        internal: &mut [f64],
    );

    /// The consistent tangent of [`ConstitutiveModel::update`]: the
    /// derivative of the updated stress with respect to the step's
    /// displacement-gradient increment `H = L dt`, at `kinematics`, from the
    /// state `before` the step and its `internal` variables then (what an
    /// implicit integrator's Newton iteration needs). By default the
    /// algorithmic tangent by central differences of `update`
    /// ([`StressTangent::central_difference`]); the elastic models give
    /// theirs in closed form.
    fn tangent(
        &self,
        kinematics: &Kinematics<D>,
        before: &MaterialState<D>,
        internal: &[f64],
    ) -> StressTangent<D> {
        StressTangent::central_difference(self, kinematics, before, internal)
    }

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

    /// The names of the model's internal variables, in the order they take
    /// in the `internal` slice its methods are given (as many as it needs);
    /// none by default.
    fn internal_variables(&self) -> &'static [&'static str] {
        &[]
    }

    /// The point loses contact (it turns gas, or a cut-off frees it): zero
    /// stress and `phase`; the model keeps what it accumulates in
    /// `internal` (the default keeps every internal variable; a rate such
    /// as the inertial number is zeroed).
    fn release(&self, state: &mut MaterialState<D>, _internal: &mut [f64], phase: Phase) {
        state.release_stress(phase);
    }

    /// Whether the model is defined in dimension `D` (the pressure-dependent
    /// plastic models need the lateral stresses that 1D does not keep).
    fn supports_dimension(&self) -> bool {
        true
    }
}
