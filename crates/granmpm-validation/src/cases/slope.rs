//! A Drucker-Prager layer on a slope: at rest below its friction angle,
//! flowing above it.

use super::layer::{along, depth, incline, mean_velocity, period, regrid, slope_of};
use super::{build, scenario, stopped};
use crate::paper::RunError;
use crate::{Case, CaseResult, Check, Context, Kind, Legend, Plot, Series};
use granmpm_io::Scenario;

/// The case.
pub const CASE: Case = Case {
    name: "slope",
    title: "a Drucker-Prager layer stays at rest at phi - 5 degrees and flows at phi + 5",
    about: "`slope.toml`: a cohesionless Drucker-Prager layer (phi = 30 degrees, psi = 0, the cone matched to \
Mohr-Coulomb in plane strain, inside the density switch at rho_c = 1400; rho = 1470 kg/m3, E = 0.1 MPa, \
nu = 0.3) H = 1 cm deep on a rough base, periodic along the slope, uGIMP with fields, dt = 0.5 h / c, gravity \
switched on at t = 0, 1 s, on cells of H/10, H/20 and H/40 (quick: H/20). An infinite Mohr-Coulomb slope can \
stand only if theta <= phi (the Mohr circle of the stress on the slope's planes has its smallest radius, \
sin theta of its centre, when sigma_xx = (1 + 2 tan^2 theta) sigma_zz).\n\nAt theta = phi - 5 = 25 degrees: \
gravity switched on loads the layer elastically towards the K0 state sigma_xx = nu / (1 - nu) sigma_zz, which \
lies outside the cone (sqrt(J2) = 0.57 sigma_zz against eta p = 0.30 sigma_zz), so the layer first slides in a \
transient, building up the lateral stress plastically, and then locks. Recorded: that slip and the plastic \
strain it leaves. Asserted: after the first half of the run it is at rest, every point moving by at most the \
layer's elastic displacement scale rho g sin theta H^2 / (2 G) (what is left is elastic ringing) from t = 0.5 s \
to 1 s.\n\nAt theta = phi + 5 = 35 degrees it flows and keeps accelerating (no rate dependence), so the layer's mean \
velocity grows at a = g (sin theta - mu_eff cos theta), mu_eff the base's strength tau / sigma_n. The model's \
own value, derived here: in steady plane-strain shear parallel to the base the strain rate is a pure shear \
d_xz; with psi = 0 the plastic flow is along the deviatoric stress s (the potential is g = tau = sqrt(J2)), so \
once the elastic strain rate has died away s_xx = s_yy = s_zz = 0 and the only deviatoric stress is s_xz: \
tau = |s_xz|, sigma_n = -p, and the yield condition tau = eta p gives mu_eff = eta = 3 tan phi / sqrt(9 + 12 \
tan^2 phi) = 3 sin phi / sqrt(9 + 3 sin^2 phi), 0.4804 for phi = 30 degrees (the cone's own slope, computed \
here from phi, not read from the library). Mohr-Coulomb's rigid-plastic strength of a non-associated \
plane-strain flow, sin phi cos psi / (1 - sin phi sin psi) (Davis 1968; 0.5 for psi = 0), is a different \
model's and is shown beside, not asserted. Asserted: mu_eff measured from the mean velocity at 0.5 s and 1 s \
against the model's value, within 2 % on H/20 and 3 % on H/10: the excess over the model's value falls with \
the cells (0.0116 on H/10, 0.0076 on H/20 when this bound was set, about h^0.6: the top of the flowing layer, \
where p is near zero, dilates into gas and leaves the base carrying a little less), and in the full suite \
asserted to fall from H/10 to H/20. On H/40 (full suite) the flowing layer is a known gap: a point in the \
fifth row above the base inverts at 0.78 s. Perfectly plastic flow has no length scale, so nothing keeps its \
shear from concentrating next to the base as the cells shrink.",
    dimensions: &[2],
    run,
};

