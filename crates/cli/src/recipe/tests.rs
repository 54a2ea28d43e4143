//! The registry against the design files kept in `tests/data/designs/`
//! (one per recipe, written by an earlier lpvev): each is read by the
//! current code, its fields agree with an independent parse of the raw
//! JSON (its digest is verified by `crate::integrity`'s tests), and a
//! cheap verb (export) runs on it; the recipe names appear in
//! `crates/cli/src` only in their own modules.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::design_file::AnyDesign;
use super::{named, Layout, RecipeSpec, RECIPES};

fn kept(recipe: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/designs")
        .join(format!("{recipe}.json"))
}

#[test]
fn the_registry_names_each_recipe_once_and_finds_it() {
    for r in RECIPES {
        assert!(std::ptr::eq(
            named(r.name()).expect("found") as *const _ as *const u8,
            r as *const _ as *const u8
        ));
        assert_eq!(
            RECIPES.iter().filter(|o| o.name() == r.name()).count(),
            1,
            "{}",
            r.name()
        );
    }
    assert!(named("no_such_recipe").is_none());
}

#[test]
fn every_kept_design_file_reads_checks_and_exports() {
    for r in RECIPES {
        let path = kept(r.name());
        let text = std::fs::read_to_string(&path).expect("kept design file");
        let raw: Value = serde_json::from_str(&text).expect("json");
        let any = AnyDesign::from_text(&path, &text).expect("reads");
        assert_eq!(any.recipe().name(), r.name());
        assert_eq!(raw["recipe"], r.name());
        match (&any, r.layout()) {
            (AnyDesign::Bicycle(d), Layout::Bicycle) => {
                assert_eq!(d.gamma, raw["gamma"].as_f64().unwrap());
                assert_eq!(d.data.gains.len(), raw["gains"].as_array().unwrap().len());
                assert_eq!(
                    d.data.vertices[0].a[1][0],
                    raw["vertices"][0]["a"][1][0].as_f64().unwrap()
                );
                assert_eq!(
                    d.certificate.lmi_margin,
                    raw["certificate"]["lmi_margin"].as_f64().unwrap()
                );
                assert_eq!(
                    d.scheduling.v_max_mps,
                    raw["scheduling"]["v_max_mps"].as_f64().unwrap()
                );
            }
            (AnyDesign::Detailed(d), Layout::Detailed) => {
                assert_eq!(d.gamma, raw["gamma"].as_f64().unwrap());
                assert_eq!(d.beta, raw["beta"].as_f64());
                // Format 1 kept the recipe's keys under `details`, the
                // pole rate among them; format 2 keeps them at the top
                // level and the pole rate in the certificate.
                let mut details = raw["details"].as_object().unwrap().clone();
                let rate = details.remove("sample_rate");
                let own = serde_json::to_value(&d.data.own).unwrap();
                assert_eq!(own, Value::Object(details));
                assert_eq!(
                    d.certificate
                        .sample_rate
                        .map(|p| serde_json::to_value(p).unwrap()),
                    rate
                );
                assert_eq!(
                    d.data.gains[0][0][0],
                    raw["gains"][0][0][0].as_f64().unwrap()
                );
                assert_eq!(
                    d.certificate.grid_summary,
                    raw["certificate"]["grid_summary"].as_str().unwrap()
                );
                assert_eq!(d.scheduling.map, raw["scheduling"]["map"].as_str().unwrap());
            }
            _ => panic!("{}: layout {:?}", r.name(), r.layout()),
        }
        // The spec echoed reads back to the recipe's own spec type.
        let spec: RecipeSpec = serde_json::from_value(raw["spec"]["recipe"].clone()).unwrap();
        assert_eq!(spec.name(), r.name());
        // A run folder keeps the file as it was; written again, the design
        // is format 2 and reads back to the same design.
        assert_eq!(any.to_json_vec().unwrap(), text.as_bytes(), "{}", r.name());
        let v2 = serde_json::to_string(&any.to_value().unwrap()).unwrap();
        let again = AnyDesign::from_text(&path, &v2).expect("format 2 reads");
        assert_eq!(
            again.to_value().unwrap(),
            any.to_value().unwrap(),
            "{}",
            r.name()
        );
        assert_eq!(
            again.to_value().unwrap()["format"],
            super::design_file::FORMAT
        );
        let e = r.export(&any, &path, None, 0.1).expect("exports");
        assert!(e.header.contains("#ifndef") && !e.module.is_empty());
    }
}

#[test]
fn every_kept_design_file_of_format_2_reads_back_to_its_own_json() {
    // Independent truth: the kept file's JSON as parsed without lpvev's
    // types; reading it and writing it again changes no key and no value.
    for r in RECIPES {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/designs/format2")
            .join(format!("{}.json", r.name()));
        let text = std::fs::read_to_string(&path).expect("kept design file");
        let raw: Value = serde_json::from_str(&text).expect("json");
        let any = AnyDesign::from_text(&path, &text).expect("reads");
        assert_eq!(any.recipe().name(), r.name());
        assert_eq!(any.to_value().unwrap(), raw, "{}", r.name());
        let e = r.export(&any, &path, None, 0.1).expect("exports");
        assert!(e.header.contains("#ifndef") && !e.module.is_empty());
    }
}

#[test]
fn commands_a_recipe_does_not_run_answer_in_one_place() {
    let path = kept("output_feedback");
    let any = AnyDesign::read(&path).unwrap();
    let e = match any.recipe().loop_observer(&any, &path) {
        Ok(_) => panic!("an output_feedback design is no observer"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("this command does not apply to a output_feedback design")
            && e.contains("runs with simulate and export"),
        "{e}"
    );
}

/// The recipe names as string literals (`"observer"` …).
fn quoted_names() -> Vec<String> {
    RECIPES
        .iter()
        .map(|r| format!("\"{}\"", r.name()))
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn each_recipe_name_appears_only_in_its_module_and_the_registry() {
    // Where the word `"observer"` is not the recipe's name: the run.json
    // key of the `--observer` option and the runtime block's error label.
    const NOT_THE_RECIPE: [(&str, &str); 3] = [
        ("simulate.rs", "\"observer\": observer.map("),
        ("recipe/bicycle/online.rs", "rt(\"observer\")"),
        ("recipe/sliding_mode_observer/online.rs", "rt(\"observer\")"),
    ];
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let names = quoted_names();
    let mut stray = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(f).unwrap();
        for (line_no, line) in text.lines().enumerate() {
            let code = line.trim_start();
            if code.starts_with("//")
                || NOT_THE_RECIPE
                    .iter()
                    .any(|(file, text)| rel == *file && code.contains(text))
            {
                continue;
            }
            for (r, quoted) in RECIPES.iter().zip(&names) {
                if !line.contains(quoted.as_str()) {
                    continue;
                }
                let own = rel == format!("recipe/{}.rs", r.name())
                    || rel.starts_with(&format!("recipe/{}/", r.name()));
                let registry = rel == "recipe/mod.rs" || rel == "recipe/tests.rs";
                if !own && !registry {
                    stray.push(format!("{rel}:{}: {}", line_no + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        stray.is_empty(),
        "recipe names outside their modules:\n{}",
        stray.join("\n")
    );
}
