//! The runtime's [`SwitchingForm`] in specs and design files: written by
//! its name ([`SwitchingForm::name`]: `dead_zone`, `boundary_layer`,
//! `off`) and read back by it (`#[serde(with = "…")]`), so that the
//! runtime crate stays free of serde.

use lpvev_rt::sliding_mode::SwitchingForm;
use serde::{Deserialize, Deserializer, Serializer};

/// The names a spec or a design file may give.
const NAMES: [&str; 3] = [
    SwitchingForm::ALL[0].name(),
    SwitchingForm::ALL[1].name(),
    SwitchingForm::ALL[2].name(),
];

fn parse<E: serde::de::Error>(name: &str) -> Result<SwitchingForm, E> {
    name.parse::<SwitchingForm>()
        .map_err(|_| E::unknown_variant(name, &NAMES))
}

/// A form (the design file's `switching`).
pub mod form {
    use super::*;

    /// Writes the form's name.
    pub fn serialize<S: Serializer>(f: &SwitchingForm, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(f.name())
    }

    /// Reads a form by its name.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<SwitchingForm, D::Error> {
        parse(&String::deserialize(d)?)
    }
}

/// An optional form (the spec's `switching`; `null` or absent: none).
pub mod optional {
    use super::*;

    /// Writes the form's name, or `null`.
    pub fn serialize<S: Serializer>(f: &Option<SwitchingForm>, s: S) -> Result<S::Ok, S::Error> {
        match f {
            Some(f) => s.serialize_some(f.name()),
            None => s.serialize_none(),
        }
    }

    /// Reads a form by its name, or none.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<SwitchingForm>, D::Error> {
        match Option::<String>::deserialize(d)? {
            Some(name) => parse(&name).map(Some),
            None => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::{Deserialize, Serialize};

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Both {
        #[serde(with = "form")]
        form: SwitchingForm,
        #[serde(default, with = "optional")]
        optional: Option<SwitchingForm>,
    }

    #[test]
    fn every_form_is_written_and_read_by_the_runtime_name() {
        // Independent truth: the runtime's own names.
        for f in SwitchingForm::ALL {
            let v = serde_json::to_value(Both {
                form: f,
                optional: Some(f),
            })
            .unwrap();
            assert_eq!(
                v,
                serde_json::json!({"form": f.name(), "optional": f.name()})
            );
            let back: Both = serde_json::from_value(v).unwrap();
            assert_eq!((back.form, back.optional), (f, Some(f)));
        }
        let none: Both = serde_json::from_str(r#"{"form": "off"}"#).unwrap();
        assert_eq!(none.optional, None);
        let e = serde_json::from_str::<Both>(r#"{"form": "sometimes"}"#).unwrap_err();
        let e = e.to_string();
        assert!(e.contains("sometimes") && e.contains("dead_zone"), "{e}");
    }
}
