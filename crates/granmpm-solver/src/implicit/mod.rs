//! The implicit step: Newmark's trapezoidal rule or quasi-static
//! equilibrium, by Newton-Raphson on the nodal displacement increments of
//! every (grid node, velocity field) slot.
//!
//! Per step, after the supports, the velocity fields and the slots (the
//! explicit step's first phases, at the positions `x_n`):
//!
//! * the point values go to the slots: `m_i = sum S m_p`, `v_i = sum S m_p
//!   v_p / m_i`, the external force `f_ext,i = sum S m_p (g + b_p)` and,
//!   for Newmark, the acceleration `a_i = (f_ext,i(t_n) - sum V_p sigma_p
//!   G_ip) / m_i` of the equation of motion at `t_n` on this step's grid;
//! * the unknown is the displacement increment `Du_i` of each free dof. A
//!   point's increment gradient is `H_p = sum Du_i (x) G_ip` (`G` at `x_n`),
//!   `A = I + H`, `F = A F_n`, and its model gives `sigma(F)` from its state
//!   at `t_n` ([`ConstitutiveModel::update`] with `L = H / dt`). The
//!   internal force is the updated-Lagrangian `f_int,i = sum V_p^n P_p
//!   G_ip`, `P = det(A) sigma A^-T` (the Cauchy stress on the current
//!   configuration, pulled back to the step's start);
//! * Newmark: `a_i' = 4 / dt^2 (Du_i - dt v_i) - a_i`, residual `R = f_ext -
//!   f_int - m a'`; quasi-static: `R = f_ext - f_int`;
//! * Newton: `K dDu = R` with `K = d f_int / d Du (+ 4 m / dt^2)`, whose
//!   point blocks are `V_p^n G_i,c (dP_ac / dH_bd) G_j,d` from the model's
//!   consistent tangent ([`ConstitutiveModel::tangent`]):
//!   `dP_ac / dH_bd = det(A) (A^-1_db Q_ac - Q_ad A^-1_cb + sum_e (d sigma_ae
//!   / dH_bd) A^-1_ce)`, `Q = sigma A^-T`. Fixed axes are Dirichlet dofs
//!   (`Du = 0`: identity rows and columns). A backtracking line search
//!   halves the step while the residual norm does not fall;
//! * on convergence the points move: `x_p += sum S Du_i`, Newmark `v_p +=
//!   sum S dt / 2 (a_i + a_i')` (quasi-static: `v_p = 0`), and take the
//!   deformation, volume, particle domain and state of the converged
//!   increment. Nothing changes before that, so a failed step leaves the
//!   simulation as it was.
//!
//! Velocity fields stay separate: slots of different fields share no point,
//! so their dofs are never coupled and each field is its own system. A point
//! alone in its field in free flight has `R = 0` at the predictor `Du = dt v
//! + dt^2 a / 2` (its `a = g + b`): it moves exactly ballistically.

mod assemble;
mod system;

use crate::transfer::{is_heavy, LightSlots, PointContribution};
use crate::{Integrator, Simulation, SolverError};
use granmpm_constitutive::{ConstitutiveModel, MaterialState};
use granmpm_math::{Tensor, Vector};
use std::time::Instant;
use system::SolveFailure;
pub(crate) use system::TangentSystem;

/// What the implicit steps have done so far (counts over the run, and the
/// size of the last step's system).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ImplicitStats {
    /// Implicit steps taken.
    pub steps: u64,
    /// Newton iterations (linear solves) over those steps.
    pub iterations: u64,
    /// Times the line search halved a Newton step.
    pub line_search_cuts: u64,
    /// Symbolic factorisations made, Cholesky and LU (the rest were
    /// reused: same pattern).
    pub symbolic_factorisations: u64,
    /// Numeric factorisations made, Cholesky and LU (a Cholesky that found
    /// the tangent not positive definite counts, and so does the LU after it).
    pub numeric_factorisations: u64,
    /// Of them, Cholesky factorisations (symmetric positive definite
    /// tangents); the others are LU.
    pub cholesky_factorisations: u64,
    /// The multiplications and subtractions of the Cholesky factorisations,
    /// summed (each the count of the AMD ordering of its pattern: the
    /// factorisations' cost).
    pub cholesky_flops: u64,
    /// Degrees of freedom of the last step's system.
    pub dofs: usize,
    /// Stored entries of the last step's tangent.
    pub nonzeros: usize,
}

