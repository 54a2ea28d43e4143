//! Thresholds (4.19) and false alarms (4.20): each statistic's maximum
//! after its warm-up over fault-free calibration runs sets its threshold
//! (`factor × max`); other fault-free runs count the false alarms — the
//! evaluation runs and, in full mode, hold-out runs on seeds never used
//! while choosing any setting (docs/theory/ch4.md#campaign).

use lpvev_lpv::synthesis::fault_detector::DetectorDesign;

use super::scenario::{simulate, RunRecord, RunSpec};
use super::variants::{parts, CHOSEN, N_VARIANTS, SINGLE, VARIANTS};
use crate::error::AppError;
use crate::output::ChapterOutput;

/// Seed of the first calibration run.
const CAL_SEED: u64 = 1000;
/// Seed of the first evaluation run.
const EVAL_SEED: u64 = 5000;
/// Seed of the first hold-out run (never used while choosing a setting).
const HOLDOUT_SEED: u64 = 30_000;
/// Duration of each fault-free run `[s]`.
const DUR_FREE: f64 = 65.0;

/// Numbers of fault-free runs per set, and of campaign manoeuvres.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct RunCounts {
    /// Calibration runs (thresholds).
    pub(super) n_cal: usize,
    /// Evaluation runs (false alarms).
    pub(super) n_eval: usize,
    /// Campaign manoeuvres per fault.
    pub(super) n_campaign: usize,
    /// Hold-out runs (false alarms; full mode only).
    pub(super) n_holdout: usize,
    /// Quick mode: the claims are decided on the smaller sets (and say so).
    pub(super) quick: bool,
}

impl RunCounts {
    /// The counts of quick and full mode; the calibration is the same in
    /// both, so both modes apply the same thresholds.
    pub(super) fn new(quick: bool) -> Self {
        let (n_campaign, n_holdout) = if quick { (8, 0) } else { (32, 100) };
        RunCounts {
            n_cal: 100,
            n_eval: 50,
            n_campaign,
            n_holdout,
            quick,
        }
    }
}

/// Largest statistic over a fault-free run after each variant's warm-up.
type Maxima = [f64; SINGLE];

/// The thresholds and the fault-free maxima of every single-statistic
/// variant (index as [`super::VARIANT_KEYS`]).
#[derive(Clone, Debug)]
pub(super) struct Calibration {
    /// Run counts.
    pub(super) counts: RunCounts,
    /// Duration of each fault-free run `[s]`.
    pub(super) dur_free: f64,
    /// Largest statistic over the calibration runs after its warm-up.
    pub(super) cal_max: Maxima,
    /// `factor × cal_max`.
    pub(super) thresholds: Maxima,
    /// Per evaluation run, then per hold-out run: its maxima.
    pub(super) free: Vec<Maxima>,
}

/// The largest statistics of `rec` after each variant's warm-up.
fn maxima(rec: &RunRecord) -> Maxima {
    std::array::from_fn(|i| rec.max_after(VARIANTS[i].stat(rec), VARIANTS[i].warmup))
}

/// `f(k)` for `k < n` on up to two threads, in order of `k`.
pub(super) fn par_map<T: Send>(
    n: usize,
    f: impl Fn(usize) -> Result<T, AppError> + Sync,
) -> Result<Vec<T>, AppError> {
    let threads = std::thread::available_parallelism().map_or(1, |p| p.get().min(2));
    if threads < 2 || n < 2 {
        return (0..n).map(f).collect();
    }
    let f = &f;
    let halves: Vec<Result<Vec<T>, AppError>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2)
            .map(|h| s.spawn(move || (h..n).step_by(2).map(f).collect()))
            .collect();
        handles
            .into_iter()
            .map(|j| j.join().expect("a simulation thread panicked"))
            .collect()
    });
    let mut iters: Vec<_> = halves
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .map(Vec::into_iter)
        .collect();
    Ok((0..n).filter_map(|k| iters[k % 2].next()).collect())
}

impl Calibration {
    /// Whether variant `i` alarms on a fault-free run with maxima `m`.
    pub(super) fn alarms(&self, i: usize, m: &Maxima) -> bool {
        if i >= SINGLE {
            let (p, q) = parts(i);
            m[p] > self.thresholds[p] || m[q] > self.thresholds[q]
        } else {
            m[i] > self.thresholds[i]
        }
    }