/// The finest grid, `H / FINEST`.
const FINEST: usize = 40;

/// What a run measured.
struct Outcome {
    /// The largest slip of any point over the run (m).
    slip: f64,
    /// The largest slip of any point from half time to the end (m).
    creep: f64,
    /// The mean velocity at half time and at the end (m/s).
    mean: (f64, f64),
    /// The largest plastic strain of any point.
    plastic: f64,
    /// (t, mean velocity).
    history: Vec<(f64, f64)>,
    /// Gas points at the end.
    gas: usize,
}

fn simulate(s: &Scenario, path: &std::path::Path) -> Result<Outcome, RunError> {
    let end = s.end_time.unwrap_or(1.0);
    let mut sim = build::<2>(s, path)?.simulation;
    let period = period(&sim);
    // Each point's displacement along the slope, summed step by step (a step
    // moves a point far less than half a period, so each is unwrapped
    // exactly, however far the point has gone round).
    let mut last: Vec<f64> = sim.points().positions().iter().map(|x| x[0]).collect();
    let mut moved = vec![0.0; last.len()];
    let mut half: Option<(Vec<f64>, f64)> = None;
    let (mut slip, mut history) = (0.0_f64, Vec::new());
    while sim.time() < end - 0.5 * s.dt {
        sim.step()?;
        let p = sim.points();
        for (k, (x, d)) in last.iter_mut().zip(&mut moved).enumerate() {
            let now = p.position(k)[0];
            *d += along(*x, now, period);
            *x = now;
            slip = slip.max(d.abs());
        }
        if half.is_none() && sim.time() >= 0.5 * end {
            half = Some((moved.clone(), mean_velocity(&sim)));
        }
        if sim.step_count() % 50 == 0 {
            history.push((sim.time(), mean_velocity(&sim)));
        }
    }
    let (at_half, uh) = half.unwrap_or((vec![0.0; moved.len()], 0.0));
    let creep = at_half
        .iter()
        .zip(&moved)
        .map(|(a, b)| (b - a).abs())
        .fold(0.0, f64::max);
    let p = sim.points();
    let plastic = (0..p.len()).map(|k| p.internal(k)[0]).fold(0.0, f64::max);
    let gas = (0..p.len())
        .filter(|&k| p.phase(k) == granmpm_constitutive::Phase::Gas)
        .count();
    Ok(Outcome {
        slip,
        creep,
        mean: (uh, mean_velocity(&sim)),
        plastic,
        history,
        gas,
    })
}

