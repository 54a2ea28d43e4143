//! `--sample-period` of observers of the yaw rate and the lateral
//! acceleration (`measurements = ["yaw_rate", "lateral_acceleration"]`),
//! whose output matrices `Cⱼ` differ per vertex (docs/theory/ch1.md#measurements-export):
//!
//! * the chapter-1 observer at 10 ms exports the blend form
//!   `x̂⁺ = Σ ηⱼ (Φⱼ x̂ + Γuⱼ u + Γyⱼ (y − D(η)u))` with its certificate;
//!   on a recorded drive with both outputs at 100 Hz the C step stays within
//!   the derived bound of the continuous-time observer
//!   `x̂̇ = A(η)x̂ + B(η)u + L(η)(y − D(η)u − C(η)x̂)` integrated here by RK4
//!   from the design file (products of the blends, weights of `lpvev_lpv`),
//!   and within 2 % of the signal, where the explicit-Euler step at 10 ms
//!   diverges; the Rust module (`observer_discrete()` and
//!   `observer_at(SAMPLE_PERIOD)`) gives the C numbers bit for bit;
//! * the chapter-3 observer of both outputs at 10 ms is refused: the blend
//!   error the message gives is recomputed here with `lpvev_lpv`'s
//!   exponential at the speed it names, and the period it suggests exports.

use super::*;

type M22 = [[f64; 2]; 2];

/// The continuous-time observer of two outputs of a design file.
struct TwoOutput {
    a: Vec<M22>,
    b: Vec<M22>,
    c: Vec<M22>,
    d: Vec<M22>,
    l: Vec<M22>,
    map: lpvev_lpv::SchedulingMap,
    range: (f64, f64),
}

fn m22(v: &Value) -> M22 {
    let r = rows(v);
    assert!(r.len() == 2 && r.iter().all(|x| x.len() == 2), "{v}");
    [[r[0][0], r[0][1]], [r[1][0], r[1][1]]]
}

impl TwoOutput {
    fn of(d: &Value) -> TwoOutput {
        let vs = d["vertices"].as_array().unwrap();
        let (lo, hi) = (
            d["scheduling"]["v_min_mps"].as_f64().unwrap(),
            d["scheduling"]["v_max_mps"].as_f64().unwrap(),
        );
        assert_eq!(d["scheduling"]["polytope"], "chord");
        TwoOutput {
            a: vs.iter().map(|v| m22(&v["a"])).collect(),
            b: vs.iter().map(|v| m22(&v["b"])).collect(),
            c: vs.iter().map(|v| m22(&v["c"])).collect(),
            d: vs.iter().map(|v| m22(&v["d"])).collect(),
            l: d["gains"].as_array().unwrap().iter().map(m22).collect(),
            map: lpvev_lpv::SchedulingMap::InverseSpeedTriangle {
                v_min: lo,
                v_max: hi,
            },
            range: (lo, hi),
        }
    }

    fn eta(&self, vx: f64) -> Vec<f64> {
        self.map
            .weights(&[vx.clamp(self.range.0, self.range.1)])
            .unwrap()
    }

    fn blend(ms: &[M22], eta: &[f64]) -> M22 {
        let mut out = [[0.0; 2]; 2];
        for (m, &e) in ms.iter().zip(eta) {
            for i in 0..2 {
                for k in 0..2 {
                    out[i][k] += e * m[i][k];
                }
            }
        }
        out
    }

    /// `A(η) − L(η)C(η)` (the product of the blends).
    fn frozen(&self, eta: &[f64]) -> M22 {
        let (a, l, c) = (
            Self::blend(&self.a, eta),
            Self::blend(&self.l, eta),
            Self::blend(&self.c, eta),
        );
        core::array::from_fn(|i| {
            core::array::from_fn(|k| a[i][k] - l[i][0] * c[0][k] - l[i][1] * c[1][k])
        })
    }

    /// `Aⱼ − LⱼCⱼ` of vertex `j`.
    fn vertex(&self, j: usize) -> M22 {
        self.frozen(
            &(0..self.a.len())
                .map(|k| f64::from(u8::from(k == j)))
                .collect::<Vec<_>>(),
        )
    }

    /// `y − D(η) u`.
    fn measurement(&self, eta: &[f64], u: &[f64; 2], y: &[f64; 2]) -> [f64; 2] {
        let d = Self::blend(&self.d, eta);
        core::array::from_fn(|i| y[i] - d[i][0] * u[0] - d[i][1] * u[1])
    }

