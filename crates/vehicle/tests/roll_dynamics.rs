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
    let h_axis = s.front.roll_centre_height
        + (s.rear.roll_centre_height - s.front.roll_centre_height) * p.lf / l;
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

/// A body-fixed accelerometer in a steady left turn reads the centripetal
/// `v_x r` tilted by the roll plus gravity along its tilted axis,
/// `a_y cos φ + g sin φ` with `φ` from the analytic roll gradient: the
/// reading exceeds `v_x r` by `g φ` to first order (sensor errors off).
#[test]
fn the_accelerometer_on_the_rolling_body_senses_gravity() {
    use lpvev_vehicle::sensors::{SensorConfig, SensorSuite};
    for p in [presets::sedan_c_class(), presets::cr_vehicle3()] {
        let p = clean(p);
        let (ms, h, kf, kr) = roll_terms(&p);
        let gradient = ms * h / (kf + kr - ms * G * h);
        let plant = steady_turn(&p, 20.0, 0.02, 8.0);
        let st = plant.state();
        let ay = st.vx() * st.r();
        let phi = gradient * ay;
        let mut sensors = SensorSuite::new(SensorConfig::ideal());
        let m = sensors.sample(&plant, None, H);
        let want = ay * phi.cos() + G * phi.sin();
        println!(
            "{}: v_x r {ay:.4}, read {:.4}, expected {want:.4}",
            p.name, m.ay
        );
        assert!(phi > 0.005, "roll {phi}");
        assert!((m.ay - want).abs() < 2e-3 * ay, "{} vs {want}", m.ay);
        assert!(m.ay > ay * (1.0 + 0.9 * G * gradient));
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
        let k_theta = 2.0
            * (ride(s.front.spring_rate) * p.lf * p.lf + ride(s.rear.spring_rate) * p.lr * p.lr);
        let mut plant = Plant::new(p.clone(), H, VehicleState::straight(10.0, p.re)).unwrap();
        let mut u = PlantInput::coast(1.0);
        u.t_cmd = [150.0; 4];
        for _ in 0..3000 {
            plant.step(&u).unwrap();
        }
        let ax = plant.outputs().ax;
        let theta = plant.state().pitch();
        let expected = -ms * hp * ax / (k_theta - ms * G * hp);
        println!(
            "{}: a_x {ax:.4} m/s², pitch {theta:.6} rad, analytic {expected:.6}",
            p.name
        );
        assert!(ax > 1.0 && theta < 0.0);
        assert!(
            (theta / expected - 1.0).abs() < 1e-3,
            "{theta} vs {expected}"
        );
    }
}

/// Static load of one front and one rear tyre from the raw parameters:
/// the sprung mass at the reference point, the unsprung masses on the axles.
fn static_loads(p: &VehicleParams) -> (f64, f64) {
    let s = suspension(p);
    let ms = p.m - s.front.unsprung_mass - s.rear.unsprung_mass;
    let l = p.lf + p.lr;
    (
        0.5 * G * (ms * p.lr / l + s.front.unsprung_mass),
        0.5 * G * (ms * p.lf / l + s.rear.unsprung_mass),
    )
}

/// MF 5.2 cornering stiffness `pKy1 Fz0 sin(2 atan(Fz/(pKy2 Fz0)))` from the
/// raw coefficients (or `cKy Fz` without load sensitivity).
fn ky(t: &TyreParams, fz: f64) -> f64 {
    match &t.ky_load {
        Some(k) => k.pky1 * k.fz0 * (2.0 * (fz / (k.pky2 * k.fz0)).atan()).sin(),
        None => t.cky * fz,
    }
}

