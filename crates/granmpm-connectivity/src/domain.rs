//! The domain of interaction of a material point.

use crate::{separating_axes, Bounds, ConnectivityError};
use granmpm_math::{Tensor, Vector};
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

/// The domain of interaction of a material point: its particle domain scaled
/// uniformly about its centre to the critical volume `V_c = m / rho_c`.
///
/// The shape is the particle domain's:
/// * [`DomainOfInteraction::AlignedBox`], `[c - l, c + l]` per axis: every
///   variant in 1D (a segment of length `V_c`); original MPM and uGIMP (the
///   initial particle domain) and cpGIMP (the current one, `l_i = r0_i F_ii`)
///   in 2D and 3D;
/// * [`DomainOfInteraction::Parallelepiped`], `c + R s` with `s in [-1, 1]^D`:
///   CPDI in 2D and 3D, `R = F R0` scaled to `V_c`.
///
/// Two domains *interact* when their intersection has positive measure;
/// touching is not overlapping ([`DomainOfInteraction::overlaps`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum DomainOfInteraction<const D: usize> {
    /// An axis-aligned box.
    AlignedBox {
        /// Centre `c`.
        centre: Vector<D>,
        /// Half-lengths `l` (all > 0).
        half_lengths: Vector<D>,
    },
    /// A parallelepiped (a parallelogram in 2D).
    Parallelepiped {
        /// Centre `c`.
        centre: Vector<D>,
        /// Half-axis vectors as the columns of `R` (`det R > 0`).
        half_axes: Tensor<D>,
    },
}

/// `x^(1/D)`: `x` itself in 1D, a square root in 2D, a cube root in 3D.
#[inline]
pub(crate) fn root<const D: usize>(x: f64) -> f64 {
    match D {
        1 => x,
        2 => x.sqrt(),
        3 => x.cbrt(),
        _ => x.powf(1.0 / D as f64),
    }
}

/// The half side `(V_c / 2^D)^(1/D)` of the cube of volume `V_c`: in 1D
/// exactly `V_c / 2`.
#[inline]
pub fn critical_half_side<const D: usize>(critical_volume: f64) -> f64 {
    root::<D>(critical_volume / (1u64 << D) as f64)
}

/// The factors `(side, mean)` that take half-axes of "volume" `measure`
/// (`prod_k l_k` or `det R`) to a domain of volume `V_c`: every half-axis
/// times `side / mean`, written `side * (l / mean)` so that in 1D the
/// half-length becomes exactly `V_c / 2` (`l / l = 1`).
fn normalised_half_side<const D: usize>(critical_volume: f64, measure: f64) -> (f64, f64) {
    (critical_half_side::<D>(critical_volume), root::<D>(measure))
}

/// The half-lengths `l` scaled uniformly to the box of volume `V_c`, given
/// `side = critical_half_side(V_c)`: `side * (l_k / (prod_j l_j)^(1/D))`
/// (what [`DomainOfInteraction::scaled_box`] makes, for callers that build
/// the box's [`Bounds`] directly).
#[inline]
pub fn scaled_half_lengths<const D: usize>(half_lengths: Vector<D>, side: f64) -> Vector<D> {
    let mean = root::<D>(half_lengths.product());
    half_lengths.map(|l| side * (l / mean))
}

impl<const D: usize> DomainOfInteraction<D> {
    /// The box with the given centre and half-lengths.
    pub fn aligned_box(centre: Vector<D>, half_lengths: Vector<D>) -> Self {
        Self::AlignedBox {
            centre,
            half_lengths,
        }
    }

    /// The parallelepiped `centre + R s`, `s in [-1, 1]^D`. In 1D a
    /// parallelepiped is a segment: the result is the box `centre +- |R|`.
    pub fn parallelepiped(centre: Vector<D>, half_axes: Tensor<D>) -> Self {
        if D == 1 {
            return Self::aligned_box(centre, Vector::splat(half_axes[(0, 0)].abs()));
        }
        Self::Parallelepiped { centre, half_axes }
    }

    /// The axis-aligned particle domain with half-lengths `half_lengths`,
    /// scaled uniformly about `centre` to `critical_volume`: every half-length
    /// times `(V_c / prod_k 2 l_k)^(1/D)`. In 1D, the segment of length `V_c`.
    pub fn scaled_box(centre: Vector<D>, half_lengths: Vector<D>, critical_volume: f64) -> Self {
        Self::aligned_box(
            centre,
            scaled_half_lengths(half_lengths, critical_half_side::<D>(critical_volume)),
        )
    }

