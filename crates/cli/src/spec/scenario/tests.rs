use super::*;
use crate::spec::parse_toml;
use lpvev_vehicle::manoeuvre::{OptimalPreview, Path, SpeedProfile, SteerProfile};
use lpvev_vehicle::network::{DelayModel, DropoutModel};
use lpvev_vehicle::plant::SteeringFault;
use lpvev_vehicle::presets;

const HEAD: &str = "[vehicle]\npreset = \"egv_ch2\"\n[road]\nmu = 0.8\n";

fn spec(body: &str) -> ScenarioSpec {
    parse_toml(std::path::Path::new("s.toml"), &format!("{HEAD}{body}"))
        .unwrap_or_else(|e| panic!("{e}"))
}

fn resolve(body: &str) -> Result<Scenario, SpecError> {
    spec(body).resolve_with(&Overrides::default())
}

fn profile(s: &Scenario) -> &SteerProfile {
    match &s.manoeuvre.steering {
        Steering::OpenLoop(p) => p,
        Steering::FollowPath(_) => panic!("open loop expected"),
    }
}

fn path(s: &Scenario) -> &Path {
    match &s.manoeuvre.steering {
        Steering::FollowPath(p) => p,
        Steering::OpenLoop(_) => panic!("path expected"),
    }
}

#[test]
fn open_loop_manoeuvres_with_hand_wheel_angles() {
    // egv_ch2 has i_s = 18: 36° at the hand wheel is 2° at the road wheel.
    let s = resolve(
        "[manoeuvre]\nkind = \"j_turn\"\nspeed = \"54 km/h\"\namplitude = \"36 deg\"\nrate = \"180 deg/s\"\nstart = \"0.5 s\"\nhand_wheel = true\nduration = \"3 s\"\n",
    )
    .unwrap();
    let p = profile(&s);
    assert!((p.delta(10.0) - 2f64.to_radians()).abs() < 1e-15);
    // Ramp at 10°/s road wheel: 1° after 0.1 s past the start.
    assert!((p.delta(0.6) - 1f64.to_radians()).abs() < 1e-12);
    assert_eq!(p.delta(0.49), 0.0);
    assert_eq!(s.manoeuvre.initial_speed, 15.0);
    let s = resolve(
        "[manoeuvre]\nkind = \"sine_with_dwell\"\namplitude = \"5 deg\"\n[speed_profile]\nkind = \"brake\"\nstart = \"2 s\"\ntorque = \"800 N*m\"\n",
    )
    .unwrap();
    let a = 5f64.to_radians();
    let p = profile(&s);
    // First peak a quarter period after the start, then −A held during the dwell.
    assert!((p.delta(1.0 + 0.25 / 0.7) - a).abs() < 1e-12);
    assert!((p.delta(1.0 + 0.75 / 0.7 + 0.25) + a).abs() < 1e-12);
    assert!((s.manoeuvre.initial_speed - 80.0 / 3.6).abs() < 1e-12);
    assert_eq!(s.manoeuvre.duration, 6.0);
    assert_eq!(
        s.manoeuvre.speed,
        SpeedProfile::Brake {
            t0: 2.0,
            torque: 800.0
        }
    );
    let s = resolve(
        "[manoeuvre]\nkind = \"single_lane_change\"\nspeed = 20\namplitude = \"1 deg\"\nperiod = \"3 s\"\n",
    )
    .unwrap();
    assert!((profile(&s).delta(1.75) - 1f64.to_radians()).abs() < 1e-12);
    assert_eq!(profile(&s).delta(4.5), 0.0);
    assert_eq!(s.manoeuvre.duration, 7.0);
}

