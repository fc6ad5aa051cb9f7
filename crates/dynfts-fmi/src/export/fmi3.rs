//! The FMI 3.0 side of an [`Instance`]: Configuration Mode, typed and array-valued
//! getters and setters over the model's FMI 2.0 scalars (through the model's
//! [`Fmi3Model::variables3`] table), and the independent variable `time`. The state
//! machine, checks and messages are the instance's own, shared with FMI 2.0.

use super::Model;
use super::instance::{Instance, state};
use crate::fmi3::{Shape, Type, Variable as Variable3};
use crate::types::Status;
use crate::variable::Causality;

/// A model that is also an FMI 3.0 Co-Simulation FMU: its FMI 3.0 variables, each made
/// of its FMI 2.0 scalars. The instantiationToken is the model's GUID.
pub trait Fmi3Model: Model {
    /// Every FMI 3.0 variable, sorted by value reference (`time` first, at 0).
    fn variables3() -> &'static [Variable3];

    /// Position of value reference `vr` in `variables3()`. The default is a binary
    /// search; a model may answer from a [`crate::fmi3::index`] (every step's getters and
    /// setters go through here). The glue checks the answer either way.
    fn variable3_index(vr: u32) -> Option<usize> {
        Self::variables3().binary_search_by_key(&vr, |v| v.vr).ok()
    }

    /// The FMI 3.0 variable with value reference `vr`.
    #[inline]
    fn variable3(vr: u32) -> Option<&'static Variable3> {
        Self::variables3()
            .get(Self::variable3_index(vr)?)
            .filter(|v| v.vr == vr)
    }
}

/// An FMI 3.0 value type, read from and written to the model's scalars.
pub trait Value: Copy {
    /// Its FMI 3.0 type.
    const TYPE: Type;
    /// The model's element `vr`.
    fn read<M: Model>(model: &M, vr: u32) -> Self;
    /// The model's check of a value for element `vr`.
    fn check<M: Model>(model: &M, vr: u32, value: Self, during_steps: bool) -> Result<(), String>;
    /// Sets a checked value.
    fn write<M: Model>(model: &mut M, vr: u32, value: Self);
    /// The value of `time` \[s\], for Float64.
    fn from_time(_t: f64) -> Option<Self> {
        None
    }
}

impl Value for f64 {
    const TYPE: Type = Type::Float64;
    fn read<M: Model>(model: &M, vr: u32) -> f64 {
        model.get_real(vr)
    }
    fn check<M: Model>(model: &M, vr: u32, value: f64, during_steps: bool) -> Result<(), String> {
        model.check_real(vr, value, during_steps)
    }
    fn write<M: Model>(model: &mut M, vr: u32, value: f64) {
        model.set_real(vr, value)
    }
    fn from_time(t: f64) -> Option<f64> {
        Some(t)
    }
}

impl Value for i32 {
    const TYPE: Type = Type::Int32;
    fn read<M: Model>(model: &M, vr: u32) -> i32 {
        model.get_integer(vr)
    }
    fn check<M: Model>(model: &M, vr: u32, value: i32, during_steps: bool) -> Result<(), String> {
        model.check_integer(vr, value, during_steps)
    }
    fn write<M: Model>(model: &mut M, vr: u32, value: i32) {
        model.set_integer(vr, value)
    }
}

impl Value for u64 {
    const TYPE: Type = Type::UInt64;
    fn read<M: Model>(model: &M, vr: u32) -> u64 {
        model.get_integer(vr).max(0) as u64
    }
    fn check<M: Model>(model: &M, vr: u32, value: u64, during_steps: bool) -> Result<(), String> {
        let v = i32::try_from(value).map_err(|_| {
            let name = M::variable(vr, crate::variable::Kind::Integer).map_or("?", |v| v.name);
            format!("{name} = {value} is out of range (at most {})", i32::MAX)
        })?;
        model.check_integer(vr, v, during_steps)
    }
    fn write<M: Model>(model: &mut M, vr: u32, value: u64) {
        model.set_integer(vr, value as i32)
    }
}

impl Value for bool {
    const TYPE: Type = Type::Boolean;
    fn read<M: Model>(model: &M, vr: u32) -> bool {
        model.get_boolean(vr)
    }
    fn check<M: Model>(model: &M, vr: u32, value: bool, during_steps: bool) -> Result<(), String> {
        model.check_boolean(vr, value, during_steps)
    }
    fn write<M: Model>(model: &mut M, vr: u32, value: bool) {
        model.set_boolean(vr, value)
    }
}

/// Where FMI 3.0's getters are allowed.
const GETTERS: u32 = state::GETTERS | state::INSTANTIATED | state::CONFIGURATION_MODE;
/// Where FMI 3.0's setters are allowed (each variable narrows it).
const SETTERS: u32 = state::SETTERS | state::CONFIGURATION_MODE;

