//! The constitutive models, used the way a downstream crate would: through
//! this crate alone.
//!
//! Tolerances: the 1D updates are one multiply-add per step, so results are
//! exact to a few ulps of the stress (1e-12 relative is generous); sums over
//! many steps accumulate at most one rounding per step.

use granmpm_constitutive::*;
use granmpm_math::Tensor;

fn kin1(l: f64, dt: f64, density: f64) -> Kinematics<1> {
    Kinematics {
        velocity_gradient: Tensor::new([[l]]),
        deformation_gradient: Tensor::new([[1.0]]),
        dt,
        density,
    }
}

fn table1() -> DensitySwitch {
    DensitySwitch::new(1400.0, LinearElastic::new(1.0e5, 0.0).unwrap()).unwrap()
}

#[test]
fn linear_elastic_1d_is_e_times_strain_increment() {
    let m = LinearElastic::new(1.0e5, 0.3).unwrap();
    let mut s = ConstitutiveModel::<1>::initial_state(&m, 1500.0);
    for _ in 0..100 {
        m.update(&kin1(-3.0, 2e-5, 1500.0), &mut s, &mut []);
    }
    // 100 increments of E * L * dt = 1e5 * -3 * 2e-5 = -6 Pa.
    assert!((s.stress[(0, 0)] + 600.0).abs() < 1e-10);
    assert_eq!(s.phase, Phase::Solid);
    // 1D wave speed ignores nu.
    assert_eq!(ConstitutiveModel::<1>::wave_speed(&m, 1000.0), 10.0);
}

#[test]
fn linear_elastic_3d_is_isotropic_hooke() {
    let (e, nu) = (2.0e6, 0.25);
    let m = LinearElastic::new(e, nu).unwrap();
    let (lambda, mu) = m.lame();
    assert!((lambda - e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))).abs() < 1e-6);
    assert!((mu - 8.0e5).abs() < 1e-6);
    // A symmetric velocity gradient: no spin, so sigma = lambda tr(eps) I + 2 mu eps.
    let l = Tensor::new([[1.0, 0.5, 0.0], [0.5, -2.0, 0.25], [0.0, 0.25, 0.5]]);
    let mut s = ConstitutiveModel::<3>::initial_state(&m, 1000.0);
    let k = Kinematics {
        velocity_gradient: l,
        deformation_gradient: Tensor::identity(),
        dt: 1e-3,
        density: 1000.0,
    };
    m.update(&k, &mut s, &mut []);
    let eps = l * 1e-3;
    for i in 0..3 {
        for j in 0..3 {
            let expect = if i == j { lambda * eps.trace() } else { 0.0 } + 2.0 * mu * eps[(i, j)];
            assert!((s.stress[(i, j)] - expect).abs() < 1e-12 * e, "({i},{j})");
        }
    }
    // The P-wave speed.
    let c = ConstitutiveModel::<3>::wave_speed(&m, 1000.0);
    assert!((c * c * 1000.0 - (lambda + 2.0 * mu)).abs() < 1e-6);
}

#[test]
fn jaumann_rate_rotates_stress_without_changing_its_invariants() {
    // A pure spin rotates an existing stress: its trace is unchanged to first order.
    let m = LinearElastic::new(1.0e6, 0.2).unwrap();
    let mut s = MaterialState {
        stress: Tensor::new([[100.0, 0.0], [0.0, -50.0]]),
        stress_zz: 30.0,
        phase: Phase::Solid,
    };
    let spin = Tensor::new([[0.0, -1.0], [1.0, 0.0]]);
    let k = Kinematics {
        velocity_gradient: spin,
        deformation_gradient: Tensor::identity(),
        dt: 1e-4,
        density: 1.0,
    };
    m.update(&k, &mut s, &mut []);
    assert!((s.stress.trace() - 50.0).abs() < 1e-12);
    // The in-plane spin leaves the out-of-plane stress alone.
    assert_eq!(s.stress_zz, 30.0);
    // Shear appears: (W s - s W)_01 = w01 s11 - s00 w01 with w01 = -1e-4.
    assert!((s.stress[(0, 1)] - (-1e-4 * -50.0 - 100.0 * -1e-4)).abs() < 1e-12);
}

