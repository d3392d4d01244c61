//! The built-in models in one serialisable enum.

use crate::StressTangent;
use crate::{
    ConstitutiveModel, DensitySwitch, Kinematics, LinearElastic, MaterialState, Phase, SolidModel,
    StressFree,
};
use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// One of the built-in constitutive models, dispatched statically: a
/// solid on its own, a gas, or a density switch around a solid. The solids
/// are listed once, in [`SolidModel`]; a solid model converts into this
/// enum with `From`.
///
/// Serialised externally tagged (`{"density-switch": {...}}`,
/// `{"solid": {"mu-i": {...}}}`), which non-self-describing formats such
/// as bincode can read back.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MaterialModel {
    /// A solid with no gas state (see [`SolidModel`]).
    Solid(SolidModel),
    /// See [`StressFree`].
    StressFree(StressFree),
    /// See [`DensitySwitch`], around any [`SolidModel`].
    DensitySwitch(DensitySwitch<SolidModel>),
}

impl From<StressFree> for MaterialModel {
    fn from(m: StressFree) -> Self {
        Self::StressFree(m)
    }
}

impl From<DensitySwitch<SolidModel>> for MaterialModel {
    fn from(m: DensitySwitch<SolidModel>) -> Self {
        Self::DensitySwitch(m)
    }
}

/// A solid model on its own (without a density switch).
impl From<SolidModel> for MaterialModel {
    fn from(m: SolidModel) -> Self {
        Self::Solid(m)
    }
}

/// A switch around a linear elastic solid (the paper's material).
impl From<DensitySwitch<LinearElastic>> for MaterialModel {
    fn from(m: DensitySwitch<LinearElastic>) -> Self {
        Self::DensitySwitch(m.map_solid(SolidModel::from))
    }
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            MaterialModel::Solid($m) => $e,
            MaterialModel::StressFree($m) => $e,
            MaterialModel::DensitySwitch($m) => $e,
        }
    };
}

impl<const D: usize> ConstitutiveModel<D> for MaterialModel {
    fn initial_state(&self, density: f64) -> MaterialState<D> {
        dispatch!(self, m => m.initial_state(density))
    }

    // Inlined into the solver's loop over points: the dispatch costs a
    // call per point-step otherwise (a third of a 1D elastic update).
    #[inline(always)]
    fn update(&self, k: &Kinematics<D>, state: &mut MaterialState<D>, internal: &mut [f64]) {
        dispatch!(self, m => m.update(k, state, internal))
    }

    fn tangent(
        &self,
        k: &Kinematics<D>,
        before: &MaterialState<D>,
        internal: &[f64],
    ) -> StressTangent<D> {
        dispatch!(self, m => m.tangent(k, before, internal))
    }

    fn wave_speed(&self, density: f64) -> f64 {
        dispatch!(self, m => <_ as ConstitutiveModel<D>>::wave_speed(m, density))
    }

    fn critical_density(&self) -> Option<f64> {
        dispatch!(self, m => <_ as ConstitutiveModel<D>>::critical_density(m))
    }

    fn strain_energy(&self, state: &MaterialState<D>, f: &Tensor<D>, v: f64, v0: f64) -> f64 {
        dispatch!(self, m => m.strain_energy(state, f, v, v0))
    }

    fn internal_variables(&self) -> &'static [&'static str] {
        dispatch!(self, m => <_ as ConstitutiveModel<D>>::internal_variables(m))
    }

    fn release(&self, state: &mut MaterialState<D>, internal: &mut [f64], phase: Phase) {
        dispatch!(self, m => m.release(state, internal, phase))
    }

    fn supports_dimension(&self) -> bool {
        dispatch!(self, m => <_ as ConstitutiveModel<D>>::supports_dimension(m))
    }
}
