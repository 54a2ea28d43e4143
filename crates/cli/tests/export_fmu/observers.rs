//! The observers' FMUs against `lpvev replay` of the same log.

use super::*;

const MAP: &str = "[time]\ncolumn = \"t\"\n[yaw_rate]\ncolumn = \"r\"\n[speed]\ncolumn = \"v\"\n\
                   [steering]\ncolumn = \"d\"\n";

/// A recorded drive: irregular intervals (5, 10 and 12 ms), the speed
/// sweeping from 2 to 45 m/s and back (beyond every design range),
/// sinusoidal steering, a yaw rate with steps, a lateral acceleration
/// `vx r` plus a ripple, a roll rate with an offset (a gyro bias) and a
/// GNSS receiver's lateral velocity held between samples (a new one
/// every 9 rows, none for rows 400 to 480: the receiver goes silent).
/// Rows `(t, r, v, d, ay, p, g)`.
fn drive(rows: usize) -> Vec<[f64; 7]> {
    let mut g = 0.0;
    let mut t = 0.0;
    (0..rows)
        .map(|k| {
            let x = k as f64 / rows as f64;
            let v = 2.0 + 43.0 * (std::f64::consts::PI * x).sin().powi(2);
            let d = 0.04 * (7.1 * x).sin() + 0.01 * ((k / 9) as f64).cos();
            let r = 0.3 * (5.3 * x).sin() + 0.02 * (((k / 13) % 3) as f64 - 1.0);
            let ay = v * r + 0.2 * (31.0 * x).sin();
            let p = 0.004 * ay * (3.0 * x).cos() + 0.01;
            if k % 9 == 0 && !(400..480).contains(&k) {
                g = 0.4 * (2.3 * x).sin() + 0.01 * (k / 9) as f64;
            }
            let row = [t, r, v, d, ay, p, g];
            t += [0.005, 0.01, 0.012][k % 3];
            // The CSV's decimal text read back, as replay reads it.
            row.map(|x| format!("{x}").parse().unwrap())
        })
        .collect()
}

/// The rows of a CSV written by lpvev, by column name.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let h = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (h, rows)
}

/// What an observer's FMU takes beside the yaw rate, speed, steering and
/// yaw moment, and what it gives beside `sideslip_hat`, `yaw_rate_hat`.
#[derive(Clone, Copy, Debug, Default)]
struct Case {
    /// The lateral acceleration is measured (an input).
    ay: bool,
    /// A kinematic blend: the `sideslip_observer` output (replay's
    /// `beta_observer_rad`), `sideslip_hat` the blended estimate.
    blend: bool,
    /// The roll-gravity correction: the `roll_rate` input.
    roll: bool,
    /// The GNSS anchor: the `gnss_lateral_velocity` and `gnss_latency`
    /// inputs, replay's `[gnss]` table.
    gnss: bool,
}

/// The receiver's latency [s] of the drive: longer than its period, so
/// that a sample meets a history its predecessor corrected.
const LATENCY: f64 = 0.2;