#[test]
fn stress_free_is_always_gas_with_zero_stress() {
    let mut s = MaterialState {
        stress: Tensor::new([[7.0]]),
        stress_zz: 0.0,
        phase: Phase::Solid,
    };
    StressFree.update(&kin1(5.0, 1e-3, 2000.0), &mut s, &mut []);
    assert_eq!(s, MaterialState::unstressed(Phase::Gas));
    assert_eq!(ConstitutiveModel::<1>::wave_speed(&StressFree, 1.0), 0.0);
    assert_eq!(ConstitutiveModel::<1>::critical_density(&StressFree), None);
}

#[test]
fn density_switch_phases_and_restart_from_zero() {
    let m = table1();
    assert_eq!(ConstitutiveModel::<1>::critical_density(&m), Some(1400.0));
    assert_eq!(
        ConstitutiveModel::<1>::initial_state(&m, 1300.0).phase,
        Phase::Gas
    );
    assert_eq!(
        ConstitutiveModel::<1>::initial_state(&m, 1400.0).phase,
        Phase::Solid,
        "rho = rho_c is solid"
    );
    let mut s = ConstitutiveModel::<1>::initial_state(&m, 1500.0);
    m.update(&kin1(10.0, 2e-5, 1450.0), &mut s, &mut []);
    assert!(
        (s.stress[(0, 0)] - 20.0).abs() < 1e-12,
        "solid carries tension by default"
    );
    m.update(&kin1(10.0, 2e-5, 1399.9), &mut s, &mut []);
    assert_eq!((s.phase, s.stress[(0, 0)]), (Phase::Gas, 0.0));
    // Back above rho_c under compression: starts from zero stress.
    m.update(&kin1(-5.0, 2e-5, 1400.5), &mut s, &mut []);
    assert_eq!(s.phase, Phase::Solid);
    assert!((s.stress[(0, 0)] + 10.0).abs() < 1e-12);
}

#[test]
fn no_tension_option_zeroes_tensile_trial_stress() {
    let m = table1().with_no_tension(true);
    assert!(m.no_tension());
    let mut s = ConstitutiveModel::<1>::initial_state(&m, 1500.0);
    m.update(&kin1(10.0, 2e-5, 1450.0), &mut s, &mut []);
    assert_eq!((s.phase, s.stress[(0, 0)]), (Phase::Solid, 0.0));
    m.update(&kin1(-10.0, 2e-5, 1460.0), &mut s, &mut []);
    assert!(
        (s.stress[(0, 0)] + 20.0).abs() < 1e-12,
        "compression is kept"
    );
}

#[test]
fn bad_parameters_are_typed_errors() {
    assert_eq!(
        LinearElastic::new(0.0, 0.0),
        Err(ModelError::NotPositive {
            parameter: "youngs_modulus",
            value: 0.0
        })
    );
    assert!(matches!(
        LinearElastic::new(f64::INFINITY, 0.0),
        Err(ModelError::NotFinite {
            parameter: "youngs_modulus",
            ..
        })
    ));
    assert_eq!(
        LinearElastic::new(1.0, 0.5),
        Err(ModelError::PoissonRatio(0.5))
    );
    assert!(matches!(
        LinearElastic::new(1.0, f64::NAN),
        Err(ModelError::NotFinite { .. })
    ));
    let solid = LinearElastic::new(1.0, 0.0).unwrap();
    assert_eq!(
        DensitySwitch::new(-1.0, solid),
        Err(ModelError::NotPositive {
            parameter: "critical_density",
            value: -1.0
        })
    );
    assert!(matches!(
        DensitySwitch::new(f64::NAN, solid),
        Err(ModelError::NotFinite { .. })
    ));
}

