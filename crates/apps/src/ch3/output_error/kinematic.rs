//! The kinematic scale of a measured lateral acceleration
//! (docs/theory/kinematic_blend.md#scale): the accelerometer's reading per
//! unit of the kinematic `v_x r`, from the integrated signals, with no
//! model and no true sideslip.

use super::Record;

/// Cumulative trapezoid integral of `u` sampled at `t` (0 at `t[0]`).
pub fn integral(t: &[f64], u: &[f64]) -> Vec<f64> {
    let n = t.len().min(u.len());
    let mut out = vec![0.0; n];
    for k in 1..n {
        out[k] = out[k - 1] + 0.5 * (t[k] - t[k - 1]) * (u[k] + u[k - 1]);
    }
    out
}

/// Least squares of `y ≈ Σᵢ θᵢ xᵢ` for three regressors (normal equations,
/// Cramer's rule); `None` for a singular system.
fn least_squares3(x: [&[f64]; 3], y: &[f64]) -> Option<[f64; 3]> {
    let mut g = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for i in 0..3 {
        for j in 0..3 {
            g[i][j] = x[i].iter().zip(x[j]).map(|(a, c)| a * c).sum();
        }
        b[i] = x[i].iter().zip(y).map(|(a, c)| a * c).sum();
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&g);
    let scale = g.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    // NaN-safe: a NaN determinant is singular too.
    if d.abs().partial_cmp(&(1e-12 * scale.powi(3))) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    Some(core::array::from_fn(|k| {
        let mut m = g;
        for i in 0..3 {
            m[i][k] = b[i];
        }
        det(&m) / d
    }))
}

/// The static gain and offset of a lateral accelerometer in the kinematic
/// sense (docs/theory/kinematic_blend.md#scale): its reading is
/// `scale · (v̇_y + v_x r) + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicFit {
    /// The reading per unit of kinematic lateral acceleration (> 0).
    pub scale: f64,
    /// The reading's offset [m/s²]: the given `b_a` plus what the fit's
    /// trend `c t` takes up.
    pub offset: f64,
}

/// The kinematic fit of the lateral acceleration of `rec`
/// (docs/theory/kinematic_blend.md#scale), with the yaw-rate and
/// lateral-acceleration offsets `b_r`, `b_a` subtracted: with `A(t) = ∫(a_y,m − b_a)` and
/// `V(t) = ∫v_x (r_m − b_r)`, the least-squares `s`, `c` of
/// `A = s V + c t + d`.  The kinematics `a_y = v̇_y + v_x r` give
/// `A = s (v_y(t) − v_y(0) + V)` for a reading `s a_y`: `v_y` stays small
/// while `V` wanders far on a drive with cornering, and `c t` takes up what
/// is left of the offsets (so the offset is `b_a + c`).  `s` is the
/// accelerometer's static gain, gravity along the rolled axis included.
/// `None` without a lateral acceleration, for a log without cornering, or
/// for a non-finite result.
pub fn kinematic_fit(rec: &Record, b_r: f64, b_a: f64) -> Option<KinematicFit> {
    let ay: Vec<f64> = rec.ay.as_ref()?.iter().map(|a| a - b_a).collect();
    let vr: Vec<f64> = rec
        .vx
        .iter()
        .zip(&rec.r)
        .map(|(v, r)| v * (r - b_r))
        .collect();
    let (a, v) = (integral(&rec.t, &ay), integral(&rec.t, &vr));
    let t0 = rec.t.first().copied().unwrap_or(0.0);
    let t: Vec<f64> = rec.t.iter().map(|x| x - t0).collect();
    let one = vec![1.0; t.len()];
    let [s, c, _] = least_squares3([&v, &t, &one], &a)?;
    let offset = b_a + c;
    (s.is_finite() && s > 0.0 && offset.is_finite()).then_some(KinematicFit { scale: s, offset })
}

/// The roll of a body-fixed accelerometer identified from a roll-rate gyro
/// (docs/theory/kinematic_blend.md#roll): the roll per unit of the reading
/// and the gyro's offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollFit {
    /// `K` [rad per m/s²]: the roll angle per unit of the lateral reading.
    pub gradient: f64,
    /// The roll-rate gyro's offset [rad/s].
    pub rate_offset: f64,
    /// `d` of the fit `∫p_m = K a_m + c t + d`, in rad (`t` from the first
    /// sample): the roll angle is `∫p_m − c t − d`.
    pub intercept: f64,
}

/// The roll fit of a log with time `t`, measured roll rate `p` and lateral
/// reading `ay` (docs/theory/kinematic_blend.md#roll): with
/// `Φ(t) = ∫p_m`, the least-squares `K`, `c` of `Φ = K a_m + c t + d`.
/// The roll follows `K a_y` at low frequency and `∫p_m = φ − φ(0) + b_p t`,
/// so `c` is the gyro's offset.  `None` for a log without cornering or a
/// non-finite result.
pub fn roll_fit(t: &[f64], p: &[f64], ay: &[f64]) -> Option<RollFit> {
    let n = t.len().min(p.len()).min(ay.len());
    let phi = integral(&t[..n], &p[..n]);
    let t0 = t.first().copied().unwrap_or(0.0);
    let tt: Vec<f64> = t[..n].iter().map(|x| x - t0).collect();
    let one = vec![1.0; n];
    let [k, c, d] = least_squares3([&ay[..n], &tt, &one], &phi)?;
    (k.is_finite() && c.is_finite() && d.is_finite()).then_some(RollFit {
        gradient: k,
        rate_offset: c,
        intercept: d,
    })
}
