//! Phase: the grid update (momentum, damping, fixed axes, walls).

use crate::Simulation;
use granmpm_constitutive::ConstitutiveModel;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// Step 3: local damping if asked (`F_if -= alpha |F_if| sign(v_if)`, per
    /// axis, with `v_if = P_if / m_if` before the update), `P_if += F_if dt`,
    /// then `P_if = F_if = 0` along fixed axes, then the walls' contact.
    pub(super) fn integrate_nodes(&mut self) {
        let dt = self.config.dt;
        let alpha = self.config.local_damping;
        if alpha > 0.0 {
            let threshold = self.mass_threshold;
            for v in &mut self.nodal.values {
                if v.mass > threshold {
                    for k in 0..D {
                        let direction = v.momentum[k];
                        if direction != 0.0 {
                            v.force[k] -= alpha * v.force[k].abs() * direction.signum();
                        }
                    }
                }
            }
        }
        for v in &mut self.nodal.values {
            v.momentum += v.force * dt;
        }
        self.apply_fixed(true);
        self.apply_walls(true);
    }

    /// `P_if = 0` (and with `force`, `F_if = 0`) along the fixed axes of every slot.
    fn apply_fixed(&mut self, force: bool) {
        if !self.has_fixed {
            return;
        }
        let nodal = &mut self.nodal;
        for (v, &node) in nodal.values.iter_mut().zip(&nodal.slot_node) {
            let mask = self.fixed[node as usize];
            for k in 0..D {
                if mask >> k & 1 == 1 {
                    v.momentum[k] = 0.0;
                    if force {
                        v.force[k] = 0.0;
                    }
                }
            }
        }
    }

    /// `P_if = 0` along fixed axes (before a gradient is taken in USF and MUSL).
    pub(super) fn fix_momentum(&mut self) {
        self.apply_fixed(false);
        self.apply_walls(false);
    }
}