/// Linear understeer gradient with roll steer, compliance steer and camber
/// (docs/theory/simulator.md#rp-gradients):
/// `K_us = m χ_f/C_f − m χ_r/C_r + R_φ (C_γf k_γf/C_f − C_γr k_γr/C_r − ε_f + ε_r)
/// − m (c_δf χ_f − c_δr χ_r)`, `χ_f = l_r/L`, `χ_r = l_f/L`; also returns
/// the front-axle term `m χ_f/C_f` as the scale of the gradient.
fn understeer_gradient(p: &VehicleParams) -> (f64, f64) {
    let s = suspension(p);
    let (ms, h, kf, kr) = roll_terms(p);
    let r_phi = ms * h / (kf + kr - ms * G * h);
    let (fzf, fzr) = static_loads(p);
    let (cf, cr) = (2.0 * ky(&p.tyre_front, fzf), 2.0 * ky(&p.tyre_rear, fzr));
    let (cgf, cgr) = (
        2.0 * s.front.camber_stiffness * fzf,
        2.0 * s.rear.camber_stiffness * fzr,
    );
    let l = p.lf + p.lr;
    let (chi_f, chi_r) = (p.lr / l, p.lf / l);
    let tyres = p.m * chi_f / cf - p.m * chi_r / cr;
    let camber = r_phi * (cgf * s.front.camber_per_roll / cf - cgr * s.rear.camber_per_roll / cr);
    let roll_steer = -r_phi * (s.front.roll_steer - s.rear.roll_steer);
    let compliance = -p.m * (s.front.compliance_steer * chi_f - s.rear.compliance_steer * chi_r);
    println!(
        "{}: K_us terms tyres {tyres:.3e}, camber {camber:.3e}, roll steer {roll_steer:.3e}, compliance {compliance:.3e}",
        p.name
    );
    (tyres + camber + roll_steer + compliance, p.m * chi_f / cf)
}

/// At small lateral acceleration (0.2–1 m/s², where the lateral load transfer
/// changes the axle stiffness only to second order) the simulated
/// `(δ − L r/v_x)/a_y` equals the linear understeer gradient within 1 % of
/// the larger of itself and the front-axle term `m χ_f/C_f` (the Vanagon is
/// nearly neutral, its gradient a small difference of two such terms), with
/// and without the roll and compliance steer and camber of the preset.
#[test]
fn small_ay_understeer_gradient_matches_the_linear_formula() {
    let base = clean(presets::sedan_c_class());
    let mut bare = base.clone();
    let s = bare.suspension.as_mut().unwrap();
    for a in [&mut s.front, &mut s.rear] {
        a.roll_steer = 0.0;
        a.compliance_steer = 0.0;
        a.camber_per_roll = 0.0;
    }
    let mut gradients = Vec::new();
    for p in [base, bare, clean(presets::cr_vehicle3())] {
        let (expected, scale) = understeer_gradient(&p);
        let (v, delta) = (20.0, 0.004);
        let plant = steady_turn(&p, v, delta, 8.0);
        let st = plant.state();
        let ay = st.vx() * st.r();
        let got = (delta - (p.lf + p.lr) * st.r() / st.vx()) / ay;
        println!(
            "{}: a_y {ay:.3} m/s², K_us {got:.5e} rad/(m/s²), linear {expected:.5e}",
            p.name
        );
        assert!(ay > 0.2 && ay < 1.0, "a_y {ay}");
        let tol = 0.01 * expected.abs().max(scale);
        assert!(
            (got - expected).abs() < tol,
            "{got} vs {expected} (tolerance {tol:.2e})"
        );
        gradients.push(got);
    }
    // The preset's roll steer, compliance steer and camber add understeer.
    assert!(gradients[0] > 1.2 * gradients[1]);
}

/// Analytic lateral transfer per axle `(ΔF_f, ΔF_r)` `[N]` (half the
/// right-minus-left load difference) at steady `a_y`:
/// `(K_φa R_φ a_y + (m_s χ_a h_rc,a + m_ua h_ua) a_y)/t_a`, and the roll `R_φ a_y`.
fn lateral_transfer(p: &VehicleParams, ay: f64) -> ((f64, f64), f64) {
    let s = suspension(p);
    let (ms, h, kf, kr) = roll_terms(p);
    let phi = ms * h / (kf + kr - ms * G * h) * ay;
    let l = p.lf + p.lr;
    let f = (kf * phi
        + (ms * p.lr / l * s.front.roll_centre_height
            + s.front.unsprung_mass * s.front.unsprung_height)
            * ay)
        / p.tf;
    let r = (kr * phi
        + (ms * p.lf / l * s.rear.roll_centre_height
            + s.rear.unsprung_mass * s.rear.unsprung_height)
            * ay)
        / p.tr;
    ((f, r), phi)
}

