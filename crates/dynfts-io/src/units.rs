//! The units a record's header may give its columns, and the exact factor to SI.
//!
//! A column's quantity follows from its name (`strain`, `strain_2`, `gauge2.strain`,
//! `force`, `moment`), and its unit from the header (`strain [µε]`, `force (kN)`). A unit
//! that does not belong to the quantity is refused by name, so a micro-strain column is
//! never read as plain strain. Columns of other quantities keep their values.

/// How a column's values become SI: divided or multiplied by a power of ten. Dividing by
/// 10^6 (exact in binary) rounds once, where multiplying by 1e-6 (inexact) would twice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// Already SI.
    One,
    /// Divide by this (an exact power of ten).
    Divide(f64),
    /// Multiply by this (an exact power of ten).
    Multiply(f64),
}

impl Scale {
    /// `v` in SI units.
    #[inline]
    pub fn apply(self, v: f64) -> f64 {
        match self {
            Scale::One => v,
            Scale::Divide(d) => v / d,
            Scale::Multiply(m) => v * m,
        }
    }
}

/// A quantity that a column's name identifies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Strain \[1\] (m/m).
    Strain,
    /// Force \[N\].
    Force,
    /// Moment [N m].
    Moment,
}

impl Quantity {
    /// The quantity of a column named `name`: `strain`, `strain_2`, `strain[2]`,
    /// `gauge2.strain`, `force`, `force_quasi_static`, `moment`... (any case).
    pub fn of_column(name: &str) -> Option<Quantity> {
        let lower = name.to_ascii_lowercase();
        let last = lower.rsplit('.').next().unwrap_or(&lower);
        [
            ("strain", Quantity::Strain),
            ("force", Quantity::Force),
            ("moment", Quantity::Moment),
        ]
        .into_iter()
        .find(|(stem, _)| {
            last.strip_prefix(stem)
                .is_some_and(|rest| rest.is_empty() || rest.starts_with(['_', '[']))
        })
        .map(|(_, q)| q)
    }

    /// The units accepted, as written in a header, with their factor to SI.
    pub fn units(self) -> &'static [(&'static str, Scale)] {
        use Scale::*;
        match self {
            Quantity::Strain => &[
                ("1", One),
                ("-", One),
                ("m/m", One),
                ("ε", One),
                ("µε", Divide(1e6)),
                ("με", Divide(1e6)),
                ("ue", Divide(1e6)),
                ("um/m", Divide(1e6)),
                ("µm/m", Divide(1e6)),
                ("μm/m", Divide(1e6)),
                ("microstrain", Divide(1e6)),
                ("ppm", Divide(1e6)),
                ("mm/m", Divide(1e3)),
                ("‰", Divide(1e3)),
                ("%", Divide(1e2)),
            ],
            Quantity::Force => &[("N", One), ("mN", Divide(1e3)), ("kN", Multiply(1e3))],
            Quantity::Moment => &[
                ("N m", One),
                ("N·m", One),
                ("N*m", One),
                ("N.m", One),
                ("Nm", One),
                ("N mm", Divide(1e3)),
                ("N·mm", Divide(1e3)),
                ("N*mm", Divide(1e3)),
                ("N.mm", Divide(1e3)),
                ("Nmm", Divide(1e3)),
                ("kN m", Multiply(1e3)),
                ("kN·m", Multiply(1e3)),
                ("kNm", Multiply(1e3)),
            ],
        }
    }

    /// The quantity's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Strain => "strain",
            Quantity::Force => "force",
            Quantity::Moment => "moment",
        }
    }

    /// The units to name in a refusal: the common spellings, not every variant.
    fn listed(self) -> &'static str {
        match self {
            Quantity::Strain => "1 (or m/m), µε (ue, um/m, ppm), mm/m or %",
            Quantity::Force => "N, mN or kN",
            Quantity::Moment => "N m (Nm), N mm or kN m",
        }
    }
}

/// The factor that takes column `name` with header unit `unit` to SI. Columns of no
/// known quantity keep their values whatever their unit; a known quantity's unknown unit
/// is refused with the units it accepts.
///
/// ```
/// use dynfts_io::units::{Scale, column_scale};
/// let s = column_scale("strain", Some("µε")).unwrap();
/// assert_eq!(s, Scale::Divide(1e6));
/// assert_eq!(s.apply(250.0), 250e-6);
/// assert_eq!(column_scale("force", Some("kN")).unwrap().apply(1.5), 1500.0);
/// assert_eq!(column_scale("strain", None).unwrap(), Scale::One);
/// assert!(column_scale("strain", Some("mV/V")).unwrap_err().contains("'mV/V'"));
/// ```
pub fn column_scale(name: &str, unit: Option<&str>) -> Result<Scale, String> {
    let (Some(q), Some(unit)) = (Quantity::of_column(name), unit) else {
        return Ok(Scale::One);
    };
    // Spaces inside a unit are spelling ("N  m", "µ ε"), not meaning; a lone space is kept
    // between N and m, where it separates factors.
    let spelt: String = unit.split_whitespace().collect::<Vec<_>>().join(" ");
    let compact: String = spelt.chars().filter(|c| !c.is_whitespace()).collect();
    q.units()
        .iter()
        .find(|(u, _)| *u == spelt || u.replace(' ', "") == compact)
        .map(|(_, s)| *s)
        .ok_or_else(|| {
            format!(
                "column '{}': the {} unit '{}' is not understood; give it in {} (SI is used \
                 when the header gives no unit)",
                crate::excerpt::excerpt(name),
                q.name(),
                crate::excerpt::excerpt(unit),
                q.listed()
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantities_follow_the_names() {
        for (name, q) in [
            ("strain", Some(Quantity::Strain)),
            ("Strain_2", Some(Quantity::Strain)),
            ("strain[3]", Some(Quantity::Strain)),
            ("gauge2.strain", Some(Quantity::Strain)),
            ("force", Some(Quantity::Force)),
            ("force_quasi_static", Some(Quantity::Force)),
            ("moment", Some(Quantity::Moment)),
            ("forcefield", None),
            ("u", None),
        ] {
            assert_eq!(Quantity::of_column(name), q, "{name}");
        }
    }

    #[test]
    fn micro_strain_divides_by_a_million_and_rounds_once() {
        let s = column_scale("strain", Some("µε")).unwrap();
        // 123.456 µε is the double nearest 123.456e-6 only when rounded once.
        assert_eq!(s.apply(123.456), 123.456 / 1e6);
        assert_eq!(column_scale("strain", Some(" um/m ")).unwrap(), s);
        assert_eq!(
            column_scale("strain", Some("%")).unwrap(),
            Scale::Divide(100.0)
        );
        assert_eq!(
            column_scale("moment", Some("N  mm")).unwrap(),
            Scale::Divide(1e3)
        );
        assert_eq!(
            column_scale("force", Some("kN")).unwrap(),
            Scale::Multiply(1e3)
        );
        assert_eq!(column_scale("u", Some("V")).unwrap(), Scale::One);
    }

    #[test]
    fn a_unit_of_the_wrong_kind_is_refused_by_name() {
        let e = column_scale("strain", Some("mV/V")).unwrap_err();
        assert!(e.contains("'mV/V'") && e.contains("µε"), "{e}");
        let e = column_scale("force", Some("lbf")).unwrap_err();
        assert!(e.contains("'lbf'") && e.contains("kN"), "{e}");
        let e = column_scale("force", Some("N m")).unwrap_err();
        assert!(e.contains("force unit 'N m'"), "{e}");
    }
}