    /// The parallelepiped particle domain with half-axes `half_axes` (the
    /// columns of `R`), scaled uniformly about `centre` to `critical_volume`:
    /// `R (V_c / (2^D det R))^(1/D)`. In 1D, the segment of length `V_c`.
    pub fn scaled_parallelepiped(
        centre: Vector<D>,
        half_axes: Tensor<D>,
        critical_volume: f64,
    ) -> Self {
        if D == 1 {
            return Self::scaled_box(centre, half_axes.diagonal(), critical_volume);
        }
        let (side, mean) = normalised_half_side::<D>(critical_volume, half_axes.determinant());
        Self::parallelepiped(centre, half_axes * (side / mean))
    }

    /// The centre.
    pub fn centre(&self) -> Vector<D> {
        match self {
            Self::AlignedBox { centre, .. } | Self::Parallelepiped { centre, .. } => *centre,
        }
    }

    /// The half-axis vectors as the columns of a tensor (`diag(l)` for a box).
    pub fn half_axes(&self) -> Tensor<D> {
        match self {
            Self::AlignedBox { half_lengths, .. } => Tensor::from_diagonal(half_lengths),
            Self::Parallelepiped { half_axes, .. } => *half_axes,
        }
    }

    /// The smallest axis-aligned box holding the domain. For a box, its own
    /// corners `c -+ l`; for a parallelepiped `c -+ sum_k |R_ik|`, widened by
    /// a relative 1e-12 so that round-off never makes it miss a corner.
    pub fn bounds(&self) -> Bounds<D> {
        match self {
            Self::AlignedBox {
                centre,
                half_lengths,
            } => Bounds {
                lower: *centre - *half_lengths,
                upper: *centre + *half_lengths,
            },
            Self::Parallelepiped { centre, half_axes } => {
                let reach = Vector::new(std::array::from_fn(|i| {
                    let r: f64 = (0..D).map(|k| half_axes[(i, k)].abs()).sum();
                    r * (1.0 + 1e-12)
                }));
                Bounds {
                    lower: *centre - reach,
                    upper: *centre + reach,
                }
            }
        }
    }

    /// The volume (length in 1D, area in 2D): `prod_k 2 l_k`, or `2^D det R`.
    pub fn volume(&self) -> f64 {
        let scale = (1u64 << D) as f64;
        match self {
            Self::AlignedBox { half_lengths, .. } => scale * half_lengths.product(),
            Self::Parallelepiped { half_axes, .. } => scale * half_axes.determinant().abs(),
        }
    }

    /// Whether the intersection with `other` has positive measure (touching
    /// is not overlapping). Two boxes: their open intervals overlap on every
    /// axis. Otherwise the separating-axis test, exact but for round-off:
    /// the domains are apart when their projections onto one of the
    /// candidate axes (the face normals of both, and in 3D the cross
    /// products of their edges: 4 axes in 2D, 15 in 3D) do not overlap.
    #[inline]
    pub fn overlaps(&self, other: &Self) -> bool {
        match (self, other) {
            (
                Self::AlignedBox {
                    centre: a,
                    half_lengths: la,
                },
                Self::AlignedBox {
                    centre: b,
                    half_lengths: lb,
                },
            ) => (0..D).all(|k| a[k] - la[k] < b[k] + lb[k] && b[k] - lb[k] < a[k] + la[k]),
            _ => separating_axes::overlaps(
                &(other.centre() - self.centre()),
                &self.half_axes(),
                &other.half_axes(),
            ),
        }
    }

    /// Whether every number of the domain is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            Self::AlignedBox {
                centre,
                half_lengths,
            } => centre.is_finite() && half_lengths.is_finite(),
            Self::Parallelepiped { centre, half_axes } => {
                centre.is_finite() && half_axes.is_finite()
            }
        }
    }
}

impl DomainOfInteraction<1> {
    /// The 1D domain of interaction: the segment of length `critical_volume`
    /// centred on `x`.
    pub fn segment(x: f64, critical_volume: f64) -> Self {
        Self::aligned_box(Vector::new([x]), Vector::new([0.5 * critical_volume]))
    }
}
