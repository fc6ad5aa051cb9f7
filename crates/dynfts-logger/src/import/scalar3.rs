//! FMI 3.0's variable types, and where one scalar of the master's lives in its FMU.

use dynfts_fmi::variable::Kind;

/// An FMI 3.0 variable type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type3 {
    /// fmi3Float32.
    Float32,
    /// fmi3Float64.
    Float64,
    /// fmi3Int8.
    Int8,
    /// fmi3UInt8.
    UInt8,
    /// fmi3Int16.
    Int16,
    /// fmi3UInt16.
    UInt16,
    /// fmi3Int32.
    Int32,
    /// fmi3UInt32.
    UInt32,
    /// fmi3Int64.
    Int64,
    /// fmi3UInt64.
    UInt64,
    /// fmi3Boolean.
    Boolean,
    /// fmi3String.
    String,
    /// fmi3Binary: logged as its length and, when short, its bytes in hex.
    Binary,
    /// An enumeration, got and set as fmi3Int64.
    Enumeration,
}

impl Type3 {
    /// The type of a `<Float64>`, `<Int8>`, ... element; None for others (`<Clock>`).
    pub fn parse(element: &str) -> Option<Type3> {
        Some(match element {
            "Float32" => Type3::Float32,
            "Float64" => Type3::Float64,
            "Int8" => Type3::Int8,
            "UInt8" => Type3::UInt8,
            "Int16" => Type3::Int16,
            "UInt16" => Type3::UInt16,
            "Int32" => Type3::Int32,
            "UInt32" => Type3::UInt32,
            "Int64" => Type3::Int64,
            "UInt64" => Type3::UInt64,
            "Boolean" => Type3::Boolean,
            "String" => Type3::String,
            "Binary" => Type3::Binary,
            "Enumeration" => Type3::Enumeration,
            _ => return None,
        })
    }

    /// The kind the master's typed paths treat it as.
    pub fn kind(self) -> Kind {
        match self {
            Type3::Float32 | Type3::Float64 => Kind::Real,
            Type3::Boolean => Kind::Boolean,
            Type3::String | Type3::Binary => Kind::String,
            Type3::Enumeration => Kind::Enumeration,
            _ => Kind::Integer,
        }
    }

    /// The range of an integer type (Enumeration as Int64); None for the others.
    pub fn integer_range(self) -> Option<(i128, i128)> {
        Some(match self {
            Type3::Int8 => (i8::MIN.into(), i8::MAX.into()),
            Type3::UInt8 => (0, u8::MAX.into()),
            Type3::Int16 => (i16::MIN.into(), i16::MAX.into()),
            Type3::UInt16 => (0, u16::MAX.into()),
            Type3::Int32 => (i32::MIN.into(), i32::MAX.into()),
            Type3::UInt32 => (0, u32::MAX.into()),
            Type3::Int64 | Type3::Enumeration => (i64::MIN.into(), i64::MAX.into()),
            Type3::UInt64 => (0, u64::MAX.into()),
            _ => return None,
        })
    }

    /// The element name in modelDescription.xml.
    pub fn as_str(self) -> &'static str {
        match self {
            Type3::Float32 => "Float32",
            Type3::Float64 => "Float64",
            Type3::Int8 => "Int8",
            Type3::UInt8 => "UInt8",
            Type3::Int16 => "Int16",
            Type3::UInt16 => "UInt16",
            Type3::Int32 => "Int32",
            Type3::UInt32 => "UInt32",
            Type3::Int64 => "Int64",
            Type3::UInt64 => "UInt64",
            Type3::Boolean => "Boolean",
            Type3::String => "String",
            Type3::Binary => "Binary",
            Type3::Enumeration => "Enumeration",
        }
    }
}

/// Where an FMI 3.0 scalar lives in its FMU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Scalar3 {
    /// Its type.
    pub ty: Type3,
    /// The FMU's value reference of the whole variable.
    pub vr: u32,
    /// The element's place in the variable's values (0 for a scalar).
    pub index: usize,
    /// The number of values the variable holds (1 for a scalar).
    pub len: usize,
}
