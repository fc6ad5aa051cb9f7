//! One FMU instance: the FMI 2.0 Co-Simulation state machine, value-reference
//! dispatch and logging, generic over the hosted [`Model`].

use super::log::Sink;
use super::starts::Start;
use super::{LOG_CATEGORIES, Log, Model};
use crate::types::{CallbackFunctions, Status};
use crate::variable::{Causality, Kind};
use std::ffi::{CString, c_int};

/// States of the FMI 2.0 CS state machine, as bit flags for the allowed-state masks.
pub mod state {
    /// After Instantiate or Reset.
    pub const INSTANTIATED: u32 = 1 << 0;
    /// Between Enter- and ExitInitializationMode.
    pub const INITIALIZATION_MODE: u32 = 1 << 1;
    /// Initialised, between steps.
    pub const STEP_COMPLETE: u32 = 1 << 2;
    /// A step failed (Discard); only Terminate, getters and status calls remain.
    pub const STEP_FAILED: u32 = 1 << 3;
    /// A step was cancelled (never: steps are synchronous).
    pub const STEP_CANCELED: u32 = 1 << 4;
    /// After Terminate.
    pub const TERMINATED: u32 = 1 << 5;
    /// After any fmi2Error: getters, Reset, state restore and FreeInstance remain.
    pub const ERROR: u32 = 1 << 6;
    /// After fmi2Fatal: only FreeInstance.
    pub const FATAL: u32 = 1 << 7;
    /// FMI 3.0's Configuration Mode, between fmi3EnterConfigurationMode and
    /// fmi3ExitConfigurationMode: structural parameters may be set.
    pub const CONFIGURATION_MODE: u32 = 1 << 8;

    /// Every state an instance can be in but Fatal.
    pub const ANY_BUT_FATAL: u32 = INSTANTIATED
        | INITIALIZATION_MODE
        | STEP_COMPLETE
        | STEP_FAILED
        | STEP_CANCELED
        | TERMINATED
        | ERROR
        | CONFIGURATION_MODE;
    /// Where getters are allowed.
    pub const GETTERS: u32 =
        INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    /// Where setters are allowed.
    pub const SETTERS: u32 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE;
    /// Where the status inquiries are allowed.
    pub const STATUS: u32 = STEP_COMPLETE | STEP_FAILED | TERMINATED;

    /// The name of one state.
    pub fn name(s: u32) -> &'static str {
        match s {
            INSTANTIATED => "Instantiated",
            INITIALIZATION_MODE => "InitializationMode",
            STEP_COMPLETE => "StepComplete",
            STEP_FAILED => "StepFailed",
            STEP_CANCELED => "StepCanceled",
            TERMINATED => "Terminated",
            ERROR => "Error",
            FATAL => "Fatal",
            CONFIGURATION_MODE => "ConfigurationMode",
            _ => "?",
        }
    }
}

/// A saved state: the state machine's state and the model.
#[derive(Clone)]
pub struct Snapshot<M> {
    state: u32,
    /// fmi2SetupExperiment's start time belongs to the state too (found by the
    /// property test: save, set up, restore must give back the old start time).
    start_time: f64,
    model: M,
}

/// One instance.
pub struct Instance<M: Model> {
    /// The logger.
    pub log: Log,
    /// The standard whose entry points drive it.
    pub(crate) standard: Standard,
    pub(crate) state: u32,
    pub(crate) start_time: f64,
    pub(crate) model: M,
    /// The resources' start values (see [`super::starts`]), applied to every fresh model.
    starts: Vec<(u32, Start)>,
}

/// The FMI standard an instance serves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    /// FMI 2.0 Co-Simulation.
    Fmi2,
    /// FMI 3.0 Co-Simulation.
    Fmi3,
}

macro_rules! calls {
    ($($call:ident = $fmi2:literal, $fmi3:literal;)*) => {
        /// The calls the instance names in its messages, spelt per standard.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Call {
            $(#[doc = $fmi2] $call,)*
        }
        impl Call {
            /// The call's name in `standard`.
            pub fn name(self, standard: Standard) -> &'static str {
                match (self, standard) {
                    $((Call::$call, Standard::Fmi2) => $fmi2,
                      (Call::$call, Standard::Fmi3) => $fmi3,)*
                }
            }
        }
    };
}