/// Exports `spec` as an FMU, replays a drive with `lpvev replay` and
/// steps the FMU over the same rows; returns the largest difference of
/// the estimates (asserted to be 0: the same operations in the same order).
fn fmu_equals_replay(tag: &str, spec: &str, case: Case) -> f64 {
    let dir = scratch(tag);
    let (design, _, fmu) = design_and_export(&dir, spec, tag);
    let (xml, lib) = unpack(&dir, &fmu, tag);
    let vars = variables(&xml);
    let mut inputs = vec![
        var(&vars, "yaw_rate", "input", Some("rad/s")),
        var(&vars, "speed", "input", Some("m/s")),
        var(&vars, "steering", "input", Some("rad")),
        var(&vars, "yaw_moment", "input", Some("N.m")),
    ];
    let absent = |name: &str| assert!(vars.iter().all(|v| v.name != name), "{name} in {vars:?}");
    if case.ay {
        inputs.push(var(&vars, "lateral_acceleration", "input", Some("m/s2")));
    } else {
        absent("lateral_acceleration");
    }
    if case.roll {
        inputs.push(var(&vars, "roll_rate", "input", Some("rad/s")));
    } else {
        absent("roll_rate");
    }
    if case.gnss {
        inputs.push(var(&vars, "gnss_lateral_velocity", "input", Some("m/s")));
        inputs.push(var(&vars, "gnss_latency", "input", Some("s")));
    } else {
        absent("gnss_lateral_velocity");
        absent("gnss_latency");
    }
    let mut outputs = vec![
        var(&vars, "sideslip_hat", "output", Some("rad")),
        var(&vars, "yaw_rate_hat", "output", Some("rad/s")),
    ];
    if case.blend {
        outputs.push(var(&vars, "sideslip_observer", "output", Some("rad")));
    } else {
        absent("sideslip_observer");
    }
    assert!(xml.contains("<Unit name=\"rad/s\">"), "{xml}");
    assert!(xml.contains("fmiVersion=\"2.0\""));

    let rows = drive(900);
    let mut log = String::from("t,r,v,d,ay,p,g\n");
    for r in &rows {
        log.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r[0], r[1], r[2], r[3], r[4], r[5], r[6]
        ));
    }
    std::fs::write(dir.join("log.csv"), log).unwrap();
    let mut map = MAP.to_string();
    if case.ay {
        map.push_str("[lateral_acceleration]\ncolumn = \"ay\"\n");
    }
    if case.roll {
        map.push_str("[roll_rate]\ncolumn = \"p\"\n");
    }
    if case.gnss {
        map.push_str(&format!(
            "[gnss]\ncolumn = \"g\"\nunit = \"m/s\"\nlatency = {LATENCY:?}\n"
        ));
    }
    std::fs::write(dir.join("map.toml"), map).unwrap();
    ok(&lpvev(&[
        "replay",
        &s(&dir.join("log.csv")),
        "--design",
        &s(&design),
        "--map",
        &s(&dir.join("map.toml")),
        "-o",
        &s(&dir.join("run")),
        "--quiet",
    ]));
    let (h, replayed) = table(&dir.join("run/replay.csv"));
    let col = |n: &str| {
        h.iter()
            .position(|c| c == n)
            .unwrap_or_else(|| panic!("no {n} in {h:?}"))
    };
    let mut want_cols = vec![col("beta_hat_rad"), col("r_hat_radps")];
    if case.blend {
        want_cols.push(col("beta_observer_rad"));
    }
    let kb = want_cols[0];

    let fmu_rows: Vec<Vec<f64>> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let step = rows.get(k + 1).map_or(0.0, |n| n[0] - r[0]);
            let mut row = vec![r[0], step, r[1], r[2], r[3], 0.0];
            if case.ay {
                row.push(r[4]);
            }
            if case.roll {
                row.push(r[5]);
            }
            if case.gnss {
                row.extend([r[6], LATENCY]);
            }
            row
        })
        .collect();
    let got = run_fmu(&dir, &lib, &xml, &inputs, &outputs, &[], &fmu_rows);
    assert_eq!(got.len(), replayed.len());
    let mut max = 0.0f64;
    let mut first = None;
    for (k, (g, want)) in got.iter().zip(&replayed).enumerate() {
        assert_eq!(g.len(), want_cols.len(), "row {k}: {g:?}");
        for (x, &c) in g.iter().zip(&want_cols) {
            assert!(x.is_finite(), "row {k}: {g:?}");
            max = max.max((x - want[c]).abs());
            if *x != want[c] && first.is_none() {
                first = Some((k, h[c].clone(), *x, want[c]));
            }
        }
    }
    if let Some((k, c, x, w)) = &first {
        eprintln!("{tag}: first difference at row {k}, {c}: FMU {x:?}, replay {w:?}");
    }
    if let Some(kk) = h.iter().position(|c| c == "kappa_1ps") {
        // The sliding-mode observer: steps injecting and inside the dead zone.
        let active = replayed.iter().filter(|r| r[kk] > 0.0).count();
        assert!(
            active > 10 && active + 10 < replayed.len(),
            "{active} steps with κ > 0"
        );
        eprintln!("{tag}: {active} of {} steps inject (κ > 0)", replayed.len());
    }
    let moving = replayed.iter().any(|r| r[kb].abs() > 1e-3);
    assert!(moving, "the drive excites the observer");
    if case.blend {
        // The blend moves the estimate away from the observer's own.
        let ko = want_cols[2];
        let apart = replayed
            .iter()
            .map(|r| (r[kb] - r[ko]).abs())
            .fold(0.0f64, f64::max);
        assert!(
            apart > 1e-3,
            "{tag}: blend and observer differ by {apart:e} at most"
        );
    }
    if case.roll {
        // The roll correction changes the reading the steps use.
        let (km, kc) = (col("ay_meas_mps2"), col("ay_corrected_mps2"));
        let moved = replayed
            .iter()
            .map(|r| (r[km] - r[kc]).abs())
            .fold(0.0f64, f64::max);
        assert!(
            moved > 1e-3,
            "{tag}: the roll correction moves a_y by {moved:e} at most"
        );
    }
    if case.gnss {
        // The receiver's samples move the estimate: held at its first
        // value (one sample, at the first step), the FMU gives another.
        let first = rows[0][6];
        let held: Vec<Vec<f64>> = fmu_rows
            .iter()
            .map(|r| {
                let mut r = r.clone();
                let n = r.len();
                r[n - 2] = first;
                r
            })
            .collect();
        let other = run_fmu(&dir, &lib, &xml, &inputs, &outputs, &[], &held);
        let moved = other
            .iter()
            .zip(&got)
            .map(|(a, b)| (a[0] - b[0]).abs())
            .fold(0.0f64, f64::max);
        assert!(
            moved > 1e-3,
            "{tag}: the receiver moves the estimate by {moved:e} at most"
        );
        eprintln!("{tag}: the receiver's samples move sideslip_hat by {moved:.3e} rad at most");
    }
    eprintln!(
        "{tag}: max |FMU - replay| = {max:e} over {} rows",
        got.len()
    );
    assert_eq!(max, 0.0, "{tag}: the FMU differs from replay by {max:e}");
    let _ = std::fs::remove_dir_all(&dir);
    max
}

