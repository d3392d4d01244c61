//! How the step's cost and memory grow with the points, per variant, with
//! velocity fields on, on one thread.
//!
//!     cargo bench -p granmpm-solver --bench scaling            # 1D 1e3-1e7, 2D and 3D 1e4-1e6
//!     cargo bench -p granmpm-solver --bench scaling -- quick   # 1D to 1e5, 2D and 3D to 1e5
//!     cargo bench -p granmpm-solver --bench scaling -- large   # 2D cpGIMP at 1e7 points alone
//!     cargo bench -p granmpm-solver --bench scaling -- large threads  # the same on every core
//!
//! The set-up is the dense block of the fields benchmark (`common::build`:
//! 2 points per cell per axis above the critical density, one velocity
//! field, the field assignment run every step). Each rate is the median of
//! 3 repetitions in point-steps per second; "vs best" is the rate over the
//! best rate of the same variant and dimension (the cost is linear in the
//! points where it stays near 1); "bytes/pt" is the heap the simulation
//! holds after the run (`Simulation::allocated_bytes`) over the points.
//! `large` runs the 2D cpGIMP block at 1e7 points for 3 steps in a process
//! of its own and reports the bytes per point held and the process's peak
//! resident memory (`VmHWM`, Linux); on one thread unless `threads` is
//! given (the pool holds the supports twice: each chunk's, and the joined).
#![allow(missing_docs, clippy::print_stdout)]

#[allow(dead_code)] // the cloud layout is the fields benchmark's
mod common;

use common::{build, Layout};
use granmpm_grid::ShapeFunction;
use std::time::Instant;

const REPS: usize = 3;

const VARIANTS: [ShapeFunction; 4] = [
    ShapeFunction::Mpm,
    ShapeFunction::Ugimp,
    ShapeFunction::Cpgimp,
    ShapeFunction::Cpdi,
];

/// Point-steps per second (median of [`REPS`]) and bytes per point held.
fn measure<const D: usize>(n: usize, shape: ShapeFunction) -> (usize, f64, f64) {
    let mut sim = build::<D>(n, Layout::Block, true, shape);
    let points = sim.points().len();
    let steps = (3_000_000 / points as u64).clamp(2, 300);
    sim.run(1).unwrap();
    let mut rates: Vec<f64> = (0..REPS)
        .map(|_| {
            let t = Instant::now();
            sim.run(steps).unwrap();
            (points as u64 * steps) as f64 / t.elapsed().as_secs_f64()
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    let bytes = sim.allocated_bytes() as f64 / points as f64;
    (points, rates[REPS / 2], bytes)
}

fn table<const D: usize>(sizes: &[usize]) {
    for shape in VARIANTS {
        let rows: Vec<_> = sizes.iter().map(|&n| measure::<D>(n, shape)).collect();
        let best = rows.iter().map(|r| r.1).fold(0.0, f64::max);
        for (points, rate, bytes) in rows {
            println!(
                "{D}D {points:>10} {:<7} {rate:>14.3e} {:>8.2} {bytes:>10.0}",
                shape.name(),
                rate / best
            );
        }
    }
}

/// The process's peak resident memory (bytes), where Linux reports it.
fn peak_resident() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

fn large() {
    let t = Instant::now();
    let mut sim = build::<2>(10_000_000, Layout::Block, true, ShapeFunction::Cpgimp);
    let points = sim.points().len();
    let made = t.elapsed().as_secs_f64();
    let steps = 3;
    let t = Instant::now();
    sim.run(steps).unwrap();
    let rate = (points as u64 * steps) as f64 / t.elapsed().as_secs_f64();
    let held = sim.allocated_bytes();
    println!(
        "2D cpgimp block, fields on, {points} points, {steps} steps, {} thread(s)",
        rayon::current_num_threads()
    );
    println!("  set-up {made:.1} s; {rate:.3e} point-steps/s");
    println!(
        "  heap held {:.2} GiB ({:.0} bytes/pt)",
        held as f64 / f64::from(1 << 30),
        held as f64 / points as f64
    );
    match peak_resident() {
        Some(peak) => println!(
            "  peak resident {:.2} GiB ({:.0} bytes/pt); fits in 8 GiB: {}",
            peak as f64 / f64::from(1 << 30),
            peak as f64 / points as f64,
            peak < 8 << 30
        ),
        None => println!("  peak resident: not reported on this system"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    if args.iter().any(|a| a == "large") {
        if args.iter().any(|a| a == "threads") {
            large();
        } else {
            one.install(large);
        }
        return;
    }
    let quick = args.iter().any(|a| a == "quick");
    let (line, space): (&[usize], &[usize]) = if quick {
        (&[1_000, 10_000, 100_000], &[10_000, 100_000])
    } else {
        (
            &[1_000, 10_000, 100_000, 1_000_000, 10_000_000],
            &[10_000, 100_000, 1_000_000],
        )
    };
    println!(
        "granmpm step scaling, fields on, {} logical CPUs, one thread; median of {REPS} repetitions",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!(
        "{:<2} {:>10} {:<7} {:>14} {:>8} {:>10}",
        "D", "points", "variant", "pt-st/s", "vs best", "bytes/pt"
    );
    one.install(|| {
        table::<1>(line);
        table::<2>(space);
        table::<3>(space);
    });
}