/// The scratch of the implicit step (not part of the state).
#[derive(Clone, Debug, Default)]
pub(crate) struct ImplicitScratch<const D: usize> {
    pub(crate) system: TangentSystem,
    /// Where each point's support entries start, and the end, as one array.
    offsets: Vec<usize>,
    /// Per slot: `m_i`.
    mass: Vec<f64>,
    /// Per dof: free (an active slot, not on a fixed axis). A slot is
    /// active with a mass above the threshold; the others are identity rows.
    free: Vec<bool>,
    /// Per support entry and axis `a`: the gradient through which the
    /// entry's slot moves component `a` of the point's increment gradient,
    /// `G_i + S_i sum_skipped G_j` (the skipped entries those of inactive
    /// slots free along `a`, which move with the point, as in the explicit
    /// gather); zero at an inactive slot.
    gradient: Vec<[Vector<D>; D]>,
    /// Per dof: `v_i`, `a_i` at `t_n`, `f_ext,i` at `t_n+1`, and the
    /// internal force `sum V_p sigma_p G_ip` at `t_n`.
    velocity: Vec<f64>,
    internal: Vec<f64>,
    acceleration: Vec<f64>,
    external: Vec<f64>,
    /// Per dof: the accepted increment, a trial, the Newton correction, the residuals.
    du: Vec<f64>,
    trial: Vec<f64>,
    correction: Vec<f64>,
    residual: Vec<f64>,
    trial_residual: Vec<f64>,
    /// Per point, at the last increment evaluated (the internal variables
    /// as the points keep them, `internal_width` per point).
    state: Vec<MaterialState<D>>,
    internal_variables: Vec<f64>,
    deformation: Vec<Tensor<D>>,
    volume: Vec<f64>,
    increment: Vec<Tensor<D>>,
    pub(crate) stats: ImplicitStats,
}

impl<const D: usize> ImplicitScratch<D> {
    /// Newmark's acceleration at `t_n+1` of dof `k` for the increment `du`:
    /// `a' = 4 / dt^2 (Du - dt v) - a`.
    #[inline]
    fn newmark_acceleration(&self, du: &[f64], k: usize, dt: f64) -> f64 {
        4.0 / (dt * dt) * (du[k] - dt * self.velocity[k]) - self.acceleration[k]
    }

    /// Bytes held.
    pub(crate) fn allocated_bytes(&self) -> usize {
        use std::mem::size_of;
        self.system.allocated_bytes()
            + (self.mass.capacity()
                + self.velocity.capacity()
                + self.acceleration.capacity()
                + self.external.capacity()
                + self.internal.capacity()
                + self.du.capacity()
                + self.trial.capacity()
                + self.correction.capacity()
                + self.residual.capacity()
                + self.trial_residual.capacity()
                + self.volume.capacity()
                + self.internal_variables.capacity())
                * size_of::<f64>()
            + self.free.capacity()
            + self.gradient.capacity() * size_of::<[Vector<D>; D]>()
            + self.state.capacity() * size_of::<MaterialState<D>>()
            + (self.deformation.capacity() + self.increment.capacity()) * size_of::<Tensor<D>>()
    }
}

