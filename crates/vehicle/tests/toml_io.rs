//! Scenario data as files: every preset, manoeuvre, sensor, channel and fault
//! configuration survives a TOML round trip unchanged and validates; unknown
//! keys, non-finite and out-of-range values are rejected naming the field and
//! value; malformed or mutated documents never panic (seeded random strings
//! and random edits of valid documents).

use lpvev_vehicle::manoeuvre::{
    random_speed_profile, IsoDoubleLaneChange, Manoeuvre, OptimalPreview, RandomSteerConfig,
    SpeedProfile, SteerProfile, Steering,
};
use lpvev_vehicle::network::{ChannelConfig, DelayModel, DropoutModel};
use lpvev_vehicle::plant::{ScheduledFault, SteeringFault};
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::{presets, VehicleError, VehicleParams};
use rand::{Rng, SeedableRng};
use serde::{de::DeserializeOwned, Serialize};

fn round_trip<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(x: &T) -> String {
    let text = toml::to_string(x).expect("serialises");
    let back: T = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(&back, x);
    text
}

fn manoeuvres() -> Vec<Manoeuvre> {
    let p = presets::fwia_ch7();
    let egv = presets::egv_ch2();
    let mut speed_table = Manoeuvre::step_steer(5.0, 0.02, 0.1, 1.0, 60.0);
    speed_table.speed = random_speed_profile(1.0, 10.0, 0.02, 60.0, 3).unwrap();
    let mut braking = Manoeuvre::step_steer(20.0, 0.0, 1.0, 0.9, 6.0);
    braking.speed = SpeedProfile::Brake {
        t0: 1.0,
        torque: 900.0,
    };
    let mut torque = Manoeuvre::step_steer(0.0, 0.0, 1.0, 1.0, 5.0);
    torque.speed = SpeedProfile::Torque(400.0);
    vec![
        Manoeuvre::step_steer(20.0, 0.03, 0.2, 0.6, 4.0),
        Manoeuvre::step_steer(20.0, 0.03, f64::INFINITY, 0.6, 4.0),
        Manoeuvre::iso_double_lane_change(&egv, 80.0 / 3.6, 1.0).unwrap(),
        Manoeuvre::iso_double_lane_change_planned(&egv, 60.0 / 3.6, 1.0, 0.05).unwrap(),
        Manoeuvre::single_lane_change_open_loop(&p, 20f64.to_radians(), 3.0, 20.0, 0.6),
        Manoeuvre::single_lane_change_path(3.5, 100.0, 50.0, 25.0, 0.2).unwrap(),
        Manoeuvre::double_lane_change_ch6(25.0, 0.6).unwrap(),
        Manoeuvre::sine_with_dwell(&p, 1.2, 1.0),
        Manoeuvre::slowly_increasing_steer(&p, 13.5f64.to_radians(), 1.0, 8.0),
        Manoeuvre::constant_radius(40.0, 5.0, 15.0, 0.05, 1.0).unwrap(),
        Manoeuvre::ch7_s1(&p, 20f64.to_radians()),
        Manoeuvre::ch7_s2(&p, 90f64.to_radians()),
        Manoeuvre::ch5_double_lane_change(1.0),
        Manoeuvre::ch5_j_turn(1.0),
        Manoeuvre::random_steer(
            &RandomSteerConfig {
                duration: 30.0,
                ..Default::default()
            },
            8.0,
            1.0,
        )
        .unwrap(),
        speed_table,
        braking,
        torque,
    ]
}

#[test]
fn every_preset_round_trips_and_validates() {
    for p in presets::all() {
        let text = round_trip(&p);
        let back: VehicleParams = toml::from_str(&text).unwrap();
        back.validate().unwrap();
        assert!(text.contains("[tyre_front]") && text.contains("p_max"));
    }
}

#[test]
fn every_manoeuvre_round_trips_and_validates() {
    for m in manoeuvres() {
        m.validate().unwrap_or_else(|e| panic!("{}: {e}", m.name));
        round_trip(&m);
    }
}

