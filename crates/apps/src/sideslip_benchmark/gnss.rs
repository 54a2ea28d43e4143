//! The GNSS trial of the benchmark (docs/theory/sideslip_benchmark.md#gnss):
//! the lateral velocity of the kinematics `v̇_y = a_y − v_x r` anchored to
//! the lateral velocity of a GNSS receiver (`BenchLog::beta_gnss` times
//! the speed), a third sensor the acceptance criterion does not name.
//!
//! Two filters, their settings fixed before the run:
//! * the first-order kinematic blend of the observers
//!   (`super::online::kinematic_blend`, crossover `k` = 2 s⁻¹) with the GNSS
//!   sideslip as its anchor, the held receiver value taken as current;
//! * [`gnss_filter`]: the recipes' GNSS anchor, `lpvev_rt::gnss::GnssFusion`
//!   (docs/theory/kinematic_blend.md#gnss), the same block `lpvev replay`
//!   and `lpvev simulate` run for a design with `gnss_crossover`: between
//!   samples `v̇_y = a_y/s − v_x r − c`; each receiver sample fused once, at
//!   its arrival, against the estimate at its own measurement time `t_m`
//!   (the receiver's latency known, as its time stamp gives it), with the
//!   offset `c` of the kinematic rate estimated; the observer's estimate
//!   the anchor while the receiver is silent (before its first sample).
//!   Crossover `ω` = the roll crossover 0.5 s⁻¹, the timeout the recipes'
//!   default.

use lpvev_rt::gnss::{GnssFusion, GnssSettings, DEFAULT_TIMEOUT, HISTORY};
use lpvev_vehicle::sensors::GpsConfig;

use super::logs::BenchLog;
use super::online::Offsets;
use crate::error::AppError;

