//! The solids a density switch can wrap, in one serialisable enum.

use crate::StressTangent;
use crate::{
    ConstitutiveModel, DruckerPrager, Kinematics, LinearElastic, MaterialState, MuI, NeoHookean,
    Phase,
};
use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// The solid above the critical density of a [`crate::DensitySwitch`]:
/// one of the built-in solid models, dispatched statically.
///
/// Serialised externally tagged (`{"drucker-prager": {...}}`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolidModel {
    /// See [`LinearElastic`].
    LinearElastic(LinearElastic),
    /// See [`NeoHookean`].
    NeoHookean(NeoHookean),
    /// See [`DruckerPrager`].
    DruckerPrager(DruckerPrager),
    /// See [`MuI`].
    MuI(MuI),
}

impl SolidModel {
    /// The model's name as scenarios spell it (`linear-elastic`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            SolidModel::LinearElastic(_) => "linear-elastic",
            SolidModel::NeoHookean(_) => "neo-hookean",
            SolidModel::DruckerPrager(_) => "drucker-prager",
            SolidModel::MuI(_) => "mu-i",
        }
    }
}

macro_rules! impl_from {
    ($($t:ident),*) => {$(
        impl From<$t> for SolidModel {
            fn from(m: $t) -> Self {
                Self::$t(m)
            }
        }
    )*};
}
impl_from!(LinearElastic, NeoHookean, DruckerPrager, MuI);

macro_rules! dispatch {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            SolidModel::LinearElastic($m) => $e,
            SolidModel::NeoHookean($m) => $e,
            SolidModel::DruckerPrager($m) => $e,
            SolidModel::MuI($m) => $e,
        }
    };
}

impl<const D: usize> ConstitutiveModel<D> for SolidModel {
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
