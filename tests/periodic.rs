//! Periodic grid axes: material leaving one end comes in at the other,
//! supports and domains of interaction wrap, and momentum is conserved
//! across the seam.

use granmpm_io::Scenario;
use granmpm_solver::Simulation;
use std::path::Path;

/// Two 1D bars closing at 0.5 m/s each across x = 1 m: `periodic` puts the
/// seam there (grid [0, 1) periodic, the bars at [0.83, 0.98] and [0.02,
/// 0.17]); otherwise the grid is [0, 2] and the second bar at [1.02, 1.17],
/// the same set-up with the second bar shifted by the period.
fn bars(variant: &str, fields: bool, periodic: bool) -> Simulation<1> {
    let (cells, b, extra) = if periodic {
        (100, 0.02, "periodic = [\"x\"]")
    } else {
        (200, 1.02, "")
    };
    let text = format!(
        r#"
dimension = 1
variant = "{variant}"
velocity_fields = {fields}
dt = 2e-5
steps = 1
grid = {{ origin = [0.0], spacing = 0.01, cells = [{cells}] {comma} {extra} }}
[[materials]]
name = "sand"
model = "density-switch"
youngs_modulus = 1e5
critical_density = 1400
[[blocks]]
material = "sand"
lower = [0.83]
upper = [0.98]
points_per_cell = [2]
density = 1500
velocity = [0.5]
[[blocks]]
material = "sand"
lower = [{b}]
upper = [{}]
points_per_cell = [2]
density = 1500
velocity = [-0.5]
"#,
        b + 0.15,
        comma = if periodic { "," } else { "" },
    );
    Scenario::from_toml(&text, Path::new("bars.toml"))
        .unwrap()
        .build::<1>(Path::new("bars.toml"))
        .unwrap()
        .simulation
}

/// The bars collide across the seam exactly as they do in the middle of a
/// plain grid: every point's velocity, stress and position agree at every
/// step, and the fields too (apart, then one, then apart again as they
/// rebound). The two differ by round-off only: the wrapped coordinates are
/// 1 m smaller, so `(x - x_i) / h` rounds differently, by about 1e-16 per
/// step. Measured over 6000 steps: 1.3e-10 m/s, 1.5e-6 Pa (E = 1e5 Pa),
/// 3.5e-13 m; the bounds 1e-9 m/s, 1e-4 Pa and 1e-11 m leave room for that
/// growth and lie far below what a missing interaction across the seam
/// changes (order one). Original MPM is left out of the comparison: its
/// nodes of tiny mass amplify the round-off (to 1e-8 m by step 1250 here),
/// so two set-ups equal to round-off drift apart; its momentum is still
/// conserved across the seam (the second test).
#[test]
fn bars_collide_across_the_seam_as_on_a_plain_grid() {
    for variant in ["ugimp", "cpgimp", "cpdi"] {
        for fields in [true, false] {
            let mut a = bars(variant, fields, true);
            let mut b = bars(variant, fields, false);
            let p0 = a.total_momentum()[0];
            let (mut merged, mut apart_again) = (false, false);
            let mut worst = (0.0f64, 0.0f64, 0.0f64);
            for step in 0..6000 {
                a.step().unwrap();
                b.step().unwrap();
                let (pa, pb) = (a.points(), b.points());
                for k in 0..pa.len() {
                    let (va, vb) = (pa.velocity(k)[0], pb.velocity(k)[0]);
                    let (sa, sb) = (pa.stress(k)[(0, 0)], pb.stress(k)[(0, 0)]);
                    worst.0 = f64::max(worst.0, (va - vb).abs());
                    worst.1 = f64::max(worst.1, (sa - sb).abs());
                    let (xa, xb) = (pa.position(k)[0], pb.position(k)[0]);
                    let xb = if xb >= 1.0 { xb - 1.0 } else { xb };
                    worst.2 = f64::max(worst.2, (xa - xb).abs());
                }
                if fields {
                    assert_eq!(a.field_count(), b.field_count(), "{variant} step {step}");
                    merged |= a.field_count() == 1;
                    apart_again |= merged && a.field_count() == 2;
                }
            }
            assert!(
                worst.0 < 1e-9 && worst.1 < 1e-9 * 1e5 && worst.2 < 1e-11,
                "{variant} fields {fields}: largest differences (v, stress, x) {worst:?}"
            );
            // Momentum is conserved across the seam (one rounding per point per step).
            let p = a.total_momentum()[0];
            assert!(
                (p - p0).abs() < 1e-12 * (p0.abs() + 1.0),
                "{variant}: {p} vs {p0}"
            );
            if fields {
                assert!(
                    merged && apart_again,
                    "{variant}: the bars never met and parted"
                );
            }
        }
    }
}

