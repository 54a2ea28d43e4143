//! The lateral acceleration of a log as the observers and the
//! identification use it: the accelerometer reading less the gravity a
//! body rolled by `φ` senses, `a_y = a_m − g sin φ`, with `φ` from a roll
//! angle column or integrated from a roll rate column
//! (docs/theory/ch3.md#output-error).

use crate::spec::columns::Roll;

/// Gravity [m/s²] of the roll correction (the value of the `g` unit).
pub const G: f64 = 9.81;

/// The roll angle of a map's roll column read as `values` (SI): the angle
/// as it is, or the angle [`roll_from_rate`] makes of a roll rate.
pub fn roll_angle(roll: &Roll, t: &[f64], values: Vec<f64>) -> Vec<f64> {
    match roll {
        Roll::Angle(_) => values,
        Roll::Rate(_) => roll_from_rate(t, &values),
    }
}

/// `a_y ← a_y − g sin φ` row by row.
pub fn remove_roll_gravity(ay: &mut [f64], phi: &[f64]) {
    for (a, phi) in ay.iter_mut().zip(phi) {
        *a -= G * phi.sin();
    }
}

/// The roll angle from the roll rate: the trapezoidal integral, less its
/// least-squares straight line (the unknown initial angle and the drift of
/// a constant gyro offset; the mean roll over the log is taken as zero).
pub fn roll_from_rate(t: &[f64], p: &[f64]) -> Vec<f64> {
    let mut phi = vec![0.0; t.len()];
    for k in 1..t.len() {
        phi[k] = phi[k - 1] + 0.5 * (p[k] + p[k - 1]) * (t[k] - t[k - 1]);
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
        let phi = roll_from_rate(&t, &p);
        let worst = t
            .iter()
            .zip(&phi)
            .map(|(t, f)| (f - 0.02 * (2.0 * t).cos()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-4, "{worst}");
    }
}
