//! `[[materials]]`: each spec checked and made into a [`MaterialModel`].

use super::build::Ctx;
use super::schema::*;
use crate::ScenarioError;
use granmpm_constitutive::{
    ConstitutiveModel, DensitySwitch, LinearElastic, MaterialModel, ModelError, SolidModel,
    StressFree,
};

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

    /// The elastic constants of a `model` (Poisson's ratio 0 in 1D when
    /// absent, needed in 2D and 3D).
    fn elastic(
        &self,
        youngs_modulus: f64,
        nu: Option<f64>,
    ) -> Result<LinearElastic, ScenarioError> {
        let nu = match (nu, self.dimension) {
            (Some(nu), _) => nu,
            (None, 1) => 0.0,
            (None, d) => {
                return Err(self.error("poisson_ratio", format!("missing: needed in {d}D")))
            }
        };
        LinearElastic::new(youngs_modulus, nu).map_err(|e| self.model_error(e))
    }

    /// The solid model `spec` names, made from its keys by its
    /// [`SolidSpec`]: the elastic constants checked here, the rest by the
    /// model's constructor.
    fn solid(&self, spec: &ModelSpec) -> Result<SolidModel, ScenarioError> {
        let Some(solid) = spec.as_solid() else {
            return Err(self.error(
                "solid",
                format!(
                    "must be a solid model ({}), got \"{}\"",
                    super::material_spec::solid_names(),
                    spec.name()
                ),
            ));
        };
        let (youngs_modulus, nu) = solid.elastic();
        solid
            .model(self.elastic(youngs_modulus, nu)?)
            .map_err(|e| self.model_error(e))
    }

    fn model(&self) -> Result<MaterialModel, ScenarioError> {
        let model: MaterialModel = match &self.m.model {
            ModelSpec::StressFree(StressFreeSpec {}) => StressFree.into(),
            ModelSpec::DensitySwitch(s) => {
                DensitySwitch::new(s.critical_density, self.solid(&s.solid)?)
                    .map_err(|e| self.model_error(e))?
                    .with_no_tension(s.no_tension)
                    .into()
            }
            solid => self.solid(solid)?.into(),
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
            let key = if matches!(m.model, ModelSpec::DensitySwitch(_)) {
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
