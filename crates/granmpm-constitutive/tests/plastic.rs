//! The plastic models at a single material point, driven through this crate
//! alone: mu(I) under steady simple shear, Drucker-Prager on random strain
//! paths and in plane-strain compression.

use granmpm_constitutive::*;
use granmpm_math::Tensor;
use proptest::prelude::*;

fn kin<const D: usize>(l: Tensor<D>, dt: f64) -> Kinematics<D> {
    Kinematics {
        velocity_gradient: l,
        deformation_gradient: Tensor::identity(),
        dt,
        density: 1500.0,
    }
}

/// A point under isotropic pressure `p` (the full stress `-p I`).
fn pressed<const D: usize>(p: f64) -> MaterialState<D> {
    let mut s = MaterialState::unstressed(Phase::Solid);
    s.stress = Tensor::identity() * -p;
    if D == 2 {
        s.stress_zz = -p;
    }
    s
}

fn beads() -> MuI {
    MuI::glass_beads(LinearElastic::new(1.0e7, 0.3).unwrap(), 1.0e-3).unwrap()
}

/// Steady simple shear `v_x = gamma_dot y` at pressure `p`: the stress
/// settles where the plastic shear rate is the imposed one and `tau / p =
/// mu(I)`, `I = gamma_dot d / sqrt(p / rho_s)`. The return is implicit, so
/// the steady state is exact at any `dt` but for the Jaumann spin, which
/// turns the deviator by an angle `theta ~ tau / G ~ 1e-4` from the
/// stretching: the plastic rate is `gamma_dot cos(theta)`, an error of order
/// `theta^2 ~ 1e-8` in `I`. Hence 1e-6 on `tau / p`.
fn steady_shear<const D: usize>(model: &MuI, inertial: f64) {
    let p = 1000.0;
    let rate = inertial * (p / model.grain_density()).sqrt() / model.grain_diameter();
    let mut l = Tensor::<D>::zeros();
    l[(0, 1)] = rate;
    let mut s = pressed::<D>(p);
    let dt = 1e-6 / inertial;
    let mut last = f64::NAN;
    let mut internal = [0.0; 2];
    for _ in 0..20_000 {
        model.update(&kin(l, dt), &mut s, &mut internal);
        let ratio = s.shear_stress() / s.pressure();
        if (ratio - last).abs() < 1e-14 {
            break;
        }
        last = ratio;
    }
    let ratio = s.shear_stress() / s.pressure();
    let expect = model.mu(inertial);
    assert!(
        (ratio - expect).abs() < 1e-6,
        "{D}D I = {inertial}: tau/p = {ratio}, mu(I) = {expect}"
    );
    // The pressure is kept: simple shear is isochoric and the spin traceless.
    assert!((s.pressure() - p).abs() < 1e-9 * p);
    // The inertial number the model reports is the imposed one (to theta^2).
    assert!(
        (internal[0] / inertial - 1.0).abs() < 1e-6,
        "{}",
        internal[0]
    );
}

#[test]
fn mu_i_steady_simple_shear_follows_mu_of_i() {
    let m = beads();
    for inertial in [1e-3, 1e-2, 0.1, 0.5, 2.0] {
        steady_shear::<2>(&m, inertial);
        steady_shear::<3>(&m, inertial);
    }
    // mu(I) runs from mu_s to mu_2, mu(I0) halfway.
    let (mu_s, mu_2, i0) = m.friction();
    assert!((m.mu(i0) - 0.5 * (mu_s + mu_2)).abs() < 1e-15);
    assert_eq!(m.mu(0.0), mu_s);
}

#[test]
fn mu_i_is_elastic_below_mu_s_and_free_in_tension() {
    let m = beads();
    // A small shear at 1 kPa stays elastic: tau = G gamma, far below mu_s p.
    let mut s = pressed::<2>(1000.0);
    let mut l = Tensor::<2>::zeros();
    l[(0, 1)] = 1.0;
    let mut internal = [0.0; 2];
    m.update(&kin(l, 1e-6), &mut s, &mut internal);
    let (_, g) = m.elastic().lame();
    assert!((s.stress[(0, 1)] - g * 1e-6).abs() < 1e-9 * g * 1e-6);
    assert_eq!(internal, [0.0, 0.0]);
    // A trial stress in tension: the grains part, zero stress.
    let mut s = pressed::<3>(-10.0);
    m.update(&kin(Tensor::zeros(), 1e-6), &mut s, &mut internal);
    assert_eq!(s.stress, Tensor::zeros());
    assert_eq!(s.phase, Phase::Solid);
}

