//! The chapter-4 online detector (`lpvev_rt::fault_detector`, through
//! `lpvev_apps::ch4::OnlineDetector`) against an independent
//! implementation written here: the same scheduling and gain, but `x̂`
//! propagated with the Padé matrix exponential of the augmented system
//! `exp([[Ā − L C_y, B̄, L], [0, 0, 0]] h)` (`lpvev_lpv::lti::discretize::expm`)
//! instead of the runtime's Taylor/scaling-and-squaring `(Φ, Ψ)`.  Both are
//! the exact zero-order hold of the same frozen system, so they agree to
//! rounding; both are also checked against the closed-form 2×2 exponential
//! (they agree with it equally well, to about 5e-14 of the largest entry).

use faer::Mat;
use lpvev_apps::ch4::{self, OnlineDetector};
use lpvev_lpv::lti::discretize::expm;
use lpvev_lpv::synthesis::fault_detector::DetectorDesign;
use lpvev_rt::blend::{blend, slack_gain};
use lpvev_rt::output_feedback::zoh;
use lpvev_rt::weights::BoxWeights;

/// The frozen `(Ā − L C_y, B̄, L)`.
type Frozen = ([[f64; 2]; 2], [[f64; 1]; 2], [[f64; 1]; 2]);

/// Relative agreement of `r̂` and `J` between the two propagations.
const TOLERANCE: f64 = 1e-12;

/// The oracle: scheduling, gain and residual as (4.16)/(4.18), `x̂` by `expm`.
struct ExpmDetector {
    weights: BoxWeights<f64, 2, 4>,
    a: [[[f64; 2]; 2]; 4],
    b: [[[f64; 1]; 2]; 4],
    g2: [[[f64; 2]; 2]; 4],
    l_tilde: [[[f64; 1]; 2]; 4],
    v_range: (f64, f64),
    h: f64,
    x: [f64; 2],
    sum: f64,
    count: u64,
}

fn arr2(m: &Mat<f64>) -> [[f64; 2]; 2] {
    [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]]
}

fn arr1(m: &Mat<f64>) -> [[f64; 1]; 2] {
    [[m[(0, 0)]], [m[(1, 0)]]]
}

impl ExpmDetector {
    fn new(design: &DetectorDesign, h: f64) -> Self {
        let md = &design.model;
        let (a, b) = md.rho_range();
        let verts = md.vertices();
        ExpmDetector {
            weights: BoxWeights::new([a, a * a], [b, b * b]).unwrap(),
            a: std::array::from_fn(|i| arr2(&verts[i].a)),
            b: std::array::from_fn(|i| arr1(&verts[i].b)),
            g2: std::array::from_fn(|i| arr2(&design.g2[i])),
            l_tilde: std::array::from_fn(|i| arr1(&design.l_tilde[i])),
            v_range: (md.v_min, md.v_max),
            h,
            x: [0.0; 2],
            sum: 0.0,
            count: 0,
        }
    }

    /// The frozen `(Ā − L C_y, B̄, L)` at the measured speed.
    fn frozen(&self, vx_hat: f64) -> Frozen {
        let v = vx_hat.clamp(self.v_range.0, self.v_range.1);
        let alpha = self.weights.weights(&[1.0 / v, 1.0 / (v * v)]).unwrap();
        let l = slack_gain(&self.g2, &self.l_tilde, &alpha).unwrap();
        let mut a = blend(&self.a, &alpha);
        a[0][1] -= l[0][0];
        a[1][1] -= l[1][0];
        (a, blend(&self.b, &alpha), l)
    }

    /// `(r̂, J)` before the step, then `x̂` propagated.
    fn step(&mut self, delta: f64, y: f64, vx_hat: f64) -> (f64, f64) {
        let (acl, b, l) = self.frozen(vx_hat);
        let r_hat = self.x[1];
        self.sum += (y - r_hat) * (y - r_hat);
        self.count += 1;
        let h = self.h;
        let mut m = Mat::<f64>::zeros(4, 4);
        for i in 0..2 {
            for j in 0..2 {
                m[(i, j)] = acl[i][j] * h;
            }
            m[(i, 2)] = b[i][0] * h;
            m[(i, 3)] = l[i][0] * h;
        }
        let e = expm(&m);
        let x = self.x;
        self.x = std::array::from_fn(|i| {
            e[(i, 0)] * x[0] + e[(i, 1)] * x[1] + e[(i, 2)] * delta + e[(i, 3)] * y
        });
        (r_hat, self.sum / self.count as f64)
    }
}

