//! Phase: particle to grid, into the slots of each point's support.

use crate::Simulation;
use granmpm_constitutive::ConstitutiveModel;
use granmpm_math::Vector;

impl<const D: usize, M: ConstitutiveModel<D>> Simulation<D, M> {
    /// The slots of this step's supports and fields, their values zeroed.
    pub(super) fn build_slots(&mut self) {
        self.nodal.build(
            self.grid.node_count(),
            &self.supports,
            &self.points.field,
            self.field_count,
        );
    }

    /// Step 2, the scatter to the slots of each point's support, with what
    /// the flags ask for: `m_if += S m_p` (`MASS`), `P_if += S m_p v_p`
    /// (`MOMENTUM`), `F_if += -V_p sigma_p G + S m_p (g + b_p)` (`FORCE`).
    /// USL scatters all three; USF the mass and momentum, then the forces
    /// after the stress update; MUSL re-projects the momentum alone.
    pub(super) fn scatter<const MASS: bool, const MOMENTUM: bool, const FORCE: bool>(&mut self) {
        let pts = &self.points;
        let n = pts.len();
        let (mass, velocity, volume, state) = (
            &pts.mass[..n],
            &pts.velocity[..n],
            &pts.volume[..n],
            &pts.state[..n],
        );
        let body = &pts.body_acceleration[..n];
        let (offsets, entries) = (self.supports.offsets(), self.supports.entries());
        let slots = &self.nodal.entry_slot[..entries.len()];
        let values = &mut self.nodal.values;
        let g = self.config.gravity_at(self.step);
        for p in 0..n {
            let (lo, hi) = (offsets[p], offsets[p + 1]);
            let m = mass[p];
            let mv = velocity[p] * m;
            let vs = state[p].stress * volume[p];
            let mg = (g + body[p]) * m;
            for (w, &s) in entries[lo..hi].iter().zip(&slots[lo..hi]) {
                let node = &mut values[s as usize];
                if MASS {
                    node.mass += w.weight * m;
                }
                if MOMENTUM {
                    node.momentum += mv * w.weight;
                }
                if FORCE {
                    node.force += mg * w.weight - vs.mul_vector(&w.gradient);
                }
            }
        }
    }

    /// MUSL: `P_if = sum S m_p v_p` from the updated point velocities.
    pub(super) fn rescatter_momentum(&mut self) {
        self.nodal
            .values
            .iter_mut()
            .for_each(|v| v.momentum = Vector::zeros());
        self.scatter::<false, true, false>();
    }
}
