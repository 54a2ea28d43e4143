//! The controllers' FMUs: their outputs are the exported header's step
//! functions (called here by a C program that includes the header), and
//! the dynamic output feedback equals the `lpvev-rt` block its
//! simulations run, built here from the numbers of `design.json`.

use lpvev_rt::output_feedback::DynamicOutputFeedback;
use lpvev_rt::weights::InverseSpeedWeights;
use serde_json::Value;

use super::*;

/// Builds `main_c` (which includes `header`) and runs it on `rows`.
fn run_header(dir: &Path, header: &Path, main_c: &str, rows: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let src = dir.join("reference.c");
    std::fs::write(
        &src,
        format!(
            "#include <stdio.h>\n#include \"{}\"\n{main_c}",
            header.file_name().unwrap().to_string_lossy()
        ),
    )
    .unwrap();
    let exe = dir.join("reference");
    let o = Command::new(cc().unwrap())
        .args(["-std=c99", "-O2", "-ffp-contract=off", "-o"])
        .arg(&exe)
        .arg(&src)
        .arg("-lm")
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "cc: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text: String = rows
        .iter()
        .map(|r| r.iter().map(|x| format!("{x:?} ")).collect::<String>() + "\n")
        .collect();
    run_exe(&mut Command::new(exe), &text)
}

/// Rows `t, h, inputs…` every 10 ms: speeds from 0.5 to 45 m/s (clipped
/// at both ends), inputs large enough to saturate now and then.
fn rows(n: usize, inputs: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|k| {
            let x = k as f64 / n as f64;
            let mut r = vec![k as f64 * 0.01, if k + 1 < n { 0.01 } else { 0.0 }];
            r.push(0.5 + 44.5 * (std::f64::consts::PI * x).sin().powi(2));
            for i in 1..inputs {
                r.push(0.4 * ((3.0 + i as f64) * x * 6.0).sin() * (1.0 + i as f64 * 0.3));
            }
            r
        })
        .collect()
}

/// Exports `spec`, runs the FMU and the header on the same rows, and
/// asserts equal outputs; returns the FMU's rows.
fn controller(
    tag: &str,
    spec: &str,
    inputs: &[(&str, &str)],
    output: (&str, &str),
    main_c: &str,
    speed_first: bool,
    saturates: bool,
) -> Vec<Vec<f64>> {
    let dir = scratch(tag);
    let (_, header, fmu) = design_and_export(&dir, &example(spec), tag);
    let (xml, lib) = unpack(&dir, &fmu, tag);
    let vars = variables(&xml);
    let ins: Vec<&Var> = inputs
        .iter()
        .map(|(n, u)| var(&vars, n, "input", Some(u)))
        .collect();
    let out = var(&vars, output.0, "output", Some(output.1));
    let sat: Vec<&Var> = vars.iter().filter(|v| v.name == "saturated").collect();
    assert!(sat
        .iter()
        .all(|v| v.ty == "Boolean" && v.causality == "output"));
    let mut data = rows(400, inputs.len());
    if !speed_first {
        for r in &mut data {
            r[2] = 0.3 * (r[0] * 2.1).sin();
        }
    }
    let got = run_fmu(&dir, &lib, &xml, &ins, &[out], &sat, &data);
    let want = run_header(&dir, &header, main_c, &data);
    assert_eq!(got, want, "{tag}: the FMU differs from the header's step");
    let n = got.iter().filter(|r| r[1] == 1.0).count();
    if saturates {
        assert!(n > 0 && n < got.len(), "{tag}: {n} saturated rows");
    } else {
        assert_eq!(n, 0, "{tag}: saturated rows");
    }
    eprintln!("{tag}: FMU = header step on {} rows", got.len());
    let _ = std::fs::remove_dir_all(&dir);
    got
}

#[test]
fn the_chapter_1_state_feedback_fmu_is_the_header_step() {
    if cc().is_none() {
        return;
    }
    // The FMU's default limit (1e6 N m) does not saturate: neither does
    // the reference; the saturation is tested with chapters 6 and 7.
    let got = controller(
        "ch1sf",
        "ch1_state_feedback.toml",
        &[("speed", "m/s"), ("sideslip", "rad"), ("yaw_rate", "rad/s")],
        ("yaw_moment", "N.m"),
        "int main(void) {\n    double t, h, vx, z[2], eta[LPVEV_NV], mz;\n    int sat;\n    \
         while (scanf(\"%lf %lf %lf %lf %lf\", &t, &h, &vx, &z[0], &z[1]) == 5) {\n        \
         if (lpvev_weights(vx, eta) || lpvev_feedback_step(eta, z, -1e6, 1e6, &mz, &sat)) return 1;\n        \
         printf(\"%.17g %d\\n\", mz, sat);\n    }\n    return 0;\n}\n",
        true,
        false,
    );
    assert!(got.iter().any(|r| r[0].abs() > 1.0), "the feedback acts");
}

