//! The variables an FMU declares: name, type, causality, unit, start value
//! and the value reference the C wrapper uses (the index into its array of
//! that type: `double r[]` for Real, `int b[]` for Boolean).

/// The base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    /// `fmi2Real`.
    Real,
    /// `fmi2Boolean`.
    Boolean,
}

/// The causality of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the importer before each step; held over the step.
    Input,
    /// Computed by the FMU.
    Output,
    /// Set before initialisation (`variability="fixed"`).
    Parameter,
}

/// One scalar variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// The FMI name (also the C identifier suffix).
    pub name: &'static str,
    /// The base type.
    pub ty: Type,
    /// The causality.
    pub causality: Causality,
    /// The unit (one of [`UNITS`]), `None`: dimensionless.
    pub unit: Option<&'static str>,
    /// The start value of an input or a parameter.
    pub start: f64,
    /// One line for `description`.
    pub description: String,
    /// The value reference: index into the wrapper's array of this type.
    pub vr: u32,
}

/// The units the FMUs use, with their SI base-unit exponents
/// `(kg, m, s, rad)`.
pub const UNITS: [(&str, [i32; 4]); 8] = [
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("m", [0, 1, 0, 0]),
    ("m/s", [0, 1, -1, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("s", [0, 0, 1, 0]),
    ("rad2/s2", [0, 0, -2, 2]),
];

/// Builds the variable list in declaration order, numbering the value
/// references per type.
#[derive(Debug, Default)]
pub struct Variables {
    list: Vec<Variable>,
}

impl Variables {
    /// Adds a variable; returns its value reference.
    pub fn add(
        &mut self,
        name: &'static str,
        ty: Type,
        causality: Causality,
        unit: Option<&'static str>,
        start: f64,
        description: impl Into<String>,
    ) -> u32 {
        let vr = self.list.iter().filter(|v| v.ty == ty).count() as u32;
        self.list.push(Variable {
            name,
            ty,
            causality,
            unit,
            start,
            description: description.into(),
            vr,
        });
        vr
    }

    /// A Real input with start value 0.
    pub fn input(&mut self, name: &'static str, unit: &'static str, what: &str) -> u32 {
        self.add(name, Type::Real, Causality::Input, Some(unit), 0.0, what)
    }

    /// A Real output.
    pub fn output(&mut self, name: &'static str, unit: Option<&'static str>, what: &str) -> u32 {
        self.add(name, Type::Real, Causality::Output, unit, 0.0, what)
    }

    /// The variables in declaration order.
    pub fn list(&self) -> &[Variable] {
        &self.list
    }

    /// The number of variables of type `ty` (the size of its C array).
    pub fn count(&self, ty: Type) -> usize {
        self.list.iter().filter(|v| v.ty == ty).count()
    }
}
