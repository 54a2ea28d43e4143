//! Every recipe's digest is the SHA-256 of the canonical form, recomputed
//! here (and by Python when present); reformatting the JSON keeps it valid.

use super::*;

#[test]
fn every_recipe_s_digest_is_the_sha256_of_the_canonical_form() {
    let dir = scratch("recipes");
    for (recipe, spec) in RECIPES {
        let path = dir.join(format!("{recipe}.json"));
        let v = design(spec, &path);
        assert_eq!(v["recipe"], recipe);
        let record = &v["integrity"];
        assert_eq!(record["algorithm"], "sha-256", "{recipe}");
        let recorded = record["digest"].as_str().expect("a digest");
        assert_eq!(
            digest_of(&v),
            recorded,
            "{recipe}: sha256sum of the canonical form"
        );
        if let Some(py) = python_recipe(&path) {
            assert_eq!(py, recorded, "{recipe}: the Python recipe of SPECS.md");
        }
        // Each digest covers the certificate and the gains: another value
        // of either gives another digest.
        let mut edited = v.clone();
        edited["certificate"]["lmi_margin"] =
            serde_json::json!(edited["certificate"]["lmi_margin"].as_f64().unwrap() * 2.0);
        assert_ne!(digest_of(&edited), recorded, "{recipe}");
        // The file verifies: export (which never takes an unverified design)
        // accepts it.
        let o = export(
            &path,
            &dir.join(format!("{recipe}.h")),
            &dir.join(format!("{recipe}.rs")),
            &[],
        );
        ok(&o);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// JSON text of `v` with every non-integer number respelled in upper-case
/// exponent form (`5E-1` for `0.5`), compact.
fn respelled(v: &Value) -> String {
    match v {
        Value::Number(n) if n.is_f64() => format!("{:E}", n.as_f64().unwrap()),
        Value::Array(a) => format!(
            "[{}]",
            a.iter().map(respelled).collect::<Vec<_>>().join(", ")
        ),
        Value::Object(o) => {
            let inner: Vec<String> = o
                .iter()
                .rev()
                .map(|(k, x)| format!("{}: {}", serde_json::to_string(k).unwrap(), respelled(x)))
                .collect();
            format!("{{\n{}\n}}", inner.join(",\n"))
        }
        other => serde_json::to_string(other).unwrap(),
    }
}

#[test]
fn reformatting_the_json_keeps_the_digest_valid() {
    let (dir, design_path, log) = observer_fixture("format");
    let v = json(&design_path);
    let mut tabs = Vec::new();
    let fmt = serde_json::ser::PrettyFormatter::with_indent(b"\t");
    let mut ser = serde_json::Serializer::with_formatter(&mut tabs, fmt);
    serde::Serialize::serialize(&v, &mut ser).unwrap();
    let variants = [
        ("compact", serde_json::to_string(&v).unwrap()),
        ("tabs", String::from_utf8(tabs).unwrap()),
        ("respelled", respelled(&v)),
    ];
    for (name, text) in &variants {
        assert_ne!(
            text.as_bytes(),
            std::fs::read(&design_path).unwrap().as_slice()
        );
        let path = dir.join(format!("{name}.json"));
        std::fs::write(&path, text).unwrap();
        let o = export(
            &path,
            &dir.join(format!("{name}.h")),
            &dir.join(format!("{name}.rs")),
            &[],
        );
        ok(&o);
    }
    let compact = dir.join("compact.json");
    ok(&simulate(&compact, &dir.join("sim"), &[]));
    ok(&replay(
        &log,
        &dir.join("respelled.json"),
        &dir.join("rp"),
        &[],
    ));
    // The run folder's copy of the design verifies too.
    ok(&export(
        &dir.join("sim").join("design.json"),
        &dir.join("copy.h"),
        &dir.join("copy.rs"),
        &[],
    ));
    assert_eq!(
        std::fs::read(dir.join("copy.h")).unwrap(),
        std::fs::read(dir.join("compact.h")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
