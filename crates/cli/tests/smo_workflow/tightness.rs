//! `design --json` of the chapter-2 example prints `gamma_over_true_peak`
//! equal to γ* over a sweep written here (docs/theory/ch2.md#tightness):
//! the frozen error systems `(Σ α̂ᵢkᵢAᵢ − L C, [Σ α̂ᵢ(kᵢ − 1)B₁ᵢ, −L D], [1 0])`
//! rebuilt from the design file (rectangle weights by hand, `L = F⁻¹ L̂`
//! by the 2 × 2 inverse, `D = 1`) at every `k` corner of `k_range`, `σ̄`
//! on a log frequency grid, on every fifth speed of the 201-speed grid.

use super::*;

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// `max σ̄` over `freqs` of `z = e_β` for `ė = M e + B ν` (2 states, 2 inputs).
fn sigma_peak(m: [[f64; 2]; 2], b: [[f64; 2]; 2], freqs: &[f64]) -> f64 {
    let mut peak: f64 = 0.0;
    for &w in freqs {
        let (p, q) = (-m[0][0], -m[1][1]);
        let det = (p * q - w * w - m[0][1] * m[1][0], w * (p + q));
        let d2 = det.0 * det.0 + det.1 * det.1;
        // First row of (jωI − M)⁻¹ times det: [jω − m₁₁, m₀₁].
        let s2: f64 = (0..2)
            .map(|c| {
                let z = (q * b[0][c] + m[0][1] * b[1][c], w * b[0][c]);
                (z.0 * z.0 + z.1 * z.1) / d2
            })
            .sum();
        peak = peak.max(s2.sqrt());
    }
    peak
}

#[test]
fn design_json_reports_gamma_over_the_true_peak_of_a_rebuilt_sweep() {
    let out = scratch("smo_tightness").join("design.json");
    let o = lpvev(&[
        "design",
        &example("ch2_sliding_mode_observer.toml"),
        "-o",
        &s(&out),
        "--json",
    ]);
    ok(&o);
    let line: Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    let d = json(&out);
    let (lo, hi) = (
        d["scheduling"]["v_min_mps"].as_f64().unwrap(),
        d["scheduling"]["v_max_mps"].as_f64().unwrap(),
    );
    let kr = [
        d["k_range"][0].as_f64().unwrap(),
        d["k_range"][1].as_f64().unwrap(),
    ];
    let verts: Vec<&Value> = d["vertices"].as_array().unwrap().iter().collect();
    let (a, b1): (Vec<_>, Vec<_>) = verts
        .iter()
        .map(|v| (rows(&v["a"]), rows(&v["b1"])))
        .unzip();
    let f: Vec<_> = d["f"].as_array().unwrap().iter().map(rows).collect();
    let lh: Vec<_> = d["gains"].as_array().unwrap().iter().map(rows).collect();
    let c = rows(&d["c"]);
    let mut corners: Vec<[f64; 4]> = (0..16)
        .map(|code| core::array::from_fn(|i| kr[(code >> i) & 1]))
        .collect();
    corners.push([1.0; 4]);
    let mut freqs = vec![0.0];
    freqs.extend((0..1400).map(|k| 10f64.powf(-3.0 + 7.0 * k as f64 / 1399.0)));
    let (ra, rb) = (1.0 / hi, 1.0 / lo);
    let mut peak: f64 = 0.0;
    for sp in (0..201).step_by(5) {
        let vx = lo + (hi - lo) * sp as f64 / 200.0;
        let t1 = (1.0 / vx - ra) / (rb - ra);
        let t2 = (1.0 / (vx * vx) - ra * ra) / (rb * rb - ra * ra);
        let al = [
            (1.0 - t1) * (1.0 - t2),
            t1 * (1.0 - t2),
            (1.0 - t1) * t2,
            t1 * t2,
        ];
        let bl = |g: &dyn Fn(usize) -> f64| (0..4).map(|i| al[i] * g(i)).sum::<f64>();
        let fm: [[f64; 2]; 2] =
            core::array::from_fn(|r| core::array::from_fn(|q| bl(&|i| f[i][r][q])));
        let l_hat = [0, 1].map(|r| bl(&|i| lh[i][r][0]));
        let det = fm[0][0] * fm[1][1] - fm[0][1] * fm[1][0];
        let l = [
            (fm[1][1] * l_hat[0] - fm[0][1] * l_hat[1]) / det,
            (-fm[1][0] * l_hat[0] + fm[0][0] * l_hat[1]) / det,
        ];
        for k in &corners {
            let m: [[f64; 2]; 2] = core::array::from_fn(|r| {
                core::array::from_fn(|q| bl(&|i| k[i] * a[i][r][q]) - l[r] * c[0][q])
            });
            let b: [[f64; 2]; 2] =
                core::array::from_fn(|r| [bl(&|i| (k[i] - 1.0) * b1[i][r][0]), -l[r]]);
            peak = peak.max(sigma_peak(m, b, &freqs));
        }
    }
    let gamma = d["gamma"].as_f64().unwrap();
    let true_peak = line["tightness"]["true_peak"].as_f64().unwrap();
    assert!(peak <= gamma * (1.0 + 1e-6), "{peak} > γ* {gamma}");
    assert!(
        peak <= true_peak * (1.0 + 1e-9) && peak >= true_peak * (1.0 - 1e-3),
        "sweep {peak} vs reported true peak {true_peak}"
    );
    let ratio = line["gamma_over_true_peak"].as_f64().unwrap();
    assert!(
        (ratio - gamma / peak).abs() <= 1e-3 * ratio,
        "{ratio} vs {}",
        gamma / peak
    );
}
