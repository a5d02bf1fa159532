//! The one unit table of the importers: every unit a measured file may carry, its physical
//! dimension and its conversion to the unit of the standard channels
//! ([`rigsim_physics::channels::STANDARD_CHANNELS`]).
//!
//! A unit converts as `standard = source × factor`. Names are matched without case and without
//! spaces (`KPH`, `kph`, `km/h`; `G`, `g`), so `m/s` and `M/S` are one unit. A unit that is not in
//! the table is refused by name, never guessed.

/// What a unit measures. A source unit may only feed a standard channel of the same dimension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    Time,
    Speed,
    Angle,
    AngularRate,
    Acceleration,
    Pressure,
    /// A share of a full travel: throttle.
    Fraction,
    Torque,
    Force,
    /// Engine speed.
    RotationalSpeed,
    /// Pure numbers (gear).
    Count,
    Distance,
}

impl Dimension {
    pub fn name(self) -> &'static str {
        match self {
            Dimension::Time => "time",
            Dimension::Speed => "speed",
            Dimension::Angle => "angle",
            Dimension::AngularRate => "angular rate",
            Dimension::Acceleration => "acceleration",
            Dimension::Pressure => "pressure",
            Dimension::Fraction => "fraction",
            Dimension::Torque => "torque",
            Dimension::Force => "force",
            Dimension::RotationalSpeed => "rotational speed",
            Dimension::Count => "count",
            Dimension::Distance => "distance",
        }
    }
}

/// Standard gravity [m/s²]: 1 g, the model's own constant (9.80665, ISO 80000-3).
pub const G0: f64 = rigsim_physics::model::G;
const PSI_PA: f64 = 6_894.757_293_168; // 1 lbf/in² in Pa (NIST SP 811)
const MPH_MS: f64 = 0.447_04; // 1 mile/h in m/s, exact
const LBF_N: f64 = 4.448_221_615_260_5; // 1 lbf in N, exact
const FT_M: f64 = 0.3048; // exact

/// (names, dimension, factor to the standard unit of that dimension). The standard unit of each
/// dimension is the one with factor 1 and is exactly what `STANDARD_CHANNELS` writes.
const TABLE: &[(&[&str], Dimension, f64)] = &[
    (&["s", "sec"], Dimension::Time, 1.0),
    (&["ms"], Dimension::Time, 1e-3),
    (&["km/h", "kph", "km/hr", "kmh"], Dimension::Speed, 1.0),
    (&["m/s", "mps"], Dimension::Speed, 3.6),
    (&["mph"], Dimension::Speed, MPH_MS * 3.6),
    (&["deg", "°", "degrees"], Dimension::Angle, 1.0),
    (&["rad"], Dimension::Angle, 180.0 / std::f64::consts::PI),
    (&["deg/s", "°/s", "degps"], Dimension::AngularRate, 1.0),
    (
        &["rad/s"],
        Dimension::AngularRate,
        180.0 / std::f64::consts::PI,
    ),
    (&["g"], Dimension::Acceleration, 1.0),
    (
        &["m/s^2", "m/s²", "m/s/s", "m/s2"],
        Dimension::Acceleration,
        1.0 / G0,
    ),
    (&["bar"], Dimension::Pressure, 1.0),
    (&["kpa"], Dimension::Pressure, 1e-2),
    (&["mpa"], Dimension::Pressure, 10.0),
    (&["pa"], Dimension::Pressure, 1e-5),
    (&["psi"], Dimension::Pressure, PSI_PA * 1e-5),
    (&["%"], Dimension::Fraction, 1.0),
    (&["ratio", "frac", "1"], Dimension::Fraction, 100.0),
    (&["nm", "n*m", "n.m", "n·m", "n-m"], Dimension::Torque, 1.0),
    (
        &["lbf*ft", "lbf.ft", "ft*lbf", "ft.lbf", "lbft"],
        Dimension::Torque,
        LBF_N * FT_M,
    ),
    (&["n"], Dimension::Force, 1.0),
    (&["kn"], Dimension::Force, 1e3),
    (&["lbf"], Dimension::Force, LBF_N),
    (&["rpm", "1/min", "r/min"], Dimension::RotationalSpeed, 1.0),
    (&["-", "", "gear", "#"], Dimension::Count, 1.0),
    (&["m"], Dimension::Distance, 1.0),
    (&["km"], Dimension::Distance, 1e3),
];

