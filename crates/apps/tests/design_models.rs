//! The design models of `lpvev_lpv::model` against the simulator's linear
//! models (`lpvev_vehicle::linear`), bit for bit, and the chapter
//! applications' derivations from the presets.

use lpvev_apps::{ch4, ch6};
use lpvev_vehicle::linear::path_following;
use lpvev_vehicle::presets;

#[test]
fn path_following_model_is_the_simulator_s_bit_for_bit() {
    let p = presets::car_ch6();
    let m = ch6::design::design_params(&p);
    for vx in [15.0, 20.0, ch6::design::DESIGN_SPEED, 33.3] {
        for c in [
            1.0,
            1.0 + p.cornering_uncertainty,
            1.0 - p.cornering_uncertainty,
        ] {
            let want = path_following(&p, vx, p.cf() * c, p.cr() * c);
            let (a, b) = m.matrices(vx, c);
            for i in 0..4 {
                for j in 0..4 {
                    assert_eq!(a[(i, j)], want.a[i][j], "vx {vx}, c {c}");
                }
                assert_eq!(b[(i, 0)], want.b[i][0], "vx {vx}, c {c}");
            }
        }
    }
    // The factorisation is exact at the corners.
    let (_, err) = ch6::design::plant(&p).unwrap();
    assert!(err < 1e-9, "factorisation error {err}");
    // Another speed gives another plant.
    let here = ch6::design::plant_at(&p, ch6::design::DESIGN_SPEED).unwrap();
    let other = ch6::design::plant_at(&p, 15.0).unwrap();
    assert!((other.a(0.0) - here.a(0.0)).norm_max() > 1e-3);
}

#[test]
fn chapter_4_design_model_is_the_preset_with_the_design_bounds() {
    let p = presets::egv_ch4();
    let (cf, cr) = p.derived().axle_cornering_stiffness;
    let m = ch4::design_model();
    assert_eq!(
        (m.m, m.lf, m.lr, m.iz, m.cf, m.cr),
        (p.m, p.lf, p.lr, p.iz, cf, cr)
    );
    assert_eq!((m.dcf, m.dcr), (0.2 * cf, 0.2 * cr));
    assert_eq!((m.v_min, m.v_max, m.kappa), (1.0, 10.0, 0.1));
    m.validate().unwrap();
}
