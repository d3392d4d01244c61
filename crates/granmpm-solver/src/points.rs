//! The material-point store (structure of arrays).

use crate::SolverError;
use granmpm_constitutive::{MaterialState, Phase};
use granmpm_math::{Tensor, Vector};
use serde::{Deserialize, Serialize};

/// One material point as a user describes it: the centre and side lengths of
/// its particle domain (an axis-aligned box), density, velocity and material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialPoint<const D: usize> {
    /// Centre `x_p` (m).
    pub position: Vector<D>,
    /// Side lengths of the particle domain (m); in 1D with unit cross-section, its volume.
    pub lengths: Vector<D>,
    /// Density `rho_p` (kg/m^3); the mass is `rho_p` times the volume.
    pub density: f64,
    /// Velocity `v_p` (m/s).
    pub velocity: Vector<D>,
    /// Index of the material in the simulation's list.
    pub material: usize,
}

impl<const D: usize> MaterialPoint<D> {
    /// A point from plain arrays.
    pub fn new(
        position: [f64; D],
        lengths: [f64; D],
        density: f64,
        velocity: [f64; D],
        material: usize,
    ) -> Self {
        Self {
            position: Vector::new(position),
            lengths: Vector::new(lengths),
            density,
            velocity: Vector::new(velocity),
            material,
        }
    }
}

/// Every material point's state, one array per quantity; a point's index is
/// the order in which it was pushed, stable for the whole run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MaterialPoints<const D: usize> {
    pub(crate) position: Vec<Vector<D>>,
    pub(crate) initial_position: Vec<Vector<D>>,
    pub(crate) velocity: Vec<Vector<D>>,
    pub(crate) body_acceleration: Vec<Vector<D>>,
    pub(crate) mass: Vec<f64>,
    pub(crate) initial_volume: Vec<f64>,
    pub(crate) volume: Vec<f64>,
    pub(crate) deformation_gradient: Vec<Tensor<D>>,
    pub(crate) initial_domain: Vec<Tensor<D>>,
    pub(crate) domain: Vec<Tensor<D>>,
    pub(crate) state: Vec<MaterialState<D>>,
    /// The internal variables, `internal_width` per point (point `p`'s from
    /// `p * internal_width`): its material's, as many as its model names,
    /// then zeros up to the width (the most any material of the run names).
    pub(crate) internal: Vec<f64>,
    pub(crate) internal_width: usize,
    pub(crate) material: Vec<u32>,
    pub(crate) field: Vec<u32>,
    /// APIC's affine velocity `C_p` per point ([`crate::Transfer::Apic`]);
    /// empty under FLIP, which carries none.
    pub(crate) affine: Vec<Tensor<D>>,
}

fn check(
    point: usize,
    field: &'static str,
    requirement: &'static str,
    value: f64,
    ok: bool,
) -> Result<(), SolverError> {
    if ok {
        Ok(())
    } else {
        Err(SolverError::BadPoint {
            point,
            field,
            requirement,
            value,
        })
    }
}

impl<const D: usize> MaterialPoints<D> {
    /// No points.
    pub fn new() -> Self {
        Self::default()
    }

    /// No points, with room for `n` (so that pushing them never reallocates).
    pub fn with_capacity(n: usize) -> Self {
        Self {
            position: Vec::with_capacity(n),
            initial_position: Vec::with_capacity(n),
            velocity: Vec::with_capacity(n),
            body_acceleration: Vec::with_capacity(n),
            mass: Vec::with_capacity(n),
            initial_volume: Vec::with_capacity(n),
            volume: Vec::with_capacity(n),
            deformation_gradient: Vec::with_capacity(n),
            initial_domain: Vec::with_capacity(n),
            domain: Vec::with_capacity(n),
            state: Vec::with_capacity(n),
            internal: Vec::new(),
            internal_width: 0,
            material: Vec::with_capacity(n),
            field: Vec::with_capacity(n),
            affine: Vec::new(),
        }
    }

