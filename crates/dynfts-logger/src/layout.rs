//! How a run's signals are laid out: typed readers of variable sets, the row of every
//! logged value per step, the channels it is cut into, and the running error scores.

use super::drive::{DELAY_PARAMETER, Drive};
use super::import::description::{ModelDescription, ScalarVariable};
use super::import::{Instance, check};
use dynfts_fmi::variable::{Causality, Kind};
use std::ffi::c_int;
use std::ops::Range;

/// The channel layout of the signals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Channels {
    /// `/fmu` and `/scenario`.
    Combined,
    /// One channel per causality, and truth and errors apart.
    Causality,
}

/// Reads a set of variables of mixed kinds into f64 values (Strings are skipped).
pub struct Reader {
    reals: Vec<u32>,
    real_slots: Vec<usize>,
    ints: Vec<u32>,
    int_slots: Vec<usize>,
    bools: Vec<u32>,
    bool_slots: Vec<usize>,
    real_buf: Vec<f64>,
    int_buf: Vec<c_int>,
    /// FMI 3.0 integer slots and whether each is of an unsigned type (for `text`).
    wide_slots: Vec<(usize, bool)>,
    /// The names read, in slot order.
    pub names: Vec<String>,
}

impl Reader {
    /// A reader of `vars`, in their order.
    pub fn new<'a>(vars: impl Iterator<Item = &'a ScalarVariable>) -> Reader {
        let mut r = Reader {
            reals: vec![],
            real_slots: vec![],
            ints: vec![],
            int_slots: vec![],
            bools: vec![],
            bool_slots: vec![],
            real_buf: vec![],
            int_buf: vec![],
            wide_slots: vec![],
            names: vec![],
        };
        for v in vars {
            let slot = r.names.len();
            // FMI 3.0's numeric types all read as doubles, 64-bit integers included.
            if let Some(s) = v.fmi3 {
                match (v.kind, s.ty.integer_range()) {
                    (Kind::String, _) => continue,
                    (Kind::Boolean, _) => r.bool_slots.push(slot),
                    (_, Some((lo, _))) => r.wide_slots.push((slot, lo == 0)),
                    _ => {}
                }
                r.reals.push(v.vr);
                r.real_slots.push(slot);
                r.names.push(v.name.clone());
                continue;
            }
            match v.kind {
                Kind::Real => (r.reals.push(v.vr), r.real_slots.push(slot)),
                Kind::Integer | Kind::Enumeration => (r.ints.push(v.vr), r.int_slots.push(slot)),
                Kind::Boolean => (r.bools.push(v.vr), r.bool_slots.push(slot)),
                Kind::String => continue,
            };
            r.names.push(v.name.clone());
        }
        r.real_buf = vec![0.0; r.reals.len()];
        r.int_buf = vec![0; r.ints.len().max(r.bools.len())];
        r
    }

    /// Reads every variable into `out` (one slot each); Booleans read as 0 or 1.
    pub fn read(&mut self, inst: &mut Instance, out: &mut [f64]) -> Result<(), String> {
        if !self.reals.is_empty() {
            check(
                "fmi2GetReal",
                inst.get_real(&self.reals, &mut self.real_buf),
            )?;
            for (s, v) in self.real_slots.iter().zip(&self.real_buf) {
                out[*s] = *v;
            }
        }
        if !self.ints.is_empty() {
            check(
                "fmi2GetInteger",
                inst.get_integer(&self.ints, &mut self.int_buf),
            )?;
            for (s, v) in self.int_slots.iter().zip(&self.int_buf) {
                out[*s] = *v as f64;
            }
        }
        if !self.bools.is_empty() {
            check(
                "fmi2GetBoolean",
                inst.get_boolean(&self.bools, &mut self.int_buf),
            )?;
            for (s, v) in self.bool_slots.iter().zip(&self.int_buf) {
                out[*s] = (*v != 0) as u8 as f64;
            }
        }
        Ok(())
    }

    /// Slot `i`'s value in its own type's spelling: 3 for an Integer, true for a Boolean.
    /// An FMI 3.0 64-bit integer at its type's extreme, which a double cannot hold, reads
    /// back as that extreme (the conversion saturates).
    pub fn text(&self, i: usize, v: f64) -> String {
        if let Some((_, unsigned)) = self.wide_slots.iter().find(|(s, _)| *s == i) {
            return if *unsigned {
                format!("{}", v as u64)
            } else {
                format!("{}", v as i64)
            };
        }
        if self.bool_slots.contains(&i) {
            (v != 0.0).to_string()
        } else if self.int_slots.contains(&i) {
            format!("{}", v as i64)
        } else {
            format!("{v:?}")
        }
    }

    /// Per slot, whether it is an FMI 3.0 integer (`Some(unsigned)`).
    pub fn integer_spelling(&self) -> impl Iterator<Item = Option<bool>> + '_ {
        (0..self.names.len()).map(|i| {
            self.wide_slots
                .iter()
                .find(|(s, _)| *s == i)
                .map(|(_, u)| *u)
        })
    }

    /// The delay of the estimate against the truth \[steps\]: one step, plus the FMU's own
    /// [`DELAY_PARAMETER`] when it declares one, unless `given`.
    pub fn estimate_delay(&self, values: &[f64], given: Option<usize>) -> usize {
        given.unwrap_or_else(|| {
            1 + self
                .names
                .iter()
                .position(|n| n == DELAY_PARAMETER)
                .map_or(0, |i| values[i].max(0.0) as usize)
        })
    }
}

