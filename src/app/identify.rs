//! `identify`: commissioning from a hammer record (time, force and each gauge's strain).
//! One gauge fits the beam (EI, its damping and c, with L, m and h measured) or an
//! experimental modal model (each mode's frequency, damping and static gain, and the
//! residual of the modes not fitted); several gauges fit the same with every gauge's factor
//! (the beam) or each gauge's static gains and residual (the modal model, the modes shared).
//! A fit that explains the strain too poorly is refused with what to try.

use super::config::Spelling;
use crate::beam;
use crate::error::{Error, Result};
use crate::identification::gauges::{BoundaryModel, GaugesFit, KnownGauges, identify_gauges};
use crate::identification::modal::{
    MAX_FIT_MODES, ModalFit, identify_modal, identify_modal_gauges,
};
use crate::identification::{DampingModel, Fit, Known, identify_damped};
use crate::io::params::ParamsFile;
use crate::model::MAX_MODES;
use crate::validate::{Bound, check_count};

/// The model `identify` fits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// The uniform clamped-free beam.
    Beam,
    /// The experimental modal model.
    Modal,
}

/// What is fitted, and what is known, as a front end received it (`None`: the steel
/// preset's value, or a start from the record).
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// Modes N of the fitted model.
    pub modes: i64,
    /// The model fitted.
    pub model: ModelKind,
    /// The beam's damping model (its value is fitted).
    pub damping_model: DampingModel,
    /// The beam's grey-box ends: given, fitted, or fitted where the record needs them.
    /// None: fitted where needed ([`BoundaryModel::AUTO`]) for several gauges, ideal for
    /// one (whose fit then stays the closed-form beam's).
    pub boundary: Option<BoundaryModel>,
    /// The modal model: starting natural frequencies \[Hz\], one per mode.
    pub start_frequency: Vec<f64>,
    /// Measured length L \[m\].
    pub length: Option<f64>,
    /// Measured mass per unit length m [kg/m].
    pub mass_per_length: Option<f64>,
    /// Measured gauge positions h \[m\], one per strain column.
    pub gauge_position: Vec<f64>,
    /// The beam: starting EI [N m^2].
    pub start_ei: Option<f64>,
    /// The beam: starting xi [N m^2 s].
    pub start_damping: Option<f64>,
    /// The beam: starting c \[m\].
    pub start_strain_per_curvature: Option<f64>,
    /// Largest normalised RMS of the strain prediction accepted as a fit.
    pub max_normalised_rms: f64,
    /// The modal model: a static moment calibration that commissions the tip moment.
    pub moment_calibration: Option<MomentCalibration>,
}

/// A static moment calibration as read: its source's name, the known static tip moments
/// T [N m] (one per row) and each gauge's strain under them \[1\].
#[derive(Clone, Debug, PartialEq)]
pub struct MomentCalibration {
    /// Where it came from.
    pub source: String,
    /// The moments [N m].
    pub moment: Vec<f64>,
    /// Each gauge's strain, one value per moment \[1\].
    pub strain: Vec<Vec<f64>>,
}

/// How the moment of a modal fit was commissioned: the calibration's fit, and the
/// grey-box beam (fitted to the same hammer record) that gives each mode's slope per
/// deflection.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MomentCommissioning {
    /// The calibration's source.
    pub calibration: String,
    /// Its fit per gauge.
    pub fit: crate::identification::calibration::CalibrationFit,
    /// Each gauge's lever arm `S_force / S_moment` \[m\]: for a cantilever, L - h.
    pub lever_arm: Vec<f64>,
    /// The beam's natural frequencies \[Hz\], against the modal model's.
    pub beam_frequency_hz: Vec<f64>,
    /// The modes' slopes per deflection [1/m] (also in the modal model).
    pub slope_per_deflection: Vec<f64>,
}

impl Default for Request {
    fn default() -> Request {
        Request {
            modes: 3,
            model: ModelKind::Beam,
            damping_model: DampingModel::Auto,
            boundary: None,
            start_frequency: Vec::new(),
            length: None,
            mass_per_length: None,
            gauge_position: Vec::new(),
            start_ei: None,
            start_damping: None,
            start_strain_per_curvature: None,
            max_normalised_rms: 0.2,
            moment_calibration: None,
        }
    }
}

/// How the grey-box ends are treated, as a front end names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundaryChoice {
    /// Each of the four where the record needs it.
    Auto,
    /// All four not given.
    Fit,
    /// A rigid clamp and a free tip.
    Ideal,
}