    /// No points, with room for `n`, allocated fallibly: room the process
    /// may not take is [`SolverError::OutOfMemory`] with the bytes, where
    /// [`Self::with_capacity`] would abort.
    pub fn try_with_capacity(n: usize) -> Result<Self, SolverError> {
        fn room<T>(n: usize) -> Result<Vec<T>, SolverError> {
            let mut v = Vec::new();
            v.try_reserve_exact(n)
                .map_err(|_| SolverError::OutOfMemory {
                    what: "material points",
                    bytes: (n as u64).saturating_mul(std::mem::size_of::<T>() as u64),
                })?;
            Ok(v)
        }
        Ok(Self {
            position: room(n)?,
            initial_position: room(n)?,
            velocity: room(n)?,
            body_acceleration: room(n)?,
            mass: room(n)?,
            initial_volume: room(n)?,
            volume: room(n)?,
            deformation_gradient: room(n)?,
            initial_domain: room(n)?,
            domain: room(n)?,
            state: room(n)?,
            internal: Vec::new(),
            internal_width: 0,
            material: room(n)?,
            field: room(n)?,
            affine: Vec::new(),
        })
    }

    /// Add a point; returns its index. Values are checked: finite position
    /// and velocity, lengths and density finite and > 0.
    pub fn push(&mut self, p: MaterialPoint<D>) -> Result<usize, SolverError> {
        let i = self.len();
        for k in 0..D {
            check(
                i,
                "position",
                "finite",
                p.position[k],
                p.position[k].is_finite(),
            )?;
            check(
                i,
                "velocity",
                "finite",
                p.velocity[k],
                p.velocity[k].is_finite(),
            )?;
            let l = p.lengths[k];
            check(i, "length", "finite and > 0", l, l.is_finite() && l > 0.0)?;
        }
        check(
            i,
            "density",
            "finite and > 0",
            p.density,
            p.density.is_finite() && p.density > 0.0,
        )?;
        let volume = p.lengths.product();
        let half_axes = Tensor::from_diagonal(&(p.lengths * 0.5));
        self.position.push(p.position);
        self.initial_position.push(p.position);
        self.velocity.push(p.velocity);
        self.body_acceleration.push(Vector::zeros());
        self.mass.push(p.density * volume);
        self.initial_volume.push(volume);
        self.volume.push(volume);
        self.deformation_gradient.push(Tensor::identity());
        self.initial_domain.push(half_axes);
        self.domain.push(half_axes);
        self.state.push(MaterialState::default());
        let width = self.internal_width;
        self.internal.resize(self.internal.len() + width, 0.0);
        self.material.push(p.material as u32);
        self.field.push(0);
        if !self.affine.is_empty() {
            self.affine.push(Tensor::zeros());
        }
        Ok(i)
    }

    /// Give point `p` the affine velocity `c` to start from: the gradient of
    /// the velocity field it was given, which APIC carries
    /// ([`crate::Transfer::Apic`]) and FLIP drops; zero for every point not
    /// given one. Refused (`BadPoint`) for a point not in the store or a
    /// gradient that is not finite.
    pub fn set_initial_affine_velocity(
        &mut self,
        p: usize,
        c: Tensor<D>,
    ) -> Result<(), SolverError> {
        let n = self.len();
        check(
            p,
            "affine velocity",
            "of a point in the store",
            p as f64,
            p < n,
        )?;
        let bad = (0..D * D)
            .map(|k| c[(k / D, k % D)])
            .find(|v| !v.is_finite());
        check(
            p,
            "affine velocity",
            "finite",
            bad.unwrap_or(0.0),
            bad.is_none(),
        )?;
        if self.affine.is_empty() {
            // Room for as many points as the store has (the points still to
            // be pushed get zero), so that pushing them never reallocates.
            let what = "material points' affine velocities";
            crate::memory::try_room(&mut self.affine, self.position.capacity(), what)?;
            crate::memory::try_resize(&mut self.affine, n, Tensor::zeros(), what)?;
        }
        self.affine[p] = c;
        Ok(())
    }

    /// Set the body acceleration `b_p` (m/s^2, on top of gravity) of every
    /// point from `f(p, X_p)`: the nodal force gets `S_ip m_p b_p`. For body
    /// forces that vary in space and time, such as a manufactured solution's.
    pub fn set_body_acceleration(&mut self, mut f: impl FnMut(usize, Vector<D>) -> Vector<D>) {
        for (p, (b, x0)) in self
            .body_acceleration
            .iter_mut()
            .zip(&self.initial_position)
            .enumerate()
        {
            *b = f(p, *x0);
        }
    }

    /// Set every point's velocity from `f(p, X_p)`, for initial conditions
    /// given by a formula (a vibration mode, a manufactured solution).
    pub fn set_velocities(&mut self, mut f: impl FnMut(usize, Vector<D>) -> Vector<D>) {
        for (p, (v, x0)) in self
            .velocity
            .iter_mut()
            .zip(&self.initial_position)
            .enumerate()
        {
            *v = f(p, *x0);
        }
    }