#[test]
fn the_chapter_1_observer_fmu_steps_as_replay_bit_for_bit() {
    if cc().is_none() {
        return;
    }
    fmu_equals_replay("ch1", &example("ch1_observer.toml"), Case::default());
}

#[test]
fn the_chapter_3_observer_fmu_steps_as_replay_bit_for_bit() {
    if cc().is_none() {
        return;
    }
    fmu_equals_replay(
        "ch3",
        &example("ch3_finite_frequency_observer.toml"),
        Case::default(),
    );
}

#[test]
fn the_chapter_2_sliding_mode_observer_fmu_steps_as_replay_bit_for_bit() {
    if cc().is_none() {
        return;
    }
    fmu_equals_replay(
        "ch2",
        &example("ch2_sliding_mode_observer.toml"),
        Case::default(),
    );
}

#[test]
fn an_observer_of_the_lateral_acceleration_takes_it_as_an_input_and_steps_as_replay() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("ay-spec");
    let spec = two_output_spec(&dir, "ch1_observer.toml");
    let ay = Case {
        ay: true,
        ..Case::default()
    };
    fmu_equals_replay("ch1ay", &spec, ay);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The example `name` with `measurements = [yaw rate, lateral
/// acceleration]` added to its `[recipe]` (the sliding-mode observer's
/// `k_min`, `k_max` removed: it is designed with exact weights then).
fn two_output_spec(dir: &Path, name: &str) -> String {
    let text = std::fs::read_to_string(example(name)).unwrap();
    let mut out = String::new();
    let mut added = false;
    for line in text.lines() {
        if line.starts_with("k_min") || line.starts_with("k_max") {
            continue;
        }
        out.push_str(line);
        out.push('\n');
        if line.starts_with("kind = ") && !added {
            out.push_str("measurements = [\"yaw_rate\", \"lateral_acceleration\"]\n");
            added = true;
        }
    }
    assert!(added, "{name}: no `kind = ` line");
    let path = dir.join(name);
    std::fs::write(&path, out).unwrap();
    s(&path)
}

#[test]
fn a_sliding_mode_observer_of_the_lateral_acceleration_steps_as_replay_bit_for_bit() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("ay-smo-spec");
    let spec = two_output_spec(&dir, "ch2_sliding_mode_observer.toml");
    let ay = Case {
        ay: true,
        ..Case::default()
    };
    fmu_equals_replay("ch2ay", &spec, ay);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The example `name` (a spec without a `[vehicle]`) on the preset sedan.
fn preset_spec(dir: &Path, name: &str) -> String {
    let text = std::fs::read_to_string(example(name)).unwrap();
    let path = dir.join(name);
    std::fs::write(
        &path,
        format!("[vehicle]\npreset = \"sedan_c_class\"\n{text}"),
    )
    .unwrap();
    s(&path)
}

#[test]
fn a_blended_observer_gives_the_blended_estimate_of_replay_bit_for_bit() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("blend-spec");
    let spec = preset_spec(&dir, "observer_from_log_blend.toml");
    let blend = Case {
        ay: true,
        blend: true,
        roll: false,
        gnss: false,
    };
    fmu_equals_replay("blend", &spec, blend);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_blended_observer_with_the_roll_correction_takes_the_roll_rate_and_steps_as_replay() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("blend-roll-spec");
    let spec = preset_spec(&dir, "observer_from_log_blend_roll.toml");
    let roll = Case {
        ay: true,
        blend: true,
        roll: true,
        gnss: false,
    };
    fmu_equals_replay("blendroll", &spec, roll);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_blended_sliding_mode_observer_with_the_roll_correction_steps_as_replay() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("smo-blend-roll-spec");
    let spec = two_output_spec(&dir, "ch2_sliding_mode_observer.toml");
    let text = std::fs::read_to_string(&spec).unwrap().replacen(
        "measurements = ",
        "kinematic_crossover = 2.0\nkinematic_scale = 1.07\nroll_crossover = 0.5\nroll_gradient = 0.00834\nmeasurements = ",
        1,
    );
    std::fs::write(&spec, text).unwrap();
    let roll = Case {
        ay: true,
        blend: true,
        roll: true,
        gnss: false,
    };
    fmu_equals_replay("smoblendroll", &spec, roll);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `spec` with the GNSS anchor `extra` after its `kinematic_crossover`.
fn with_gnss(spec: &str, extra: &str) {
    let text = std::fs::read_to_string(spec).unwrap();
    let (at, _) = text
        .match_indices("kinematic_crossover")
        .next()
        .expect("a blended spec");
    let end = at + text[at..].find('\n').unwrap() + 1;
    std::fs::write(spec, format!("{}{extra}{}", &text[..end], &text[end..])).unwrap();
}

#[test]
fn a_blended_observer_with_a_gnss_anchor_takes_the_receiver_and_steps_as_replay() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("blend-gnss-spec");
    let spec = preset_spec(&dir, "observer_from_log_blend.toml");
    // A timeout shorter than the drive's silence: fresh and silent steps.
    with_gnss(&spec, "gnss_crossover = 0.5\ngnss_timeout = 0.3\n");
    let gnss = Case {
        ay: true,
        blend: true,
        roll: false,
        gnss: true,
    };
    fmu_equals_replay("blendgnss", &spec, gnss);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_blended_sliding_mode_observer_with_the_roll_correction_and_a_gnss_anchor_steps_as_replay() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("smo-blend-roll-gnss-spec");
    let spec = two_output_spec(&dir, "ch2_sliding_mode_observer.toml");
    let text = std::fs::read_to_string(&spec).unwrap().replacen(
        "measurements = ",
        "kinematic_crossover = 2.0\nkinematic_scale = 1.07\nroll_crossover = 0.5\nroll_gradient = 0.00834\nmeasurements = ",
        1,
    );
    std::fs::write(&spec, text).unwrap();
    with_gnss(&spec, "gnss_crossover = 0.8\n");
    let all = Case {
        ay: true,
        blend: true,
        roll: true,
        gnss: true,
    };
    fmu_equals_replay("smoblendrollgnss", &spec, all);
    let _ = std::fs::remove_dir_all(&dir);
}