/// The parameters and calculated parameters of a model description.
pub fn parameters(md: &ModelDescription) -> Reader {
    Reader::new(md.variables.iter().filter(|v| {
        v.causality == Causality::Parameter || v.causality == Causality::CalculatedParameter
    }))
}

/// One row per step: `[inputs | outputs | locals | true force | errors | compare]`.
pub struct Row {
    /// Every column's name.
    pub names: Vec<String>,
    /// Start of the outputs.
    pub o0: usize,
    /// Start of the locals.
    pub l0: usize,
    /// The true force's column.
    pub t0i: usize,
    /// Start of the errors.
    pub e0: usize,
    /// Start of the side-by-side instance's estimates (and their errors).
    pub c0: usize,
    /// Number of outputs.
    pub no: usize,
    /// Number of locals.
    pub nl: usize,
    /// Number of errors (0 without a truth).
    pub ne: usize,
    /// The estimates: output slots of Real outputs in newtons (and, with a true moment,
    /// in newton metres).
    pub estimates: Vec<usize>,
    /// Which truth each estimate is scored against: 0 the force, 1 the moment.
    pub truth_of: Vec<usize>,
    /// Truth columns (force, and the moment when the drive has it).
    pub nt: usize,
}

impl Row {
    /// The layout for `drive` with these output and local readers, and a side-by-side
    /// instance if `twin`.
    pub fn new(
        md: &ModelDescription,
        drive: &Drive,
        outputs: &Reader,
        locals: &Reader,
        twin: bool,
    ) -> Row {
        let moment = drive.has_moment_truth();
        let outputs_scored: Vec<(usize, usize)> = md
            .with_causality(Causality::Output)
            .filter(|v| v.kind != Kind::String)
            .enumerate()
            // A force or moment output is an estimate of that load, scored against its
            // truth; one named ...Std is a standard deviation (forceStd), not an estimate.
            .filter_map(|(i, v)| match (v.kind, v.unit.as_deref()) {
                _ if v.name.ends_with("Std") => None,
                (Kind::Real, Some("N")) => Some((i, 0)),
                (Kind::Real, Some("N.m")) if moment => Some((i, 1)),
                _ => None,
            })
            .collect();
        let estimates: Vec<usize> = outputs_scored.iter().map(|(i, _)| *i).collect();
        let truth_of: Vec<usize> = outputs_scored.iter().map(|(_, t)| *t).collect();
        let truth = drive.has_truth();
        let nt = if truth { 1 + moment as usize } else { 1 };
        let (ni, no, nl) = (drive.inputs.len(), outputs.names.len(), locals.names.len());
        let ne = if truth { estimates.len() } else { 0 };
        let mut names: Vec<String> = drive.inputs.iter().map(|v| v.name.clone()).collect();
        names.extend(outputs.names.iter().cloned());
        names.extend(locals.names.iter().cloned());
        if truth {
            names.push("force_true".into());
            if moment {
                names.push("moment_true".into());
            }
            names.extend(
                estimates
                    .iter()
                    .map(|i| format!("{}_error", outputs.names[*i])),
            );
        }
        let (o0, l0, t0i, e0) = (ni, ni + no, ni + no + nl, ni + no + nl + nt);
        // The twin's estimates (and their errors) follow everything else.
        let c0 = names.len();
        if twin {
            for i in &estimates {
                names.push(format!("compare.{}", outputs.names[*i]));
            }
            if truth {
                for i in &estimates {
                    names.push(format!("compare.{}_error", outputs.names[*i]));
                }
            }
        }
        Row {
            names,
            o0,
            l0,
            t0i,
            e0,
            c0,
            no,
            nl,
            ne,
            estimates,
            truth_of,
            nt,
        }
    }

    /// The channels (topic and column range) of `layout`; the `/scenario` ones only with
    /// a truth, `/compare` only with a twin, none empty.
    pub fn channels(
        &self,
        layout: Channels,
        truth: bool,
        twin: bool,
    ) -> Vec<(&'static str, Range<usize>)> {
        let (o0, l0, t0i, e0, ne) = (self.o0, self.l0, self.t0i, self.e0, self.ne);
        let nt = self.nt;
        let mut ranges: Vec<(&str, Range<usize>)> = match layout {
            Channels::Combined => vec![("/fmu", 0..t0i), ("/scenario", t0i..t0i + nt + ne)],
            Channels::Causality => vec![
                ("/fmu/inputs", 0..o0),
                ("/fmu/outputs", o0..l0),
                ("/fmu/locals", l0..t0i),
                ("/scenario/truth", t0i..t0i + nt),
                ("/scenario/error", e0..e0 + ne),
            ],
        };
        if !truth {
            ranges.retain(|(t, _)| !t.starts_with("/scenario"));
        }
        if twin {
            ranges.push(("/compare", self.c0..self.names.len()));
        }
        ranges.retain(|(_, r)| !r.is_empty());
        ranges
    }
}
