//! Convergence orders by least squares.

/// The slope of the least-squares line through `(ln h_k, ln e_k)`: the
/// observed order of convergence of errors `e` on grids `h`. `None` with
/// fewer than two points or a non-positive value.
pub fn order(h: &[f64], e: &[f64]) -> Option<f64> {
    if h.len() != e.len() || h.len() < 2 || h.iter().chain(e).any(|&x| !(x > 0.0 && x.is_finite()))
    {
        return None;
    }
    let n = h.len() as f64;
    let (x, y): (Vec<f64>, Vec<f64>) = h.iter().zip(e).map(|(h, e)| (h.ln(), e.ln())).unzip();
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = x.iter().map(|x| (x - mx) * (x - mx)).sum();
    Some(sxy / sxx)
}

/// The least-squares line `y = slope x + intercept`: `(slope, intercept)`.
/// `None` with fewer than two points or all `x` equal.
pub fn line(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = x.iter().map(|x| (x - mx) * (x - mx)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some((slope, my - slope * mx))
}

/// A shifted power law `y = c (x - x0)^b` fitted by least squares in
/// `ln y` over `ln (x - x0)`, the shift `x0` scanned below the smallest `x`
/// (from `-x_min` to `x_min (1 - 1e-3)`, 4000 steps, then refined around the
/// best): `(x0, b, c)`. `None` with fewer than three points or a
/// non-positive `x` or `y`.
pub fn shifted_power(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    if x.len() != y.len() || x.len() < 3 || x.iter().chain(y).any(|&v| !(v > 0.0 && v.is_finite()))
    {
        return None;
    }
    let x_min = x.iter().copied().fold(f64::INFINITY, f64::min);
    let ln_y: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let residual = |x0: f64| -> Option<(f64, f64, f64)> {
        let ln_x: Vec<f64> = x.iter().map(|v| (v - x0).ln()).collect();
        let (b, ln_c) = line(&ln_x, &ln_y)?;
        let r = ln_x
            .iter()
            .zip(&ln_y)
            .map(|(lx, ly)| (ly - ln_c - b * lx).powi(2))
            .sum::<f64>();
        Some((r, b, ln_c.exp()))
    };
    let (mut lo, mut hi) = (-x_min, x_min * (1.0 - 1e-3));
    let mut best: Option<(f64, f64, f64, f64)> = None;
    for _ in 0..3 {
        let steps = 4000;
        for k in 0..=steps {
            let x0 = lo + (hi - lo) * k as f64 / steps as f64;
            if let Some((r, b, c)) = residual(x0) {
                if best.is_none_or(|(rb, ..)| r < rb) {
                    best = Some((r, x0, b, c));
                }
            }
        }
        let (_, x0, ..) = best?;
        let width = (hi - lo) / steps as f64;
        (lo, hi) = ((x0 - width).max(lo), (x0 + width).min(hi));
    }
    best.map(|(_, x0, b, c)| (x0, b, c))
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_shifted_power_law_is_recovered() {
        let x = [0.02, 0.03, 0.04, 0.05];
        let y: Vec<f64> = x
            .iter()
            .map(|x: &f64| 2.5 * (x - 0.004).powf(1.5))
            .collect();
        let (x0, b, c) = super::shifted_power(&x, &y).unwrap();
        // Three scans leave a step of 0.04 (2 / 4000)^2 / 4000 = 2.5e-12 in x0.
        assert!((x0 - 0.004).abs() < 1e-9, "{x0}");
        assert!((b - 1.5).abs() < 1e-6, "{b}");
        assert!((c / 2.5 - 1.0).abs() < 1e-5, "{c}");
        assert_eq!(super::line(&[1.0, 2.0], &[3.0, 5.0]), Some((2.0, 1.0)));
        assert_eq!(super::line(&[1.0, 1.0], &[3.0, 5.0]), None);
    }

    #[test]
    fn exact_power_laws() {
        let h = [0.1, 0.05, 0.025, 0.0125];
        let e2: Vec<f64> = h.iter().map(|h| 3.0 * h * h).collect();
        assert!((super::order(&h, &e2).unwrap() - 2.0).abs() < 1e-12);
        let e1: Vec<f64> = h.iter().map(|h| 0.5 * h).collect();
        assert!((super::order(&h, &e1).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(super::order(&h[..1], &e1[..1]), None);
        assert_eq!(super::order(&h, &[1.0, 0.0, 1.0, 1.0]), None);
    }
}