#[test]
fn the_switch_keeps_the_plastic_strain_through_the_gas() {
    let m = DensitySwitch::new(1400.0, SolidModel::from(beads())).unwrap();
    let mut s = pressed::<2>(1000.0);
    let mut l = Tensor::<2>::zeros();
    l[(0, 1)] = 100.0;
    let mut internal = [0.0; 2];
    for _ in 0..100 {
        m.update(&kin(l, 1e-5), &mut s, &mut internal);
    }
    let plastic = internal[1];
    assert!(plastic > 0.0 && internal[0] > 0.0);
    let gas = Kinematics {
        density: 1300.0,
        ..kin(l, 1e-5)
    };
    m.update(&gas, &mut s, &mut internal);
    assert_eq!(s.phase, Phase::Gas);
    assert_eq!((s.stress, s.stress_zz), (Tensor::zeros(), 0.0));
    // The inertial number is a rate: zero in the gas; the plastic strain stays.
    assert_eq!(internal, [0.0, plastic]);
    assert_eq!(
        ConstitutiveModel::<2>::internal_variables(&m),
        ["inertial_number", "plastic_strain"]
    );
}

fn sand(phi: f64, psi: f64, c: f64) -> DruckerPrager {
    DruckerPrager::new(LinearElastic::new(1.0e7, 0.3).unwrap(), phi, psi, c).unwrap()
}

/// `sigma : C^-1 : x` for the isotropic compliance
/// `C^-1 x = ((1 + nu) x - nu tr(x) I) / E`.
fn compliance_product(e: f64, nu: f64, sigma: &Tensor<3>, x: &Tensor<3>) -> f64 {
    let cx = (*x * (1.0 + nu) - Tensor::identity() * (nu * x.trace())) * (1.0 / e);
    sigma.double_dot(&cx)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Along a random path of velocity gradients, the Drucker-Prager stress
    /// after every step lies on or inside the cone (to round-off: 1e-10 of
    /// the stress scale), never below the tension cut-off, and the plastic
    /// dissipation `sigma : C^-1 : (sigma_tr - sigma)` of every step is never
    /// negative (to round-off of the same scale squared over E).
    #[test]
    fn drucker_prager_stays_in_the_cone_and_dissipates(
        phi in 5.0..50.0f64,
        psi_share in 0.0..=1.0f64,
        c in prop_oneof![Just(0.0), 0.0..2000.0f64],
        path in proptest::collection::vec(proptest::array::uniform9(-1.0..1.0f64), 1..40),
    ) {
        let m = sand(phi, phi * psi_share, c);
        let (e, nu) = (m.elastic().youngs_modulus(), m.elastic().poisson_ratio());
        let mut s = pressed::<3>(5000.0);
        let mut plastic = [0.0];
        for g in path {
            let l = Tensor::new([[g[0], g[1], g[2]], [g[3], g[4], g[5]], [g[6], g[7], g[8]]]);
            let dt = 1e-4;
            let before = full_stress(&s);
            let mut trial = s;
            m.elastic().update(&kin(l, dt), &mut trial, &mut []);
            let before_plastic = plastic[0];
            m.update(&kin(l, dt), &mut s, &mut plastic);
            let after = full_stress(&s);
            let scale = 1.0 + before.double_dot(&before).sqrt() + full_stress(&trial).double_dot(&full_stress(&trial)).sqrt();
            prop_assert!(m.yield_function(&after) <= 1e-10 * scale, "f = {}", m.yield_function(&after));
            prop_assert!(s.pressure() >= -m.tensile_strength() - 1e-10 * scale);
            let dissipation = compliance_product(e, nu, &after, &(full_stress(&trial) - after));
            prop_assert!(dissipation >= -1e-10 * scale * scale / e, "dissipation {dissipation}");
            prop_assert!(plastic[0] >= before_plastic);
        }
    }
}

