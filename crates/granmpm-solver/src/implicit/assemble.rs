//! The residual at a trial increment, and the tangent at an accepted one.
//!
//! The two are apart so that the tangent, the costly part, is assembled
//! only where a Newton correction is solved for: not at the line search's
//! rejected trials, nor at the increment that converged.

use super::{ImplicitScratch, Trial};
use crate::{Integrator, Simulation};
use granmpm_constitutive::{ConstitutiveModel, Kinematics};
use granmpm_math::Tensor;

/// A point's kinematics at its trial increment `h`: `A = I + h`, `det A`,
/// `A^-1`, and the model's [`Kinematics`] (`F = A F_n`, `V = V_0 det F`).
struct PointIncrement<const D: usize> {
    det_a: f64,
    a_inv: Tensor<D>,
    kinematics: Kinematics<D>,
    volume: f64,
}

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// Point `p`'s kinematics at increment gradient `h`, or `Invalid` if
    /// `A = I + h` inverts it.
    fn point_increment(&self, p: usize, h: Tensor<D>) -> Result<PointIncrement<D>, Trial> {
        let pts = &self.points;
        let dt = self.config.dt;
        let a = Tensor::identity() + h;
        let det_a = a.determinant();
        if !(det_a > 0.0 && det_a.is_finite()) {
            return Err(Trial::Invalid);
        }
        let a_inv = a.inverse().map_err(|_| Trial::Invalid)?;
        let f = a * pts.deformation_gradient[p];
        let volume = pts.initial_volume[p] * f.determinant();
        Ok(PointIncrement {
            det_a,
            a_inv,
            kinematics: Kinematics {
                velocity_gradient: h * (1.0 / dt),
                deformation_gradient: f,
                dt,
                density: pts.mass[p] / volume,
            },
            volume,
        })
    }

    /// The residual at increment `du` into `residual`, and each point's
    /// trial state, deformation, volume and increment gradient into the
    /// scratch (what [`Simulation::assemble_tangent`] and the commit use).
    pub(super) fn evaluate(
        &self,
        s: &mut ImplicitScratch<D>,
        du: &[f64],
        residual: &mut [f64],
    ) -> Result<(), Trial> {
        let newmark = self.config.integrator == Integrator::Newmark;
        let dt = self.config.dt;
        residual.copy_from_slice(&s.external);
        let pts = &self.points;
        let slot_of = &self.nodal.entry_slot;
        for p in 0..pts.len() {
            let range = self.supports.range(p);
            let mut h = Tensor::<D>::zeros();
            for e in range.clone() {
                let slot = slot_of[e] as usize;
                for (a, g) in s.gradient[e].iter().enumerate() {
                    for b in 0..D {
                        h[(a, b)] += du[slot * D + a] * g[b];
                    }
                }
            }
            let inc = self.point_increment(p, h)?;
            let material = pts.material[p] as usize;
            let model = &self.materials[material];
            let mut state = pts.state[p];
            // The update starts from the step's start every trial.
            let start = p * pts.internal_width;
            let own = start..start + self.internal_counts[material];
            s.internal_variables[own.clone()].copy_from_slice(&pts.internal[own.clone()]);
            model.update(&inc.kinematics, &mut state, &mut s.internal_variables[own]);
            if !(state.stress.is_finite() && state.stress_zz.is_finite()) {
                return Err(Trial::Invalid);
            }
            let first_pk = state.stress * inc.a_inv.transpose() * inc.det_a;
            let v_n = pts.volume[p];
            for e in range {
                let slot = slot_of[e] as usize;
                for (a, g) in s.gradient[e].iter().enumerate() {
                    let mut force = 0.0;
                    for b in 0..D {
                        force += first_pk[(a, b)] * g[b];
                    }
                    residual[slot * D + a] -= force * v_n;
                }
            }
            s.state[p] = state;
            s.deformation[p] = inc.kinematics.deformation_gradient;
            s.volume[p] = inc.volume;
            s.increment[p] = h;
        }
        let free = &s.free;
        for k in 0..residual.len() {
            if !free[k] {
                residual[k] = 0.0;
            } else if newmark {
                let m = s.mass[k / D];
                residual[k] -= m * s.newmark_acceleration(du, k, dt);
            }
        }
        Ok(())
    }

    /// The tangent into the system at the increment [`Simulation::evaluate`]
    /// last accepted: each point's blocks from its trial state and increment
    /// gradient in the scratch, Newmark's inertia on the diagonal, identity
    /// rows and columns at the dofs that are not free.
    pub(super) fn assemble_tangent(&self, s: &mut ImplicitScratch<D>) {
        let newmark = self.config.integrator == Integrator::Newmark;
        let dt = self.config.dt;
        s.system.clear_values();
        let pts = &self.points;
        for p in 0..pts.len() {
            // The accepted trial was valid: its increment does not invert.
            let Ok(inc) = self.point_increment(p, s.increment[p]) else {
                continue;
            };
            let (det_a, a_inv) = (inc.det_a, inc.a_inv);
            let q = s.state[p].stress * a_inv.transpose();
            let v_n = pts.volume[p];
            let material = pts.material[p] as usize;
            let model = &self.materials[material];
            let start = p * pts.internal_width;
            let internal = &pts.internal[start..start + self.internal_counts[material]];
            let tangent = model.tangent(&inc.kinematics, &pts.state[p], internal);
            // dP_ac / dH_bd, indexed [a][c][b][d].
            let mut dp = [[[[0.0; D]; D]; D]; D];
            for (ai, dp_a) in dp.iter_mut().enumerate() {
                for (c, dp_ac) in dp_a.iter_mut().enumerate() {
                    for (b, dp_acb) in dp_ac.iter_mut().enumerate() {
                        for (d, out) in dp_acb.iter_mut().enumerate() {
                            let mut x = a_inv[(d, b)] * q[(ai, c)] - q[(ai, d)] * a_inv[(c, b)];
                            for e in 0..D {
                                x += tangent.get(ai, e, b, d) * a_inv[(c, e)];
                            }
                            *out = det_a * x * v_n;
                        }
                    }
                }
            }
            self.add_point_blocks(s, self.supports.range(p), &dp);
        }
        let free = &s.free;
        for k in 0..free.len() {
            let (slot, a) = ((k / D) as u32, k % D);
            let at = s.system.diagonal(slot, a);
            if !free[k] {
                s.system.values[at] = 1.0;
            } else if newmark {
                s.system.values[at] += 4.0 / (dt * dt) * s.mass[k / D];
            }
        }
    }

    /// Add one point's blocks `K_ij[a][b] = sum_cd G^a_i,c dP[a][c][b][d]
    /// G^b_j,d` (the volume already in `dp`; `G^a` the entry's gradient for
    /// axis `a`), skipping dofs that are not free.
    fn add_point_blocks(
        &self,
        s: &mut ImplicitScratch<D>,
        range: std::ops::Range<usize>,
        dp: &[[[[f64; D]; D]; D]; D],
    ) {
        let slot_of = &self.nodal.entry_slot;
        for ei in range.clone() {
            let si = slot_of[ei];
            if !(0..D).any(|a| s.free[si as usize * D + a]) {
                continue;
            }
            let gi = &s.gradient[ei];
            // B_i[a][b][d] = sum_c G^a_i,c dP[a][c][b][d].
            let mut bi = [[[0.0; D]; D]; D];
            for a in 0..D {
                for c in 0..D {
                    for b in 0..D {
                        for d in 0..D {
                            bi[a][b][d] += gi[a][c] * dp[a][c][b][d];
                        }
                    }
                }
            }
            for ej in range.clone() {
                let gj = &s.gradient[ej];
                let sj = slot_of[ej];
                let Some(start) = s.system.block(si, sj) else {
                    continue;
                };
                let stride = s.system.block_stride(sj);
                for b in 0..D {
                    if !s.free[sj as usize * D + b] {
                        continue;
                    }
                    for a in 0..D {
                        if !s.free[si as usize * D + a] {
                            continue;
                        }
                        let mut k = 0.0;
                        for d in 0..D {
                            k += bi[a][b][d] * gj[b][d];
                        }
                        s.system.values[start + b * stride + a] += k;
                    }
                }
            }
        }
    }
}