impl<M: Fmi3Model> Instance<M> {
    /// `time` \[s\]: the start time until the first step, then the end of the last one.
    pub fn time(&self) -> f64 {
        if self.state
            & (state::INSTANTIATED | state::CONFIGURATION_MODE | state::INITIALIZATION_MODE)
            != 0
        {
            self.start_time
        } else {
            self.model.last_successful_time()
        }
    }

    /// The number of values of `v` now.
    #[inline(always)]
    fn len3(&self, v: &Variable3) -> usize {
        match v.shape {
            Shape::Scalar => 1,
            Shape::Fixed => v.elements.len(),
            // The structural parameter's model scalar has its value reference (checked
            // where the table is indexed).
            Shape::Structural(size) => {
                (self.model.get_integer(size).max(0) as usize).min(v.elements.len())
            }
        }
    }

    #[inline(always)]
    fn lookup3(&mut self, function: &str, vr: u32, ty: Type) -> Result<&'static Variable3, Status> {
        match M::variable3(vr) {
            Some(v) if v.ty == ty => Ok(v),
            _ => Err(self.unknown3(function, vr, ty)),
        }
    }

    /// An unknown value reference (out of line, as [`Instance::lookup`]'s).
    #[cold]
    #[inline(never)]
    fn unknown3(&mut self, function: &str, vr: u32, ty: Type) -> Status {
        self.fail(
            function,
            &format!("unknown {} value reference {vr}", ty.as_str()),
        )
    }

    #[cold]
    fn wrong_count(&mut self, function: &str, n_values: usize, needed: usize) -> Status {
        self.fail(
            function,
            &format!(
                "nValues = {n_values}, but the variables asked for hold {needed} values (an \
                 array's length is its structural parameter's value)"
            ),
        )
    }

    /// fmi3Get{Float64,Int32,UInt64,Boolean}: the values of `vrs`, each array element by
    /// element, into `out` (nValues long).
    #[inline]
    pub fn get3<T: Value>(&mut self, function: &str, vrs: &[u32], out: &mut [T]) -> Status {
        if let Err(s) = self.check_state(function, GETTERS) {
            return s;
        }
        // One value of one variable (the step's force): read at once.
        if let ([vr], [slot]) = (vrs, &mut *out) {
            let v = match self.lookup3(function, *vr, T::TYPE) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Independent && self.len3(v) == 1 {
                *slot = T::read(&self.model, v.elements[0]);
                return Status::Ok;
            }
        }
        let mut k = 0;
        for &vr in vrs {
            let v = match self.lookup3(function, vr, T::TYPE) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality == Causality::Independent {
                let Some(slot) = out.get_mut(k) else {
                    return self.wrong_count(function, out.len(), k + 1);
                };
                *slot = T::from_time(self.time()).expect("time is Float64");
                k += 1;
                continue;
            }
            let n = self.len3(v);
            let Some(slots) = out.get_mut(k..k + n) else {
                return self.wrong_count(function, out.len(), k + n);
            };
            for (slot, &e) in slots.iter_mut().zip(&v.elements[..n]) {
                *slot = T::read(&self.model, e);
            }
            k += n;
        }
        if k != out.len() {
            return self.wrong_count(function, out.len(), k);
        }
        Status::Ok
    }

    /// fmi3Set{Float64,Int32,UInt64,Boolean}. Every value is checked before any is
    /// applied, so a rejected call changes nothing.
    #[inline]
    pub fn set3<T: Value>(&mut self, function: &str, vrs: &[u32], values: &[T]) -> Status {
        if let Err(s) = self.check_state(function, SETTERS) {
            return s;
        }
        let during_steps = self.state == state::STEP_COMPLETE;
        // One value of one variable (the step's strain): checked and written at once.
        if let ([vr], [value]) = (vrs, values) {
            let v = match self.lookup3(function, *vr, T::TYPE) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if !settable_in(v, self.state) {
                return self.not_settable3(function, v);
            }
            let n = self.len3(v);
            if n != 1 {
                return self.wrong_count(function, 1, n);
            }
            let e = v.elements[0];
            if let Err(m) = T::check(&self.model, e, *value, during_steps) {
                return self.fail(function, &m);
            }
            T::write(&mut self.model, e, *value);
            return Status::Ok;
        }
        // (check, write) per pass: one variable is checked and written in one pass (the
        // step's strain), several are all checked before any is written.
        let passes: &[(bool, bool)] = if vrs.len() == 1 {
            &[(true, true)]
        } else {
            &[(true, false), (false, true)]
        };
        for &(check, write) in passes {
            let mut k = 0;
            for &vr in vrs {
                let v = match self.lookup3(function, vr, T::TYPE) {
                    Ok(v) => v,
                    Err(s) => return s,
                };
                if check && !settable_in(v, self.state) {
                    return self.not_settable3(function, v);
                }
                let n = self.len3(v);
                let Some(vals) = values.get(k..k + n) else {
                    return self.wrong_count(function, values.len(), k + n);
                };
                let elements = &v.elements[..n];
                k += n;
                if check {
                    if write && k != values.len() {
                        return self.wrong_count(function, values.len(), k);
                    }
                    for (&value, &e) in vals.iter().zip(elements) {
                        if let Err(m) = T::check(&self.model, e, value, during_steps) {
                            return self.fail(function, &m);
                        }
                    }
                }
                if write {
                    for (&value, &e) in vals.iter().zip(elements) {
                        T::write(&mut self.model, e, value);
                    }
                }
            }
            if check && k != values.len() {
                return self.wrong_count(function, values.len(), k);
            }
        }
        Status::Ok
    }

    #[cold]
    fn not_settable3(&mut self, function: &str, v: &Variable3) -> Status {
        let when = match v.causality {
            Causality::StructuralParameter => {
                "now: structural parameters are set in the Instantiated state or Configuration Mode"
            }
            Causality::Parameter => {
                "now: fixed parameters are set before fmi3ExitInitializationMode"
            }
            _ => "at all",
        };
        let msg = format!(
            "{} (value reference {}) is a {} {} variable and cannot be set {when}",
            v.name, v.vr, v.variability, v.causality
        );
        self.fail(function, &msg)
    }

    /// fmi3EnterInitializationMode: the start time \[s\], then Initialization Mode.
    pub fn enter_initialization_mode3(&mut self, start_time: f64) -> Status {
        match self.setup_experiment(start_time) {
            Status::Ok => self.enter_initialization_mode(),
            s => s,
        }
    }

    /// fmi3EnterConfigurationMode (from the Instantiated state).
    pub fn enter_configuration_mode(&mut self) -> Status {
        if let Err(s) = self.check_state("fmi3EnterConfigurationMode", state::INSTANTIATED) {
            return s;
        }
        self.state = state::CONFIGURATION_MODE;
        Status::Ok
    }

    /// fmi3ExitConfigurationMode (back to the Instantiated state).
    pub fn exit_configuration_mode(&mut self) -> Status {
        if let Err(s) = self.check_state("fmi3ExitConfigurationMode", state::CONFIGURATION_MODE) {
            return s;
        }
        self.state = state::INSTANTIATED;
        Status::Ok
    }
}