#[test]
fn sensors_channels_faults_and_driver_round_trip() {
    for s in [SensorConfig::default(), SensorConfig::ideal()] {
        s.validate().unwrap();
        round_trip(&s);
    }
    let mut filtered = SensorConfig::default();
    filtered.gyro.lowpass_hz = Some(10.0);
    round_trip(&filtered);
    for c in [
        ChannelConfig::default(),
        ChannelConfig {
            period: 2e-3,
            delay: DelayModel::Uniform { lo: 0.0, hi: 0.03 },
            dropout: DropoutModel::None,
            seed: 9,
        },
        ChannelConfig {
            period: 2.5e-3,
            delay: DelayModel::ShiftedExponential {
                shift: 0.005,
                mean: 0.01,
                max: 0.04,
            },
            dropout: DropoutModel::Bernoulli {
                p: 0.2,
                max_consecutive: usize::MAX,
            },
            seed: 2,
        },
    ] {
        c.validate().unwrap();
        round_trip(&c);
    }
    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Faults {
        faults: Vec<ScheduledFault>,
    }
    let faults = Faults {
        faults: vec![
            ScheduledFault {
                at: 58.3,
                fault: SteeringFault::Stuck,
            },
            ScheduledFault {
                at: 58.3,
                fault: SteeringFault::GainLoss(0.95),
            },
            ScheduledFault {
                at: 1.0,
                fault: SteeringFault::Bias(-0.01),
            },
            ScheduledFault {
                at: 0.0,
                fault: SteeringFault::CompleteFailure,
            },
            ScheduledFault {
                at: 2.0,
                fault: SteeringFault::RateLimit(0.5),
            },
        ],
    };
    lpvev_vehicle::config::validate_faults(&faults.faults).unwrap();
    round_trip(&faults);
    let d = OptimalPreview::default();
    d.validate().unwrap();
    round_trip(&d);
    let lay = IsoDoubleLaneChange {
        width: 1.6,
        x0: 30.0,
    };
    lay.validate().unwrap();
    round_trip(&lay);
    round_trip(&RandomSteerConfig::default());
}

/// A hand-written file (the documented representation) loads.
#[test]
fn hand_written_manoeuvre_and_channel_load() {
    let m: Manoeuvre = toml::from_str(
        r#"
name = "swd"
mu = 1.0
initial_speed = 22.22
duration = 6.0
speed = "Coast"
[steering.OpenLoop.SineWithDwell]
t0 = 1.0
amplitude = 0.08
frequency = 0.7
dwell = 0.5
"#,
    )
    .unwrap();
    m.validate().unwrap();
    assert_eq!(
        m.steering,
        Steering::OpenLoop(SteerProfile::SineWithDwell {
            t0: 1.0,
            amplitude: 0.08,
            frequency: 0.7,
            dwell: 0.5
        })
    );
    assert_eq!(m.speed, SpeedProfile::Coast);
    let c: ChannelConfig = toml::from_str(
        "period = 0.0025\nseed = 1\ndelay = { Constant = 0.03 }\ndropout = { Bernoulli = { p = 0.1 } }\n",
    )
    .unwrap();
    assert_eq!(
        c.dropout,
        DropoutModel::Bernoulli {
            p: 0.1,
            max_consecutive: usize::MAX
        }
    );
}

fn invalid_field(e: VehicleError) -> (String, f64) {
    match e {
        VehicleError::InvalidParameter { field, value, .. } => (field, value),
        other => panic!("unexpected error {other}"),
    }
}

