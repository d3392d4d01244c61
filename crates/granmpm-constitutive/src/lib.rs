//! Constitutive models for granular material through its solid and gaseous
//! (disconnected) states.
//!
//! A [`ConstitutiveModel`] updates a material point's [`MaterialState`]
//! (stress and [`Phase`]) from its [`Kinematics`] over one time step. The
//! models:
//!
//! * [`LinearElastic`]: rate form, `sigma <- sigma + E d_eps` in 1D
//!   (`d_eps = L dt`), isotropic Hooke `sigma <- sigma + lambda tr(d_eps) I + 2 mu d_eps`
//!   with the Jaumann spin in 2D and 3D;
//! * [`NeoHookean`]: compressible hyperelasticity from `F`,
//!   `sigma = (mu / J)(F F^T - I) + (lambda ln J / J) I` (1D: `lambda ln F / F + mu (F - 1/F)`);
//! * [`DruckerPrager`]: perfectly plastic, the cone matched to Mohr-Coulomb
//!   in plane strain, non-associated flow, exact return to the cone or its
//!   apex, a tension cut-off;
//! * [`MuI`]: the mu(I) rheology of dense granular flow in Dunatunga &
//!   Kamrin's return (zero stress when the trial pressure is not positive);
//! * [`StressFree`]: `sigma = 0` always (a gas);
//! * [`DensitySwitch`] (Dunatunga & Kamrin): with `rho = m / V`, gas with zero
//!   stress when `rho < rho_c`, otherwise the solid model (any
//!   [`SolidModel`]). A point that turns from gas to solid starts again from
//!   zero stress, since a gas carries none; its internal variables (such as
//!   the plastic strain) are kept.
//!
//! The plastic models work on the full 3 x 3 stress ([`full_stress`]: in
//! plane strain with `sigma_zz`) and are defined in 2D and 3D
//! ([`ConstitutiveModel::supports_dimension`]). A model names its internal
//! variables ([`ConstitutiveModel::internal_variables`]), as many as it
//! needs; they are given to its methods as a slice beside the
//! [`MaterialState`].
//!
//! [`MaterialModel`] gathers the built-in models in one serialisable enum.
//!
//! **Depends on:** `granmpm-math`, `serde`, `thiserror`; no other granmpm crate
//! (a downstream crate may use this one alone).
//!
//! ```
//! use granmpm_constitutive::{ConstitutiveModel, DensitySwitch, Kinematics, LinearElastic, Phase};
//! use granmpm_math::Tensor;
//! let model = DensitySwitch::new(1400.0, LinearElastic::new(1.0e5, 0.0)?)?;
//! let mut state = model.initial_state(1500.0);
//! let internal = &mut []; // a linear elastic solid keeps no internal variables
//! assert_eq!(state.phase, Phase::Solid);
//! // Stretch at L = 10 /s for dt = 2e-5 s: d_eps = 2e-4, sigma = E d_eps = 20 Pa.
//! let kin = Kinematics { velocity_gradient: Tensor::new([[10.0]]),
//!     deformation_gradient: Tensor::new([[1.0002]]), dt: 2e-5, density: 1500.0 / 1.0002 };
//! model.update(&kin, &mut state, internal);
//! assert!((state.stress[(0, 0)] - 20.0).abs() < 1e-9);
//! // Below the critical density the point is a gas and carries no stress.
//! let kin = Kinematics { density: 1399.0, ..kin };
//! model.update(&kin, &mut state, internal);
//! assert_eq!((state.phase, state.stress[(0, 0)]), (Phase::Gas, 0.0));
//! # Ok::<(), granmpm_constitutive::ModelError>(())
//! ```

mod density_switch;
mod drucker_prager;
mod error;
mod full_stress;
mod linear_elastic;
mod material_model;
mod model;
mod mu_i;
mod neo_hookean;
mod solid_model;
mod stress_free;
mod tangent;

pub use density_switch::DensitySwitch;
pub use drucker_prager::DruckerPrager;
pub use error::ModelError;
pub use full_stress::full_stress;
pub use linear_elastic::LinearElastic;
pub use material_model::MaterialModel;
pub use model::{most_internal_variables, ConstitutiveModel, Kinematics, MaterialState, Phase};
pub use mu_i::MuI;
pub use neo_hookean::NeoHookean;
pub use solid_model::SolidModel;
pub use stress_free::StressFree;
pub use tangent::StressTangent;

/// The range a positive model parameter (a modulus, a density, a grain
/// size, a friction coefficient, ...) must lie in: wide enough for any
/// consistent units (SI, or a problem made dimensionless), narrow enough
/// that the products a step forms of a few of them (stresses, energies,
/// forces) stay finite and normal. A subnormal value (below 2.2e-308) has
/// lost its precision, and `1e300` Pa with a density of `1e308` overflows
/// the kinetic energy: both are refused by name, not run into NaN.
pub const PARAMETER_RANGE: std::ops::RangeInclusive<f64> = 1e-100..=1e100;

/// [`PARAMETER_RANGE`] in words, as errors give it.
const PARAMETER_RANGE_WORDS: &str = "[1e-100, 1e100] (a positive physical quantity)";

/// Check that a model parameter is finite, strictly positive and in
/// [`PARAMETER_RANGE`].
pub(crate) fn positive(parameter: &'static str, value: f64) -> Result<f64, ModelError> {
    if !value.is_finite() {
        Err(ModelError::NotFinite { parameter, value })
    } else if value <= 0.0 {
        Err(ModelError::NotPositive { parameter, value })
    } else if !PARAMETER_RANGE.contains(&value) {
        Err(ModelError::OutOfRange {
            parameter,
            value,
            range: PARAMETER_RANGE_WORDS,
        })
    } else {
        Ok(value)
    }
}