/// Why a trial increment cannot be used.
enum Trial {
    /// A point would invert (`det A <= 0`) or its stress is not finite.
    Invalid,
}

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// One implicit step (the supports, fields and slots already made).
    pub(crate) fn implicit_step(&mut self) -> Result<(), SolverError> {
        let mut scratch = std::mem::take(&mut self.implicit);
        let result = self.newton(&mut scratch);
        scratch.stats.symbolic_factorisations = scratch.system.symbolic_count;
        scratch.stats.numeric_factorisations = scratch.system.numeric_count;
        scratch.stats.cholesky_factorisations = scratch.system.cholesky_count;
        scratch.stats.cholesky_flops = scratch.system.cholesky_flops as u64;
        self.implicit = scratch;
        result
    }

    /// Gravity at the start of the step (`t_n`): the ramp's value a step
    /// before, zero at the first step of a ramp.
    fn gravity_at_start(&self) -> Vector<D> {
        match (self.step, self.config.gravity_ramp_steps) {
            (0, 0) => self.config.gravity,
            (0, _) => Vector::zeros(),
            (n, _) => self.config.gravity_at(n - 1),
        }
    }

    /// The Newton iteration of one step, then the update of the points.
    fn newton(&mut self, s: &mut ImplicitScratch<D>) -> Result<(), SolverError> {
        let t = Instant::now();
        let newmark = self.config.integrator == Integrator::Newmark;
        let dt = self.config.dt;
        let slots = self.nodal.slot_count();
        let dofs = slots * D;
        self.supports.offsets_into(&mut s.offsets);
        s.system
            .build_pattern(D, slots, &s.offsets, &self.nodal.entry_slot);
        s.stats.dofs = dofs;
        s.stats.nonzeros = s.system.nonzeros();
        self.project_to_slots(s);
        let n = self.points.len();
        s.state.resize(n, MaterialState::default());
        s.internal_variables.clone_from(&self.points.internal);
        s.deformation.resize(n, Tensor::zeros());
        s.volume.resize(n, 0.0);
        s.increment.resize(n, Tensor::zeros());
        for v in [
            &mut s.du,
            &mut s.trial,
            &mut s.correction,
            &mut s.residual,
            &mut s.trial_residual,
        ] {
            v.clear();
            v.resize(dofs, 0.0);
        }
        // Predictor: Newmark the explicit one (exact for a free flight),
        // quasi-static none.
        if newmark {
            for k in 0..dofs {
                s.du[k] = dt * s.velocity[k] + 0.5 * dt * dt * s.acceleration[k];
            }
        }
        let settings = self.config.newton;
        let step = self.step;
        let failed =
            |iteration: u32, residual: f64, reason: &'static str| SolverError::NewtonFailed {
                step,
                iteration,
                residual,
                reason,
            };
        let mut du = std::mem::take(&mut s.du);
        let mut residual = std::mem::take(&mut s.residual);
        if self.evaluate(s, &du, &mut residual).is_err() {
            return Err(failed(
                0,
                f64::NAN,
                "the predictor inverts a point or makes a stress non-finite",
            ));
        }
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        // Newmark: also the force that would stop the slots' motion in one
        // step, `m v / dt`, so that a step with nothing loaded (a body in
        // uniform motion, unstressed) is measured against its momentum and
        // not against its first residual's round-off.
        let momentum_rate = if newmark {
            (0..dofs)
                .filter(|&k| s.free[k])
                .map(|k| (s.mass[k / D] * s.velocity[k] / dt).powi(2))
                .sum::<f64>()
                .sqrt()
        } else {
            0.0
        };
        let reference = norm(&s.external)
            .max(norm(&s.internal))
            .max(momentum_rate)
            .max(norm(&residual));
        s.stats.steps += 1;
        self.timings.assemble += t.elapsed();
        let mut increment_ok = true;
        let mut iteration = 0;
        loop {
            let r = norm(&residual);
            if !r.is_finite() {
                return Err(failed(iteration, r, "the residual is not finite"));
            }
            let relative = if reference > 0.0 { r / reference } else { 0.0 };
            if relative <= settings.residual_tolerance && increment_ok {
                break;
            }
            if iteration >= settings.max_iterations {
                return Err(failed(
                    iteration,
                    relative,
                    "no convergence within the allowed iterations",
                ));
            }
            // The tangent at the accepted increment (from the trial states
            // its evaluation left), only now that another correction is due.
            let t = Instant::now();
            self.assemble_tangent(s);
            self.timings.assemble += t.elapsed();
            if !newmark {
                self.check_stiffness(s)?;
            }
            iteration += 1;
            s.stats.iterations += 1;
            let t = Instant::now();
            s.correction.copy_from_slice(&residual);
            match s.system.solve(&mut s.correction) {
                Ok(()) => {}
                Err(SolveFailure::NonFinite) => {
                    return Err(failed(iteration, relative, "the tangent is singular"))
                }
                Err(SolveFailure::Factorisation(_)) => {
                    return Err(failed(
                        iteration,
                        relative,
                        "the tangent could not be factorised",
                    ))
                }
            }
            self.timings.solve += t.elapsed();
            let t = Instant::now();
            // Line search: halve while the residual does not fall.
            let mut alpha = 1.0;
            let mut cuts = 0;
            loop {
                let mut trial = std::mem::take(&mut s.trial);
                for k in 0..dofs {
                    trial[k] = du[k] + alpha * s.correction[k];
                }
                let mut trial_residual = std::mem::take(&mut s.trial_residual);
                let valid = self.evaluate(s, &trial, &mut trial_residual).is_ok();
                let accept = valid
                    && (!settings.line_search
                        || norm(&trial_residual) <= (1.0 - 1e-4 * alpha) * r
                        || cuts == 8);
                if accept {
                    s.trial = std::mem::replace(&mut du, trial);
                    s.trial_residual = std::mem::replace(&mut residual, trial_residual);
                    break;
                }
                s.trial = trial;
                s.trial_residual = trial_residual;
                if !settings.line_search || cuts == 8 {
                    self.timings.assemble += t.elapsed();
                    return Err(failed(
                        iteration,
                        relative,
                        "every trial step inverts a point or makes a stress non-finite",
                    ));
                }
                alpha *= 0.5;
                cuts += 1;
                s.stats.line_search_cuts += 1;
            }
            let step_norm = alpha * norm(&s.correction);
            increment_ok = step_norm <= settings.increment_tolerance * norm(&du);
            self.timings.assemble += t.elapsed();
        }
        self.commit(s, &du);
        s.du = du;
        s.residual = residual;
        tracing::debug!(step, iterations = iteration, dofs, "implicit step");
        Ok(())
    }

    /// Mass, velocity, acceleration at `t_n` and external force at `t_n+1`
    /// of every slot; which dofs are free.
    fn project_to_slots(&self, s: &mut ImplicitScratch<D>) {
        let slots = self.nodal.slot_count();
        let dofs = slots * D;
        s.mass.clear();
        s.mass.resize(slots, 0.0);
        for v in [
            &mut s.velocity,
            &mut s.acceleration,
            &mut s.external,
            &mut s.internal,
        ] {
            v.clear();
            v.resize(dofs, 0.0);
        }
        let (g_end, g_start) = (self.config.gravity_at(self.step), self.gravity_at_start());
        let pts = &self.points;
        let supports = &self.supports;
        let slot_of = &self.nodal.entry_slot;
        for p in 0..pts.len() {
            let (m, v, volume, stress) = (
                pts.mass[p],
                &pts.velocity[p],
                pts.volume[p],
                &pts.state[p].stress,
            );
            let b = pts.body_acceleration[p];
            // The scatter's rule, at the start's gravity and at the end's.
            let start = PointContribution::new(m, v, volume, stress, g_start + b);
            let end = PointContribution::new(m, v, volume, stress, g_end + b);
            let (first, entries) = supports.point(p);
            for (e, w) in (first..).zip(entries) {
                let slot = slot_of[e] as usize;
                s.mass[slot] += start.mass(w);
                let internal = start.internal_force(w);
                let force = start.external_force(w) - internal;
                let external = end.external_force(w);
                let mv = start.momentum(w);
                // The internal force's norm counts every axis that is not
                // fixed (also at slots below the mass threshold).
                let mask = self.boundary.fixed[self.nodal.slot_node[slot] as usize];
                for a in 0..D {
                    s.velocity[slot * D + a] += mv[a];
                    s.acceleration[slot * D + a] += force[a];
                    s.external[slot * D + a] += external[a];
                    if mask >> a & 1 == 0 {
                        s.internal[slot * D + a] += internal[a];
                    }
                }
            }
        }
        s.free.clear();
        for slot in 0..slots {
            let mask = self.boundary.fixed[self.nodal.slot_node[slot] as usize];
            let active = is_heavy(s.mass[slot], self.mass_threshold);
            s.free.extend((0..D).map(|a| active && mask >> a & 1 == 0));
        }
        s.gradient.clear();
        s.gradient
            .resize(supports.entry_count(), [Vector::zeros(); D]);
        for p in 0..pts.len() {
            let (first, entries) = supports.point(p);
            let mut skipped = LightSlots::<D>::new();
            for (e, w) in (first..).zip(entries) {
                let slot = slot_of[e] as usize;
                if !is_heavy(s.mass[slot], self.mass_threshold) {
                    skipped.skip(
                        &w.gradient,
                        self.boundary.fixed[self.nodal.slot_node[slot] as usize],
                    );
                }
            }
            let skipped = skipped.sums();
            for (e, w) in (first..).zip(entries) {
                if is_heavy(s.mass[slot_of[e] as usize], self.mass_threshold) {
                    s.gradient[e] = match skipped {
                        Some(sums) => std::array::from_fn(|a| w.gradient + sums[a] * w.weight),
                        None => [w.gradient; D],
                    };
                }
            }
        }
        for slot in 0..slots {
            let m = s.mass[slot];
            for a in 0..D {
                let k = slot * D + a;
                if s.free[k] {
                    s.velocity[k] /= m;
                    s.acceleration[k] /= m;
                } else {
                    s.velocity[k] = 0.0;
                    s.acceleration[k] = 0.0;
                }
                if !s.free[k] {
                    s.external[k] = 0.0;
                }
            }
        }
    }

    /// Quasi-static: every free dof has stiffness (a zero diagonal is a slot
    /// that only stress-free points reach, which nothing holds).
    fn check_stiffness(&self, s: &ImplicitScratch<D>) -> Result<(), SolverError> {
        for (k, &free) in s.free.iter().enumerate() {
            let slot = k / D;
            if free && s.system.values[s.system.diagonal(slot as u32, k % D)] == 0.0 {
                return Err(SolverError::NoStiffness {
                    step: self.step,
                    field: self.nodal.slot_field[slot],
                    node: self.nodal.slot_node[slot] as usize,
                });
            }
        }
        Ok(())
    }

    /// Move the points by the converged increment and take their trial states.
    fn commit(&mut self, s: &ImplicitScratch<D>, du: &[f64]) {
        let newmark = self.config.integrator == Integrator::Newmark;
        let dt = self.config.dt;
        let shape = self.config.shape_function;
        let follows = shape.domain_follows_deformation();
        let supports = &self.supports;
        let slot_of = &self.nodal.entry_slot;
        let pts = &mut self.points;
        for p in 0..pts.len() {
            let mut dx = Vector::<D>::zeros();
            let mut dv = Vector::<D>::zeros();
            let (first, entries) = supports.point(p);
            for (e, w) in (first..).zip(entries) {
                let w = w.weight;
                let slot = slot_of[e] as usize;
                for a in 0..D {
                    let k = slot * D + a;
                    dx[a] += w * du[k];
                    if newmark && s.free[k] {
                        let a_new = s.newmark_acceleration(du, k, dt);
                        dv[a] += w * 0.5 * dt * (s.acceleration[k] + a_new);
                    }
                }
            }
            pts.position[p] += dx;
            self.grid.wrap_position(&mut pts.position[p]);
            self.grid_velocity[p] = dx * (1.0 / dt);
            if newmark {
                pts.velocity[p] += dv;
            } else {
                pts.velocity[p] = Vector::zeros();
            }
            pts.deformation_gradient[p] = s.deformation[p];
            pts.volume[p] = s.volume[p];
            if follows {
                pts.domain[p] = shape.deformed_domain(&pts.initial_domain[p], &s.deformation[p]);
            }
            pts.state[p] = s.state[p];
            self.velocity_gradient[p] = s.increment[p] * (1.0 / dt);
        }
        pts.internal.copy_from_slice(&s.internal_variables);
    }
}