/// The settings of the grey-box ends, kebab-case: the clamp's stiffnesses and the tip
/// body, with their units.
pub const BOUNDARY_SETTINGS: [(&str, &str); 4] = [
    ("clamp-rotation-stiffness", "N m/rad"),
    ("clamp-translation-stiffness", "N/m"),
    ("tip-mass", "kg"),
    ("tip-inertia", "kg m^2"),
];

/// The ends `identify` fits from a front end's `boundary` choice and the given values of
/// [`BOUNDARY_SETTINGS`] (stiffnesses in their units, `inf` for rigid; each given one is
/// not fitted), or None where neither is given (the default).
pub fn boundary_model(
    choice: Option<BoundaryChoice>,
    given: [Option<f64>; 4],
    sp: Spelling,
) -> Result<Option<BoundaryModel>> {
    if choice.is_none() && given.iter().all(|g| g.is_none()) {
        return Ok(None);
    }
    let mut values = [0.0; 4];
    let mut free = [choice != Some(BoundaryChoice::Ideal); 4];
    for (i, (v, (key, unit))) in given.iter().zip(BOUNDARY_SETTINGS).enumerate() {
        let Some(v) = *v else { continue };
        free[i] = false;
        values[i] = if i < 2 {
            // A stiffness, kept as its compliance (rigid: 0).
            if v.is_nan() || v <= 0.0 {
                return Err(Error::InvalidParameter {
                    name: sp.name(key),
                    value: format!("{v} {unit}"),
                    valid: "a positive stiffness, or inf for a rigid clamp".into(),
                });
            }
            1.0 / v
        } else {
            Bound::NON_NEGATIVE.check(&sp.name(key), v, unit)?
        };
    }
    Ok(Some(BoundaryModel {
        given: crate::beam::Boundary::from_array(values),
        free,
        auto: choice.is_none_or(|b| b == BoundaryChoice::Auto),
    }))
}

/// The hammer record: its source's name (for messages and the report), the sample times
/// \[s\], the force \[N\] and one strain column \[1\] per gauge, sampled every tau \[s\].
#[derive(Clone, Debug)]
pub struct Record {
    /// Where it came from.
    pub source: String,
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// The hammer force \[N\].
    pub force: Vec<f64>,
    /// Each gauge's strain \[1\].
    pub strain: Vec<Vec<f64>>,
    /// The sampling period \[s\].
    pub tau: f64,
}

/// A fitted model.
#[derive(Clone, Debug)]
pub enum Fitted {
    /// One gauge, the beam.
    Beam(Fit),
    /// One gauge, the experimental modal model.
    Modal(ModalFit),
    /// Several gauges, the beam.
    Gauges(GaugesFit),
    /// Several gauges, the experimental modal model.
    ModalGauges(ModalFit),
}

impl Fitted {
    /// Each gauge's predicted strain \[1\] with its normalised RMS \[1\], in the
    /// gauges' order.
    pub fn predicted(&self) -> Vec<(&[f64], f64)> {
        match self {
            Fitted::Beam(f) => vec![(&f.predicted, f.normalised_rms)],
            Fitted::Modal(f) | Fitted::ModalGauges(f) => {
                std::iter::once((f.predicted.as_slice(), f.normalised_rms))
                    .chain(
                        f.further_gauges
                            .iter()
                            .map(|g| (g.predicted.as_slice(), g.normalised_rms)),
                    )
                    .collect()
            }
            Fitted::Gauges(f) => f
                .predicted
                .iter()
                .zip(&f.normalised_rms)
                .map(|(y, r)| (y.as_slice(), *r))
                .collect(),
        }
    }
}

/// What `identify` found: the record, what was known, the fit.
#[derive(Debug)]
pub struct Identified {
    /// The record.
    pub record: Record,
    /// What was known: L, m, the gauge positions and N.
    pub known: KnownGauges,
    /// The fit.
    pub fit: Fitted,
    /// The moment's commissioning (a modal fit with a moment calibration).
    pub moment: Option<MomentCommissioning>,
}

impl serde::Serialize for Identified {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.report().serialize(s)
    }
}

