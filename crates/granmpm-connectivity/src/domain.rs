//! The domain of interaction of a material point.

use crate::ConnectivityError;
use granmpm_math::Vector;
use serde::{Deserialize, Serialize};

/// The critical volume `V_c = m / rho_c` of a point of mass `m` for a material
/// of critical density `rho_c`.
pub fn critical_volume(mass: f64, critical_density: f64) -> Result<f64, ConnectivityError> {
    for (quantity, value) in [("mass", mass), ("critical_density", critical_density)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(ConnectivityError::NotPositive { quantity, value });
        }
    }
    Ok(mass / critical_density)
}

/// An axis-aligned box `[centre - half_extent, centre + half_extent]`: the
/// domain of interaction of a material point (a segment in 1D; in 2D and 3D
/// the square or box of original MPM, uGIMP and cpGIMP).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DomainOfInteraction<const D: usize> {
    /// Lower corner.
    pub lower: Vector<D>,
    /// Upper corner.
    pub upper: Vector<D>,
}

impl<const D: usize> DomainOfInteraction<D> {
    /// The box with the given centre and half-extents.
    pub fn new(centre: Vector<D>, half_extent: Vector<D>) -> Self {
        Self {
            lower: centre - half_extent,
            upper: centre + half_extent,
        }
    }

    /// The particle domain with half-lengths `half_lengths` scaled uniformly
    /// about `centre` to the critical volume: every half-length times
    /// `(V_c / prod_k 2 l_k)^(1/D)`. In 1D this is the segment of length `V_c`.
    pub fn from_particle_domain(
        centre: Vector<D>,
        half_lengths: Vector<D>,
        critical_volume: f64,
    ) -> Self {
        if D == 1 {
            return Self::new(centre, Vector::splat(0.5 * critical_volume));
        }
        let volume = (half_lengths * 2.0).product();
        let scale = (critical_volume / volume).powf(1.0 / D as f64);
        Self::new(centre, half_lengths * scale)
    }

    /// The volume (length, area) of the box.
    pub fn volume(&self) -> f64 {
        (self.upper - self.lower).product()
    }

    /// Whether the intersection with `other` has positive measure: the open
    /// intervals overlap on every axis (touching is not overlapping).
    #[inline]
    pub fn overlaps(&self, other: &Self) -> bool {
        (0..D).all(|k| self.lower[k] < other.upper[k] && other.lower[k] < self.upper[k])
    }

    /// Whether both corners are finite.
    pub fn is_finite(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }
}

impl DomainOfInteraction<1> {
    /// The 1D domain of interaction: the segment of length `critical_volume`
    /// centred on `x`.
    pub fn segment(x: f64, critical_volume: f64) -> Self {
        Self::new(Vector::new([x]), Vector::new([0.5 * critical_volume]))
    }
}
