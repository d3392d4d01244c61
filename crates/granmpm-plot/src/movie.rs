//! Movies of a run: its frames as point maps at true scale on one set of
//! axes, in one animated SVG (SMIL) that a browser plays without a player
//! or a script, looping, the last frame held. A viewer that does not
//! animate (an image converter) shows the last frame.

use crate::map::{
    canvas, colour_bar, padded_bounds, true_scale_chart, value_range, BAR, MARGIN, X_LABELS,
};
use crate::plot::PALETTE;
use crate::{scale_colour, Colouring};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// One frame of a [`Movie`]: the points at one moment.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Shown beside the map while the frame is (its time: `t = 0.35 s`).
    pub caption: String,
    /// The points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Their colours: of one kind in every frame, the same category names.
    pub colouring: Colouring,
    /// Outlines drawn over the points (rigid bodies, where they are at this
    /// frame), each a name and a polyline.
    pub outlines: Vec<(String, Vec<(f64, f64)>)>,
}

/// An animation of point maps: every frame on the axes that hold all of
/// them, at one scale on both, the values on one colour scale (the
/// smallest and largest of the whole run).
#[derive(Clone, Debug, PartialEq)]
pub struct Movie {
    /// File stem of the SVG.
    pub name: String,
    /// Title above the map.
    pub title: String,
    /// Horizontal axis label, with units.
    pub x_label: String,
    /// Vertical axis label, with units.
    pub y_label: String,
    /// The frames, in order.
    pub frames: Vec<Frame>,
    /// How long each frame shows, in seconds (the last is held for
    /// [`HOLD`] more).
    pub frame_seconds: f64,
}

/// How long the last frame is held before the movie starts again, in
/// seconds.
pub const HOLD: f64 = 2.0;

/// Values share a colour when they fall in one of this many bands of the
/// run's range (one path per band and frame keeps the file small).
const BANDS: usize = 64;

/// A point's diameter in pixels (as the maps' circles of radius 2).
const DOT: f64 = 4.0;

/// `text` with the characters XML reserves escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The affine map from data to pixels of a drawn chart, from the pixels of
/// two corners of its ranges.
#[derive(Clone, Copy, Debug)]
struct ToPixels {
    x: (f64, f64),
    y: (f64, f64),
}

impl ToPixels {
    fn at(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (self.x.0 + self.x.1 * x, self.y.0 + self.y.1 * y)
    }
}

/// What the drawn axes tell the frames.
struct Axes {
    /// From data to pixels.
    to_pixels: ToPixels,
    /// The plotting area's upper left and lower right corners, in pixels.
    corners: ((i32, i32), (i32, i32)),
    /// Where the frames' captions go, in pixels.
    caption_at: (i32, i32),
}

impl Movie {
    /// What the frames' colourings have in common: the category names
    /// (`None` for values). Frames of both kinds, different names or
    /// colours that do not match their points are refused.
    fn names(&self) -> Result<Option<&[String]>, String> {
        let first = match self.frames.first() {
            Some(f) => &f.colouring,
            None => return Err("a movie needs a frame".into()),
        };
        for (k, frame) in self.frames.iter().enumerate() {
            let count = frame.colouring.count()?;
            if count != frame.points.len() {
                return Err(format!(
                    "frame {k}: {count} colours for {} points",
                    frame.points.len()
                ));
            }
            let same = match (first, &frame.colouring) {
                (Colouring::Value { .. }, Colouring::Value { .. }) => true,
                (Colouring::Category { names: a, .. }, Colouring::Category { names: b, .. }) => {
                    a == b
                }
                _ => false,
            };
            if !same {
                return Err(format!(
                    "frame {k} is coloured otherwise than frame 0 (every frame takes the same kind and names)"
                ));
            }
        }
        Ok(match first {
            Colouring::Value { .. } => None,
            Colouring::Category { names, .. } => Some(names),
        })
    }

