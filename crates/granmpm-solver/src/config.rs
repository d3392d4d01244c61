//! Settings of a simulation.

use granmpm_grid::ShapeFunction;
use granmpm_math::Vector;
use serde::{Deserialize, Serialize};

/// The order of the stress update within a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpdateScheme {
    /// Update stress last (the paper's eqs 1-6): the reference step.
    #[default]
    Usl,
    /// Update stress first: velocity gradient from the nodal momentum before the forces act.
    Usf,
    /// Modified USL: nodal momentum re-projected from the updated point velocities
    /// before the velocity gradient is taken (Sulsky et al. 1995).
    Musl,
}

impl UpdateScheme {
    /// `usl`, `usf` or `musl`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Usl => "usl",
            Self::Usf => "usf",
            Self::Musl => "musl",
        }
    }
}

/// How a simulation integrates in time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulationConfig<const D: usize> {
    /// The MPM variant.
    pub shape_function: ShapeFunction,
    /// Separate velocity fields from the domains of interaction (on), or one field (off).
    pub velocity_fields: bool,
    /// USL (default), USF or MUSL.
    pub scheme: UpdateScheme,
    /// Time step `dt` (s).
    pub dt: f64,
    /// Gravity `g` (m/s^2).
    pub gravity: Vector<D>,
    /// Accept a `dt` above the CFL limit `h / c`.
    pub allow_dt_above_cfl: bool,
    /// Local (Cundall) damping `alpha` in [0, 1): every nodal force is reduced
    /// by `alpha |F_if| sign(v_if)`, per axis. 0 (off) by default.
    #[serde(default)]
    pub local_damping: f64,
}

impl<const D: usize> SimulationConfig<D> {
    /// Velocity fields on, USL, no gravity, CFL enforced.
    pub fn new(shape_function: ShapeFunction, dt: f64) -> Self {
        Self {
            shape_function,
            velocity_fields: true,
            scheme: UpdateScheme::Usl,
            dt,
            gravity: Vector::zeros(),
            allow_dt_above_cfl: false,
            local_damping: 0.0,
        }
    }

    /// The same with velocity fields on or off.
    pub fn with_velocity_fields(mut self, on: bool) -> Self {
        self.velocity_fields = on;
        self
    }

    /// The same with another update scheme.
    pub fn with_scheme(mut self, scheme: UpdateScheme) -> Self {
        self.scheme = scheme;
        self
    }

    /// The same with local damping `alpha`.
    pub fn with_local_damping(mut self, alpha: f64) -> Self {
        self.local_damping = alpha;
        self
    }

    /// The same with gravity `g`.
    pub fn with_gravity(mut self, gravity: Vector<D>) -> Self {
        self.gravity = gravity;
        self
    }
}
