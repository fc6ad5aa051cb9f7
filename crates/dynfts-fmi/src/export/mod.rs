//! The Co-Simulation export glue: the state machine, value-reference dispatch, status
//! handling and logging, written once, with one model plugged in through the [`Model`]
//! trait, and the entry points of FMI 2.0 ([`fmi2_functions!`](crate::fmi2_functions))
//! and FMI 3.0 ([`fmi3_functions!`](crate::fmi3_functions), for an [`fmi3::Fmi3Model`])
//! over it (the shape of modelica/Reference-FMUs' `fmi2Functions.c` and
//! `fmi3Functions.c`).

pub mod ffi;
pub mod fmi3;
pub mod functions;
pub mod functions3;
pub mod instance;
mod log;
pub mod starts;

pub use log::{LOG_CATEGORIES, Log, Sink};

use super::types::Status;
use super::variable::{Kind, Variable};

/// What a step reports besides success.
pub type StepOutcome = std::result::Result<Status, String>;

/// A model the FMI layer can host. Value references passed in are always declared
/// variables of the right kind, and setters are only called when the variable is
/// settable in the current state; the model checks values.
pub trait Model: Clone + Sized {
    /// modelIdentifier (the binary's file stem) and modelName.
    const MODEL_IDENTIFIER: &'static str;
    /// The fixed GUID of `modelDescription.xml`.
    const GUID: &'static str;

    /// Every variable.
    fn variables() -> &'static [Variable];
    /// A fresh instance holding the start values.
    fn new() -> Self;

    /// Value of a Real variable.
    fn get_real(&self, vr: u32) -> f64;
    /// Value of an Integer variable.
    fn get_integer(&self, vr: u32) -> i32;
    /// Value of a Boolean variable.
    fn get_boolean(&self, vr: u32) -> bool;
    /// Checks a Real before it is set; `during_steps` tells whether the instance is past
    /// initialisation. The glue checks every value of a call before applying any.
    fn check_real(&self, _vr: u32, _value: f64, _during_steps: bool) -> Result<(), String> {
        Ok(())
    }
    /// Checks an Integer before it is set.
    fn check_integer(&self, _vr: u32, _value: i32, _during_steps: bool) -> Result<(), String> {
        Ok(())
    }
    /// Checks a Boolean before it is set.
    fn check_boolean(&self, _vr: u32, _value: bool, _during_steps: bool) -> Result<(), String> {
        Ok(())
    }
    /// Sets a checked Real.
    fn set_real(&mut self, vr: u32, value: f64);
    /// Sets a checked Integer.
    fn set_integer(&mut self, vr: u32, value: i32);
    /// Sets a checked Boolean.
    fn set_boolean(&mut self, vr: u32, value: bool);

    /// The highest order of input derivatives the model interpolates its Real inputs with
    /// over a step (fmi2SetRealInputDerivatives); 0: it holds them
    /// (`canInterpolateInputs="false"`). A test checks the XML.
    const INPUT_DERIVATIVE_ORDER: i32 = 0;
    /// Sets the `order`-th time derivative [unit / s^order] of the Real input `vr`. The glue
    /// has checked that `vr` is a Real input, `1 <= order <= INPUT_DERIVATIVE_ORDER` and
    /// that the value is finite.
    fn set_input_derivative(&mut self, _vr: u32, _order: i32, _value: f64) {}

    /// Validates the parameters and computes what initialisation yields. On error the
    /// message names the variable, its value and the valid range.
    fn exit_initialization(&mut self, start_time: f64, log: &Log) -> Result<(), String>;
    /// One communication step from `t` of length `h` \[s\]: Ok(fmi2OK or fmi2Warning),
    /// or Err with a message (fmi2Error). On Err the model is unchanged.
    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> StepOutcome;

    /// Time \[s\] at the end of the last successful step (fmi2LastSuccessfulTime).
    fn last_successful_time(&self) -> f64;

    /// Appends the serialised state.
    fn serialize(&self, out: &mut Vec<u8>);
    /// Rebuilds a model from [`Model::serialize`]'s bytes.
    fn deserialize(bytes: &[u8]) -> Result<Self, String>;

    /// The variable with value reference `vr` of kind `kind`. `variables()` is sorted by
    /// value reference (a test checks), so this is a binary search: a master's GetReal of
    /// every output and local each step stays cheap.
    #[inline]
    fn variable(vr: u32, kind: Kind) -> Option<&'static Variable> {
        let i = Self::variable_index(vr)?;
        Self::variables()
            .get(i)
            .filter(|v| v.vr == vr && v.kind == kind)
    }

    /// Position of value reference `vr` in `variables()`. The default is a binary search;
    /// a model may give a direct formula (every step's SetReal and GetReal go through
    /// here). The glue checks the answer either way.
    fn variable_index(vr: u32) -> Option<usize> {
        Self::variables().binary_search_by_key(&vr, |v| v.vr).ok()
    }
}
