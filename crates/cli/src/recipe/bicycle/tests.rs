//! Tests of the bicycle-layout design: the design file round trip and the
//! `[uncertainty]` robustness check.

use super::*;
use crate::recipe::bicycle_design as design;
use lpvev_lpv::synthesis::{observer, state_feedback_quadratic};

/// The parts of a design for the robustness check (`H_z = I`, known steering).
fn test_parts(plant: &PolytopicSystem, d: &Design, kind: OnlineKind, w: f64) -> Parts {
    Parts {
        kind,
        plant: plant.clone(),
        designed: None,
        design: d.clone(),
        online: Vec::new(),
        hz: Mat::identity(2, 2),
        steering_known: true,
        input_weight: w,
        measurements: MeasurementSet::yaw_rate(0.0).unwrap(),
        kinematic_blend: None,
    }
}

fn spec(text: &str) -> DesignSpec {
    toml::from_str(text).expect("example spec")
}

#[test]
fn the_design_file_round_trips_exactly() {
    let f = design(&spec(include_str!(
        "../../../../../examples/ch1_observer.toml"
    )))
    .unwrap();
    let text = serde_json::to_string_pretty(&f).unwrap();
    let back: BicycleDesign = serde_json::from_str(&text).unwrap();
    // The tightness is measured by `design` and printed by `--json`, not
    // written into the file (format 2 unchanged): it reads back as `None`.
    assert!(f.certificate.tightness.is_some());
    assert!(!text.contains("gamma_over_true_peak") && !text.contains("true_peak"));
    let mut written = f.clone();
    written.certificate.tightness = None;
    assert_eq!(back, written, "every f64 reads back bit for bit");
    assert!(back.check().is_ok());
}

#[test]
fn robustness_check_is_exact_without_deviation_and_grows_with_it() {
    // With no deviation and the exact chord map, plant and observer model
    // coincide and the steering is known: the error is not excited at all.
    let mut s = spec(include_str!("../../../../../examples/ch1_observer.toml"));
    s.uncertainty = Default::default();
    let f = design(&s).unwrap();
    assert!(f.certificate.robustness.is_none());
    let params = s.vehicle.resolve().unwrap();
    let b = bicycle_of(&params);
    let map = s.scheduling.resolve().unwrap().map;
    let plant = b.observer_polytope(map).unwrap();
    let d = observer(&plant, &Mat::identity(2, 2), &s.options.resolve().unwrap()).unwrap();
    let none = Uncertainty::default();
    let r0 = robustness::check(
        &b,
        &test_parts(&plant, &d, OnlineKind::Observer, 0.0),
        &none,
    )
    .unwrap();
    assert!(r0.holds && r0.worst_hinf < 1e-9, "{r0:?}");
    let some = Uncertainty {
        cornering_stiffness: 0.1,
        mass: 0.0,
    };
    let small = robustness::check(
        &b,
        &test_parts(&plant, &d, OnlineKind::Observer, 0.0),
        &some,
    )
    .unwrap();
    let larger = robustness::check(
        &b,
        &test_parts(&plant, &d, OnlineKind::Observer, 0.0),
        &Uncertainty {
            cornering_stiffness: 0.3,
            ..some
        },
    )
    .unwrap();
    assert!(
        small.worst_hinf > 1e-6 && larger.worst_hinf > small.worst_hinf,
        "{small:?} {larger:?}"
    );
    assert_eq!(small.points, 2 * ROBUST_GRID);
}

#[test]
fn nominal_feedback_robustness_stays_within_the_certified_bound() {
    // Δ = 0: the frozen closed loops are those of the grid verification,
    // so their H∞ norms are bounded by γ*.
    let s = spec(include_str!(
        "../../../../../examples/ch1_state_feedback.toml"
    ));
    let params = s.vehicle.resolve().unwrap();
    let b = bicycle_of(&params);
    let sched = s.scheduling.resolve().unwrap();
    let plant = b
        .state_feedback_polytope(sched.map, 1e-4)
        .unwrap()
        .with_parameter_rates(&[(-3.0, 3.0)])
        .unwrap();
    let d = state_feedback_quadratic(&plant, &DesignOptions::default()).unwrap();
    let r = robustness::check(
        &b,
        &test_parts(&plant, &d, OnlineKind::StateFeedback, 1e-4),
        &Uncertainty::default(),
    )
    .unwrap();
    assert!(
        r.holds && r.worst_hinf <= d.gamma * (1.0 + 1e-6),
        "{r:?} vs γ {}",
        d.gamma
    );
    assert!(
        r.worst_hinf > 0.5 * d.grid.worst_hinf,
        "{r:?} vs grid {}",
        d.grid.worst_hinf
    );
}