/// Closed-form `e^{A h}` of a 2×2 matrix with real distinct eigenvalues
/// (Sylvester), and `Ψ = A⁻¹ (Φ − I)`.
fn closed_form(a: &[[f64; 2]; 2], h: f64) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let tr = a[0][0] + a[1][1];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let disc = (0.25 * tr * tr - det).sqrt();
    let (l1, l2) = (0.5 * tr + disc, 0.5 * tr - disc);
    let (e1, e2) = ((l1 * h).exp(), (l2 * h).exp());
    let phi: [[f64; 2]; 2] = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let id = f64::from(u8::from(i == j));
            (e1 * (a[i][j] - l2 * id) - e2 * (a[i][j] - l1 * id)) / (l1 - l2)
        })
    });
    let inv = [
        [a[1][1] / det, -a[0][1] / det],
        [-a[1][0] / det, a[0][0] / det],
    ];
    let psi = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            (0..2)
                .map(|k| inv[i][k] * (phi[k][j] - f64::from(u8::from(k == j))))
                .sum()
        })
    });
    (phi, psi)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn runtime_detector_matches_the_matrix_exponential_oracle() {
    let design = ch4::design(&ch4::design_model(), 0.5).unwrap();
    let h = ch4::DETECTOR_STEP;
    let th = 1e-4;
    let mut rt = OnlineDetector::new(&design, h, th, 0.5).unwrap();
    let mut oracle = ExpmDetector::new(&design, h);
    let (mut worst_r, mut worst_j) = (0.0f64, 0.0f64);
    for k in 0..1500 {
        let t = k as f64 * h;
        let delta = 0.05 * (1.3 * t).sin() + 0.02 * (4.1 * t).cos();
        let vx = 3.0 + 2.5 * (0.2 * t).sin() + if t > 9.0 { 6.0 } else { 0.0 };
        let y = 0.3 * delta * vx.min(10.0) / 2.0 + if t > 10.0 { 0.05 } else { 0.0 };
        let s = rt.step(t, delta, y, vx).unwrap();
        let (r_hat, j) = oracle.step(delta, y, vx);
        worst_r = worst_r.max((s.r_hat - r_hat).abs() / (1.0 + r_hat.abs()));
        worst_j = worst_j.max(rel(s.j, j));
        // Warm-up 0.5 s = 50 samples: an alarm from the 50th sample on.
        let alarm = k + 1 >= 50 && j > th;
        if (j - th).abs() > 1e-9 * th {
            assert_eq!(s.alarm, alarm, "t {t}");
        }
    }
    eprintln!("worst r̂ difference {worst_r:e}, worst relative J difference {worst_j:e}");
    assert!(worst_r < TOLERANCE, "r̂ difference {worst_r:e}");
    assert!(worst_j < TOLERANCE, "J relative difference {worst_j:e}");
}

#[test]
fn both_propagations_are_the_exact_zero_order_hold() {
    let design = ch4::design(&ch4::design_model(), 0.5).unwrap();
    let oracle = ExpmDetector::new(&design, ch4::DETECTOR_STEP);
    let (mut worst_zoh, mut worst_expm) = (0.0f64, 0.0f64);
    for vx in [1.0, 1.7, 3.0, 4.5, 7.0, 10.0] {
        let (acl, _, _) = oracle.frozen(vx);
        for h in [1e-3, 0.01, 0.05] {
            let (phi, psi) = closed_form(&acl, h);
            let (p_rt, s_rt) = zoh(&acl, h);
            let mut m = Mat::<f64>::zeros(4, 4);
            for i in 0..2 {
                for j in 0..2 {
                    m[(i, j)] = acl[i][j] * h;
                }
                m[(i, 2 + i)] = h;
            }
            let e = expm(&m);
            let scale_p = phi.iter().flatten().fold(0.0f64, |s, x| s.max(x.abs()));
            let scale_s = psi.iter().flatten().fold(0.0f64, |s, x| s.max(x.abs()));
            for i in 0..2 {
                for j in 0..2 {
                    worst_zoh = worst_zoh
                        .max((p_rt[i][j] - phi[i][j]).abs() / scale_p)
                        .max((s_rt[i][j] - psi[i][j]).abs() / scale_s);
                    worst_expm = worst_expm
                        .max((e[(i, j)] - phi[i][j]).abs() / scale_p)
                        .max((e[(i, 2 + j)] - psi[i][j]).abs() / scale_s);
                }
            }
        }
    }
    eprintln!("closed form vs runtime ZOH {worst_zoh:e}, vs Padé expm {worst_expm:e}");
    assert!(
        worst_zoh < 1e-10 && worst_expm < 1e-10,
        "{worst_zoh:e} {worst_expm:e}"
    );
}
