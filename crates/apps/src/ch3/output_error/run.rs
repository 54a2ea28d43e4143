//! The identification driver: usable segments and excitation checks,
//! weights, the starts, the re-weighted fit, the covariance and the
//! prediction on a log (docs/theory/ch3.md#output-error).

use super::fit::{channels, measured, Assembled, Channel, Problem};
use super::lm::{minimise, normal, spd_inverse, LmOptions};
use super::model::{states, Physical};
use super::stats::{
    autocorrelation, bartlett_lag, fit, newey_west, rms_deviation, rms_error,
    second_difference_variance, segments,
};
use super::{
    Estimate, IdentError, Identification, Known, Prediction, Record, Relaxation, Settings,
};

/// Normal-quantile of the 95 % two-sided interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The usable segments of `rec`, or the "speed too low" error.
fn usable(rec: &Record, s: &Settings) -> Result<Vec<std::ops::Range<usize>>, IdentError> {
    let segs = segments(&rec.t, &rec.vx, s.v_min, s.min_segment);
    let time: f64 = segs.iter().map(|g| rec.t[g.end - 1] - rec.t[g.start]).sum();
    if time < s.min_duration {
        return Err(IdentError::SpeedTooLow {
            usable: time,
            total: rec.t.last().copied().unwrap_or(0.0) - rec.t.first().copied().unwrap_or(0.0),
            v_min: s.v_min,
            v_max: rec.vx.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            min_segment: s.min_segment,
            min_duration: s.min_duration,
        });
    }
    Ok(segs)
}

/// Noise variances from second differences (floored for noise-free data),
/// indexed by [`Channel`] (1 for an absent channel).
fn noise_variances(rec: &Record, segs: &[std::ops::Range<usize>]) -> [f64; 3] {
    let floor = |v: f64, y: &[f64]| v.max((1e-6 * rms_deviation(y, segs)).powi(2)).max(1e-30);
    let mut var = [1.0; 3];
    for c in channels(rec) {
        if let Some(y) = measured(rec, c) {
            var[c as usize] = floor(second_difference_variance(y, segs), y);
        }
    }
    var
}

/// The starts: axle stiffness `k · (axle load)` for `k ∈ {6, 12, 24}` /rad,
/// `I_z = m l_f l_r`, `σ = 0.3` m.
fn starts(known: &Known, s: &Settings) -> Vec<Vec<f64>> {
    let l = known.lf + known.lr;
    let w = known.m * 9.81;
    [6.0, 12.0, 24.0]
        .iter()
        .map(|k| {
            let mut phi = vec![(k * w * known.lr / l).ln(), (k * w * known.lf / l).ln()];
            if known.iz.is_none() {
                phi.push((known.m * known.lf * known.lr).ln());
            }
            if s.relaxation == Relaxation::Fit {
                phi.push(0.3f64.ln());
            }
            phi
        })
        .collect()
}

/// The best LM fit over `starts` for the weights of `prob`.
fn best_fit(
    prob: &Problem,
    starts: &[Vec<f64>],
    costs: &mut Vec<f64>,
) -> Option<(Vec<f64>, usize)> {
    let o = LmOptions::default();
    let mut best: Option<(Vec<f64>, f64, usize)> = None;
    for x0 in starts {
        if let Some(r) = minimise(|p| prob.residual(p), x0, &o) {
            costs.push(r.cost);
            if best.as_ref().is_none_or(|b| r.cost < b.1) {
                best = Some((r.x, r.cost, r.iterations));
            }
        }
    }
    best.map(|(x, _, it)| (x, it))
}

/// Identifies the model on `rec`.
pub fn identify(rec: &Record, known: &Known, set: &Settings) -> Result<Identification, IdentError> {
    let segs = usable(rec, set)?;
    let steer = rms_deviation(&rec.delta, &segs);
    if steer < set.min_steer_rms {
        return Err(IdentError::TooLittleExcitation(format!(
            "the road-wheel angle varies by {steer:.3e} rad RMS about its mean over the usable rows (at least {:.1e} rad, {:.3} deg, is needed); \
             steer with a varying angle (random steering, a slalom or steps)",
            set.min_steer_rms,
            set.min_steer_rms.to_degrees()
        )));
    }
    let mut var = noise_variances(rec, &segs);
    let fixed = set.sideslip_noise.filter(|_| rec.beta.is_some());
    if let Some(s) = fixed {
        if !(s.is_finite() && s > 0.0) {
            return Err(IdentError::Failed(format!(
                "the sideslip's noise standard deviation must be finite and > 0, not {s} rad"
            )));
        }
        var[Channel::Sideslip as usize] = s * s;
    }
    let mut prob = Problem {
        rec,
        known,
        set,
        segs,
        w: var.map(|v| 1.0 / v),
    };
    let failed = || IdentError::Failed("no start gave a finite model output".into());
    let mut costs = Vec::new();
    let (phi1, _) = best_fit(&prob, &starts(known, set), &mut costs).ok_or_else(failed)?;
    // Re-weight with the residual variances of each output.
    let a = prob.assemble(&prob.physical(&phi1)).ok_or_else(failed)?;
    let xi = Problem::project(&a).ok_or_else(failed)?;
    let e = Problem::residual_at(&a, &xi);
    let chans = prob.channels();
    let per = chans.len();
    for (off, &c) in chans.iter().enumerate() {
        if c == Channel::Sideslip && fixed.is_some() {
            continue;
        }
        let w = prob.w[c as usize];
        let v: Vec<f64> = e.iter().skip(off).step_by(per).map(|x| x * x / w).collect();
        prob.w[c as usize] = 1.0 / (v.iter().sum::<f64>() / v.len().max(1) as f64).max(1e-30);
    }
    let (phi, iterations) = best_fit(&prob, &[phi1], &mut costs).ok_or_else(failed)?;
    covariance_and_result(&prob, &phi, iterations, costs)
}

