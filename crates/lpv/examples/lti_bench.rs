//! Times the LTI numerics of `lpvev-lpv` on systems read from a JSON file
//! and prints the results and in-process timings as JSON, for the
//! side-by-side comparison with python-control / SciPy in
//! `bench/lti_compare.py` (which writes the input file and runs this
//! example once per interleaved round).
//!
//! ```sh
//! cargo run --release -p lpvev-lpv --example lti_bench -- SYSTEMS.json [MIN_SECONDS]
//! ```
//!
//! Input: a JSON array of `{"name", "A", "B", "C", "D", "h", "omega"}`
//! (matrices as arrays of rows, `h` the sample time of `c2d`, `omega` the
//! frequency grid in rad/s).  Every operation is called once for its
//! result, then repeatedly until `MIN_SECONDS` (default 0.02 s) have
//! elapsed; the reported time is the mean per call, measured with
//! `std::time::Instant` inside the process (process start-up excluded).
//!
//! Operations (the same inputs as on the Python side):
//! `hinf` H∞ norm (Bruinsma–Steinbuch), `h2` H2 norm, `lyap`
//! `A X + X Aᵀ + B Bᵀ = 0` (Bartels–Stewart), `care` with `Q = CᵀC + I`,
//! `R = I`, `expm` of `A h`, `c2d` zero-order hold, `freqresp` `G(jω)` on
//! the grid.

use std::time::Instant;

use faer::Mat;
use lpvev_lpv::lti::{care, expm, lyap, ss, StateSpace};
use serde::Deserialize;
use serde_json::{json, Value};

#[derive(Deserialize)]
struct Case {
    name: String,
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    b: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    d: Vec<Vec<f64>>,
    h: f64,
    omega: Vec<f64>,
}

fn rows(m: &Mat<f64>) -> Value {
    let r: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect();
    json!(r)
}

/// Calls `f` once for its result, then times repeated calls until
/// `min_seconds` have elapsed; returns the result and seconds per call.
fn timed<T>(min_seconds: f64, mut f: impl FnMut() -> T) -> (T, f64) {
    let out = f();
    let start = Instant::now();
    let mut calls = 0u64;
    loop {
        std::hint::black_box(f());
        calls += 1;
        let el = start.elapsed().as_secs_f64();
        if el >= min_seconds && calls >= 3 {
            return (out, el / calls as f64);
        }
    }
}

fn run(case: &Case, min_seconds: f64) -> Result<Value, Box<dyn std::error::Error>> {
    let sys: StateSpace = ss(&case.a, &case.b, &case.c, &case.d)?;
    let (a, b, c) = (sys.a().clone(), sys.b().clone(), sys.c().clone());
    let n = a.nrows();
    let bbt = &b * b.transpose();
    let q = c.transpose() * &c + Mat::<f64>::identity(n, n);
    let r = Mat::<f64>::identity(b.ncols(), b.ncols());
    let ah = Mat::from_fn(n, n, |i, j| a[(i, j)] * case.h);

    let (hinf, t_hinf) = timed(min_seconds, || sys.hinf_norm());
    let (h2, t_h2) = timed(min_seconds, || sys.h2_norm());
    let (x_lyap, t_lyap) = timed(min_seconds, || lyap(&a, &bbt));
    let (x_care, t_care) = timed(min_seconds, || care(&a, &b, &q, &r));
    let (e, t_expm) = timed(min_seconds, || expm(&ah));
    let (sd, t_c2d) = timed(min_seconds, || sys.c2d_zoh(case.h));
    let (g, t_fr) = timed(min_seconds, || {
        case.omega
            .iter()
            .map(|&w| sys.freqresp(w))
            .collect::<Result<Vec<_>, _>>()
    });
    let (x_lyap, x_care, sd, g) = (x_lyap?, x_care?, sd?, g?);
    let g_re: Vec<Value> = g
        .iter()
        .map(|gk| rows(&Mat::from_fn(gk.nrows(), gk.ncols(), |i, j| gk[(i, j)].re)))
        .collect();
    let g_im: Vec<Value> = g
        .iter()
        .map(|gk| rows(&Mat::from_fn(gk.nrows(), gk.ncols(), |i, j| gk[(i, j)].im)))
        .collect();
    Ok(json!({
        "name": case.name,
        "results": {
            "hinf": hinf?,
            "h2": h2?,
            "lyap": rows(&x_lyap),
            "care": rows(&x_care),
            "expm": rows(&e),
            "c2d_A": rows(sd.a()),
            "c2d_B": rows(sd.b()),
            "freqresp_re": g_re,
            "freqresp_im": g_im,
        },
        "seconds": {
            "hinf": t_hinf, "h2": t_h2, "lyap": t_lyap, "care": t_care,
            "expm": t_expm, "c2d": t_c2d, "freqresp": t_fr,
        },
    }))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .ok_or("usage: lti_bench SYSTEMS.json [MIN_SECONDS]")?;
    let min_seconds: f64 = match args.get(2) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("MIN_SECONDS must be a number, got {s:?}"))?,
        None => 0.02,
    };
    let cases: Vec<Case> = serde_json::from_str(&std::fs::read_to_string(path)?)?;
    let mut out = Vec::with_capacity(cases.len());
    for case in &cases {
        out.push(run(case, min_seconds).map_err(|e| format!("case {}: {e}", case.name))?);
    }
    println!("{}", serde_json::to_string(&out)?);
    Ok(())
}
