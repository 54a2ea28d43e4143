use super::*;
use crate::kinematic::KinematicBlend;

const SETTINGS: GnssSettings<f64> = GnssSettings {
    omega: 0.5,
    crossover: 2.0,
    v_min: 5.0,
    timeout: 1.0,
};

type Fusion = GnssFusion<f64, 64>;

#[test]
fn constructor_refuses_bad_data() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        for k in 0..4 {
            let mut s = SETTINGS;
            match k {
                0 => s.omega = bad,
                1 => s.crossover = bad,
                2 => s.v_min = bad,
                _ => s.timeout = bad,
            }
            assert_eq!(Fusion::new(s, 0.0, 10.0), Err(RtError::InvalidData));
        }
    }
    assert_eq!(
        Fusion::new(SETTINGS, f64::NAN, 10.0),
        Err(RtError::NonFinite)
    );
    assert_eq!(
        Fusion::new(SETTINGS, 0.0, 10.0).unwrap().with_scale(0.0),
        Err(RtError::InvalidData)
    );
}

#[test]
fn a_silent_receiver_leaves_the_kinematic_blend() {
    // A second algorithm: without samples the fusion is the kinematic
    // blend of crossover k (offset 0), step for step.
    let mut f = Fusion::new(SETTINGS, 0.01, 20.0)
        .unwrap()
        .with_scale(1.1)
        .unwrap();
    let mut b = KinematicBlend::new(2.0, 5.0, 0.01, 20.0)
        .unwrap()
        .with_scale(1.1)
        .unwrap();
    for k in 0..500 {
        let t = 0.01 * k as f64;
        let (anchor, ay, r, vx) = (0.02 * t.sin(), 3.0 * t.cos(), 0.1 * t.sin(), 15.0 + t);
        f.step(anchor, ay, r, vx, 0.01).unwrap();
        b.step(anchor, ay, r, vx, 0.01).unwrap();
        assert!(!f.is_fresh());
    }
    assert!((f.lateral_velocity() - b.lateral_velocity()).abs() < 1e-15);
}

/// A straight drive at `v` whose lateral velocity is the ramp
/// `v_y = a t` (so `a_y = a`, `r = 0`: the kinematics exact), with a
/// noise-free receiver of `period` and `latency` whose samples are fused
/// at their arrival; returns the largest error and the final offset.
fn ramp(period: f64, latency: f64, offset: f64) -> (f64, f64) {
    let (v, a, h) = (20.0, 0.2, 0.01);
    let mut f = Fusion::new(SETTINGS, 0.0, v).unwrap();
    // The sample of time 0 starts the receiver's clock at once (a silent
    // start would hold the anchor over each step, which is not exact on a
    // ramp).
    f.fuse(0.0, 0.0).unwrap();
    let mut fused = 1usize;
    let mut worst: f64 = 0.0;
    for k in 0..3000 {
        let t = h * k as f64;
        loop {
            let tm = fused as f64 * period;
            if t + 1e-9 < tm + latency {
                break;
            }
            f.fuse(a * tm, (t - tm).max(0.0)).unwrap();
            fused += 1;
        }
        worst = worst.max((f.lateral_velocity() - a * t).abs());
        f.step(a * t / v, a + offset, 0.0, v, h).unwrap();
    }
    (worst, f.offset())
}

#[test]
fn a_delayed_receiver_is_fused_at_its_measurement_time() {
    // Hand-derived: every sample equals the truth at its measurement time,
    // where the history holds the truth, so no correction is made and the
    // estimate stays the truth to rounding, whether the latency is shorter
    // than the period (50 ms at 10 Hz) or longer (250 ms: a sample arrives
    // after the next one was measured; the history's correction keeps the
    // comparison exact).
    for latency in [0.0, 0.05, 0.25] {
        let (worst, c) = ramp(0.1, latency, 0.0);
        assert!(worst < 1e-11, "latency {latency}: {worst}");
        assert!(c.abs() < 1e-11, "latency {latency}: offset {c}");
    }
}

#[test]
fn a_constant_kinematic_offset_is_estimated() {
    // Hand-derived: with a reading whose kinematic rate is off by a
    // constant c, the second-order filter's offset state takes it up and
    // the estimate returns to the truth (ë + 2ω ė + ω² e = 0 in the
    // continuous limit; 30 s is 15 time constants of ω = 0.5 1/s), with
    // the receiver's latency longer than its period as well.
    for latency in [0.05, 0.25] {
        let (_, c) = ramp(0.1, latency, 0.05);
        assert!((c - 0.05).abs() < 1e-4, "latency {latency}: offset {c}");
    }
    let (v, h) = (20.0, 0.01);
    let mut f = Fusion::new(SETTINGS, 0.0, v).unwrap();
    for k in 0..3000 {
        if k % 10 == 5 {
            f.fuse(0.0, 0.05).unwrap();
        }
        f.step(0.0, 0.05, 0.0, v, h).unwrap();
    }
    assert!(
        f.lateral_velocity().abs() < 1e-4,
        "{}",
        f.lateral_velocity()
    );
    assert!((f.offset() - 0.05).abs() < 1e-4);
}