/// Lateral load transfer in a steady left turn at about 4 m/s²: the right
/// wheels gain load; per axle the transfer equals the roll-stiffness share
/// plus the roll-centre and unsprung terms within 0.5 %, and the total
/// transfer moment `Σ t_a ΔF_a` equals `(m_s h_s + Σ m_u h_u) a_y + m_s g h' φ`
/// (the whole vehicle's overturning moment, however the suspension splits it)
/// within 0.5 %.
#[test]
fn steady_lateral_load_transfer_has_the_analytic_split_and_total() {
    for (p, delta) in [
        (clean(presets::sedan_c_class()), 0.04),
        (clean(presets::cr_vehicle3()), 0.025),
    ] {
        let plant = steady_turn(&p, 20.0, delta, 8.0);
        let st = plant.state();
        let ay = st.vx() * st.r();
        let w = plant.outputs().wheels;
        let got = (0.5 * (w[1].fz - w[0].fz), 0.5 * (w[3].fz - w[2].fz));
        let ((ef, er), phi) = lateral_transfer(&p, ay);
        println!(
            "{}: a_y {ay:.3}, transfer front {:.1} N (analytic {ef:.1}), rear {:.1} N (analytic {er:.1})",
            p.name, got.0, got.1
        );
        assert!(ay > 3.0 && got.0 > 0.0 && got.1 > 0.0);
        assert!((got.0 / ef - 1.0).abs() < 5e-3 && (got.1 / er - 1.0).abs() < 5e-3);
        let s = suspension(&p);
        let (ms, h, _, _) = roll_terms(&p);
        let total = (ms * s.sprung_cg_height
            + s.front.unsprung_mass * s.front.unsprung_height
            + s.rear.unsprung_mass * s.rear.unsprung_height)
            * ay
            + ms * G * h * phi;
        let moment = p.tf * got.0 + p.tr * got.1;
        assert!((moment / total - 1.0).abs() < 5e-3, "{moment} vs {total}");
    }
}

