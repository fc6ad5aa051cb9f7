//! FMI call sequences decoded from bytes, on the exported C ABI functions in process:
//! any order, any value reference, any value, NULL pointers. Nothing may panic or abort,
//! every status is one of FMI's, and an output read with fmi2OK is finite.
use dynfts::fmi::types::{CallbackFunctions, Status};
use dynfts::fmu::exports::*;
use std::ffi::c_void;

use dynfts::fmu::GUID;

struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn u8(&mut self) -> Option<u8> {
        let (b, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(*b)
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes([
            self.u8()?,
            self.u8()?,
            self.u8()?,
            self.u8()?,
        ]))
    }
    /// Mostly meaningful values, sometimes raw bit patterns (NaN, subnormals, huge).
    fn real(&mut self) -> Option<f64> {
        let tag = self.u8()?;
        Some(match tag % 8 {
            0 => 0.0005,
            1 => f64::from(self.u8()?) * 1e-6 - 1e-4,
            2 => f64::from(self.u8()?) / 16.0,
            3 => f64::from_bits(u64::from(self.u32()?) << 32 | u64::from(self.u32()?)),
            4 => f64::NAN,
            5 => 1e12 * f64::from(tag),
            6 => 5e-324,
            _ => 0.1 + f64::from(self.u8()?) * 1e-3,
        })
    }
}

fn callbacks() -> CallbackFunctions {
    CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

fn valid(s: Status) -> bool {
    matches!(
        s,
        Status::Ok
            | Status::Warning
            | Status::Discard
            | Status::Error
            | Status::Fatal
            | Status::Pending
    )
}

/// Runs the call sequence encoded in `data`; panics on a violated property.
pub fn run(data: &[u8]) {
    let mut b = Bytes(data);
    let cb = callbacks();
    let c = unsafe {
        fmi2Instantiate(
            c"fuzz".as_ptr(),
            1,
            GUID.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    let mut time = 0.0f64;
    let mut states: Vec<*mut c_void> = Vec::new();
    while let Some(op) = b.u8() {
        let s = unsafe {
            match op % 21 {
                0 => fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
                1 => fmi2EnterInitializationMode(c),
                2 => fmi2ExitInitializationMode(c),
                3..=5 => {
                    let vr = if op % 3 == 0 {
                        b.u32().unwrap_or(0)
                    } else {
                        u32::from(b.u8().unwrap_or(9) % 16)
                    };
                    let v = b.real().unwrap_or(0.0);
                    fmi2SetReal(c, &vr, 1, &v)
                }
                6 | 7 => {
                    let h = b.real().unwrap_or(0.0005);
                    let s = fmi2DoStep(c, time, h, 1);
                    if s == Status::Ok {
                        time += h;
                    }
                    s
                }
                8 => {
                    let vr = u32::from(b.u8().unwrap_or(10));
                    let mut v = 0.0;
                    let s = fmi2GetReal(c, &vr, 1, &mut v);
                    if s == Status::Ok && (10..=14).contains(&vr) {
                        assert!(v.is_finite(), "output {vr} = {v} with fmi2OK");
                    }
                    s
                }
                9 => {
                    let vr = u32::from(b.u8().unwrap_or(0));
                    let v = i32::from(b.u8().unwrap_or(3) as i8);
                    fmi2SetInteger(c, &vr, 1, &v)
                }
                10 => {
                    let vr = u32::from(b.u8().unwrap_or(0));
                    let mut v = 0;
                    fmi2GetInteger(c, &vr, 1, &mut v)
                }
                11 => fmi2Terminate(c),
                12 => {
                    time = 0.0;
                    fmi2Reset(c)
                }
                13 => {
                    let mut st: *mut c_void = std::ptr::null_mut();
                    let s = fmi2GetFMUstate(c, &mut st);
                    if s == Status::Ok {
                        states.push(st);
                    }
                    s
                }
                14 => match states.last() {
                    Some(st) => fmi2SetFMUstate(c, *st),
                    None => fmi2SetFMUstate(c, std::ptr::null_mut()),
                },
                15 => {
                    // Serialise, corrupt one byte as told, and deserialise.
                    let Some(st) = states.last().copied() else {
                        continue;
                    };
                    let mut size = 0usize;
                    if fmi2SerializedFMUstateSize(c, st, &mut size) != Status::Ok {
                        continue;
                    }
                    let mut buf = vec![0u8; size];
                    let s = fmi2SerializeFMUstate(c, st, buf.as_mut_ptr().cast(), size);
                    if s != Status::Ok || buf.is_empty() {
                        continue;
                    }
                    let at = usize::from(b.u8().unwrap_or(0)) % buf.len();
                    buf[at] ^= b.u8().unwrap_or(0);
                    let mut out: *mut c_void = std::ptr::null_mut();
                    let s = fmi2DeSerializeFMUstate(c, buf.as_ptr().cast(), size, &mut out);
                    if s == Status::Ok {
                        states.push(out);
                    }
                    s
                }
                16 => fmi2SetReal(c, std::ptr::null(), 1, std::ptr::null()),
                17 => {
                    let mut v = 0.0;
                    fmi2GetReal(c, std::ptr::null(), 1, &mut v)
                }
                19 => {
                    // Booleans: alphaAuto (15) among them.
                    let vr = u32::from(b.u8().unwrap_or(15) % 20);
                    let v = i32::from(b.u8().unwrap_or(1) & 1);
                    fmi2SetBoolean(c, &vr, 1, &v)
                }
                18 => {
                    let on = b.u8().unwrap_or(0) & 1;
                    fmi2SetDebugLogging(c, on as i32, 0, std::ptr::null())
                }
                _ => {
                    let mut st = Status::Ok;
                    fmi2GetStatus(c, 0, &mut st)
                }
            }
        };
        assert!(valid(s));
    }
    for mut st in states {
        unsafe { fmi2FreeFMUstate(c, &mut st) };
    }
    unsafe { fmi2FreeInstance(c) };
}