/// Fits `record` as `r` asks, each setting named as `sp` spells it.
pub fn identify(r: &Request, record: Record, sp: Spelling) -> Result<Identified> {
    let steel = beam::steel();
    let modes = check_count(&sp.name("modes"), r.modes, 1, MAX_MODES)?;
    let several = r.gauge_position.len() > 1;
    let length = r.length.unwrap_or(steel.beam.length);
    let mass_per_length = r.mass_per_length.unwrap_or(steel.beam.mass_per_length);
    let positions = if r.gauge_position.is_empty() {
        vec![steel.gauge_position]
    } else {
        r.gauge_position.clone()
    };
    Bound::POSITIVE.check(&sp.name("length"), length, "m")?;
    Bound::POSITIVE.check(&sp.name("mass-per-length"), mass_per_length, "kg/m")?;
    if !several {
        Bound::open(0.0, length).check(
            &sp.name("gauge-position"),
            positions[0],
            "m (the open interval (0, L))",
        )?;
    }
    let known = KnownGauges {
        length,
        mass_per_length,
        positions,
        modes,
    };
    if record.strain.len() != known.positions.len() {
        return Err(Error::Refused(format!(
            "{} gives {} gauge positions and the record {} strain columns",
            sp.name("gauge-position"),
            known.positions.len(),
            record.strain.len()
        )));
    }
    let named = |e: Error| match e {
        Error::Data { message, .. } => Error::Data {
            source: record.source.clone(),
            line: 0,
            message,
        },
        other => other,
    };
    let limit = Bound::POSITIVE.check(&sp.name("max-normalised-rms"), r.max_normalised_rms, "")?;
    let (tau, force) = (record.tau, &record.force);
    check_calibration(r, &known, sp)?;
    // One gauge with its ends asked for is the several-gauge fit's case p = 1.
    let grey_box = several || r.boundary.is_some();
    let fit = match (r.model, grey_box) {
        (ModelKind::Beam, false) => {
            if !r.start_frequency.is_empty() {
                return Err(Error::Refused(format!(
                    "{} starts the modal model; the beam takes {} (or give {})",
                    sp.name("start-frequency"),
                    sp.name("start-ei"),
                    sp.given("model", "modal")
                )));
            }
            let one = known.one();
            Fitted::Beam(fit_beam(r, &one, tau, force, &record.strain[0], limit).map_err(named)?)
        }
        (ModelKind::Modal, _) if !several => {
            refuse_boundary(r, sp)?;
            refuse_beam_starts(r, sp)?;
            check_count(&sp.name("modes"), r.modes, 1, MAX_FIT_MODES)?;
            let start = (!r.start_frequency.is_empty()).then_some(r.start_frequency.as_slice());
            let fit = identify_modal(tau, force, &record.strain[0], modes, start).map_err(named)?;
            if fit.normalised_rms > limit {
                return Err(Error::Numerical(format!(
                    "the {modes}-mode modal fit explains the strain only to a normalised RMS \
                     of {:.3} (limit {limit}), ending at f = {:?} Hz: give the resonances \
                     with {}, or fit another number of modes",
                    fit.normalised_rms,
                    fit.modes.natural_frequency_hz,
                    sp.name("start-frequency")
                )));
            }
            Fitted::Modal(fit)
        }
        (ModelKind::Beam, true) => {
            let fit = identify_gauges(
                &known,
                tau,
                force,
                &record.strain,
                r.damping_model,
                r.boundary.unwrap_or(BoundaryModel::AUTO),
            )?;
            if fit.normalised_rms.iter().any(|r| *r > limit) {
                // Which cause: the experimental modal model, free in every gauge's
                // residues, tells a structure the beam cannot follow from a gauge whose
                // signal is not strain.
                let columns: Vec<&[f64]> = record.strain.iter().map(|c| c.as_slice()).collect();
                let modal = identify_modal_gauges(tau, force, &columns, modes, None)
                    .ok()
                    .map(|m| modal_nrms(&m));
                let why = unexplained_gauges(&fit, &known.positions, limit, modal, sp);
                return Err(Error::Numerical(why));
            }
            Fitted::Gauges(fit)
        }
        (ModelKind::Modal, _) => {
            refuse_boundary(r, sp)?;
            refuse_beam_starts(r, sp)?;
            check_count(&sp.name("modes"), r.modes, 1, MAX_FIT_MODES)?;
            let start = (!r.start_frequency.is_empty()).then_some(r.start_frequency.as_slice());
            let columns: Vec<&[f64]> = record.strain.iter().map(|c| c.as_slice()).collect();
            let fit = identify_modal_gauges(tau, force, &columns, modes, start)?;
            let nrms = modal_nrms(&fit);
            if nrms.iter().any(|r| *r > limit) {
                return Err(Error::Numerical(format!(
                    "the {modes}-mode modal fit explains the gauges only to normalised RMS \
                     {nrms:.3?} (limit {limit}), ending at f = {:?} Hz: give the resonances \
                     with {}, or fit another number of modes",
                    fit.modes.natural_frequency_hz,
                    sp.name("start-frequency")
                )));
            }
            Fitted::ModalGauges(fit)
        }
    };
    let mut id = Identified {
        record,
        known,
        fit,
        moment: None,
    };
    if let Some(cal) = &r.moment_calibration {
        commission_moment(&mut id, cal, sp)?;
    }
    Ok(id)
}