/// Values that are finite and positive but physically meaningless (a
/// subnormal modulus, which gave NaN energies; 1e300 Pa, whose energies
/// overflowed) are refused by name with the range, and the message writes
/// the number as a person would (`5e-324`, not 324 digits).
#[test]
fn parameters_beyond_a_physical_range_are_refused_by_name() {
    for (value, shown) in [(5e-324, "5e-324"), (1e-310, "1e-310"), (1e300, "1e300")] {
        let err = LinearElastic::new(value, 0.0).unwrap_err();
        assert!(
            matches!(
                err,
                ModelError::OutOfRange {
                    parameter: "youngs_modulus",
                    ..
                }
            ),
            "{err:?}"
        );
        let text = err.to_string();
        assert!(
            text.contains(shown) && text.contains("1e-100") && text.len() < 120,
            "{text}"
        );
        let solid = LinearElastic::new(1e6, 0.3).unwrap();
        let err = DensitySwitch::new(value, solid).unwrap_err();
        assert!(err.to_string().starts_with("critical_density"), "{err}");
        let err = DruckerPrager::new(solid, 30.0, 0.0, value).unwrap_err();
        assert!(err.to_string().starts_with("cohesion"), "{err}");
    }
    // The edges of the range are accepted; zero cohesion too.
    assert!(LinearElastic::new(1e-100, 0.0).is_ok() && LinearElastic::new(1e100, 0.0).is_ok());
    let solid = LinearElastic::new(1e6, 0.3).unwrap();
    assert!(DruckerPrager::new(solid, 30.0, 0.0, 0.0).is_ok());
    // A negative number in a message is as short.
    let text = LinearElastic::new(-1e-300, 0.0).unwrap_err().to_string();
    assert!(text.ends_with("got -1e-300"), "{text}");
}

