//! With the `clarabel` feature, the built-in solver and Clarabel agree on the
//! bounded-real-lemma optimum γ* of random stable systems, asserting only
//! what Clarabel guarantees: where it reports `Solved` and the built-in
//! solver `Optimal`, the intervals for the optimum that the
//! two solvers' own gaps and residuals prove overlap
//! (`lpvev_sdp::clarabel_backend::cross_check`).  A Clarabel result at
//! reduced accuracy is printed, not asserted.
#![cfg(feature = "clarabel")]

mod common;

use common::{random, spectral_abscissa};
use faer::Mat;
use lpvev_lmi::{Backend, Settings};
use lpvev_sdp::clarabel_backend::{self, CrossCheck};
use rand::{rngs::StdRng, Rng, SeedableRng};

#[test]
fn builtin_and_clarabel_agree_on_gamma_star() {
    let mut rng = StdRng::seed_from_u64(17);
    let settings = Settings::default();
    let mut compared = 0;
    for case in 0..12 {
        let n = rng.gen_range(2..=6);
        let (m, p) = (rng.gen_range(1..=3), rng.gen_range(1..=3));
        let a0 = random(&mut rng, n, n);
        let shift = spectral_abscissa(&a0) + rng.gen_range(0.2..1.5);
        let a = &a0 - faer::Scale(shift) * Mat::<f64>::identity(n, n);
        assert!(spectral_abscissa(&a) < 0.0);
        let b = random(&mut rng, n, m);
        let c = random(&mut rng, p, n);
        let d = if rng.gen_bool(0.5) {
            random(&mut rng, p, m)
        } else {
            Mat::zeros(p, m)
        };

        // The built-in solver's certified γ* through the LMI layer.
        let g_builtin =
            common::brl_gamma(&a, &b, &c, &d, &Settings::with_backend(Backend::Builtin))
                .unwrap_or_else(|e| panic!("case {case} (n={n}): builtin: {e}"));

        // Both solvers on the SDP the LMI layer hands to them.
        let (lmi, _) = common::brl_problem(&a, &b, &c, &d).expect("well-formed LMI");
        let compiled = lmi.compile(&settings).expect("compiles");
        let sdp = compiled.sdp();
        let ours = lpvev_sdp::solve(sdp, &settings.solver);
        let (theirs, report) =
            clarabel_backend::solve_reported(sdp, &settings.solver).expect("clarabel setup");
        let verdict = clarabel_backend::cross_check(sdp, &ours, &theirs, &report);
        println!(
            "case {case} (n={n}): γ* {g_builtin:.10}; builtin {:?} {:.10} | clarabel {:?} {:.10} \
             (gap {:.1e}, res {:.1e} / {:.1e}) | {verdict:?}",
            ours.status,
            ours.primal_objective,
            report.status,
            report.cost_primal,
            report.gap_rel,
            report.res_primal,
            report.res_dual,
        );
        match verdict {
            CrossCheck::Agree { .. } => compared += 1,
            CrossCheck::Disagree { builtin, clarabel } => panic!(
                "case {case} (n={n}): builtin proves the optimum in {builtin:?}, \
                 clarabel in {clarabel:?}"
            ),
            CrossCheck::NotComparable(reason) => {
                println!("case {case}: not compared: {reason}")
            }
        }
    }
    assert!(
        compared > 0,
        "no system where Clarabel reports Solved and the built-in solver Optimal"
    );
}