#[test]
fn the_chapter_6_delayed_feedback_fmu_is_the_header_step() {
    if cc().is_none() {
        return;
    }
    controller(
        "ch6",
        "ch6_delayed_feedback.toml",
        &[
            ("lateral_error", "m"),
            ("heading_error", "rad"),
            ("sideslip", "rad"),
            ("yaw_rate", "rad/s"),
        ],
        ("steering", "rad"),
        "int main(void) {\n    double t, h, x[4], delta;\n    int sat;\n    \
         while (scanf(\"%lf %lf %lf %lf %lf %lf\", &t, &h, &x[0], &x[1], &x[2], &x[3]) == 6) {\n        \
         if (lpvev_feedback_step(x, &delta, &sat)) return 1;\n        \
         printf(\"%.17g %d\\n\", delta, sat);\n    }\n    return 0;\n}\n",
        false,
        true,
    );
}

#[test]
fn the_chapter_7_input_constrained_fmu_is_the_header_step() {
    if cc().is_none() {
        return;
    }
    controller(
        "ch7",
        "ch7_input_constrained.toml",
        &[
            ("speed", "m/s"),
            ("sideslip", "rad"),
            ("yaw_rate", "rad/s"),
            ("yaw_rate_reference", "rad/s"),
        ],
        ("yaw_moment", "N.m"),
        "int main(void) {\n    double t, h, vx, beta, r, rref, xi[2], mz;\n    int sat;\n    \
         while (scanf(\"%lf %lf %lf %lf %lf %lf\", &t, &h, &vx, &beta, &r, &rref) == 6) {\n        \
         xi[0] = beta;\n        xi[1] = r - rref;\n        \
         if (lpvev_yaw_moment(vx, xi, &mz, &sat)) return 1;\n        \
         printf(\"%.17g %d\\n\", mz, sat);\n    }\n    return 0;\n}\n",
        true,
        true,
    );
}

fn m2(v: &Value) -> [[f64; 2]; 2] {
    std::array::from_fn(|i| std::array::from_fn(|j| v[i][j].as_f64().unwrap()))
}

#[test]
fn the_chapter_5_output_feedback_fmu_is_the_runtime_controller_bit_for_bit() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("ch5");
    let (design, _, fmu) = design_and_export(&dir, &example("ch5_output_feedback.toml"), "ch5");
    let (xml, lib) = unpack(&dir, &fmu, "ch5");
    let vars = variables(&xml);
    let ins = [
        var(&vars, "speed", "input", Some("m/s")),
        var(&vars, "yaw_rate_error", "input", Some("rad/s")),
    ];
    let out = var(&vars, "yaw_moment", "output", Some("N.m"));
    let data = rows(500, 2);
    let got = run_fmu(&dir, &lib, &xml, &ins, &[out], &[], &data);

    let d: Value = serde_json::from_str(&std::fs::read_to_string(&design).unwrap()).unwrap();
    let ak = std::array::from_fn(|i| std::array::from_fn(|j| m2(&d["ak"][i][j])));
    let bk = std::array::from_fn(|j| std::array::from_fn(|r| [d["bk"][j][r][0].as_f64().unwrap()]));
    let ck = std::array::from_fn(|j| [std::array::from_fn(|c| d["ck"][j][0][c].as_f64().unwrap())]);
    let dk = [[d["dk"][0][0].as_f64().unwrap()]];
    let sch = &d["scheduling"];
    let w = InverseSpeedWeights::new(
        sch["v_min_mps"].as_f64().unwrap(),
        sch["v_max_mps"].as_f64().unwrap(),
    )
    .unwrap();
    let mut k = DynamicOutputFeedback::<f64, 2, 1, 1, 2>::new(ak, bk, ck, dk, 0.01).unwrap();
    let mut max = 0.0f64;
    for (r, g) in data.iter().zip(&got) {
        let u = k.step(&w.weights(r[2]).unwrap(), &[r[3]]).unwrap();
        max = max.max((u[0] - g[0]).abs());
    }
    assert!(got.iter().any(|g| g[0].abs() > 1.0), "the controller acts");
    eprintln!(
        "ch5: max |FMU - lpvev-rt| = {max:e} over {} rows",
        got.len()
    );
    assert_eq!(max, 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}
