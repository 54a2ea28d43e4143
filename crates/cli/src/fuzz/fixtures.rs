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

pub(super) fn design_of(name: &str) -> BicycleDesign {
    let text = &examples(&[name])[0];
    let spec: DesignSpec = toml::from_str(std::str::from_utf8(text).expect("utf-8")).expect("spec");
    crate::design::design(&spec).expect("design")
}

pub(super) fn book_design_of(name: &str) -> DetailedDesign {
    let text = &examples(&[name])[0];
    let spec: DesignSpec = toml::from_str(std::str::from_utf8(text).expect("utf-8")).expect("spec");
    crate::design::detailed(&spec).expect("design")
}

pub(super) fn observer() -> &'static BicycleDesign {
    static D: OnceLock<BicycleDesign> = OnceLock::new();
    D.get_or_init(|| design_of("ch1_observer.toml"))
}

pub(super) fn smo() -> &'static DetailedDesign {
    static D: OnceLock<DetailedDesign> = OnceLock::new();
    D.get_or_init(|| book_design_of("ch2_sliding_mode_observer.toml"))
}

pub(super) fn detector() -> &'static DetailedDesign {
    static D: OnceLock<DetailedDesign> = OnceLock::new();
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
    let any = AnyDesign::read(p)?;
    match &any {
        AnyDesign::Bicycle(d) => match d.data.kind {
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
