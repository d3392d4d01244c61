//! Throughput of the 1D step, as a ratio to a plain C loop of the simplest
//! step measured in the same run.
//!
//!     cargo bench -p granmpm-solver --bench step            # all sizes
//!     cargo bench -p granmpm-solver --bench step -- quick   # 1e3 and 1e5 only
//!
//! Cases: 1e3, 1e5 and 1e6 points, 2 points per cell; a contiguous bar (the
//! C loop's first-mode vibrating bar: E = 100, rho = 1, length 25, fixed left
//! end, dt = 0.2 h / c) and a fully disconnected gas cloud (every point its
//! own velocity field); velocity fields on and off. Each figure is the best
//! of 5 repetitions, in point-steps per second (on a shared host, whose load
//! only ever slows a run, the fastest repetition is the closest to what the
//! code can do), with the share of the step spent assigning velocity fields.
//! The C loop (`../shared/bench/mpm1d_ref.c`, or `$GRANMPM_C_REF`) is
//! compiled once with `cc -O3 -march=native` and run with the same size,
//! steps and layout (the bar, or its `cloud` layout for the cloud rows) right
//! before each row (its own best of 5): each ratio is to the C figure beside
//! it, so that a slow stretch of the host falls on both.
//! Without a C compiler the ratios are left out.
#![allow(missing_docs, clippy::print_stdout)]

use granmpm_constitutive::{DensitySwitch, LinearElastic, MaterialModel};
use granmpm_grid::{Grid, ShapeFunction};
use granmpm_math::Vector;
use granmpm_solver::{MaterialPoint, MaterialPoints, Simulation, SimulationConfig};
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

const REPS: usize = 5;

#[derive(Clone, Copy, PartialEq)]
enum Layout {
    Bar,
    Cloud,
}

fn build(n: usize, layout: Layout, fields: bool, shape: ShapeFunction) -> Simulation<1> {
    let (e, rho, length) = (100.0, 1.0, 25.0);
    let cells = n / 2;
    let mut pts = MaterialPoints::new();
    let (grid, dt) = match layout {
        Layout::Bar => {
            let h = length / cells as f64;
            let beta = 0.5 * std::f64::consts::PI / length;
            let v0 = 0.1 * 16.0 / cells as f64;
            for p in 0..2 * cells {
                let x = (p as f64 + 0.5) * h / 2.0;
                pts.push(MaterialPoint::new(
                    [x],
                    [h / 2.0],
                    rho,
                    [v0 * (beta * x).sin()],
                    0,
                ))
                .unwrap();
            }
            // A spare cell on each side for the GIMP supports; the fixed end is node 1 at x = 0.
            (
                Grid::new(Vector::new([-h]), h, [cells + 2]).unwrap(),
                0.2 * h / (e / rho).sqrt(),
            )
        }
        Layout::Cloud => {
            // One point in every other cell, at a quarter of the critical
            // density: domains of interaction 4x the point, still apart.
            let h = 1.0;
            for p in 0..n {
                let x = (2 * p + 1) as f64 * h + 0.5 * h;
                pts.push(MaterialPoint::new(
                    [x],
                    [0.2 * h],
                    0.25 * rho,
                    [if p % 2 == 0 { 0.01 } else { -0.01 }],
                    0,
                ))
                .unwrap();
            }
            (
                Grid::new(Vector::new([0.0]), h, [2 * n + 2]).unwrap(),
                0.2 * h / (e / rho).sqrt(),
            )
        }
    };
    let material: MaterialModel =
        DensitySwitch::new(0.9 * rho, LinearElastic::new(e, 0.0).unwrap())
            .unwrap()
            .into();
    let config = SimulationConfig {
        allow_dt_above_cfl: true,
        ..SimulationConfig::new(shape, dt)
    }
    .with_velocity_fields(fields);
    let mut sim = Simulation::new(config, grid, vec![material], pts).unwrap();
    if layout == Layout::Bar {
        sim.fix_node(1, [true]).unwrap();
    }
    sim
}

/// The best point-steps per second of [`REPS`] and the share of time in field assignment.
fn measure(n: usize, layout: Layout, fields: bool, shape: ShapeFunction, steps: u64) -> (f64, f64) {
    let mut sim = build(n, layout, fields, shape);
    sim.run(3).unwrap();
    let before = sim.timings();
    let mut rates = Vec::new();
    for _ in 0..REPS {
        let t = Instant::now();
        sim.run(steps).unwrap();
        rates.push((n as u64 * steps) as f64 / t.elapsed().as_secs_f64());
    }
    rates.sort_by(f64::total_cmp);
    let after = sim.timings();
    let fields_time = (after.fields - before.fields).as_secs_f64();
    let total = (after.total() - before.total()).as_secs_f64();
    (rates[REPS - 1], fields_time / total)
}

