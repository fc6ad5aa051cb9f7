//! The parameter file of `dynfts identify --write-params`, read by `--params` of
//! invert, simulate and design, and by `run`, which maps it onto the FMU's parameters.

use dynfts_core::beam::Beam;
use dynfts_core::error::{Error, Result};
use dynfts_core::identification::ParameterCovariance;
use dynfts_core::model::multi::Gauge;
use dynfts_core::model::{Damping, ExperimentalModes};
use dynfts_core::validate::Bound;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Entries of the FMU's parameter arrays (damping.ratio\[k\], modal.*\[k\]).
pub const FMU_ARRAY_LEN: usize = 12;

/// Format tag of the file.
pub const FORMAT: &str = "dynfts-params/1";

/// Beam and gauge parameters, in SI units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamsFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// L \[m\], EI [N m^2], m [kg/m], xi [N m^2 s].
    pub beam: Beam,
    /// Gauge position h \[m\].
    pub gauge_position: f64,
    /// Gauge distance from the neutral axis c \[m\].
    pub strain_per_curvature: f64,
    /// Modal damping ratios \[1\], one per mode, replacing the beam's xi when present.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<Vec<f64>>,
    /// An experimental modal model, replacing the beam for every estimator when present
    /// (the beam and gauge fields then hold what was measured, for the record).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modal: Option<ExperimentalModes>,
    /// Every gauge (position, factor), when the file describes several.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gauges: Option<Vec<Gauge>>,
    /// The same values under the FMU's variable names (what `dynfts run` sets).
    pub fmu: BTreeMap<String, f64>,
    /// The covariance of the fitted values (`identify`'s), which `invert` propagates to
    /// `force_std` and `moment_std`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance: Option<ParameterCovariance>,
    /// How the values were obtained (free-form; `identify` writes its fit here).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<serde_json::Value>,
}

