//! The observers' FMUs against `lpvev replay` of the same log.

use super::*;

const MAP: &str = "[time]\ncolumn = \"t\"\n[yaw_rate]\ncolumn = \"r\"\n[speed]\ncolumn = \"v\"\n\
                   [steering]\ncolumn = \"d\"\n";

/// A recorded drive: irregular intervals (5, 10 and 12 ms), the speed
/// sweeping from 2 to 45 m/s and back (beyond every design range),
/// sinusoidal steering, a yaw rate with steps and a lateral acceleration
/// `vx r` plus a ripple.  Rows `(t, r, v, d, ay)`.
fn drive(rows: usize) -> Vec<[f64; 5]> {
    let mut t = 0.0;
    (0..rows)
        .map(|k| {
            let x = k as f64 / rows as f64;
            let v = 2.0 + 43.0 * (std::f64::consts::PI * x).sin().powi(2);
            let d = 0.04 * (7.1 * x).sin() + 0.01 * ((k / 9) as f64).cos();
            let r = 0.3 * (5.3 * x).sin() + 0.02 * (((k / 13) % 3) as f64 - 1.0);
            let ay = v * r + 0.2 * (31.0 * x).sin();
            let row = [t, r, v, d, ay];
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

/// Exports `spec` as an FMU, replays a drive with `lpvev replay` and
/// steps the FMU over the same rows; returns the largest difference of
/// the estimates (asserted to be 0: the same operations in the same order).
fn fmu_equals_replay(tag: &str, spec: &str, two_outputs: bool) -> f64 {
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
    if two_outputs {
        inputs.push(var(&vars, "lateral_acceleration", "input", Some("m/s2")));
    } else {
        assert!(vars.iter().all(|v| v.name != "lateral_acceleration"));
    }
    let outputs = [
        var(&vars, "sideslip_hat", "output", Some("rad")),
        var(&vars, "yaw_rate_hat", "output", Some("rad/s")),
    ];
    assert!(xml.contains("<Unit name=\"rad/s\">"), "{xml}");
    assert!(xml.contains("fmiVersion=\"2.0\""));

    let rows = drive(900);
    let mut log = String::from("t,r,v,d,ay\n");
    for r in &rows {
        log.push_str(&format!("{},{},{},{},{}\n", r[0], r[1], r[2], r[3], r[4]));
    }
    std::fs::write(dir.join("log.csv"), log).unwrap();
    let map = if two_outputs {
        format!("{MAP}[lateral_acceleration]\ncolumn = \"ay\"\n")
    } else {
        MAP.to_string()
    };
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
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let (kb, kr) = (col("beta_hat_rad"), col("r_hat_radps"));

    let fmu_rows: Vec<Vec<f64>> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let step = rows.get(k + 1).map_or(0.0, |n| n[0] - r[0]);
            let mut row = vec![r[0], step, r[1], r[2], r[3], 0.0];
            if two_outputs {
                row.push(r[4]);
            }
            row
        })
        .collect();
    let got = run_fmu(&dir, &lib, &xml, &inputs, &outputs, &[], &fmu_rows);
    assert_eq!(got.len(), replayed.len());
    let mut max = 0.0f64;
    for (k, (g, want)) in got.iter().zip(&replayed).enumerate() {
        for (x, w) in [(g[0], want[kb]), (g[1], want[kr])] {
            assert!(x.is_finite(), "row {k}: {g:?}");
            max = max.max((x - w).abs());
        }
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
    fmu_equals_replay("ch1", &example("ch1_observer.toml"), false);
}

#[test]
fn the_chapter_3_observer_fmu_steps_as_replay_bit_for_bit() {
    if cc().is_none() {
        return;
    }
    fmu_equals_replay("ch3", &example("ch3_finite_frequency_observer.toml"), false);
}

#[test]
fn the_chapter_2_sliding_mode_observer_fmu_steps_as_replay_bit_for_bit() {
    if cc().is_none() {
        return;
    }
    fmu_equals_replay("ch2", &example("ch2_sliding_mode_observer.toml"), false);
}

#[test]
fn an_observer_of_the_lateral_acceleration_takes_it_as_an_input_and_steps_as_replay() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("ay-spec");
    let spec = two_output_spec(&dir, "ch1_observer.toml");
    fmu_equals_replay("ch1ay", &spec, true);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The example `name` with `measurements = [yaw rate, lateral
/// acceleration]` added to its `[recipe]`.
fn two_output_spec(dir: &Path, name: &str) -> String {
    let text = std::fs::read_to_string(example(name)).unwrap();
    let mut out = String::new();
    let mut added = false;
    for line in text.lines() {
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