/// The ratio to the C loop the step redesign issue sets for a row, if any:
/// MPM bar fields off 0.6, on 0.5; cpGIMP bar on 0.4; the all-gas cloud
/// (MPM, fields on, against the C loop's cloud) 0.4.
fn target(layout: Layout, shape: ShapeFunction, fields: bool) -> Option<f64> {
    match (layout, shape, fields) {
        (Layout::Bar, ShapeFunction::Mpm, false) => Some(0.6),
        (Layout::Bar, ShapeFunction::Mpm, true) => Some(0.5),
        (Layout::Bar, ShapeFunction::Cpgimp, true) => Some(0.4),
        (Layout::Cloud, ShapeFunction::Mpm, true) => Some(0.4),
        _ => None,
    }
}

fn steps_for(n: usize) -> u64 {
    (20_000_000 / n as u64).clamp(20, 20_000)
}

/// Build the C reference loop; the path of its executable.
fn c_reference() -> Option<PathBuf> {
    let source = std::env::var_os("GRANMPM_C_REF")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/bench/mpm1d_ref.c")
        });
    if !source.exists() {
        return None;
    }
    let exe = std::env::temp_dir().join("granmpm_mpm1d_ref");
    let built = Command::new("cc")
        .args(["-O3", "-march=native", "-o"])
        .arg(&exe)
        .arg(&source)
        .arg("-lm")
        .status()
        .ok()?;
    built.success().then_some(exe)
}

/// Run the C reference loop on `layout` (the bar, or the all-gas cloud,
/// its fourth argument `cloud`); its best point-steps per second of [`REPS`].
fn c_rate(exe: &std::path::Path, n: usize, steps: u64, layout: Layout) -> Option<f64> {
    let mut args = vec![n.to_string(), steps.to_string(), REPS.to_string()];
    if layout == Layout::Cloud {
        args.push("cloud".into());
    }
    let out = Command::new(exe).args(args).output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    // `"rates": [r1, r2, ...]`
    let rates = text.split("\"rates\": [").nth(1)?.split(']').next()?;
    rates
        .split(',')
        .map(|r| r.trim().parse::<f64>().ok())
        .try_fold(0.0, |best: f64, r| Some(best.max(r?)))
}

fn main() {
    // One thread, as the C loop has (the step's per-point phases would use
    // every core otherwise).
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool")
        .install(table);
}

fn table() {
    let quick = std::env::args().any(|a| a == "quick");
    let sizes: &[usize] = if quick {
        &[1_000, 100_000]
    } else {
        &[1_000, 100_000, 1_000_000]
    };
    println!(
        "granmpm 1D step, {} logical CPUs, one thread; best of {REPS} repetitions",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!(
        "{:>9} {:<6} {:<7} {:<6} {:>14} {:>14} {:>9} {:>13} {:>8}",
        "points",
        "layout",
        "variant",
        "fields",
        "point-steps/s",
        "C loop beside",
        "vs C loop",
        "fields share",
        "target"
    );
    let exe = c_reference();
    for &n in sizes {
        let steps = steps_for(n);
        for (layout, name) in [(Layout::Bar, "bar"), (Layout::Cloud, "cloud")] {
            for shape in [ShapeFunction::Mpm, ShapeFunction::Cpgimp] {
                for fields in [false, true] {
                    let c = exe.as_deref().and_then(|exe| c_rate(exe, n, steps, layout));
                    let (rate, share) = measure(n, layout, fields, shape, steps);
                    let (c_text, ratio) = c.map_or(("-".to_string(), "-".to_string()), |c| {
                        (format!("{c:.3e}"), format!("{:.2}", rate / c))
                    });
                    let verdict = match (target(layout, shape, fields), c) {
                        (Some(t), Some(c)) => {
                            format!(">= {t}: {}", if rate / c >= t { "met" } else { "missed" })
                        }
                        (Some(t), None) => format!(">= {t}: not measured"),
                        (None, _) => "-".into(),
                    };
                    println!(
                        "{n:>9} {name:<6} {:<7} {:<6} {rate:>14.3e} {c_text:>14} {ratio:>9} {:>12.1}% {verdict}",
                        shape.name(),
                        if fields { "on" } else { "off" },
                        100.0 * share
                    );
                }
            }
        }
    }
}
