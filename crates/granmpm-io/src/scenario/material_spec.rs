//! `[[materials]]` as written: a name and a constitutive model, `model =
//! "..."` selecting that model's own spec, whose keys are the only ones it
//! takes (serde refuses any other by name, listing the model's keys). A
//! density switch names its solid with `solid = "..."`, the solid's keys
//! beside its own (`critical_density`, `no_tension`).
//!
//! Adding a solid model: its spec struct here, with its [`SolidSpec`] (its
//! elastic constants and the model it makes), and its line in the list of
//! `model_specs!` (docs/ARCHITECTURE.md).

use granmpm_constitutive::{DruckerPrager, LinearElastic, ModelError, MuI, NeoHookean, SolidModel};
use serde::de::Error as _;
use serde::ser::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `[[materials]]`: the name points refer to and the material's model.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialSpec {
    /// The name points refer to.
    pub name: String,
    /// The model and its parameters.
    pub model: ModelSpec,
}

/// What the spec of a solid model (one a density switch can hold) gives:
/// its elastic constants as written, and the model it makes.
pub trait SolidSpec {
    /// Young's modulus and Poisson's ratio, as written.
    fn elastic(&self) -> (f64, Option<f64>);
    /// The same, to change.
    fn elastic_mut(&mut self) -> (&mut f64, &mut Option<f64>);
    /// The model, from its `elastic` part (made from [`SolidSpec::elastic`]
    /// and checked) and its own keys, checked by the model's constructor.
    fn model(&self, elastic: LinearElastic) -> Result<SolidModel, ModelError>;
}