/// A known unit: its dimension and the factor to the standard unit of that dimension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub dimension: Dimension,
    pub factor: f64,
}

fn normalise(name: &str) -> String {
    name.chars()
        .filter(|c| !c.is_whitespace())
        .flat_map(char::to_lowercase)
        .collect()
}

/// Look a unit up by name; `None` if the table does not know it.
pub fn lookup(name: &str) -> Option<Unit> {
    let n = normalise(name);
    TABLE
        .iter()
        .find(|(names, _, _)| names.iter().any(|m| *m == n))
        .map(|&(_, dimension, factor)| Unit { dimension, factor })
}

/// Every unit name the table knows, for error messages.
pub fn known_names() -> Vec<&'static str> {
    TABLE
        .iter()
        .flat_map(|(n, _, _)| n.iter().copied())
        .filter(|n| !n.is_empty())
        .collect()
}

/// The factor that converts `source` into `target` (`target = source × factor`), or why not.
pub fn conversion(source: &str, target: &str) -> Result<f64, UnitError> {
    let s = lookup(source).ok_or_else(|| UnitError::Unknown(source.to_string()))?;
    let t = lookup(target).ok_or_else(|| UnitError::Unknown(target.to_string()))?;
    if s.dimension != t.dimension {
        return Err(UnitError::Contradicts {
            unit: source.to_string(),
            source_dimension: s.dimension.name(),
            target: target.to_string(),
            target_dimension: t.dimension.name(),
        });
    }
    Ok(s.factor / t.factor)
}

/// Why a unit cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitError {
    #[error("unknown unit '{0}'")]
    Unknown(String),
    #[error(
        "unit '{unit}' is a {source_dimension}, but the channel is a {target_dimension} [{target}]"
    )]
    Contradicts {
        unit: String,
        source_dimension: &'static str,
        target: String,
        target_dimension: &'static str,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use rigsim_physics::channels::STANDARD_CHANNELS;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn every_standard_unit_is_in_the_table_with_factor_one() {
        for (name, unit) in STANDARD_CHANNELS {
            let u = lookup(unit).unwrap_or_else(|| panic!("{name} [{unit}] not in the table"));
            assert_eq!(u.factor, 1.0, "{name} [{unit}]");
        }
    }

    /// Each factor against a value from its definition (hand calculation / NIST SP 811).
    #[test]
    fn conversions_from_their_definitions() {
        let cases: &[(&str, &str, f64, f64)] = &[
            ("m/s", "km/h", 10.0, 36.0),      // 10 m/s × 3600 s/h / 1000 m/km
            ("kph", "km/h", 123.0, 123.0),    // the same unit
            ("mph", "km/h", 100.0, 160.9344), // 1 mile = 1609.344 m
            ("rad", "deg", std::f64::consts::PI, 180.0),
            ("rad/s", "deg/s", 1.0, 57.295_779_513_082_32),
            ("G", "g", 2.5, 2.5),
            ("m/s^2", "g", 9.80665, 1.0),        // standard gravity
            ("psi", "bar", 14.503_773_773, 1.0), // 1 bar = 14.5038 psi
            ("kPa", "bar", 100.0, 1.0),
            ("ratio", "%", 0.25, 25.0),
            ("N*m", "Nm", 3.0, 3.0),
            ("lbf*ft", "Nm", 1.0, 1.355_817_948_331_4), // 4.448 N × 0.3048 m
            ("ms", "s", 1500.0, 1.5),
            ("kN", "N", 1.5, 1500.0),
        ];
        for &(from, to, x, want) in cases {
            let f = conversion(from, to).unwrap();
            assert!(
                close(x * f, want) || (x * f - want).abs() < 1e-9,
                "{from}->{to}: {}",
                x * f
            );
        }
    }

    #[test]
    fn unknown_and_contradicting_units_are_refused() {
        assert_eq!(
            conversion("furlong/fortnight", "km/h"),
            Err(UnitError::Unknown("furlong/fortnight".into()))
        );
        let e = conversion("bar", "km/h").unwrap_err().to_string();
        assert_eq!(
            e,
            "unit 'bar' is a pressure, but the channel is a speed [km/h]"
        );
    }

    #[test]
    fn names_match_without_case_or_spaces() {
        assert_eq!(lookup("KPH"), lookup("km/h"));
        assert_eq!(
            lookup(" N m ").map(|u| u.dimension),
            Some(Dimension::Torque)
        );
    }
}