#[test]
fn unknown_keys_and_bad_values_are_rejected_by_name() {
    let good = toml::to_string(&presets::car_ch5()).unwrap();
    // A misspelt key.
    let typo = good.replacen("h_cg =", "hcg =", 1);
    let e = toml::from_str::<VehicleParams>(&typo)
        .unwrap_err()
        .to_string();
    assert!(e.contains("hcg"), "{e}");
    // Non-finite and out-of-range values parse, then fail validation by name.
    for (from, to, field, value) in [
        ("\nm = 1500.0", "\nm = nan", "m", f64::NAN),
        ("\niz = 2000.0", "\niz = -2000.0", "iz", -2000.0),
        ("\nfr = 0.012", "\nfr = 0.5", "fr", 0.5),
        (
            "\nsigma_alpha = 0.3",
            "\nsigma_alpha = inf",
            "tyre_front.sigma_alpha",
            f64::INFINITY,
        ),
    ] {
        assert!(good.contains(from), "{from}");
        let p: VehicleParams = toml::from_str(&good.replacen(from, to, 1)).unwrap();
        let (f, v) = invalid_field(p.validate().unwrap_err());
        assert_eq!(f, field);
        assert!(v.to_bits() == value.to_bits() || v == value, "{f} = {v}");
    }
    let mut m = Manoeuvre::sine_with_dwell(&presets::fwia_ch7(), 1.2, 1.0);
    m.duration = f64::NAN;
    let m: Manoeuvre = toml::from_str(&toml::to_string(&m).unwrap()).unwrap();
    assert_eq!(
        invalid_field(m.validate().unwrap_err()).0,
        "manoeuvre.duration"
    );
    let mut s = SensorConfig::default();
    s.gps.rate_hz = 0.0;
    assert_eq!(
        invalid_field(s.validate().unwrap_err()).0,
        "sensors.gps.rate_hz"
    );
    let f = [ScheduledFault {
        at: 1.0,
        fault: SteeringFault::GainLoss(-3.0),
    }];
    let (field, value) = invalid_field(lpvev_vehicle::config::validate_faults(&f).unwrap_err());
    assert_eq!((field.as_str(), value), ("faults[0].GainLoss", -3.0));
    let c = ChannelConfig {
        dropout: DropoutModel::Bernoulli {
            p: 1.5,
            max_consecutive: 4,
        },
        ..Default::default()
    };
    assert_eq!(
        invalid_field(c.validate().unwrap_err()).0,
        "channel.dropout.p"
    );
}

/// Parse-then-validate of arbitrary text never panics: 3000 random strings
/// over a TOML-ish alphabet and 3000 random edits (deletions, insertions,
/// duplications, value swaps) of valid preset and manoeuvre documents.
#[test]
fn malformed_documents_never_panic() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let alphabet: Vec<char> = "abcdefghijklmnopqrstuvwxyz_.=[]{}\"',-+0123456789einfa \n\t#"
        .chars()
        .collect();
    let try_all = |text: &str| {
        if let Ok(p) = toml::from_str::<VehicleParams>(text) {
            let _ = p.validate();
        }
        if let Ok(m) = toml::from_str::<Manoeuvre>(text) {
            let _ = m.validate();
        }
        if let Ok(s) = toml::from_str::<SensorConfig>(text) {
            let _ = s.validate();
        }
        if let Ok(c) = toml::from_str::<ChannelConfig>(text) {
            let _ = c.validate();
        }
    };
    for _ in 0..3000 {
        let n = rng.gen_range(0..200);
        let s: String = (0..n)
            .map(|_| alphabet[rng.gen_range(0..alphabet.len())])
            .collect();
        try_all(&s);
    }
    let docs = [
        toml::to_string(&presets::fwia_ch7()).unwrap(),
        toml::to_string(&Manoeuvre::ch7_s1(&presets::fwia_ch7(), 0.3)).unwrap(),
        toml::to_string(&SensorConfig::default()).unwrap(),
        toml::to_string(&ChannelConfig::default()).unwrap(),
    ];
    let mut parsed_ok = 0;
    for k in 0..3000 {
        let doc = &docs[k % docs.len()];
        let mut chars: Vec<char> = doc.chars().collect();
        for _ in 0..rng.gen_range(1..4) {
            let i = rng.gen_range(0..chars.len());
            match rng.gen_range(0..4) {
                0 => {
                    chars.remove(i);
                }
                1 => chars.insert(i, alphabet[rng.gen_range(0..alphabet.len())]),
                2 => {
                    let j = (i + rng.gen_range(1..20)).min(chars.len());
                    let piece: Vec<char> = chars[i..j].to_vec();
                    for (o, c) in piece.into_iter().enumerate() {
                        chars.insert(j + o, c);
                    }
                }
                _ => {
                    // Replace a digit by a value that is valid TOML but odd.
                    if chars[i].is_ascii_digit() {
                        let repl = ["nan", "-inf", "1e308", "-0.0", "9e-320"][rng.gen_range(0..5)];
                        chars.splice(i..i + 1, repl.chars());
                    }
                }
            }
        }
        let text: String = chars.into_iter().collect();
        if toml::from_str::<VehicleParams>(&text).is_ok()
            || toml::from_str::<Manoeuvre>(&text).is_ok()
        {
            parsed_ok += 1;
        }
        try_all(&text);
    }
    // The edits must leave some documents loadable, or the validation path
    // would not be exercised.
    assert!(parsed_ok > 100, "{parsed_ok}");
}
