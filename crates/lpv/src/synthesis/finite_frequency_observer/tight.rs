//! The tight finite-frequency observer synthesis (not in the book,
//! docs/theory/ch3.md#tight): analysis and synthesis alternated on the
//! exact data polytope of the augmented system.
//!
//! The augmented data `(Ã + ΔÃ, B̃ + ΔB̃)` are affine in the triangle
//! weights `α` for fixed `N` and affine in `N` for fixed `α`, so they lie
//! in the convex hull of the six *data vertices* `(i, s)`, `α = eᵢ`,
//! `N = s ∈ {−1, 1}` (the stiffness deviation is one real scalar, kept as
//! one).  With `ζ = (ξ̇, ξ, δ)` the band LMI of a data vertex `v` is the
//! Finsler form with a *free* slack `X` (9 × 4, common to every vertex) and
//! the vertex's own GKYP multipliers `P_v`, `Q_v ⪰ 0`:
//!
//! ```text
//!   Λ_v + He(X [−I  A_v  B_v]) ≺ 0,
//!   Λ_v = [−Q_v  P_v  0; P_v  ϖ²Q_v + GᵀG  0; 0  0  −γ²]   (low band),
//! ```
//!
//! affine in the data-vertex weights, so the six vertex LMIs certify every
//! frozen `(α, N)` of the polytope.  The disk `𝒟(−k, r)` is
//! `[−rW  W A_v + kW; ∗  −rW] ≺ 0` with one `W` for all vertices.
//!
//! * **Analysis** (gains fixed): `X`, `W`, `P_v`, `Q_v`, `γ²` free — an LMI.
//! * **Synthesis** (`X`, `W` fixed at the last analysis): `A_v` contains
//!   `−E Lᵢ [C 0]` (`E = [I₂; 0]`), so `X A_v` and `W A_v` are affine in the
//!   vertex gains `Lᵢ` — an LMI in `Lᵢ`, `P_v`, `Q_v`, `γ²`.
//!
//! Each step keeps the previous point feasible, so `γ` does not increase;
//! the iteration starts from the book's gains and ends with an analysis,
//! whose LMI certificate is the design's.

use faer::Mat;
use lpvev_lmi::{block, Certificate, Expr, LmiError, Problem, Settings, Star, Zero};

use super::VertexData;
use crate::analysis::finite_frequency::Band;

/// Alternations of analysis and synthesis at most (each is one analysis
/// and one synthesis LMI).
pub const TIGHT_ITERATIONS: usize = 12;
/// The iteration stops when a synthesis lowers `γ` by less than this
/// fraction.
pub const TIGHT_REL_IMPROVEMENT: f64 = 1e-3;

/// One vertex of the data polytope: triangle vertex `i`, `N = s`.
struct DataVertex {
    /// The triangle vertex whose gain `Lᵢ` the vertex carries.
    i: usize,
    /// `Ã + sẼ₁F̃₁` without the gain term `−E Lᵢ [C 0]` (4 × 4).
    a0: Mat<f64>,
    /// `B̃ + sẼ₂F̃₂` (4 × 1).
    b: Mat<f64>,
}

fn data_vertices(verts: &[VertexData]) -> Vec<DataVertex> {
    let mut out = Vec::new();
    for (i, v) in verts.iter().enumerate() {
        for s in [-1.0, 1.0] {
            let a0 = Mat::from_fn(4, 4, |r, c| match (r < 2, c < 2) {
                (true, true) => v.a[(r, c)],
                (true, false) => s * v.e1[(r, c - 2)],
                (false, true) => 0.0,
                (false, false) => v.a[(r - 2, c - 2)] + s * v.e1[(r - 2, c - 2)],
            });
            let b = Mat::from_fn(4, 1, |r, _| {
                if r < 2 {
                    s * v.e2[(r, 0)]
                } else {
                    v.b[(r - 2, 0)] + s * v.e2[(r - 2, 0)]
                }
            });
            out.push(DataVertex { i, a0, b });
        }
    }
    out
}

