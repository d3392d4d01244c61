//! The separating-axis test for two parallelepipeds.
//!
//! Two convex polytopes are apart (their intersection has no interior) if and
//! only if their projections onto some axis do not overlap, and it suffices to
//! try the normals of their faces and, in 3D, the cross products of an edge of
//! one with an edge of the other. A parallelepiped `c + R s`, `s in [-1, 1]^D`,
//! projects onto the axis `n` as the interval `n . c -+ sum_k |n . r_k|`
//! (`r_k` the columns of `R`), so `A` and `B` (centres `d` apart) are apart
//! along `n` when `|n . d| >= sum_k |n . a_k| + sum_k |n . b_k|`. Equality is
//! touching, which is not overlapping.

use granmpm_math::{Tensor, Vector};

/// Whether the projections onto `n` leave a gap or touch. An axis that is
/// exactly zero (a cross product of parallel edges) proves nothing.
#[inline(always)]
fn apart_along<const D: usize>(n: &Vector<D>, d: &Vector<D>, a: &Tensor<D>, b: &Tensor<D>) -> bool {
    let mut reach = 0.0;
    for k in 0..D {
        reach += n.dot(&a.column(k)).abs() + n.dot(&b.column(k)).abs();
    }
    reach > 0.0 && n.dot(d).abs() >= reach
}

fn cross(a: &Vector<3>, b: &Vector<3>) -> Vector<3> {
    Vector::new([
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ])
}

/// Copy a `D`-vector into a 3-vector (D = 3 only) and back.
fn to3<const D: usize>(v: &Vector<D>) -> Vector<3> {
    Vector::new(std::array::from_fn(|k| if k < D { v[k] } else { 0.0 }))
}

fn from3<const D: usize>(v: &Vector<3>) -> Vector<D> {
    Vector::new(std::array::from_fn(|k| v[k]))
}

/// Whether the parallelepipeds `{a s}` and `{d + b s}` (half-axes as the
/// columns of `a` and `b`) overlap with positive measure. Exact for `D <= 3`
/// but for round-off; for `D > 3` only face normals are tried, so a pair
/// apart along some other axis may be reported as overlapping.
pub(crate) fn overlaps<const D: usize>(d: &Vector<D>, a: &Tensor<D>, b: &Tensor<D>) -> bool {
    match D {
        1 => d[0].abs() < a[(0, 0)].abs() + b[(0, 0)].abs(),
        2 => {
            // The normal of the faces along r is perp(r) = (-r_y, r_x).
            let perp = |r: Vector<D>| {
                Vector::<D>::new(std::array::from_fn(|k| if k == 0 { -r[1] } else { r[0] }))
            };
            let axes = [
                perp(a.column(0)),
                perp(a.column(1)),
                perp(b.column(0)),
                perp(b.column(1)),
            ];
            !axes.iter().any(|n| apart_along(n, d, a, b))
        }
        3 => {
            let ea: [Vector<3>; 3] = std::array::from_fn(|k| to3(&a.column(k)));
            let eb: [Vector<3>; 3] = std::array::from_fn(|k| to3(&b.column(k)));
            let mut axes = [Vector::<3>::zeros(); 15];
            for (k, (i, j)) in [(0, 1), (1, 2), (2, 0)].into_iter().enumerate() {
                axes[2 * k] = cross(&ea[i], &ea[j]);
                axes[2 * k + 1] = cross(&eb[i], &eb[j]);
            }
            for (i, x) in ea.iter().enumerate() {
                for (j, y) in eb.iter().enumerate() {
                    axes[6 + 3 * i + j] = cross(x, y);
                }
            }
            !axes.iter().any(|n| apart_along(&from3::<D>(n), d, a, b))
        }
        _ => {
            // The face normals of a are the rows of a^-1 (the dual basis).
            let normals = |t: &Tensor<D>| t.inverse().map(|inv| inv.0).ok();
            let rows: Vec<[f64; D]> = [normals(a), normals(b)]
                .into_iter()
                .flatten()
                .flat_map(|m| m.into_iter())
                .collect();
            !rows.iter().any(|r| apart_along(&Vector::new(*r), d, a, b))
        }
    }
}
