//! `[[materials]]`: each spec checked and made into a [`MaterialModel`].

use super::build::Ctx;
use super::schema::*;
use crate::ScenarioError;
use granmpm_constitutive::{
    ConstitutiveModel, DensitySwitch, DruckerPrager, LinearElastic, MaterialModel, ModelError, MuI,
    NeoHookean, SolidModel, StressFree,
};

/// The keys of one model's parameters (beyond `name` and `model`).
fn parameters(kind: ModelKind) -> &'static [&'static str] {
    const ELASTIC: &[&str] = &["youngs_modulus", "poisson_ratio"];
    match kind {
        ModelKind::LinearElastic | ModelKind::NeoHookean => ELASTIC,
        ModelKind::DruckerPrager => &[
            "youngs_modulus",
            "poisson_ratio",
            "friction_angle",
            "dilatancy_angle",
            "cohesion",
            "tensile_strength",
        ],
        ModelKind::MuI => &[
            "youngs_modulus",
            "poisson_ratio",
            "mu_s",
            "mu_2",
            "i0",
            "grain_diameter",
            "grain_density",
        ],
        ModelKind::StressFree => &[],
        ModelKind::DensitySwitch => &["critical_density", "no_tension", "solid"],
    }
}

impl MaterialSpec {
    /// The parameter keys given, by name.
    fn given(&self) -> [(&'static str, bool); 14] {
        [
            ("solid", self.solid.is_some()),
            ("youngs_modulus", self.youngs_modulus.is_some()),
            ("poisson_ratio", self.poisson_ratio.is_some()),
            ("critical_density", self.critical_density.is_some()),
            ("no_tension", self.no_tension.is_some()),
            ("friction_angle", self.friction_angle.is_some()),
            ("dilatancy_angle", self.dilatancy_angle.is_some()),
            ("cohesion", self.cohesion.is_some()),
            ("tensile_strength", self.tensile_strength.is_some()),
            ("mu_s", self.mu_s.is_some()),
            ("mu_2", self.mu_2.is_some()),
            ("i0", self.i0.is_some()),
            ("grain_diameter", self.grain_diameter.is_some()),
            ("grain_density", self.grain_density.is_some()),
        ]
    }
}

/// Checks of material `i` of a scenario file.
struct Check<'a, 'b> {
    ctx: &'a Ctx<'b>,
    i: usize,
    m: &'a MaterialSpec,
    dimension: usize,
}

impl Check<'_, '_> {
    fn key(&self, k: &str) -> String {
        format!("materials[{}].{k}", self.i)
    }

    fn error(&self, k: &str, message: impl Into<String>) -> ScenarioError {
        self.ctx.key(self.key(k), message)
    }

    fn model_error(&self, e: ModelError) -> ScenarioError {
        match e {
            ModelError::NotFinite { parameter, value } => self.error(
                parameter,
                format!("must be finite, got {}", granmpm_math::Number(value)),
            ),
            ModelError::NotPositive { parameter, value } => self.error(
                parameter,
                format!("must be > 0, got {}", granmpm_math::Number(value)),
            ),
            ModelError::OutOfRange {
                parameter,
                value,
                range,
            } => self.error(
                parameter,
                format!("must lie in {range}, got {}", granmpm_math::Number(value)),
            ),
            ModelError::PoissonRatio(nu) => self.error(
                "poisson_ratio",
                format!("must lie in (-1, 0.5), got {}", granmpm_math::Number(nu)),
            ),
        }
    }

    /// A parameter the model needs.
    fn needs(&self, k: &str, kind: ModelKind, v: Option<f64>) -> Result<f64, ScenarioError> {
        v.ok_or_else(|| self.error(k, format!("missing: model \"{}\" needs it", kind.name())))
    }

    /// Every key given is one `kinds` use.
    fn only(&self, kinds: &[ModelKind]) -> Result<(), ScenarioError> {
        for (k, given) in self.m.given() {
            if given && !kinds.iter().any(|&kind| parameters(kind).contains(&k)) {
                let named = kinds
                    .iter()
                    .map(|k| format!("\"{}\"", k.name()))
                    .collect::<Vec<_>>()
                    .join(" with solid ");
                return Err(self.error(k, format!("model {named} takes no {k}")));
            }
        }
        Ok(())
    }

