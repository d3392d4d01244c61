//! Movies of 2D runs for the report: a [`Recorder`] keeps the points (and
//! the rigid bodies' outlines) at evenly spaced steps of a run, then makes
//! the [`Movie`], coloured by phase, by velocity field or by a number per
//! point.

use granmpm_constitutive::Phase;
use granmpm_plot::{Colouring, Frame, Movie};
use granmpm_solver::Simulation;

/// A movie plays in about this many seconds.
const PLAYS: f64 = 8.0;

/// What a movie's points are coloured by.
#[derive(Clone, Copy, Debug)]
pub(crate) enum By {
    /// Gas or solid.
    Phase,
    /// The velocity field.
    Field,
    /// A number per point of the run, named with its unit (one colour
    /// scale for the whole movie).
    Value(&'static str, fn(&Simulation<2>, usize) -> f64),
}

/// The points' speed `|v_p|`.
pub(crate) const SPEED: By = By::Value("speed (m/s)", |sim, p| sim.points().velocity(p).norm());

/// The points' initial `x` (a marker: the colours move with the material).
pub(crate) const INITIAL_X: By = By::Value("initial x (m)", |sim, p| {
    sim.points().initial_position(p)[0]
});

/// The points at one moment.
struct Snapshot {
    time: f64,
    points: Vec<(f64, f64)>,
    /// Each point's phase (0 gas, 1 solid) or field; empty for a value.
    categories: Vec<usize>,
    /// Each point's value (for [`By::Value`]).
    values: Vec<f64>,
    outlines: Vec<(String, Vec<(f64, f64)>)>,
}

/// Frames of a run, kept every `every` steps (and at the start and the
/// last step).
pub(crate) struct Recorder {
    by: By,
    every: u64,
    last: u64,
    snapshots: Vec<Snapshot>,
}

impl Recorder {
    /// A recorder for the run of `sim`, `steps` steps from now, that keeps
    /// about `frames` frames of it, coloured `by`: the first is `sim` now.
    pub(crate) fn new(sim: &Simulation<2>, steps: u64, frames: u64, by: By) -> Self {
        let mut recorder = Self {
            by,
            every: (steps / frames.max(1)).max(1),
            last: sim.step_count() + steps,
            snapshots: Vec::new(),
        };
        recorder.keep(sim);
        recorder
    }

    /// Keep the frame of `sim` if its step is one to keep: every `every`
    /// steps and the last step.
    pub(crate) fn offer(&mut self, sim: &Simulation<2>) {
        let step = sim.step_count();
        if step.is_multiple_of(self.every) || step == self.last {
            self.keep(sim);
        }
    }

    fn keep(&mut self, sim: &Simulation<2>) {
        let p = sim.points();
        let (categories, values) = match self.by {
            By::Phase => (
                (0..p.len())
                    .map(|k| usize::from(p.phase(k) == Phase::Solid))
                    .collect(),
                Vec::new(),
            ),
            By::Field => (p.fields().iter().map(|&f| f as usize).collect(), Vec::new()),
            By::Value(_, f) => (Vec::new(), (0..p.len()).map(|k| f(sim, k)).collect()),
        };
        let outlines = granmpm_io::body_outlines(sim.rigid_bodies(), sim.grid(), sim.time())
            .into_iter()
            .map(|(b, o)| {
                (
                    format!("body {b}"),
                    o.iter().map(|x| (x[0], x[1])).collect(),
                )
            })
            .collect();
        self.snapshots.push(Snapshot {
            time: sim.time(),
            points: p.positions().iter().map(|x| (x[0], x[1])).collect(),
            categories,
            values,
            outlines,
        });
    }

    /// The movie `name` of the frames kept, titled `title`.
    pub(crate) fn movie(self, name: &str, title: &str) -> Movie {
        let names: Vec<String> = match self.by {
            By::Phase => vec!["gas".into(), "solid".into()],
            // A value has a colour scale, no categories.
            By::Value(..) => Vec::new(),
            By::Field => {
                let most = self
                    .snapshots
                    .iter()
                    .flat_map(|s| s.categories.iter().copied())
                    .max()
                    .unwrap_or(0);
                (0..=most).map(|f| format!("field {f}")).collect()
            }
        };
        let what = match self.by {
            By::Phase => "points by phase".to_string(),
            By::Field => "points by velocity field".to_string(),
            By::Value(label, _) => {
                format!("points by {}", label.split(" (").next().unwrap_or(label))
            }
        };
        let by = self.by;
        Movie {
            name: name.into(),
            title: format!("{title}: {what}"),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            frame_seconds: PLAYS / self.snapshots.len().max(1) as f64,
            frames: self
                .snapshots
                .into_iter()
                .map(|s| Frame {
                    caption: format!("t = {} s", granmpm_plot::significant(s.time, 3)),
                    points: s.points,
                    colouring: match by {
                        By::Value(label, _) => Colouring::Value {
                            label: label.into(),
                            values: s.values,
                        },
                        By::Phase | By::Field => Colouring::Category {
                            names: names.clone(),
                            of_point: s.categories,
                        },
                    },
                    outlines: s.outlines,
                })
                .collect(),
        }
    }
}
