//! The stress-free gas.

use crate::{ConstitutiveModel, Kinematics, MaterialState, Phase, StressTangent};
use serde::{Deserialize, Serialize};

/// A gas that carries no stress at any density: `sigma = 0`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StressFree;

impl<const D: usize> ConstitutiveModel<D> for StressFree {
    fn initial_state(&self, _density: f64) -> MaterialState<D> {
        MaterialState::unstressed(Phase::Gas)
    }

    #[inline]
    fn update(&self, _k: &Kinematics<D>, state: &mut MaterialState<D>, _internal: &mut [f64]) {
        *state = MaterialState::unstressed(Phase::Gas);
    }

    /// Zero: the stress does not depend on the motion.
    fn tangent(
        &self,
        _k: &Kinematics<D>,
        _before: &MaterialState<D>,
        _internal: &[f64],
    ) -> StressTangent<D> {
        StressTangent::zeros()
    }

    fn wave_speed(&self, _density: f64) -> f64 {
        0.0
    }
}
