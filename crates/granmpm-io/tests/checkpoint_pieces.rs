//! A checkpoint whose points are in pieces (as a run over MPI ranks writes
//! it): read back whole, the state of one process; a piece that is not the
//! one listed, missing, outside the folder or repeating a point, refused by
//! name.

use granmpm_io::checkpoint::{self, Checkpoint, PiecePoints};
use granmpm_io::{OutputLengths, Scenario};
use std::path::{Path, PathBuf};

/// Two blocks of 2D sand, apart at first (two velocity fields), falling.
const SCENARIO: &str = r#"
dimension = 2
variant = "ugimp"
velocity_fields = true
dt = 1e-5
steps = 20
gravity = [0.0, -9.81]
grid = { origin = [0.0, 0.0], spacing = 0.01, cells = [12, 10] }
[[materials]]
name = "sand"
model = "density-switch"
youngs_modulus = 1e5
poisson_ratio = 0.3
critical_density = 1400
[[blocks]]
material = "sand"
lower = [0.02, 0.04]
upper = [0.05, 0.07]
points_per_cell = [2, 2]
density = 1500
[[blocks]]
material = "sand"
lower = [0.07, 0.04]
upper = [0.10, 0.06]
points_per_cell = [2, 2]
density = 1500
velocity = [0.2, 0.0]
"#;

/// A run 5 steps in, written as a checkpoint at `dir/checkpoint_00000005.bin`
/// whose points are in `pieces` pieces, point `p` in piece `p % pieces`
/// (so that the pieces interleave in id order): the path, and the state.
fn pieced(dir: &Path, pieces: usize) -> (PathBuf, granmpm_solver::SimulationState<2>) {
    let scenario = Scenario::from_toml(SCENARIO, Path::new("t.toml")).unwrap();
    let mut sim = scenario.build::<2>(Path::new("t.toml")).unwrap().simulation;
    sim.run(5).unwrap();
    assert_eq!(sim.field_count(), 2, "two blocks apart");
    let state = sim.state();
    let all = &state.points;
    let ids: Vec<u64> = (0..all.len() as u64).collect();
    let names = granmpm_connectivity::local_names(&ids, all.fields());
    let path = dir.join("checkpoint_00000005.bin");
    let written = (0..pieces)
        .map(|r| {
            let mine: Vec<usize> = (r..all.len()).step_by(pieces).collect();
            let piece = PiecePoints {
                ids: mine.iter().map(|&p| p as u64).collect(),
                field_names: mine.iter().map(|&p| names[all.field(p) as usize]).collect(),
                points: all.select(&mine).unwrap(),
            };
            checkpoint::write_piece(&path, r, &piece).unwrap()
        })
        .collect();
    let cp = Checkpoint {
        scenario,
        scenario_path: "t.toml".into(),
        total_steps: 20,
        state: sim.state_without_points(),
        outputs: OutputLengths::default(),
        pieces: written,
    };
    checkpoint::write(&path, &cp).unwrap();
    (path, state)
}

#[test]
fn a_checkpoint_in_pieces_reads_back_to_the_whole_state() {
    let dir = tempfile::tempdir().unwrap();
    let (path, state) = pieced(dir.path(), 3);
    // Decoded alone, the header holds no points and lists the pieces.
    let (_, bytes) = checkpoint::open(&path).unwrap();
    let header = checkpoint::decode::<2>(&path, &bytes).unwrap();
    assert_eq!(header.pieces.len(), 3);
    assert!(header.state.points.is_empty());
    assert_eq!(
        header.pieces[1].file, "checkpoint_00000005.piece0001.bin",
        "named beside the checkpoint"
    );
    // Read whole: every point in id order, the fields numbered as one
    // process numbers them, bit for bit.
    let back = checkpoint::read::<2>(&path).unwrap();
    assert!(back.pieces.is_empty());
    assert_eq!(back.state, state);
    // And it resumes as the run would have gone on.
    let mut resumed = granmpm_solver::Simulation::from_state(back.state).unwrap();
    let mut whole = granmpm_solver::Simulation::from_state(state).unwrap();
    resumed.run(5).unwrap();
    whole.run(5).unwrap();
    assert_eq!(resumed.state(), whole.state());
}

#[test]
fn a_piece_that_is_not_the_one_listed_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let (path, _) = pieced(dir.path(), 2);
    let piece = checkpoint::piece_path(&path, 1);
    // One byte changed: not the piece the checkpoint lists.
    let good = std::fs::read(&piece).unwrap();
    let mut bad = good.clone();
    let last = bad.len() - 1;
    bad[last] ^= 1;
    std::fs::write(&piece, &bad).unwrap();
    let e = checkpoint::read::<2>(&path).unwrap_err().to_string();
    assert!(
        e.contains("piece0001.bin") && e.contains("not the piece"),
        "{e}"
    );
    // Missing: the file named.
    std::fs::remove_file(&piece).unwrap();
    let e = checkpoint::read::<2>(&path).unwrap_err().to_string();
    assert!(e.contains("piece0001.bin"), "{e}");
    // Piece 0 in the place of piece 1 (the same checksum listed): point
    // 0 twice, point 1 missing.
    std::fs::write(&piece, good).unwrap();
    let (_, bytes) = checkpoint::open(&path).unwrap();
    let mut cp = checkpoint::decode::<2>(&path, &bytes).unwrap();
    cp.pieces[1] = cp.pieces[0].clone();
    let e = checkpoint::assemble(&path, &mut cp)
        .unwrap_err()
        .to_string();
    assert!(e.contains("point 1 is missing or repeated"), "{e}");
    // A piece named outside the folder.
    cp.pieces[1].file = "../elsewhere.bin".into();
    let e = checkpoint::assemble(&path, &mut cp)
        .unwrap_err()
        .to_string();
    assert!(e.contains("outside its folder"), "{e}");
}

#[test]
fn a_piece_with_ids_out_of_order_is_not_written() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = Scenario::from_toml(SCENARIO, Path::new("t.toml")).unwrap();
    let sim = scenario.build::<2>(Path::new("t.toml")).unwrap().simulation;
    let piece = PiecePoints {
        ids: vec![1, 0],
        field_names: vec![0, 0],
        points: sim.points().select(&[1, 0]).unwrap(),
    };
    let path = dir.path().join("checkpoint_00000000.bin");
    let e = checkpoint::write_piece(&path, 0, &piece)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not ascending"), "{e}");
    assert!(!checkpoint::piece_path(&path, 0).exists());
}
