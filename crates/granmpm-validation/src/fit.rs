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

#[cfg(test)]
mod tests {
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
