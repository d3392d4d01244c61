//! Scenario files: TOML in, a checked [`Setup`] out.

mod bodies;
mod build;
mod material_spec;
mod materials;
mod rigid_bodies;
mod schema;

pub use bodies::first_overlap;
pub use build::{Setup, SetupStage};
pub use schema::*;

use crate::ScenarioError;
use std::path::{Path, PathBuf};

/// A file named in the scenario at `scenario`: relative to its folder.
fn beside(scenario: &Path, file: &str) -> PathBuf {
    scenario.parent().unwrap_or(Path::new(".")).join(file)
}

impl Scenario {
    /// Read and parse a scenario file (types and keys only; [`Scenario::build`]
    /// checks the values).
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parse scenario text; `path` names it in messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })
    }

    /// The scenario's dimension, if it is 1, 2 or 3.
    pub fn check_dimension(&self, path: &Path) -> Result<usize, ScenarioError> {
        match self.dimension {
            1..=3 => Ok(self.dimension),
            d => Err(ScenarioError::Key {
                path: path.to_path_buf(),
                key: "dimension".into(),
                message: format!("must be 1, 2 or 3, got {d}"),
            }),
        }
    }

    /// Check every value, building the simulation in the scenario's own
    /// dimension, without running it.
    pub fn validate(&self, path: &Path) -> Result<(), ScenarioError> {
        match self.check_dimension(path)? {
            1 => self.build::<1>(path).map(drop),
            2 => self.build::<2>(path).map(drop),
            _ => self.build::<3>(path).map(drop),
        }
    }

    /// Every file the scenario at `path` reads: itself, its `[[points_csv]]`
    /// files and its rigid bodies' STL meshes, each resolved as the set-up
    /// resolves it (beside the scenario). A run must never overwrite or
    /// remove them.
    pub fn input_files(&self, path: &Path) -> Vec<PathBuf> {
        let meshes = self.rigid_bodies.iter().filter_map(|b| b.mesh.as_ref());
        std::iter::once(path.to_path_buf())
            .chain(self.points_csv.iter().map(|c| beside(path, &c.file)))
            .chain(meshes.map(|m| beside(path, &m.file)))
            .collect()
    }

    /// The scenario as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario is always representable in TOML")
    }
}
