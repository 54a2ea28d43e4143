//! Mutated TOML files: design specs, scenarios, campaign specs and column
//! maps are exit 2 and write no output.

use super::*;

#[test]
fn design_specs_exit_2_and_write_no_design_file() {
    for (k, name) in ["ch1_observer.toml", "ch3_finite_frequency_observer.toml"]
        .iter()
        .enumerate()
    {
        let text = std::fs::read_to_string(example(name)).expect("example");
        check_all(
            &format!("design-spec{k}"),
            "spec.toml",
            text.as_bytes(),
            &toml_cases(&text, 10 + k as u64, "v_max"),
            &|input, output| strings(&["-q", "design", input, "-o", output]),
        );
    }
}

#[test]
fn scenarios_exit_2_and_write_no_run_folder() {
    let f = fixture();
    let text = std::fs::read_to_string(&f.scenario).expect("scenario");
    let design = f.design.to_string_lossy().into_owned();
    check_all(
        "scenario",
        "scenario.toml",
        text.as_bytes(),
        &toml_cases(&text, 20, "speed"),
        &|input, output| strings(&["-q", "simulate", input, "--design", &design, "-o", output]),
    );
}

#[test]
fn campaign_specs_exit_2_and_write_no_output_folder() {
    let f = fixture();
    let text = std::fs::read_to_string(example("campaign.toml")).expect("example");
    // The scenario the spec names, next to it (a short one).
    let text = text.replace(
        "scenario = \"scenario_sine.toml\"",
        &format!("scenario = {:?}", f.scenario.to_string_lossy()),
    );
    let design = f.design.to_string_lossy().into_owned();
    let mut cases = toml_cases(&text, 30, "metric");
    // The last case named a metric no run has: the error names it.
    cases.last_mut().expect("cases").expect = strings(&["metric", "3 parsecs"]);
    check_all(
        "campaign",
        "campaign.toml",
        text.as_bytes(),
        &cases,
        &|input, output| strings(&["-q", "campaign", input, "--design", &design, "-o", output]),
    );
}

#[test]
fn column_maps_exit_2_and_write_no_run_folder() {
    let f = fixture();
    let text = std::fs::read_to_string(&f.map).expect("map");
    let (design, log) = (
        f.design.to_string_lossy().into_owned(),
        f.log.to_string_lossy().into_owned(),
    );
    let mut cases = toml_cases(&text, 40, "unit");
    // A design that uses the steering angle and a map without [steering].
    let start = text.find("[steering]").expect("steering table");
    let end = start + text[start..].find("[reference]").expect("reference table");
    let without = format!("{}{}", &text[..start], &text[end..]);
    cases.push(Case::new("no [steering] table", without.into_bytes()).expecting("steering"));
    check_all(
        "columns",
        "columns.toml",
        text.as_bytes(),
        &cases,
        &|input, output| {
            strings(&[
                "-q", "replay", &log, "--design", &design, "--map", input, "-o", output,
            ])
        },
    );
}
