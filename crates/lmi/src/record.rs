//! What the SDP backend did during a run, for profiles and benchmarks.
//!
//! * **The tally** ([`tally`]): the number of SDPs every
//!   [`crate::Problem::solve`] of this process handed to its backend and
//!   the wall time spent inside the backend, always kept (two atomic
//!   additions per solve).  `lpvev design --json` reports it, so a design's
//!   time splits into the solver's and the rest (modelling, certificates,
//!   tightness sweeps).
//! * **A recording** ([`start_recording`], [`take_recording`]): every
//!   problem, as the backend received it, with its outcome.  `lpvev design
//!   --dump-sdp DIR` writes them as SDPA files, so that other solvers can
//!   be timed on exactly the problems a design solves (`bench/design_peers.py`).
//!
//! Both are process-wide: designs running on several threads add to the same
//! tally and, while recording, the same list (in completion order).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Duration;

use lpvev_sdp::{Problem, Solution, Status};

/// One solve of a recording.
#[derive(Clone, Debug)]
pub struct Solve {
    /// The SDP the backend received.
    pub problem: Problem,
    /// The backend's wall time for it.
    pub seconds: f64,
    /// How the solve ended.
    pub status: Status,
    /// cᵀx at the returned point.
    pub primal_objective: f64,
    /// Interior-point iterations.
    pub iterations: usize,
}

static SOLVES: AtomicU64 = AtomicU64::new(0);
static NANOS: AtomicU64 = AtomicU64::new(0);
static RECORDING: AtomicBool = AtomicBool::new(false);
static RECORDED: Mutex<Vec<Solve>> = Mutex::new(Vec::new());

/// The number of backend solves so far in this process and their total
/// wall time.
pub fn tally() -> (u64, Duration) {
    (
        SOLVES.load(Ordering::Relaxed),
        Duration::from_nanos(NANOS.load(Ordering::Relaxed)),
    )
}

/// Starts (or restarts, emptied) the recording of every solve.
pub fn start_recording() {
    let mut list = RECORDED.lock().unwrap_or_else(|e| e.into_inner());
    list.clear();
    RECORDING.store(true, Ordering::SeqCst);
}

/// Stops the recording and returns the solves since [`start_recording`]
/// (empty if it was not started).
pub fn take_recording() -> Vec<Solve> {
    RECORDING.store(false, Ordering::SeqCst);
    std::mem::take(&mut *RECORDED.lock().unwrap_or_else(|e| e.into_inner()))
}

/// Adds one backend solve (called by [`crate::Problem::solve`]).
pub(crate) fn note(problem: &Problem, solution: &Solution, elapsed: Duration) {
    SOLVES.fetch_add(1, Ordering::Relaxed);
    let nanos = u64::try_from(elapsed.as_nanos()).unwrap_or(u64::MAX);
    NANOS.fetch_add(nanos, Ordering::Relaxed);
    if RECORDING.load(Ordering::Relaxed) {
        let solve = Solve {
            problem: problem.clone(),
            seconds: elapsed.as_secs_f64(),
            status: solution.status,
            primal_objective: solution.primal_objective,
            iterations: solution.info.iterations,
        };
        RECORDED
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(solve);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Expr, Problem as Lmi, Settings};

    /// One solve of the 1×1 LMI `x − 1 ⪰ 0`, minimise x: recorded with
    /// its optimum 1, and counted in the tally.
    #[test]
    fn a_solve_is_counted_and_recorded() {
        let mut p = Lmi::new();
        let x = p.scalar("x");
        p.positive_semidefinite("x >= 1", &x.sub(&Expr::scalar(1.0)))
            .expect("constraint");
        p.minimise(&x).expect("objective");
        let (n0, _) = tally();
        start_recording();
        p.solve(&Settings::default()).expect("solves");
        let recorded = take_recording();
        let (n1, _) = tally();
        assert!(n1 > n0);
        assert!(!recorded.is_empty());
        let last = recorded.last().expect("one solve");
        assert_eq!(last.status, Status::Optimal);
        assert!(
            (last.primal_objective - 1.0).abs() < 1e-6,
            "{}",
            last.primal_objective
        );
        assert!(take_recording().is_empty(), "stopped");
    }
}
