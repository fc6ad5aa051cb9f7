//! The FMI 2.0 variable model (base type, causality, variability), shared by the export
//! glue's static variable tables and the master's parsed model descriptions.

/// Base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
    /// An enumeration (set and got as fmi2Integer).
    Enumeration,
}

/// Causality of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the master before initialisation (or while stepping, if tunable).
    Parameter,
    /// FMI 3.0: a parameter that sizes arrays (a `<Dimension>` names it), set in the
    /// Instantiated state or Configuration Mode.
    StructuralParameter,
    /// Computed by the FMU from parameters during initialisation.
    CalculatedParameter,
    /// Set by the master before each step.
    Input,
    /// Computed by the FMU.
    Output,
    /// Internal, exposed for logging.
    Local,
    /// The independent variable (time).
    Independent,
}

/// Variability of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialisation.
    Fixed,
    /// May change at communication points.
    Tunable,
    /// Changes only at events.
    Discrete,
    /// Changes at any time.
    Continuous,
}

/// One model variable, as declared in `modelDescription.xml`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// Value reference.
    pub vr: u32,
    /// Variable name.
    pub name: &'static str,
    /// Base type.
    pub kind: Kind,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
}

/// A variable of this kind, causality and variability (for the models' const tables).
pub const fn var(
    name: &'static str,
    vr: u32,
    kind: Kind,
    causality: Causality,
    variability: Variability,
) -> Variable {
    Variable {
        vr,
        name,
        kind,
        causality,
        variability,
    }
}

/// A fixed Real parameter.
pub const fn fixed(name: &'static str, vr: u32) -> Variable {
    var(
        name,
        vr,
        Kind::Real,
        Causality::Parameter,
        Variability::Fixed,
    )
}

/// A fixed Integer parameter.
pub const fn integer(name: &'static str, vr: u32) -> Variable {
    var(
        name,
        vr,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    )
}

/// A continuous Real local.
pub const fn local(name: &'static str, vr: u32) -> Variable {
    var(
        name,
        vr,
        Kind::Real,
        Causality::Local,
        Variability::Continuous,
    )
}

/// A continuous Real input.
pub const fn input(name: &'static str, vr: u32) -> Variable {
    var(
        name,
        vr,
        Kind::Real,
        Causality::Input,
        Variability::Continuous,
    )
}

/// A continuous Real output.
pub const fn output(name: &'static str, vr: u32) -> Variable {
    var(
        name,
        vr,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
    )
}

impl Variable {
    /// Whether the master may set it in initialisation (`during_steps = false`) or
    /// between steps (`true`).
    pub fn settable(&self, during_steps: bool) -> bool {
        match self.causality {
            Causality::Input => true,
            Causality::Parameter => !during_steps || self.variability == Variability::Tunable,
            Causality::StructuralParameter => !during_steps,
            _ => false,
        }
    }
}

macro_rules! xml_names {
    ($ty:ident, $what:literal, $($variant:ident = $text:literal),* $(,)?) => {
        impl $ty {
            /// The spelling of `modelDescription.xml`.
            pub fn as_str(self) -> &'static str {
                match self { $($ty::$variant => $text,)* }
            }
            /// Parses the spelling of `modelDescription.xml`.
            pub fn parse(text: &str) -> Result<$ty, String> {
                match text {
                    $($text => Ok($ty::$variant),)*
                    _ => Err(format!(
                        concat!($what, " '{}' is not one of {}"),
                        text,
                        [$($text),*].join(", ")
                    )),
                }
            }
        }
        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

xml_names!(
    Kind,
    "type",
    Real = "Real",
    Integer = "Integer",
    Boolean = "Boolean",
    String = "String",
    Enumeration = "Enumeration"
);
xml_names!(
    Causality,
    "causality",
    Parameter = "parameter",
    StructuralParameter = "structuralParameter",
    CalculatedParameter = "calculatedParameter",
    Input = "input",
    Output = "output",
    Local = "local",
    Independent = "independent",
);
xml_names!(
    Variability,
    "variability",
    Constant = "constant",
    Fixed = "fixed",
    Tunable = "tunable",
    Discrete = "discrete",
    Continuous = "continuous",
);