    /// Write the movie as an SVG file.
    pub fn write_svg(&self, path: &Path) -> Result<(), String> {
        let err = |e: &dyn std::fmt::Display| format!("movie {}: {e}", self.name);
        if !(self.frame_seconds > 0.0 && self.frame_seconds.is_finite()) {
            return Err(err(&format!(
                "a frame must show for a time > 0 (given {} s)",
                self.frame_seconds
            )));
        }
        let names = self.names().map_err(|e| err(&e))?;
        let bounds = padded_bounds(self.frames.iter().flat_map(|f| &f.points));
        let range = value_range(self.frames.iter().flat_map(|f| match &f.colouring {
            Colouring::Value { values, .. } => values.as_slice(),
            Colouring::Category { .. } => &[],
        }));
        let mut svg = String::new();
        let axes = self
            .draw_axes(&mut svg, bounds, names, range)
            .map_err(|e| err(&e))?;
        let end = svg
            .rfind("</svg>")
            .ok_or_else(|| err(&"the axes' SVG has no end"))?;
        let mut frames = String::new();
        self.write_frames(&mut frames, &axes, range)
            .map_err(|e| err(&e))?;
        svg.insert_str(end, &frames);
        std::fs::write(path, svg).map_err(|e| err(&format!("{}: {e}", path.display())))
    }