    /// The evaluation runs' maxima, then the hold-out runs'.
    pub(super) fn sets(&self) -> (&[Maxima], &[Maxima]) {
        self.free.split_at(self.counts.n_eval)
    }

    /// Runs of `set` on which variant `i` alarms.
    pub(super) fn false_alarms(&self, i: usize, set: &[Maxima]) -> usize {
        set.iter().filter(|m| self.alarms(i, m)).count()
    }

    /// Runs of `set` above the calibration maximum (single variants).
    pub(super) fn above_cal(&self, i: usize, set: &[Maxima]) -> usize {
        set.iter().filter(|m| m[i] > self.cal_max[i]).count()
    }

    /// Largest max statistic / threshold over `set` (single variants).
    pub(super) fn worst(&self, i: usize, set: &[Maxima]) -> f64 {
        set.iter()
            .map(|m| m[i] / self.thresholds[i])
            .fold(0.0, f64::max)
    }

    /// False alarms of every variant over all fault-free runs that count them.
    pub(super) fn false_alarms_all(&self) -> [usize; N_VARIANTS] {
        std::array::from_fn(|i| self.false_alarms(i, &self.free))
    }
}

/// Runs the calibration, evaluation and hold-out sets with the design `d`.
pub(super) fn calibrate(d: &DetectorDesign, counts: RunCounts) -> Result<Calibration, AppError> {
    let run = |name: &str, seed: u64| -> Result<Maxima, AppError> {
        let spec = RunSpec::varied(format!("{name}_{seed}"), seed, DUR_FREE);
        Ok(maxima(&simulate(d, &spec)?))
    };
    let cal = par_map(counts.n_cal, |k| run("calibration", CAL_SEED + k as u64))?;
    let cal_max: Maxima = std::array::from_fn(|i| cal.iter().map(|m| m[i]).fold(0.0, f64::max));
    let thresholds: Maxima = std::array::from_fn(|i| VARIANTS[i].factor * cal_max[i]);
    let mut free = par_map(counts.n_eval, |k| run("evaluation", EVAL_SEED + k as u64))?;
    free.extend(par_map(counts.n_holdout, |k| {
        run("holdout", HOLDOUT_SEED + k as u64)
    })?);
    Ok(Calibration {
        counts,
        dur_free: DUR_FREE,
        cal_max,
        thresholds,
        free,
    })
}

/// The false-alarm claim of the chosen detector (evaluation and hold-out sets).
pub(super) fn check(out: &mut ChapterOutput, c: &Calibration) {
    let RunCounts {
        n_cal,
        n_eval,
        n_holdout,
        ..
    } = c.counts;
    let (eval, hold) = c.sets();
    let fa = c.false_alarms(CHOSEN, &c.free);
    out.claim(
        "no_false_alarms",
        "the chosen detector raises no alarm on at least 100 fault-free runs, with thresholds from at least 50 other runs",
        format!(
            "chosen detector (band-limited J_T, fixed threshold J_th = {} × {:.3e} from {n_cal} calibration runs): {fa} of {} fault-free runs alarmed ({} of {n_eval} evaluation, {} of {n_holdout} hold-out runs on seeds never used while choosing a setting); largest max J_T/J_th {:.3}{}",
            VARIANTS[CHOSEN].factor,
            c.cal_max[CHOSEN],
            c.free.len(),
            c.false_alarms(CHOSEN, eval),
            c.false_alarms(CHOSEN, hold),
            c.worst(CHOSEN, &c.free),
            if c.counts.quick { " (quick mode: decided on fewer than 100 runs; the full run counts 150)" } else { "" }
        ),
        fa == 0 && (c.counts.quick || c.free.len() >= 100) && n_cal >= 50,
    );
}

#[cfg(test)]
mod tests {
    use super::par_map;
    use crate::error::AppError;

    /// The two-thread map returns what the serial map does, in order, and
    /// the first error of the serial order's kind.
    #[test]
    fn par_map_keeps_the_order_of_a_serial_map() {
        for n in [0usize, 1, 2, 7, 50] {
            let got = par_map(n, |k| Ok(k * k + 1)).unwrap();
            let want: Vec<usize> = (0..n).map(|k| k * k + 1).collect();
            assert_eq!(got, want, "n = {n}");
        }
        let e = par_map(9, |k| {
            if k == 4 {
                Err(AppError::Other("run 4".into()))
            } else {
                Ok(k)
            }
        });
        assert!(matches!(e, Err(AppError::Other(m)) if m == "run 4"));
    }
}
