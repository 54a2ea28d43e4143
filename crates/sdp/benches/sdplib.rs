//! Solve time of the built-in solver on SDPLIB problems and on synthetic
//! bounded-real-lemma LMIs of the size the book's designs produce.
//!
//! `cargo bench -p lpvev-sdp --bench sdplib`.  With `LPVEV_BRL_DUMP=DIR` in
//! the environment the synthetic LMIs are written to `DIR/brl_n*.dat-s` (in
//! SDPA format) instead, to check that `bench/compare.py` generates the same
//! instances.

use std::path::{Path, PathBuf};

use criterion::{BenchmarkId, Criterion};
use lpvev_sdp::{sdpa, Block, Problem, Settings};

/// SDPLIB problems timed, smallest first.
const SDPLIB: &[&str] = &[
    "truss1", "truss4", "hinf1", "control1", "control2", "theta1",
];

/// Synthetic LMIs: (states n, disturbance inputs, performance outputs, vertices).
pub const BRL_SIZES: &[(usize, usize, usize, usize)] = &[(10, 2, 2, 4), (20, 10, 10, 4)];

/// SplitMix64 (Steele, Lea & Flood 2014), duplicated bit for bit in
/// `bench/compare.py` so that both build the same instance.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on [−1, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
    }

    /// `rows × cols` row-major matrix of uniforms.
    fn matrix(&mut self, rows: usize, cols: usize) -> Vec<Vec<f64>> {
        (0..rows)
            .map(|_| (0..cols).map(|_| self.uniform()).collect())
            .collect()
    }
}

/// Bounded real lemma for a polytopic system (Boyd et al., *LMIs in System
/// and Control Theory*, 1994, §6.3.2): minimise γ over γ and P = Pᵀ ⪰ 0 with,
/// at every vertex (Aᵥ, Bᵥ, Cᵥ, Dᵥ),
///
/// ```text
///  ⎡ AᵥᵀP + PAᵥ   PBᵥ   Cᵥᵀ ⎤
///  ⎢ BᵥᵀP         −γI   Dᵥᵀ ⎥ ⪯ 0.
///  ⎣ Cᵥ           Dᵥ    −γI ⎦
/// ```
///
/// Every Aᵥ = Kᵥ − (GᵥGᵥᵀ/n + ½I) with Kᵥ skew-symmetric, so Aᵥ + Aᵥᵀ ≺ 0
/// and P = I proves quadratic stability: the LMI is strictly feasible.
/// Variables: x₁ = γ, then pᵢⱼ (i ≤ j, row by row); blocks: one PSD block of
/// order n + nw + nz per vertex (F = −LMI), then P (order n).
#[allow(clippy::needless_range_loop)] // indices as in the formulas
pub fn bounded_real_lmi(n: usize, nw: usize, nz: usize, vertices: usize, seed: u64) -> Problem {
    let mut rng = SplitMix64(seed);
    let order = n + nw + nz;
    let m = 1 + n * (n + 1) / 2;
    let mut blocks = vec![Block::Psd(order); vertices];
    blocks.push(Block::Psd(n));
    let mut c = vec![0.0; m];
    c[0] = 1.0;
    let mut p = Problem::new(blocks, c).expect("valid block structure");
    let add = |p: &mut Problem, mat: usize, blk: usize, i: usize, j: usize, v: f64| {
        if v != 0.0 && i <= j {
            p.add_entry(mat, blk, i, j, v).expect("index in range");
        }
    };

    for v in 0..vertices {
        let k = rng.matrix(n, n);
        let g = rng.matrix(n, n);
        let b = rng.matrix(n, nw);
        let cz = rng.matrix(nz, n);
        let d = rng.matrix(nz, nw);
        let a: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let ggt: f64 = (0..n).map(|l| g[i][l] * g[j][l]).sum::<f64>() / n as f64;
                        0.5 * (k[i][j] - k[j][i]) - ggt - if i == j { 0.5 } else { 0.0 }
                    })
                    .collect()
            })
            .collect();

        // F₀ = constant part of the LMI: Cᵥ, Dᵥ and their transposes.
        for r in 0..nz {
            for col in 0..n {
                add(&mut p, 0, v, col, n + nw + r, cz[r][col]);
            }
            for col in 0..nw {
                add(&mut p, 0, v, n + col, n + nw + r, 0.1 * d[r][col]);
            }
        }
        // γ: the LMI holds −γI in the two lower diagonal blocks; F₁ = −(that).
        for i in n..order {
            add(&mut p, 1, v, i, i, 1.0);
        }
        // pᵢⱼ: E = eᵢeⱼᵀ + eⱼeᵢᵀ (eᵢeᵢᵀ on the diagonal); F = −[AᵀE + EA, EB; BᵀE, 0].
        let mut var = 2;
        for i in 0..n {
            for j in i..n {
                let e = |r: usize, s: usize| -> f64 {
                    if (r == i && s == j) || (r == j && s == i) {
                        1.0
                    } else {
                        0.0
                    }
                };
                for r in 0..n {
                    for s in r..n {
                        // (AᵀE + EA)_{rs} = Σₗ A_{lr} E_{ls} + E_{rl} A_{ls}
                        let val: f64 = [i, j]
                            .iter()
                            .map(|&l| a[l][r] * e(l, s) + e(r, l) * a[l][s])
                            .sum::<f64>()
                            / if i == j { 2.0 } else { 1.0 };
                        add(&mut p, var, v, r, s, -val);
                    }
                    for s in 0..nw {
                        let val: f64 = [i, j].iter().map(|&l| e(r, l) * b[l][s]).sum::<f64>()
                            / if i == j { 2.0 } else { 1.0 };
                        add(&mut p, var, v, r, n + s, -val);
                    }
                }
                var += 1;
            }
        }
    }
    // P ⪰ 0.
    let mut var = 2;
    for i in 0..n {
        for j in i..n {
            add(&mut p, var, vertices, i, j, 1.0);
            var += 1;
        }
    }
    p.finish()
}

