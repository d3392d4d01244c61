//! The velocity transfer's PIC share (`pic_fraction`): 0 is the paper's
//! FLIP update to the bit, a share of PIC keeps a uniform motion exactly,
//! light slots included, and dissipates a vibration's energy where FLIP
//! keeps it.

use granmpm_io::Scenario;
use std::path::Path;

/// A 1D elastic bar of 2 points a cell on a 1 cm grid, with `extra`
/// appended (initial velocities, the PIC share).
fn bar(extra: &str, velocity: &str) -> granmpm_solver::Simulation<1> {
    let text = format!(
        r#"
dimension = 1
variant = "cpgimp"
velocity_fields = false
dt = 1e-5
steps = 1
{extra}
grid = {{ origin = [-0.2], spacing = 0.01, cells = [60] }}
[[materials]]
name = "bar"
model = "linear-elastic"
youngs_modulus = 1e5
[[blocks]]
material = "bar"
lower = [0.0]
upper = [0.2]
points_per_cell = [2]
density = 1000
{velocity}
"#
    );
    Scenario::from_toml(&text, Path::new("bar.toml"))
        .unwrap()
        .build::<1>(Path::new("bar.toml"))
        .unwrap()
        .simulation
}

fn energy(sim: &granmpm_solver::Simulation<1>) -> f64 {
    sim.kinetic_energy() + sim.strain_energy()
}

/// A bar in uniform motion keeps every point's velocity to round-off (1e-12
/// relative: a few hundred operations of 1e-16) for any PIC share: the
/// nodal velocities are the bar's, so FLIP and PIC agree and any blend of
/// them with weights summing to one keeps them.
#[test]
fn a_uniform_motion_is_kept_by_any_pic_share() {
    for alpha in ["0.0", "0.5", "1.0"] {
        let mut sim = bar(&format!("pic_fraction = {alpha}"), "velocity = [0.3]");
        sim.run(50).unwrap();
        let pts = sim.points();
        for p in 0..pts.len() {
            let v = pts.velocity(p)[0];
            assert!(
                (v - 0.3).abs() <= 1e-12 * 0.3,
                "alpha {alpha}: point {p} moves at {v}"
            );
        }
    }
}

/// A bar stretching about its middle (v = x - 0.1 m/s) vibrates: over 2000
/// steps FLIP keeps its energy to 1 % (measured 0.9995: the explicit step's
/// own drift), a PIC share of 0.1 loses more than a tenth (measured: keeps
/// 0.40; PIC averages the velocity over the support each step, which damps
/// what varies within it). And alpha = 0 is the same bits as no key.
#[test]
fn a_pic_share_dissipates_what_flip_keeps() {
    let stretch = "velocity = [-0.1]\nvelocity_gradient = [[1.0]]";
    let mut flip = bar("", stretch);
    let mut zero = bar("pic_fraction = 0.0", stretch);
    let mut blend = bar("pic_fraction = 0.1", stretch);
    let e0 = energy(&flip);
    for sim in [&mut flip, &mut zero, &mut blend] {
        sim.run(2000).unwrap();
    }
    assert_eq!(flip.state(), zero.state(), "alpha = 0 is FLIP's bits");
    let (e_flip, e_blend) = (energy(&flip) / e0, energy(&blend) / e0);
    assert!(
        (e_flip - 1.0).abs() < 0.01,
        "FLIP keeps {e_flip} of the energy"
    );
    assert!(
        e_blend < 0.9,
        "a PIC share of 0.1 keeps {e_blend} of the energy"
    );
}
