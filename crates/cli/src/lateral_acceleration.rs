//! The lateral acceleration of a log as the observers and the
//! identification use it: the accelerometer reading less the gravity a
//! body rolled by `φ` senses, `a_y = a_m − g sin φ`, with `φ` from a roll
//! angle column or integrated from a roll rate column
//! (docs/theory/ch3.md#output-error, docs/theory/kinematic_blend.md#roll).

use crate::spec::columns::Roll;

/// Gravity [m/s²] of the roll correction (the value of the `g` unit).
pub const G: f64 = 9.81;

/// The roll angle of a map's roll column read as `values` (SI), with the
/// accelerometer's reading `ay`: the angle as it is, or the angle
/// [`roll_from_rate`] makes of a roll rate.
pub fn roll_angle(roll: &Roll, t: &[f64], values: Vec<f64>, ay: &[f64]) -> Vec<f64> {
    match roll {
        Roll::Angle(_) => values,
        Roll::Rate(_) => roll_from_rate(t, &values, ay),
    }
}

/// `a_y ← a_y − g sin φ` row by row.
pub fn remove_roll_gravity(ay: &mut [f64], phi: &[f64]) {
    for (a, phi) in ay.iter_mut().zip(phi) {
        *a -= G * phi.sin();
    }
}

/// The roll angle from the roll rate `p` and the accelerometer's reading
/// `ay`: the trapezoidal integral `Φ` less the unknown initial angle and the
/// drift of a constant gyro offset, both from the least squares
/// `Φ ≈ K a_y + c t + d` (`lpvev_apps::ch3::output_error::kinematic::roll_fit`,
/// docs/theory/kinematic_blend.md#roll: the roll follows `K a_y` on
/// average, so a log that turns more one way than the other keeps its mean
/// roll).  Without cornering (no fit) the integral less its least-squares
/// straight line in `t` (the mean roll taken as zero).
pub fn roll_from_rate(t: &[f64], p: &[f64], ay: &[f64]) -> Vec<f64> {
    use lpvev_apps::ch3::output_error::kinematic::{integral, roll_fit};
    let phi = integral(t, p);
    let t0 = t.first().copied().unwrap_or(0.0);
    if let Some(f) = roll_fit(t, p, ay) {
        return t
            .iter()
            .zip(&phi)
            .map(|(x, y)| y - f.rate_offset * (x - t0) - f.intercept)
            .collect();
    }
    let n = t.len() as f64;
    let (mt, mp) = (t.iter().sum::<f64>() / n, phi.iter().sum::<f64>() / n);
    let stt: f64 = t.iter().map(|x| (x - mt).powi(2)).sum();
    let stp: f64 = t.iter().zip(&phi).map(|(x, y)| (x - mt) * (y - mp)).sum();
    let slope = if stt > 0.0 { stp / stt } else { 0.0 };
    t.iter()
        .zip(&phi)
        .map(|(x, y)| y - mp - slope * (x - mt))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roll_from_rate_recovers_a_zero_mean_roll_angle_despite_a_gyro_offset() {
        // φ(t) = 0.02 cos(2t) on [0, 2π] (zero mean, no linear trend: the
        // detrending leaves it as it is) read by a gyro with a 0.01 rad/s
        // offset, from an unknown initial angle.
        let t: Vec<f64> = (0..=6283).map(|k| 1e-3 * k as f64).collect();
        let p: Vec<f64> = t.iter().map(|t| -0.04 * (2.0 * t).sin() + 0.01).collect();
        let phi = roll_from_rate(&t, &p, &vec![0.0; t.len()]);
        let worst = t
            .iter()
            .zip(&phi)
            .map(|(t, f)| (f - 0.02 * (2.0 * t).cos()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-4, "{worst}");
    }

    #[test]
    fn roll_from_rate_keeps_the_mean_roll_of_a_log_that_turns_one_way() {
        // Hand-made log: it starts in a steady left turn (4 m/s²) that
        // ends at t = 5 s through a 0.5-s ramp; the body rolls K·a_y with
        // K = 0.008 rad per m/s² (so the initial angle, 0.032 rad, is
        // unknown to the integral) plus a 0.5-Hz wobble the reading does
        // not show; the gyro has a 0.003 rad/s offset. (A constant roll
        // that the reading does not follow, a banked road, is an
        // accelerometer offset to this method: not recoverable.)
        let k = 0.008;
        let t: Vec<f64> = (0..=10_000).map(|i| 1e-3 * i as f64).collect();
        let ay: Vec<f64> = t
            .iter()
            .map(|&t| 4.0 * ((5.0 - t) / 0.5).clamp(0.0, 1.0))
            .collect();
        let phi_true: Vec<f64> = t
            .iter()
            .zip(&ay)
            .map(|(&t, a)| k * a + 0.002 * (std::f64::consts::PI * t).sin())
            .collect();
        let p: Vec<f64> = (0..t.len())
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(t.len() - 1));
                (phi_true[b] - phi_true[a]) / (t[b] - t[a]) + 0.003
            })
            .collect();
        let phi = roll_from_rate(&t, &p, &ay);
        let worst = phi
            .iter()
            .zip(&phi_true)
            .map(|(f, w)| (f - w).abs())
            .fold(0.0, f64::max);
        // The mean-zero detrend (the fallback) is off by 0.039 rad here.
        assert!(worst < 1.5e-3, "{worst}");
    }
}
