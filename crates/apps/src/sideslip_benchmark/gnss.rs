//! The GNSS trial of the benchmark (docs/theory/sideslip_benchmark.md#gnss):
//! the lateral velocity of the kinematics `v̇_y = a_y − v_x r` anchored to
//! the lateral velocity of a GNSS receiver (`BenchLog::beta_gnss` times
//! the speed), a third sensor the acceptance criterion does not name.
//!
//! Two filters, their settings fixed before the run:
//! * the first-order kinematic blend of the observers
//!   (`super::online::kinematic_blend`, crossover `k` = 2 s⁻¹) with the GNSS
//!   sideslip as its anchor, the held receiver value taken as current;
//! * [`gnss_filter`]: a second-order complementary filter that also
//!   estimates the offset `c` of the kinematic rate and fuses each receiver
//!   sample once, at its arrival, against the estimate at its own
//!   measurement time (the receiver's latency known, as its time stamp
//!   gives it): between samples `v̇_y = a_y/s − v_x r − c`; at the arrival
//!   of the sample of time `t_m`, `e = v_g − v̂_y(t_m)`,
//!   `v̂_y += k₁ e + k₂ e (t − t_m)`, `c −= k₂ e` with `k₁ = 2ωT`,
//!   `k₂ = ω²T` (`T` the receiver period; the discrete form of the
//!   continuous filter `2ω`, `ω²` of crossover `ω`), `ω` = the roll
//!   crossover 0.5 s⁻¹.

use lpvev_vehicle::sensors::GpsConfig;

use super::logs::BenchLog;
use super::online::Offsets;
use crate::error::AppError;

/// [`gnss_filter`]'s estimate `β = v̂_y / max(v_x, v_min)` per sample of
/// `log`, started at `v̂_y = 0`, `c = 0`; the measured `a_y` and `r` with
/// the offsets `off` subtracted and `a_y` divided by the kinematic scale
/// `scale`, held over each interval; the receiver samples of `gps` (rate,
/// latency) from the log's first row, `v_g = β_gnss · max(v_x(t_m), v_min)`.
pub fn gnss_filter(
    log: &BenchLog,
    off: Offsets,
    scale: f64,
    gps: &GpsConfig,
    (omega, v_min): (f64, f64),
) -> Result<Vec<f64>, AppError> {
    let n = log.t.len().min(log.beta_gnss.len());
    let period = 1.0 / gps.rate_hz;
    if !(period.is_finite() && period > 0.0 && omega > 0.0 && gps.latency >= 0.0) {
        return Err(AppError::Other(format!(
            "GNSS filter: rate {} Hz, latency {} s, crossover {omega} 1/s (all > 0 needed)",
            gps.rate_hz, gps.latency
        )));
    }
    let (k1, k2) = (2.0 * omega * period, omega * omega * period);
    let eps = 1e-9;
    let t0 = log.t.first().copied().unwrap_or(0.0);
    let (mut v, mut c) = (0.0f64, 0.0f64);
    let (mut sample, mut row_m) = (0usize, 0usize);
    let mut history = Vec::with_capacity(n);
    let mut beta = Vec::with_capacity(n);
    for j in 0..n {
        history.push(v);
        let ts = t0 + sample as f64 * period;
        if log.t[j] + eps >= ts + gps.latency {
            while row_m + 1 < j && log.t[row_m + 1] <= ts + eps {
                row_m += 1;
            }
            let vg = log.beta_gnss[j] * log.vx[row_m].max(v_min);
            let e = vg - history[row_m];
            v += k1 * e + k2 * e * (log.t[j] - log.t[row_m]);
            c -= k2 * e;
            sample += 1;
        }
        let speed = log.vx[j].max(v_min);
        beta.push(v / speed);
        if j + 1 < n {
            let rate = (log.ay[j] - off.1) / scale - speed * (log.r[j] - off.0) - c;
            v += rate * (log.t[j + 1] - log.t[j]);
            if !v.is_finite() {
                return Err(AppError::Other(format!(
                    "GNSS filter: not finite at row {j}"
                )));
            }
        }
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
        let b = gnss_filter(&log, (0.0, 0.0), 1.0, &gps, (0.5, 5.0)).unwrap();
        let last = b[n - 1];
        assert!((last - beta0).abs() < 1e-6 * beta0, "{last} vs {beta0}");
        // And an offset of the anchor, not of the rate, passes to the
        // estimate one to one (the GNSS is the low-frequency truth).
        let log2 = BenchLog {
            beta_gnss: vec![beta0 + 0.002; n],
            ay: vec![0.0; n],
            ..log
        };
        let b2 = gnss_filter(&log2, (0.0, 0.0), 1.0, &gps, (0.5, 5.0)).unwrap();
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
        let b = gnss_filter(&log, (0.0, 0.0), 1.0, &cfg.gps, (0.5, 5.0)).unwrap();
        for k in 0..n {
            let truth = beta[k].tan();
            assert!((b[k] - truth).abs() < 1e-12, "row {k}: {} vs {truth}", b[k]);
        }
    }
}