/// The covariance, the identifiability check and the result.
fn covariance_and_result(
    prob: &Problem,
    phi: &[f64],
    iterations: usize,
    start_costs: Vec<f64>,
) -> Result<Identification, IdentError> {
    let failed = |w: &str| IdentError::Failed(w.to_string());
    let p = prob.physical(phi);
    let a: Assembled = prob
        .assemble(&p)
        .ok_or_else(|| failed("model not finite"))?;
    let xi = Problem::project(&a).ok_or_else(|| failed("projection failed"))?;
    let e = Problem::residual_at(&a, &xi);
    let jac = prob
        .full_jacobian(phi, &xi, 1e-5)
        .ok_or_else(|| failed("Jacobian not finite"))?;
    let (h, _) = normal(&jac, &e);
    let names = phi_names(prob);
    let h_inv = spd_inverse(&h).ok_or_else(|| {
        IdentError::TooLittleExcitation(format!(
            "the parameters ({}) are not determined by this log: the information matrix JᵀJ is singular",
            names.join(", ")
        ))
    })?;
    let (rows, q) = (e.len(), jac.ncols());
    let s2 = super::lm::sq(&e) / (rows.saturating_sub(q)).max(1) as f64;
    let (groups, seg_of, _) = prob.layout();
    let per = prob.channels().len();
    let seqs: Vec<Vec<f64>> = (0..per)
        .map(|o| e.iter().skip(o).step_by(per).copied().collect())
        .collect();
    let lag = bartlett_lag(&seqs.iter().map(|s| s.as_slice()).collect::<Vec<_>>());
    let nw = newey_west(&h_inv, &jac, &e, &groups, &seg_of, lag);
    let se = |i: usize| (s2 * h_inv[(i, i)]).sqrt();
    let se_nw = |i: usize| nw[(i, i)].max(0.0).sqrt();
    // Identifiability: relative standard errors of the log parameters.
    for (i, name) in names.iter().enumerate() {
        let rel = se(i);
        if rel.is_nan() || rel > prob.set.max_relative_se {
            return Err(IdentError::TooLittleExcitation(format!(
                "{name} is not determined by this log: its relative standard error is {:.1} % (at most {:.0} % accepted); \
                 the road-wheel angle varies by {:.3e} rad RMS — steer with a richer signal (random steering to ≈ 1.5 Hz, a slalom)",
                100.0 * rel,
                100.0 * prob.set.max_relative_se,
                rms_deviation(&prob.rec.delta, &prob.segs)
            )));
        }
    }
    let mut estimates = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let v = phi[i].exp();
        let ci = |s: f64| ((phi[i] - Z95 * s).exp(), (phi[i] + Z95 * s).exp());
        estimates.push(Estimate {
            name: name.clone(),
            unit: unit_of(name),
            value: v,
            std_error: v * se(i),
            ci95: ci(se(i)),
            ci95_robust: ci(se_nw(i)),
        });
    }
    let n = states(&p);
    let lin = prob.linear_names(n);
    let mut offsets = (0.0, 0.0, 0.0);
    for (j, name) in lin
        .iter()
        .enumerate()
        .filter(|(_, n)| n.ends_with("_offset"))
    {
        let i = phi.len() + j;
        let v = xi[j];
        match name.as_str() {
            "steering_offset" => offsets.0 = v,
            "yaw_rate_offset" => offsets.1 = v,
            _ => offsets.2 = v,
        }
        let ci = |s: f64| (v - Z95 * s, v + Z95 * s);
        estimates.push(Estimate {
            name: name.clone(),
            unit: unit_of(name),
            value: v,
            std_error: se(i),
            ci95: ci(se(i)),
            ci95_robust: ci(se_nw(i)),
        });
    }
    let prediction = predict_on(prob.rec, &p, offsets, prob.segs.clone(), prob.w)
        .ok_or_else(|| failed("prediction not finite"))?;
    Ok(Identification {
        physical: p,
        estimates,
        offsets,
        noise_std: (
            (1.0 / prob.w[0]).sqrt(),
            prob.uses_ay().then(|| (1.0 / prob.w[1]).sqrt()),
        ),
        beta_noise_std: prob
            .rec
            .beta
            .is_some()
            .then(|| (1.0 / prob.w[Channel::Sideslip as usize]).sqrt()),
        s2,
        nw_lag: lag,
        residual_autocorrelation: autocorrelation(&seqs[0], 1),
        rows,
        parameters: q,
        start_costs,
        iterations,
        prediction,
        kinematic: super::kinematic::kinematic_fit(prob.rec, offsets.1, offsets.2),
    })
}

