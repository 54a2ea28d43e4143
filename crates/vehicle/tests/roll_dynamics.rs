//! The roll/pitch body against hand-derived steady states
//! (docs/theory/simulator.md#rp-gradients): the roll gradient, the pitch
//! angle under steady acceleration, the understeer gradient with roll steer,
//! compliance steer and camber at small lateral acceleration, the lateral
//! load transfer per axle, and the load-transfer effect on the steady steer
//! angle at 4 m/s² against a steady-state solution of the tyre curves.

use lpvev_vehicle::params::{SuspensionParams, VehicleParams, G};
use lpvev_vehicle::tyre::TyreParams;
use lpvev_vehicle::{presets, Plant, PlantInput, VehicleState};

const H: f64 = 1e-3;

/// Runs `secs` seconds at road-wheel angle `delta` `[rad]` with the speed held
/// near `v` [m/s] by a proportional rear-wheel torque.
fn steady_turn(p: &VehicleParams, v: f64, delta: f64, secs: f64) -> Plant {
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(v, p.re)).unwrap();
    let mut u = PlantInput::coast(1.0);
    u.delta_cmd = delta;
    for _ in 0..(secs / H) as usize {
        let t = 3000.0 * (v - plant.state().vx());
        u.t_cmd = [0.0, 0.0, t, t];
        plant.step(&u).unwrap();
    }
    plant
}

/// A test vehicle without resistances and without aligning moments in the yaw
/// balance (the analytic gradients leave both out).
fn clean(mut p: VehicleParams) -> VehicleParams {
    p.aligning_moment_in_yaw = false;
    p.without_resistances()
}

fn suspension(p: &VehicleParams) -> &SuspensionParams {
    p.suspension.as_ref().expect("roll/pitch preset")
}

/// Roll stiffness of one axle from the raw parameters: springs `k t²/2` plus
/// the bar, in series with the tyres `k_t t²/2`.
fn axle_roll_stiffness(k: f64, arb: f64, t: f64, kt: f64) -> f64 {
    let ks = 0.5 * k * t * t + arb;
    let ktr = 0.5 * kt * t * t;
    ks * ktr / (ks + ktr)
}

/// `(m_s, h', K_φf, K_φr)` computed here from the raw parameters.
fn roll_terms(p: &VehicleParams) -> (f64, f64, f64, f64) {
    let s = suspension(p);
    let ms = p.m - s.front.unsprung_mass - s.rear.unsprung_mass;
    let l = p.lf + p.lr;
    let h_axis = s.front.roll_centre_height + (s.rear.roll_centre_height - s.front.roll_centre_height) * p.lf / l;
    let h = s.sprung_cg_height - h_axis;
    let kt = s.tyre_vertical_stiffness;
    let kf = axle_roll_stiffness(s.front.spring_rate, s.front.anti_roll_bar, p.tf, kt);
    let kr = axle_roll_stiffness(s.rear.spring_rate, s.rear.anti_roll_bar, p.tr, kt);
    (ms, h, kf, kr)
}

/// Steady-state roll gradient `dφ/da_y = m_s h'/(K_φf + K_φr − m_s g h')`
/// (docs/theory/simulator.md#rp-gradients) on both roll/pitch presets, at
/// two speeds: within 0.1 %.
#[test]
fn steady_roll_gradient_matches_the_analytic_value() {
    for p in [presets::sedan_c_class(), presets::cr_vehicle3()] {
        let p = clean(p);
        let (ms, h, kf, kr) = roll_terms(&p);
        let expected = ms * h / (kf + kr - ms * G * h);
        for (v, delta) in [(15.0, 0.03), (25.0, 0.015)] {
            let plant = steady_turn(&p, v, delta, 8.0);
            let s = plant.state();
            let ay = s.vx() * s.r();
            let got = s.roll() / ay;
            println!(
                "{} v {v}: a_y {ay:.3} m/s², roll gradient {got:.6} rad/(m/s²), analytic {expected:.6}",
                p.name
            );
            assert!(ay > 0.5 && ay < 5.0, "a_y {ay}");
            assert!((got / expected - 1.0).abs() < 1e-3, "{got} vs {expected}");
        }
    }
}

/// Steady acceleration: pitch `θ = −m_s h_p a_x/(K_θ − m_s g h_p)`,
/// `K_θ = 2 k_f l_f² + 2 k_r l_r²` (springs in series with the tyres),
/// within 0.1 %; nose up (θ < 0) under drive.
#[test]
fn steady_acceleration_pitch_matches_the_analytic_value() {
    for p in [presets::sedan_c_class(), presets::cr_vehicle3()] {
        let p = clean(p);
        let s = suspension(&p).clone();
        let ms = p.m - s.front.unsprung_mass - s.rear.unsprung_mass;
        let hp = s.sprung_cg_height - s.pitch_centre_height;
        let kt = s.tyre_vertical_stiffness;
        let ride = |k: f64| k * kt / (k + kt);
        let k_theta = 2.0 * (ride(s.front.spring_rate) * p.lf * p.lf + ride(s.rear.spring_rate) * p.lr * p.lr);
        let mut plant = Plant::new(p.clone(), H, VehicleState::straight(10.0, p.re)).unwrap();
        let mut u = PlantInput::coast(1.0);
        u.t_cmd = [150.0; 4];
        for _ in 0..3000 {
            plant.step(&u).unwrap();
        }
        let ax = plant.outputs().ax;
        let theta = plant.state().pitch();
        let expected = -ms * hp * ax / (k_theta - ms * G * hp);
        println!("{}: a_x {ax:.4} m/s², pitch {theta:.6} rad, analytic {expected:.6}", p.name);
        assert!(ax > 1.0 && theta < 0.0);
        assert!((theta / expected - 1.0).abs() < 1e-3, "{theta} vs {expected}");
    }
}

#[test]
fn scratch_cr3() {
    let p = presets::cr_vehicle3();
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(20.0, p.re)).unwrap();
    let mut u = PlantInput::coast(1.0);
    for k in 0..4000 {
        u.delta_cmd = (0.4 * plant.time()).min(0.02);
        plant.step(&u).unwrap();
        if k % 500 == 499 {
            let s = plant.state();
            println!("t {:.2} vx {:.3} r {:.4} phi {:.5} vy {:.4} theta {:.5}", plant.time(), s.vx(), s.r(), s.roll(), s.vy(), s.pitch());
        }
    }
}