/// Plane-strain compression at constant lateral stress (`sigma_xx = -p0`,
/// `eps_zz = 0`), axial strain rate imposed: with `psi = phi` the plane-strain
/// matched cone reaches the Mohr-Coulomb limit `sigma_yy / sigma_xx = (1 +
/// sin phi) / (1 - sin phi)`. The lateral rate is found each step by
/// bisection to 1e-13 of `p0`; the stress approaches the limit exponentially
/// in the axial strain, and after 5 % of it the ratio is within 1e-9.
#[test]
fn drucker_prager_reaches_the_mohr_coulomb_ratio_in_plane_strain() {
    for phi in [20.0_f64, 30.0, 40.0] {
        let m = sand(phi, phi, 0.0);
        let p0 = 1.0e4;
        let mut s = pressed::<2>(p0);
        let dt = 1e-4;
        let axial = -1.0; // eps_yy rate (compression)
        for _ in 0..500 {
            let at = |lxx: f64| {
                let mut trial = s;
                m.update(
                    &kin(Tensor::new([[lxx, 0.0], [0.0, axial]]), dt),
                    &mut trial,
                    &mut [0.0],
                );
                trial
            };
            let (mut lo, mut hi) = (-20.0, 20.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if at(mid).stress[(0, 0)] > -p0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
                if hi - lo < 1e-15 {
                    break;
                }
            }
            s = at(0.5 * (lo + hi));
            assert!((s.stress[(0, 0)] + p0).abs() < 1e-9 * p0);
        }
        let sin = phi.to_radians().sin();
        let ratio = s.stress[(1, 1)] / s.stress[(0, 0)];
        let expect = (1.0 + sin) / (1.0 - sin);
        assert!(
            (ratio / expect - 1.0).abs() < 1e-9,
            "phi = {phi}: ratio {ratio}, Mohr-Coulomb {expect}"
        );
    }
}

#[test]
fn drucker_prager_returns_to_the_apex_in_tension() {
    // Cohesionless: a trial stress in tension has nothing to carry it.
    let m = sand(30.0, 0.0, 0.0);
    let mut s = pressed::<3>(-100.0);
    m.update(&kin(Tensor::zeros(), 1e-4), &mut s, &mut [0.0]);
    assert_eq!(s.stress, Tensor::zeros());
    // With cohesion the pressure stops at the tensile strength.
    let m = sand(30.0, 10.0, 1000.0)
        .with_tensile_strength(200.0)
        .unwrap();
    let mut s = pressed::<2>(-5000.0);
    m.update(&kin(Tensor::zeros(), 1e-4), &mut s, &mut [0.0]);
    assert!((s.pressure() + 200.0).abs() < 1e-9);
    assert!(m.yield_function(&full_stress(&s)) <= 1e-9);
}

#[test]
fn plastic_models_check_their_parameters() {
    let e = LinearElastic::new(1.0e7, 0.3).unwrap();
    let err = |r: Result<DruckerPrager, ModelError>| r.unwrap_err().to_string();
    assert!(err(DruckerPrager::new(e, 95.0, 0.0, 0.0)).contains("friction_angle must lie in"));
    assert!(err(DruckerPrager::new(e, 30.0, 31.0, 0.0)).contains("dilatancy_angle"));
    assert!(err(DruckerPrager::new(e, 30.0, 0.0, -1.0)).contains("cohesion"));
    assert!(err(DruckerPrager::new(e, 0.0, 0.0, 0.0)).contains("no strength"));
    assert!(err(sand(30.0, 0.0, 10.0).with_tensile_strength(1e9)).contains("tensile_strength"));
    let mu = |r: Result<MuI, ModelError>| r.unwrap_err().to_string();
    assert!(mu(MuI::new(e, 0.5, 0.4, 0.3, 1e-3, 2450.0)).contains("mu_2"));
    assert!(mu(MuI::new(e, 0.3, 0.6, 0.3, 0.0, 2450.0)).contains("grain_diameter must be > 0"));
    assert!(mu(MuI::new(e, 0.3, 0.6, f64::NAN, 1e-3, 2450.0)).contains("i0 must be finite"));
    // Serialised and read back, checked on the way in.
    let model = MaterialModel::DensitySwitch(
        DensitySwitch::new(1400.0, SolidModel::from(sand(30.0, 5.0, 10.0))).unwrap(),
    );
    let text = serde_json::to_string(&model).unwrap();
    let back: MaterialModel = serde_json::from_str(&text).unwrap();
    assert_eq!(back, model);
    let bad = text.replace("\"friction_angle\":30.0", "\"friction_angle\":-3.0");
    assert!(serde_json::from_str::<MaterialModel>(&bad)
        .unwrap_err()
        .to_string()
        .contains("friction_angle"));
    // Neither is defined in 1D, where the lateral stresses are not kept.
    assert!(!ConstitutiveModel::<1>::supports_dimension(&beads()));
    assert!(ConstitutiveModel::<2>::supports_dimension(&sand(
        30.0, 0.0, 0.0
    )));
}