fn phi_names(prob: &Problem) -> Vec<String> {
    let mut v = vec!["cf".to_string(), "cr".to_string()];
    if prob.known.iz.is_none() {
        v.push("iz".into());
    }
    if prob.set.relaxation == Relaxation::Fit {
        v.push("relaxation_length".into());
    }
    v
}

fn unit_of(name: &str) -> &'static str {
    match name {
        "cf" | "cr" => "N/rad",
        "iz" => "kg*m^2",
        "relaxation_length" => "m",
        "yaw_rate_offset" => "rad/s",
        "lateral_acceleration_offset" => "m/s^2",
        _ => "rad",
    }
}

/// The model `p` with the offsets `(b_δ, b_r, b_a)` on `rec`: the initial
/// state of each segment by least squares, the rest predicted.
fn predict_on(
    rec: &Record,
    p: &Physical,
    (bd, br, ba): (f64, f64, f64),
    segs: Vec<std::ops::Range<usize>>,
    w: [f64; 3],
) -> Option<Prediction> {
    let shifted = Record {
        delta: rec.delta.iter().map(|d| d - bd).collect(),
        r: rec.r.iter().map(|r| r - br).collect(),
        ay: rec.ay.as_ref().map(|a| a.iter().map(|v| v - ba).collect()),
        ..rec.clone()
    };
    let known = Known {
        m: p.m,
        lf: p.lf,
        lr: p.lr,
        iz: Some(p.iz),
    };
    let set = Settings {
        relaxation: if p.sigma > 0.0 {
            Relaxation::Known(p.sigma)
        } else {
            Relaxation::None
        },
        offsets: Default::default(),
        ..Settings::default()
    };
    let prob = Problem {
        rec: &shifted,
        known: &known,
        set: &set,
        segs: segs.clone(),
        w,
    };
    let a = prob.assemble(p)?;
    let xi = Problem::project(&a)?;
    let e = Problem::residual_at(&a, &xi);
    let (_, _, samples) = prob.layout();
    let chans = prob.channels();
    let per = chans.len();
    let t: Vec<f64> = samples.iter().map(|&k| rec.t[k]).collect();
    // Measured and predicted of channel `c` (row offset `off`).
    let pair = |c: Channel| -> Option<(Vec<f64>, Vec<f64>)> {
        let off = chans.iter().position(|&d| d == c)?;
        let y = measured(&shifted, c)?;
        let sw = w[c as usize].sqrt();
        let m: Vec<f64> = samples.iter().map(|&k| y[k]).collect();
        let pr: Vec<f64> = m
            .iter()
            .zip(e.iter().skip(off).step_by(per))
            .map(|(m, e)| m - e / sw)
            .collect();
        Some((m, pr))
    };
    let (r_meas, r_pred) = pair(Channel::YawRate)?;
    let ay = pair(Channel::LateralAcceleration);
    let beta = pair(Channel::Sideslip);
    let rms = |q: &Option<(Vec<f64>, Vec<f64>)>| q.as_ref().map(|(m, p)| rms_error(m, p));
    let fit_of = |q: &Option<(Vec<f64>, Vec<f64>)>| q.as_ref().map(|(m, p)| fit(m, p));
    Some(Prediction {
        r_rms: rms_error(&r_meas, &r_pred),
        r_fit: fit(&r_meas, &r_pred),
        ay_rms: rms(&ay),
        ay_fit: fit_of(&ay),
        beta_rms: rms(&beta),
        beta_fit: fit_of(&beta),
        t,
        r_meas,
        r_pred,
        ay_meas: ay.as_ref().map(|q| q.0.clone()),
        ay_pred: ay.map(|q| q.1),
        beta_meas: beta.as_ref().map(|q| q.0.clone()),
        beta_pred: beta.map(|q| q.1),
        segments: segs,
    })
}

/// The identified model on a second log (validation): the offsets of
/// the identification, the initial state of each usable segment by least
/// squares.  Errors as [`identify`] for a log with too little fast driving.
pub fn predict(
    id: &Identification,
    rec: &Record,
    set: &Settings,
) -> Result<Prediction, IdentError> {
    let segs = usable(rec, set)?;
    let w = [
        id.noise_std.0.powi(-2),
        id.noise_std.1.map_or(1.0, |s| s.powi(-2)),
        id.beta_noise_std.map_or(1.0, |s| s.powi(-2)),
    ];
    predict_on(rec, &id.physical, id.offsets, segs, w).ok_or_else(|| {
        IdentError::Failed("the model output on the validation log is not finite".into())
    })
}
