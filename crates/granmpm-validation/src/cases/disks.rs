//! Two elastic disks colliding (Sulsky, Chen & Schreyer 1994).

use super::{build, label, scenario, stopped};
use crate::movie::{By, Recorder};
use crate::paper::RunError;
use crate::{Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_constitutive::Phase;
use granmpm_grid::ShapeFunction;
use granmpm_math::Vector;
use granmpm_solver::{Simulation, UpdateScheme};

/// The case.
pub const CASE: Case = Case {
    name: "two-disks",
    title: "two elastic disks collide, rebound and part (Sulsky, Chen & Schreyer 1994)",
    about: "`two-disks.toml`: E = 1000 Pa, nu = 0.3, rho = 1000 kg/m3 in a density switch at rho_c = 900, radius \
0.2 m, centres (0.2, 0.2) and (0.8, 0.8), velocities +-(0.1, 0.1) m/s, cells of 0.05 m, 2 x 2 points per cell, \
dt = 1e-3 s, 3 s; every variant, fields on and off. Each disk is one velocity field (the domains of interaction \
of neighbours overlap: they are sqrt(1000/900) of the particle domains) until the disks' domains first \
overlap; the square domains reach out along the diagonal, so that happens before the disks touch.

Asserted, with fields: until the step the disks share a field, every point keeps its initial velocity to \
1e-12 m/s (each disk's field holds only its own unstressed, uniformly moving points; a solid's nodal velocity \
P/m equals the points' velocity only to round-off, so stresses of order 1e-13 Pa arise, unlike a gas's, which \
carries none: the report says where the velocities stay equal bit for bit); the disks rebound (each disk's \
centre-of-mass velocity ends opposite to its initial one) and part (at 3 s no field holds points of both \
disks). The energy is the kinetic energy plus the stress work, W = sum over steps and points of \
V (sigma^n + sigma^(n+1)) / 2 : D dt, the energy the rate form stores (its closed form V sigma : C^-1 : sigma / 2 \
is not conserved by the rate form: it does not converge with dt, and is recorded beside). The scenario steps \
with modified update stress last (musl); its largest |E - E0| / E0 over the run is asserted within 3 % at \
dt = 1e-3 s for every variant, fields on and off, and to fall at first order (a factor >= 1.6 when dt halves; \
first order: 2). Recorded beside: the same run with the paper's update stress last (usl), which dissipates \
energy at first order in dt on this problem, also while the disks fly apart (Bardenhagen 2002). Recorded: \
the steps of merging and parting, the smallest kinetic energy with and without fields, the energy at 3 s, \
and the most rim points that turned gas.",
    dimensions: &[2],
    run,
};

/// What one run measured.
struct Outcome {
    /// The step at which the disks' domains of interaction first overlap,
    /// from their initial positions in free flight (`first_overlap_step`).
    geometric: Option<u64>,
    /// Steps at which the disks first share a field, and first no longer do after that.
    merge: Option<u64>,
    part: Option<u64>,
    /// Largest |v - v0| of any point before the merge.
    drift_before_merge: f64,
    /// Initial and final centre-of-mass velocity of each disk.
    com: [(Vector<2>, Vector<2>); 2],
    /// (t, kinetic, stress work, closed-form strain energy) after every step.
    energy: Vec<(f64, f64, f64, f64)>,
    /// The most gas points at any step.
    gas: usize,
    /// The points by field at [`MOVIE_FRAMES`] moments, for the movie's
    /// run only (cpGIMP with fields, dt as given, the scenario's scheme).
    frames: Option<Recorder>,
}

/// The frames of the movie, evenly in time.
const MOVIE_FRAMES: u64 = 80;

/// The centre-of-mass velocity of `points`.
pub(super) fn centre_of_mass_velocity(
    sim: &Simulation<2>,
    points: std::ops::Range<usize>,
) -> Vector<2> {
    let p = sim.points();
    let (mut m, mut mv) = (0.0, Vector::zeros());
    for k in points {
        m += p.mass(k);
        mv += p.velocity(k) * p.mass(k);
    }
    mv * (1.0 / m)
}

/// Whether some velocity field holds points of both disks (the first disk
/// is the points before `split`).
pub(super) fn shared(sim: &Simulation<2>, split: usize) -> bool {
    let f = sim.points().fields();
    let mut first = vec![false; sim.field_count()];
    for &g in &f[..split] {
        first[g as usize] = true;
    }
    f[split..].iter().any(|&g| first[g as usize])
}

/// The run in `shape`, fields on or off, with the scenario's dt divided by
/// `refine`, and with `scheme` instead of the scenario's when given.
fn simulate(
    shape: ShapeFunction,
    fields: bool,
    refine: u32,
    scheme: Option<UpdateScheme>,
) -> Result<Outcome, RunError> {
    let (mut s, path) = scenario("two-disks")?;
    s.variant = shape;
    s.velocity_fields = fields;
    s.dt /= refine as f64;
    if let Some(scheme) = scheme {
        s.scheme = Some(scheme);
    }
    let setup = build::<2>(&s, &path)?;
    let split = setup
        .origins
        .iter()
        .position(|o| o.starts_with("disks[1]"))
        .unwrap_or(0);
    let (steps, mut sim) = (setup.steps, setup.simulation);
    let rho_c = s.materials[0].critical_density().unwrap_or(f64::NAN);
    let n = sim.points().len();
    let geometric = super::first_overlap_step(&sim, 0..split, split..n, rho_c);
    let v0: Vec<Vector<2>> = sim.points().velocities().to_vec();
    let com0 = [
        centre_of_mass_velocity(&sim, 0..split),
        centre_of_mass_velocity(&sim, split..n),
    ];
    let (mut merge, mut part) = (None, None);
    let mut drift: f64 = 0.0;
    let mut gas = 0;
    let mut work = 0.0;
    let mut energy = vec![(0.0, sim.kinetic_energy(), work, sim.strain_energy())];
    let mut before: Vec<_> = (0..n)
        .map(|k| sim.points().stress(k) * sim.points().volume(k))
        .collect();
    let movie = fields && refine == 1 && scheme.is_none() && shape == ShapeFunction::Cpgimp;
    let mut frames = movie.then(|| Recorder::new(&sim, steps, MOVIE_FRAMES, By::Field));
    for _ in 0..steps {
        let step = sim.step_count();
        sim.step()?;
        if let Some(r) = &mut frames {
            r.offer(&sim);
        }
        let dt = sim.config().dt;
        for (k, vs0) in before.iter_mut().enumerate() {
            let vs1 = sim.points().stress(k) * sim.points().volume(k);
            work += 0.5 * (*vs0 + vs1).double_dot(&sim.velocity_gradient(k).symmetric()) * dt;
            *vs0 = vs1;
        }
        // The fields of the step just taken.
        let both = shared(&sim, split);
        if merge.is_none() && both {
            merge = Some(step);
        }
        if merge.is_some() && part.is_none() && !both {
            part = Some(step);
        }
        if merge.is_none() {
            let p = sim.points();
            for k in 0..n {
                drift = drift.max((p.velocity(k) - v0[k]).max_abs());
            }
        }
        gas = gas.max(
            (0..n)
                .filter(|&k| sim.points().phase(k) == Phase::Gas)
                .count(),
        );
        energy.push((sim.time(), sim.kinetic_energy(), work, sim.strain_energy()));
    }
    Ok(Outcome {
        geometric,
        merge: if fields { merge } else { None },
        part: if fields { part } else { None },
        drift_before_merge: drift,
        com: [
            (com0[0], centre_of_mass_velocity(&sim, 0..split)),
            (com0[1], centre_of_mass_velocity(&sim, split..n)),
        ],
        energy,
        gas,
        frames,
    })
}

/// The bound on the energy balance with the stress work (see `about`).
const ENERGY_TOLERANCE: f64 = 0.03;

/// The bound on the rebound speed's change when dt halves (see `about`).
const REBOUND_DT_TOLERANCE: f64 = 0.01;

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    // The closed-form strain energy departs from the energy the rate form
    // stores by terms of the order of the strain: at most the approach speed
    // over the bar speed sqrt(E / rho), |v0| / c (see `about`).
    let closed_form_bound = match scenario("two-disks") {
        Ok((s, _)) => {
            let m = &s.materials[0];
            let c = (m.elastic().map_or(f64::NAN, |e| e.0) / s.disks[0].density).sqrt();
            let v0 = s.disks[0].velocity.as_deref().unwrap_or(&[]);
            v0.iter().map(|v| v * v).sum::<f64>().sqrt() / c
        }
        Err(e) => {
            out.checks.push(stopped("all", "scenario", &e));
            return out;
        }
    };
    let mut kinetic = Plot::new(
        "two-disks-kinetic",
        "Two disks: kinetic energy",
        "time t (s)",
        "kinetic energy (J per m)",
    )
    .legend(Legend::LowerLeft);
    let mut total = Plot::new(
        "two-disks-total",
        "Two disks: kinetic energy + stress work, dt = 1e-3 s",
        "time t (s)",
        "total energy (J per m)",
    )
    .legend(Legend::LowerLeft);
    let shapes: &[ShapeFunction] = if ctx.quick {
        &[ShapeFunction::Mpm, ShapeFunction::Cpgimp]
    } else {
        &ShapeFunction::ALL
    };
    for &shape in shapes {
        for fields in [true, false] {
            let variant = label(shape, fields);
            ctx.progress(&format!("two-disks {variant}"));
            let outcomes = (
                simulate(shape, fields, 1, None),
                simulate(shape, fields, 2, None),
                simulate(shape, fields, 1, Some(UpdateScheme::Usl)),
            );
            let (o, fine, usl) = match outcomes {
                (Ok(mut o), Ok(f), Ok(u)) => {
                    if let Some(frames) = o.frames.take() {
                        out.movies.push(
                            frames
                                .movie("two-disks-movie", "Two disks, cpGIMP with velocity fields"),
                        );
                    }
                    (o, f, u)
                }
                (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => {
                    out.checks.push(stopped(&variant, "run", &e));
                    continue;
                }
            };
            let error = |o: &Outcome, energy: fn(&(f64, f64, f64, f64)) -> f64| {
                let e0 = energy(&o.energy[0]);
                o.energy
                    .iter()
                    .map(|e| (energy(e) - e0).abs() / e0)
                    .fold(0.0, f64::max)
            };
            let with_work = |e: &(f64, f64, f64, f64)| e.1 + e.2;
            let with_closed_form = |e: &(f64, f64, f64, f64)| e.1 + e.3;
            let (coarse_error, fine_error) = (error(&o, with_work), error(&fine, with_work));
            let (t_end, k_end, w_end, _) = *o.energy.last().unwrap_or(&(0.0, 0.0, 0.0, 0.0));
            let k_min = o.energy.iter().map(|e| e.1).fold(f64::INFINITY, f64::min);
            if fields {
                let step = |s: Option<u64>| s.map_or("never".into(), |m| format!("step {m}"));
                out.checks.push(Check::holds(
                    Kind::Reference,
                    &variant,
                    "step the disks first share a field",
                    step(o.merge),
                    &format!("{}: their domains of interaction meet", step(o.geometric)),
                    o.merge.is_some() && o.merge == o.geometric,
                ));
                out.checks.push(Check::roundoff(
                    Kind::Reference,
                    &variant,
                    "max |v - v0| of any point before then (m/s)",
                    o.drift_before_merge,
                    1e-12,
                ));
                out.checks.push(Check::record_text(
                    &variant,
                    "velocities before then, bit for bit",
                    if o.drift_before_merge == 0.0 {
                        "equal"
                    } else {
                        "equal to round-off"
                    },
                    "",
                ));
                out.checks.push(Check::holds(
                    Kind::Reference,
                    &variant,
                    "step they part (no field holds both)",
                    o.part.map_or("never".into(), |m| format!("step {m}")),
                    "within the run",
                    o.part.is_some(),
                ));
            }
            let rebound = o.com.iter().all(|(a, b)| a.dot(b) < 0.0);
            out.checks.push(Check::holds(
                Kind::Reference,
                &variant,
                "each disk's centre-of-mass velocity at 3 s",
                format!(
                    "({:.4}, {:.4}) and ({:.4}, {:.4}) m/s",
                    o.com[0].1[0], o.com[0].1[1], o.com[1].1[0], o.com[1].1[1]
                ),
                "reversed (rebound)",
                rebound,
            ));
            // The rebound speed over the approach speed, each disk: the
            // centre-of-mass kinetic energy cannot exceed the total, so with
            // the energy kept within ENERGY_TOLERANCE it is at most
            // sqrt(1 + ENERGY_TOLERANCE).
            let restitution = |o: &Outcome| {
                o.com
                    .iter()
                    .map(|(a, b)| b.norm() / a.norm())
                    .fold(f64::INFINITY, f64::min)
            };
            let (e_coarse, e_fine) = (restitution(&o), restitution(&fine));
            out.checks.push(Check::at_most(
                Kind::Reference,
                &variant,
                "rebound speed / approach speed, slower disk (energy bound)",
                e_coarse,
                (1.0 + ENERGY_TOLERANCE).sqrt(),
                3,
            ));
            out.checks.push(Check::at_most(
                Kind::Consistency,
                &variant,
                "its change when dt halves (relative)",
                (e_coarse - e_fine).abs() / e_fine,
                REBOUND_DT_TOLERANCE,
                2,
            ));
            out.checks.push(Check::at_most(
                Kind::Reference,
                &variant,
                "largest |E - E0| / E0, dt = 1e-3 (E = kinetic + stress work)",
                coarse_error,
                ENERGY_TOLERANCE,
                2,
            ));
            out.checks.push(Check::at_least(
                Kind::Consistency,
                &variant,
                "its fall when dt halves (first order: 2)",
                coarse_error / fine_error,
                1.6,
                2,
            ));
            out.checks.push(Check::record(
                &variant,
                "the same with update stress last (usl), dt = 1e-3",
                error(&usl, with_work),
                2,
                "",
            ));
            out.checks.push(Check::at_most(
                Kind::Reference,
                &variant,
                "largest |E - E0| / E0 with the closed-form strain energy, dt = 1e-3",
                error(&o, with_closed_form),
                closed_form_bound,
                2,
            ));
            out.checks.push(Check::record(
                &variant,
                "smallest kinetic energy (J)",
                k_min,
                3,
                "",
            ));
            out.checks.push(Check::record(
                &variant,
                &format!("energy at {t_end:.0} s (J)"),
                k_end + w_end,
                4,
                "initial 2.6",
            ));
            out.checks.push(Check::record_count(
                &variant,
                "most gas points at a step",
                o.gas as i64,
            ));
            if matches!(shape, ShapeFunction::Mpm | ShapeFunction::Cpgimp) {
                let every = 10;
                kinetic.push(Series::line(
                    variant.clone(),
                    o.energy.iter().step_by(every).map(|e| (e.0, e.1)).collect(),
                ));
                total.push(Series::line(
                    variant.clone(),
                    o.energy
                        .iter()
                        .step_by(every)
                        .map(|e| (e.0, e.1 + e.2))
                        .collect(),
                ));
            }
        }
    }
    out.plots.push(kinetic);
    out.plots.push(total);
    out
}
