//! Steady mu(I) flow down an inclined chute (Bagnold's profile), and a
//! slope below mu_s that stops.

use super::layer::{depth, incline, mean_velocity, regrid, slope_of};
use super::{build, scenario, stopped};
use crate::movie::{Recorder, SPEED};
use crate::paper::RunError;
use crate::{fit, significant, Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_io::Scenario;

/// The case.
pub const CASE: Case = Case {
    name: "chute",
    title: "steady mu(I) flow down a chute follows Bagnold's profile; below mu_s it stops",
    about: "`chute.toml`: a layer of glass beads (mu(I) inside the density switch: mu_s = 0.3819, mu_2 = 0.6435, \
I0 = 0.279, d = 0.5 mm, rho_s = 2450 kg/m3, rho = 1470 kg/m3 so phi = 0.6, rho_c = 1400, E = 0.1 MPa, nu = 0.3) \
H = 1 cm deep on a rough base (the lowest node layers fixed: no slip), periodic along the slope, uGIMP with \
fields, dt = 0.5 h / c, starting at rest. Steady flow needs tau / p = tan theta everywhere, so I = I_theta = \
I0 (tan theta - mu_s) / (mu_2 - tan theta) throughout and, with p = phi rho_s g cos theta (H - z), Bagnold's \
profile u(z) = (2/3) (I_theta / d) sqrt(phi g cos theta) (H^(3/2) - (H - z)^(3/2)) (GDR MiDi 2004). At 23 and \
24 degrees (I_theta = 0.054 and 0.089) on cells of H/10 and H/20, the profile at \
t = 3 s is compared point by point with u at the point's height: RMS of u_p - u(z_p) over the points, \
relative to the surface speed u(H). The flow is close to steady by then: the slowest mode of the linearised flow decays \
over H^2 / nu_t with nu_t = mu'(I) d sqrt(p rho_s) / rho, about 0.3 s here. Asserted: the layer's mean velocity \
changes by at most 0.5 % over the last 0.5 s (it still creeps up, by 0.1 to 0.3 %: see below). Asserted: the RMS error at most 0.1 h / H on each \
grid, a first-order bound (the free surface, where the profile's curvature is unbounded, is resolved to a \
cell; the coarsest grid measures 0.042 and 0.054 h / H, so the bound has a factor of about 2), and that \
it falls with h. The elastic compression \
(rho g H / M = 0.1 %) shortens the layer, which alone puts u(H) 0.1 % low: the error cannot fall below about \
that. On H/40 (the full suite runs it; a known gap) the steady flow does not last: at 23 \
degrees the profile error grows past 1 % before 3 s; at 24 degrees it stays within 0.2 % until 3.6 s, then \
perturbations grow from about a quarter of the depth, points dilate below rho_c, and by 4.8 s the profile is \
lost (21 %; `granmpm run` on this file with the grid refined and end_time = 6). At 22 degrees (I_theta = \
0.026) it is lost on H/40 by 3 s too. Growth that comes sooner on a finer grid and later at a larger I is \
what the ill-posedness of incompressible mu(I) at low I (Barker et al. 2015) predicts; whether it is that or \
an instability of the scheme is not settled. The slow creep of the mean velocity on the coarser grids may \
be its first sign.\n\n`chute-stop.toml`: the same layer at 18 degrees (tan 18 = 0.325 < mu_s), started \
with a linear profile (0.4 m/s at the surface, mean 0.2 m/s). While it flows, mu(I) >= mu_s, so the base \
stress decelerates the layer at least as fast as a rigid block, g (mu_s cos theta - sin theta): it must stop \
by t* = u_mean(0) / (g (mu_s cos theta - sin theta)) = 0.38 s. Asserted: the mean velocity at t* at most 1 % \
of its initial value, and every point's speed afterwards (to 1 s) at most 1 % of the initial surface speed \
(what is left is the elastic ringing of the locked layer).",
    dimensions: &[2],
    run,
};

/// The slopes of the steady flows (degrees).
const SLOPES: [f64; 2] = [23.0, 24.0];

/// The largest change of the mean velocity over the last 0.5 s: below the
/// coarsest profile bound (1 %), so that the profile compared is the steady one.
const UNSTEADY: f64 = 5e-3;

/// The first-order bound on the RMS profile error: `BOUND h / H` of u(H).
const BOUND: f64 = 0.1;

/// The mu(I) parameters of a scenario's first material: `(mu_s, mu_2, I0, d, rho_s)`.
struct Beads {
    mu_s: f64,
    mu_2: f64,
    i0: f64,
    grain_diameter: f64,
    grain_density: f64,
}

impl Beads {
    fn of(s: &Scenario) -> Self {
        let m = s.materials[0].mu_i();
        let of = |f: fn(&granmpm_io::MuISpec) -> f64| m.map_or(f64::NAN, f);
        Self {
            mu_s: of(|m| m.mu_s),
            mu_2: of(|m| m.mu_2),
            i0: of(|m| m.i0),
            grain_diameter: of(|m| m.grain_diameter),
            grain_density: of(|m| m.grain_density),
        }
    }
}

/// Bagnold's steady profile of a layer `h_layer` deep at `theta` (degrees).
struct Bagnold {
    /// (2/3) (I_theta / d) sqrt(phi g cos theta) (m^-1/2 s^-1).
    scale: f64,
    /// The depth H (m).
    depth: f64,
    /// I_theta.
    inertial_number: f64,
}

impl Bagnold {
    fn new(b: &Beads, theta: f64, g: f64, rho: f64, depth: f64) -> Self {
        let t = theta.to_radians();
        let i = b.i0 * (t.tan() - b.mu_s) / (b.mu_2 - t.tan());
        let phi = rho / b.grain_density;
        Self {
            scale: 2.0 / 3.0 * i / b.grain_diameter * (phi * g * t.cos()).sqrt(),
            depth,
            inertial_number: i,
        }
    }

    fn velocity(&self, z: f64) -> f64 {
        let below = (self.depth - z).max(0.0);
        self.scale * (self.depth.powf(1.5) - below.powf(1.5))
    }
}

/// What a steady run measured.
struct Steady {
    /// RMS of u_p - u(z_p) relative to u(H).
    rms: f64,
    /// The fastest point's speed over u(H).
    surface: f64,
    /// |change of the mean velocity| over the last 0.5 s, relative.
    unsteady: f64,
    /// (z / H, u / u(H)) of every point at the end.
    profile: Vec<(f64, f64)>,
    /// The points by speed (the movie's run only).
    frames: Option<Recorder>,
}

/// The run the movie shows: the first slope on H/10.
const MOVIE: (f64, usize) = (SLOPES[0], 10);

fn steady(theta: f64, n: usize) -> Result<(Steady, Bagnold), RunError> {
    let (mut s, path) = scenario("chute")?;
    let (_, g) = slope_of(&s);
    incline(&mut s, g, theta);
    regrid(&mut s, n, 0.5);
    let end = s.end_time.unwrap_or(3.0);
    let bagnold = Bagnold::new(&Beads::of(&s), theta, g, s.blocks[0].density, depth(&s));
    let mut sim = build::<2>(&s, &path)?.simulation;
    let mut before = None;
    let steps = (end / s.dt).round() as u64;
    let mut frames = ((theta, n) == MOVIE).then(|| Recorder::new(&sim, steps, 40, SPEED));
    while sim.time() < end - 0.5 * s.dt {
        if before.is_none() && sim.time() >= end - 0.5 {
            before = Some(mean_velocity(&sim));
        }
        sim.step()?;
        if let Some(r) = &mut frames {
            r.offer(&sim);
        }
    }
    let u_top = bagnold.velocity(bagnold.depth);
    let p = sim.points();
    let (mut sum, mut top, mut profile) = (0.0, 0.0_f64, Vec::with_capacity(p.len()));
    for k in 0..p.len() {
        let (z, u) = (p.position(k)[1], p.velocity(k)[0]);
        sum += (u - bagnold.velocity(z)).powi(2);
        top = top.max(u);
        profile.push((z / bagnold.depth, u / u_top));
    }
    let after = mean_velocity(&sim);
    let unsteady = (after - before.unwrap_or(0.0)).abs() / after.abs();
    Ok((
        Steady {
            rms: (sum / p.len() as f64).sqrt() / u_top,
            surface: top / u_top,
            unsteady,
            profile,
            frames,
        },
        bagnold,
    ))
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    // The asserted grids; the full suite adds H/40, recorded (see `about`).
    let asserted: &[usize] = &[10, 20];
    let finer: &[usize] = if ctx.quick { &[] } else { &[40] };
    let specs: Vec<(f64, usize)> = SLOPES
        .iter()
        .flat_map(|&theta| asserted.iter().chain(finer).map(move |&n| (theta, n)))
        .collect();
    for (theta, n) in &specs {
        ctx.progress(&format!("chute {theta} deg, H/{n}"));
    }
    let mut results = super::parallel(&specs, |&(theta, n)| steady(theta, n)).into_iter();
    let mut plot = Plot::new(
        "chute-profile",
        "Chute: steady velocity profile at t = 3 s, H/20",
        "u / u(H)",
        "height z / H",
    )
    .legend(Legend::UpperLeft);
    let mut shown_exact = false;
    for theta in SLOPES {
        let (mut hs, mut errors) = (Vec::new(), Vec::new());
        for &n in asserted.iter().chain(finer) {
            let variant = format!("{theta} deg, H/{n}");
            let result = results.next().flatten().unwrap_or(Err(RunError::Worker));
            let (mut o, b) = match result {
                Ok(r) => r,
                Err(e) => {
                    out.checks.push(stopped(&variant, "run", &e));
                    continue;
                }
            };
            if let Some(frames) = o.frames.take() {
                out.movies
                    .push(frames.movie("chute-movie", &format!("Chute flow from rest, {variant}")));
            }
            let h = 1.0 / n as f64;
            if finer.contains(&n) {
                out.checks.push(Check::gap(
                    &variant,
                    &format!(
                        "RMS of u - u_Bagnold over u(H), the flow steady (mean velocity changed {:.1e} \
                         in the last 0.5 s)",
                        o.unsteady
                    ),
                    crate::Measured::Number {
                        value: o.rms,
                        digits: 2,
                    },
                    &format!(
                        "<= {} with the mean velocity steady to {UNSTEADY} (as on H/10 and H/20)",
                        significant(BOUND * h, 2)
                    ),
                    o.rms <= BOUND * h && o.unsteady <= UNSTEADY,
                ));
                continue;
            }
            if n == asserted[0] {
                out.checks.push(Check::record(
                    &format!("{theta} deg"),
                    "I_theta; surface speed u(H) (m/s)",
                    b.inertial_number,
                    3,
                    &format!("u(H) = {:.3} m/s", b.velocity(b.depth)),
                ));
            }
            out.checks.push(Check::at_most(
                Kind::Reference,
                &variant,
                "RMS of u - u_Bagnold over u(H)",
                o.rms,
                BOUND * h,
                2,
            ));
            out.checks.push(Check::record(
                &variant,
                "fastest point over u(H)",
                o.surface,
                4,
                "",
            ));
            out.checks.push(Check::at_most(
                Kind::Reference,
                &variant,
                "change of the mean velocity over the last 0.5 s (relative)",
                o.unsteady,
                UNSTEADY,
                2,
            ));
            hs.push(h);
            errors.push(o.rms);
            if n == asserted[asserted.len() - 1] {
                if !shown_exact {
                    let exact = (0..=50)
                        .map(|k| {
                            let z = k as f64 / 50.0 * b.depth;
                            (b.velocity(z) / b.velocity(b.depth), z / b.depth)
                        })
                        .collect();
                    plot.push(Series::line("Bagnold", exact));
                    shown_exact = true;
                }
                let pts = o.profile.iter().map(|&(z, u)| (u, z)).collect();
                plot.push(Series::markers(format!("{theta} deg, H/{n}"), pts));
            }
        }
        if hs.len() == asserted.len() {
            let falls = errors.windows(2).all(|w| w[1] < w[0]);
            out.checks.push(Check::holds(
                Kind::Consistency,
                &format!("{theta} deg"),
                "RMS error on refinement",
                format!(
                    "{}; order {:.2}",
                    errors
                        .iter()
                        .map(|e| format!("{e:.2e}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    fit::order(&hs, &errors).unwrap_or(f64::NAN)
                ),
                "falls with every halving of h",
                falls,
            ));
        }
    }
    out.plots.push(plot);
    stop(ctx, &mut out);
    out
}

/// The layer below mu_s, started flowing.
fn stop(ctx: &mut Context, out: &mut CaseResult) {
    ctx.progress("chute-stop");
    let variant = "18 deg";
    let result = (|| -> Result<_, RunError> {
        let (s, path) = scenario("chute-stop")?;
        let (theta, g) = slope_of(&s);
        let t = theta.to_radians();
        let deceleration = g * (Beads::of(&s).mu_s * t.cos() - t.sin());
        let end = s.end_time.unwrap_or(1.0);
        let mut sim = build::<2>(&s, &path)?.simulation;
        let u0 = mean_velocity(&sim);
        let top0 = (0..sim.points().len())
            .map(|k| sim.points().velocity(k)[0])
            .fold(0.0_f64, f64::max);
        let t_star = u0 / deceleration;
        let (mut at_star, mut after, mut stopped_at, mut history) = (None, 0.0_f64, None, vec![]);
        while sim.time() < end - 0.5 * s.dt {
            sim.step()?;
            let u = mean_velocity(&sim);
            history.push((sim.time(), u / u0));
            if stopped_at.is_none() && u.abs() <= 0.01 * u0 {
                stopped_at = Some(sim.time());
            }
            if sim.time() >= t_star {
                at_star.get_or_insert(u);
                let p = sim.points();
                for k in 0..p.len() {
                    after = after.max(p.velocity(k).norm());
                }
            }
        }
        Ok((u0, top0, t_star, at_star, after, stopped_at, history))
    })();
    match result {
        Ok((u0, top0, t_star, at_star, after, stopped_at, history)) => {
            out.checks.push(Check::record(
                variant,
                "rigid-block stopping time t* (s); measured: mean below 1 % at",
                t_star,
                3,
                &stopped_at.map_or("never".into(), |t| format!("{t:.3} s")),
            ));
            out.checks.push(Check::at_most(
                Kind::Reference,
                variant,
                "|mean velocity| at t* over its initial value",
                at_star.map_or(f64::INFINITY, |u| u.abs() / u0),
                0.01,
                2,
            ));
            out.checks.push(Check::at_most(
                Kind::Reference,
                variant,
                "fastest point after t* over the initial surface speed",
                after / top0,
                0.01,
                2,
            ));
            let mut p = Plot::new(
                "chute-stop",
                "Chute below mu_s (18 deg): the layer stops",
                "time t (s)",
                "mean velocity / initial",
            )
            .legend(Legend::UpperRight);
            let every = (history.len() / 400).max(1);
            p.push(Series::line(
                "measured",
                history.into_iter().step_by(every).collect(),
            ));
            p.push(Series::dashed(
                "rigid block, g (mu_s cos - sin)",
                vec![(0.0, 1.0), (t_star, 0.0)],
            ));
            out.plots.push(p);
        }
        Err(e) => out.checks.push(stopped(variant, "run", &e)),
    }
}