/// Commissions the moment of a modal fit: each gauge's static gain from `cal`, each
/// mode's slope per deflection from the grey-box beam fitted to the same hammer record
/// (a force measures neither). Refused where the calibration bends the beam against the
/// hammer's force, or the beam does not follow the measured modes.
fn commission_moment(id: &mut Identified, cal: &MomentCalibration, sp: Spelling) -> Result<()> {
    let at = |e: Error| match e {
        Error::Refused(m) => Error::Refused(format!(
            "{}: {}: {m}",
            sp.name("moment-calibration"),
            cal.source
        )),
        other => other,
    };
    let fit = crate::identification::calibration::fit_static_moments(&cal.moment, &cal.strain)
        .map_err(at)?;
    let modal = match &mut id.fit {
        Fitted::Modal(f) | Fitted::ModalGauges(f) => &mut f.modes,
        _ => unreachable!("checked: the modal model"),
    };
    let force_gain: Vec<f64> = (0..modal.gauges())
        .map(|i| {
            let (g, d) = modal.gauge(i);
            g.iter().sum::<f64>() + d
        })
        .collect();
    let lever_arm: Vec<f64> = force_gain
        .iter()
        .zip(&fit.static_gain)
        .map(|(f, m)| f / m)
        .collect();
    check_lever_arms(&lever_arm, &force_gain, &fit.static_gain, &id.known).map_err(|m| {
        Error::Refused(format!(
            "{}: {}: {m}",
            sp.name("moment-calibration"),
            cal.source
        ))
    })?;
    let beam_fit = identify_gauges(
        &id.known,
        id.record.tau,
        &id.record.force,
        &id.record.strain,
        DampingModel::Auto,
        BoundaryModel::AUTO,
    )
    .map_err(|e| {
        Error::Refused(format!(
            "the moment's modal inputs come from the grey-box beam fitted to the hammer \
             record, and it could not be fitted ({e}); give {} and {} as measured",
            sp.name("length"),
            sp.name("mass-per-length")
        ))
    })?;
    let beam = beam_fit.beam(&id.known);
    // One mode more than measured, to tell that mode k is the beam's mode k.
    let mut modes = beam.modes(modal.modes() + 1)?;
    let beam_frequency_hz: Vec<f64> = modes
        .iter()
        .map(|(w, _)| w / (2.0 * std::f64::consts::PI))
        .collect();
    for (k, fm) in modal.natural_frequency_hz.iter().enumerate() {
        let nearest = (0..beam_frequency_hz.len())
            .min_by(|&a, &b| {
                (beam_frequency_hz[a] / fm)
                    .ln()
                    .abs()
                    .total_cmp(&(beam_frequency_hz[b] / fm).ln().abs())
            })
            .expect("modes");
        if nearest != k {
            return Err(Error::Refused(format!(
                "the moment's modal inputs come from the grey-box beam fitted to the hammer \
                 record, and the measured mode {} ({fm:.2} Hz) is nearest its mode {} \
                 ({:.2} Hz), not its mode {}: a mode is missing from the modal fit, or the \
                 structure is not a beam with ends. Give {}, or fit fewer modes ({})",
                k + 1,
                nearest + 1,
                beam_frequency_hz[nearest],
                k + 1,
                sp.name("start-frequency"),
                sp.name("modes")
            )));
        }
    }
    modes.truncate(modal.modes());
    let beam_frequency_hz = beam_frequency_hz[..modal.modes()].to_vec();
    let slope_per_deflection: Vec<f64> = modes
        .iter()
        .map(|(_, mode)| {
            let tip = mode.eval(beam.length);
            tip[1] / tip[0]
        })
        .collect();
    modal.moment = Some(crate::model::MomentModes {
        static_gain: fit.static_gain.clone(),
        static_gain_errors: fit.static_gain_errors.clone(),
        slope_per_deflection: slope_per_deflection.clone(),
    });
    modal.validate("modal")?;
    id.moment = Some(MomentCommissioning {
        calibration: cal.source.clone(),
        fit,
        lever_arm,
        beam_frequency_hz,
        slope_per_deflection,
    });
    Ok(())
}