#[test]
fn material_model_serde_checks_parameters() {
    let m: MaterialModel = serde_json::from_str(
        r#"{"density-switch":{"critical_density":1400.0,"solid":{"linear-elastic":{"youngs_modulus":1e5}}}}"#,
    )
    .unwrap();
    assert_eq!(m, MaterialModel::from(table1()));
    let back: MaterialModel = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    assert_eq!(back, m);
    let err = serde_json::from_str::<MaterialModel>(
        r#"{"solid":{"linear-elastic":{"youngs_modulus":-3}}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("youngs_modulus must be > 0"), "{err}");
    let err = serde_json::from_str::<MaterialModel>(
        r#"{"solid":{"linear-elastic":{"youngs_modulus":3,"E":1}}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("unknown field"), "{err}");
}

/// A model written downstream, against the trait alone.
struct Viscous(f64);

impl ConstitutiveModel<1> for Viscous {
    fn initial_state(&self, _: f64) -> MaterialState<1> {
        MaterialState::default()
    }
    fn update(&self, k: &Kinematics<1>, s: &mut MaterialState<1>, _: &mut [f64]) {
        s.stress = k.velocity_gradient * self.0;
    }
    fn wave_speed(&self, _: f64) -> f64 {
        0.0
    }
}

#[test]
fn a_downstream_model_fits_the_density_switch() {
    let m = DensitySwitch::new(1000.0, Viscous(2.0)).unwrap();
    let mut s = m.initial_state(1200.0);
    m.update(&kin1(3.0, 1e-3, 1200.0), &mut s, &mut []);
    assert_eq!(s.stress[(0, 0)], 6.0);
    m.update(&kin1(3.0, 1e-3, 900.0), &mut s, &mut []);
    assert_eq!(s.stress[(0, 0)], 0.0);
}

/// A downstream model with more internal variables than any built-in one:
/// the steps it took as a solid, the time, the summed strain increment and
/// the largest stress it carried.
struct Tally(f64);

impl ConstitutiveModel<1> for Tally {
    fn initial_state(&self, _: f64) -> MaterialState<1> {
        MaterialState::default()
    }
    fn update(&self, k: &Kinematics<1>, s: &mut MaterialState<1>, internal: &mut [f64]) {
        let strain = k.velocity_gradient[(0, 0)] * k.dt;
        s.stress[(0, 0)] += self.0 * strain;
        internal[0] += 1.0;
        internal[1] += k.dt;
        internal[2] += strain;
        internal[3] = internal[3].max(s.stress[(0, 0)].abs());
    }
    fn wave_speed(&self, _: f64) -> f64 {
        0.0
    }
    fn internal_variables(&self) -> &'static [&'static str] {
        &["steps", "time", "strain", "peak_stress"]
    }
}

/// The switch passes the solid's internal variables through, as many as it
/// names, and keeps them while the point is a gas (the default release).
#[test]
fn a_model_keeps_as_many_internal_variables_as_it_names() {
    let m = DensitySwitch::new(1000.0, Tally(10.0)).unwrap();
    assert_eq!(ConstitutiveModel::<1>::internal_variables(&m).len(), 4);
    let mut s = m.initial_state(1200.0);
    let mut internal = [0.0; 4];
    for _ in 0..3 {
        m.update(&kin1(2.0, 0.5, 1200.0), &mut s, &mut internal);
    }
    // Three steps of dt 0.5 and strain 1: stress 10 per step.
    assert_eq!(internal, [3.0, 1.5, 3.0, 30.0]);
    m.update(&kin1(2.0, 0.5, 900.0), &mut s, &mut internal);
    assert_eq!((s.phase, s.stress[(0, 0)]), (Phase::Gas, 0.0));
    assert_eq!(internal, [3.0, 1.5, 3.0, 30.0]);
}

/// Neo-Hookean in 1D is lambda ln F / F + mu (F - 1/F); it agrees with
/// linear elasticity to first order in the strain (E = lambda + 2 mu at
/// nu = 0 in 1D) and is frame-indifferent in 2D (a rotation gives no stress).
#[test]
fn neo_hookean_closed_forms() {
    let m = NeoHookean::new(1.0e7, 0.25).unwrap();
    let (lambda, mu) = m.lame();
    for f in [0.8, 0.95, 1.0, 1.05, 1.3] {
        let s = m.stress(&Tensor::new([[f]]))[(0, 0)];
        let expect = lambda * f64::ln(f) / f + mu * (f - 1.0 / f);
        assert!((s - expect).abs() <= 1e-12 * 1.0e7, "F = {f}");
    }
    let nu0 = NeoHookean::new(1.0e7, 0.0).unwrap();
    let eps = 1e-6;
    let s = nu0.stress(&Tensor::new([[1.0 + eps]]))[(0, 0)];
    // sigma = E eps + O(eps^2): the relative difference is of order eps.
    assert!((s / (1.0e7 * eps) - 1.0).abs() < 1e-5);
    let (c, s_) = (0.6f64, 0.8f64);
    let rotation = Tensor::new([[c, -s_], [s_, c]]);
    let sr = m.stress(&rotation);
    assert!(sr.0.iter().flatten().all(|x| x.abs() < 1e-6), "{sr:?}");
    let k = Kinematics {
        velocity_gradient: Tensor::zeros(),
        deformation_gradient: Tensor::new([[1.1]]),
        dt: 1e-3,
        density: 1.0,
    };
    let mut st = ConstitutiveModel::<1>::initial_state(&nu0, 1.0);
    nu0.update(&k, &mut st, &mut []);
    assert_eq!(st.stress, nu0.stress(&Tensor::new([[1.1]])));
    assert!((ConstitutiveModel::<1>::wave_speed(&nu0, 1000.0) - 100.0).abs() < 1e-12);
    let json = serde_json::to_string(&MaterialModel::from(nu0)).unwrap();
    assert_eq!(
        serde_json::from_str::<MaterialModel>(&json).unwrap(),
        MaterialModel::from(nu0)
    );
}

/// Embed a 2D tensor in 3D with `t_zz = zz` (plane strain: no out-of-plane shear).
fn embed(t: &Tensor<2>, zz: f64) -> Tensor<3> {
    let mut e = Tensor::<3>::zeros();
    for i in 0..2 {
        for j in 0..2 {
            e[(i, j)] = t[(i, j)];
        }
    }
    e[(2, 2)] = zz;
    e
}

/// Plane strain is 3D with no out-of-plane motion: the 2D models, given the
/// in-plane kinematics, carry the same stress as the 3D models given the
/// embedded kinematics (`L_zz = 0`, `F_zz = 1`), out-of-plane component
/// included. Tolerance 1e-12 of the stress scale: the 2D and 3D updates
/// differ only in the order of a few roundings.
#[test]
fn plane_strain_is_3d_without_out_of_plane_motion() {
    let l2 = Tensor::new([[0.3, -0.7], [0.4, -0.2]]);
    let f2 = Tensor::new([[1.1, 0.05], [-0.2, 0.95]]);
    let linear = LinearElastic::new(2.0e6, 0.3).unwrap();
    let neo = NeoHookean::new(2.0e6, 0.3).unwrap();
    let models: [MaterialModel; 3] = [
        linear.into(),
        neo.into(),
        DensitySwitch::new(900.0, linear).unwrap().into(),
    ];
    for model in models {
        let mut s2: MaterialState<2> = model.initial_state(1000.0);
        let mut s3: MaterialState<3> = model.initial_state(1000.0);
        for step in 0..50 {
            let k2 = Kinematics {
                velocity_gradient: l2,
                deformation_gradient: f2,
                dt: 1e-3,
                density: 1000.0,
            };
            let k3 = Kinematics {
                velocity_gradient: embed(&l2, 0.0),
                deformation_gradient: embed(&f2, 1.0),
                dt: k2.dt,
                density: k2.density,
            };
            model.update(&k2, &mut s2, &mut []);
            model.update(&k3, &mut s3, &mut []);
            let want = embed(&s2.stress, s2.stress_zz);
            let scale = s3
                .stress
                .0
                .iter()
                .flatten()
                .fold(1.0_f64, |m, x| m.max(x.abs()));
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (s3.stress[(i, j)] - want[(i, j)]).abs() <= 1e-12 * scale,
                        "{model:?} step {step} ({i},{j}): 3D {} 2D {}",
                        s3.stress[(i, j)],
                        want[(i, j)]
                    );
                }
            }
            assert!((s2.pressure() - s3.pressure()).abs() <= 1e-12 * scale);
        }
        assert_ne!(
            s2.stress_zz, 0.0,
            "{model:?}: nu > 0 loads the out-of-plane axis"
        );
    }
}

