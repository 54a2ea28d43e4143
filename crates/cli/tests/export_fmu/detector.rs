//! The chapter-4 fault detector's FMU against `lpvev replay --threshold
//! --warmup` of the same log: the FMU's outputs at the end of the step
//! from `t_k` (the decision on the sample of `t_k`) are replay's row `k`.

use super::*;

const MAP: &str = "[time]\ncolumn = \"t\"\n[yaw_rate]\ncolumn = \"r\"\n[speed]\ncolumn = \"v\"\n\
                   [steering]\ncolumn = \"d\"\n";

fn replay(dir: &Path, design: &Path, out: &str, extra: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    let run = dir.join(out);
    let mut args = vec![
        "replay".to_string(),
        s(&dir.join("log.csv")),
        "--design".into(),
        s(design),
        "--map".into(),
        s(&dir.join("map.toml")),
        "-o".into(),
        s(&run),
        "--quiet".into(),
    ];
    args.extend(extra.iter().map(|x| x.to_string()));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(&lpvev(&refs));
    let text = std::fs::read_to_string(run.join("replay.csv")).unwrap();
    let mut lines = text.lines();
    let h = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (h, rows)
}

#[test]
fn the_detector_fmu_decides_each_sample_as_replay_bit_for_bit() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("ch4");
    let (design, _, fmu) = design_and_export(&dir, &example("ch4_fault_detector.toml"), "ch4");
    let (xml, lib) = unpack(&dir, &fmu, "ch4");
    let vars = variables(&xml);
    let inputs = [
        var(&vars, "steering", "input", Some("rad")),
        var(&vars, "yaw_rate", "input", Some("rad/s")),
        var(&vars, "speed", "input", Some("m/s")),
    ];
    let reals = [
        var(&vars, "residual", "output", Some("rad/s")),
        var(&vars, "J", "output", Some("rad2/s2")),
    ];
    let alarm = var(&vars, "alarm", "output", None);
    assert_eq!(alarm.ty, "Boolean");
    let threshold = var(&vars, "threshold", "parameter", Some("rad2/s2"));
    let warmup = var(&vars, "warmup", "parameter", Some("s"));

    // A drive whose yaw rate departs from the healthy response halfway
    // (a stuck actuator seen by the gyro), irregular 8/10/12 ms rows.
    let mut t = 0.0;
    let mut log = String::from("t,r,v,d\n");
    let mut rows = Vec::new();
    for k in 0..700 {
        let x = k as f64 / 700.0;
        let v = 4.0 + 30.0 * (std::f64::consts::PI * x).sin().powi(2);
        let d = 0.03 * (9.0 * x).sin();
        let r = 0.5 * d * v / 3.0 + if x > 0.5 { 0.05 } else { 0.0 };
        let row: Vec<f64> = [t, r, v, d]
            .iter()
            .map(|x| format!("{x}").parse().unwrap())
            .collect();
        log.push_str(&format!("{},{},{},{}\n", row[0], row[1], row[2], row[3]));
        rows.push(row);
        t += [0.008, 0.01, 0.012][k % 3];
    }
    std::fs::write(dir.join("log.csv"), log).unwrap();
    std::fs::write(dir.join("map.toml"), MAP).unwrap();
    let (h, free) = replay(&dir, &design, "free", &[]);
    let kj = h.iter().position(|c| c == "j_rad2ps2").unwrap();
    let th = free[450][kj];
    let (h, replayed) = replay(
        &dir,
        &design,
        "run",
        &["--threshold", &format!("{th:?}"), "--warmup", "0.5"],
    );
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let (kr, kj, ka) = (col("residual_radps"), col("j_rad2ps2"), col("alarm"));

    let fmu_rows: Vec<Vec<f64>> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let step = rows.get(k + 1).map_or(0.0, |n| n[0] - r[0]);
            vec![r[0], step, r[3], r[1], r[2]]
        })
        .collect();
    let got = run_fmu_with(
        &dir,
        &lib,
        &xml,
        (&inputs, &reals, &[alarm]),
        &[(threshold, th), (warmup, 0.5)],
        &fmu_rows,
    );
    assert_eq!(got.len(), replayed.len());
    assert_eq!(got[0], [0.0, 0.0, 0.0], "no decision before the first step");
    let mut max = 0.0f64;
    for k in 0..replayed.len() - 1 {
        let (g, w) = (&got[k + 1], &replayed[k]);
        max = max.max((g[0] - w[kr]).abs()).max((g[1] - w[kj]).abs());
        assert_eq!(g[2], w[ka], "alarm of row {k}");
    }
    let alarms = replayed.iter().filter(|r| r[ka] == 1.0).count();
    assert!(
        alarms > 10 && alarms < replayed.len() - 10,
        "{alarms} alarms"
    );
    eprintln!(
        "ch4: max |FMU - replay| = {max:e} over {} rows, {alarms} alarms",
        replayed.len()
    );
    assert_eq!(max, 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}