calls! {
    SetDebugLogging = "fmi2SetDebugLogging", "fmi3SetDebugLogging";
    SetupExperiment = "fmi2SetupExperiment", "fmi3EnterInitializationMode";
    EnterInitializationMode = "fmi2EnterInitializationMode", "fmi3EnterInitializationMode";
    ExitInitializationMode = "fmi2ExitInitializationMode", "fmi3ExitInitializationMode";
    Terminate = "fmi2Terminate", "fmi3Terminate";
    Reset = "fmi2Reset", "fmi3Reset";
    DoStep = "fmi2DoStep", "fmi3DoStep";
    GetFMUstate = "fmi2GetFMUstate", "fmi3GetFMUState";
    SetFMUstate = "fmi2SetFMUstate", "fmi3SetFMUState";
    DeSerializeFMUstate = "fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState";
}

/// A new model with `starts` applied, each checked as fmi2Set* checks it before
/// initialisation.
fn fresh<M: Model>(starts: &[(u32, Start)]) -> Result<M, String> {
    let mut model = M::new();
    for &(vr, start) in starts {
        match start {
            Start::Real(v) => {
                model.check_real(vr, v, false)?;
                model.set_real(vr, v);
            }
            Start::Integer(v) => {
                model.check_integer(vr, v, false)?;
                model.set_integer(vr, v);
            }
            Start::Boolean(v) => {
                model.check_boolean(vr, v, false)?;
                model.set_boolean(vr, v);
            }
        }
    }
    Ok(model)
}

/// Version tag at the head of a serialised state.
const SERIAL_MAGIC: &[u8; 8] = b"DFSFMU02";

impl<M: Model> Instance<M> {
    /// Checks the arguments of fmi2Instantiate; None (after logging) if they are wrong.
    /// `resource_location` is fmuResourceLocation, whose start values are applied.
    pub fn new(
        callbacks: CallbackFunctions,
        instance_name: CString,
        fmu_type: c_int,
        guid: Option<&str>,
        resource_location: Option<&str>,
        logging_on: bool,
    ) -> Option<Instance<M>> {
        let log = Log::new(Sink::Fmi2(callbacks), instance_name, logging_on);
        if fmu_type != crate::types::CO_SIMULATION {
            log.log(
                Status::Error,
                &format!(
                    "fmi2Instantiate: fmuType = {fmu_type}, but {} supports only \
                     Co-Simulation (fmi2CoSimulation = 1)",
                    M::MODEL_IDENTIFIER
                ),
            );
            return None;
        }
        Instance::with_log(log, Standard::Fmi2, guid, resource_location)
    }

    /// An instance logging to `log` under `standard`'s names, once `token` (the GUID or
    /// instantiationToken) matches and the start values in `resource_location` (a URI
    /// or, in FMI 3.0, a path) apply; None (after logging) otherwise.
    pub fn with_log(
        log: Log,
        standard: Standard,
        token: Option<&str>,
        resource_location: Option<&str>,
    ) -> Option<Instance<M>> {
        let (instantiate, token_name) = match standard {
            Standard::Fmi2 => ("fmi2Instantiate", "GUID"),
            Standard::Fmi3 => ("fmi3InstantiateCoSimulation", "instantiationToken"),
        };
        if token != Some(M::GUID) {
            log.log(
                Status::Error,
                &format!(
                    "{instantiate}: {token_name} {:?} does not match this binary's {} ({}): \
                     the modelDescription.xml and the binary come from different builds",
                    token.unwrap_or("(null)"),
                    M::GUID,
                    M::MODEL_IDENTIFIER
                ),
            );
            return None;
        }
        let starts = match super::starts::read(resource_location, M::variables()) {
            Ok(s) => s,
            Err(m) => {
                log.log(Status::Error, &format!("{instantiate}: {m}"));
                return None;
            }
        };
        let model = match fresh::<M>(&starts) {
            Ok(model) => model,
            Err(m) => {
                log.log(
                    Status::Error,
                    &format!("{instantiate}: {}: {m}", super::starts::FILE),
                );
                return None;
            }
        };
        Some(Instance {
            log,
            standard,
            state: state::INSTANTIATED,
            start_time: 0.0,
            model,
            starts,
        })
    }

