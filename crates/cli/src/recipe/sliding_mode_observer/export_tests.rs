//! Tests of the sliding-mode observer export.

use super::*;
use crate::recipe::design_file::{DetailedDesign, RecipeData};
use crate::recipe::sliding_mode_observer::online::tests::design;

/// The numbers of the C initialiser `name = {…};` of `header`.
fn constant(header: &str, name: &str) -> Vec<f64> {
    let start = header.find(&format!("{name} = ")).expect(name);
    let rest = &header[start + name.len() + 3..];
    rest[..rest.find(';').expect("end")]
        .split(|c: char| c == '{' || c == '}' || c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().expect("number"))
        .collect()
}

#[test]
fn export_smo_writes_w_as_the_inverse_of_p_times_c_transpose() {
    // Independent truth: for C = [0 1], P⁻¹Cᵀ is the second column of
    // the 2 × 2 inverse adj(P)/det P.
    let d = design();
    let x = smo_data::<1>(d).unwrap();
    assert_eq!(x.c, [[0.0, 1.0]]);
    let p = x.p;
    let det = p[0][0] * p[1][1] - p[0][1] * p[1][0];
    let want = [-p[0][1] / det, p[0][0] / det];
    let h = c_header(d).unwrap();
    let w = constant(&h, "LPVEV_W[2][1]");
    let cw = constant(&h, "LPVEV_CW[1][1]");
    for i in 0..2 {
        assert!(
            (w[i] - want[i]).abs() <= 1e-13 * want[i].abs(),
            "{w:?} vs {want:?}"
        );
    }
    assert_eq!(cw, vec![w[1]]);
    // The design numbers read back exactly.
    assert_eq!(constant(&h, "LPVEV_C1[LPVEV_NV]"), x.c1.to_vec());
    assert_eq!(constant(&h, "LPVEV_C2[LPVEV_NV]"), x.c2.to_vec());
    assert_eq!(constant(&h, "LPVEV_EPS_Y"), vec![x.eps_y]);
    // B₂ⱼ = [0, 1/I_z]ᵀ of the design vehicle (the yaw moment enters
    // the yaw equation only), as written under vertices[].b2.
    let iz = d.spec.vehicle.resolve().unwrap().iz;
    let b2 = constant(&h, "LPVEV_B2[LPVEV_NV][2][1]");
    assert_eq!(b2.len(), 8);
    for j in 0..4 {
        assert_eq!(b2[2 * j], 0.0);
        assert!((b2[2 * j + 1] - 1.0 / iz).abs() <= 1e-15 / iz, "{b2:?}");
    }
    assert!(h.contains("#define LPVEV_SWITCHING_DEAD_ZONE 1"));
    assert!(h.contains("the injection stops on the boundary"));
}

/// The recipe data of `d`, to edit.
fn own_of(d: &DetailedDesign) -> crate::recipe::sliding_mode_observer::Data {
    d.data
        .own
        .get::<crate::recipe::sliding_mode_observer::Data>()
        .expect("a sliding-mode observer design")
        .clone()
}

#[test]
fn export_smo_follows_the_switching_form_and_refuses_an_indefinite_p() {
    let mut d = design().clone();
    let mut own = own_of(&d);
    own.switching = crate::recipe::sliding_mode_observer::SwitchingForm::BoundaryLayer;
    d.data.own = RecipeData(Box::new(own));
    let h = c_header(&d).unwrap();
    assert!(h.contains("#define LPVEV_SWITCHING_BOUNDARY_LAYER 1"));
    assert!(!h.contains("LPVEV_SWITCHING_DEAD_ZONE") && !h.contains("dead zone: stop"));
    let m = rust_module(&d).unwrap();
    assert!(
        m.contains("Switching::BoundaryLayer { eps_y: EPS_Y }"),
        "{m}"
    );
    let mut own = own_of(&d);
    own.p = vec![vec![1.0, 2.0], vec![2.0, 1.0]];
    d.data.own = RecipeData(Box::new(own));
    for r in [c_header(&d), rust_module(&d)] {
        match r {
            Err(CliError::Usage(e)) => assert!(e.contains("p"), "{e}"),
            other => panic!("{other:?}"),
        }
    }
}
