//! Line and marker charts as SVG (plotters' SVG backend: text needs no font
//! library), for the validation report and `granmpm plot`; maps of material
//! points at true scale ([`PointMap`]) and movies of them ([`Movie`], an
//! animated SVG a browser plays).
//!
//! A [`Plot`] holds a title, axis labels with units and its [`Series`]; its
//! tick labels are written to the digits that carry meaning ([`significant`]),
//! a tick within round-off of zero reads `0`, and a logarithmic axis labels
//! the abscissae of its data (the grids of a convergence study).
//!
//! **Depends on:** plotters only; no granmpm crate (the CLI and the
//! validation suite both use it).
//!
//! ```
//! use granmpm_plot::{Plot, Series};
//! let plot = Plot::new("parabola", "A parabola", "x (m)", "y (m)")
//!     .with(Series::line("y = x^2", (0..10).map(|i| (i as f64, (i * i) as f64)).collect()));
//! let dir = std::env::temp_dir();
//! plot.write_svg(&dir.join("parabola.svg")).unwrap();
//! ```

mod map;
mod movie;
mod plot;

pub use map::{scale_colour, true_scale_ranges, Colouring, PointMap};
pub use movie::{Frame, Movie, HOLD};
pub use plot::{Legend, Plot, Series, Style};

/// `value` to `digits` significant digits, fixed-point where that reads
/// well, scientific otherwise; never a negative zero.
pub fn significant(value: f64, digits: usize) -> String {
    if !value.is_finite() {
        return format!("{value}");
    }
    if value == 0.0 {
        return "0".into();
    }
    let digits = digits.max(1);
    let exponent = value.abs().log10().floor() as i32;
    let s = if (-4..5).contains(&exponent) {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        format!("{value:.decimals$}")
    } else {
        format!("{value:.prec$e}", prec = digits - 1)
    };
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}
