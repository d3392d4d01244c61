//! Shape functions of original MPM, uGIMP, cpGIMP and CPDI.

use crate::cpdi::push_cpdi;
use crate::factors::{visit_products, AxisFactor, FactorSupports};
use crate::gimp::{gimp_1d, push_gimp, push_gimp_factors};
use crate::{Grid, NodeWeight, SupportError, Supports};
use granmpm_math::{Tensor, Vector};
use serde::{Deserialize, Serialize};

/// The linear hat `N(xi) = max(0, 1 - |xi|)` in units of the grid spacing.
#[inline]
pub fn hat(xi: f64) -> f64 {
    (1.0 - xi.abs()).max(0.0)
}

/// The antiderivative `Phi(xi) = int_{-inf}^{xi} N`: 0 below -1,
/// `(1 + xi)^2 / 2` on [-1, 0], `1 - (1 - xi)^2 / 2` on [0, 1], 1 above.
#[inline]
pub fn hat_antiderivative(xi: f64) -> f64 {
    if xi <= -1.0 {
        0.0
    } else if xi <= 0.0 {
        0.5 * (1.0 + xi) * (1.0 + xi)
    } else if xi < 1.0 {
        1.0 - 0.5 * (1.0 - xi) * (1.0 - xi)
    } else {
        1.0
    }
}

/// `floor(x)` as an integer, exact for |x| < 2^62 (saturating beyond), without a libm call
/// (baseline x86-64 has no rounding instruction). `x` must be finite.
#[inline(always)]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// How the weights `S_ip` and gradients `G_ip` of a material point are made.
///
/// The particle domain is given as a tensor `R` whose columns are its
/// half-axis vectors (the domain is `x_p + R s`, `s in [-1, 1]^D`). Original
/// MPM ignores it; uGIMP and cpGIMP use its diagonal as the half-lengths of an
/// axis-aligned box; CPDI uses it whole. uGIMP and cpGIMP differ only in how
/// the solver evolves the domain (fixed, or following the deformation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeFunction {
    /// Original MPM (Sulsky et al. 1994): linear hats at the point.
    Mpm,
    /// uGIMP (Bardenhagen & Kober 2004): hat averaged over a domain fixed at its initial size.
    Ugimp,
    /// cpGIMP: hat averaged over a domain that follows the deformation.
    Cpgimp,
    /// CPDI (Sadeghirad et al. 2011): hats at the corners of the particle domain.
    Cpdi,
}

impl ShapeFunction {
    /// All four variants, in the paper's order.
    pub const ALL: [ShapeFunction; 4] = [Self::Mpm, Self::Ugimp, Self::Cpgimp, Self::Cpdi];

    /// A short lower-case name (`mpm`, `ugimp`, `cpgimp`, `cpdi`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Mpm => "mpm",
            Self::Ugimp => "ugimp",
            Self::Cpgimp => "cpgimp",
            Self::Cpdi => "cpdi",
        }
    }

    /// Whether the particle domain follows the deformation (cpGIMP, CPDI).
    pub fn domain_follows_deformation(self) -> bool {
        matches!(self, Self::Cpgimp | Self::Cpdi)
    }

    /// The particle domain (half-axes as columns) of a point whose initial
    /// domain is `initial` at deformation gradient `f`: the initial one in
    /// original MPM and uGIMP, the box `diag(F_ii r0_i)` in cpGIMP, `F R0`
    /// in CPDI.
    #[inline]
    pub fn deformed_domain<const D: usize>(self, initial: &Tensor<D>, f: &Tensor<D>) -> Tensor<D> {
        match self {
            Self::Mpm | Self::Ugimp => *initial,
            Self::Cpgimp => Tensor::from_diagonal(&f.diagonal().component_mul(&initial.diagonal())),
            Self::Cpdi => *f * *initial,
        }
    }

    /// Append to `out` the support of the point at `position` with particle
    /// domain `half_axes`: every grid node with a non-zero weight or gradient,
    /// each once.
    ///
    /// On error nothing is appended. In 1D, GIMP takes a direct path; it
    /// gives the same bits as [`ShapeFunction::push_support_generic`].
    pub fn push_support<const D: usize>(
        self,
        grid: &Grid<D>,
        position: &Vector<D>,
        half_axes: &Tensor<D>,
        out: &mut Supports<D>,
    ) -> Result<(), SupportError> {
        self.push(grid, position, half_axes, out, Path::Direct1d)
    }

    /// [`ShapeFunction::push_support`] by the code every dimension shares
    /// (the one 2D and 3D always take), without the 1D direct path: for the
    /// tests that show both give the same bits.
    pub fn push_support_generic<const D: usize>(
        self,
        grid: &Grid<D>,
        position: &Vector<D>,
        half_axes: &Tensor<D>,
        out: &mut Supports<D>,
    ) -> Result<(), SupportError> {
        self.push(grid, position, half_axes, out, Path::Generic)
    }

    #[inline]
    fn push<const D: usize>(
        self,
        grid: &Grid<D>,
        position: &Vector<D>,
        half_axes: &Tensor<D>,
        out: &mut Supports<D>,
        path: Path,
    ) -> Result<(), SupportError> {
        if !position.is_finite() || !half_axes.is_finite() {
            return Err(SupportError::NotFinite);
        }
        let r = match self {
            Self::Mpm => push_mpm(grid, position, out),
            Self::Ugimp | Self::Cpgimp
                if D == 1 && path == Path::Direct1d && !grid.is_periodic(0) =>
            {
                gimp_1d(grid, position[0], half_axes[(0, 0)], out)
            }
            Self::Ugimp | Self::Cpgimp => push_gimp(grid, position, &half_axes.diagonal(), out),
            Self::Cpdi => push_cpdi(grid, position, half_axes, out),
        };
        let r = r.and_then(|()| {
            let sum: f64 = out.open_entries_mut().iter().map(|e| e.weight).sum();
            check_weight_sum(grid, position, sum)
        });
        match r {
            Ok(()) => {
                out.finish_point();
                Ok(())
            }
            Err(e) => {
                out.abandon_point();
                Err(e)
            }
        }
    }
}