#[test]
fn the_timeout_hands_the_estimate_back_to_the_observer() {
    let mut f = Fusion::new(SETTINGS, 0.0, 20.0).unwrap();
    f.step(0.0, 0.0, 0.0, 20.0, 0.01).unwrap();
    // The first sample only starts the clock.
    f.fuse(1.0, 0.0).unwrap();
    assert!(f.is_fresh());
    assert_eq!(f.lateral_velocity(), 0.0);
    for _ in 0..99 {
        f.step(0.0, 0.0, 0.0, 20.0, 0.01).unwrap();
    }
    assert!(f.is_fresh(), "0.99 s is within the timeout");
    f.step(0.0, 0.0, 0.0, 20.0, 0.02).unwrap();
    assert!(!f.is_fresh());
    // Silent: the anchor (β = 0.01 at 20 m/s) pulls with k = 2 1/s.
    for _ in 0..500 {
        f.step(0.01, 0.0, 0.0, 20.0, 0.01).unwrap();
    }
    assert!((f.lateral_velocity() - 0.2).abs() < 0.2 * (-10.0f64).exp() + 1e-12);
}

#[test]
fn bad_samples_leave_the_state() {
    let mut f = Fusion::new(SETTINGS, 0.01, 20.0).unwrap();
    for _ in 0..10 {
        f.step(0.01, 0.0, 0.0, 20.0, 0.01).unwrap();
    }
    f.fuse(0.2, 0.0).unwrap();
    f.step(0.01, 0.0, 0.0, 20.0, 0.01).unwrap();
    let before = f;
    assert_eq!(f.fuse(f64::NAN, 0.0), Err(RtError::NonFinite));
    assert_eq!(f.fuse(0.2, -0.01), Err(RtError::NonFinite));
    // Older than a full history (8 steps of 10 ms); before the first
    // step of a history not yet full, the initial estimate.
    let mut short = GnssFusion::<f64, 8>::new(SETTINGS, 0.01, 20.0).unwrap();
    let mut early = short;
    early.fuse(0.2, 0.5).unwrap();
    for _ in 0..8 {
        short.step(0.01, 0.0, 0.0, 20.0, 0.01).unwrap();
    }
    let full = short;
    assert_eq!(short.fuse(0.2, 0.085), Err(RtError::InvalidData));
    assert_eq!(short, full);
    short.fuse(0.2, 0.075).unwrap();
    // Measured before the last sample fused.
    assert_eq!(f.fuse(0.2, 0.02), Err(RtError::InvalidData));
    assert_eq!(f.step(0.0, 0.0, 0.0, 20.0, 0.0), Err(RtError::NonFinite));
    assert_eq!(
        f.step(0.0, 1e308, -1e308, 1e308, 1.0),
        Err(RtError::Overflow)
    );
    assert_eq!(f, before);
    assert_eq!(f.sideslip(f64::NAN), Err(RtError::NonFinite));
    assert!((f.sideslip(1.0).unwrap() - f.lateral_velocity() / 5.0).abs() < 1e-15);
}

#[test]
fn a_history_of_none_takes_only_current_samples() {
    let mut f = GnssFusion::<f32, 0>::new(
        GnssSettings {
            omega: 0.5,
            crossover: 2.0,
            v_min: 5.0,
            timeout: 1.0,
        },
        0.0,
        20.0,
    )
    .unwrap();
    f.step(0.0, 0.0, 0.0, 20.0, 0.1).unwrap();
    f.fuse(0.1, 0.0).unwrap();
    f.step(0.0, 0.0, 0.0, 20.0, 0.1).unwrap();
    assert_eq!(f.fuse(0.1, 0.05), Err(RtError::InvalidData));
    f.fuse(0.1, 0.0).unwrap();
    // k₁ = 2ωΔ = 0.1 of the error 0.1.
    assert!((f.lateral_velocity() - 0.01).abs() < 1e-7);
}

