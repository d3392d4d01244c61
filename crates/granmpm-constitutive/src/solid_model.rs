//! The solids a density switch can wrap, in one serialisable enum.

use crate::StressTangent;
use crate::{
    ConstitutiveModel, DruckerPrager, Kinematics, LinearElastic, MaterialState, MuI, NeoHookean,
    Phase,
};
use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// Declares [`SolidModel`] from the list of solid models, each with the
/// name scenario files use: the enum, its names, the conversions and the
/// dispatch of [`ConstitutiveModel`]. Adding a solid model is its line in
/// the list below.
macro_rules! solid_models {
    ($($(#[$doc:meta])* $model:ident = $name:literal,)*) => {
        /// The solid above the critical density of a [`crate::DensitySwitch`]:
        /// one of the built-in solid models, dispatched statically.
        ///
        /// Serialised externally tagged (`{"drucker-prager": {...}}`).
        #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
        pub enum SolidModel {
            $($(#[$doc])* #[serde(rename = $name)] $model($model),)*
        }

        impl SolidModel {
            /// Every solid model's name as scenarios spell it.
            pub const NAMES: &'static [&'static str] = &[$($name),*];

            /// The model's name as scenarios spell it (`linear-elastic`, ...).
            pub fn name(&self) -> &'static str {
                match self {
                    $(SolidModel::$model(_) => $name,)*
                }
            }
        }

        $(
            impl From<$model> for SolidModel {
                fn from(m: $model) -> Self {
                    Self::$model(m)
                }
            }

            impl From<$model> for crate::MaterialModel {
                fn from(m: $model) -> Self {
                    Self::Solid(m.into())
                }
            }
        )*

        impl<const D: usize> ConstitutiveModel<D> for SolidModel {
            fn initial_state(&self, density: f64) -> MaterialState<D> {
                match self {
                    $(SolidModel::$model(m) => m.initial_state(density),)*
                }
            }

            // Inlined into the solver's loop over points: the dispatch costs a
            // call per point-step otherwise (a third of a 1D elastic update).
            #[inline(always)]
            fn update(&self, k: &Kinematics<D>, state: &mut MaterialState<D>, internal: &mut [f64]) {
                match self {
                    $(SolidModel::$model(m) => m.update(k, state, internal),)*
                }
            }

            fn tangent(
                &self,
                k: &Kinematics<D>,
                before: &MaterialState<D>,
                internal: &[f64],
            ) -> StressTangent<D> {
                match self {
                    $(SolidModel::$model(m) => m.tangent(k, before, internal),)*
                }
            }

            fn wave_speed(&self, density: f64) -> f64 {
                match self {
                    $(SolidModel::$model(m) => ConstitutiveModel::<D>::wave_speed(m, density),)*
                }
            }

            fn strain_energy(&self, state: &MaterialState<D>, f: &Tensor<D>, v: f64, v0: f64) -> f64 {
                match self {
                    $(SolidModel::$model(m) => m.strain_energy(state, f, v, v0),)*
                }
            }

            fn internal_variables(&self) -> &'static [&'static str] {
                match self {
                    $(SolidModel::$model(m) => ConstitutiveModel::<D>::internal_variables(m),)*
                }
            }

            fn release(&self, state: &mut MaterialState<D>, internal: &mut [f64], phase: Phase) {
                match self {
                    $(SolidModel::$model(m) => m.release(state, internal, phase),)*
                }
            }

            fn supports_dimension(&self) -> bool {
                match self {
                    $(SolidModel::$model(m) => ConstitutiveModel::<D>::supports_dimension(m),)*
                }
            }
        }
    };
}

solid_models! {
    /// See [`LinearElastic`].
    LinearElastic = "linear-elastic",
    /// See [`NeoHookean`].
    NeoHookean = "neo-hookean",
    /// See [`DruckerPrager`].
    DruckerPrager = "drucker-prager",
    /// See [`MuI`].
    MuI = "mu-i",
}