impl ShapeFunction {
    /// Whether the support is a tensor product of 1D weights (original MPM,
    /// uGIMP, cpGIMP), which [`ShapeFunction::push_factors`] stores as its
    /// per-axis factors; CPDI's is not.
    pub fn is_tensor_product(self) -> bool {
        self != Self::Cpdi
    }

    /// [`ShapeFunction::push_support`] into a [`FactorSupports`]: the same
    /// support, with the same checks and errors, as its per-axis factors
    /// (visited, it gives the same entries bit for bit). CPDI's support is
    /// not a tensor product: [`SupportError::NotTensorProduct`].
    pub fn push_factors<const D: usize>(
        self,
        grid: &Grid<D>,
        position: &Vector<D>,
        half_axes: &Tensor<D>,
        out: &mut FactorSupports<D>,
    ) -> Result<(), SupportError> {
        if !position.is_finite() || !half_axes.is_finite() {
            return Err(SupportError::NotFinite);
        }
        let mut counts = [0usize; D];
        let r = match self {
            Self::Mpm => push_mpm_factors(grid, position, out, &mut counts).map(|()| None),
            Self::Ugimp | Self::Cpgimp => {
                push_gimp_factors(grid, position, &half_axes.diagonal(), out, &mut counts)
            }
            Self::Cpdi => Err(SupportError::NotTensorProduct),
        };
        // The weight sum, and the nodes the entries reach, in one visit;
        // not where the weights sum to one by construction (the bounds are
        // then known).
        let mut bounds = (u32::MAX, 0);
        let r = r.and_then(|known| {
            if let Some(known) = known {
                bounds = known;
                return Ok(());
            }
            let (offsets, factors) = out.open_factors();
            let mut sum = 0.0;
            let mut add = |_, w: &NodeWeight<D>| {
                sum += w.weight;
                bounds = (bounds.0.min(w.node), bounds.1.max(w.node + 1));
            };
            visit_products::<D>(counts.map(|c| c as u8), offsets, factors, 0, &mut add);
            check_weight_sum(grid, position, sum)
        });
        match r {
            Ok(()) if out.finish_point(counts, bounds) => Ok(()),
            Ok(()) => Err(SupportError::DomainTooWide {
                axis: (0..D).find(|&a| counts[a] > u8::MAX as usize).unwrap_or(0),
                cells: 2.0 * half_axes.diagonal().max_abs() * grid.inv_spacing(),
            }),
            Err(e) => {
                out.abandon_point();
                Err(e)
            }
        }
    }
}

/// The whole support: its weights sum to one (the partition of unity of
/// every variant), or the point has lost it (its domain too small for the
/// coordinates to resolve, or its position beyond them).
#[inline(always)]
fn check_weight_sum<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    sum: f64,
) -> Result<(), SupportError> {
    // Far from the origin the cell coordinate itself carries round-off
    // of about eps (|x| + |origin|) / h cells.
    let magnitude = (0..D)
        .map(|k| position[k].abs() + grid.origin()[k].abs())
        .fold(0.0, f64::max);
    let tolerance = WEIGHT_SUM_TOLERANCE + 16.0 * f64::EPSILON * magnitude * grid.inv_spacing();
    if (sum - 1.0).abs() <= tolerance {
        Ok(())
    } else {
        Err(SupportError::WeightsLost { sum })
    }
}

/// Whether 1D GIMP may take its direct path.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Path {
    Direct1d,
    Generic,
}

/// How far the weights of a support may sum from one near the origin:
/// round-off of a few dozen terms is 1e-15; a domain of 1e-6 of a cell
/// loses 1e-10 to the cancellation in `Phi(b) - Phi(a)`. Far from the origin
/// the round-off of the cell coordinate is added.
const WEIGHT_SUM_TOLERANCE: f64 = 1e-9;

