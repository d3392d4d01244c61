//! The full 3 x 3 stress of a material point, and the hypoelastic trial
//! stress the plastic models start from.

use crate::{Kinematics, LinearElastic, MaterialState};
use granmpm_math::Tensor;

/// The full Cauchy stress of `state` as a 3 x 3 tensor: `stress` itself in
/// 3D; in 2D (plane strain) the in-plane components with `sigma_zz` and zero
/// out-of-plane shear; in 1D (uniaxial stress) `sigma_xx` alone.
pub fn full_stress<const D: usize>(state: &MaterialState<D>) -> Tensor<3> {
    let mut t = embed(&state.stress);
    if D == 2 {
        t[(2, 2)] = state.stress_zz;
    }
    t
}

/// `t` (`D x D`) as the top-left block of a 3 x 3 tensor, zero elsewhere.
pub(crate) fn embed<const D: usize>(t: &Tensor<D>) -> Tensor<3> {
    let mut out = Tensor::<3>::zeros();
    for i in 0..D.min(3) {
        for j in 0..D.min(3) {
            out[(i, j)] = t[(i, j)];
        }
    }
    out
}

/// Store the full stress `t` in `state`: its top-left `D x D` block, and in
/// 2D its `zz` component as `sigma_zz`. (Only meaningful in 2D and 3D, where
/// the models that call it are defined.)
pub(crate) fn store_full_stress<const D: usize>(t: &Tensor<3>, state: &mut MaterialState<D>) {
    for i in 0..D.min(3) {
        for j in 0..D.min(3) {
            state.stress[(i, j)] = t[(i, j)];
        }
    }
    state.stress_zz = if D == 2 { t[(2, 2)] } else { 0.0 };
}

/// The pressure `p = -tr(t) / 3` (compression positive) and the deviator
/// `s = t + p I` of a full stress, with `tau = |s| / sqrt(2)`.
pub(crate) fn split(t: &Tensor<3>) -> (f64, Tensor<3>, f64) {
    let p = -t.trace() / 3.0;
    let s = *t + Tensor::identity() * p;
    (p, s, (0.5 * s.double_dot(&s)).sqrt())
}

/// The hypoelastic Jaumann trial stress from the full stress of `state`
/// under the step's velocity gradient `l` (embedded in 3D) over `dt`:
/// `T_tr = T + dt (2G D + lambda tr(D) I + W T - T W)`.
pub(crate) fn elastic_trial<const D: usize>(
    elastic: &LinearElastic,
    state: &MaterialState<D>,
    k: &Kinematics<D>,
) -> Tensor<3> {
    let t = full_stress(state);
    t + elastic.stress_increment(&t, &embed(&k.velocity_gradient), k.dt)
}
