//! The design models of `lpvev_lpv::model`: each factorisation reproduces
//! the model at every stiffness of its uncertainty range, and the plants
//! assembled from them are the models at the polytope's vertices.

use faer::Mat;
use lpvev_lpv::model::{
    BicycleParams, DesignData, DetectorModel, DifferentialSteeringParams, PathFollowingParams,
};

fn max_abs(m: &Mat<f64>) -> f64 {
    let mut v: f64 = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v = v.max(m[(i, j)].abs());
        }
    }
    v
}

fn steering() -> DifferentialSteeringParams {
    DifferentialSteeringParams {
        iz: 2000.0,
        lf: 1.2,
        lr: 1.4,
        b_eff: 15.0,
        kappa1: 0.07 / 3.0,
        kappa2: 0.04,
        aligning_sign: -1.0,
        cf: 80_000.0,
        cr: 90_000.0,
        uncertainty: 0.4,
    }
}

#[test]
fn differential_steering_factorisation_is_exact() {
    let m = steering();
    let h = DifferentialSteeringParams::h();
    for vx in [20.0, 27.0, 40.0] {
        let (a0, b0) = m.matrices(vx, m.cf, m.cr);
        for lambda in [-1.0, -0.3, 0.5, 1.0] {
            let s = 1.0 + m.uncertainty * lambda;
            let (a, b) = m.matrices(vx, m.cf * s, m.cr * s);
            let fact = &a0 + faer::Scale(lambda) * (&h * m.e1(vx));
            assert!(
                max_abs(&(&a - &fact)) < 1e-9 * max_abs(&a),
                "vx {vx} λ {lambda}"
            );
            assert!(max_abs(&(&b - &b0)) == 0.0, "B carries no uncertainty");
        }
    }
    let plant = m.design_plant(20.0, 40.0).unwrap();
    let eta = plant.map().weights(&[27.0]).unwrap();
    let (a, _) = m.matrices(27.0, m.cf, m.cr);
    assert!(max_abs(&(plant.a_at(&eta, 0.0) - &a)) < 1e-9 * max_abs(&a));
}

#[test]
fn path_following_factorisation_is_exact_at_any_speed() {
    let m = PathFollowingParams {
        bicycle: BicycleParams::passenger_car(),
        uncertainty: 0.3,
    };
    for vx in [10.0, 25.0, 35.0] {
        let plant = m.design_plant(vx).unwrap();
        for lambda in [-1.0, 0.0, 0.4, 1.0] {
            let (a, b) = m.matrices(vx, 1.0 + m.uncertainty * lambda);
            assert!(
                max_abs(&(plant.a(lambda) - &a)) < 1e-9 * max_abs(&a),
                "vx {vx}"
            );
            assert!(
                max_abs(&(plant.b(lambda) - &b)) < 1e-9 * max_abs(&b),
                "vx {vx}"
            );
        }
    }
}

#[test]
fn detector_model_of_a_vehicle_carries_the_chapter_4_bounds() {
    let v = BicycleParams::egv();
    let m = DetectorModel::for_vehicle(&v);
    m.validate().unwrap();
    assert_eq!((m.dcf, m.dcr), (0.2 * v.cf, 0.2 * v.cr));
    assert_eq!((m.v_min, m.v_max, m.kappa), (1.0, 10.0, 0.1));
}

#[test]
fn yaw_moment_plant_has_one_vertex_per_premise_corner() {
    let d = DesignData::default();
    let plant = d.plant();
    assert_eq!(plant.vertices.len(), 4);
    let premises = plant.map.vertex_premises();
    for (v, rho) in plant.vertices.iter().zip(&premises) {
        let [a_nom, ..] = d.decomposition(rho[0], rho[1]);
        assert_eq!(v.a_nom, a_nom);
    }
}