/// Declares [`ModelSpec`] from the list of solid models' specs, each with
/// the name scenario files give `model` (or a density switch's `solid`),
/// beside the two models that are not solids. Adding a solid model is its
/// spec struct (with its [`SolidSpec`]) and its line in the list below.
macro_rules! model_specs {
    ($($(#[$doc:meta])* $variant:ident($spec:ty) = $name:literal,)*) => {
        /// A constitutive model and its parameters, tagged by `model`.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "model")]
        pub enum ModelSpec {
            $($(#[$doc])* #[serde(rename = $name)] $variant($spec),)*
            /// Zero stress always.
            #[serde(rename = "stress-free")]
            StressFree(StressFreeSpec),
            /// Gas below the critical density, its solid above.
            #[serde(rename = "density-switch")]
            DensitySwitch(DensitySwitchSpec),
        }

        impl ModelSpec {
            /// The solid models' names, as a scenario file writes them.
            pub const SOLIDS: &'static [&'static str] = &[$($name),*];

            /// The name a scenario file uses.
            pub fn name(&self) -> &'static str {
                match self {
                    $(Self::$variant(_) => $name,)*
                    Self::StressFree(_) => "stress-free",
                    Self::DensitySwitch(_) => "density-switch",
                }
            }

            /// The spec as a solid's, if it is one (one a density switch
            /// may hold).
            pub fn as_solid(&self) -> Option<&dyn SolidSpec> {
                match self {
                    $(Self::$variant(s) => Some(s),)*
                    Self::StressFree(_) | Self::DensitySwitch(_) => None,
                }
            }

            /// The same, to change.
            pub fn as_solid_mut(&mut self) -> Option<&mut dyn SolidSpec> {
                match self {
                    $(Self::$variant(s) => Some(s),)*
                    Self::StressFree(_) | Self::DensitySwitch(_) => None,
                }
            }
        }
    };
}

model_specs! {
    /// Linear elasticity (rate form).
    LinearElastic(LinearElasticSpec) = "linear-elastic",
    /// Compressible neo-Hookean.
    NeoHookean(NeoHookeanSpec) = "neo-hookean",
    /// Drucker-Prager elastoplasticity (2D, 3D).
    DruckerPrager(DruckerPragerSpec) = "drucker-prager",
    /// The mu(I) rheology (2D, 3D).
    MuI(MuISpec) = "mu-i",
}

/// The solid models' names in words: `a, b, c or d`.
pub(crate) fn solid_names() -> String {
    match ModelSpec::SOLIDS.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

impl ModelSpec {
    /// Whether it may be a density switch's `solid`.
    pub fn is_solid(&self) -> bool {
        self.as_solid().is_some()
    }

    /// Its Young's modulus and Poisson's ratio, to change (a density
    /// switch's are its solid's; a stress-free model has none).
    pub fn elastic_mut(&mut self) -> Option<(&mut f64, &mut Option<f64>)> {
        match self {
            Self::DensitySwitch(s) => s.solid.elastic_mut(),
            m => m.as_solid_mut().map(|s| s.elastic_mut()),
        }
    }
}

impl MaterialSpec {
    /// The solid model: the density switch's solid, or the model itself.
    pub fn solid(&self) -> &ModelSpec {
        match &self.model {
            ModelSpec::DensitySwitch(s) => &s.solid,
            m => m,
        }
    }

    /// The solid model, to change: as [`MaterialSpec::solid`].
    pub fn solid_mut(&mut self) -> &mut ModelSpec {
        match &mut self.model {
            ModelSpec::DensitySwitch(s) => &mut s.solid,
            m => m,
        }
    }

    /// The density switch's critical density (none for another model).
    pub fn critical_density(&self) -> Option<f64> {
        match &self.model {
            ModelSpec::DensitySwitch(s) => Some(s.critical_density),
            _ => None,
        }
    }

    /// The solid's Young's modulus and Poisson's ratio (none for a
    /// stress-free material).
    pub fn elastic(&self) -> Option<(f64, Option<f64>)> {
        self.solid().as_solid().map(|s| s.elastic())
    }

    /// The solid's mu(I) parameters, when it is mu(I).
    pub fn mu_i(&self) -> Option<&MuISpec> {
        match self.solid() {
            ModelSpec::MuI(s) => Some(s),
            _ => None,
        }
    }

    /// The solid's Drucker-Prager parameters, when it is Drucker-Prager.
    pub fn drucker_prager(&self) -> Option<&DruckerPragerSpec> {
        match self.solid() {
            ModelSpec::DruckerPrager(s) => Some(s),
            _ => None,
        }
    }
}

/// `linear-elastic`: the elastic constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearElasticSpec {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio (needed in 2D and 3D; 0 in 1D when absent).
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
}

impl SolidSpec for LinearElasticSpec {
    fn elastic(&self) -> (f64, Option<f64>) {
        (self.youngs_modulus, self.poisson_ratio)
    }
    fn elastic_mut(&mut self) -> (&mut f64, &mut Option<f64>) {
        (&mut self.youngs_modulus, &mut self.poisson_ratio)
    }
    fn model(&self, elastic: LinearElastic) -> Result<SolidModel, ModelError> {
        Ok(elastic.into())
    }
}

/// `neo-hookean`: the elastic constants, as `linear-elastic`'s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct NeoHookeanSpec(pub LinearElasticSpec);

impl SolidSpec for NeoHookeanSpec {
    fn elastic(&self) -> (f64, Option<f64>) {
        self.0.elastic()
    }
    fn elastic_mut(&mut self) -> (&mut f64, &mut Option<f64>) {
        self.0.elastic_mut()
    }
    fn model(&self, e: LinearElastic) -> Result<SolidModel, ModelError> {
        Ok(NeoHookean::new(e.youngs_modulus(), e.poisson_ratio())?.into())
    }
}

/// `drucker-prager`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DruckerPragerSpec {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio.
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// Friction angle phi (degrees).
    pub friction_angle: f64,
    /// Dilatancy angle psi (degrees; 0 when absent).
    #[serde(default)]
    pub dilatancy_angle: Option<f64>,
    /// Cohesion c (Pa; 0 when absent).
    #[serde(default)]
    pub cohesion: Option<f64>,
    /// Tensile strength (Pa; the cone's apex when absent).
    #[serde(default)]
    pub tensile_strength: Option<f64>,
}

impl SolidSpec for DruckerPragerSpec {
    fn elastic(&self) -> (f64, Option<f64>) {
        (self.youngs_modulus, self.poisson_ratio)
    }
    fn elastic_mut(&mut self) -> (&mut f64, &mut Option<f64>) {
        (&mut self.youngs_modulus, &mut self.poisson_ratio)
    }
    fn model(&self, elastic: LinearElastic) -> Result<SolidModel, ModelError> {
        let dp = DruckerPrager::new(
            elastic,
            self.friction_angle,
            self.dilatancy_angle.unwrap_or(0.0),
            self.cohesion.unwrap_or(0.0),
        )?;
        Ok(match self.tensile_strength {
            Some(t) => dp.with_tensile_strength(t)?,
            None => dp,
        }
        .into())
    }
}

/// `mu-i`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuISpec {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio.
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// Static friction coefficient mu_s.
    pub mu_s: f64,
    /// Limiting friction coefficient mu_2.
    pub mu_2: f64,
    /// The inertial number I0 at which mu is halfway.
    pub i0: f64,
    /// Grain diameter d (m).
    pub grain_diameter: f64,
    /// Grain density rho_s (kg/m^3).
    pub grain_density: f64,
}

impl SolidSpec for MuISpec {
    fn elastic(&self) -> (f64, Option<f64>) {
        (self.youngs_modulus, self.poisson_ratio)
    }
    fn elastic_mut(&mut self) -> (&mut f64, &mut Option<f64>) {
        (&mut self.youngs_modulus, &mut self.poisson_ratio)
    }
    fn model(&self, elastic: LinearElastic) -> Result<SolidModel, ModelError> {
        let (mu_s, mu_2, i0) = (self.mu_s, self.mu_2, self.i0);
        Ok(MuI::new(
            elastic,
            mu_s,
            mu_2,
            i0,
            self.grain_diameter,
            self.grain_density,
        )?
        .into())
    }
}

/// `stress-free`: no parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StressFreeSpec {}

/// `density-switch`: the critical density, the option to refuse tension,
/// and the solid (`solid = "..."`, linear-elastic when absent) with its
/// keys beside these.
#[derive(Clone, Debug, PartialEq)]
pub struct DensitySwitchSpec {
    /// Critical density rho_c (kg/m^3).
    pub critical_density: f64,
    /// Zero the stress under tension.
    pub no_tension: bool,
    /// The solid above the critical density.
    pub solid: Box<ModelSpec>,
}