#[test]
fn path_manoeuvres_and_the_preview_driver() {
    // Constant curvature 0.02 1/m from s = 0: the heading after 100 m is 2 rad.
    let s = resolve(
        "[manoeuvre]\nkind = \"path\"\nspeed = 10\ns = [0, 200]\nkappa = [0.02, 0.02]\nlength = \"150 m\"\n[driver]\nmodel = \"optimal_preview\"\npreview_time = \"0.6 s\"\npoints = 8\n",
    )
    .unwrap();
    let p = path(&s);
    let k = p.s.iter().position(|&x| (x - 100.0).abs() < 1e-9).unwrap();
    assert!((p.psi[k] - 2.0).abs() < 1e-9, "{}", p.psi[k]);
    assert!((s.manoeuvre.duration - 13.0).abs() < 1e-12);
    let d = s.driver.as_ref().unwrap();
    assert_eq!(
        d.model,
        lpvev_vehicle::manoeuvre::DriverModel::OptimalPreview(OptimalPreview {
            preview_time: 0.6,
            points: 8,
            stiffness_scale: 1.0
        })
    );
    let s = resolve(
        "[manoeuvre]\nkind = \"constant_radius\"\nradius = \"40 m\"\nspeed = 5\nfinal_speed = 12\naccel = 0.1\n",
    )
    .unwrap();
    assert!((path(&s).kappa.last().unwrap() - 1.0 / 40.0).abs() < 1e-12);
    let s = resolve(
        "[manoeuvre]\nkind = \"iso_double_lane_change\"\nspeed = \"60 km/h\"\nplanned = true\n",
    )
    .unwrap();
    assert!(matches!(
        s.driver.unwrap().model,
        lpvev_vehicle::manoeuvre::DriverModel::OptimalPreview(_)
    ));
    let s =
        resolve("[manoeuvre]\nkind = \"single_lane_change_path\"\nspeed = 20\noffset = \"3 m\"\n")
            .unwrap();
    // The path ends 3 m to the left, heading back along +X.
    assert!((path(&s).y.last().unwrap() - 3.0).abs() < 0.01);
    assert!(path(&s).psi.last().unwrap().abs() < 1e-6);
    // Errors name the field.
    for (body, field) in [
        (
            "kind = \"path\"\nspeed = 10\ns = [0, 50, 40]\nkappa = [0, 0.01, 0]\n",
            "manoeuvre.s[2]",
        ),
        (
            "kind = \"path\"\nspeed = 10\ns = [0]\nkappa = [0, 1]\n",
            "manoeuvre.kappa",
        ),
        (
            "kind = \"path\"\nspeed = 10\ns = [0]\nkappa = [3]\n",
            "manoeuvre.kappa[0]",
        ),
        (
            "kind = \"constant_radius\"\nradius = 40\nspeed = 12\nfinal_speed = 5\naccel = 0.1\n",
            "manoeuvre.final_speed",
        ),
        (
            "kind = \"iso_double_lane_change\"\nspeed = 20\nmargin = 0.1\n",
            "manoeuvre.margin",
        ),
    ] {
        let e = resolve(&format!("[manoeuvre]\n{body}")).unwrap_err();
        assert_eq!(e.field, field, "{body}: {e}");
    }
    let e = resolve("[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[driver]\nmodel = \"pure_pursuit\"\n").unwrap_err();
    assert_eq!(e.field, "driver");
}

#[test]
fn a_custom_manoeuvre_is_the_simulator_type_verbatim() {
    let m = Manoeuvre::ch7_s1(&presets::fwia_ch7(), 20f64.to_radians());
    let body = format!(
        "[manoeuvre]\nkind = \"custom\"\n{}",
        toml::to_string(&m).unwrap()
    )
    .replace("[steering", "[manoeuvre.steering")
    .replace("[speed", "[manoeuvre.speed");
    let s = resolve(&body).unwrap_or_else(|e| panic!("{e}\n{body}"));
    // The road friction of the scenario wins.
    assert_eq!(
        s.manoeuvre,
        Manoeuvre {
            mu: 0.8,
            ..m.clone()
        }
    );
    let e = resolve(&body.replace("duration = 6.0", "duration = -1.0")).unwrap_err();
    assert_eq!(
        (e.field.as_str(), e.value.as_str()),
        ("manoeuvre.duration", "-1")
    );
}

