//! Run the 1D bar step many times, for profiling (`perf record`).
#![allow(missing_docs)]
use granmpm_constitutive::{DensitySwitch, LinearElastic, MaterialModel};
use granmpm_grid::{Grid, ShapeFunction};
use granmpm_math::Vector;
use granmpm_solver::{MaterialPoint, MaterialPoints, Simulation, SimulationConfig};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let fields = std::env::args().nth(2).is_some_and(|a| a == "on");
    let cells = n / 2;
    let h = 25.0 / cells as f64;
    let mut pts = MaterialPoints::new();
    for p in 0..n {
        let x = (p as f64 + 0.5) * h / 2.0;
        pts.push(MaterialPoint::new(
            [x],
            [h / 2.0],
            1.0,
            [1e-3 * (x / 16.0).sin()],
            0,
        ))
        .unwrap();
    }
    let m: MaterialModel = DensitySwitch::new(0.9, LinearElastic::new(100.0, 0.0).unwrap())
        .unwrap()
        .into();
    let shape = if std::env::args().nth(4).is_some_and(|a| a == "cpgimp") {
        ShapeFunction::Cpgimp
    } else {
        ShapeFunction::Mpm
    };
    let cfg = SimulationConfig::new(shape, 0.02 * h).with_velocity_fields(fields);
    let mut sim = Simulation::new(
        cfg,
        Grid::new(Vector::new([-h]), h, [cells + 2]).unwrap(),
        vec![m],
        pts,
    )
    .unwrap();
    sim.fix_node(1, [true]).unwrap();
    let steps = std::env::args()
        .nth(3)
        .and_then(|a| a.parse().ok())
        .unwrap_or((2e8 / n as f64) as u64);
    sim.run(steps).unwrap();
    eprintln!("{:?}", sim.timings());
}
