//! The density switch of Dunatunga & Kamrin.

use crate::{
    positive, ConstitutiveModel, Kinematics, LinearElastic, MaterialState, ModelError, Phase,
    StressTangent,
};
use granmpm_math::Tensor;
use serde::{Deserialize, Serialize};

/// Gas below a critical density, a solid model above it.
///
/// With `rho = m / V` at the end of the step:
/// * `rho < rho_c`: gas, `sigma = 0`;
/// * `rho >= rho_c`: solid, `sigma` updated by the solid model. A point that
///   was gas had zero stress, so a point that turns solid starts from zero.
///
/// With `no_tension` (off by default; Dunatunga & Kamrin's own code does it),
/// a solid whose trial pressure `p = -(sigma_xx + sigma_yy + sigma_zz) / 3`
/// ([`MaterialState::pressure`]) is not positive has its stress set to zero
/// (it stays solid). The paper's solid carries tension
/// until it disconnects, hence the default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DensitySwitchSpec<S>", into = "DensitySwitchSpec<S>")]
#[serde(bound(
    serialize = "S: Serialize + Clone",
    deserialize = "S: Deserialize<'de>"
))]
pub struct DensitySwitch<S = LinearElastic> {
    critical_density: f64,
    solid: S,
    no_tension: bool,
}

/// The serialised form, checked on the way in.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DensitySwitchSpec<S> {
    critical_density: f64,
    solid: S,
    #[serde(default)]
    no_tension: bool,
}

impl<S> TryFrom<DensitySwitchSpec<S>> for DensitySwitch<S> {
    type Error = ModelError;
    fn try_from(s: DensitySwitchSpec<S>) -> Result<Self, ModelError> {
        Ok(Self::new(s.critical_density, s.solid)?.with_no_tension(s.no_tension))
    }
}

impl<S> From<DensitySwitch<S>> for DensitySwitchSpec<S> {
    fn from(m: DensitySwitch<S>) -> Self {
        Self {
            critical_density: m.critical_density,
            solid: m.solid,
            no_tension: m.no_tension,
        }
    }
}

impl<S> DensitySwitch<S> {
    /// A switch at `critical_density > 0` around the `solid` model, tension allowed.
    pub fn new(critical_density: f64, solid: S) -> Result<Self, ModelError> {
        positive("critical_density", critical_density)?;
        Ok(Self {
            critical_density,
            solid,
            no_tension: false,
        })
    }

    /// The same switch, with the no-tension cut-off on or off.
    pub fn with_no_tension(mut self, no_tension: bool) -> Self {
        self.no_tension = no_tension;
        self
    }

    /// Whether the no-tension cut-off is on.
    pub fn no_tension(&self) -> bool {
        self.no_tension
    }

    /// The solid model.
    pub fn solid(&self) -> &S {
        &self.solid
    }

    /// The same switch around `f(solid)`.
    pub fn map_solid<T>(self, f: impl FnOnce(S) -> T) -> DensitySwitch<T> {
        DensitySwitch {
            critical_density: self.critical_density,
            solid: f(self.solid),
            no_tension: self.no_tension,
        }
    }

    /// The phase at `density`: gas strictly below `rho_c`.
    pub fn phase_at(&self, density: f64) -> Phase {
        if density < self.critical_density {
            Phase::Gas
        } else {
            Phase::Solid
        }
    }
}

impl<const D: usize, S: ConstitutiveModel<D>> ConstitutiveModel<D> for DensitySwitch<S> {
    fn initial_state(&self, density: f64) -> MaterialState<D> {
        MaterialState::unstressed(self.phase_at(density))
    }

    #[inline(always)]
    fn update(&self, k: &Kinematics<D>, state: &mut MaterialState<D>, internal: &mut [f64]) {
        match self.phase_at(k.density) {
            Phase::Gas => self.solid.release(state, internal, Phase::Gas),
            Phase::Solid => {
                if state.phase == Phase::Gas {
                    state.release_stress(Phase::Solid);
                }
                self.solid.update(k, state, internal);
                state.phase = Phase::Solid;
                if self.no_tension && state.pressure() <= 0.0 {
                    self.solid.release(state, internal, Phase::Solid);
                }
            }
        }
    }

    /// Zero for a gas (and for a point the tension cut-off releases);
    /// otherwise the solid's, from the state its update starts from (zero
    /// stress for a point that was a gas). The jump at `rho_c` is not
    /// differentiated.
    fn tangent(
        &self,
        k: &Kinematics<D>,
        before: &MaterialState<D>,
        internal: &[f64],
    ) -> StressTangent<D> {
        match self.phase_at(k.density) {
            Phase::Gas => StressTangent::zeros(),
            Phase::Solid => {
                let mut start = *before;
                if start.phase == Phase::Gas {
                    start.release_stress(Phase::Solid);
                }
                if self.no_tension {
                    let mut after = start;
                    self.solid.update(k, &mut after, &mut internal.to_vec());
                    if after.pressure() <= 0.0 {
                        return StressTangent::zeros();
                    }
                }
                self.solid.tangent(k, &start, internal)
            }
        }
    }

    fn wave_speed(&self, density: f64) -> f64 {
        self.solid.wave_speed(density)
    }

    /// The solid's strain energy; zero for a gas.
    fn strain_energy(&self, state: &MaterialState<D>, f: &Tensor<D>, v: f64, v0: f64) -> f64 {
        match state.phase {
            Phase::Gas => 0.0,
            Phase::Solid => self.solid.strain_energy(state, f, v, v0),
        }
    }

    fn critical_density(&self) -> Option<f64> {
        Some(self.critical_density)
    }

    fn internal_variables(&self) -> &'static [&'static str] {
        self.solid.internal_variables()
    }

    fn supports_dimension(&self) -> bool {
        self.solid.supports_dimension()
    }
}
