//! [`Design`]: a certified design as a value — the design file's text and
//! what it holds — with the verbs of `lpvev design` and of the commands
//! that read a design file.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::{Error, Source};
use crate::output_dir::{FileKind, Guard};
use crate::recipe::design_file::AnyDesign;
use crate::recipe::{DesignSpec, FrozenLoop};

/// A design: the sealed design file `lpvev design` writes, parsed.
pub struct Design {
    any: AnyDesign,
    text: String,
    origin: PathBuf,
}

impl std::fmt::Debug for Design {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Design")
            .field("recipe", &self.recipe())
            .field("gamma", &self.gamma())
            .field("origin", &self.origin)
            .finish()
    }
}

impl Design {
    /// Designs from a spec, as `lpvev design SPEC -o design.json`: the
    /// same checks, LMIs and certificate; an error when the certificate
    /// fails (exit code 1) or the spec is bad (2, naming its field).
    pub fn from_spec(spec: Source<'_>) -> Result<Design, Error> {
        let label = spec.label();
        let text = spec.text()?;
        let spec: DesignSpec = crate::spec::parse_toml(&label, &text)?;
        crate::design::check_spec(&spec, &label)?;
        let designed = spec.recipe.recipe().design(&spec)?;
        let (any, text) = crate::design::sealed(designed)?;
        Ok(Design {
            any,
            text,
            origin: label,
        })
    }

    /// [`Design::from_spec`] of a spec file.
    pub fn from_spec_file(path: &Path) -> Result<Design, Error> {
        Design::from_spec(Source::File(path))
    }

    /// Reads a design file as `simulate` and `replay` do: its digest and
    /// certificate must verify (an edited, unsealed or failed design is an
    /// error, exit code 2).
    pub fn load(path: &Path) -> Result<Design, Error> {
        let text = crate::spec::read_text(path)?;
        let any = AnyDesign::from_text(path, &text)?;
        crate::integrity::verify(path, &any, false)?;
        Ok(Design {
            any,
            text,
            origin: path.to_path_buf(),
        })
    }

    /// Writes the design file (the bytes `lpvev design -o` writes for the
    /// same spec) to `path`, under the output rules: a file lpvev did not
    /// write is never replaced.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        let guard = Guard::new(path, &[])?;
        guard.check_file(FileKind::Design)?;
        guard.write_file(FileKind::Design, self.text.as_bytes())?;
        Ok(())
    }

    /// The design file's text.
    pub fn json(&self) -> &str {
        &self.text
    }

    /// The design as the recipes read it.
    pub(crate) fn any(&self) -> &AnyDesign {
        &self.any
    }

    /// The spec file or design file the design came from (for messages).
    pub fn origin(&self) -> &Path {
        &self.origin
    }

    /// The recipe's name.
    pub fn recipe(&self) -> &'static str {
        self.any.recipe().name()
    }

    /// `γ*`, the certified bound.
    pub fn gamma(&self) -> f64 {
        match &self.any {
            AnyDesign::Bicycle(d) => d.gamma,
            AnyDesign::Detailed(d) => d.gamma,
        }
    }

    /// Whether the certificate holds (always, for a design this type
    /// holds: a failed one is an error when designed or loaded).
    pub fn certified(&self) -> bool {
        match &self.any {
            AnyDesign::Bicycle(d) => d.certificate.holds,
            AnyDesign::Detailed(d) => d.certificate.holds,
        }
    }

    /// The gains per vertex of the scheduling polytope (rows).
    pub fn vertex_gains(&self) -> Vec<Vec<Vec<f64>>> {
        match &self.any {
            AnyDesign::Bicycle(d) => d.data.gains.clone(),
            AnyDesign::Detailed(d) => d.data.gains.clone(),
        }
    }

    /// The scheduling: `map` (as text), `v_min_mps`, `v_max_mps` and, for
    /// the bicycle layout, `polytope` and `rate_max_mps2`.
    pub fn scheduling(&self) -> Value {
        let s = match &self.any {
            AnyDesign::Bicycle(d) => &d.scheduling,
            AnyDesign::Detailed(d) => &d.scheduling,
        };
        serde_json::to_value(s).unwrap_or(Value::Null)
    }

    /// The fields `lpvev design --json` prints (without `seconds`, `sdp`
    /// and `design`): `recipe`, `gamma`, `certified`, `lmi_margin`,
    /// `gamma_over_true_peak` where measured, …
    pub fn summary(&self) -> Value {
        let (mut json, _, rate) = crate::design::summary(&self.any);
        if let Some(p) = &rate {
            json["fastest_pole_1ps"] = p.fastest_pole_1ps.into();
            json["max_sample_period_s"] = p.max_sample_period_s.into();
        }
        json
    }

    /// The frozen loop whose H∞ norm (or band peak, as its `what` says)
    /// `γ*` bounds, at the speed `vx` [m/s] inside the scheduling range
    /// (an error naming the speed outside it, or, for a design whose `γ*`
    /// covers one speed, any other).
    pub fn frozen_loop(&self, vx: f64) -> Result<FrozenLoop, Error> {
        Ok(self.any.recipe().frozen_loop(&self.any, &self.origin, vx)?)
    }
}
