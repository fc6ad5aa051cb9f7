//! FMI 3.0's view of a model's variables: typed (Float64, Int32, UInt64, Boolean) and
//! possibly arrays, each element one of the model's FMI 2.0 scalars. A model keeps one
//! variable table in FMI 2.0 terms ([`crate::variable::Variable`]); its FMI 3.0 table
//! says how those scalars group into FMI 3.0 variables, so the model code is the same
//! under both standards.

use crate::variable::{Causality, Kind, Variability};

/// An FMI 3.0 variable type this glue serves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    /// `<Float64>`: the model's Real.
    Float64,
    /// `<Int32>`: the model's Integer.
    Int32,
    /// `<UInt64>`: the model's Integer, at least 0 (FMI 3.0 sizes arrays with these).
    UInt64,
    /// `<Boolean>`: the model's Boolean.
    Boolean,
}

impl Type {
    /// The element name in `modelDescription.xml`.
    pub fn as_str(self) -> &'static str {
        match self {
            Type::Float64 => "Float64",
            Type::Int32 => "Int32",
            Type::UInt64 => "UInt64",
            Type::Boolean => "Boolean",
        }
    }

    /// The model's (FMI 2.0) kind behind it.
    pub fn kind(self) -> Kind {
        match self {
            Type::Float64 => Kind::Real,
            Type::Int32 | Type::UInt64 => Kind::Integer,
            Type::Boolean => Kind::Boolean,
        }
    }
}

/// How many elements a variable has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A scalar: one element, no `<Dimension>`.
    Scalar,
    /// An array of every element listed (`<Dimension start="n"/>`).
    Fixed,
    /// An array as long as the structural parameter with this FMI 3.0 value reference
    /// says (`<Dimension valueReference="..."/>`), at most the elements listed.
    Structural(u32),
}

/// One FMI 3.0 variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// FMI 3.0 value reference.
    pub vr: u32,
    /// Name (an array's, without index).
    pub name: &'static str,
    /// Type.
    pub ty: Type,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Shape.
    pub shape: Shape,
    /// The model's (FMI 2.0) value references of the elements, in order; empty for the
    /// independent variable `time`, which the glue keeps.
    pub elements: &'static [u32],
}

/// A variable of these attributes (for the models' const tables).
pub const fn var(
    name: &'static str,
    vr: u32,
    ty: Type,
    causality: Causality,
    variability: Variability,
    shape: Shape,
    elements: &'static [u32],
) -> Variable {
    Variable {
        vr,
        name,
        ty,
        causality,
        variability,
        shape,
        elements,
    }
}

/// The independent variable `time` \[s\] at value reference 0, as every FMI 3.0 model
/// has one.
pub const TIME: Variable = var(
    "time",
    0,
    Type::Float64,
    Causality::Independent,
    Variability::Continuous,
    Shape::Scalar,
    &[],
);

/// A scalar that is the model's variable `vr` under the same value reference.
pub const fn scalar(
    name: &'static str,
    vr: &'static [u32; 1],
    ty: Type,
    causality: Causality,
    variability: Variability,
) -> Variable {
    var(name, vr[0], ty, causality, variability, Shape::Scalar, vr)
}

impl Variable {
    /// Whether the master may set it in `state` (the glue's state bits).
    pub fn settable_in(&self, state: u32) -> bool {
        use crate::export::instance::state::*;
        let allowed = match (self.causality, self.variability) {
            (Causality::Input, _) => INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE,
            // Configuration Mode is where the standard sets them; the Instantiated state
            // too, as masters that set every start value there (fmpy) do.
            (Causality::StructuralParameter, _) => INSTANTIATED | CONFIGURATION_MODE,
            (Causality::Parameter, Variability::Tunable) => {
                INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE
            }
            (Causality::Parameter, _) => INSTANTIATED | INITIALIZATION_MODE,
            _ => 0,
        };
        allowed & state != 0
    }
}