/// `E = [I₂; 0]` (4 × 2): the error rows.
fn e_rows() -> Mat<f64> {
    Mat::from_fn(4, 2, |r, c| f64::from(u8::from(r == c)))
}

/// `[C 0]` (1 × 4) for the book's `C = [0 1]`.
fn ce() -> Mat<f64> {
    Mat::from_fn(1, 4, |_, c| f64::from(u8::from(c == 1)))
}

/// `Ã_v` with the gain `l` (4 × 4).
fn a_with_gain(v: &DataVertex, l: &Mat<f64>) -> Mat<f64> {
    &v.a0 - e_rows() * l * ce()
}

/// What a step keeps fixed.
enum Step<'a> {
    /// The gains `Lᵢ` fixed; `X`, `W` free.
    Analyse(&'a [Mat<f64>]),
    /// The slack `X` and the disk matrix `W` fixed; the gains free.
    Synthesise { x: &'a Mat<f64>, w: &'a Mat<f64> },
}

/// The outcome of one analysis.
pub(super) struct Analysis {
    /// Certified `γ` for the fixed gains.
    pub(super) gamma: f64,
    /// The slack `X` (9 × 4).
    pub(super) x: Mat<f64>,
    /// The disk Lyapunov matrix `W` (4 × 4).
    pub(super) w: Mat<f64>,
    /// The LMI certificate at the solver's point.
    pub(super) certificate: Certificate,
}

/// `Λ_v` of the band (module doc); `None` band edge: the entire range (`Q_v = 0`).
fn lambda(lmi: &mut Problem, band: &Band, v: usize, mu: &Expr) -> Result<Expr, LmiError> {
    let p = lmi.symmetric(&format!("P{}", v + 1), 4);
    let g = Mat::from_fn(4, 4, |r, c| f64::from(u8::from(r == 0 && c == 0)));
    let (q11, q22) = match *band {
        Band::Entire => return Ok(block![[Zero, &p, Zero], [Star, g, Zero], [Star, Star, -mu]]),
        Band::Low { omega } => (-1.0, omega * omega),
        Band::High { omega } => (1.0, -omega * omega),
        Band::Middle { .. } => unreachable!("checked by the caller: no complex band"),
    };
    let q = lmi.symmetric(&format!("Q{}", v + 1), 4);
    lmi.positive_semidefinite(&format!("Q{} ⪰ 0", v + 1), &q)?;
    Ok(block![
        [q11 * &q, &p, Zero],
        [Star, q22 * &q + Expr::from(g), Zero],
        [Star, Star, -mu]
    ])
}

/// The LMIs of one step; returns the problem, `γ²`, and the free `X`, `W`
/// (analysis) or `Lᵢ` (synthesis).
fn build(
    verts: &[VertexData],
    step: &Step<'_>,
    band: &Band,
    k: f64,
    r: f64,
) -> Result<(Problem, Expr, Vec<Expr>), LmiError> {
    let data = data_vertices(verts);
    let mut lmi = Problem::new();
    let mu = lmi.scalar("γ²");
    let (e, c) = (e_rows(), ce());
    let (x, w, free): (Expr, Expr, Vec<Expr>) = match step {
        Step::Analyse(_) => {
            let x = lmi.full("X", 9, 4);
            let w = lmi.symmetric("W", 4);
            (x.clone(), w.clone(), vec![x, w])
        }
        Step::Synthesise { x, w } => {
            let l: Vec<Expr> = (0..verts.len())
                .map(|i| lmi.full(&format!("L{}", i + 1), 2, 1))
                .collect();
            (Expr::from((*x).clone()), Expr::from((*w).clone()), l)
        }
    };
    for (n, v) in data.iter().enumerate() {
        // X A_v and W A_v, affine in the free variables of the step.
        let (xa, wa) = match step {
            Step::Analyse(gains) => {
                let a = a_with_gain(v, &gains[v.i]);
                (&x * &a, &w * &a)
            }
            Step::Synthesise { x: xm, w: wm } => {
                let li = &free[v.i];
                let xe = *xm * &e;
                let we = *wm * &e;
                (
                    Expr::from(*xm * &v.a0) - &(&xe * li) * &c,
                    Expr::from(*wm * &v.a0) - &(&we * li) * &c,
                )
            }
        };
        let lam = lambda(&mut lmi, band, n, &mu)?;
        let xb = &x * &v.b;
        let finsler = lam + Expr::hstack(&[&(-&x), &xa, &xb]).he();
        lmi.negative_definite(&format!("band, data vertex {}", n + 1), &finsler)?;
        let disk = block![[-r * &w, wa + k * &w], [Star, -r * &w]];
        lmi.negative_definite(&format!("disk, data vertex {}", n + 1), &disk)?;
    }
    lmi.minimise(&mu)?;
    Ok((lmi, mu, free))
}