/// Largest relative difference between a gauge's lever arm `S_force / S_moment` and the
/// geometry's L - h. The ratio is exact for a cantilever, whatever its EI, c, clamp or tip
/// body (the static curvature is `(F (L - x) + T) / EI`); the modal fit's residual moves
/// it by a few per cent, while a unit or column mistake moves it by far more.
pub const LEVER_ARM_MATCH: f64 = 0.25;

/// Checks each gauge's lever arm against L - h; where it fails, says whether the moments
/// are negated or the columns out of order (the arms match so), or neither.
fn check_lever_arms(
    lever_arm: &[f64],
    force_gain: &[f64],
    moment_gain: &[f64],
    known: &KnownGauges,
) -> std::result::Result<(), String> {
    let geometry: Vec<f64> = known.positions.iter().map(|h| known.length - h).collect();
    let p = geometry.len();
    let matches = |order: &[usize], sign: f64| {
        (0..p).all(|i| {
            (sign * force_gain[i] / moment_gain[order[i]] / geometry[i] - 1.0).abs()
                <= LEVER_ARM_MATCH
        })
    };
    let identity: Vec<usize> = (0..p).collect();
    if matches(&identity, 1.0) {
        return Ok(());
    }
    let arms = || {
        (0..p)
            .map(|i| {
                format!(
                    "gauge {}: S_force/S_moment = {:.4} m against L - h = {:.4} m",
                    i + 1,
                    lever_arm[i],
                    geometry[i]
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    if matches(&identity, -1.0) {
        return Err(format!(
            "its moments bend the beam against the hammer's force ({}). A positive moment \
             turns the tip as a positive force does: negate the moment column",
            arms()
        ));
    }
    for order in permutations(p) {
        for sign in [1.0, -1.0] {
            if order != identity && matches(&order, sign) {
                let columns: Vec<String> =
                    order.iter().map(|k| format!("strain_{}", k + 1)).collect();
                return Err(format!(
                    "the gauges' lever arms ({}) match the geometry with the columns in the \
                     order {}{}: the columns are not in the hammer record's gauge order",
                    arms(),
                    columns.join(","),
                    if sign < 0.0 {
                        " and the moments negated"
                    } else {
                        ""
                    }
                ));
            }
        }
    }
    Err(format!(
        "the static gains do not fit the geometry ({}), which a cantilever's static strain \
         gives exactly: check the moment column's unit (N m unless its header says N mm or \
         kN m), that the moments act at the tip, and that the gauge positions are right",
        arms()
    ))
}

/// Every order of 0..p.
fn permutations(p: usize) -> Vec<Vec<usize>> {
    if p == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for rest in permutations(p - 1) {
        for at in 0..=rest.len() {
            let mut order = rest.clone();
            order.insert(at, p - 1);
            out.push(order);
        }
    }
    out
}

/// A moment calibration is the modal model's, with one strain column per gauge.
fn check_calibration(r: &Request, known: &KnownGauges, sp: Spelling) -> Result<()> {
    let Some(cal) = &r.moment_calibration else {
        return Ok(());
    };
    if r.model != ModelKind::Modal {
        return Err(Error::Refused(format!(
            "{} commissions the moment of the modal model ({}); the beam's moment inputs \
             follow from the fitted beam",
            sp.name("moment-calibration"),
            sp.given("model", "modal")
        )));
    }
    if cal.strain.len() != known.positions.len() {
        return Err(Error::Refused(format!(
            "{}: {} holds {} strain column(s) and {} gives {} gauge(s); calibrate every \
             gauge, in the hammer record's order",
            sp.name("moment-calibration"),
            cal.source,
            cal.strain.len(),
            sp.name("gauge-position"),
            known.positions.len()
        )));
    }
    Ok(())
}

/// The experimental modal model has no clamp or tip body: its modes are measured.
fn refuse_boundary(r: &Request, sp: Spelling) -> Result<()> {
    if r.boundary.is_some() {
        return Err(Error::Refused(format!(
            "{} and the given ends are the beam's; the modal model measures each mode \
             instead (use {} for them)",
            sp.name("boundary"),
            sp.given("model", "beam")
        )));
    }
    Ok(())
}

/// Why a several-gauge beam fit that leaves a gauge unexplained (normalised RMS above
/// `limit`) is refused, with the likely cause. `modal` is each gauge's normalised RMS
/// under the experimental modal model, whose residues are free per gauge: where it
/// explains a gauge the beam does not, the gauge is sound and the beam is what does not
/// fit (a clamp that is not rigid or a tip body change the mode shapes and frequencies,
/// or the gauge is not at its declared h); where it does not either, the gauge's signal
/// is not the structure's strain.
fn unexplained_gauges(
    fit: &GaugesFit,
    positions: &[f64],
    limit: f64,
    modal: Option<Vec<f64>>,
    sp: Spelling,
) -> String {
    let nrms = &fit.normalised_rms;
    let off: Vec<usize> = (0..nrms.len()).filter(|&k| nrms[k] > limit).collect();
    let list = |ks: &[usize], r: &[f64]| {
        ks.iter()
            .map(|&k| format!("gauge {} (h = {} m) {:.3}", k + 1, positions[k], r[k]))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let all: Vec<usize> = (0..nrms.len()).collect();
    let mut why = format!(
        "the beam fit leaves {} unexplained: normalised RMS {} (limit {limit}).",
        if off.len() == 1 {
            format!("gauge {}", off[0] + 1)
        } else {
            format!(
                "gauges {}",
                off.iter()
                    .map(|k| (k + 1).to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        },
        list(&all, nrms)
    );
    let sound: Vec<usize> = match &modal {
        Some(m) => off.iter().copied().filter(|&k| m[k] <= limit).collect(),
        None => Vec::new(),
    };
    let bad: Vec<usize> = off.iter().copied().filter(|k| !sound.contains(k)).collect();
    if let Some(m) = &modal {
        if !sound.is_empty() {
            why += &format!(
                " The experimental modal model explains {} ({}): {} sound, and the beam is \
                 what does not fit there. Likely a structure that is not an ideal cantilever \
                 (a clamp that is not rigid, a tip body: they change the mode shapes and \
                 frequencies), or a gauge not at its declared h ({}); {} fits the modes as \
                 measured.",
                if sound.len() == 1 { "it" } else { "them" },
                list(&sound, m),
                if sound.len() == 1 {
                    "the gauge is"
                } else {
                    "the gauges are"
                },
                sp.name("gauge-position"),
                sp.given("model", "modal")
            );
        }
        if !bad.is_empty() {
            why += &format!(
                " Not even the experimental modal model explains {} ({}): the signal is \
                 not the structure's strain. Likely the gauge itself (loose, debonded, \
                 another channel, a broken bridge).",
                if bad.len() == 1 { "it" } else { "them" },
                list(&bad, m)
            );
        }
    } else {
        why += &format!(
            " Likely its position ({}), a structure that is not an ideal cantilever (a clamp \
             that is not rigid, a tip body: {} fits the modes as measured), or the gauge \
             itself.",
            sp.name("gauge-position"),
            sp.given("model", "modal")
        );
    }
    for &k in &off {
        if fit.strain_per_curvature[k] < 0.0 {
            why += &format!(
                " Gauge {}'s c came out negative: a gauge on the other face reads so, and so \
                 does one wired reversed.",
                k + 1
            );
        }
    }
    why
}

/// Each gauge's normalised RMS of a several-gauge modal fit.
pub fn modal_nrms(fit: &ModalFit) -> Vec<f64> {
    std::iter::once(fit.normalised_rms)
        .chain(fit.further_gauges.iter().map(|g| g.normalised_rms))
        .collect()
}

/// Each gauge's static-gain standard errors of a several-gauge modal fit.
pub fn modal_gain_errors(fit: &ModalFit) -> Vec<&[f64]> {
    std::iter::once(fit.static_gain_errors.as_slice())
        .chain(
            fit.further_gauges
                .iter()
                .map(|g| g.static_gain_errors.as_slice()),
        )
        .collect()
}

/// The beam fit of [`identify`], refused above the normalised RMS `limit`.
fn fit_beam(
    r: &Request,
    known: &Known,
    tau: f64,
    force: &[f64],
    strain: &[f64],
    limit: f64,
) -> Result<Fit> {
    let start = match (r.start_ei, r.start_damping, r.start_strain_per_curvature) {
        (None, None, None) => None,
        (ei, damping, c) => Some(crate::identification::complete_start(
            known, tau, force, strain, ei, damping, c,
        )?),
    };
    let fit = identify_damped(known, tau, force, strain, start, r.damping_model)?;
    if fit.normalised_rms > limit {
        let p = fit.parameters;
        return Err(Error::Numerical(format!(
            "the fit did not converge to the beam: it ended at EI = {:.4e} N m^2, xi = {:.3e} \
             N m^2 s, c = {:.3e} m with a normalised RMS of {:.3} (limit {limit}), so the \
             {}-mode model explains only {:.0} % of the strain. A start off by a mode does \
             this: omit the --start-* flags or start nearer the beam's values; check L, m \
             and h. A beam that is not ideal (a compliant clamp, an added mass) needs \
             --model modal",
            p.ei,
            p.damping,
            p.strain_per_curvature,
            fit.normalised_rms,
            known.modes,
            100.0 * (1.0 - fit.normalised_rms * fit.normalised_rms).max(0.0)
        )));
    }
    Ok(fit)
}

/// The beam model's start settings, refused for the modal model.
fn refuse_beam_starts(r: &Request, sp: Spelling) -> Result<()> {
    let beam_starts = [
        ("start-ei", r.start_ei.is_some()),
        ("start-damping", r.start_damping.is_some()),
        (
            "start-strain-per-curvature",
            r.start_strain_per_curvature.is_some(),
        ),
    ];
    match beam_starts.iter().find(|(_, given)| *given) {
        Some((key, _)) => Err(Error::Refused(format!(
            "{} starts the beam model; the modal model takes {} (or give {})",
            sp.name(key),
            sp.name("start-frequency"),
            sp.given("model", "beam")
        ))),
        None => Ok(()),
    }
}

impl Identified {
    /// The report (also the parameter file's provenance), as `--json` prints it.
    pub fn report(&self) -> serde_json::Value {
        let mut json = self.fit_report();
        if let (Some(m), Some(o)) = (&self.moment, json.as_object_mut()) {
            o.insert(
                "moment_commissioning".into(),
                serde_json::to_value(m).expect("JSON of finite values"),
            );
        }
        json
    }

    fn fit_report(&self) -> serde_json::Value {
        let (record, known) = (&self.record, &self.known);
        let (source, tau) = (&record.source, record.tau);
        match &self.fit {
            Fitted::Beam(f) => self.one_report(serde_json::json!({
                "model": "beam",
                "damping_model": f.damping_model,
                "estimates": f.parameters,
                "standard_errors": f.standard_errors,
                "damping_ratio": f.damping_ratio,
                "damping_ratio_errors": f.damping_ratio_errors,
                "correlation": f.correlation,
                "start": f.start,
                "damping_ratio_mode1": f.damping().ratio(&f.beam(&known.one()), 1),
                "natural_frequencies_hz": (1..=known.modes)
                    .map(|k| f.beam(&known.one()).natural_frequency(k) / (2.0 * std::f64::consts::PI))
                    .collect::<Vec<_>>(),
                "normalised_rms": f.normalised_rms,
                "residual_rms": f.residual_rms,
                "strain_offset": f.strain_offset,
                "strain_drift_per_s": f.strain_drift,
                "iterations": f.iterations,
            })),
            Fitted::Modal(f) => self.one_report(serde_json::json!({
                "model": "modal",
                "modal": f.modes,
                "standard_errors": {
                    "natural_frequency_hz": f.frequency_errors_hz,
                    "damping_ratio": f.damping_ratio_errors,
                    "static_gain": f.static_gain_errors,
                },
                "start_frequencies_hz": f.start_frequencies_hz,
                "normalised_rms": f.normalised_rms,
                "residual_rms": f.residual_rms,
                "strain_offset": f.strain_offset,
                "strain_drift_per_s": f.strain_drift,
                "iterations": f.iterations,
            })),
            Fitted::Gauges(fit) => serde_json::json!({
                "input": source,
                "samples": record.force.len(),
                "tau": tau,
                "known": known,
                "model": "beam",
                "fit": fit,
            }),
            Fitted::ModalGauges(fit) => serde_json::json!({
                "input": source,
                "samples": record.force.len(),
                "tau": tau,
                "known": known,
                "model": "modal",
                "modal": fit.modes,
                "standard_errors": {
                    "natural_frequency_hz": fit.frequency_errors_hz,
                    "damping_ratio": fit.damping_ratio_errors,
                    "static_gain": modal_gain_errors(fit),
                },
                "start_frequencies_hz": fit.start_frequencies_hz,
                "normalised_rms": modal_nrms(fit),
                "iterations": fit.iterations,
                "gauges": std::iter::once(serde_json::json!({
                    "residual_rms": fit.residual_rms,
                    "strain_offset": fit.strain_offset,
                    "strain_drift_per_s": fit.strain_drift,
                }))
                .chain(fit.further_gauges.iter().map(|g| serde_json::json!({
                    "residual_rms": g.residual_rms,
                    "strain_offset": g.strain_offset,
                    "strain_drift_per_s": g.strain_drift,
                })))
                .collect::<Vec<_>>(),
            }),
        }
    }

    /// One gauge's report: the record and what was known, then the fit's entries.
    fn one_report(&self, fit: serde_json::Value) -> serde_json::Value {
        let mut json = serde_json::json!({
            "input": self.record.source,
            "samples": self.record.strain[0].len(),
            "tau": self.record.tau,
            "known": self.known.one(),
        });
        if let (Some(o), serde_json::Value::Object(m)) = (json.as_object_mut(), fit) {
            o.extend(m);
        }
        json
    }

    /// The parameter file for `--params` of invert, simulate, design and run, with the
    /// report as its provenance. A modal fit's beam fields hold its uniform-beam
    /// equivalent (EI from mode 1 taken as the beam's, xi from its ratio, c from the full
    /// static gain), for the record and for tools that read only the beam.
    pub fn params_file(&self) -> ParamsFile {
        let json = self.report();
        let known = &self.known;
        let h = known.positions[0];
        match &self.fit {
            Fitted::Beam(f) => {
                let mut file = ParamsFile::new(
                    f.beam(&known.one()),
                    h,
                    f.parameters.strain_per_curvature,
                    Some(json),
                );
                file.covariance = Some(f.covariance.clone());
                match &f.damping_ratio {
                    Some(z) => file.with_damping_ratios(z),
                    None => file,
                }
            }
            Fitted::Modal(f) => ParamsFile {
                // One gauge's file names no gauge list (gauge 1 is its h and c).
                gauges: None,
                ..modal_params_file(known, &f.modes, json)
            },
            Fitted::ModalGauges(f) => modal_params_file(known, &f.modes, json),
            Fitted::Gauges(fit) => {
                let mut file = ParamsFile::new(
                    fit.beam(known),
                    h,
                    fit.strain_per_curvature[0].abs(),
                    Some(json),
                );
                if let Some(z) = &fit.damping_ratio {
                    file = file.with_damping_ratios(z);
                }
                file.covariance = Some(fit.covariance.clone());
                file.with_gauges(
                    known
                        .positions
                        .iter()
                        .zip(&fit.strain_per_curvature)
                        .map(|(h, c)| crate::model::multi::Gauge {
                            position: *h,
                            strain_per_curvature: *c,
                        })
                        .collect(),
                )
            }
        }
    }
}

/// The parameter file of a modal fit of several gauges: the modes, every gauge at its
/// position with the uniform-beam equivalent of its full static gain (as for one gauge),
/// and every gauge's modes (and the moment's, where commissioned) under the FMU's names.
fn modal_params_file(
    known: &crate::identification::gauges::KnownGauges,
    modal: &crate::model::ExperimentalModes,
    json: serde_json::Value,
) -> ParamsFile {
    let (l, m) = (known.length, known.mass_per_length);
    let w1 = 2.0 * std::f64::consts::PI * modal.natural_frequency_hz[0];
    let b1 = beam::beta_l(1) / l;
    let ei = m * (w1 / (b1 * b1)).powi(2);
    let equivalent = beam::Beam {
        length: l,
        ei,
        mass_per_length: m,
        damping: modal.damping_ratio[0] * ei / w1,
        boundary: Default::default(),
    };
    let c = |i: usize| {
        let (g, d) = modal.gauge(i);
        (g.iter().sum::<f64>() + d) * ei / (l - known.positions[i])
    };
    ParamsFile::new(equivalent, known.positions[0], c(0).abs(), Some(json))
        .with_modal(modal.clone())
        .with_gauges(
            known
                .positions
                .iter()
                .enumerate()
                .map(|(i, h)| crate::model::multi::Gauge {
                    position: *h,
                    strain_per_curvature: c(i),
                })
                .collect(),
        )
}