#[test]
fn speed_profiles_resolve_and_are_checked() {
    let base = "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[speed_profile]\n";
    let s = resolve(&format!(
        "{base}kind = \"ramp\"\nto = \"72 km/h\"\nduration = 4\n"
    ))
    .unwrap();
    assert_eq!(s.manoeuvre.speed.v_ref(3.0), Some(15.0));
    let s = resolve(&format!(
        "{base}kind = \"table\"\nt = [0, \"2 s\"]\nv = [10, \"36 km/h\"]\n"
    ))
    .unwrap();
    assert_eq!(
        s.manoeuvre.speed,
        SpeedProfile::Table(vec![(0.0, 10.0), (2.0, 10.0)])
    );
    let s = resolve(&format!(
        "{base}kind = \"random\"\nmin = 5\nmax = 15\nseed = 3\n"
    ))
    .unwrap();
    let SpeedProfile::Table(points) = &s.manoeuvre.speed else {
        panic!("table expected")
    };
    assert!(points
        .iter()
        .all(|p| (5.0 - 1e-9..=15.0 + 1e-9).contains(&p.1)));
    assert_eq!(
        resolve(&format!("{base}kind = \"coast\"\n"))
            .unwrap()
            .manoeuvre
            .speed,
        SpeedProfile::Coast
    );
    for (body, field) in [
        (
            "kind = \"table\"\nt = [0, 1]\nv = [10]\n",
            "speed_profile.v",
        ),
        (
            "kind = \"table\"\nt = [1, 0]\nv = [10, 10]\n",
            "speed_profile.Table[1].t",
        ),
        (
            "kind = \"brake\"\nstart = 1\ntorque = -5\n",
            "speed_profile.torque",
        ),
        (
            "kind = \"random\"\nmin = 15\nmax = 5\n",
            "speed_profile.max",
        ),
    ] {
        let e = resolve(&format!("{base}{body}")).unwrap_err();
        assert_eq!(e.field, field, "{body}: {e}");
    }
}

#[test]
fn faults_of_every_kind() {
    let base =
        "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n";
    let s = resolve(&format!(
        "{base}[[faults]]\nat = 1\nkind = \"stuck\"\n[[faults]]\nat = 2\nkind = \"failure\"\n[[faults]]\nat = \"2500 ms\"\nkind = \"bias\"\nvalue = \"1 deg\"\n[[faults]]\nat = 3\nkind = \"gain_loss\"\nvalue = \"60 %\"\n[[faults]]\nat = 3\nkind = \"rate_limit\"\nvalue = \"10 deg/s\"\n"
    ))
    .unwrap();
    let f: Vec<SteeringFault> = s.faults.iter().map(|f| f.fault).collect();
    assert_eq!(
        f,
        vec![
            SteeringFault::Stuck,
            SteeringFault::CompleteFailure,
            SteeringFault::Bias(1f64.to_radians()),
            SteeringFault::GainLoss(0.6),
            SteeringFault::RateLimit(10f64.to_radians())
        ]
    );
    assert_eq!(s.faults[2].at, 2.5);
    for (body, field, value) in [
        ("kind = \"stuck\"\nvalue = 1", "faults[0].value", "1"),
        (
            "kind = \"bias\"\nvalue = \"90 deg\"",
            "faults[0].Bias",
            "1.5707963267948966",
        ),
        ("kind = \"bias\"", "faults[0].value", "(missing)"),
    ] {
        let e = resolve(&format!("{base}[[faults]]\nat = 1\n{body}\n")).unwrap_err();
        assert_eq!((e.field.as_str(), e.value.as_str()), (field, value), "{e}");
    }
}

#[test]
fn channel_delay_models_dropout_bound_and_the_delay_override() {
    let base = "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[channel]\n";
    let s = resolve(&format!(
        "{base}delay = {{ kind = \"uniform\", min = \"5 ms\", max = \"40 ms\" }}\ndropout = 0.2\nmax_consecutive = \"unbounded\"\n"
    ))
    .unwrap();
    let c = s.channel.unwrap();
    assert_eq!(
        c.delay,
        DelayModel::Uniform {
            lo: 0.005,
            hi: 0.04
        }
    );
    assert_eq!(
        c.dropout,
        DropoutModel::Bernoulli {
            p: 0.2,
            max_consecutive: usize::MAX
        }
    );
    // A campaign's delay bound replaces τ_hi (and lowers τ_lo if needed).
    let sp = spec(&format!(
        "{base}delay = {{ kind = \"shifted_exponential\", shift = \"5 ms\", mean = \"10 ms\", max = \"40 ms\" }}\n"
    ));
    let o = Overrides {
        delay: Some(0.002),
        ..Default::default()
    };
    assert_eq!(
        sp.resolve_with(&o).unwrap().channel.unwrap().delay,
        DelayModel::ShiftedExponential {
            shift: 0.002,
            mean: 0.01,
            max: 0.002
        }
    );
    let c = resolve(&format!("{base}delay = \"10 ms\"\n"))
        .unwrap()
        .channel
        .unwrap();
    assert_eq!(
        (c.delay, c.dropout),
        (DelayModel::Constant(0.01), DropoutModel::None)
    );
    for (body, field) in [
        (
            "max_consecutive = \"often\"\ndropout = 0.1",
            "channel.max_consecutive",
        ),
        ("delay = \"2 s\"", "channel.delay"),
        (
            "delay = { kind = \"uniform\", min = \"40 ms\", max = \"5 ms\" }",
            "channel.delay.hi",
        ),
        ("dropout = 1.0", "channel.dropout"),
    ] {
        let e = resolve(&format!("{base}{body}\n")).unwrap_err();
        assert_eq!(e.field, field, "{body}: {e}");
    }
    // A delay axis without a channel.
    let e = spec(
        "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n",
    )
    .resolve_with(&o)
    .unwrap_err();
    assert_eq!(e.field, "sweep.delay");
}