/// [`gnss_filter`]'s estimate `β = v̂_y / max(v_x, v_min)` per sample of
/// `log`, before the sample's step as `lpvev replay` writes it: from the
/// observer's sideslip `anchor[0]`, the measured `a_y` and `r` with the
/// offsets `off` subtracted and `a_y` divided by the kinematic scale
/// `scale`, held over each interval; the receiver samples of `gps` (rate,
/// latency) from the log's first row, each fused at the first row at or
/// after its arrival with the age since its measurement time,
/// `v_g = β_gnss · max(v_x(t_m), v_min)`; `anchor` (the observer's
/// sideslip) with the blend's crossover `k` while the receiver is silent.
pub fn gnss_filter(
    log: &BenchLog,
    (off, scale): (Offsets, f64),
    gps: &GpsConfig,
    (omega, k, v_min): (f64, f64, f64),
    anchor: &[f64],
) -> Result<Vec<f64>, AppError> {
    let n = log.t.len().min(log.beta_gnss.len()).min(anchor.len());
    let period = 1.0 / gps.rate_hz;
    let failed = |what: String| AppError::Runtime {
        what: "GNSS fusion".into(),
        message: what,
    };
    if !(period.is_finite() && period > 0.0 && gps.latency >= 0.0) {
        return Err(failed(format!(
            "rate {} Hz, latency {} s (a finite rate > 0 and a latency ≥ 0 needed)",
            gps.rate_hz, gps.latency
        )));
    }
    let Some(&b0) = anchor.first() else {
        return Ok(Vec::new());
    };
    let settings = GnssSettings {
        omega,
        crossover: k,
        v_min,
        timeout: DEFAULT_TIMEOUT,
    };
    let mut f = GnssFusion::<f64, HISTORY>::new(settings, b0, log.vx[0])
        .and_then(|f| f.with_scale(scale))
        .map_err(|e| failed(format!("{e:?}")))?;
    let eps = 1e-9;
    let t0 = log.t[0];
    let (mut sample, mut row_m) = (0usize, 0usize);
    let mut beta = Vec::with_capacity(n);
    for (j, &a) in anchor.iter().enumerate().take(n) {
        beta.push(
            f.sideslip(log.vx[j])
                .map_err(|e| failed(format!("row {j}: {e:?}")))?,
        );
        if j + 1 == n {
            break;
        }
        let ts = t0 + sample as f64 * period;
        if log.t[j] + eps >= ts + gps.latency {
            while row_m + 1 < j && log.t[row_m + 1] <= ts + eps {
                row_m += 1;
            }
            let vg = log.beta_gnss[j] * log.vx[row_m].max(v_min);
            f.fuse(vg, (log.t[j] - ts).max(0.0))
                .map_err(|e| failed(format!("row {j}: {e:?}")))?;
            sample += 1;
        }
        let (r, ay) = (log.r[j] - off.0, log.ay[j] - off.1);
        f.step(a, ay, r, log.vx[j], log.t[j + 1] - log.t[j])
            .map_err(|e| failed(format!("row {j}: {e:?}")))?;
    }
    Ok(beta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_kinematic_offset_leaves_no_steady_error() {
        // Hand-derived: with an exact GNSS sideslip β₀ at constant speed and
        // a reading whose kinematic rate has a constant offset c (the car
        // drives straight with β₀ constant, so a_y − v_x r = 0 in truth),
        // the second-order filter's error obeys ë + 2ω ė + ω² e = 0 after
        // the offset is absorbed by b: the estimate tends to β₀. A
        // first-order blend would keep c/k of error.
        let n = 6000;
        let (v, beta0, c) = (20.0, 0.01, 0.05);
        let log = BenchLog {
            t: (0..n).map(|k| 0.01 * k as f64).collect(),
            vx: vec![v; n],
            r: vec![0.0; n],
            ay: vec![c; n],
            beta_gnss: vec![beta0; n],
            ..BenchLog::default()
        };
        let gps = lpvev_vehicle::sensors::SensorConfig::default().gps;
        // The observer's anchor (used only before the first sample) wrong.
        let anchor = vec![0.0; n];
        let b = gnss_filter(&log, ((0.0, 0.0), 1.0), &gps, (0.5, 2.0, 5.0), &anchor).unwrap();
        let last = b[n - 1];
        assert!((last - beta0).abs() < 1e-6 * beta0, "{last} vs {beta0}");
        // And an offset of the anchor, not of the rate, passes to the
        // estimate one to one (the GNSS is the low-frequency truth).
        let log2 = BenchLog {
            beta_gnss: vec![beta0 + 0.002; n],
            ay: vec![0.0; n],
            ..log
        };
        let b2 = gnss_filter(&log2, ((0.0, 0.0), 1.0), &gps, (0.5, 2.0, 5.0), &anchor).unwrap();
        assert!((b2[n - 1] - (beta0 + 0.002)).abs() < 1e-6 * beta0);
    }

    #[test]
    fn a_delayed_receiver_is_fused_at_its_measurement_time() {
        // Hand-derived: a lateral-velocity ramp v_y = 0.2 t at 20 m/s
        // straight ahead (β = atan(v_y/v_x); r = 0, so the kinematics
        // a_y = v̇_y are exact; both the receiver and the filter give
        // v_y/v_x = tan β, the small-angle sideslip), the receiver
        // noise-free with the simulator's 10 Hz and 50 ms latency
        // (`logs::gnss_sideslip`).  The receiver's samples are held
        // (`β_gnss` lags the truth by up to 150 ms) but every innovation
        // compares a sample with the estimate at its own time, which is
        // the truth: the estimate stays the truth to rounding.
        let n = 1000;
        let t: Vec<f64> = (0..n).map(|k| 0.01 * k as f64).collect();
        let v = 20.0;
        let beta: Vec<f64> = t.iter().map(|t| (0.01 * t).atan()).collect();
        let mut cfg = crate::sideslip_benchmark::logs::sensors(1);
        cfg.gps.sigma_v = 0.0;
        let gnss = crate::sideslip_benchmark::logs::gnss_sideslip(&t, &vec![v; n], &beta, &cfg);
        // The receiver: the truth of 10 Hz samples, 50 ms later, held.
        for (k, &tk) in t.iter().enumerate() {
            let ts = ((tk - 0.05 + 1e-9) / 0.1).floor() * 0.1;
            let want = if ts < 0.0 { 0.0 } else { 0.01 * ts };
            assert!(
                (gnss[k] - want).abs() < 1e-12,
                "row {k}: {} vs {want}",
                gnss[k]
            );
        }
        let log = BenchLog {
            t: t.clone(),
            vx: vec![v; n],
            r: vec![0.0; n],
            ay: vec![v * 0.01; n],
            beta_gnss: gnss,
            ..BenchLog::default()
        };
        // The observer's anchor (before the first sample) is the truth.
        let anchor: Vec<f64> = beta.iter().map(|b| b.tan()).collect();
        let b = gnss_filter(&log, ((0.0, 0.0), 1.0), &cfg.gps, (0.5, 2.0, 5.0), &anchor).unwrap();
        // Before the first sample the anchor is held over each step: an
        // error of k a h²/2 = 2e-5 m/s per step on the ramp, 1e-4 m/s
        // (5e-6 rad) after the five silent steps, which the receiver then
        // takes out slowly (ω = 0.5 1/s); a sample fused with an age off by
        // one row would be 0.2 m/s² × 10 ms = 2e-3 m/s (1e-4 rad) off.
        let mut worst: f64 = 0.0;
        for k in 0..n {
            let truth = beta[k].tan();
            worst = worst.max((b[k] - truth).abs());
        }
        assert!(worst < 1e-5, "{worst}");
    }
}