    /// The standard's name of a call.
    #[inline]
    pub fn name(&self, call: Call) -> &'static str {
        call.name(self.standard)
    }

    /// The current state.
    pub fn state(&self) -> u32 {
        self.state
    }

    /// The hosted model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Logs an error and enters the Error state.
    pub fn fail(&mut self, function: &str, message: &str) -> Status {
        self.log
            .log(Status::Error, &format!("{function}: {message}"));
        if self.state != state::FATAL {
            self.state = state::ERROR;
        }
        Status::Error
    }

    /// Ok if the call is allowed in the current state, else logs and fails.
    #[inline]
    pub fn check_state(&mut self, function: &str, allowed: u32) -> Result<(), Status> {
        if self.state & allowed != 0 {
            Ok(())
        } else {
            Err(self.wrong_state(function))
        }
    }

    #[cold]
    fn wrong_state(&mut self, function: &str) -> Status {
        let s = match (self.standard, self.state) {
            (Standard::Fmi3, state::STEP_COMPLETE) => "StepMode",
            (Standard::Fmi3, state::STEP_FAILED) => "StepDiscarded",
            (Standard::Fmi3, state::ERROR) => "Terminated (after an error)",
            (_, s) => state::name(s),
        };
        self.fail(
            function,
            &format!("not allowed in state {s} (illegal call sequence)"),
        )
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[Option<String>]) -> Status {
        if let Err(s) = self.check_state(self.name(Call::SetDebugLogging), state::ANY_BUT_FATAL) {
            return s;
        }
        self.log.debug = on;
        if categories.is_empty() {
            self.log.enabled = [on; LOG_CATEGORIES.len()];
            return Status::Ok;
        }
        for c in categories {
            match c
                .as_deref()
                .and_then(|c| LOG_CATEGORIES.iter().position(|k| *k == c))
            {
                Some(i) => self.log.enabled[i] = on,
                None => {
                    let msg = format!(
                        "unknown log category {:?}; the categories are {}",
                        c.as_deref().unwrap_or("(null)"),
                        LOG_CATEGORIES.join(", ")
                    );
                    return self.fail(self.name(Call::SetDebugLogging), &msg);
                }
            }
        }
        Status::Ok
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start_time: f64) -> Status {
        if let Err(s) = self.check_state(self.name(Call::SetupExperiment), state::INSTANTIATED) {
            return s;
        }
        if !start_time.is_finite() {
            return self.fail(
                self.name(Call::SetupExperiment),
                &format!("startTime = {start_time} is not finite"),
            );
        }
        self.start_time = start_time;
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check_state(
            self.name(Call::EnterInitializationMode),
            state::INSTANTIATED,
        ) {
            return s;
        }
        self.state = state::INITIALIZATION_MODE;
        Status::Ok
    }

    /// fmi2ExitInitializationMode: the model validates and initialises.
    pub fn exit_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check_state(
            self.name(Call::ExitInitializationMode),
            state::INITIALIZATION_MODE,
        ) {
            return s;
        }
        match self.model.exit_initialization(self.start_time, &self.log) {
            Ok(()) => {
                self.state = state::STEP_COMPLETE;
                Status::Ok
            }
            Err(m) => self.fail(self.name(Call::ExitInitializationMode), &m),
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check_state(
            self.name(Call::Terminate),
            state::STEP_COMPLETE | state::STEP_FAILED,
        ) {
            return s;
        }
        self.state = state::TERMINATED;
        Status::Ok
    }

    /// fmi2Reset: back to the start values in Instantiated.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check_state(self.name(Call::Reset), state::ANY_BUT_FATAL) {
            return s;
        }
        // The starts applied at instantiation apply again (same checks, same order).
        self.model = match fresh::<M>(&self.starts) {
            Ok(model) => model,
            Err(m) => return self.fail(self.name(Call::Reset), &m),
        };
        self.start_time = 0.0;
        self.state = state::INSTANTIATED;
        Status::Ok
    }

    #[inline]
    fn lookup(
        &mut self,
        function: &str,
        vr: u32,
        kind: Kind,
    ) -> Result<&'static super::Variable, Status> {
        match M::variable(vr, kind) {
            Some(v) => Ok(v),
            None => Err(self.unknown(function, vr, kind)),
        }
    }

    /// An unknown value reference: out of line, so that every step's getters and setters
    /// stay small.
    #[cold]
    #[inline(never)]
    fn unknown(&mut self, function: &str, vr: u32, kind: Kind) -> Status {
        self.fail(function, &format!("unknown {kind:?} value reference {vr}"))
    }

    /// fmi2GetReal / fmi2GetInteger / fmi2GetBoolean: `read` fills `out[i]` for `vrs[i]`.
    #[inline]
    pub fn get<T>(
        &mut self,
        function: &str,
        kind: Kind,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&M, u32) -> T,
    ) -> Status {
        if let Err(s) = self.check_state(function, state::GETTERS) {
            return s;
        }
        // One value (the step's force): read at once.
        if let ([vr], [o]) = (vrs, &mut *out) {
            if let Err(s) = self.lookup(function, *vr, kind) {
                return s;
            }
            *o = read(&self.model, *vr);
            return Status::Ok;
        }
        // One pass; on an unknown reference the values before it are already filled,
        // which the standard leaves open (the status is fmi2Error either way).
        for (o, vr) in out.iter_mut().zip(vrs) {
            if let Err(s) = self.lookup(function, *vr, kind) {
                return s;
            }
            *o = read(&self.model, *vr);
        }
        Status::Ok
    }

    /// fmi2SetReal / fmi2SetInteger / fmi2SetBoolean. All values are checked before
    /// any is applied, so a rejected call changes nothing.
    #[inline]
    pub fn set<T: Copy>(
        &mut self,
        function: &str,
        kind: Kind,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&M, u32, T, bool) -> Result<(), String>,
        write: impl Fn(&mut M, u32, T),
    ) -> Status {
        if let Err(s) = self.check_state(function, state::SETTERS) {
            return s;
        }
        let during_steps = self.state == state::STEP_COMPLETE;
        // One value (the step's strain): checked and written at once.
        if let ([vr], [value]) = (vrs, values) {
            if let Err(s) = self.settable(function, kind, *vr, *value, during_steps, &check) {
                return s;
            }
            write(&mut self.model, *vr, *value);
            return Status::Ok;
        }
        // Every value is checked (one pass) before any is written.
        for (vr, value) in vrs.iter().zip(values) {
            if let Err(s) = self.settable(function, kind, *vr, *value, during_steps, &check) {
                return s;
            }
        }
        for (vr, value) in vrs.iter().zip(values) {
            write(&mut self.model, *vr, *value);
        }
        Status::Ok
    }

    /// Whether `value` may be set to `vr` now: a known, settable variable the model's
    /// `check` accepts.
    #[inline(always)]
    fn settable<T: Copy>(
        &mut self,
        function: &str,
        kind: Kind,
        vr: u32,
        value: T,
        during_steps: bool,
        check: &impl Fn(&M, u32, T, bool) -> Result<(), String>,
    ) -> Result<(), Status> {
        let v = self.lookup(function, vr, kind)?;
        if !v.settable(during_steps) {
            return Err(self.not_settable(function, v, vr, during_steps));
        }
        check(&self.model, vr, value, during_steps).map_err(|m| self.fail(function, &m))
    }

    /// fmi2SetRealInputDerivatives. Every entry is checked (a Real input, an order the
    /// model interpolates with, a finite value) before any is applied.
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        const F: &str = "fmi2SetRealInputDerivatives";
        if M::INPUT_DERIVATIVE_ORDER == 0 {
            return self.fail(F, "not supported (canInterpolateInputs=\"false\")");
        }
        if let Err(s) = self.check_state(F, state::SETTERS) {
            return s;
        }
        for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
            let v = match self.lookup(F, *vr, Kind::Real) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let problem = if v.causality != Causality::Input {
                Some(format!(
                    "{} (value reference {vr}) is not an input; only inputs take derivatives",
                    v.name
                ))
            } else if !(1..=M::INPUT_DERIVATIVE_ORDER).contains(order) {
                Some(format!(
                    "order {order} for {}: this FMU interpolates its inputs with derivatives of \
                     order 1 to {} only",
                    v.name,
                    M::INPUT_DERIVATIVE_ORDER
                ))
            } else if !value.is_finite() {
                Some(format!(
                    "the order-{order} derivative of {} = {value} is not finite; nothing was set",
                    v.name
                ))
            } else {
                None
            };
            if let Some(m) = problem {
                return self.fail(F, &m);
            }
        }
        for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
            self.model.set_input_derivative(*vr, *order, *value);
        }
        Status::Ok
    }

    #[cold]
    fn not_settable(
        &mut self,
        function: &str,
        v: &super::Variable,
        vr: u32,
        during_steps: bool,
    ) -> Status {
        let when = if during_steps {
            "after initialisation"
        } else {
            "at all"
        };
        let msg = format!(
            "{} (value reference {vr}) is a {:?} {:?} variable and cannot be set {when}",
            v.name, v.variability, v.causality
        );
        self.fail(function, &msg)
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        if let Err(s) = self.check_state(self.name(Call::DoStep), state::STEP_COMPLETE) {
            return s;
        }
        match self.model.do_step(t, h, &self.log) {
            Ok(status) => status,
            Err(m) => self.fail(self.name(Call::DoStep), &m),
        }
    }

    /// fmi2GetFMUstate.
    pub fn snapshot(&mut self) -> Result<Snapshot<M>, Status> {
        self.check_state(self.name(Call::GetFMUstate), state::ANY_BUT_FATAL)?;
        Ok(Snapshot {
            state: self.state,
            start_time: self.start_time,
            model: self.model.clone(),
        })
    }

    /// fmi2SetFMUstate.
    pub fn restore(&mut self, s: &Snapshot<M>) -> Status {
        if let Err(st) = self.check_state(self.name(Call::SetFMUstate), state::ANY_BUT_FATAL) {
            return st;
        }
        self.state = s.state;
        self.start_time = s.start_time;
        self.model = s.model.clone();
        Status::Ok
    }

    /// The bytes of fmi2SerializeFMUstate.
    pub fn serialize(s: &Snapshot<M>) -> Vec<u8> {
        let mut out = SERIAL_MAGIC.to_vec();
        out.extend_from_slice(&s.state.to_le_bytes());
        out.extend_from_slice(&s.start_time.to_le_bytes());
        s.model.serialize(&mut out);
        out
    }

    /// fmi2DeSerializeFMUstate's parsing.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        self.check_state(self.name(Call::DeSerializeFMUstate), state::ANY_BUT_FATAL)?;
        let bad = |m: &str| {
            format!(
                "the serialized state is invalid ({m}); pass bytes from fmi2SerializeFMUstate of this FMU"
            )
        };
        if bytes.len() < 20 || &bytes[..8] != SERIAL_MAGIC {
            return Err(self.fail(self.name(Call::DeSerializeFMUstate), &bad("wrong header")));
        }
        let st = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        if st.count_ones() != 1 || st & state::ANY_BUT_FATAL == 0 {
            return Err(self.fail(
                self.name(Call::DeSerializeFMUstate),
                &bad("unknown machine state"),
            ));
        }
        let start_time = f64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
        if !start_time.is_finite() {
            return Err(self.fail(
                self.name(Call::DeSerializeFMUstate),
                &bad("start time not finite"),
            ));
        }
        match M::deserialize(&bytes[20..]) {
            Ok(model) => Ok(Snapshot {
                state: st,
                start_time,
                model,
            }),
            Err(m) => Err(self.fail(self.name(Call::DeSerializeFMUstate), &bad(&m))),
        }
    }
}
