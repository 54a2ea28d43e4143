//! The `[recipe]` table read into a JSON value without losing a
//! non-finite number: JSON has no NaN or infinity, and
//! `serde_json::Value` turns them into `null`, which a recipe's optional
//! key would read as absent.  [`deserialize_at`] refuses them instead,
//! naming the key path and the value.

use std::fmt;

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

/// The value of `d`, every number finite; the key paths of the errors
/// start with `prefix` (e.g. `"recipe"`; empty: none).
pub fn deserialize_at<'de, D: Deserializer<'de>>(d: D, prefix: &str) -> Result<Value, D::Error> {
    d.deserialize_any(At(prefix.to_owned()))
}

/// The visitor of the value at a key path (empty at the top).
struct At(String);

impl At {
    fn refuse<E: de::Error>(&self, v: f64) -> E {
        let field = if self.0.is_empty() {
            "(value)"
        } else {
            &self.0
        };
        E::custom(format!("field `{field}` = {v}: must be a finite number"))
    }
}

/// One value at a key path, for the elements of maps and sequences.
struct Element(String);

impl<'de> de::DeserializeSeed<'de> for Element {
    type Value = Value;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(At(self.0))
    }
}

impl<'de> Visitor<'de> for At {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a TOML or JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Value, E> {
        serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| self.refuse(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element_seed(Element(format!("{}[{}]", self.0, out.len())))? {
            out.push(v);
        }
        Ok(Value::Array(out))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut out = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            let path = if self.0.is_empty() {
                k.clone()
            } else {
                format!("{}.{k}", self.0)
            };
            let v = map.next_value_seed(Element(path))?;
            out.insert(k, v);
        }
        Ok(Value::Object(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_numbers_are_refused_by_their_key_path() {
        let toml_value = |text: &str| -> Result<Value, String> {
            let d = toml::de::ValueDeserializer::parse(text).map_err(|e| e.to_string())?;
            deserialize_at(d, "recipe").map_err(|e| e.to_string())
        };
        for (text, field, shown) in [
            ("{ a = nan }", "recipe.a", "NaN"),
            ("{ a = 1.0, b = inf }", "recipe.b", "inf"),
            ("{ a = [1.0, -inf] }", "recipe.a[1]", "-inf"),
            ("{ t = { x = nan } }", "recipe.t.x", "NaN"),
        ] {
            let e = toml_value(text).expect_err(text);
            assert!(
                e.contains(&format!("field `{field}` = {shown}")),
                "{text}: {e}"
            );
        }
        let v = toml_value("{ a = 1.5, b = [1, 2], t = { x = \"s\", y = true } }").unwrap();
        assert_eq!(
            v,
            serde_json::json!({"a": 1.5, "b": [1, 2], "t": {"x": "s", "y": true}})
        );
        // JSON (a design file's echoed spec) reads as before.
        let mut j = serde_json::Deserializer::from_str(r#"{"k": null, "v": 2.5}"#);
        assert_eq!(
            deserialize_at(&mut j, "").unwrap(),
            serde_json::json!({"k": null, "v": 2.5})
        );
    }
}
