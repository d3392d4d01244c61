//! What the scenario target asserts of an input beyond "no panic": the
//! text round-trip, the checkpoint round-trip, and mass and momentum over a
//! few steps. Each broken property is a panic, which the fuzzer saves with
//! its input like any other.

use granmpm_io::checkpoint::{self, Checkpoint};
use granmpm_io::{OutputLengths, Scenario, Setup};
use granmpm_math::Vector;
use granmpm_solver::Simulation;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// How many inputs were stepped, had their momentum checked, and had their
/// checkpoint round-tripped: the fuzzer prints them, so that an oracle that
/// no input reaches is seen.
pub static STEPPED: AtomicU64 = AtomicU64::new(0);
/// See [`STEPPED`].
pub static MOMENTUM_CHECKED: AtomicU64 = AtomicU64::new(0);
/// See [`STEPPED`].
pub static CHECKPOINTS: AtomicU64 = AtomicU64::new(0);

/// The most points a built scenario may have to be stepped: the fuzzer runs
/// a hundred thousand inputs in CI's few minutes.
const MOST_POINTS: usize = 2000;

/// The steps a built scenario is stepped.
const STEPS: u64 = 3;

/// `from_toml(to_toml(s)) == s`, and the text is a fixed point of the
/// round trip. A scenario holding a NaN is not equal to itself, so for it
/// only the text is compared.
pub fn text_round_trip(s: &Scenario, path: &Path) {
    let text = s.to_toml();
    let again = match Scenario::from_toml(&text, path) {
        Ok(a) => a,
        Err(e) => panic!("to_toml wrote a scenario from_toml refuses: {e}\n{text}"),
    };
    let holds_nan = s.clone() != *s;
    if !holds_nan {
        assert!(again == *s, "from_toml(to_toml(s)) != s:\n{text}");
    }
    assert_eq!(again.to_toml(), text, "to_toml is not a fixed point");
}

/// The smallest point mass, over the largest, at which momentum is checked.
/// The gather treats a node lighter than 1e-12 of the largest point mass as
/// empty (it has no velocity to speak of) and drops its force: with masses
/// within a factor 100, only nodes where a point's weight is below 1e-10
/// are dropped, a change of momentum far below the 1e-9 checked; a point
/// 1e14 times heavier than its neighbours (a fuzzed `density = 1e17`) makes
/// their nodes empty, and momentum is not conserved by design.
const MASS_RATIO: f64 = 1e-2;

/// Whether momentum must be conserved: no gravity (or zero), no fixed or wall
/// nodes, no rigid bodies (they push), no damping, no side walls (their
/// friction), the explicit step, masses
/// within [`MASS_RATIO`].
fn conserves_momentum<const D: usize>(s: &Scenario, sim: &Simulation<D>) -> bool {
    let p = sim.points();
    let (lightest, heaviest) = (0..p.len())
        .map(|k| p.mass(k))
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), m| {
            (lo.min(m), hi.max(m))
        });
    lightest >= MASS_RATIO * heaviest
        && s.gravity
            .as_deref()
            .is_none_or(|g| g.iter().all(|&c| c == 0.0))
        && s.fixed.is_empty()
        && s.rigid_bodies.is_empty()
        && s.local_damping == 0.0
        && s.side_walls.is_none()
        && s.integrator == granmpm_solver::Integrator::Explicit
}

fn momentum<const D: usize>(sim: &Simulation<D>) -> (Vector<D>, f64) {
    let p = sim.points();
    let (mut total, mut scale) = (Vector::zeros(), 0.0);
    for k in 0..p.len() {
        total += p.velocity(k) * p.mass(k);
        scale += p.mass(k) * p.velocity(k).norm();
    }
    (total, scale)
}

fn mass<const D: usize>(sim: &Simulation<D>) -> f64 {
    let p = sim.points();
    (0..p.len()).map(|k| p.mass(k)).sum()
}

/// Step a built scenario a few steps (if it is small): the points' total
/// mass stays the same bits; where nothing acts from outside and the point
/// masses are within [`MASS_RATIO`] of each other, momentum is conserved to
/// round-off of the sums (1e-9 of the largest sum of m |v|,
/// or of the impulse scale where that is zero); and a checkpoint of the
/// stepped state encodes, decodes and encodes again to the same bytes.
pub fn step_and_check<const D: usize>(s: &Scenario, path: &Path, setup: Setup<D>) {
    let Setup {
        mut simulation,
        steps,
        ..
    } = setup;
    if simulation.points().len() > MOST_POINTS {
        return;
    }
    let (m0, (p0, scale0)) = (mass(&simulation), momentum(&simulation));
    if simulation.run(steps.min(STEPS)).is_err() {
        return; // A run that stops with an error is a refusal, not a finding.
    }
    STEPPED.fetch_add(1, Ordering::Relaxed);
    let (m1, (p1, scale1)) = (mass(&simulation), momentum(&simulation));
    assert!(
        m1 == m0 || (m0.is_nan() && m1.is_nan()),
        "the points' mass changed: {m0} -> {m1}"
    );
    if conserves_momentum(s, &simulation) && scale0.is_finite() && scale1.is_finite() {
        MOMENTUM_CHECKED.fetch_add(1, Ordering::Relaxed);
        let drift = (p1 - p0).norm();
        let scale = scale0.max(scale1).max(f64::MIN_POSITIVE);
        assert!(
            drift <= 1e-9 * scale || drift < 1e-300,
            "momentum not conserved: |P1 - P0| = {drift:e} against sum m |v| = {scale:e}"
        );
    }
    let cp = Checkpoint {
        scenario: s.clone(),
        scenario_path: path.to_path_buf(),
        total_steps: steps,
        state: simulation.state(),
        outputs: OutputLengths::default(),
        pieces: Vec::new(),
    };
    let Ok(bytes) = checkpoint::encode(&cp) else {
        return;
    };
    let decoded = match checkpoint::decode::<D>(path, &bytes) {
        Ok(d) => d,
        Err(e) => panic!("a checkpoint granmpm wrote does not decode: {e}"),
    };
    CHECKPOINTS.fetch_add(1, Ordering::Relaxed);
    match checkpoint::encode(&decoded) {
        Ok(again) => assert!(
            again == bytes,
            "a checkpoint does not round-trip to the same bytes"
        ),
        Err(e) => panic!("a decoded checkpoint does not encode: {e}"),
    }
}
