//! The chapter 6 and 7 exports reproduce the runtime's saturated state
//! feedback and scheduled saturated yaw moment.

use super::*;

#[test]
fn chapter_6_export_reproduces_the_saturated_state_feedback() {
    let dir = scratch("ch6");
    let d = design_and_export(&dir, "ch6_delayed_feedback.toml", "ch6");
    let k: Vec<f64> = d["gains"][0][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(k.len(), 4);
    let dmax = lpvev_vehicle::presets::car_ch6().steering.delta_max;
    let header = std::fs::read_to_string(dir.join("ch6.h")).unwrap();
    assert!(
        header.contains(&format!("LPVEV_DELTA_MAX = {dmax:?};")),
        "{header}"
    );
    assert!(header.contains("LPVEV_TAU_MAX = 0.04;"), "{header}");
    // Recorded states [e, e_ψ, β, r]: small, mixed-sign, and two far off
    // the path whose K x exceeds ±δ_max.
    let states: Vec<Vec<f64>> = vec![
        vec![0.0, 0.0, 0.0, 0.0],
        vec![0.12, -0.015, 0.004, 0.03],
        vec![-0.4, 0.02, -0.01, -0.05],
        vec![1.3, 0.11, 0.02, 0.2],
        vec![12.0, 0.3, 0.05, 0.4],
        vec![-9.5, -0.25, -0.04, -0.35],
    ];
    let rt = Feedback::new([[[k[0], k[1], k[2], k[3]]]], [-dmax], [dmax]).unwrap();
    let mut want = Vec::new();
    for x in &states {
        let v: f64 = k.iter().zip(x).map(|(a, b)| a * b).sum();
        let u = v.clamp(-dmax, dmax);
        let c = rt.step(&[1.0], &[x[0], x[1], x[2], x[3]]).unwrap();
        close(c.u[0], u, "lpvev-rt step");
        assert_eq!(c.saturated, v.abs() > dmax);
        want.push((u, v.abs() > dmax));
    }
    assert!(want.iter().filter(|w| w.1).count() >= 2, "saturated inputs");
    assert!(want.iter().filter(|w| !w.1).count() >= 3, "linear inputs");
    let input = rows(&states);
    let check = |out: Vec<Vec<f64>>, what: &str| {
        assert_eq!(out.len(), states.len(), "{what}");
        for (i, (line, w)) in out.iter().zip(&want).enumerate() {
            close(line[0], w.0, &format!("{what} state {i}"));
            assert_eq!(line[1] != 0.0, w.1, "{what} state {i}: saturated flag");
        }
    };
    // Every function is `static inline`: a file that includes the header
    // and uses none of them builds with -Wall -Werror.
    if let Some(out) = run_c(
        &dir,
        "ch6_unused",
        "#include \"ch6.h\"\nint main(void) { return 0; }\n",
        "",
    ) {
        assert!(out.is_empty());
    }
    if let Some(out) = run_c(
        &dir,
        "ch6",
        "#include <stdio.h>\n#include \"ch6.h\"\n\
         int main(void) {\n  double x[LPVEV_NX], delta;\n  int sat;\n\
         while (scanf(\"%lf %lf %lf %lf\", &x[0], &x[1], &x[2], &x[3]) == 4) {\n\
         if (lpvev_feedback_step(x, &delta, &sat)) return 3;\n\
         printf(\"%.17g %d\\n\", delta, sat);\n  }\n\
         x[0] = NAN;\n  if (lpvev_feedback_step(x, &delta, &sat) != -1) return 4;\n  return 0;\n}\n",
        &input,
    ) {
        check(out, "C");
    }
    if let Some(out) = run_rust(
        &dir,
        "ch6",
        "#[path = \"ch6.rs\"]\nmod ch6;\nuse std::io::BufRead;\n\
         fn main() {\n    let f = ch6::feedback().unwrap();\n\
         for l in std::io::stdin().lock().lines() {\n        \
         let x: Vec<f64> = l.unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect();\n        \
         let c = f.step(&[1.0], &[x[0], x[1], x[2], x[3]]).unwrap();\n        \
         println!(\"{:?} {}\", c.u[0], u8::from(c.saturated));\n    }\n    \
         assert!(ch6::TAU_MAX > 0.0 && ch6::SAMPLE_PERIOD > 0.0 && ch6::DESIGN_SPEED >= ch6::V_MIN);\n}\n",
        &input,
    ) {
        check(out, "Rust module");
    }
}

#[test]
fn chapter_7_export_reproduces_the_scheduled_saturated_yaw_moment() {
    let dir = scratch("ch7");
    let d = design_and_export(&dir, "ch7_input_constrained.toml", "ch7");
    let gains: Vec<[f64; 2]> = d["gains"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| [g[0][0].as_f64().unwrap(), g[0][1].as_f64().unwrap()])
        .collect();
    assert_eq!(gains.len(), 4);
    let u_max = d["u_max"].as_f64().unwrap();
    let (lo, hi) = (
        d["scheduling"]["v_min_mps"].as_f64().unwrap(),
        d["scheduling"]["v_max_mps"].as_f64().unwrap(),
    );
    assert!(d["scheduling"]["map"]
        .as_str()
        .unwrap()
        .starts_with("InverseSpeedRectangle"));
    let map = SchedulingMap::InverseSpeedRectangle {
        v_min: lo,
        v_max: hi,
    };
    let model = DesignData::default();
    // Recorded inputs (vx, β, r − r_r, δ, μ): below the fade, in the fade,
    // below / inside / above the scheduling range, and saturated moments.
    let inputs: Vec<Vec<f64>> = vec![
        vec![0.5, 0.01, 0.02, 0.05, 1.0],
        vec![2.0, -0.02, 0.05, 0.1, 0.8],
        vec![4.0, 0.005, -0.03, -0.04, 1.0],
        vec![9.3, 0.012, -0.08, 0.03, 0.3],
        vec![17.0, -0.004, 0.11, -0.02, 1.0],
        vec![27.5, 0.02, 0.06, 0.01, 0.5],
        vec![38.0, -0.01, -0.02, 0.005, 1.0],
        vec![20.0, 0.3, -0.9, 0.08, 1.0],
        vec![12.0, -0.25, 0.8, -0.1, 0.6],
        // Saturated inside the fade: fade · sat(v) = 0.75 u_max, not sat(fade · v).
        vec![2.5, 0.3, -0.9, 0.05, 1.0],
    ];
    let k: [[[f64; 2]; 1]; 4] = std::array::from_fn(|i| [gains[i]]);
    let rt = Feedback::new(k, [-u_max], [u_max]).unwrap();
    let mut want = Vec::new();
    for x in &inputs {
        let (vx, xi, delta, mu) = (x[0], [x[1], x[2]], x[3], x[4]);
        let eta = map.weights(&[vx.clamp(lo, hi)]).unwrap();
        let v: f64 = (0..4)
            .map(|i| eta[i] * (gains[i][0] * xi[0] + gains[i][1] * xi[1]))
            .sum();
        let fade = ((vx - 1.0) / 2.0).clamp(0.0, 1.0);
        let u = v.clamp(-u_max, u_max);
        let c = rt.step(&[eta[0], eta[1], eta[2], eta[3]], &xi).unwrap();
        close(c.u[0], u, "lpvev-rt step");
        want.push((
            fade * u,
            v.abs() > u_max,
            model.yaw_reference(vx, delta, Some(mu)),
        ));
    }
    assert!(want.iter().filter(|w| w.1).count() >= 3, "saturated inputs");
    assert!(want.iter().filter(|w| !w.1).count() >= 5, "linear inputs");
    let input = rows(&inputs);
    let check = |out: Vec<Vec<f64>>, what: &str| {
        assert_eq!(out.len(), inputs.len(), "{what}");
        for (i, (line, w)) in out.iter().zip(&want).enumerate() {
            close(line[0], w.0, &format!("{what} input {i}: M_z"));
            assert_eq!(line[1] != 0.0, w.1, "{what} input {i}: saturated flag");
            close(line[2], w.2, &format!("{what} input {i}: r_r"));
        }
    };
    // Every function is `static inline`: a file that includes the header
    // and uses none of them builds with -Wall -Werror.
    if let Some(out) = run_c(
        &dir,
        "ch7_unused",
        "#include \"ch7.h\"\nint main(void) { return 0; }\n",
        "",
    ) {
        assert!(out.is_empty());
    }
    if let Some(out) = run_c(
        &dir,
        "ch7",
        "#include <stdio.h>\n#include \"ch7.h\"\n\
         int main(void) {\n  double vx, xi[LPVEV_NX], delta, mu, mz;\n  int sat;\n\
         while (scanf(\"%lf %lf %lf %lf %lf\", &vx, &xi[0], &xi[1], &delta, &mu) == 5) {\n\
         if (lpvev_yaw_moment(vx, xi, &mz, &sat)) return 3;\n\
         printf(\"%.17g %d %.17g\\n\", mz, sat, lpvev_yaw_reference(vx, delta, mu));\n  }\n\
         if (lpvev_yaw_moment(NAN, xi, &mz, &sat) != -1) return 4;\n  return 0;\n}\n",
        &input,
    ) {
        check(out, "C");
    }
    if let Some(out) = run_rust(
        &dir,
        "ch7",
        "#[path = \"ch7.rs\"]\nmod ch7;\nuse std::io::BufRead;\n\
         fn main() {\n    let f = ch7::feedback().unwrap();\n\
         for l in std::io::stdin().lock().lines() {\n        \
         let x: Vec<f64> = l.unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect();\n        \
         let c = f.step(&ch7::eta(x[0]).unwrap(), &[x[1], x[2]]).unwrap();\n        \
         println!(\"{:?} {} {:?}\", ch7::fade(x[0]) * c.u[0], u8::from(c.saturated), ch7::yaw_reference(x[0], x[3], x[4]));\n    }\n    \
         assert!(ch7::GAMMA > 0.0 && ch7::GAMMA1 > 0.0 && ch7::U_MAX > 0.0);\n}\n",
        &input,
    ) {
        check(out, "Rust module");
    }
}
