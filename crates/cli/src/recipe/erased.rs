//! The recipe's own typed values behind one object-safe trait: its
//! `[recipe]` settings ([`Settings`]), the data of its design file and its
//! command-line options ([`Typed`]).  The generic code (the spec, the
//! design-file envelope, the commands) carries them without naming the
//! recipe; the recipe gets its own type back with [`Typed::as_any`]
//! (`downcast_ref`).

use std::any::Any;
use std::fmt::Debug;

use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::Value;

use crate::spec::SpecError;

/// A value of a recipe's own type, cloned, compared and serialised
/// without knowing the type (every `Serialize + Clone + PartialEq` type
/// is one).
pub trait Typed: Any + Debug + Send + Sync {
    /// The value as JSON.
    fn to_json(&self) -> Result<Value, serde_json::Error>;
    /// A boxed copy.
    fn clone_typed(&self) -> Box<dyn Typed>;
    /// Whether `other` is the same type with an equal value.
    fn eq_typed(&self, other: &dyn Typed) -> bool;
    /// The value, to downcast to its type.
    fn as_any(&self) -> &dyn Any;
    /// The value, to downcast to its type and change.
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

impl<T> Typed for T
where
    T: Serialize + Clone + PartialEq + Debug + Send + Sync + 'static,
{
    fn to_json(&self) -> Result<Value, serde_json::Error> {
        serde_json::to_value(self)
    }

    fn clone_typed(&self) -> Box<dyn Typed> {
        Box::new(self.clone())
    }

    fn eq_typed(&self, other: &dyn Typed) -> bool {
        other.as_any().downcast_ref::<T>() == Some(self)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

impl Clone for Box<dyn Typed> {
    fn clone(&self) -> Self {
        self.clone_typed()
    }
}

/// A recipe's `[recipe]` settings: its spec type, validated on its own
/// (errors name the field `recipe.…`).
pub trait Settings: Typed + CloneSettings {
    /// Checks the recipe's own numbers.
    fn validate(&self) -> Result<(), SpecError>;
}

/// Boxed copies of settings, implemented for every settings type.
pub trait CloneSettings {
    /// A boxed copy.
    fn clone_settings(&self) -> Box<dyn Settings>;
}

impl<T: Settings + Clone> CloneSettings for T {
    fn clone_settings(&self) -> Box<dyn Settings> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn Settings> {
    fn clone(&self) -> Self {
        self.clone_settings()
    }
}

/// Reads a recipe's settings of type `S` from the `[recipe]` table
/// without its `kind` (the message names the offending key).
pub fn read_settings<S>(table: Value) -> Result<Box<dyn Settings>, String>
where
    S: Settings + DeserializeOwned,
{
    serde_json::from_value::<S>(table)
        .map(|s| Box::new(s) as Box<dyn Settings>)
        .map_err(|e| e.to_string())
}

/// Reads a recipe's own data of type `D` from the keys of its design file
/// beside the envelope; the message names the key by its path
/// (`vertices[2].b1`).
pub fn read_data<D>(keys: Value) -> Result<Box<dyn Typed>, String>
where
    D: Typed + DeserializeOwned,
{
    serde_path_to_error::deserialize::<_, D>(keys)
        .map(|d| Box::new(d) as Box<dyn Typed>)
        .map_err(|e| match e.path().to_string().as_str() {
            "." => e.inner().to_string(),
            path => format!("field `{path}`: {}", e.inner()),
        })
}
