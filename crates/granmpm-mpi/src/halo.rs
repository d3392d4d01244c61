//! How far a material point reaches: its support (the grid nodes it gives
//! to and takes from) and its domain of interaction (the points it may share
//! a velocity field with). Two points further apart than the sum of their
//! reaches never meet in a step, so a rank needs copies (ghosts) of the
//! points within twice the largest reach of its block, and no others.

use granmpm_math::{Tensor, Vector};
use granmpm_solver::MaterialPoints;

/// Half the extent along each axis of the parallelepiped with half-axes
/// the columns of `r` (the box's half-lengths when `r` is diagonal).
fn extent<const D: usize>(r: &Tensor<D>) -> Vector<D> {
    Vector::new(std::array::from_fn(|k| {
        (0..D).map(|j| r[(k, j)].abs()).sum()
    }))
}

/// `|det r| 2^D`, the volume of that parallelepiped.
fn volume<const D: usize>(r: &Tensor<D>) -> f64 {
    r.determinant().abs() * f64::from(1u32 << D)
}

/// The largest reach along any axis of the points `indices` of `points`
/// from their positions, on a grid of spacing `h`, with
/// `critical_density(material)` a material's critical density (`None`
/// without velocity fields).
///
/// The support reaches at most a cell beyond the particle domain's corners
/// (original MPM: a cell; uGIMP and cpGIMP: the domain's half-length and a
/// cell; CPDI: the corners' hats). The domain of interaction is the current
/// or initial particle domain scaled to the critical volume `m / rho_c`:
/// its extent is that domain's times `(V_c / V_domain)^(1/D)`, bounded here
/// over both domains (the largest `extent^D V_c / V_domain`, its root taken
/// once).
pub fn largest_reach<const D: usize>(
    points: &MaterialPoints<D>,
    indices: &[usize],
    h: f64,
    critical_density: impl Fn(usize) -> Option<f64>,
) -> f64 {
    let mut support: f64 = 0.0;
    let mut interaction_pow: f64 = 0.0;
    for &p in indices {
        let (r, r0) = (points.domain(p), points.initial_domain(p));
        let (e, e0) = (extent(&r).max_abs(), extent(&r0).max_abs());
        support = support.max(h + e.max(e0));
        if let Some(rho_c) = critical_density(points.material(p)) {
            let critical_volume = points.mass(p) / rho_c;
            for (d, e) in [(r, e), (r0, e0)] {
                let v = volume(&d);
                if v > 0.0 {
                    interaction_pow = interaction_pow.max(e.powi(D as i32) * critical_volume / v);
                }
            }
        }
    }
    support.max(interaction_pow.powf(1.0 / D as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use granmpm_solver::MaterialPoint;

    #[test]
    fn a_ugimp_point_reaches_a_cell_past_its_domain() {
        let mut pts = MaterialPoints::<2>::new();
        pts.push(MaterialPoint::new(
            [0.0, 0.0],
            [0.05, 0.05],
            1470.0,
            [0.0; 2],
            0,
        ))
        .unwrap();
        let r = largest_reach(&pts, &[0], 0.1, |_| None);
        assert!((r - 0.125).abs() < 1e-15, "{r}");
        // A critical density above the density: the domain of interaction
        // is smaller than the particle domain, the support reaches further.
        let r = largest_reach(&pts, &[0], 0.1, |_| Some(1470.0 * 100.0));
        assert!((r - 0.125).abs() < 1e-15, "{r}");
        // A hundredth of the density: the critical volume is a hundred
        // times the domain's, its sides ten times, a half-length of 0.25 m.
        let r = largest_reach(&pts, &[0], 0.1, |_| Some(14.70));
        assert!((r - 0.25).abs() < 1e-12, "{r}");
    }
}