/// The analysis of fixed gains: the smallest certified `γ`, with `X` and `W`.
pub(super) fn analyse(
    verts: &[VertexData],
    gains: &[Mat<f64>],
    band: &Band,
    (k, r): (f64, f64),
    settings: &Settings,
) -> Result<Analysis, LmiError> {
    let (lmi, mu, free) = build(verts, &Step::Analyse(gains), band, k, r)?;
    let sol = lmi.solve(settings)?;
    Ok(Analysis {
        gamma: sol.scalar(&mu)?.max(0.0).sqrt(),
        x: sol.value(&free[0])?,
        w: sol.value(&free[1])?,
        certificate: sol.certificate().clone(),
    })
}

/// The synthesis with `X` and `W` of `last` fixed: new gains and their `γ`.
pub(super) fn synthesise(
    verts: &[VertexData],
    last: &Analysis,
    band: &Band,
    (k, r): (f64, f64),
    settings: &Settings,
) -> Result<(Vec<Mat<f64>>, f64), LmiError> {
    let step = Step::Synthesise {
        x: &last.x,
        w: &last.w,
    };
    let (lmi, mu, free) = build(verts, &step, band, k, r)?;
    let sol = lmi.solve(settings)?;
    let gains = free
        .iter()
        .map(|l| sol.value(l))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((gains, sol.scalar(&mu)?.max(0.0).sqrt()))
}

/// The outcome of the iteration.
pub(super) struct Iterated {
    /// The final gains `Lᵢ`.
    pub(super) gains: Vec<Mat<f64>>,
    /// Their analysis (the design's certificate).
    pub(super) last: Analysis,
    /// The certified `γ` after each kept analysis, the first for the
    /// starting gains.
    pub(super) history: Vec<f64>,
}

/// The iteration from `gains`: analysis, then synthesis and analysis until
/// `γ` stops improving by [`TIGHT_REL_IMPROVEMENT`] or after
/// [`TIGHT_ITERATIONS`].
pub(super) fn iterate(
    verts: &[VertexData],
    gains: Vec<Mat<f64>>,
    band: &Band,
    disk: (f64, f64),
    settings: &Settings,
) -> Result<Iterated, LmiError> {
    let mut best = analyse(verts, &gains, band, disk, settings)?;
    let mut best_gains = gains;
    let mut history = vec![best.gamma];
    for _ in 0..TIGHT_ITERATIONS {
        // A synthesis the solver cannot finish ends the iteration at the
        // last certified point (it is never worse than that point).
        let Ok((g, _)) = synthesise(verts, &best, band, disk, settings) else {
            break;
        };
        let Ok(next) = analyse(verts, &g, band, disk, settings) else {
            break;
        };
        let improved = next.gamma < best.gamma * (1.0 - TIGHT_REL_IMPROVEMENT);
        if next.gamma < best.gamma {
            history.push(next.gamma);
            best = next;
            best_gains = g;
        }
        if !improved {
            break;
        }
    }
    Ok(Iterated {
        gains: best_gains,
        last: best,
        history,
    })
}
