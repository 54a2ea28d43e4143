//! Fuzz tests of every reader, in process: thousands of deterministic
//! mutations of the valid files in `examples/` and of fixtures made here
//! (byte flips, truncation, deleted, duplicated and swapped lines, values
//! replaced by huge, tiny, negative, non-finite, empty, wrong-typed and
//! unit-string tokens, invalid UTF-8), each read by the same function the
//! command uses.  For every case: no panic; an error maps to exit code 2
//! ([`CliError::exit_code`]) and its message names the file, the field and
//! value of a spec error, the line of a parse error and the row and line
//! of a log error; the input file is byte-identical afterwards and nothing
//! else appears in its folder.  The guarantees are listed in
//! `crates/cli/SPECS.md` ("Bad input"); the end-to-end counterpart runs the
//! binary (`crates/cli/tests/fuzz_readers.rs`).

#[path = "../tests/fuzz_common/mutate.rs"]
mod mutate;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use mutate::{mutate, CSV_VALUES, JSON_VALUES, KINDS, SDPA_VALUES, TOML_VALUES};

use crate::error::CliError;
use crate::recipe::design_file::{AnyDesign, BicycleDesign, DetailedDesign, OnlineKind};
use crate::recipe::DesignSpec;
use crate::spec::columns::{ColumnMap, Columns};
use crate::spec::scenario::Overrides;
use crate::spec::{in_file, read_toml};

/// A private scratch folder for one test.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "lpvev-fuzz-{tag}-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Names and sizes of everything under `dir`.
fn listing(dir: &Path) -> Vec<(PathBuf, u64)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            let len = e.metadata().map(|m| m.len()).unwrap_or(0);
            if p.is_dir() {
                stack.push(p.clone());
            }
            out.push((p, len));
        }
    }
    out.sort();
    out
}

/// What a failed case must say beyond the file name (reader-specific).
type Extra = fn(&CliError, &str) -> Result<(), String>;

/// The common checks of a rejected case.
fn check_error(e: &CliError, path: &Path) -> Result<(), String> {
    let msg = e.to_string();
    if e.exit_code() != 2 {
        return Err(format!("exit code {} for: {msg}", e.exit_code()));
    }
    if !msg.contains(&path.display().to_string()) {
        return Err(format!("the message does not name the file: {msg}"));
    }
    match e {
        CliError::Spec { source, .. }
            if !msg.contains(&format!("`{}`", source.field)) || !msg.contains(&source.value) =>
        {
            return Err(format!("the message does not name field and value: {msg}"));
        }
        CliError::Parse { .. } if !msg.contains("line") => {
            return Err(format!("a parse error without its line: {msg}"));
        }
        CliError::Read { .. } if path.exists() && !msg.contains("line") => {
            return Err(format!("an existing file rejected without its line: {msg}"));
        }
        _ => {}
    }
    Ok(())
}

/// Runs `cases` mutations of each base file through `read`; returns the
/// number of cases and of rejected cases, and panics listing every case
/// that broke a guarantee (with its seed and mutation kind).
fn fuzz<T>(
    tag: &str,
    file_name: &str,
    bases: &[Vec<u8>],
    values: &[&str],
    cases: u64,
    read: impl Fn(&Path) -> Result<T, CliError>,
    extra: Extra,
) -> (usize, usize) {
    fuzz_in(
        &scratch(tag),
        tag,
        file_name,
        bases,
        values,
        cases,
        read,
        extra,
    )
}

