//! Valid inputs made here for the fuzzing: a short log with every column
//! the example maps use, the example designs (each designed once per
//! test binary) and the example column maps; and the design-file opening
//! of the commands that the file fuzzing and the regressions share.

use super::*;

/// A short log with every column the example maps use: a sine steer at
/// about 10 m/s (numbers of the right size, not a model's output).
pub(super) fn fixture_log() -> String {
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

pub(super) fn design_of(name: &str) -> DesignFile {
    let text = &examples(&[name])[0];
    let spec: DesignSpec = toml::from_str(std::str::from_utf8(text).expect("utf-8")).expect("spec");
    crate::design::design(&spec).expect("design")
}

pub(super) fn book_design_of(name: &str) -> BookDesignFile {
    let text = &examples(&[name])[0];
    let spec: DesignSpec = toml::from_str(std::str::from_utf8(text).expect("utf-8")).expect("spec");
    crate::design::book::design(&spec).expect("design")
}

pub(super) fn observer() -> &'static DesignFile {
    static D: OnceLock<DesignFile> = OnceLock::new();
    D.get_or_init(|| design_of("ch1_observer.toml"))
}

pub(super) fn smo() -> &'static BookDesignFile {
    static D: OnceLock<BookDesignFile> = OnceLock::new();
    D.get_or_init(|| book_design_of("ch2_sliding_mode_observer.toml"))
}

pub(super) fn detector() -> &'static BookDesignFile {
    static D: OnceLock<BookDesignFile> = OnceLock::new();
    D.get_or_init(|| book_design_of("ch4_fault_detector.toml"))
}

pub(super) fn map_of(name: &str) -> Columns {
    let text = &examples(&[name])[0];
    let m: ColumnMap = toml::from_str(std::str::from_utf8(text).expect("utf-8")).expect("map");
    m.resolve().expect("resolves")
}

/// The log reading of `lpvev replay` (crate::replay::run) for a log at `p`.
pub(super) fn read_log(p: &Path) -> Result<String, CliError> {
    crate::spec::read_text(p)
}

/// Opens a design file as `simulate`, `replay` and `export` do: read and
/// check it, then build the online block of its recipe.
pub(super) fn open_design(p: &Path) -> Result<(), CliError> {
    match AnyDesign::read(p)? {
        AnyDesign::Block(d) => match d.kind {
            BlockKind::Observer => crate::online::OnlineObserver::new(&d).map(|_| ()),
            BlockKind::StateFeedback => crate::online::OnlineFeedback::new(&d, 1e3).map(|_| ()),
        },
        AnyDesign::Book(d) => match d.recipe.as_str() {
            "sliding_mode_observer" => crate::online_smo::OnlineSmo::new(&d).map(|_| ()),
            "fault_detector" => {
                crate::online_detector::actuator_of(&d)?;
                crate::online_detector::detector_data(&d)
                    .map(|_| ())
                    .map_err(CliError::Usage)
            }
            "output_feedback" => crate::simulate_output_feedback::controller_of(&d).map(|_| ()),
            "delayed_feedback" => crate::simulate_delayed::gain_of(&d).map(|_| ()),
            _ => crate::simulate_constrained::gains_of(&d).map(|_| ()),
        },
    }
}