impl ParamsFile {
    /// A file for these values.
    pub fn new(beam: Beam, h: f64, c: f64, provenance: Option<serde_json::Value>) -> ParamsFile {
        let mut fmu: BTreeMap<String, f64> = [
            ("beam.length", beam.length),
            ("beam.EI", beam.ei),
            ("beam.massPerLength", beam.mass_per_length),
            ("beam.damping", beam.damping),
            ("gauge.position", h),
            ("gauge.strainPerCurvature", c),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        // The grey-box ends only where there are any: an ideal beam's file is as it was.
        if !beam.boundary.is_ideal() {
            for (name, v) in FMU_BOUNDARY_NAMES.iter().zip(beam.boundary.to_array()) {
                fmu.insert(name.to_string(), v);
            }
        }
        ParamsFile {
            format: FORMAT.into(),
            beam,
            gauge_position: h,
            strain_per_curvature: c,
            damping_ratio: None,
            modal: None,
            gauges: None,
            covariance: None,
            fmu,
            provenance,
        }
    }

    /// The file with per-mode damping ratios, also under the FMU's names (its 12
    /// entries, the modes beyond the list at its last ratio, as the CLI takes them).
    pub fn with_damping_ratios(mut self, ratios: &[f64]) -> ParamsFile {
        self.damping_ratio = Some(ratios.to_vec());
        self.fmu.insert("damping.model".into(), 1.0);
        let last = ratios.last().copied().unwrap_or(0.0);
        for k in 0..FMU_ARRAY_LEN {
            let z = ratios.get(k).copied().unwrap_or(last);
            self.fmu.insert(format!("damping.ratio[{}]", k + 1), z);
        }
        self
    }

    /// The file with an experimental modal model, also under the FMU's names.
    pub fn with_modal(mut self, modal: ExperimentalModes) -> ParamsFile {
        self.fmu.insert("model.kind".into(), 1.0);
        self.fmu.insert("modes".into(), modal.modes() as f64);
        for k in 0..modal.modes() {
            self.fmu.insert(
                format!("modal.frequency[{}]", k + 1),
                modal.natural_frequency_hz[k],
            );
            self.fmu.insert(
                format!("modal.dampingRatio[{}]", k + 1),
                modal.damping_ratio[k],
            );
            self.fmu
                .insert(format!("modal.staticGain[{}]", k + 1), modal.static_gain[k]);
        }
        self.fmu
            .insert("modal.staticResidual".into(), modal.static_residual);
        // Gauges 2..p (gaugeK.modal.*) and the moment, where the model has them.
        for (i, g) in modal.further_gauges.iter().enumerate() {
            let gauge = format!("gauge{}.modal", i + 2);
            for (k, v) in g.static_gain.iter().enumerate() {
                self.fmu
                    .insert(format!("{gauge}.staticGain[{}]", k + 1), *v);
            }
            self.fmu
                .insert(format!("{gauge}.staticResidual"), g.static_residual);
        }
        if let Some(moment) = &modal.moment {
            for (i, v) in moment.static_gain.iter().enumerate() {
                let name = match i {
                    0 => "modal.momentStaticGain".to_string(),
                    _ => format!("gauge{}.modal.momentStaticGain", i + 1),
                };
                self.fmu.insert(name, *v);
            }
            for (k, v) in moment.slope_per_deflection.iter().enumerate() {
                self.fmu
                    .insert(format!("modal.slopePerDeflection[{}]", k + 1), *v);
            }
        }
        self.modal = Some(modal);
        self
    }

    /// The file with its gauges' list; with several gauges also under the FMU's names
    /// (`gauges`, `gaugeK.position`, `gaugeK.strainPerCurvature`; gauge 1 is the file's h
    /// and c), so that `dynfts run --params` sets them.
    pub fn with_gauges(mut self, gauges: Vec<Gauge>) -> ParamsFile {
        if gauges.len() >= 2 {
            self.fmu.insert("gauges".into(), gauges.len() as f64);
            for (i, g) in gauges.iter().enumerate().skip(1) {
                let k = i + 1;
                self.fmu.insert(format!("gauge{k}.position"), g.position);
                self.fmu.insert(
                    format!("gauge{k}.strainPerCurvature"),
                    g.strain_per_curvature,
                );
            }
        }
        self.gauges = Some(gauges);
        self
    }

    /// `--set` entries for the FMU, in a stable order.
    pub fn fmu_settings(&self) -> Vec<String> {
        self.fmu.iter().map(|(k, v)| format!("{k}={v:?}")).collect()
    }
}

/// The DynamicForceSensor FMU's names of the grey-box ends, in
/// [`dynfts_core::beam::Boundary`]'s field order.
pub const FMU_BOUNDARY_NAMES: [&str; 4] = [
    "beam.clampRotationCompliance",
    "beam.clampTranslationCompliance",
    "beam.tipMass",
    "beam.tipInertia",
];

/// Reads and checks a parameter file; every problem names the file and the field.
pub fn read(path: &Path) -> Result<ParamsFile> {
    let name = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| Error::Io(format!("{name}: {e}")))?;
    if meta.len() > MAX_BYTES {
        return Err(Error::Data {
            source: name,
            line: 0,
            message: format!(
                "holds {} bytes; a parameter file is a few kilobytes (at most {} MiB)",
                meta.len(),
                MAX_BYTES >> 20
            ),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io(format!("{name}: {e}")))?;
    parse(&name, &text)
}

/// Largest parameter file read \[bytes\].
pub const MAX_BYTES: u64 = 16 << 20;

/// Parses and checks a parameter file's text; `name` names it in errors.
pub fn parse(name: &str, text: &str) -> Result<ParamsFile> {
    let name = name.to_string();
    let f: ParamsFile = serde_json::from_str(text).map_err(|e| Error::Data {
        source: name.clone(),
        line: e.line(),
        message: format!("not a dynfts parameter file: {e}"),
    })?;
    if f.format != FORMAT {
        return Err(Error::Data {
            source: name,
            line: 0,
            message: format!("format is '{}', this dynfts reads '{FORMAT}'", f.format),
        });
    }
    let field = |k: &str| format!("{name}: {k}");
    f.beam.validate_named([
        &field("beam.length"),
        &field("beam.ei"),
        &field("beam.mass_per_length"),
        &field("beam.damping"),
    ])?;
    Bound::open(0.0, f.beam.length).check(&field("gauge_position"), f.gauge_position, "m")?;
    Bound::POSITIVE.check(&field("strain_per_curvature"), f.strain_per_curvature, "m")?;
    if let Some(z) = &f.damping_ratio {
        Damping::Ratios(z.clone()).validate(&field("damping_ratio"))?;
    }
    if let Some(m) = &f.modal {
        m.validate(&field("modal"))?;
    }
    if let Some(c) = &f.covariance {
        c.check().map_err(|why| Error::Data {
            source: name.clone(),
            line: 0,
            message: format!("covariance: {why}"),
        })?;
    }
    Ok(f)
}

/// Writes a parameter file atomically.
pub fn write(path: &Path, f: &ParamsFile) -> Result<()> {
    let text = serde_json::to_string_pretty(f).expect("JSON of finite values");
    super::record::write_atomically(path, |w| {
        std::io::Write::write_all(w, (text + "\n").as_bytes())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file_with(covariance: serde_json::Value) -> String {
        let mut v = serde_json::to_value(ParamsFile::new(
            dynfts_core::beam::steel().beam,
            0.05,
            1e-3,
            None,
        ))
        .unwrap();
        v["covariance"] = covariance;
        v.to_string()
    }

    #[test]
    fn a_grey_box_beam_round_trips_and_carries_its_ends_to_the_fmu() {
        let beam = Beam {
            boundary: dynfts_core::beam::Boundary::from_stiffness(800.0, 1.7e6, 0.002, 0.0),
            ..dynfts_core::beam::steel().beam
        };
        let f = ParamsFile::new(beam, 0.05, 1e-3, None);
        let back = parse("p.json", &serde_json::to_string(&f).unwrap()).unwrap();
        assert_eq!(back.beam, beam);
        assert_eq!(back.fmu["beam.clampRotationCompliance"], 1.0 / 800.0);
        assert_eq!(back.fmu["beam.tipMass"], 0.002);
        // The ideal beam's file is as it was: no boundary field and no FMU end.
        let ideal = ParamsFile::new(dynfts_core::beam::steel().beam, 0.05, 1e-3, None);
        let text = serde_json::to_string(&ideal).unwrap();
        assert!(
            !text.contains("boundary") && !text.contains("clamp"),
            "{text}"
        );
    }

    #[test]
    fn a_covariance_is_read_back_and_a_malformed_one_is_refused_by_name() {
        let good =
            serde_json::json!({"names": ["EI", "c[1]"], "matrix": [[4e-4, 1e-9], [1e-9, 1e-12]]});
        let f = parse("p.json", &file_with(good)).unwrap();
        let c = f.covariance.unwrap();
        assert_eq!(c.names, ["EI", "c[1]"]);
        assert_eq!(c.directions().len(), 2);
        for (bad, says) in [
            (
                serde_json::json!({"names": ["EI"], "matrix": [[1.0, 0.0]]}),
                "1 x 1",
            ),
            (
                serde_json::json!({"names": ["EI"], "matrix": [[-1.0]]}),
                "variance of EI is -1",
            ),
            (
                serde_json::json!({"names": ["EI", "c[1]"], "matrix": [[1.0, 0.5], [0.2, 1.0]]}),
                "symmetric",
            ),
        ] {
            let e = parse("p.json", &file_with(bad)).unwrap_err().to_string();
            assert!(
                e.contains("p.json") && e.contains("covariance") && e.contains(says),
                "{e}"
            );
        }
    }
}