#[test]
fn a_late_sample_is_fused_as_if_it_had_come_at_once() {
    // Hand-derived: on a straight drive (v_y = 0 in truth) with a reading
    // whose kinematic rate is off by 0.05 m/s², the fusion of a receiver
    // with latency τ, just after the arrival of the sample of time t_m, is
    // the fusion of the same receiver without latency at t_m carried
    // forward by the kinematics: v_y = v₀(t_m) + (0.05 − c₀(t_m)) τ and
    // c = c₀(t_m).  With τ = 0.25 s > the period 0.1 s, this holds only if
    // each correction is also carried into the history that the next
    // samples are compared with.
    let (v, h, period, bias) = (20.0, 0.01, 0.1, 0.05);
    let run = |latency: f64, out: &mut [(f64, f64); 200]| {
        let mut f = Fusion::new(SETTINGS, 0.0, v).unwrap();
        f.fuse(0.0, 0.0).unwrap();
        let mut k = 1usize;
        for n in 0..2000 {
            let t = h * n as f64;
            while k < out.len() && t + 1e-9 >= k as f64 * period + latency {
                let age = (t - k as f64 * period).max(0.0);
                f.fuse(0.0, age).unwrap();
                out[k] = (f.lateral_velocity(), f.offset());
                k += 1;
            }
            f.step(0.0, bias, 0.0, v, h).unwrap();
        }
        k
    };
    let (mut now, mut late) = ([(0.0, 0.0); 200], [(0.0, 0.0); 200]);
    assert!(run(0.0, &mut now) > 150);
    let tau = 0.25;
    let fused = run(tau, &mut late);
    assert!(fused > 150);
    for k in 1..fused {
        let (v0, c0) = now[k];
        let want = v0 + (bias - c0) * tau;
        assert!(
            (late[k].0 - want).abs() < 1e-12 && (late[k].1 - c0).abs() < 1e-14,
            "sample {k}: {:?} vs ({want}, {c0})",
            late[k]
        );
    }
    // The filter did correct: the offset is estimated.
    assert!((now[fused - 1].1 - bias).abs() < 0.01 * bias);
}

/// The steady amplitude of the fusion's error on a straight drive
/// (truth `v_y = 0`) with a receiver error `a_g sin(Ωt)` at 10 Hz without
/// latency and a kinematic-rate error `a_n sin(Ωt)`: the largest `|v̂_y|`
/// over 20 periods after 60 s.
fn amplitude(omega_drive: f64, (a_g, a_n): (f64, f64)) -> f64 {
    let (v, h, period) = (20.0, 0.01, 0.1);
    let mut f = Fusion::new(SETTINGS, 0.0, v).unwrap();
    f.fuse(0.0, 0.0).unwrap();
    let mut next = period;
    // 20 periods after 60 s of transient (30 time constants of ω).
    let tail = (20.0 * 2.0 * core::f64::consts::PI / omega_drive / h) as usize;
    let n = tail + 6000;
    let mut peak: f64 = 0.0;
    for k in 0..n {
        let t = h * k as f64;
        if t + 1e-9 >= next {
            f.fuse(a_g * (omega_drive * next).sin(), (t - next).max(0.0))
                .unwrap();
            next += period;
        }
        if k + tail >= n {
            peak = peak.max(f.lateral_velocity().abs());
        }
        // The kinematic rate's error, held over the step at its midpoint.
        let rate = a_n * (omega_drive * (t + 0.5 * h)).sin();
        f.step(0.0, rate, 0.0, v, h).unwrap();
    }
    peak
}

#[test]
fn the_gains_of_the_fusion_are_those_of_its_continuous_filter() {
    // Hand-derived (docs/theory/kinematic_blend.md#gnss-gains): the error
    // e = s/(s+ω)² n + (2ωs+ω²)/(s+ω)² e_g, whose L₂ gains are 2/√3 from
    // the receiver's error (at Ω = ω/√2) and 1/(2ω) from the kinematic
    // rate's (at Ω = ω).  The discrete fusion (ωT = 0.05) is within 3 %.
    let w = SETTINGS.omega;
    let g = amplitude(w / 2f64.sqrt(), (1.0, 0.0));
    assert!(
        (g / (2.0 / 3f64.sqrt()) - 1.0).abs() < 0.03,
        "receiver gain {g}"
    );
    assert!(g > 1.0, "the receiver's error is amplified near ω: {g}");
    let gn = amplitude(w, (0.0, 1.0));
    assert!((gn * 2.0 * w - 1.0).abs() < 0.03, "kinematic gain {gn}");
    // Off the peak frequencies the gains are lower.
    for f in [0.2, 3.0] {
        let (off_g, off_n) = (
            amplitude(f * w / 2f64.sqrt(), (1.0, 0.0)),
            amplitude(f * w, (0.0, 1.0)),
        );
        assert!(
            off_g < g && off_n < gn,
            "{f}: {off_g} vs {g}, {off_n} vs {gn}"
        );
    }
}