    /// RK4 of `x̂̇ = A(η)x̂ + B(η)u + L(η)(ym − C(η)x̂)` over `t` in `n`
    /// substeps, inputs held.
    fn rk4(
        &self,
        eta: &[f64],
        x: [f64; 2],
        u: &[f64; 2],
        ym: &[f64; 2],
        t: f64,
        n: usize,
    ) -> [f64; 2] {
        let (f, b, l) = (
            self.frozen(eta),
            Self::blend(&self.b, eta),
            Self::blend(&self.l, eta),
        );
        let rhs = |x: &[f64; 2]| -> [f64; 2] {
            core::array::from_fn(|i| {
                f[i][0] * x[0]
                    + f[i][1] * x[1]
                    + b[i][0] * u[0]
                    + b[i][1] * u[1]
                    + l[i][0] * ym[0]
                    + l[i][1] * ym[1]
            })
        };
        let h = t / n as f64;
        let add = |x: &[f64; 2], k: &[f64; 2], s: f64| [x[0] + s * k[0], x[1] + s * k[1]];
        let mut x = x;
        for _ in 0..n {
            let k1 = rhs(&x);
            let k2 = rhs(&add(&x, &k1, h / 2.0));
            let k3 = rhs(&add(&x, &k2, h / 2.0));
            let k4 = rhs(&add(&x, &k3, h));
            for i in 0..2 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        x
    }
}

/// The design of `example` with both outputs.
fn two_output_design(dir: &Path, example_name: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(example(example_name)).unwrap();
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
    assert!(added);
    let spec = dir.join(example_name);
    std::fs::write(&spec, out).unwrap();
    let design = dir.join(format!("{example_name}.json"));
    ok(&lpvev(&["design", &s(&spec), "-o", &s(&design), "--quiet"]));
    design
}

/// The simulated drive at 100 Hz: `(vx, M_z, δ, r, a_y)` per row, with a
/// known yaw moment `M_z = 300 sin(2.3 t)` N·m.
fn recorded_two(dir: &Path, design: &Path) -> Vec<[f64; 5]> {
    let run = dir.join("run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_ch2.toml"),
        "--design",
        &s(design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let text = std::fs::read_to_string(run.join("trace.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| {
        head.iter()
            .position(|c| *c == n)
            .unwrap_or_else(|| panic!("no {n}"))
    };
    let (t, vx, dsw, r, ay) = (
        col("t_s"),
        col("vx_wheel_mps"),
        col("delta_sw_meas_rad"),
        col("r_meas_radps"),
        col("ay_meas_mps2"),
    );
    let ratio = lpvev_vehicle::presets::egv_ch2().steering_ratio;
    let mut next = 0.0;
    let mut out = Vec::new();
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        if v[t] + 1e-9 >= next {
            out.push([
                v[vx],
                300.0 * (2.3 * v[t]).sin(),
                v[dsw] / ratio,
                v[r],
                v[ay],
            ]);
            next += 0.01;
        }
    }
    out
}

const DRIVER_TWO: &str = r#"
#include <stdio.h>
#include "design.h"
/* stdin: "vx mz delta r ay" per 10 ms row; stdout: "rc xhat0 xhat1" after the step. */
int main(void) {
    double xhat[LPVEV_NX] = {0.0, 0.0};
    double vx, mz, delta, r, ay, nu[LPVEV_NY], eta[LPVEV_NV];
    while (scanf("%lf %lf %lf %lf %lf", &vx, &mz, &delta, &r, &ay) == 5) {
        double u[LPVEV_NU] = {mz, delta}, y[LPVEV_NY] = {r, ay};
        int rc;
        if (lpvev_weights(vx, eta) != 0) return 3;
#ifdef EULER
        rc = lpvev_observer_step(xhat, eta, u, y, 0.01, nu);
#else
        rc = lpvev_observer_step(xhat, eta, u, y, nu);
#endif
        printf("%d %.17g %.17g\n", rc, xhat[0], xhat[1]);
    }
    return 0;
}
"#;

const RUST_DRIVER_TWO: &str = r#"
#![allow(dead_code)]
#[path = "design.rs"]
mod design;
use std::io::BufRead;
fn main() {
    let mut a = design::observer_discrete().unwrap();
    let mut b = design::observer_at(design::SAMPLE_PERIOD).unwrap();
    for line in std::io::stdin().lock().lines() {
        let v: Vec<f64> = line.unwrap().split(' ').map(|x| x.parse().unwrap()).collect();
        let eta = design::eta(v[0]).unwrap();
        let u = [v[1], v[2]];
        let y = design::measurement(&eta, &u, &[v[3], v[4]]).unwrap();
        let ra = if a.step(&eta, &u, &y).is_ok() { 0 } else { -1 };
        let rb = if b.step(&eta, &u, &y).is_ok() { 0 } else { -1 };
        let (x, z) = (a.state(), b.state());
        println!("{ra} {:?} {:?} {rb} {:?} {:?}", x[0], x[1], z[0], z[1]);
    }
}
"#;

/// `‖M‖₂` of a 2 × 2 matrix (√λmax(MᵀM), by hand).
fn norm22(d: &M22) -> f64 {
    let g00 = d[0][0] * d[0][0] + d[1][0] * d[1][0];
    let g01 = d[0][0] * d[0][1] + d[1][0] * d[1][1];
    let g11 = d[0][1] * d[0][1] + d[1][1] * d[1][1];
    (0.5 * (g00 + g11) + (0.5 * (g00 - g11)).hypot(g01)).sqrt()
}

fn expm22(m: &M22, t: f64) -> M22 {
    let e = lpvev_lpv::lti::expm(&faer::Mat::from_fn(2, 2, |i, k| m[i][k] * t));
    [[e[(0, 0)], e[(0, 1)]], [e[(1, 0)], e[(1, 1)]]]
}

#[test]
fn two_output_observer_at_100_hz_follows_the_continuous_observer() {
    let dir = scratch("period_two");
    let design = two_output_design(&dir, "ch1_observer.toml");
    let d = json(&design);
    assert_eq!(
        d["outputs"],
        serde_json::json!(["r_meas_radps", "ay_meas_mps2"])
    );
    let obs = TwoOutput::of(&d);
    assert!(obs.c[0][1] != obs.c[1][1], "the a_y row differs per vertex");
    let log = recorded_two(&dir, &design);
    assert!(log.len() > 5000, "{} rows", log.len());

    let header = dir.join("design.h");
    let module = dir.join("design.rs");
    let o = lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--rust",
        &s(&module),
        "--sample-period",
        "10ms",
        "--json",
    ]);
    ok(&o);
    let out: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let step = &out["step"];
    assert_eq!(step["form"], "zoh_per_vertex_blend");
    let cert = &step["certificate"];
    let num = |k: &str| cert[k].as_f64().unwrap_or_else(|| panic!("{k}: {cert}"));
    let (rho, eps_phi, eps_gamma) = (
        num("contraction_per_step"),
        num("blend_error"),
        num("input_blend_error"),
    );
    assert!(num("lmi_margin") > 0.0 && rho < 1.0, "{cert}");
    let p = rows(&cert["lyapunov_p"]);
    let (m, h, o2) = (
        0.5 * (p[0][0] + p[1][1]),
        0.5 * (p[0][0] - p[1][1]),
        p[0][1],
    );
    let (pmin, pmax) = (m - h.hypot(o2), m + h.hypot(o2));
    assert!(pmin > 0.0, "P ≻ 0: {p:?}");
    // The certificate, re-checked here on Φⱼ = e^{(Aⱼ − LⱼCⱼ)T} of lpvev_lpv.
    for j in 0..obs.a.len() {
        let phi = expm22(&obs.vertex(j), 0.01);
        let s2: M22 = core::array::from_fn(|i| {
            core::array::from_fn(|k| {
                (0..2)
                    .map(|a| (0..2).map(|b| phi[a][i] * p[a][b] * phi[b][k]).sum::<f64>())
                    .sum::<f64>()
                    - p[i][k]
            })
        });
        let (mm, hh, oo) = (
            0.5 * (s2[0][0] + s2[1][1]),
            0.5 * (s2[0][0] - s2[1][1]),
            0.5 * (s2[0][1] + s2[1][0]),
        );
        assert!(mm + hh.hypot(oo) < 0.0, "vertex {j}: ΦᵀPΦ − P ⊀ 0");
    }
    let text = std::fs::read_to_string(&header).unwrap();
    assert!(
        text.contains("LPVEV_SAMPLE_PERIOD = 0.01;")
            && text.contains("LD(eta) ym (the gains on the measurement)")
            && text.contains("Certificate: P = "),
        "{text}"
    );

