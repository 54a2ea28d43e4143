//! CSV traces: one header row, comma-separated, `.` decimal point, LF,
//! shortest round-trip numbers; a non-finite value aborts the write.
//!
//! Standard columns, in this order (wheel suffix `w` ∈ {fl, fr, rl, rr}):
//!
//! | group | columns (unit in the name) |
//! |---|---|
//! | time / pose | `t_s, x_m, y_m, psi_rad` (ψ wrapped to (−π, π]) |
//! | body | `vx_mps, vy_mps, r_radps, beta_rad, ax_mps2, ay_mps2, asum_g` |
//! | driver | `delta_sw_rad, delta_cmd_rad, delta_rad, delta_dot_radps, mu` |
//! | wheel ×4 | `omega_w_radps, kappa_w, alpha_w_rad, kappa_tr_w, alpha_tr_w, vcx_w_mps, vcy_w_mps, fx_w_n, fy_w_n, fz_w_n, mal_w_nm, tm_cmd_w_nm, tm_w_nm, tb_w_nm` |
//! | steering | `tau_kp_nm, tau_align_nm` |
//! | path | `s_path_m, e_lat_m, e_psi_rad, kappa_path_1pm` (0 without a path) |
//! | sensors | `r_meas_radps, ax_meas_mps2, ay_meas_mps2, vx_wheel_mps, vx_factor_mps, vx_gps_mps, vy_gps_mps, beta_meas_rad, delta_sw_meas_rad` |
//! | network | `net_age_s, net_dropped, net_delay_s` (0 without a channel) |
//! | yaw moment | `mz_ach_nm` (book form `l_s Σ(−1)^i F_x,i`) |
//! | roll/pitch body | `roll_rad, roll_rate_radps, pitch_rad` (φ positive right side down, θ nose down; 0 on the planar body), `p_meas_radps` (the roll-rate gyro) |
//!
//! followed by the controller's own columns ([`crate::closed_loop::Controller::log_columns`]).
//! `kappa_w`/`alpha_w_rad` are the reported steady-state slips (floor v_ε),
//! `kappa_tr_w`/`alpha_tr_w` the transient slip states used by the forces.

use std::io::Write;

use crate::error::VehicleError;

const WHEELS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// Names of the standard columns, in order.
pub fn standard_columns() -> Vec<String> {
    let mut c: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "psi_rad",
        "vx_mps",
        "vy_mps",
        "r_radps",
        "beta_rad",
        "ax_mps2",
        "ay_mps2",
        "asum_g",
        "delta_sw_rad",
        "delta_cmd_rad",
        "delta_rad",
        "delta_dot_radps",
        "mu",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for w in WHEELS {
        for q in [
            "omega_{}_radps",
            "kappa_{}",
            "alpha_{}_rad",
            "kappa_tr_{}",
            "alpha_tr_{}",
            "vcx_{}_mps",
            "vcy_{}_mps",
            "fx_{}_n",
            "fy_{}_n",
            "fz_{}_n",
            "mal_{}_nm",
            "tm_cmd_{}_nm",
            "tm_{}_nm",
            "tb_{}_nm",
        ] {
            c.push(q.replace("{}", w));
        }
    }
    for s in [
        "tau_kp_nm",
        "tau_align_nm",
        "s_path_m",
        "e_lat_m",
        "e_psi_rad",
        "kappa_path_1pm",
        "r_meas_radps",
        "ax_meas_mps2",
        "ay_meas_mps2",
        "vx_wheel_mps",
        "vx_factor_mps",
        "vx_gps_mps",
        "vy_gps_mps",
        "beta_meas_rad",
        "delta_sw_meas_rad",
        "net_age_s",
        "net_dropped",
        "net_delay_s",
        "mz_ach_nm",
        "roll_rad",
        "roll_rate_radps",
        "pitch_rad",
        "p_meas_radps",
    ] {
        c.push(s.to_string());
    }
    c
}

/// An in-memory trace: column names and rows of equal length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Column names (with units).
    pub columns: Vec<String>,
    /// Rows, each `columns.len()` long.
    pub rows: Vec<Vec<f64>>,
}

impl Trace {
    /// Empty trace with the given columns.
    pub fn new(columns: Vec<String>) -> Self {
        Self {
            columns,
            rows: Vec::new(),
        }
    }

    /// Index of a column by name.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// All values of one column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.column_index(name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }

    /// Writes the CSV; fails on a non-finite value, naming column and row.
    pub fn write_csv(&self, mut w: impl Write) -> Result<(), VehicleError> {
        for (i, row) in self.rows.iter().enumerate() {
            if let Some(k) = row.iter().position(|v| !v.is_finite()) {
                return Err(VehicleError::NonFinite {
                    t: row.first().copied().unwrap_or(f64::NAN),
                    what: format!("log column `{}`, row {i}", self.columns[k]),
                });
            }
        }
        writeln!(w, "{}", self.columns.join(","))?;
        let mut line = String::new();
        for row in &self.rows {
            line.clear();
            for (k, v) in row.iter().enumerate() {
                if k > 0 {
                    line.push(',');
                }
                line.push_str(&format!("{v}"));
            }
            line.push('\n');
            w.write_all(line.as_bytes())?;
        }
        Ok(())
    }
}

/// Writes `t_s,event,detail` rows.
pub fn write_events_csv(
    events: &[(f64, String, String)],
    mut w: impl Write,
) -> Result<(), VehicleError> {
    writeln!(w, "t_s,event,detail")?;
    for (t, e, d) in events {
        writeln!(w, "{t},{e},{}", d.replace(',', ";"))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_unique_and_csv_round_trips() {
        let c = standard_columns();
        let mut sorted = c.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), c.len());
        let mut t = Trace::new(vec!["t_s".into(), "x_m".into()]);
        t.rows.push(vec![0.001, 1.0 / 3.0]);
        let mut out = Vec::new();
        t.write_csv(&mut out).unwrap();
        let s = String::from_utf8(out).unwrap();
        let last = s.lines().nth(1).unwrap();
        let x: f64 = last.split(',').nth(1).unwrap().parse().unwrap();
        assert_eq!(x, 1.0 / 3.0);
        t.rows.push(vec![0.002, f64::NAN]);
        assert!(t.write_csv(Vec::new()).is_err());
    }
}