/// In plane strain under uniaxial compression `L = diag(-r, 0)` the
/// lateral and the out-of-plane stresses are both `lambda tr(d_eps)`, and
/// the pressure counts `sigma_zz`; the no-tension cut-off uses that pressure.
#[test]
fn plane_strain_uniaxial_compression_loads_sigma_zz() {
    let m = LinearElastic::new(1.0e6, 0.25).unwrap();
    let (lambda, mu) = m.lame();
    let mut s: MaterialState<2> = m.initial_state(1000.0);
    let k = Kinematics {
        velocity_gradient: Tensor::new([[-1.0, 0.0], [0.0, 0.0]]),
        deformation_gradient: Tensor::identity(),
        dt: 1e-3,
        density: 1000.0,
    };
    m.update(&k, &mut s, &mut []);
    assert!((s.stress[(0, 0)] + (lambda + 2.0 * mu) * 1e-3).abs() < 1e-9);
    assert!((s.stress[(1, 1)] + lambda * 1e-3).abs() < 1e-9);
    assert_eq!(s.stress_zz, s.stress[(1, 1)]);
    let p = (lambda + 2.0 * mu + 2.0 * lambda) * 1e-3 / 3.0;
    assert!((s.pressure() - p).abs() < 1e-9);
    // With the no-tension cut-off, the compressed point keeps its stress; a
    // stretch that turns the pressure negative zeroes it, sigma_zz included.
    let cut = DensitySwitch::new(900.0, m).unwrap().with_no_tension(true);
    let mut t: MaterialState<2> = cut.initial_state(1000.0);
    cut.update(&k, &mut t, &mut []);
    assert_eq!(t.stress, s.stress);
    assert_eq!(t.stress_zz, s.stress_zz);
    let stretch = Kinematics {
        velocity_gradient: Tensor::new([[2.0, 0.0], [0.0, 0.0]]),
        ..k
    };
    cut.update(&stretch, &mut t, &mut []);
    assert_eq!(t, MaterialState::unstressed(Phase::Solid));
}
