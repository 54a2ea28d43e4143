//! How tight a bicycle-layout certificate is (docs/theory/ch1.md#tightness):
//! `γ*` against the exact H∞ norms (Bruinsma–Steinbuch) of the frozen
//! loops of the designed polytopic model — the observer error system
//! `(A − L C, E − L F, H_z)` or the closed loop `(A + B K, E, C + D K, F)`
//! at `η(θ)` — on a dense grid of the scheduling range, the worst one
//! re-solved by the bounded-real LMI (`lpvev_lpv::analysis::hinf_tightness`);
//! the same sweep with zero gains (the open loop a trivial design would
//! leave); and, for a spec with `[uncertainty]`, the frozen systems of the
//! deviation corners, which `γ*` does not cover ([`super::robustness`]).

use faer::Mat;
use lpvev_lmi::Settings;
use lpvev_lpv::analysis::{hinf_tightness, Frozen, Tightness};
use lpvev_lpv::synthesis::observer::error_system;
use lpvev_lpv::synthesis::state_feedback_quadratic::closed_loop;
use lpvev_lpv::{LpvError, PolytopicSystem, StateSpace};

/// Points of the scheduling grid of the true-peak sweep.
pub const TRUE_PEAK_SPEEDS: usize = 401;

/// Which frozen loop a design's `γ*` bounds.
#[derive(Clone, Copy, Debug)]
pub enum Loop<'a> {
    /// An observer's error system with the performance weight `H_z`.
    Observer(&'a Mat<f64>),
    /// A state feedback's closed loop.
    StateFeedback,
}

/// The frozen loop of `plant` with the vertex gains `gains` at the
/// scheduling parameters `theta`.
pub fn frozen(
    plant: &PolytopicSystem,
    gains: &[Mat<f64>],
    lp: Loop<'_>,
    theta: &[f64],
) -> Result<StateSpace, LpvError> {
    let eta = plant.weights(theta)?;
    match lp {
        Loop::Observer(hz) => error_system(plant, gains, hz, &eta),
        Loop::StateFeedback => closed_loop(plant, gains, &eta),
    }
}

/// `θ` in words: the speed of a speed map.
fn label(theta: &[f64]) -> String {
    match theta {
        [vx] => format!("vx = {vx:.3} m/s"),
        _ => format!("θ = {theta:?}"),
    }
}

/// `gamma` against the largest H∞ norm of the frozen loops on `points`
/// points per scheduling parameter (`SchedulingMap::grid`, the ends
/// included).
pub fn tightness(
    plant: &PolytopicSystem,
    gains: &[Mat<f64>],
    gamma: f64,
    lp: Loop<'_>,
    points: usize,
    settings: &Settings,
) -> Result<Tightness, LpvError> {
    let grid = plant.map().grid(points);
    let n = grid.len();
    let systems = grid
        .into_iter()
        .map(|theta| {
            Ok(Frozen {
                system: frozen(plant, gains, lp, &theta)?,
                label: label(&theta),
            })
        })
        .collect::<Result<Vec<_>, LpvError>>()?;
    scaled_tightness(
        gamma,
        &format!(
            "{n} points of the scheduling range (the frozen loops of the designed polytopic model)"
        ),
        systems,
        settings,
    )
}

/// [`hinf_tightness`] of `gamma` over `systems`, the systems scaled by a
/// common factor `s = 1/γ*` — first every input, then none, then every
/// output; the first whose bounded-real cross-check meets its strict
/// margin is kept (a common scaling multiplies every norm by `s`, so the
/// worst system and the ratio do not change).  Solved near `γ = 1` the
/// LMI meets the margin where unscaled it misses it by `10⁻⁹` on some
/// chapter-1 loops, and on others the other way round
/// (docs/theory/ch1.md#tightness).  The record holds the unscaled numbers;
/// an error only when every scaling fails.
pub fn scaled_tightness(
    gamma: f64,
    grid: &str,
    systems: Vec<Frozen>,
    settings: &Settings,
) -> Result<Tightness, LpvError> {
    let s = if gamma > 0.0 && gamma.is_finite() {
        1.0 / gamma
    } else {
        1.0
    };
    let mut errors = Vec::new();
    for (what, si, so) in [("input", s, 1.0), ("", 1.0, 1.0), ("output", 1.0, s)] {
        let scaled = systems
            .iter()
            .map(|f| {
                let g = &f.system;
                Ok(Frozen {
                    system: StateSpace::new(
                        g.a().clone(),
                        g.b() * si,
                        g.c() * so,
                        g.d() * (si * so),
                    )?,
                    label: f.label.clone(),
                })
            })
            .collect::<Result<Vec<_>, LpvError>>()?;
        match hinf_tightness(gamma * si * so, grid, scaled, settings) {
            Ok(t) if what.is_empty() => return Ok(t),
            Ok(t) => {
                let peak = t.true_peak / (si * so);
                return Ok(Tightness::new(
                    gamma,
                    peak,
                    format!(
                        "{}; every {what} scaled by 1/γ* = {s:.4e}, so the numbers above are in units of γ*: \
                         unscaled true peak {peak:.6}",
                        t.how
                    ),
                ));
            }
            Err(e) => errors.push(e.to_string()),
        }
    }
    Err(LpvError::CertificateFailed {
        recipe: "true worst case of the frozen loops",
        reason: errors.join("; "),
    })
}

/// The largest H∞ norm of the frozen loops with every gain 0 (the
/// observer's error without output injection, the uncontrolled car) on
/// the grid of [`tightness`]; `+∞` when one is unstable.
pub fn open_loop_peak(
    plant: &PolytopicSystem,
    gains: &[Mat<f64>],
    lp: Loop<'_>,
    points: usize,
) -> Result<f64, LpvError> {
    let zero: Vec<Mat<f64>> = gains
        .iter()
        .map(|g| Mat::zeros(g.nrows(), g.ncols()))
        .collect();
    let mut peak: f64 = 0.0;
    for theta in plant.map().grid(points) {
        peak = peak.max(frozen(plant, &zero, lp, &theta)?.hinf_norm()?);
    }
    Ok(peak)
}