    /// Draw the title, the axes and the side panel (the colour bar or the
    /// categories' legend) into `svg`. Returns the map from data to pixels,
    /// the plotting area's corners in pixels and where the caption goes.
    fn draw_axes(
        &self,
        svg: &mut String,
        bounds: ((f64, f64), (f64, f64)),
        names: Option<&[String]>,
        range: (f64, f64),
    ) -> Result<Axes, String> {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let size = canvas(bounds, true);
        let root = SVGBackend::with_string(svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let area = root
            .titled(&self.title, ("sans-serif", 18))
            .map_err(|x| e(&x))?;
        let (w, _) = area.dim_in_pixel();
        let (map_area, side) = area.split_horizontally(w.saturating_sub(BAR));
        let (chart, ranges) =
            true_scale_chart(&map_area, bounds, &self.x_label, &self.y_label).map_err(|x| e(&x))?;
        let (a, b) = (
            chart.backend_coord(&(ranges.0 .0, ranges.1 .0)),
            chart.backend_coord(&(ranges.0 .1, ranges.1 .1)),
        );
        let slope = |p0: i32, p1: i32, v0: f64, v1: f64| {
            let s = (p1 - p0) as f64 / (v1 - v0);
            (p0 as f64 - s * v0, s)
        };
        let to_pixels = ToPixels {
            x: slope(a.0, b.0, ranges.0 .0, ranges.0 .1),
            y: slope(a.1, b.1, ranges.1 .0, ranges.1 .1),
        };
        let (side_x, side_y) = side.get_base_pixel();
        let (_, side_h) = side.dim_in_pixel();
        match names {
            None => {
                let label = match &self.frames[0].colouring {
                    Colouring::Value { label, .. } => label.as_str(),
                    Colouring::Category { .. } => "",
                };
                colour_bar(&side, label, range).map_err(|x| e(&x))?;
            }
            Some(names) if names.len() <= PALETTE.len() => {
                for (k, name) in names.iter().enumerate() {
                    let y = MARGIN as i32 + 10 + 20 * k as i32;
                    side.draw(&Circle::new((12, y), 4, PALETTE[k].filled()))
                        .map_err(|x| e(&x))?;
                    side.draw(&Text::new(name.clone(), (22, y - 7), ("sans-serif", 13)))
                        .map_err(|x| e(&x))?;
                }
            }
            Some(names) => {
                side.draw(&Text::new(
                    format!("{} categories", names.len()),
                    (4, MARGIN as i32),
                    ("sans-serif", 13),
                ))
                .map_err(|x| e(&x))?;
            }
        }
        root.present().map_err(|x| e(&x))?;
        let caption_at = (
            side_x + 4,
            side_y + side_h as i32 - (MARGIN + X_LABELS) as i32 + 30,
        );
        Ok(Axes {
            to_pixels,
            corners: ((a.0, b.1), (b.0, a.1)),
            caption_at,
        })
    }

    /// Append the frames: each a group shown only in its time slot of the
    /// loop, holding its points (one path per colour, a dot per point), its
    /// outlines and its caption.
    fn write_frames(
        &self,
        out: &mut String,
        axes: &Axes,
        (lo, hi): (f64, f64),
    ) -> std::fmt::Result {
        let ((x0, y0), (x1, y1)) = axes.corners;
        let (cx, cy) = axes.caption_at;
        let n = self.frames.len();
        let total = n as f64 * self.frame_seconds + HOLD;
        writeln!(
            out,
            r#"<defs><clipPath id="plotting-area"><rect x="{x0}" y="{y0}" width="{}" height="{}"/></clipPath></defs>"#,
            x1 - x0,
            y1 - y0
        )?;
        for (k, frame) in self.frames.iter().enumerate() {
            let start = k as f64 * self.frame_seconds / total;
            let end = (k + 1) as f64 * self.frame_seconds / total;
            let (mut values, mut times) = (Vec::new(), Vec::new());
            if k > 0 {
                values.push("hidden");
                times.push(0.0);
            }
            values.push("visible");
            times.push(start);
            if k + 1 < n {
                values.push("hidden");
                times.push(end);
            }
            let times: Vec<String> = times.iter().map(|t| format!("{t:.6}")).collect();
            writeln!(
                out,
                r#"<g class="frame" visibility="{}"><animate attributeName="visibility" calcMode="discrete" dur="{total}s" repeatCount="indefinite" values="{}" keyTimes="{}"/>"#,
                if k + 1 == n { "visible" } else { "hidden" },
                values.join(";"),
                times.join(";"),
            )?;
            writeln!(out, r#"<g clip-path="url(#plotting-area)">"#)?;
            // The points by colour, in the order of the colours.
            let mut by_colour: Vec<((u8, u8, u8), String)> = Vec::new();
            let mut slot_of = std::collections::BTreeMap::new();
            for (i, p) in frame.points.iter().enumerate() {
                if !(p.0.is_finite() && p.1.is_finite()) {
                    continue;
                }
                let (key, rgb) = match &frame.colouring {
                    Colouring::Value { values, .. } => {
                        let t = if hi > lo {
                            (values[i] - lo) / (hi - lo)
                        } else {
                            0.5
                        };
                        let band = ((t * BANDS as f64).floor().max(0.0) as usize).min(BANDS - 1);
                        (band, scale_colour((band as f64 + 0.5) / BANDS as f64))
                    }
                    Colouring::Category { of_point, .. } => {
                        let c = PALETTE[of_point[i] % PALETTE.len()];
                        (of_point[i], (c.0, c.1, c.2))
                    }
                };
                let slot = *slot_of.entry(key).or_insert_with(|| {
                    by_colour.push((rgb, String::new()));
                    by_colour.len() - 1
                });
                let (px, py) = axes.to_pixels.at(*p);
                let _ = write!(by_colour[slot].1, "M{px:.1} {py:.1}h0");
            }
            for ((r, g, b), d) in by_colour {
                writeln!(
                    out,
                    r##"<path fill="none" stroke="#{r:02X}{g:02X}{b:02X}" stroke-width="{DOT}" stroke-linecap="round" d="{d}"/>"##
                )?;
            }
            for (_, line) in &frame.outlines {
                let points: Vec<String> = line
                    .iter()
                    .map(|&p| {
                        let (px, py) = axes.to_pixels.at(p);
                        format!("{px:.1},{py:.1}")
                    })
                    .collect();
                writeln!(
                    out,
                    r#"<polyline fill="none" stroke="black" stroke-width="2" points="{}"/>"#,
                    points.join(" ")
                )?;
            }
            writeln!(out, "</g>")?;
            writeln!(
                out,
                r#"<text x="{cx}" y="{cy}" font-family="sans-serif" font-size="15">{}</text></g>"#,
                escape(&frame.caption)
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dots of frame `k` of a written movie, in pixels, and the frame's
    /// animation times.
    fn frame_dots(svg: &str, k: usize) -> (Vec<(f64, f64)>, String) {
        let frame = svg.split(r#"<g class="frame""#).nth(k + 1).unwrap();
        let frame = &frame[..frame.find("</text></g>").unwrap()];
        let times = frame.split("keyTimes=\"").nth(1).unwrap();
        let times = times[..times.find('"').unwrap()].to_string();
        let mut dots = Vec::new();
        for path in frame.split(" d=\"").skip(1) {
            let d = &path[..path.find('"').unwrap()];
            for dot in d.split('M').skip(1) {
                let xy = dot.strip_suffix("h0").unwrap();
                let (x, y) = xy.split_once(' ').unwrap();
                dots.push((x.parse().unwrap(), y.parse().unwrap()));
            }
        }
        (dots, times)
    }

    /// A block falling and spreading over three frames: every point of every
    /// frame is drawn once, where its position says (its pixel against the
    /// affine map read from two points; to the 0.05 px the file's one
    /// decimal allows, plus the 1 px of the axes' integer corners), each
    /// frame shows in its own slot of the loop, and the captions are there.
    #[test]
    fn every_frame_draws_its_points_where_they_are() {
        let frames: Vec<Frame> = (0..3)
            .map(|k| {
                let points: Vec<(f64, f64)> = (0..50)
                    .map(|i| {
                        let s = 1.0 + k as f64;
                        (
                            0.01 * s * (i % 10) as f64,
                            0.2 - 0.05 * k as f64 + 0.01 * (i / 10) as f64,
                        )
                    })
                    .collect();
                Frame {
                    caption: format!("t = {k} s"),
                    colouring: Colouring::Value {
                        label: "speed (m/s)".into(),
                        values: points.iter().map(|p| p.0 + k as f64).collect(),
                    },
                    points,
                    outlines: vec![("floor".into(), vec![(0.0, 0.0), (0.3, 0.0)])],
                }
            })
            .collect();
        let movie = Movie {
            name: "block".into(),
            title: "A block <falling>".into(),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            frames: frames.clone(),
            frame_seconds: 0.5,
        };
        let dir = std::env::temp_dir().join(format!("granmpm-movie-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("block.svg");
        movie.write_svg(&path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(svg.matches(r#"<g class="frame""#).count(), 3);
        for text in [
            "t = 0 s",
            "t = 2 s",
            "speed (m/s)",
            "A block &lt;falling&gt;",
        ] {
            assert!(svg.contains(text), "{text:?} not in the movie");
        }
        // The map from data to pixels, from two points of the last frame
        // (the points are sorted by colour band in the file: match by the
        // nearest).
        let (d0, _) = frame_dots(&svg, 0);
        let (d2, times2) = frame_dots(&svg, 2);
        let (_, times0) = frame_dots(&svg, 0);
        let (_, times1) = frame_dots(&svg, 1);
        assert_eq!(times0, "0.000000;0.142857");
        assert_eq!(times1, "0.000000;0.142857;0.285714");
        assert_eq!(times2, "0.000000;0.285714");
        assert_eq!((d0.len(), d2.len()), (50, 50));
        let px = |d: &[(f64, f64)]| d.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let py = |d: &[(f64, f64)]| d.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        // Frame 2 spans 0.27 m across; its top row is 0.1 m below frame 0's
        // top row: one scale on both axes, to within a pixel over the 0.3 m
        // the axes hold (their corners are whole pixels, the dots are
        // written to 0.1 px).
        let x_scale = (d2.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max) - px(&d2)) / 0.27;
        let y_scale = (py(&d2) - py(&d0)) / 0.1;
        assert!(x_scale > 100.0, "{x_scale} px/m");
        assert!(
            (x_scale - y_scale).abs() * 0.3 <= 1.1,
            "x {x_scale} px/m, y {y_scale} px/m"
        );
        for (k, frame) in frames.iter().enumerate() {
            let (dots, _) = frame_dots(&svg, k);
            for p in &frame.points {
                let want = (px(&d0) + x_scale * p.0, py(&d0) + y_scale * (0.24 - p.1));
                assert!(
                    dots.iter()
                        .any(|d| (d.0 - want.0).abs() <= 1.1 && (d.1 - want.1).abs() <= 1.1),
                    "frame {k}: point {p:?} not drawn near {want:?}"
                );
            }
        }
    }

    #[test]
    fn frames_that_do_not_agree_are_refused() {
        let frame = |colouring| Frame {
            caption: String::new(),
            points: vec![(0.0, 0.0); 2],
            colouring,
            outlines: Vec::new(),
        };
        let value = Colouring::Value {
            label: "p".into(),
            values: vec![1.0, 2.0],
        };
        let category = Colouring::Category {
            names: vec!["gas".into(), "solid".into()],
            of_point: vec![0, 1],
        };
        let movie = |frames, frame_seconds| Movie {
            name: "m".into(),
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            frames,
            frame_seconds,
        };
        let path = std::env::temp_dir().join("granmpm-movie-refused.svg");
        for (m, message) in [
            (
                movie(vec![frame(value.clone()), frame(category)], 0.1),
                "frame 1 is coloured otherwise",
            ),
            (movie(Vec::new(), 0.1), "needs a frame"),
            (movie(vec![frame(value.clone())], 0.0), "time > 0"),
            (
                movie(
                    vec![frame(Colouring::Value {
                        label: "p".into(),
                        values: vec![1.0],
                    })],
                    0.1,
                ),
                "1 colours for 2 points",
            ),
        ] {
            let e = m.write_svg(&path).unwrap_err();
            assert!(e.contains(message), "{e}");
        }
        assert!(!path.exists());
    }
}
