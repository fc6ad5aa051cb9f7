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
    /// says (`<Dimension valueReference="..."/>`), at most the elements listed. The
    /// parameter is a [`scalar`], so the value reference is its model scalar's too
    /// ([`index`] checks this at compile time).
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

/// A fixed scalar parameter of type `ty` (the model's variable `vr`).
pub const fn parameter(name: &'static str, vr: &'static [u32; 1], ty: Type) -> Variable {
    scalar(name, vr, ty, Causality::Parameter, Variability::Fixed)
}

/// A scalar the model calculates from its parameters at initialisation.
pub const fn calculated(name: &'static str, vr: &'static [u32; 1], ty: Type) -> Variable {
    scalar(
        name,
        vr,
        ty,
        Causality::CalculatedParameter,
        Variability::Fixed,
    )
}

/// A continuous Float64 input.
pub const fn input(name: &'static str, vr: &'static [u32; 1]) -> Variable {
    scalar(
        name,
        vr,
        Type::Float64,
        Causality::Input,
        Variability::Continuous,
    )
}

/// A continuous Float64 output.
pub const fn output(name: &'static str, vr: &'static [u32; 1]) -> Variable {
    scalar(
        name,
        vr,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
    )
}

/// A continuous Float64 local.
pub const fn local(name: &'static str, vr: &'static [u32; 1]) -> Variable {
    scalar(
        name,
        vr,
        Type::Float64,
        Causality::Local,
        Variability::Continuous,
    )
}

/// A fixed Float64 parameter array of `shape`, its elements the model's variables
/// `elements`.
pub const fn parameter_array(
    name: &'static str,
    vr: u32,
    shape: Shape,
    elements: &'static [u32],
) -> Variable {
    var(
        name,
        vr,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        shape,
        elements,
    )
}

/// A continuous Float64 array (an input, output or local) of `shape`.
pub const fn continuous_array(
    name: &'static str,
    vr: u32,
    causality: Causality,
    shape: Shape,
    elements: &'static [u32],
) -> Variable {
    var(
        name,
        vr,
        Type::Float64,
        causality,
        Variability::Continuous,
        shape,
        elements,
    )
}

/// The number of value references an [`index`] covers (0 to 1023).
pub const INDEXED: usize = 1024;

/// Each value reference's place in `vars`, for lookups in O(1) on every step's calls
/// (`u8::MAX` where there is none); built at compile time, so a table whose value
/// references or length do not fit fails the build.
pub const fn index(vars: &[Variable]) -> [u8; INDEXED] {
    let mut out = [u8::MAX; INDEXED];
    let mut i = 0;
    while i < vars.len() {
        let vr = vars[i].vr as usize;
        assert!(
            vr < INDEXED && i < u8::MAX as usize,
            "FMI 3.0 table too large to index"
        );
        out[vr] = i as u8;
        if let Shape::Structural(size) = vars[i].shape {
            let mut j = 0;
            while j < vars.len() && vars[j].vr != size {
                j += 1;
            }
            assert!(
                j < vars.len() && vars[j].elements.len() == 1 && vars[j].elements[0] == size,
                "a structural size is a scalar under its model value reference"
            );
        }
        i += 1;
    }
    out
}

/// The place of `vr` in the table `index` was built from.
#[inline]
pub fn position(index: &[u8; INDEXED], vr: u32) -> Option<usize> {
    match index.get(vr as usize) {
        Some(&i) if i != u8::MAX => Some(i as usize),
        _ => None,
    }
}