/// Seed of the synthetic instances (shared with `bench/compare.py`).
pub const BRL_SEED: u64 = 2024;

fn brl_name(n: usize) -> String {
    format!("brl_n{n}")
}

fn sdplib_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sdplib")
}

fn bench(c: &mut Criterion) {
    let settings = Settings::default();
    let mut group = c.benchmark_group("builtin");
    group.sample_size(10);
    for name in SDPLIB {
        let path = sdplib_dir().join(format!("{name}.dat-s"));
        let problem = match sdpa::read_sdpa_file(&path) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("skipping {name}: {e}");
                continue;
            }
        };
        group.bench_with_input(BenchmarkId::new("sdplib", name), &problem, |b, p| {
            b.iter(|| lpvev_sdp::solve(p, &settings))
        });
    }
    for &(n, nw, nz, vertices) in BRL_SIZES {
        let problem = bounded_real_lmi(n, nw, nz, vertices, BRL_SEED);
        group.bench_with_input(BenchmarkId::new("brl", brl_name(n)), &problem, |b, p| {
            b.iter(|| lpvev_sdp::solve(p, &settings))
        });
    }
    group.finish();
}

/// The criterion group of this file (a private module, so that the
/// function the macro generates is not part of an API).
mod group {
    criterion::criterion_group!(benches, super::bench);
}

fn main() {
    if let Some(dir) = std::env::var_os("LPVEV_BRL_DUMP") {
        for &(n, nw, nz, vertices) in BRL_SIZES {
            let path = Path::new(&dir).join(format!("{}.dat-s", brl_name(n)));
            let text = sdpa::write_sdpa(&bounded_real_lmi(n, nw, nz, vertices, BRL_SEED));
            if let Err(e) = std::fs::write(&path, text) {
                eprintln!("cannot write {}: {e}", path.display());
                std::process::exit(1);
            }
        }
        return;
    }
    group::benches();
    Criterion::default().configure_from_args().final_summary();
}