#[test]
fn sensor_fields_replace_the_base_set() {
    let base = "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[sensors]\nnoise = \"ideal\"\nseed = 4\n";
    let s = resolve(&format!(
        "{base}accel_sigma = 0.1\nvx_from_wheels = \"MeanRear\"\n[sensors.gyro]\nlowpass_hz = 10.0\nsigma = 0.01\n[sensors.gps]\nlatency = 0.1\n"
    ))
    .unwrap();
    let mut want = SensorConfig::ideal();
    want.seed = 4;
    want.accel_sigma = 0.1;
    want.vx_from_wheels = lpvev_vehicle::sensors::VxFromWheels::MeanRear;
    want.gyro.lowpass_hz = Some(10.0);
    want.gyro.sigma = 0.01;
    want.gps.latency = 0.1;
    assert_eq!(s.sensors, want);
    let e = resolve(&format!("{base}[sensors.gyro]\nsigmaa = 0.01\n")).unwrap_err();
    assert_eq!(e.field, "sensors.gyro.sigmaa", "{e}");
    let e = resolve(&format!("{base}[sensors.gyro]\nsigma = -0.01\n")).unwrap_err();
    assert_eq!(
        (e.field.as_str(), e.value.as_str()),
        ("sensors.gyro.sigma", "-0.01")
    );
    let e = resolve(&format!("{base}accel_sigma = \"lots\"\n")).unwrap_err();
    assert_eq!(
        (e.field.as_str(), e.value.as_str()),
        ("sensors.accel_sigma", "\"lots\""),
        "{e}"
    );
}

#[test]
fn a_full_vehicle_table_and_preset_fields() {
    let man = "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[road]\nmu = 0.8\n";
    let p = presets::car_ch5();
    let table = toml::to_string(&p).unwrap();
    let full = |t: &str| -> String {
        let mut out = String::from("[vehicle]\n");
        for l in t.lines() {
            out.push_str(&l.replacen('[', "[vehicle.", 1));
            out.push('\n');
        }
        format!("{out}{man}")
    };
    let read = |text: &str| -> Result<Scenario, SpecError> {
        parse_toml::<ScenarioSpec>(std::path::Path::new("s.toml"), text)
            .unwrap_or_else(|e| panic!("{e}"))
            .resolve_with(&Overrides::default())
    };
    assert_eq!(read(&full(&table)).unwrap().params, p);
    // A unit-aware field of the full table.
    let s = read(&full(&table.replacen("\nm = 1500.0", "\nm = \"1.6 t\"", 1))).unwrap();
    assert_eq!(s.params.m, 1600.0);
    let e = read(&full(&table.replacen("\nh_cg = ", "\nhcg = ", 1))).unwrap_err();
    assert!(e.field.starts_with("vehicle"), "{e}");
    assert!(e.reason.contains("hcg") || e.field.contains("hcg"), "{e}");
    // Preset with other fields of the parameter set.
    let s = read(&format!(
        "[vehicle]\npreset = \"car_ch5\"\nh_cg = 0.6\n[vehicle.motor]\nt_max = 300.0\n{man}"
    ))
    .unwrap();
    assert_eq!((s.params.h_cg, s.params.motor.t_max), (0.6, 300.0));
    assert_eq!(s.params.motor.gain, p.motor.gain);
    let e = read(&format!(
        "[vehicle]\npreset = \"car_ch5\"\n[vehicle.motor]\nt_maxx = 300.0\n{man}"
    ))
    .unwrap_err();
    assert_eq!(e.field, "vehicle.motor.t_maxx", "{e}");
    let e = read(&format!("[vehicle]\npreset = \"car_ch5\"\nfr = 0.5\n{man}")).unwrap_err();
    assert_eq!((e.field.as_str(), e.value.as_str()), ("vehicle.fr", "0.5"));
    let e = read(&format!("[vehicle]\nm = 1000\n{man}")).unwrap_err();
    assert!(e.field.starts_with("vehicle"), "{e}");
}
