//! A set-up made rank by rank ([`Scenario::build_share`]): the shares,
//! joined in id order, are the whole set-up's points bit for bit; every
//! point is checked on every rank; overlaps are found among the points
//! (where a run over ranks has them meet) and worded as one process's.

use granmpm_io::{first_overlap, Scenario};
use std::path::Path;

const HEAD: &str = r#"
dimension = 2
variant = "cpgimp"
transfer = "apic"
dt = 1e-5
steps = 10
grid = { origin = [0.0, 0.0], spacing = 0.01, cells = [30, 20] }
[[materials]]
name = "sand"
model = "density-switch"
youngs_modulus = 1e5
poisson_ratio = 0.3
critical_density = 1400
"#;

/// A block spinning (APIC starts from its velocity gradient), a disk and
/// two single points.
const BODIES: &str = r#"
[[points]]
material = "sand"
centre = [0.015, 0.015]
size = [0.005, 0.005]
density = 1500
[[points]]
material = "sand"
centre = [0.25, 0.015]
size = [0.005, 0.005]
density = 1500
[[blocks]]
material = "sand"
lower = [0.03, 0.03]
upper = [0.11, 0.09]
points_per_cell = [2, 2]
density = 1500
velocity_gradient = [[0.0, -1.0], [1.0, 0.0]]
[[disks]]
material = "sand"
centre = [0.2, 0.1]
radius = 0.04
points_per_cell = [2, 2]
density = 1500
"#;

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml(text, Path::new("t.toml")).unwrap()
}

#[test]
fn the_shares_joined_are_the_whole_set_up() {
    let s = scenario(&format!("{HEAD}{BODIES}"));
    let whole = s.build::<2>(Path::new("t.toml")).unwrap();
    let all = whole.simulation.points();
    for ranks in [1, 2, 3, 5] {
        let mut seen = 0;
        for rank in 0..ranks {
            let (share, ids) = s
                .build_share::<2>(Path::new("t.toml"), None, (rank, ranks))
                .unwrap();
            let pts = share.simulation.points();
            assert_eq!(ids.len(), pts.len());
            assert!(ids.iter().all(|&id| id as usize % ranks == rank));
            let rows: Vec<usize> = ids.iter().map(|&id| id as usize).collect();
            let mut expected = all.select(&rows).unwrap();
            // The share's own split into velocity fields numbers them anew.
            expected.set_field_labels(pts.fields()).unwrap();
            assert_eq!(*pts, expected, "rank {rank} of {ranks}");
            assert_eq!(share.origins.len(), ids.len());
            for (k, &id) in ids.iter().enumerate() {
                assert_eq!(share.origins[k], whole.origins[id as usize]);
            }
            seen += ids.len();
        }
        assert_eq!(seen, all.len(), "{ranks} ranks");
    }
}

#[test]
fn a_share_checks_every_point_and_leaves_overlaps_to_where_points_meet() {
    // A bad point anywhere is refused on every rank, by its global id.
    let bad = format!(
        "{HEAD}{BODIES}[[points]]\nmaterial = \"sand\"\ncentre = [0.28, 0.18]\nsize = [0.005, 0.005]\ndensity = -1\n"
    );
    let s = scenario(&bad);
    let one = s.build::<2>(Path::new("t.toml")).err().unwrap().to_string();
    for rank in 0..3 {
        let e = s
            .build_share::<2>(Path::new("t.toml"), None, (rank, 3))
            .err()
            .unwrap()
            .to_string();
        assert_eq!(e, one, "rank {rank}");
    }
    // Two blocks that overlap: a share is made without testing them (the
    // pair one process names may lie in two shares); the pair is found
    // among every point ([`first_overlap`]), which a run over ranks tests
    // where its ranks' points meet, and worded as one process words it.
    let overlapping = format!(
        "{HEAD}[[blocks]]\nmaterial = \"sand\"\nlower = [0.02, 0.02]\nupper = [0.10, 0.10]\npoints_per_cell = [2, 2]\ndensity = 1500\n[[blocks]]\nmaterial = \"sand\"\nlower = [0.06, 0.06]\nupper = [0.14, 0.14]\npoints_per_cell = [2, 2]\ndensity = 1500\n"
    );
    let s = scenario(&overlapping);
    let e = s.build::<2>(Path::new("t.toml")).err().unwrap().to_string();
    assert!(e.contains("overlaps that of material point"), "{e}");
    let (share, ids) = s
        .build_share::<2>(Path::new("t.toml"), None, (0, 1))
        .unwrap();
    let (q, p) = first_overlap(share.simulation.points(), share.simulation.grid()).unwrap();
    let worded = s.overlap_error(
        Path::new("t.toml"),
        (ids[q], &share.origins[q]),
        (ids[p], &share.origins[p]),
    );
    assert_eq!(worded.to_string(), e);
}
