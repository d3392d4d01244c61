//! The built-in models in one serialisable enum.

use crate::{
    ConstitutiveModel, DensitySwitch, Kinematics, LinearElastic, MaterialState, NeoHookean,
    StressFree,
};
use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// One of the built-in constitutive models, dispatched statically.
///
/// Serialised externally tagged (`{"density-switch": {...}}`), which
/// non-self-describing formats such as bincode can read back.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MaterialModel {
    /// See [`LinearElastic`].
    LinearElastic(LinearElastic),
    /// See [`NeoHookean`].
    NeoHookean(NeoHookean),
    /// See [`StressFree`].
    StressFree(StressFree),
    /// See [`DensitySwitch`] (around a linear elastic solid).
    DensitySwitch(DensitySwitch<LinearElastic>),
}

impl From<LinearElastic> for MaterialModel {
    fn from(m: LinearElastic) -> Self {
        Self::LinearElastic(m)
    }
}

impl From<NeoHookean> for MaterialModel {
    fn from(m: NeoHookean) -> Self {
        Self::NeoHookean(m)
    }
}

impl From<StressFree> for MaterialModel {
    fn from(m: StressFree) -> Self {
        Self::StressFree(m)
    }
}

impl From<DensitySwitch<LinearElastic>> for MaterialModel {
    fn from(m: DensitySwitch<LinearElastic>) -> Self {
        Self::DensitySwitch(m)
    }
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            MaterialModel::LinearElastic($m) => $e,
            MaterialModel::NeoHookean($m) => $e,
            MaterialModel::StressFree($m) => $e,
            MaterialModel::DensitySwitch($m) => $e,
        }
    };
}

impl<const D: usize> ConstitutiveModel<D> for MaterialModel {
    fn initial_state(&self, density: f64) -> MaterialState<D> {
        dispatch!(self, m => m.initial_state(density))
    }

    #[inline]
    fn update(&self, k: &Kinematics<D>, state: &mut MaterialState<D>) {
        dispatch!(self, m => m.update(k, state))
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
}