    /// Set every point's stress and out-of-plane stress `sigma_zz` (plane
    /// strain; ignored otherwise) from `f(p, X_p)`, for an initial stress
    /// state given by a formula (a geostatic state, a uniform confinement).
    /// The models in rate form start from it; the phase and internal
    /// variables are left as they are.
    pub fn set_stresses(&mut self, mut f: impl FnMut(usize, Vector<D>) -> (Tensor<D>, f64)) {
        for (p, (state, x0)) in self
            .state
            .iter_mut()
            .zip(&self.initial_position)
            .enumerate()
        {
            (state.stress, state.stress_zz) = f(p, *x0);
        }
    }

    /// Heap memory held by the store (bytes).
    pub fn allocated_bytes(&self) -> usize {
        fn bytes<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        bytes(&self.position)
            + bytes(&self.initial_position)
            + bytes(&self.velocity)
            + bytes(&self.body_acceleration)
            + bytes(&self.mass)
            + bytes(&self.initial_volume)
            + bytes(&self.volume)
            + bytes(&self.deformation_gradient)
            + bytes(&self.initial_domain)
            + bytes(&self.domain)
            + bytes(&self.state)
            + bytes(&self.internal)
            + bytes(&self.material)
            + bytes(&self.field)
            + bytes(&self.affine)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Position `x_p`.
    pub fn position(&self, p: usize) -> Vector<D> {
        self.position[p]
    }

    /// All positions.
    pub fn positions(&self) -> &[Vector<D>] {
        &self.position
    }

    /// Reference position `X_p` (the position given when the point was added).
    pub fn initial_position(&self, p: usize) -> Vector<D> {
        self.initial_position[p]
    }

    /// Displacement `u_p = x_p - X_p`.
    pub fn displacement(&self, p: usize) -> Vector<D> {
        self.position[p] - self.initial_position[p]
    }

    /// Body acceleration `b_p` of point `p` (m/s^2), added to gravity; zero unless set.
    pub fn body_acceleration(&self, p: usize) -> Vector<D> {
        self.body_acceleration[p]
    }

    /// Velocity `v_p`.
    pub fn velocity(&self, p: usize) -> Vector<D> {
        self.velocity[p]
    }

    /// All velocities.
    pub fn velocities(&self) -> &[Vector<D>] {
        &self.velocity
    }

    /// Mass `m_p` (constant).
    pub fn mass(&self, p: usize) -> f64 {
        self.mass[p]
    }

    /// Current volume `V_p = V_p0 det F_p`.
    pub fn volume(&self, p: usize) -> f64 {
        self.volume[p]
    }

    /// Initial volume `V_p0`.
    pub fn initial_volume(&self, p: usize) -> f64 {
        self.initial_volume[p]
    }

    /// Current density `m_p / V_p`.
    pub fn density(&self, p: usize) -> f64 {
        self.mass[p] / self.volume[p]
    }

    /// Deformation gradient `F_p`.
    pub fn deformation_gradient(&self, p: usize) -> Tensor<D> {
        self.deformation_gradient[p]
    }

    /// Current particle domain: half-axis vectors as columns.
    pub fn domain(&self, p: usize) -> Tensor<D> {
        self.domain[p]
    }

    /// Cauchy stress `sigma_p`.
    pub fn stress(&self, p: usize) -> Tensor<D> {
        self.state[p].stress
    }

    /// The out-of-plane stress `sigma_zz` of plane strain (2D); zero in 1D and 3D.
    pub fn stress_zz(&self, p: usize) -> f64 {
        self.state[p].stress_zz
    }

    /// Pressure `p = -(sigma_xx + sigma_yy + sigma_zz) / 3` (compression
    /// positive; see [`MaterialState::pressure`]).
    pub fn pressure(&self, p: usize) -> f64 {
        self.state[p].pressure()
    }

    /// The equivalent shear stress `tau = sqrt(J2)` of the full stress (see
    /// [`MaterialState::shear_stress`]).
    pub fn shear_stress(&self, p: usize) -> f64 {
        self.state[p].shear_stress()
    }

    /// Point `p`'s internal variables: its material model's, in the order
    /// `ConstitutiveModel::internal_variables` names them, then zeros up to
    /// [`Self::internal_width`].
    pub fn internal(&self, p: usize) -> &[f64] {
        let w = self.internal_width;
        &self.internal[p * w..(p + 1) * w]
    }

    /// How many internal variables each point keeps: the most any material
    /// of the run names (zero until a simulation is made of the points).
    pub fn internal_width(&self) -> usize {
        self.internal_width
    }

    /// Point `p`'s state and its first `count` internal variables (its
    /// model's), to update.
    pub(crate) fn state_mut(
        &mut self,
        p: usize,
        count: usize,
    ) -> (&mut MaterialState<D>, &mut [f64]) {
        let start = p * self.internal_width;
        (&mut self.state[p], &mut self.internal[start..start + count])
    }

    /// Keep `width` internal variables per point, all zero.
    pub(crate) fn reset_internal(&mut self, width: usize) -> Result<(), SolverError> {
        let len = self
            .len()
            .checked_mul(width)
            .ok_or(SolverError::OutOfMemory {
                what: "internal variables",
                bytes: u64::MAX,
            })?;
        self.internal.clear();
        crate::memory::try_resize(&mut self.internal, len, 0.0, "internal variables")?;
        self.internal_width = width;
        Ok(())
    }

    /// The half-axes of the initial particle domain (the columns; a
    /// diagonal of half-lengths for a box).
    pub fn initial_domain(&self, p: usize) -> Tensor<D> {
        self.initial_domain[p]
    }

    /// Solid or gas.
    pub fn phase(&self, p: usize) -> Phase {
        self.state[p].phase
    }

    /// Material index.
    pub fn material(&self, p: usize) -> usize {
        self.material[p] as usize
    }

    /// The velocity field the point was in during the last step (before any
    /// step: the one the first step will use).
    pub fn field(&self, p: usize) -> u32 {
        self.field[p]
    }

    /// Check a store that was not built by [`MaterialPoints::push`] (a
    /// decoded checkpoint): every array as long as the others, and every
    /// point's mass and volumes finite and > 0.
    pub(crate) fn check_consistent(&self) -> Result<(), SolverError> {
        let n = self.position.len();
        let lengths = [
            ("initial_position", self.initial_position.len()),
            ("velocity", self.velocity.len()),
            ("body_acceleration", self.body_acceleration.len()),
            ("mass", self.mass.len()),
            ("initial_volume", self.initial_volume.len()),
            ("volume", self.volume.len()),
            ("deformation_gradient", self.deformation_gradient.len()),
            ("initial_domain", self.initial_domain.len()),
            ("domain", self.domain.len()),
            ("state", self.state.len()),
            ("material", self.material.len()),
            ("field", self.field.len()),
        ];
        if !self.affine.is_empty() && self.affine.len() != n {
            return Err(SolverError::InconsistentPoints {
                array: "affine",
                len: self.affine.len(),
                points: n,
            });
        }
        if let Some(&(array, len)) = lengths.iter().find(|(_, len)| *len != n) {
            return Err(SolverError::InconsistentPoints {
                array,
                len,
                points: n,
            });
        }
        if Some(self.internal.len()) != n.checked_mul(self.internal_width) {
            return Err(SolverError::InconsistentInternal {
                len: self.internal.len(),
                width: self.internal_width,
                points: n,
            });
        }
        for p in 0..n {
            for (field, value) in [
                ("mass", self.mass[p]),
                ("initial volume", self.initial_volume[p]),
                ("volume", self.volume[p]),
            ] {
                check(
                    p,
                    field,
                    "finite and > 0",
                    value,
                    value.is_finite() && value > 0.0,
                )?;
            }
        }
        Ok(())
    }

    /// The first quantity of point `p` that is not finite, for error messages.
    pub(crate) fn first_non_finite(&self, p: usize) -> &'static str {
        if !self.position[p].is_finite() {
            "position"
        } else if !self.velocity[p].is_finite() {
            "velocity"
        } else if !self.volume[p].is_finite() {
            "volume"
        } else {
            "stress"
        }
    }

    /// All field labels.
    pub fn fields(&self) -> &[u32] {
        &self.field
    }

    /// APIC's affine velocity `C_p` of point `p`, the gradient of the grid
    /// velocity it gathered in the last step (zero before any); `None`
    /// under FLIP ([`crate::Transfer`]).
    pub fn affine_velocity(&self, p: usize) -> Option<Tensor<D>> {
        self.affine.get(p).copied()
    }
}
