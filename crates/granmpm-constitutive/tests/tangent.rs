//! The consistent tangents `d sigma / d H` against central differences of
//! the models' own updates, in 1D, 2D and 3D.

use granmpm_constitutive::*;
use granmpm_math::Tensor;

/// A step of a point that was already deformed (`F_n`), with an increment
/// `H` of about 1e-2, non-symmetric (stretch and spin).
fn step<const D: usize>(scale: f64) -> (Kinematics<D>, Tensor<D>) {
    let mut h = Tensor::<D>::zeros();
    let mut f_n = Tensor::<D>::identity();
    for a in 0..D {
        for b in 0..D {
            h[(a, b)] = scale * (0.7 * a as f64 - 0.4 * b as f64 + 0.3 * ((a + 2 * b) % 3) as f64);
            f_n[(a, b)] += 0.05 * (a as f64 + 1.0) - 0.03 * b as f64;
        }
    }
    let dt = 1e-3;
    let a = Tensor::identity() + h;
    let f = a * f_n;
    let k = Kinematics {
        velocity_gradient: h * (1.0 / dt),
        deformation_gradient: f,
        dt,
        density: 1500.0 / f.determinant(),
    };
    (k, f_n)
}

/// The largest difference between two tangents, over the largest entry.
fn relative_gap<const D: usize>(x: &StressTangent<D>, y: &StressTangent<D>) -> f64 {
    let (mut gap, mut size) = (0.0_f64, 0.0_f64);
    for a in 0..D {
        for b in 0..D {
            for c in 0..D {
                for d in 0..D {
                    gap = gap.max((x.get(a, b, c, d) - y.get(a, b, c, d)).abs());
                    size = size.max(x.get(a, b, c, d).abs());
                }
            }
        }
    }
    gap / size
}

/// A state carrying stress (so the Jaumann terms count), as the rate model
/// would hold it before the step.
fn stressed<const D: usize>() -> MaterialState<D> {
    let mut s = MaterialState::unstressed(Phase::Solid);
    for a in 0..D {
        for b in 0..D {
            s.stress[(a, b)] = -2.0e4 + 1.0e4 * (a + b) as f64;
        }
    }
    s
}

fn check_exact<const D: usize, M: ConstitutiveModel<D>>(model: &M) {
    let (k, _) = step::<D>(1e-2);
    let before = stressed::<D>();
    let exact = model.tangent(&k, &before, &[]);
    let fd = StressTangent::central_difference(model, &k, &before, &[]);
    // Central differences with eps = 1e-7 on stresses of order E * 1e-2:
    // truncation eps^2 E ~ 1e-14 E and round-off 1e-16 |sigma| / eps ~ 1e-11
    // E; 1e-7 of the largest entry leaves room and still fails on any wrong
    // term (each is of order mu or |sigma| >= 1e-4 E).
    let gap = relative_gap(&exact, &fd);
    assert!(
        gap < 1e-7,
        "{D}D: exact and central tangents differ by {gap:e}"
    );
    assert!(exact.is_finite());
}

#[test]
fn linear_elastic_tangent_is_its_update_derivative() {
    let m = LinearElastic::new(1.0e7, 0.3).unwrap();
    check_exact::<1, _>(&m);
    check_exact::<2, _>(&m);
    check_exact::<3, _>(&m);
}

#[test]
fn neo_hookean_tangent_is_its_update_derivative() {
    let m = NeoHookean::new(1.0e7, 0.3).unwrap();
    check_exact::<1, _>(&m);
    check_exact::<2, _>(&m);
    check_exact::<3, _>(&m);
    // nu = 0 (the large-deformation column's material).
    let m = NeoHookean::new(1.0e4, 0.0).unwrap();
    check_exact::<2, _>(&m);
}

#[test]
fn density_switch_is_zero_as_a_gas_and_the_solid_above() {
    let solid = NeoHookean::new(1.0e7, 0.3).unwrap();
    let model = DensitySwitch::new(1400.0, solid).unwrap();
    let (k, _) = step::<2>(1e-2);
    let k = Kinematics {
        density: 1500.0,
        ..k
    };
    let before = stressed::<2>();
    assert_eq!(
        model.tangent(&k, &before, &[]),
        solid.tangent(&k, &before, &[])
    );
    let gas = Kinematics {
        density: 1300.0,
        ..k
    };
    assert_eq!(model.tangent(&gas, &before, &[]), StressTangent::zeros());
    assert_eq!(
        <StressFree as ConstitutiveModel<2>>::tangent(&StressFree, &k, &before, &[]),
        StressTangent::zeros()
    );
}

/// Inside the Drucker-Prager cone the update is the elastic trial stress, so
/// the default (central-difference) tangent is the linear-elastic one.
#[test]
fn drucker_prager_inside_the_cone_is_elastic() {
    let elastic = LinearElastic::new(1.0e7, 0.3).unwrap();
    let dp = DruckerPrager::new(elastic, 30.0, 0.0, 0.0).unwrap();
    let (k, _) = step::<3>(1e-6);
    // Under a pressure of 1 MPa a strain of 1e-6 stays well inside the cone.
    let mut before = MaterialState::<3>::unstressed(Phase::Solid);
    before.stress = Tensor::identity() * -1.0e6;
    let gap = relative_gap(
        &elastic.tangent(&k, &before, &[]),
        &dp.tangent(&k, &before, &[0.0]),
    );
    assert!(gap < 1e-6, "gap {gap:e}");
}