fn run(ctx: &mut Context) -> CaseResult {
    let mut out = CaseResult::default();
    let grids: &[usize] = if ctx.quick { &[20] } else { &[10, 20, FINEST] };
    let mut plot = Plot::new(
        "slope",
        "Drucker-Prager slope: mean velocity along the slope",
        "time t (s)",
        "mean velocity (m/s)",
    )
    .legend(Legend::UpperLeft);
    let (base, path) = match scenario("slope") {
        Ok(s) => s,
        Err(e) => {
            out.checks.push(stopped("slope", "scenario", &e));
            return out;
        }
    };
    let m = &base.materials[0];
    let dp = m.drucker_prager();
    let phi = dp.map_or(f64::NAN, |d| d.friction_angle);
    let psi = dp.and_then(|d| d.dilatancy_angle).unwrap_or(0.0);
    let (e, nu) = m
        .elastic()
        .map_or((f64::NAN, 0.0), |(e, nu)| (e, nu.unwrap_or(0.0)));
    let shear_modulus = e / (2.0 * (1.0 + nu));
    let (_, g) = slope_of(&base);
    let (sp, cp) = (phi.to_radians().sin(), psi.to_radians());
    let davis = sp * cp.cos() / (1.0 - sp * cp.sin());
    // The cone's own base friction in steady plane-strain shear with psi = 0
    // (derived in `about`).
    let model_friction = 3.0 * sp / (9.0 + 3.0 * sp * sp).sqrt();
    let mut excess = Vec::new();
    let specs: Vec<(usize, f64)> = grids
        .iter()
        .flat_map(|&n| [(n, phi - 5.0), (n, phi + 5.0)])
        .collect();
    for (n, theta) in &specs {
        ctx.progress(&format!("slope {theta} deg, H/{n}"));
    }
    let prepared: Vec<Scenario> = specs
        .iter()
        .map(|&(n, theta)| {
            let mut s = base.clone();
            incline(&mut s, g, theta);
            regrid(&mut s, n, 0.5);
            s
        })
        .collect();
    let results = super::parallel(&prepared, |s| simulate(s, &path));
    for ((&(n, theta), s), result) in specs.iter().zip(&prepared).zip(results) {
        let variant = format!("{theta} deg, H/{n}");
        // Flowing perfectly plastic material has no length scale: on the
        // finest grid its shear band is a cell thick (see `about`).
        let localised = theta > phi && n == FINEST;
        let o = match result.unwrap_or(Err(RunError::Worker)) {
            Ok(o) => o,
            Err(e) if localised => {
                out.checks.push(Check::gap(
                    &variant,
                    "run to 1 s (perfectly plastic flow localises next to the base)",
                    crate::Measured::Text(format!("stops: {}", e.summary())),
                    "runs to the end",
                    false,
                ));
                continue;
            }
            Err(e) => {
                out.checks.push(stopped(&variant, "run", &e));
                continue;
            }
        };
        let t = theta.to_radians();
        let end = s.end_time.unwrap_or(1.0);
        if theta < phi {
            let elastic =
                s.blocks[0].density * g * t.sin() * depth(s).powi(2) / (2.0 * shear_modulus);
            out.checks.push(Check::record(
                &variant,
                "slip in the loading transient (m); largest plastic strain",
                o.slip,
                2,
                &format!("{:.2}", o.plastic),
            ));
            out.checks.push(Check::at_most(
                Kind::Reference,
                &variant,
                "largest slip from 0.5 s to 1 s (m)",
                o.creep,
                elastic,
                2,
            ));
        } else {
            let a = (o.mean.1 - o.mean.0) / (0.5 * end);
            let mu_eff = (t.sin() - a / g) / t.cos();
            out.checks.push(Check::record(
                &variant,
                "mean acceleration (m/s2); gas points at the end",
                a,
                3,
                &format!("{} gas points", o.gas),
            ));
            let metric = "base friction mu_eff = (sin theta - a / g) / cos theta";
            let tolerance = if n >= 20 { 0.02 } else { 0.03 };
            out.checks.push(if localised {
                Check::gap(
                    &variant,
                    metric,
                    crate::Measured::Number {
                        value: mu_eff,
                        digits: 3,
                    },
                    &format!("{model_friction:.4} +- 2 % (the model's)"),
                    (mu_eff - model_friction).abs() <= 0.02 * model_friction,
                )
            } else {
                excess.push((n, mu_eff - model_friction));
                Check::within(
                    Kind::Reference,
                    &variant,
                    &format!("{metric}, the model's (Davis's Mohr-Coulomb: {davis:.3})"),
                    mu_eff,
                    model_friction,
                    tolerance * model_friction,
                    4,
                )
            });
        }
        if n == 20 {
            plot.push(Series::line(format!("{theta} deg, H/20"), o.history));
        }
    }
    if let [(n0, e0), (n1, e1)] = excess[..] {
        out.checks.push(Check::holds(
            Kind::Consistency,
            &format!("{} deg, H/{n0} -> H/{n1}", phi + 5.0),
            "excess of mu_eff over the model's on refinement",
            format!("{e0:.4} -> {e1:.4}"),
            "falls in magnitude",
            e1.abs() < e0.abs(),
        ));
    }
    out.plots.push(plot);
    out
}
