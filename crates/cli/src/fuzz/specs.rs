//! Fuzzing of the TOML readers: design specs, scenarios, replay column
//! maps and campaign specs, from the files of `examples/`.

use super::fixtures::*;
use super::*;
use crate::recipe::Recipe;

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
fn blended_design_specs() {
    // The three observer recipes with the lateral acceleration and the
    // kinematic blend (the chapter-2 example without its weight-error
    // range, which the lateral acceleration excludes): the key and its
    // neighbours mutated.
    let blend =
        "measurements = [\"yaw_rate\", \"lateral_acceleration\"]\nkinematic_crossover = 2.0\n";
    let bases: Vec<Vec<u8>> = examples(&[
        "ch1_observer.toml",
        "ch2_sliding_mode_observer.toml",
        "ch3_finite_frequency_observer.toml",
    ])
    .into_iter()
    .map(|b| {
        String::from_utf8(b)
            .expect("utf-8 example")
            .lines()
            .filter(|l| !l.starts_with("k_min") && !l.starts_with("k_max"))
            .map(|l| format!("{l}\n"))
            .collect::<String>()
            .replacen("[recipe]\n", &format!("[recipe]\n{blend}"), 1)
            .into_bytes()
    })
    .collect();
    let read = |p: &Path| -> Result<(), CliError> {
        let spec: DesignSpec = read_toml(p)?;
        spec.validate().map_err(in_file(p))
    };
    let r = fuzz(
        "blended-design-spec",
        "spec.toml",
        &bases,
        TOML_VALUES,
        300,
        read,
        no_extra,
    );
    assert_mixed(r, "blended design specs");
}

#[test]
fn design_spec_lmi_options() {
    // `[options]` strict_margin and solver_tolerance, and the
    // state-feedback input_weight = 0 with a disk: the keys and their
    // neighbours mutated.
    let options = "\n[options]\nstrict_margin = 1e-6\nsolver_tolerance = 1e-9\n";
    let feedback = String::from_utf8(examples(&["ch1_state_feedback.toml"]).remove(0))
        .expect("utf-8 example")
        .lines()
        .filter(|l| !l.starts_with("taus") && !l.starts_with("rate_max"))
        .map(|l| format!("{l}\n"))
        .collect::<String>()
        .replace(
            crate::recipe::state_feedback_poly_quadratic::RECIPE.name(),
            crate::recipe::state_feedback_quadratic::RECIPE.name(),
        )
        .replace("input_weight = 1e-4", "input_weight = 0.0");
    let bases: Vec<Vec<u8>> = vec![
        format!("{feedback}{options}[options.pole_region]\ndisk_radius = 200.0\n").into_bytes(),
        [
            examples(&["ch4_fault_detector.toml"]).remove(0),
            options.as_bytes().to_vec(),
        ]
        .concat(),
    ];
    let read = |p: &Path| -> Result<(), CliError> {
        let spec: DesignSpec = read_toml(p)?;
        spec.validate().map_err(in_file(p))
    };
    let r = fuzz(
        "design-spec-options",
        "spec.toml",
        &bases,
        TOML_VALUES,
        400,
        read,
        no_extra,
    );
    assert_mixed(r, "design specs with LMI options");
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
        "identify_columns_car_gnss.toml",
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

#[test]
fn known_vehicle_files() {
    // What `lpvev identify` does with --vehicle (crate::identify::read::known).
    let mut bases = examples(&["identify_known.toml"]);
    bases
        .push(b"[vehicle]\nm = 1500.0\nlf = \"130 cm\"\nlr = 1.4\niz = \"2500 kg*m^2\"\n".to_vec());
    let r = fuzz(
        "known-vehicle",
        "known.toml",
        &bases,
        TOML_VALUES,
        400,
        crate::identify::read::known,
        no_extra,
    );
    assert_mixed(r, "known-vehicle files");
}

#[test]
fn identify_column_maps() {
    // What `lpvev identify` does with --map: read and resolve the map
    // (with its [lateral_acceleration] and roll tables), then read a log
    // with it; a column the log lacks is an error of the log naming it.
    let mut bases = examples(&["identify_columns.toml"]);
    let with_roll = String::from_utf8(bases[0].clone())
        .expect("utf-8")
        .replace("# [roll_angle]", "[roll_rate]")
        .replace("# column = \"roll_deg\"", "column = \"p\"")
        .replace("# unit = \"deg\"", "unit = \"deg/s\"");
    bases.push(with_roll.into_bytes());
    let mut log = String::from("t_s,r_meas_radps,vx_wheel_mps,delta_sw_meas_rad,ay_meas_mps2,p\n");
    for k in 0..20 {
        log.push_str(&format!("{},0.01,7,0.1,0.5,0.2\n", 0.01 * k as f64));
    }
    let read = |p: &Path| -> Result<(), CliError> {
        let cols = crate::identify::read::map(p, false)?;
        match crate::identify::read::parse_log(Path::new("log.csv"), &log, &cols) {
            Err(CliError::Input { path, message }) if path == Path::new("log.csv") => {
                let names_column = message.contains("is not in the header");
                let names_row = message.contains("row ") && message.contains("line ");
                if names_column || names_row {
                    Ok(())
                } else {
                    Err(CliError::Input { path, message })
                }
            }
            other => other.map(|_| ()),
        }
    };
    let r = fuzz(
        "identify-columns",
        "columns.toml",
        &bases,
        TOML_VALUES,
        400,
        read,
        no_extra,
    );
    assert_mixed(r, "identify column maps");
}
