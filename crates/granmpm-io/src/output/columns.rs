//! The per-point quantities written beside the stress: pressure, shear
//! stress and the material models' internal variables.

use granmpm_constitutive::{ConstitutiveModel, MaterialModel};
use granmpm_solver::MaterialPoints;

/// The internal-variable columns of a run: the names of every material's
/// internal variables, each once, in the order they first appear; and per
/// material, where each column's value sits in its points' state.
#[derive(Clone, Debug, Default)]
pub(super) struct InternalColumns {
    pub(super) names: Vec<&'static str>,
    /// `slot[material][column]`: index in its points' internal variables, or none
    /// (the column is zero for that material's points).
    slot: Vec<Vec<Option<usize>>>,
}

impl InternalColumns {
    /// The columns for `materials` in dimension `D`.
    pub(super) fn of<const D: usize>(materials: &[MaterialModel]) -> Self {
        let mut names: Vec<&'static str> = Vec::new();
        for m in materials {
            for &name in ConstitutiveModel::<D>::internal_variables(m) {
                if !names.contains(&name) {
                    names.push(name);
                }
            }
        }
        let slot = materials
            .iter()
            .map(|m| {
                let own = ConstitutiveModel::<D>::internal_variables(m);
                names
                    .iter()
                    .map(|n| own.iter().position(|o| o == n))
                    .collect()
            })
            .collect();
        Self { names, slot }
    }

    /// Column `c`'s value for point `k`.
    pub(super) fn value<const D: usize>(&self, pts: &MaterialPoints<D>, k: usize, c: usize) -> f64 {
        self.slot
            .get(pts.material(k))
            .and_then(|s| s[c])
            .map_or(0.0, |i| pts.internal(k)[i])
    }
}
