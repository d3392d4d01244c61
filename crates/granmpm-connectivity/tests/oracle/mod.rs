//! Oracles for the connectivity tests, written independently of the crate's
//! algorithms: the paper's flood fill over all pairs, and the inscribed ball
//! of two parallelepipeds by linear programming. Each test file uses some of them.
#![allow(dead_code)]

use granmpm_connectivity::DomainOfInteraction;
use granmpm_math::Vector;

/// The paper's flood fill: point 0 starts field 0, every point reached
/// through overlaps joins it; the first point left starts the next field.
pub fn flood_fill<const D: usize>(domains: &[DomainOfInteraction<D>]) -> (usize, Vec<u32>) {
    flood_fill_by(domains.len(), |p, q| domains[p].overlaps(&domains[q]))
}

/// The flood fill over `n` points joined where `overlaps(p, q)`.
fn flood_fill_by(n: usize, overlaps: impl Fn(usize, usize) -> bool) -> (usize, Vec<u32>) {
    let mut field = vec![u32::MAX; n];
    let mut count = 0;
    for start in 0..n {
        if field[start] != u32::MAX {
            continue;
        }
        field[start] = count;
        let mut stack = vec![start];
        while let Some(p) = stack.pop() {
            for q in 0..n {
                if field[q] == u32::MAX && overlaps(p, q) {
                    field[q] = count;
                    stack.push(q);
                }
            }
        }
        count += 1;
    }
    (count as usize, field)
}

/// The half-spaces `n . x <= b` (unit `n`) bounding `c + R s`, `|s_k| <= 1`:
/// for each row `u` of `R^-1`, `|u . (x - c)| <= 1`.
fn half_spaces<const D: usize>(d: &DomainOfInteraction<D>) -> Vec<(Vector<D>, f64)> {
    let inv = d.half_axes().inverse().expect("a domain with volume");
    let c = d.centre();
    let mut out = Vec::new();
    for k in 0..D {
        let u = Vector::new(inv.0[k]);
        let len = u.norm();
        for sign in [1.0, -1.0] {
            let n = u * (sign / len);
            out.push((n, 1.0 / len + n.dot(&c)));
        }
    }
    out
}

/// Solve the square system `a x = b` by Gaussian elimination with partial
/// pivoting; `None` when it is (nearly) singular.
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let m = b.len();
    for c in 0..m {
        let p = (c..m).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() < 1e-12 {
            return None;
        }
        a.swap(p, c);
        b.swap(p, c);
        for r in c + 1..m {
            let f = a[r][c] / a[c][c];
            for k in c..m {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; m];
    for r in (0..m).rev() {
        let s: f64 = (r + 1..m).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// The radius `t` of the largest ball inside both domains, positive when
/// their interiors meet, zero when they touch and negative when apart:
/// `max t` subject to `n_i . x + t <= b_i` over both sets of half-spaces. The
/// maximum sits at a vertex of the feasible set in `(x, t)`, where `D + 1`
/// constraints hold with equality; every such choice is tried.
pub fn inscribed_radius<const D: usize>(
    a: &DomainOfInteraction<D>,
    b: &DomainOfInteraction<D>,
) -> f64 {
    let mut planes = half_spaces(a);
    planes.extend(half_spaces(b));
    let m = planes.len();
    let mut best = f64::NEG_INFINITY;
    let mut pick: Vec<usize> = (0..=D).collect();
    loop {
        let rows = pick
            .iter()
            .map(|&i| {
                let mut r: Vec<f64> = planes[i].0 .0.to_vec();
                r.push(1.0);
                r
            })
            .collect();
        let rhs = pick.iter().map(|&i| planes[i].1).collect();
        if let Some(x) = solve(rows, rhs) {
            let t = x[D];
            let p = Vector::<D>::new(std::array::from_fn(|k| x[k]));
            let scale = 1.0 + p.norm();
            if planes
                .iter()
                .all(|(n, b)| n.dot(&p) + t <= b + 1e-10 * scale)
            {
                best = best.max(t);
            }
        }
        // Next combination of D + 1 out of m.
        let mut k = D;
        loop {
            if pick[k] < m - (D + 1 - k) {
                pick[k] += 1;
                for j in k + 1..=D {
                    pick[j] = pick[j - 1] + 1;
                }
                break;
            }
            if k == 0 {
                return best;
            }
            k -= 1;
        }
    }
}

/// The flood fill on a periodic space: `p` and `q` interact when `p`
/// overlaps `q` shifted by any `k L` (`k` in -2..=2 per periodic axis, more
/// than any two narrower-than-a-period domains with centres in one period
/// can need).
pub fn periodic_flood_fill<const D: usize>(
    domains: &[DomainOfInteraction<D>],
    period: [Option<f64>; D],
) -> (usize, Vec<u32>) {
    let mut shifts = vec![Vector::<D>::zeros()];
    for (a, l) in period.iter().enumerate() {
        if let Some(l) = l {
            let mut next = Vec::new();
            for s in &shifts {
                for k in -2..=2 {
                    let mut t = *s;
                    t[a] = k as f64 * l;
                    next.push(t);
                }
            }
            shifts = next;
        }
    }
    let moved = |d: &DomainOfInteraction<D>, s: Vector<D>| match *d {
        DomainOfInteraction::AlignedBox {
            centre,
            half_lengths,
        } => DomainOfInteraction::aligned_box(centre + s, half_lengths),
        DomainOfInteraction::Parallelepiped { centre, half_axes } => {
            DomainOfInteraction::parallelepiped(centre + s, half_axes)
        }
    };
    flood_fill_by(domains.len(), |p, q| {
        shifts
            .iter()
            .any(|&s| domains[p].overlaps(&moved(&domains[q], s)))
    })
}
