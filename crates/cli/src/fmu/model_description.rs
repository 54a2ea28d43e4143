//! `modelDescription.xml` of an FMI 2.0 co-simulation FMU (FMI 2.0.4
//! standard, section 2.2 and 4.3.1): the co-simulation capabilities, the
//! unit definitions, every scalar variable with its causality,
//! variability, unit and start value, and the model structure (the
//! outputs and initial unknowns with the inputs they depend on).
//!
//! Inputs are `variability="discrete"`: the FMU holds each input over a
//! communication step (an importer must not interpolate them); outputs
//! are `discrete` and `initial="calculated"`; parameters `fixed`.  The
//! `guid` is derived from the rest of the description (SHA-256), so the
//! same design and lpvev version give the same FMU.

use std::fmt::Write as _;

use sha2::{Digest, Sha256};

use super::variables::{Causality, Type, Variable, UNITS};

/// What the model description says about the FMU besides its variables.
#[derive(Clone, Debug)]
pub struct Model<'a> {
    /// `modelIdentifier`: the name of the shared library (a C identifier).
    pub identifier: &'a str,
    /// `modelName`.
    pub name: &'a str,
    /// `description`.
    pub description: &'a str,
    /// `DefaultExperiment stepSize` (s).
    pub step_size: f64,
    /// The variables in declaration order.
    pub variables: &'a [Variable],
    /// Whether outputs depend on the inputs of the same instant (a static
    /// controller law); otherwise they depend only on the state.
    pub feedthrough: bool,
}

/// The text of the `generationTool` attribute; also how an existing FMU
/// file is recognised as one lpvev wrote.
pub const GENERATION_TOOL: &str = "generationTool=\"lpvev";

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn xml_double(x: f64) -> String {
    crate::recipe::codegen::num(x)
}

/// The XML text.
pub fn xml(m: &Model) -> String {
    let body = body(m);
    let digest = Sha256::digest(body.as_bytes());
    let h: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    let guid = format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    );
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName=\"{name}\"\n  guid=\"{guid}\"\n  \
         description=\"{desc}\"\n  {GENERATION_TOOL} {ver}\"\n  \
         variableNamingConvention=\"flat\"\n  numberOfEventIndicators=\"0\">\n{body}\
         </fmiModelDescription>\n",
        name = escape(m.name),
        desc = escape(m.description),
        ver = env!("CARGO_PKG_VERSION"),
    )
}

/// The `guid` attribute of a model description text.
pub fn guid_of(xml: &str) -> Option<&str> {
    let start = xml.find("guid=\"")? + 6;
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

fn body(m: &Model) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "  <CoSimulation\n    modelIdentifier=\"{}\"\n    \
         canHandleVariableCommunicationStepSize=\"true\"\n    \
         canInterpolateInputs=\"false\"\n    canRunAsynchronuously=\"false\"\n    \
         canBeInstantiatedOnlyOncePerProcess=\"false\"\n    \
         canNotUseMemoryManagementFunctions=\"true\"\n    \
         canGetAndSetFMUstate=\"false\"\n    canSerializeFMUstate=\"false\"\n    \
         providesDirectionalDerivative=\"false\">\n    \
         <SourceFiles>\n      <File name=\"fmu.c\"/>\n    </SourceFiles>\n  </CoSimulation>",
        m.identifier
    );
    let used: Vec<&str> = UNITS
        .iter()
        .map(|u| u.0)
        .filter(|u| m.variables.iter().any(|v| v.unit == Some(*u)))
        .collect();
    if !used.is_empty() {
        s.push_str("  <UnitDefinitions>\n");
        for (name, exps) in UNITS.iter().filter(|u| used.contains(&u.0)) {
            let mut attrs = String::new();
            for (base, e) in ["kg", "m", "s", "rad"].iter().zip(exps) {
                if *e != 0 {
                    let _ = write!(attrs, " {base}=\"{e}\"");
                }
            }
            let _ = writeln!(
                s,
                "    <Unit name=\"{}\">\n      <BaseUnit{attrs}/>\n    </Unit>",
                escape(name)
            );
        }
        s.push_str("  </UnitDefinitions>\n");
    }
    let _ = writeln!(
        s,
        "  <DefaultExperiment startTime=\"0.0\" stepSize=\"{}\"/>",
        xml_double(m.step_size)
    );
    s.push_str("  <ModelVariables>\n");
    for (k, v) in m.variables.iter().enumerate() {
        let (causality, variability, initial) = match (v.causality, v.ty) {
            (Causality::Input, _) => ("input", "discrete", None),
            (Causality::Output, _) => ("output", "discrete", Some("calculated")),
            (Causality::Parameter, _) => ("parameter", "fixed", Some("exact")),
        };
        let _ = write!(
            s,
            "    <!-- index {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\" \
             description=\"{}\" causality=\"{causality}\" variability=\"{variability}\"",
            k + 1,
            escape(v.name),
            v.vr,
            escape(&v.description),
        );
        if let Some(i) = initial {
            let _ = write!(s, " initial=\"{i}\"");
        }
        s.push_str(">\n      ");
        let start = (v.causality != Causality::Output).then_some(v.start);
        match v.ty {
            Type::Real => {
                s.push_str("<Real");
                if let Some(u) = v.unit {
                    let _ = write!(s, " unit=\"{}\"", escape(u));
                }
                if let Some(x) = start {
                    let _ = write!(s, " start=\"{}\"", xml_double(x));
                }
            }
            Type::Boolean => {
                s.push_str("<Boolean");
                if let Some(x) = start {
                    let _ = write!(s, " start=\"{}\"", x != 0.0);
                }
            }
        }
        s.push_str("/>\n    </ScalarVariable>\n");
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let index = |c: Causality| {
        m.variables
            .iter()
            .enumerate()
            .filter(move |(_, v)| v.causality == c)
            .map(|(k, _)| k + 1)
    };
    let deps = if m.feedthrough {
        index(Causality::Input)
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    } else {
        String::new()
    };
    for section in ["Outputs", "InitialUnknowns"] {
        let _ = writeln!(s, "    <{section}>");
        for k in index(Causality::Output) {
            let _ = writeln!(s, "      <Unknown index=\"{k}\" dependencies=\"{deps}\"/>");
        }
        let _ = writeln!(s, "    </{section}>");
    }
    s.push_str("  </ModelStructure>\n");
    s
}