/// fmi3Boolean as the master passes it: a C `bool`, read as a byte so that any non-zero
/// value is true.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CBool(pub u8);

impl Value for CBool {
    const TYPE: Type = Type::Boolean;
    fn read<M: Model>(model: &M, vr: u32) -> CBool {
        CBool(model.get_boolean(vr) as u8)
    }
    fn check<M: Model>(model: &M, vr: u32, value: CBool, during_steps: bool) -> Result<(), String> {
        model.check_boolean(vr, value.0 != 0, during_steps)
    }
    fn write<M: Model>(model: &mut M, vr: u32, value: CBool) {
        model.set_boolean(vr, value.0 != 0)
    }
}

impl<M: Fmi3Model> Instance<M> {
    /// fmi3InstantiateCoSimulation's checks; None (after logging) when they fail.
    /// `resource_path` is FMI 3.0's resourcePath (a path, `file:` URIs accepted too).
    #[allow(clippy::too_many_arguments)]
    pub fn new3(
        instance_name: std::ffi::CString,
        token: Option<&str>,
        resource_path: Option<&str>,
        logging_on: bool,
        event_mode_used: bool,
        intermediate_variables: usize,
        environment: *mut std::ffi::c_void,
        log_message: Option<crate::types::LogMessage3>,
    ) -> Option<Instance<M>> {
        let sink = super::Sink::Fmi3 {
            environment,
            log_message,
        };
        let log = super::Log::new(sink, instance_name, logging_on);
        let refused = if event_mode_used {
            Some("eventModeUsed = true, but this FMU has no Event Mode (hasEventMode=\"false\"): instantiate it with eventModeUsed = false".to_string())
        } else if intermediate_variables > 0 {
            Some(format!(
                "{intermediate_variables} required intermediate variables, but this FMU offers no \
                 intermediate update (providesIntermediateUpdate=\"false\"): pass none"
            ))
        } else {
            None
        };
        if let Some(m) = refused {
            log.log(Status::Error, &format!("fmi3InstantiateCoSimulation: {m}"));
            return None;
        }
        Instance::with_log(log, super::instance::Standard::Fmi3, token, resource_path)
    }

    /// A getter or setter of a type this model has no variables of: nothing to do when
    /// no value reference is given, an error naming the first one otherwise.
    pub fn absent3(
        &mut self,
        function: &str,
        type_name: &str,
        vrs: &[u32],
        getter: bool,
    ) -> Status {
        let allowed = if getter { GETTERS } else { SETTERS };
        if let Err(s) = self.check_state(function, allowed) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => self.fail(
                function,
                &format!(
                    "unknown {type_name} value reference {vr}: {} has no {type_name} variables",
                    M::MODEL_IDENTIFIER
                ),
            ),
        }
    }
}

/// Whether the master may set `v` in `state` (the glue's state bits).
fn settable_in(v: &Variable3, state: u32) -> bool {
    use super::instance::state::*;
    use crate::variable::Variability;
    let allowed = match (v.causality, v.variability) {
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
