//! Line charts as SVG (plotters' SVG backend: text needs no font library).

use plotters::prelude::*;
use std::path::Path;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line (for analytic or reference curves).
    Dashed,
    /// Markers only.
    Markers,
}

/// One curve of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// The points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Line, dashed or markers.
    pub style: Style,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Line,
        }
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Dashed,
        }
    }

    /// Markers.
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Markers,
        }
    }
}

/// Where the legend goes, inside the chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Legend {
    /// Upper left corner.
    UpperLeft,
    /// Upper right corner (the default).
    UpperRight,
    /// Lower left corner.
    LowerLeft,
    /// Lower right corner.
    LowerRight,
    /// Middle of the left side.
    MiddleLeft,
    /// Middle of the right side.
    MiddleRight,
}

/// A chart: title, axis labels with units, and its curves.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    /// File stem of the SVG (`experiment-1-velocity`).
    pub name: String,
    /// Title above the chart.
    pub title: String,
    /// Horizontal axis label, with units.
    pub x_label: String,
    /// Vertical axis label, with units.
    pub y_label: String,
    /// Logarithmic axes (for convergence plots).
    pub log_log: bool,
    /// Where the legend goes.
    pub legend: Legend,
    /// The curves.
    pub series: Vec<Series>,
}

impl Plot {
    /// An empty chart with linear axes.
    pub fn new(name: &str, title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            name: name.into(),
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_log: false,
            legend: Legend::UpperRight,
            series: Vec::new(),
        }
    }

    /// The same chart with its legend elsewhere.
    pub fn legend(mut self, legend: Legend) -> Self {
        self.legend = legend;
        self
    }

    /// The same chart with logarithmic axes.
    pub fn log_log(mut self) -> Self {
        self.log_log = true;
        self
    }

    /// Add a curve.
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Add a curve in place.
    pub fn push(&mut self, series: Series) {
        self.series.push(series);
    }

    fn bounds(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let pts: Vec<_> = pts
            .filter(|(x, y)| !self.log_log || (*x > 0.0 && *y > 0.0))
            .collect();
        let fold = |f: fn(&(f64, f64)) -> f64| {
            pts.iter()
                .map(|p| f(p))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                })
        };
        let pad = |(lo, hi): (f64, f64)| {
            if !lo.is_finite() {
                return (0.0, 1.0);
            }
            if self.log_log {
                return (lo / 1.5, hi * 1.5);
            }
            let span = if hi > lo {
                hi - lo
            } else {
                lo.abs().max(1e-12)
            };
            (lo - 0.05 * span, hi + 0.05 * span)
        };
        (pad(fold(|p| p.0)), pad(fold(|p| p.1)))
    }

    /// Write the chart as an SVG file.
    pub fn write_svg(&self, path: &Path) -> Result<(), String> {
        let ((x0, x1), (y0, y1)) = self.bounds();
        let root = SVGBackend::new(path, (900, 540)).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", self.name);
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80);
        let colors = [
            RGBColor(31, 119, 180),
            RGBColor(214, 39, 40),
            RGBColor(44, 160, 44),
            RGBColor(148, 103, 189),
            RGBColor(255, 127, 14),
            RGBColor(23, 190, 207),
            RGBColor(140, 86, 75),
            RGBColor(0, 0, 0),
        ];
        macro_rules! draw {
            ($chart:ident) => {{
                let log = self.log_log;
                let format = move |v: &f64| if log { format!("{v:.0e}") } else { crate::significant(*v, 3) };
                $chart
                    .configure_mesh()
                    .x_desc(&self.x_label)
                    .y_desc(&self.y_label)
                    .x_label_formatter(&format)
                    .y_label_formatter(&format)
                    .label_style(("sans-serif", 13))
                    .draw()
                    .map_err(|e| err(&e))?;
                for (k, s) in self.series.iter().enumerate() {
                    let color = colors[k % colors.len()];
                    let style = color.stroke_width(2);
                    let pts = s.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite());
                    let legend = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 22, y)], style);
                    match s.style {
                        Style::Line => $chart.draw_series(LineSeries::new(pts, style)),
                        Style::Dashed => $chart.draw_series(DashedLineSeries::new(pts, 6, 4, style)),
                        // Markers of different series differ in size, so coinciding ones stay visible.
                        Style::Markers => $chart.draw_series(PointSeries::of_element(
                            pts,
                            3 + 2 * (k % 4) as i32,
                            style,
                            &|c, s, st| EmptyElement::at(c) + Circle::new((0, 0), s, st),
                        )),
                    }
                    .map_err(|e| err(&e))?
                    .label(s.label.clone())
                    .legend(legend);
                }
                $chart
                    .configure_series_labels()
                    .position(match self.legend {
                        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
                        Legend::UpperRight => SeriesLabelPosition::UpperRight,
                        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
                        Legend::LowerRight => SeriesLabelPosition::LowerRight,
                        Legend::MiddleLeft => SeriesLabelPosition::MiddleLeft,
                        Legend::MiddleRight => SeriesLabelPosition::MiddleRight,
                    })
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 13))
                    .draw()
                    .map_err(|e| err(&e))?;
            }};
        }
        if self.log_log {
            let mut chart = builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(|e| err(&e))?;
            draw!(chart);
        } else {
            let mut chart = builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(&e))?;
            draw!(chart);
        }
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }
}