    // The reference: the continuous-time observer on the held inputs.
    let mut x = [0.0; 2];
    let mut reference = Vec::new();
    let mut drive = Vec::new();
    for r in &log {
        let eta = obs.eta(r[0]);
        let u = [r[1], r[2]];
        let ym = obs.measurement(&eta, &u, &[r[3], r[4]]);
        x = obs.rk4(&eta, x, &u, &ym, 0.01, 100);
        reference.push(x);
        drive.push([u[0], u[1], ym[0], ym[1]]);
    }
    let Some(cc) = find_tool("cc") else {
        eprintln!("SKIPPED: no `cc` on PATH, the exported C step was not run");
        return;
    };
    std::fs::write(dir.join("driver.c"), DRIVER_TWO).unwrap();
    let input: String = log
        .iter()
        .map(|r| format!("{:?} {:?} {:?} {:?} {:?}\n", r[0], r[1], r[2], r[3], r[4]))
        .collect();
    let c_out = run_exe(&build_c(&cc, &dir, "zoh", false), &input);
    assert_eq!(c_out.len(), log.len());
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let (mut dmax, mut emax, mut sig): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut prev = [0.0; 2];
    for ((c, x), w) in c_out.iter().zip(&reference).zip(&drive) {
        assert_eq!(c[0], 0.0, "the step succeeded");
        dmax = dmax.max(eps_phi * norm(&prev) + eps_gamma * norm(w));
        emax = emax.max(norm(&[c[1] - x[0], c[2] - x[1]]));
        sig = sig.max(norm(x));
        prev = *x;
    }
    // 1.05: the grid of 1001 speeds samples a smooth error; RK4 adds ~1e-12.
    let bound = 1.05 * (pmax / pmin).sqrt() * dmax / (1.0 - rho) + 1e-9;
    eprintln!(
        "two outputs, ZOH blend at 100 Hz vs continuous observer: max error {emax:e}, bound {bound:e}, \
         max |x_ref| {sig:e}, relative {:e}; rho {rho}, eps_phi {eps_phi:e}, eps_gamma {eps_gamma:e}",
        emax / sig
    );
    assert!(
        emax <= bound,
        "error {emax:e} above the derived bound {bound:e}"
    );
    assert!(emax <= 0.02 * sig, "error {emax:e} vs signal {sig:e}");
    assert!(sig > 1e-2, "the drive excites the observer: {sig}");