/// Slip angle `[rad]` at which the two tyres of an axle, at loads `fz` and
/// camber slip shifts `shift`, give together the lateral force `fy` `[N]`
/// (bisection on the pure-slip curves of `TyreParams::forces`).
fn axle_slip(t: &TyreParams, fz: [f64; 2], shift: [f64; 2], fy: f64) -> f64 {
    let force = |a: f64| {
        (0..2)
            .map(|i| t.forces(0.0, a + shift[i], fz[i], 1.0).fy)
            .sum::<f64>()
    };
    let (mut lo, mut hi) = (-0.2, 0.2);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if force(mid) < fy {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The steady steer angle at 4 m/s² on the load-sensitive sedan: the
/// simulated `δ − L r/v_x` equals the one predicted from the tyre curves at
/// the analytic transferred loads (each axle's slip angle solved so that its
/// two tyres carry `m χ_a a_y`, plus roll steer, compliance steer and camber)
/// within 1.5 %; the same prediction at the static loads misses by more
/// than 3 % — the test sees the load-transfer effect on the understeer.
#[test]
fn load_transfer_raises_the_steady_steer_as_the_tyre_curves_predict() {
    let p = clean(presets::sedan_c_class());
    let delta = 0.045;
    let plant = steady_turn(&p, 20.0, delta, 8.0);
    let st = plant.state();
    let (v, r) = (st.vx(), st.r());
    let ay = v * r;
    let l = p.lf + p.lr;
    let ((df, dr), phi) = lateral_transfer(&p, ay);
    let (fzf, fzr) = static_loads(&p);
    let s = suspension(&p);
    let (fyf, fyr) = (p.m * p.lr / l * ay, p.m * p.lf / l * ay);
    let predict = |(df, dr): (f64, f64)| {
        let shift = |t: &TyreParams, a: &lpvev_vehicle::params::AxleSuspension, fz: f64| {
            -a.camber_per_roll * phi * a.camber_stiffness * fz / ky(t, fz)
        };
        let (ff, fr) = ([fzf - df, fzf + df], [fzr - dr, fzr + dr]);
        let sf = ff.map(|fz| shift(&p.tyre_front, &s.front, fz));
        let sr = fr.map(|fz| shift(&p.tyre_rear, &s.rear, fz));
        let af = axle_slip(&p.tyre_front, ff, sf, fyf / delta.cos());
        let ar = axle_slip(&p.tyre_rear, fr, sr, fyr);
        af - ar - (s.front.roll_steer - s.rear.roll_steer) * phi - s.front.compliance_steer * fyf
            + s.rear.compliance_steer * fyr
    };
    let got = delta - l * r / v;
    let with_transfer = predict((df, dr));
    let without = predict((0.0, 0.0));
    println!(
        "a_y {ay:.3}: δ − L r/v {got:.5e}, predicted {with_transfer:.5e}, at static loads {without:.5e}"
    );
    assert!(ay > 3.5);
    assert!((got / with_transfer - 1.0).abs() < 0.015);
    assert!((got / without - 1.0).abs() > 0.03);
}

/// FNV-1a hash of the first 30 state entries at every step, and of the
/// accelerations, loads, lateral forces and aligning moments every 100
/// steps, over 4 s of combined steer, drive, braking and split friction.
fn planar_fingerprint(p: VehicleParams) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: f64| {
        for b in v.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(15.0, p.re)).unwrap();
    let mut u = PlantInput::coast(0.7);
    for k in 0..4000 {
        let t = k as f64 * 1e-3;
        u.delta_cmd = 0.08 * (2.0 * std::f64::consts::PI * 0.7 * t).sin();
        u.tau_steer_act = 5.0 * (2.0 * std::f64::consts::PI * 0.5 * t).sin();
        u.t_cmd = if t < 2.0 {
            [150.0; 4]
        } else if t < 3.0 {
            [-300.0; 4]
        } else {
            [0.0; 4]
        };
        u.mu = [0.6, 0.6, 0.5, 0.5];
        plant.step(&u).unwrap();
        for i in 0..30 {
            eat(plant.state().0[i]);
        }
        if k % 100 == 0 {
            let o = plant.outputs();
            eat(o.ay);
            eat(o.ax);
            for w in &o.wheels {
                eat(w.fz);
                eat(w.fy);
                eat(w.mal);
            }
        }
    }
    h
}

/// The planar body (no `suspension`) gives the same bits as the planar plant
/// before the roll/pitch body existed: the fingerprints were computed with
/// that plant (the 30-state version, commit 24eef20) on this manoeuvre, for
/// the three steering modes and the CommonRoad tyres.
#[test]
fn planar_body_is_bit_identical_to_the_plant_before_the_roll_body() {
    let expected: [(&str, u64); 4] = [
        ("fwia_ch7", 0x5230_6e53_039e_7bac),
        ("car_ch5", 0xa5c3_cb18_c72c_8bc7),
        ("egv_ch4", 0xa4c2_7dc5_1b44_32f7),
        ("cr_vehicle2", 0x3de7_1d07_511c_a3f1),
    ];
    let plants = [
        presets::fwia_ch7().with_mass_scaled(1.2),
        presets::car_ch5(),
        presets::egv_ch4(),
        presets::cr_vehicle2(),
    ];
    for (p, (name, fp)) in plants.into_iter().zip(expected) {
        assert!(p.name == name && p.suspension.is_none());
        let got = planar_fingerprint(p);
        println!("{name} {got:#018x}");
        assert_eq!(got, fp, "{name}");
    }
}

/// Bad suspension and tyre-sensitivity values are refused with the field's
/// dotted name and the value; a suspension too soft to hold the body up is
/// refused by name.
#[test]
fn bad_suspension_values_name_the_field() {
    let check = |edit: &dyn Fn(&mut VehicleParams), field: &str, value: &str| {
        let mut p = presets::sedan_c_class();
        edit(&mut p);
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains(field) && e.contains(value), "{e}");
        assert!(Plant::new(p, H, VehicleState::straight(10.0, 0.31)).is_err());
    };
    check(
        &|p| p.suspension.as_mut().unwrap().front.spring_rate = -1.0,
        "suspension.front.spring_rate",
        "-1",
    );
    check(
        &|p| p.suspension.as_mut().unwrap().rear.damper_rate = f64::NAN,
        "suspension.rear.damper_rate",
        "NaN",
    );
    check(
        &|p| p.suspension.as_mut().unwrap().front.roll_steer = 3.0,
        "suspension.front.roll_steer",
        "3",
    );
    check(
        &|p| p.suspension.as_mut().unwrap().ixx_sprung = 0.0,
        "suspension.ixx_sprung",
        "0",
    );
    check(
        &|p| {
            let s = p.suspension.as_mut().unwrap();
            for a in [&mut s.front, &mut s.rear] {
                a.spring_rate = 100.0;
                a.anti_roll_bar = 0.0;
            }
        },
        "roll stiffness",
        "",
    );
    check(
        &|p| p.tyre_front.ky_load.as_mut().unwrap().pky2 = 0.0,
        "tyre_front.ky_load.pky2",
        "0",
    );
}