impl<'de> Deserialize<'de> for DensitySwitchSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut table = toml::Table::deserialize(d)?;
        let critical_density = match table.remove("critical_density") {
            Some(toml::Value::Float(v)) => v,
            Some(toml::Value::Integer(v)) => v as f64,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "critical_density: must be a number, got {other}"
                )))
            }
            None => return Err(D::Error::missing_field("critical_density")),
        };
        let no_tension = match table.remove("no_tension") {
            Some(toml::Value::Boolean(b)) => b,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "no_tension: must be true or false, got {other}"
                )))
            }
            None => false,
        };
        let named = match table.remove("solid") {
            None => "linear-elastic".to_string(),
            Some(toml::Value::String(name)) => name,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "solid: must be the name of a solid model, got {other}"
                )))
            }
        };
        if named == "stress-free" || named == "density-switch" {
            return Err(D::Error::custom(format!(
                "solid: must be a solid model ({}), got \"{named}\"",
                solid_names()
            )));
        }
        table.insert("model".into(), toml::Value::String(named.clone()));
        let solid = ModelSpec::deserialize(toml::Value::Table(table)).map_err(|e| {
            let message = e.message().trim_end();
            let own = if message.starts_with("unknown field") {
                " (and the switch's own: `critical_density`, `no_tension`, `solid`)"
            } else {
                ""
            };
            D::Error::custom(format!(
                "model \"density-switch\" with solid \"{named}\": {message}{own}"
            ))
        })?;
        if !solid.is_solid() {
            return Err(D::Error::custom(format!(
                "solid: must be a solid model ({}), got \"{}\"",
                solid_names(),
                solid.name()
            )));
        }
        Ok(Self {
            critical_density,
            no_tension,
            solid: Box::new(solid),
        })
    }
}

impl Serialize for DensitySwitchSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut table = toml::Table::try_from(&*self.solid).map_err(S::Error::custom)?;
        if let Some(kind) = table.remove("model") {
            table.insert("solid".into(), kind);
        }
        table.insert(
            "critical_density".into(),
            toml::Value::Float(self.critical_density),
        );
        table.insert("no_tension".into(), toml::Value::Boolean(self.no_tension));
        table.serialize(s)
    }
}

impl<'de> Deserialize<'de> for MaterialSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut table = toml::Table::deserialize(d)?;
        let name = match table.remove("name") {
            Some(toml::Value::String(name)) => name,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "name: must be a string, got {other}"
                )))
            }
            None => return Err(D::Error::missing_field("name")),
        };
        let kind = match table.get("model") {
            Some(toml::Value::String(kind)) => kind.clone(),
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "material \"{name}\": model: must be a string, got {other}"
                )))
            }
            None => {
                return Err(D::Error::custom(format!(
                    "material \"{name}\": missing field `model`"
                )))
            }
        };
        let model = ModelSpec::deserialize(toml::Value::Table(table)).map_err(|e| {
            let message = e.message().trim_end();
            // A density switch's message names its solid already, an
            // unknown model's the model.
            if ["model \"", "solid:", "unknown variant"]
                .iter()
                .any(|m| message.starts_with(m))
            {
                D::Error::custom(format!("material \"{name}\": {message}"))
            } else {
                D::Error::custom(format!("material \"{name}\": model \"{kind}\": {message}"))
            }
        })?;
        Ok(Self { name, model })
    }
}

impl Serialize for MaterialSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut table = toml::Table::try_from(&self.model).map_err(S::Error::custom)?;
        table.insert("name".into(), toml::Value::String(self.name.clone()));
        table.serialize(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refusal(solid: &str) -> String {
        let text = format!(
            "name = \"sand\"\nmodel = \"density-switch\"\ncritical_density = 1400\nsolid = {solid}\nyoungs_modulus = 1e5\n"
        );
        toml::from_str::<MaterialSpec>(&text)
            .unwrap_err()
            .to_string()
    }

    /// A density switch's solid that is no solid, or no name, is refused as
    /// such (not as a nested switch missing its critical density).
    #[test]
    fn a_solid_that_is_no_solid_is_refused_by_name() {
        for (solid, says) in [
            ("\"density-switch\"", "must be a solid model (linear-elastic, neo-hookean, drucker-prager or mu-i), got \"density-switch\""),
            ("\"stress-free\"", "got \"stress-free\""),
            ("3", "solid: must be the name of a solid model, got 3"),
        ] {
            let e = refusal(solid);
            assert!(e.contains(says), "{solid}: {e}");
        }
        let ok = "name = \"sand\"\nmodel = \"density-switch\"\ncritical_density = 1400\nyoungs_modulus = 1e5\n";
        let spec: MaterialSpec = toml::from_str(ok).unwrap();
        assert_eq!(spec.solid().name(), "linear-elastic");
        assert_eq!(spec.critical_density(), Some(1400.0));
    }
}