/// [`fuzz`] in the folder `dir`, which may hold further files the reader
/// needs; a message naming a file of `dir` (one the mutated file refers
/// to) names the file.
#[allow(clippy::too_many_arguments)]
fn fuzz_in<T>(
    dir: &Path,
    tag: &str,
    file_name: &str,
    bases: &[Vec<u8>],
    values: &[&str],
    cases: u64,
    read: impl Fn(&Path) -> Result<T, CliError>,
    extra: Extra,
) -> (usize, usize) {
    let dir = dir.to_path_buf();
    let path = dir.join(file_name);
    let (mut total, mut rejected, mut failures) = (0, 0, Vec::new());
    for (b, base) in bases.iter().enumerate() {
        for case in 0..cases {
            let (kind, bytes) = mutate(base, case, values);
            std::fs::write(&path, &bytes).expect("write the case");
            let before = listing(&dir);
            let outcome = catch_unwind(AssertUnwindSafe(|| read(&path)));
            let what = || {
                format!(
                    "{tag} base {b} seed {case} ({}): {:?}",
                    KINDS[kind],
                    String::from_utf8_lossy(&bytes)
                        .chars()
                        .take(300)
                        .collect::<String>()
                )
            };
            total += 1;
            let verdict = match &outcome {
                Err(_) => Err("panicked".to_string()),
                Ok(Ok(_)) => Ok(()),
                Ok(Err(e)) => {
                    rejected += 1;
                    check_error(e, &path)
                        .or_else(|why| {
                            // A file the mutated one refers to (relative to it).
                            let msg = e.to_string();
                            let other = !msg.contains(&path.display().to_string())
                                && msg.contains(&format!("{}/", dir.display()));
                            if other && e.exit_code() == 2 {
                                Ok(())
                            } else {
                                Err(why)
                            }
                        })
                        .and_then(|()| extra(e, &e.to_string()))
                }
            };
            let after_bytes = std::fs::read(&path).unwrap_or_default();
            let verdict = verdict.and_then(|()| {
                if after_bytes != bytes {
                    Err("the input file changed".into())
                } else if listing(&dir) != before {
                    Err("something was written next to the input".into())
                } else {
                    Ok(())
                }
            });
            if let Err(why) = verdict {
                failures.push((why, what()));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    // One example per kind of failure (the reason without the file path).
    let mut seen: Vec<(String, usize, String)> = Vec::new();
    for (why, case) in &failures {
        let key: String = why
            .replace(&path.display().to_string(), "FILE")
            .chars()
            .filter(|c| !c.is_ascii_digit())
            .take(70)
            .collect();
        match seen.iter_mut().find(|(k, ..)| *k == key) {
            Some(entry) => entry.1 += 1,
            None => seen.push((key, 1, format!("{case}\n    -> {why}"))),
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {total} cases broke a guarantee, {} kinds:\n{}",
        failures.len(),
        seen.len(),
        seen.iter()
            .map(|(_, n, example)| format!("[{n} cases] {example}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    (total, rejected)
}

fn no_extra(_: &CliError, _: &str) -> Result<(), String> {
    Ok(())
}

/// A log error naming a row must give its line too.
fn row_and_line(_: &CliError, msg: &str) -> Result<(), String> {
    if msg.contains("row ") && !msg.contains("line ") {
        return Err(format!("a row without its line: {msg}"));
    }
    Ok(())
}

fn examples(names: &[&str]) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    names
        .iter()
        .map(|n| std::fs::read(dir.join(n)).expect("example file"))
        .collect()
}

/// Asserts that some but not all cases were rejected (the mutations reach
/// past the first checks and the readers accept what stays valid).
fn assert_mixed((total, rejected): (usize, usize), tag: &str) {
    eprintln!("{tag}: {rejected} of {total} mutated files rejected");
    assert!(
        rejected > total / 4,
        "{tag}: only {rejected} of {total} rejected"
    );
    assert!(
        rejected < total,
        "{tag}: every one of {total} cases rejected"
    );
}

const DESIGN_SPECS: &[&str] = &[
    "ch1_observer.toml",
    "ch1_state_feedback.toml",
    "ch2_sliding_mode_observer.toml",
    "ch3_finite_frequency_observer.toml",
    "ch4_fault_detector.toml",
    "ch5_output_feedback.toml",
    "ch6_delayed_feedback.toml",
    "ch7_input_constrained.toml",
];

#[test]
fn design_specs() {
    // What `lpvev design` does before it solves (crate::design::run).
    let read = |p: &Path| -> Result<(), CliError> {
        let spec: DesignSpec = read_toml(p)?;
        spec.validate().map_err(in_file(p))
    };
    let r = fuzz(
        "design-spec",
        "spec.toml",
        &examples(DESIGN_SPECS),
        TOML_VALUES,
        400,
        read,
        no_extra,
    );
    assert_mixed(r, "design specs");
}

#[test]
fn scenarios() {
    let names = [
        "scenario_sine.toml",
        "scenario_channel.toml",
        "scenario_path.toml",
        "scenario_fault.toml",
        "scenario_ch2.toml",
        "scenario_ch5.toml",
        "scenario_ch6.toml",
        "scenario_ch7.toml",
    ];
    let read = |p: &Path| crate::simulate::read_scenario(p, &Overrides::default());
    let r = fuzz(
        "scenario",
        "scenario.toml",
        &examples(&names),
        TOML_VALUES,
        300,
        read,
        no_extra,
    );
    assert_mixed(r, "scenarios");
}

#[test]
fn column_maps() {
    let names = [
        "replay_columns.toml",
        "replay_columns_ch2.toml",
        "replay_columns_detector.toml",
    ];
    // What `lpvev replay` does with its map: read, resolve, then find the
    // columns in a log (an unknown column is an error of the log naming
    // the column).
    let log = fixture_log();
    let any = AnyDesign::Bicycle(Box::new(observer().clone()));
    let read = |p: &Path| -> Result<(), CliError> {
        let map: ColumnMap = read_toml(p)?;
        let cols = map.resolve().map_err(in_file(p))?;
        crate::replay::check_map(p, &cols, &any)?;
        crate::replay::replay(
            Path::new("log.csv"),
            &log,
            &cols,
            observer(),
            crate::recipe::sample_rate::RangeMode::Include,
        )
        .map(|_| ())
    };
    let read_checked = |p: &Path| -> Result<(), CliError> {
        match read(p) {
            // A column the log lacks, or one whose numbers do not fit its
            // role (time that does not increase), is an error of the log
            // naming the column or the row and line.
            Err(CliError::Input { path, message }) if path == Path::new("log.csv") => {
                let names_column = message.contains("is not in the header");
                let names_row = message.contains("row ") && message.contains("line ");
                if names_column || names_row {
                    Ok(())
                } else {
                    Err(CliError::Input { path, message })
                }
            }
            other => other,
        }
    };
    let r = fuzz(
        "columns",
        "columns.toml",
        &examples(&names),
        TOML_VALUES,
        400,
        read_checked,
        no_extra,
    );
    assert_mixed(r, "column maps");
}

/// A short log with every column the example maps use: a sine steer at
/// about 10 m/s (numbers of the right size, not a model's output).
fn fixture_log() -> String {
    let mut s = String::from(
        "t_s,vx_wheel_mps,vx_factor_mps,r_meas_radps,delta_sw_meas_rad,delta_cmd_rad,beta_rad,beta_meas_rad,r_radps\n",
    );
    for k in 0..200 {
        let t = 0.01 * k as f64;
        let delta = 0.03 * (std::f64::consts::PI * t).sin();
        let vx = 10.0 + 0.2 * t;
        let r = vx * delta / 2.6;
        s.push_str(&format!(
            "{t},{vx},{},{r},{},{delta},{},{},{r}\n",
            vx * 1.01,
            18.0 * delta,
            -0.1 * delta,
            -0.1 * delta
        ));
    }
    s
}

fn design_of(name: &str) -> BicycleDesign {
    let text = &examples(&[name])[0];
    let spec: DesignSpec = toml::from_str(std::str::from_utf8(text).expect("utf-8")).expect("spec");
    crate::design::design(&spec).expect("design")
}

fn book_design_of(name: &str) -> DetailedDesign {
    let text = &examples(&[name])[0];
    let spec: DesignSpec = toml::from_str(std::str::from_utf8(text).expect("utf-8")).expect("spec");
    crate::design::detailed(&spec).expect("design")
}

fn observer() -> &'static BicycleDesign {
    static D: OnceLock<BicycleDesign> = OnceLock::new();
    D.get_or_init(|| design_of("ch1_observer.toml"))
}

fn smo() -> &'static DetailedDesign {
    static D: OnceLock<DetailedDesign> = OnceLock::new();
    D.get_or_init(|| book_design_of("ch2_sliding_mode_observer.toml"))
}

fn detector() -> &'static DetailedDesign {
    static D: OnceLock<DetailedDesign> = OnceLock::new();
    D.get_or_init(|| book_design_of("ch4_fault_detector.toml"))
}

fn map_of(name: &str) -> Columns {
    let text = &examples(&[name])[0];
    let m: ColumnMap = toml::from_str(std::str::from_utf8(text).expect("utf-8")).expect("map");
    m.resolve().expect("resolves")
}

/// The log reading of `lpvev replay` (crate::replay::run) for a log at `p`.
fn read_log(p: &Path) -> Result<String, CliError> {
    crate::spec::read_text(p)
}

#[test]
fn csv_logs() {
    let base = vec![fixture_log().into_bytes()];
    let cols = map_of("replay_columns.toml");
    let r = fuzz(
        "log-observer",
        "log.csv",
        &base,
        CSV_VALUES,
        1500,
        |p| {
            crate::replay::replay(
                p,
                &read_log(p)?,
                &cols,
                observer(),
                crate::recipe::sample_rate::RangeMode::Include,
            )
            .map(|_| ())
        },
        row_and_line,
    );
    assert_mixed(r, "logs (observer)");
    let cols = map_of("replay_columns_ch2.toml");
    let r = fuzz(
        "log-smo",
        "log.csv",
        &base,
        CSV_VALUES,
        400,
        |p| {
            let mut obs = crate::recipe::sliding_mode_observer::online::OnlineSmo::new(smo())?;
            let limits = crate::recipe::log_replay::Limits {
                range: (obs.data().v_min, obs.data().v_max),
                pole_rate: crate::recipe::sliding_mode_observer::pole_rate(smo()),
                mode: crate::recipe::sample_rate::RangeMode::Include,
            };
            crate::recipe::log_replay::replay_with(
                p,
                &read_log(p)?,
                &cols,
                &mut obs,
                true,
                true,
                limits,
            )
            .map(|_| ())
        },
        row_and_line,
    );
    assert_mixed(r, "logs (sliding-mode observer)");
    let cols = map_of("replay_columns_detector.toml");
    let args = crate::recipe::fault_detector::replay::DetectorArgs {
        threshold: Some(1e-4),
        warmup: 0.5,
    };
    let r = fuzz(
        "log-detector",
        "log.csv",
        &base,
        CSV_VALUES,
        400,
        |p| {
            crate::recipe::fault_detector::replay::replay(
                p,
                &read_log(p)?,
                &cols,
                detector(),
                args,
                crate::recipe::sample_rate::RangeMode::Include,
            )
            .map(|_| ())
        },
        row_and_line,
    );
    assert_mixed(r, "logs (fault detector)");
}

/// Opens a design file as `simulate`, `replay` and `export` do: read and
/// check it, then build the online block of its recipe.
fn open_design(p: &Path) -> Result<(), CliError> {
    let any = AnyDesign::read(p)?;
    match &any {
        AnyDesign::Bicycle(d) => match d.kind {
            OnlineKind::Observer => {
                crate::recipe::bicycle::online::OnlineObserver::new(d).map(|_| ())
            }
            OnlineKind::StateFeedback => {
                crate::recipe::bicycle::online::OnlineFeedback::new(d, 1e3).map(|_| ())
            }
        },
        AnyDesign::Detailed(d) => any.recipe().check_data(d).map_err(CliError::Usage),
    }
}

#[test]
fn design_files() {
    let block = |name: &str| serde_json::to_vec_pretty(&design_of(name)).expect("json");
    let book = |name: &str| serde_json::to_vec_pretty(&book_design_of(name)).expect("json");
    let bases = vec![
        crate::integrity::sealed_text(&mut observer().clone())
            .expect("sealed")
            .into_bytes(),
        block("ch1_state_feedback.toml"),
        block("ch3_finite_frequency_observer.toml"),
        serde_json::to_vec_pretty(smo()).expect("json"),
        serde_json::to_vec_pretty(detector()).expect("json"),
        book("ch5_output_feedback.toml"),
        book("ch6_delayed_feedback.toml"),
        book("ch7_input_constrained.toml"),
    ];
    let r = fuzz(
        "design-file",
        "design.json",
        &bases,
        JSON_VALUES,
        300,
        open_design,
        no_extra,
    );
    assert_mixed(r, "design files");
}

#[test]
fn sdpa_files() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sdp/tests/data/sdplib");
    let bases: Vec<Vec<u8>> = ["truss1.dat-s", "control1.dat-s", "hinf1.dat-s"]
        .iter()
        .map(|n| std::fs::read(dir.join(n)).expect("SDPLIB file"))
        .collect();
    let r = fuzz(
        "sdpa",
        "problem.dat-s",
        &bases,
        SDPA_VALUES,
        400,
        crate::sdp::read_problem,
        |_, msg| {
            if msg.contains("cannot read") || msg.contains("line ") {
                Ok(())
            } else {
                Err(format!("an SDPA error without its line: {msg}"))
            }
        },
    );
    assert_mixed(r, "SDPA files");
}

#[test]
fn system_json_files() {
    let bases: Vec<Vec<u8>> = [
        r#"{"a": [[0, 1], [-4, -0.4]], "b": [[0], [1]], "c": [[4, 0]], "d": [[0]]}"#,
        "{\n  \"a\": [[-1, 2, 0], [0, -3, 1], [0, 0, -0.5]],\n  \"b\": [[1, 0], [0, 1], [1, 1]],\n  \"c\": [[1, 0, 0], [0, 1, 1]],\n  \"d\": [[0, 0], [0.1, 0]]\n}\n",
        r#"{"a": [[1]], "b": [[1]], "c": [[1]], "d": [[2]]}"#,
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    let r = fuzz(
        "norm",
        "system.json",
        &bases,
        JSON_VALUES,
        400,
        |p| crate::norm::analyse(p).map_err(CliError::from),
        no_extra,
    );
    assert_mixed(r, "system files");
}

#[test]
fn campaign_specs() {
    // The whole command in process: a short scenario next to the spec, so
    // that a mutated spec that stays valid runs its cases quickly; its
    // output folder is removed after a successful run.
    let dir = scratch("campaign");
    let scenario = String::from_utf8(examples(&["scenario_sine.toml"]).remove(0))
        .expect("utf-8")
        .replace("duration = \"6 s\"", "duration = \"0.05 s\"")
        .replace("start = \"1 s\"", "start = \"0.01 s\"")
        .replace("at = \"4 s\"", "at = \"0.02 s\"");
    std::fs::write(dir.join("scenario_sine.toml"), scenario).expect("scenario");
    let design = dir.join("design.json");
    std::fs::write(
        &design,
        crate::integrity::sealed_text(&mut observer().clone())
            .expect("sealed")
            .into_bytes(),
    )
    .expect("design");
    let out = dir.join("out");
    let read = |p: &Path| -> Result<(), CliError> {
        let r = crate::campaign::run(p, Some(&design), None, &out, false, false, true, false);
        if r.is_ok() {
            std::fs::remove_dir_all(&out).expect("a successful run wrote its folder");
        }
        r.map(|_| ())
    };
    let r = fuzz_in(
        &dir,
        "campaign",
        "campaign.toml",
        &examples(&["campaign.toml", "campaign_delay.toml"]),
        TOML_VALUES,
        300,
        read,
        no_extra,
    );
    let _ = std::fs::remove_dir_all(&dir);
    assert_mixed(r, "campaign specs");
}

/// The exact inputs the fuzzing above found, each fixed in its reader.
mod regressions {
    use super::*;

    fn message(e: &CliError, path: &Path) -> String {
        let msg = e.to_string();
        assert_eq!(e.exit_code(), 2, "{msg}");
        assert!(msg.contains(&path.display().to_string()), "{msg}");
        msg
    }

    #[test]
    fn a_spec_that_is_not_utf8_is_refused_with_its_line_and_column() {
        let dir = scratch("reg-utf8-spec");
        let p = dir.join("spec.toml");
        // `preset = "egv` is 13 characters: the bad byte is column 14.
        std::fs::write(&p, b"[vehicle]\npreset = \"egv\xff_ch2\"\n").expect("write");
        let msg = message(&read_toml::<DesignSpec>(&p).expect_err("not UTF-8"), &p);
        assert!(
            msg.contains("line 2, column 14") && msg.contains("0xFF"),
            "{msg}"
        );
    }

    #[test]
    fn a_design_file_that_is_not_utf8_is_refused_with_its_line() {
        let dir = scratch("reg-utf8-design");
        let p = dir.join("design.json");
        let mut bytes = crate::integrity::sealed_text(&mut observer().clone())
            .expect("sealed")
            .into_bytes();
        // Before the first character of line 3.
        let at = 1 + bytes
            .iter()
            .enumerate()
            .filter(|(_, &b)| b == b'\n')
            .nth(1)
            .expect("3 lines")
            .0;
        bytes.insert(at, 0xfe);
        std::fs::write(&p, &bytes).expect("write");
        let msg = message(&AnyDesign::read(&p).expect_err("not UTF-8"), &p);
        assert!(
            msg.contains("line 3, column 1") && msg.contains("0xFE"),
            "{msg}"
        );
    }

    #[test]
    fn an_sdpa_error_names_the_file_and_the_line() {
        let dir = scratch("reg-sdpa");
        let p = dir.join("bad.dat-s");
        std::fs::write(&p, "1\n1\n{2}\n1.0\n0 1 1 1 x\n").expect("write");
        let msg = message(&crate::sdp::read_problem(&p).expect_err("bad value"), &p);
        assert!(msg.contains("line 5") && msg.contains("'x'"), "{msg}");
    }

    #[test]
    fn malformed_recipe_data_of_a_book_design_is_refused_naming_the_file_and_field() {
        let dir = scratch("reg-book");
        let p = dir.join("design.json");
        let cases: [(&DetailedDesign, &str, &str); 3] = [
            (smo(), "f", "details.f"),
            (smo(), "c2", "details.c2"),
            (detector(), "g2", "details.g2"),
        ];
        for (d, key, field) in cases {
            let mut v = serde_json::to_value(d).expect("json");
            v["details"][key] = serde_json::json!([]);
            std::fs::write(&p, serde_json::to_vec_pretty(&v).expect("json")).expect("write");
            let e = open_design(&p).expect_err("malformed");
            assert!(matches!(e, CliError::Input { .. }), "{e:?}");
            let msg = message(&e, &p);
            assert!(msg.contains(&format!("`{field}")), "{msg}");
        }
        // And the gain of a delayed feedback.
        let mut v =
            serde_json::to_value(book_design_of("ch6_delayed_feedback.toml")).expect("json");
        v["gains"][0] = serde_json::json!([[1.0, 2.0]]);
        std::fs::write(&p, serde_json::to_vec_pretty(&v).expect("json")).expect("write");
        let msg = message(&AnyDesign::read(&p).expect_err("short gain"), &p);
        assert!(msg.contains("`gains[0]`"), "{msg}");
    }

    #[test]
    fn a_map_without_steering_for_a_design_that_needs_it_names_the_map() {
        let dir = scratch("reg-map");
        let p = dir.join("columns.toml");
        let text = "[time]\ncolumn = \"t_s\"\n[yaw_rate]\ncolumn = \"r_meas_radps\"\n[speed]\ncolumn = \"vx_wheel_mps\"\n";
        std::fs::write(&p, text).expect("write");
        let map: ColumnMap = read_toml(&p).expect("valid TOML");
        let cols = map.resolve().expect("resolves");
        let any = AnyDesign::Bicycle(Box::new(observer().clone()));
        let msg = message(
            &crate::replay::check_map(&p, &cols, &any).expect_err("no steering"),
            &p,
        );
        assert!(msg.contains("`steering`"), "{msg}");
    }

    #[test]
    fn an_unknown_campaign_metric_names_the_file_and_the_field_and_writes_nothing() {
        let dir = scratch("reg-metric");
        let scenario = String::from_utf8(examples(&["scenario_sine.toml"]).remove(0))
            .expect("utf-8")
            .replace("duration = \"6 s\"", "duration = \"0.05 s\"")
            .replace("start = \"1 s\"", "start = \"0.01 s\"")
            .replace("at = \"4 s\"", "at = \"0.02 s\"");
        std::fs::write(dir.join("scenario.toml"), scenario).expect("scenario");
        let design = dir.join("design.json");
        std::fs::write(
            &design,
            crate::integrity::sealed_text(&mut observer().clone())
                .expect("sealed")
                .into_bytes(),
        )
        .expect("design");
        let p = dir.join("campaign.toml");
        std::fs::write(
            &p,
            "scenario = \"scenario.toml\"\nmetric = \"3 parsecs\"\n[sweep]\nseeds = [1, 2]\n",
        )
        .expect("write");
        let out = dir.join("out");
        let e = crate::campaign::run(&p, Some(&design), None, &out, false, false, true, false)
            .expect_err("unknown metric");
        let msg = message(&e, &p);
        assert!(
            msg.contains("`metric`") && msg.contains("3 parsecs"),
            "{msg}"
        );
        assert!(!out.exists());
    }
}