    fn elastic(&self, kind: ModelKind) -> Result<LinearElastic, ScenarioError> {
        let e = self.needs("youngs_modulus", kind, self.m.youngs_modulus)?;
        let nu = match (self.m.poisson_ratio, self.dimension) {
            (Some(nu), _) => nu,
            (None, 1) => 0.0,
            (None, d) => {
                return Err(self.error("poisson_ratio", format!("missing: needed in {d}D")))
            }
        };
        LinearElastic::new(e, nu).map_err(|e| self.model_error(e))
    }

    /// A solid model of `kind`, made from the spec's keys.
    fn solid(&self, kind: ModelKind) -> Result<SolidModel, ScenarioError> {
        let m = self.m;
        let model: SolidModel = match kind {
            ModelKind::LinearElastic => self.elastic(kind)?.into(),
            ModelKind::NeoHookean => {
                let e = self.elastic(kind)?;
                NeoHookean::new(e.youngs_modulus(), e.poisson_ratio())
                    .map_err(|e| self.model_error(e))?
                    .into()
            }
            ModelKind::DruckerPrager => {
                let phi = self.needs("friction_angle", kind, m.friction_angle)?;
                let dp = DruckerPrager::new(
                    self.elastic(kind)?,
                    phi,
                    m.dilatancy_angle.unwrap_or(0.0),
                    m.cohesion.unwrap_or(0.0),
                )
                .map_err(|e| self.model_error(e))?;
                match m.tensile_strength {
                    Some(t) => dp.with_tensile_strength(t),
                    None => Ok(dp),
                }
                .map_err(|e| self.model_error(e))?
                .into()
            }
            ModelKind::MuI => MuI::new(
                self.elastic(kind)?,
                self.needs("mu_s", kind, m.mu_s)?,
                self.needs("mu_2", kind, m.mu_2)?,
                self.needs("i0", kind, m.i0)?,
                self.needs("grain_diameter", kind, m.grain_diameter)?,
                self.needs("grain_density", kind, m.grain_density)?,
            )
            .map_err(|e| self.model_error(e))?
            .into(),
            ModelKind::StressFree | ModelKind::DensitySwitch => {
                return Err(self.error(
                    "solid",
                    format!(
                        "must be a solid model (linear-elastic, neo-hookean, drucker-prager or mu-i), got \"{}\"",
                        kind.name()
                    ),
                ))
            }
        };
        Ok(model)
    }

    fn model(&self) -> Result<MaterialModel, ScenarioError> {
        let m = self.m;
        let model: MaterialModel = match m.model {
            ModelKind::StressFree => {
                self.only(&[ModelKind::StressFree])?;
                StressFree.into()
            }
            ModelKind::DensitySwitch => {
                let solid_kind = m.solid.unwrap_or(ModelKind::LinearElastic);
                let solid = self.solid(solid_kind)?;
                self.only(&[ModelKind::DensitySwitch, solid_kind])?;
                let rho_c = self.needs("critical_density", m.model, m.critical_density)?;
                DensitySwitch::new(rho_c, solid)
                    .map_err(|e| self.model_error(e))?
                    .with_no_tension(m.no_tension.unwrap_or(false))
                    .into()
            }
            kind => {
                self.only(&[kind])?;
                match self.solid(kind)? {
                    SolidModel::LinearElastic(s) => s.into(),
                    SolidModel::NeoHookean(s) => s.into(),
                    SolidModel::DruckerPrager(s) => s.into(),
                    SolidModel::MuI(s) => s.into(),
                }
            }
        };
        Ok(model)
    }
}

/// Check every `[[materials]]` spec and make its model, for dimension `D`.
pub(super) fn materials<const D: usize>(
    specs: &[MaterialSpec],
    ctx: &Ctx,
) -> Result<Vec<MaterialModel>, ScenarioError> {
    if specs.is_empty() {
        return Err(ctx.key("materials", "the scenario defines no material"));
    }
    let mut out = Vec::new();
    for (i, m) in specs.iter().enumerate() {
        let check = Check {
            ctx,
            i,
            m,
            dimension: D,
        };
        if specs[..i].iter().any(|o| o.name == m.name) {
            return Err(check.error("name", format!("\"{}\" is defined twice", m.name)));
        }
        let model = check.model()?;
        if !ConstitutiveModel::<D>::supports_dimension(&model) {
            let key = if m.model == ModelKind::DensitySwitch {
                "solid"
            } else {
                "model"
            };
            return Err(check.error(
                key,
                "is not defined in 1D, which keeps no lateral stress: drucker-prager and mu-i need 2D or 3D",
            ));
        }
        out.push(model);
    }
    Ok(out)
}