/// Mutated TOML forms of the roll/pitch preset (cut anywhere, or a number
/// replaced by 0, −1, 10³⁰⁰, 10⁻³⁰⁰, NaN or ∞) never panic: they fail to parse, fail
/// validation with an error, or run 0.3 s (which may end in an error, not a
/// panic).
#[test]
fn mutated_roll_pitch_documents_never_panic() {
    use rand::{Rng, SeedableRng};
    let text = toml::to_string(&presets::sedan_c_class()).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let numbers: Vec<(usize, usize)> = {
        let b = text.as_bytes();
        let mut v = Vec::new();
        let mut i = 0;
        while i < b.len() {
            if b[i].is_ascii_digit() && (i == 0 || b[i - 1] == b' ') {
                let j = (i..b.len()).find(|&j| b[j] == b'\n').unwrap_or(b.len());
                v.push((i, j));
                i = j;
            }
            i += 1;
        }
        v
    };
    let replacements = ["0.0", "-1.0", "1e300", "1e-300", "nan", "inf"];
    for k in 0..400 {
        let doc = if k % 4 == 0 {
            let cut = rng.gen_range(0..text.len());
            text[..cut].to_string()
        } else {
            let (a, b) = numbers[rng.gen_range(0..numbers.len())];
            let r = replacements[rng.gen_range(0..replacements.len())];
            format!("{}{}{}", &text[..a], r, &text[b..])
        };
        let Ok(p) = toml::from_str::<VehicleParams>(&doc) else {
            continue;
        };
        if p.validate().is_err() {
            continue;
        }
        if let Ok(mut plant) = Plant::new(p, H, VehicleState::straight(15.0, 0.31)) {
            let mut u = PlantInput::coast(1.0);
            u.delta_cmd = 0.05;
            for _ in 0..300 {
                if plant.step(&u).is_err() {
                    break;
                }
            }
        }
    }
}

/// `with_axle_stiffness` on load-sensitive tyres: the MF 5.2 stiffness at the
/// static load (from the raw coefficients) becomes the requested `C/2`, and
/// the curve keeps its shape (`pKy2`, `Fz0`).
#[test]
fn axle_stiffness_override_rescales_load_sensitive_tyres() {
    let p = presets::sedan_c_class().with_axle_stiffness(90_000.0, 110_000.0);
    let (fzf, fzr) = static_loads(&p);
    let got = (2.0 * ky(&p.tyre_front, fzf), 2.0 * ky(&p.tyre_rear, fzr));
    assert!((got.0 / 90_000.0 - 1.0).abs() < 1e-12 && (got.1 / 110_000.0 - 1.0).abs() < 1e-12);
    assert_eq!(p.tyre_front.ky_load.as_ref().unwrap().pky2, 1.8);
}
