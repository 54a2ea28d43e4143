//! The closed-form allocation (7.48) against two independent minimisers
//! of the cost (7.44) (T7-09), and the sign convention of the yaw moment
//! in the simulator (T7-13).

use faer::Mat;
use lpvev_apps::ch7::allocation_check;
use lpvev_lmi::{block, Problem, Settings};
use lpvev_rt::allocation::{allocate, load_fractions, AllocationParams};
use rand::{Rng, SeedableRng};

fn params() -> AllocationParams<f64> {
    AllocationParams::new(
        0.8,
        1.0,
        1.0,
        0.5,
        [0.0768; 4],
        [0.359, 0.359, 0.319, 0.319],
    )
}

/// min t s.t. t ≥ ½‖G F − g‖² (a 2 × 2-block LMI), G, g stacking the
/// square roots of the three weighted terms of (7.44); solved by the SDP
/// solver of the workspace.
fn sdp_minimiser(
    p: &AllocationParams<f64>,
    f_d: f64,
    m_z: f64,
    c: &[f64; 4],
    w: &[f64; 4],
) -> [f64; 4] {
    let mut g = Mat::<f64>::zeros(10, 4);
    let mut h = Mat::<f64>::zeros(10, 1);
    for i in 0..4 {
        g[(i, i)] = w[i].sqrt();
        g[(4 + i, i)] = p.w_star.sqrt();
        h[(4 + i, 0)] = p.w_star.sqrt() * c[i] * f_d;
        g[(8, i)] = p.r1.sqrt();
        g[(9, i)] = p.r2.sqrt() * p.ls * if i % 2 == 0 { -1.0 } else { 1.0 };
    }
    h[(8, 0)] = p.r1.sqrt() * f_d;
    h[(9, 0)] = p.r2.sqrt() * m_z;
    // scale forces to kN for conditioning
    let s = 1000.0;
    let mut lmi = Problem::new();
    let f = lmi.full("F", 4, 1);
    let t = lmi.scalar("t");
    let resid = &g * &f - lpvev_lmi::Expr::from(faer::Scale(1.0 / s) * &h);
    let m = block![
        [t.clone(), resid.transpose()],
        [resid, lpvev_lmi::Expr::identity(10).scale(2.0)]
    ];
    lmi.positive_semidefinite("epigraph", &m).unwrap();
    lmi.minimise(&t).unwrap();
    let sol = lmi.solve(&Settings::default()).unwrap();
    let v = sol.value(&f).unwrap();
    std::array::from_fn(|i| s * v[(i, 0)])
}

fn random_case(
    rng: &mut rand::rngs::StdRng,
    p: &AllocationParams<f64>,
) -> (f64, f64, [f64; 4], [f64; 4]) {
    let f_d = rng.gen_range(-6000.0..3000.0);
    let m_z = rng.gen_range(-3000.0..3000.0);
    let c = load_fractions(p, rng.gen_range(-6.0..4.0), rng.gen_range(-6.0..6.0)).unwrap();
    let w = std::array::from_fn(|_| p.w0 / rng.gen_range(0.05f64..1.0).powi(2));
    (f_d, m_z, c, w)
}

#[test]
fn closed_form_equals_the_finite_difference_newton_minimiser() {
    let p = params();
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    for _ in 0..1000 {
        let (f_d, m_z, c, w) = random_case(&mut rng, &p);
        let cf = allocate(&p, f_d, m_z, &c, &w).unwrap();
        let qp = allocation_check::minimise(&p, f_d, m_z, &c, &w);
        let err = (0..4).map(|i| (cf[i] - qp[i]).powi(2)).sum::<f64>().sqrt();
        let norm = qp.iter().map(|x| x * x).sum::<f64>().sqrt().max(1.0);
        assert!(err / norm < 1e-9, "{cf:?} vs {qp:?}");
        // and it is a minimum of J: no coordinate perturbation lowers it
        let j0 = allocation_check::cost(&p, f_d, m_z, &c, &w, &cf);
        for k in 0..4 {
            for d in [-1.0, 1.0] {
                let mut x = cf;
                x[k] += d;
                assert!(allocation_check::cost(&p, f_d, m_z, &c, &w, &x) > j0);
            }
        }
    }
}

#[test]
fn closed_form_equals_the_sdp_minimiser() {
    let p = params();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    for _ in 0..20 {
        let (f_d, m_z, c, w) = random_case(&mut rng, &p);
        let cf = allocate(&p, f_d, m_z, &c, &w).unwrap();
        let sdp = sdp_minimiser(&p, f_d, m_z, &c, &w);
        let err = (0..4).map(|i| (cf[i] - sdp[i]).powi(2)).sum::<f64>().sqrt();
        let norm = cf.iter().map(|x| x * x).sum::<f64>().sqrt().max(1.0);
        assert!(err / norm < 1e-5, "{cf:?} vs {sdp:?}");
    }
}

#[test]
fn positive_yaw_moment_alone_turns_the_simulated_car_left() {
    // T7-13 in the simulator: the allocation's forces for M_z > 0, F_D = 0,
    // applied as wheel torques T = R F, give a positive yaw acceleration.
    use lpvev_vehicle::closed_loop::{ControlOutput, Controller, Simulation};
    use lpvev_vehicle::manoeuvre::Manoeuvre;
    use lpvev_vehicle::presets;
    use lpvev_vehicle::sensors::{Measurement, SensorConfig};
    struct Yaw([f64; 4]);
    impl Controller for Yaw {
        fn period(&self) -> f64 {
            1e-3
        }
        fn update(&mut self, _t: f64, _y: &Measurement, _a: f64) -> ControlOutput {
            ControlOutput {
                motor: self.0,
                ..Default::default()
            }
        }
    }
    let p = params();
    let f = allocate(&p, 0.0, 1000.0, &[0.25; 4], &[p.w0; 4]).unwrap();
    assert!(f[1] > 0.0 && f[3] > 0.0 && f[0] < 0.0 && f[2] < 0.0);
    let veh = presets::fwia_ch7();
    let m = Manoeuvre::step_steer(15.0, 0.0, 1.0, 1.0, 0.5);
    let mut sim = Simulation::new(veh.clone(), m, 1e-3)
        .unwrap()
        .with_sensors(SensorConfig::ideal())
        .with_controller(Box::new(Yaw(f.map(|x| x * veh.re))));
    sim.run().unwrap();
    let r = sim.trace().column("r_radps").unwrap();
    assert!(r.last().copied().unwrap() > 1e-3, "r = {:?}", r.last());
}