    // The explicit-Euler export at h = 10 ms diverges on the same log.
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--quiet",
    ]));
    let e_out = run_exe(&build_c(&cc, &dir, "euler", true), &input);
    let diverged = e_out
        .iter()
        .position(|c| c[0] != 0.0 || norm(&c[1..]) > 1e6 * sig);
    eprintln!("two outputs, Euler export at h = 10 ms: diverges at row {diverged:?}");
    assert!(diverged.is_some_and(|k| k < 1000), "{diverged:?}");

    // The Rust module: the C numbers bit for bit.
    let Some(exe) = rust_driver(&dir, &module, RUST_DRIVER_TWO) else {
        return;
    };
    let r_out = run_exe(&exe, &input);
    assert_eq!(r_out.len(), c_out.len());
    for (k, (r, c)) in r_out.iter().zip(&c_out).enumerate() {
        assert_eq!((r[0], r[3]), (0.0, 0.0));
        for i in 0..2 {
            assert_eq!(
                r[1 + i].to_bits(),
                c[1 + i].to_bits(),
                "row {k}: Rust {r:?} vs C {c:?}"
            );
            assert_eq!(
                r[4 + i].to_bits(),
                c[1 + i].to_bits(),
                "row {k}: observer_at {r:?} vs C {c:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_output_period_whose_blend_is_inaccurate_is_refused_with_one_that_works() {
    let dir = scratch("period_two_refused");
    let design = two_output_design(&dir, "ch3_finite_frequency_observer.toml");
    let obs = TwoOutput::of(&json(&design));
    let header = dir.join("design.h");
    let o = lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--sample-period",
        "10ms",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains(&s(&design)) && err.contains("nothing written"),
        "{err}"
    );
    assert!(!header.exists());
    // "… = 3.148e0 at vx = 3.880 m/s exceeds --max-blend-error 0.1; … at --sample-period X ms"
    let after = |key: &str| -> f64 {
        let rest = &err[err.find(key).unwrap_or_else(|| panic!("{key}: {err}")) + key.len()..];
        rest.split([' ', ';'])
            .find(|w| !w.is_empty())
            .unwrap()
            .parse()
            .unwrap_or_else(|e| panic!("{key}: {e}: {err}"))
    };
    let (reported, vx) = (after("T}‖₂ = "), after("at vx = "));
    let eta = obs.eta(vx);
    let mut blended = [[0.0; 2]; 2];
    for (j, &e) in eta.iter().enumerate() {
        let phi = expm22(&obs.vertex(j), 0.01);
        for i in 0..2 {
            for k in 0..2 {
                blended[i][k] += e * phi[i][k];
            }
        }
    }
    let exact = expm22(&obs.frozen(&eta), 0.01);
    let mine = norm22(&core::array::from_fn(|i| {
        core::array::from_fn(|k| blended[i][k] - exact[i][k])
    }));
    eprintln!("chapter-3 observer of two outputs at 10 ms: blend error {reported} at {vx} m/s, recomputed {mine}");
    // The message rounds the speed to 1 mm/s and the error to 4 digits.
    assert!(
        mine > 0.1 && (mine - reported).abs() <= 2e-3 * reported,
        "{mine} vs {reported}"
    );
    let hint = after("hold at --sample-period ");
    assert!(hint > 0.0 && hint < 10.0, "{err}");
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--sample-period",
        &format!("{hint}ms"),
        "--quiet",
    ]));
    let _ = std::fs::remove_dir_all(&dir);
}