/// A GIMP domain may be at most this many cells wide along an axis (its
/// support then spans up to `MAX_DOMAIN_CELLS + 3` nodes).
pub const MAX_DOMAIN_CELLS: f64 = 16.0;

/// The node index along `axis` of `k`: wrapped along a periodic axis, an
/// error beyond the ends of any other.
#[inline]
pub(crate) fn check_axis<const D: usize>(
    grid: &Grid<D>,
    axis: usize,
    k: i64,
) -> Result<usize, SupportError> {
    grid.wrap_index(axis, k).ok_or(SupportError::OutsideGrid {
        axis,
        node_index: k,
        last_node: grid.cells()[axis],
    })
}

/// The weight `prod_a s_a` and gradient `(g_b prod_{a != b} s_a)_b` of a
/// tensor-product node whose axis `a` contributes `factor(a) = (s_a, g_a)`.
#[inline(always)]
pub(crate) fn tensor_product<const D: usize>(
    factor: impl Fn(usize) -> (f64, f64),
) -> (f64, Vector<D>) {
    let mut weight = 1.0;
    let mut gradient = Vector::splat(1.0);
    for axis in 0..D {
        let (s, g) = factor(axis);
        weight *= s;
        for b in 0..D {
            gradient[b] *= if b == axis { g } else { s };
        }
    }
    (weight, gradient)
}

/// Append the entry unless both its weight and its gradient are zero.
#[inline(always)]
pub(crate) fn push_nonzero<const D: usize>(
    out: &mut Supports<D>,
    node: usize,
    weight: f64,
    gradient: Vector<D>,
) {
    if weight != 0.0 || gradient.max_abs() != 0.0 {
        out.push_entry(NodeWeight {
            node: node as u32,
            weight,
            gradient,
        });
    }
}

/// Original MPM: per axis, the flat offsets of the lower and upper node of
/// the point's cell and the point's fraction across it.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(crate) fn mpm_cell<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
) -> Result<([usize; D], [usize; D], [f64; D]), SupportError> {
    let inv_h = grid.inv_spacing();
    let origin = grid.origin();
    let strides = grid.strides();
    let mut lower = [0usize; D];
    let mut upper = [0usize; D];
    let mut frac = [0.0; D];
    for axis in 0..D {
        let xi = (position[axis] - origin[axis]) * inv_h;
        let n = grid.cells()[axis];
        let mut e = floor_i64(xi);
        if grid.is_periodic(axis) {
            frac[axis] = xi - e as f64;
            lower[axis] = check_axis(grid, axis, e)? * strides[axis];
            upper[axis] = check_axis(grid, axis, e.saturating_add(1))? * strides[axis];
            continue;
        }
        // A point exactly on the last node of an axis belongs to the last cell.
        if e == n as i64 && xi == n as f64 {
            e -= 1;
        }
        if e < 0 || e >= n as i64 {
            // The support needs node e (below) or e + 1 (above) of this axis.
            let node_index = if e < 0 { e } else { e.saturating_add(1) };
            return Err(SupportError::OutsideGrid {
                axis,
                node_index,
                last_node: n,
            });
        }
        frac[axis] = xi - e as f64;
        lower[axis] = e as usize * strides[axis];
        upper[axis] = lower[axis] + strides[axis];
    }
    Ok((lower, upper, frac))
}

/// Original MPM: the hats of the `2^D` nodes of the point's cell, directly.
#[inline]
fn push_mpm<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    out: &mut Supports<D>,
) -> Result<(), SupportError> {
    let inv_h = grid.inv_spacing();
    let (lower, upper, frac) = mpm_cell(grid, position)?;
    for corner in 0..1usize << D {
        let up = |axis: usize| corner >> axis & 1 == 1;
        let node = (0..D)
            .map(|a| if up(a) { upper[a] } else { lower[a] })
            .sum::<usize>();
        let (weight, gradient) = tensor_product(|axis| {
            if up(axis) {
                (frac[axis], inv_h)
            } else {
                (1.0 - frac[axis], -inv_h)
            }
        });
        push_nonzero(out, node, weight, gradient);
    }
    Ok(())
}

/// Original MPM as per-axis factors: the lower node `(1 - f, -1/h)` and
/// the upper `(f, 1/h)` of each axis (the products in the order of
/// [`push_mpm`]'s corners).
#[inline]
fn push_mpm_factors<const D: usize>(
    grid: &Grid<D>,
    position: &Vector<D>,
    out: &mut FactorSupports<D>,
    counts: &mut [usize; D],
) -> Result<(), SupportError> {
    let inv_h = grid.inv_spacing();
    let (lower, upper, frac) = mpm_cell(grid, position)?;
    for axis in 0..D {
        out.push_factor(AxisFactor {
            offset: lower[axis] as u32,
            weight: 1.0 - frac[axis],
            derivative: -inv_h,
        });
        out.push_factor(AxisFactor {
            offset: upper[axis] as u32,
            weight: frac[axis],
            derivative: inv_h,
        });
        counts[axis] = 2;
    }
    Ok(())
}