/// A disk in a doubly periodic square, moving diagonally, crosses both
/// seams and the corner: its points fly free, one field throughout, and
/// come back to where they started after one period of flight, to
/// round-off (1e-12 m after 5000 steps).
#[test]
fn a_disk_crosses_the_corner_of_a_doubly_periodic_square() {
    for variant in ["ugimp", "cpgimp", "cpdi"] {
        let text = format!(
            r#"
dimension = 2
variant = "{variant}"
velocity_fields = true
dt = 2e-4
steps = 1
grid = {{ origin = [0.0, 0.0], spacing = 0.01, cells = [20, 20], periodic = ["x", "y"] }}
[[materials]]
name = "sand"
model = "density-switch"
youngs_modulus = 1e5
poisson_ratio = 0.3
critical_density = 1400
[[disks]]
material = "sand"
centre = [0.15, 0.16]
radius = 0.04
points_per_cell = [2, 2]
density = 1500
velocity = [0.2, 0.2]
"#
        );
        let mut sim = Scenario::from_toml(&text, Path::new("disk.toml"))
            .unwrap()
            .build::<2>(Path::new("disk.toml"))
            .unwrap()
            .simulation;
        let start: Vec<_> = (0..sim.points().len())
            .map(|k| sim.points().position(k))
            .collect();
        for step in 0..5000 {
            sim.step().unwrap();
            assert_eq!(sim.field_count(), 1, "{variant} step {step}");
        }
        // 0.2 m/s for 1 s: one period (0.2 m) along each axis.
        for (k, x0) in start.iter().enumerate() {
            let x = sim.points().position(k);
            let v = sim.points().velocity(k);
            // Round-off of the nodal sums only: a rigid translation has no
            // velocity gradient, so no stress.
            assert!(
                (v - granmpm_math::Vector::splat(0.2)).max_abs() < 1e-13,
                "{variant} point {k}: {v:?}"
            );
            for a in 0..2 {
                let d = (x[a] - x0[a]).abs();
                assert!(
                    d.min((d - 0.2).abs()) < 1e-12,
                    "{variant} point {k}: {x:?} vs {x0:?}"
                );
            }
        }
    }
}

/// Original MPM too conserves the momentum across the seam, and its bars
/// meet there (one field) as they close.
#[test]
fn momentum_is_conserved_across_the_seam() {
    for variant in ["mpm", "ugimp", "cpgimp", "cpdi"] {
        let mut sim = bars(variant, true, true);
        let p0 = sim.total_momentum()[0];
        let scale: f64 = (0..sim.points().len())
            .map(|k| sim.points().mass(k) * sim.points().velocity(k)[0].abs())
            .sum();
        let mut met = false;
        for _ in 0..3000 {
            sim.step().unwrap();
            met |= sim.field_count() == 1;
        }
        let p = sim.total_momentum()[0];
        // One rounding per point per step in each sum.
        assert!((p - p0).abs() < 1e-12 * scale, "{variant}: {p} vs {p0}");
        assert!(met, "{variant}: the bars never met across the seam");
    }
}

/// A centre given many periods out (x = 1.003 on a period of 0.04 m) is
/// brought into the period at once and exactly (to 0.003, within the
/// rounding of 1.003 itself: 2e-16 relative, 1e-15 m here), and a stress-free
/// point there then moves as it should, `v t` with no jump (it used to be
/// written at 0.963 and move a period a step until it was in).
#[test]
fn a_centre_periods_out_is_wrapped_once_and_exactly() {
    let text = r#"
dimension = 1
variant = "ugimp"
velocity_fields = false
dt = 1e-4
steps = 1
grid = { origin = [0.0], spacing = 0.01, cells = [4], periodic = ["x"] }
[[materials]]
name = "gas"
model = "stress-free"
[[points]]
material = "gas"
centre = [1.003]
size = [0.004]
density = 1000
velocity = [0.5]
"#;
    let scenario = Scenario::from_toml(text, Path::new("far.toml")).unwrap();
    let mut sim = scenario
        .build::<1>(Path::new("far.toml"))
        .unwrap()
        .simulation;
    let x0 = sim.points().position(0)[0];
    assert!((x0 - 0.003).abs() < 1e-15, "{x0}");
    sim.run(30).unwrap();
    let x = sim.points().position(0)[0];
    assert!((x - (x0 + 30.0 * 1e-4 * 0.5)).abs() < 1e-15, "{x}");
}
