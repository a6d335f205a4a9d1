//! Unit-aware parsing of values people type on the command line.
//!
//! `120mm`, `4.75 in`, `4.5kg`, `12oz`, `1400m`, `4600ft`: a number, optional space, optional unit.
//! Everything is converted to SI at this edge; a bare number is taken in the SI unit of the
//! quantity (m, kg) unless the flag documents otherwise. The error text names the accepted units
//! so clap can show it as "invalid value '...' for '--mass <MASS>': ...".

/// One inch, m (international yard and pound, 1959).
pub const INCH_M: f64 = 0.0254;
/// One foot, m.
pub const FOOT_M: f64 = 0.3048;
/// One pound, kg.
pub const POUND_KG: f64 = 0.453_592_37;
/// One ounce (1/16 lb), kg.
pub const OUNCE_KG: f64 = 0.028_349_523_125;
/// 0 °C, K.
pub const CELSIUS_ZERO_K: f64 = 273.15;

/// A unit: its spellings and the factor to the SI unit.
struct Unit {
    names: &'static [&'static str],
    to_si: f64,
}

const LENGTH_UNITS: &[Unit] = &[
    Unit {
        names: &["mm"],
        to_si: 1e-3,
    },
    Unit {
        names: &["cm"],
        to_si: 1e-2,
    },
    Unit {
        names: &["m"],
        to_si: 1.0,
    },
    Unit {
        names: &["km"],
        to_si: 1e3,
    },
    Unit {
        names: &["in", "inch", "inches", "\""],
        to_si: INCH_M,
    },
    Unit {
        names: &["ft", "feet", "foot", "'"],
        to_si: FOOT_M,
    },
];

const MASS_UNITS: &[Unit] = &[
    Unit {
        names: &["g"],
        to_si: 1e-3,
    },
    Unit {
        names: &["kg"],
        to_si: 1.0,
    },
    Unit {
        names: &["oz"],
        to_si: OUNCE_KG,
    },
    Unit {
        names: &["lb", "lbs"],
        to_si: POUND_KG,
    },
];

/// Splits `"4.5 kg"` into `(4.5, "kg")`; the unit part is lower-cased and may be empty.
fn split_number(input: &str) -> Result<(f64, String), String> {
    let s = input.trim();
    let end = s
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '+'
                || c == '-'
                || ((c == 'e' || c == 'E')
                    && s[i + 1..]
                        .starts_with(|n: char| n.is_ascii_digit() || n == '-' || n == '+')))
        })
        .map_or(s.len(), |(i, _)| i);
    let (number, unit) = s.split_at(end);
    let value: f64 = number
        .parse()
        .map_err(|_| format!("`{input}` does not start with a number"))?;
    if !value.is_finite() {
        return Err(format!("`{input}` is not a finite number"));
    }
    Ok((value, unit.trim().to_ascii_lowercase()))
}

fn parse_with(
    input: &str,
    units: &[Unit],
    bare_factor: f64,
    quantity: &str,
) -> Result<f64, String> {
    let (value, unit) = split_number(input)?;
    if unit.is_empty() {
        return Ok(value * bare_factor);
    }
    units
        .iter()
        .find(|u| u.names.contains(&unit.as_str()))
        .map(|u| value * u.to_si)
        .ok_or_else(|| {
            let known: Vec<&str> = units.iter().map(|u| u.names[0]).collect();
            format!(
                "unknown {quantity} unit `{unit}` (use {})",
                known.join(", ")
            )
        })
}

/// A length in metres; a bare number is metres.
///
/// # Errors
/// A sentence naming the accepted units.
pub fn length_m(input: &str) -> Result<f64, String> {
    parse_with(input, LENGTH_UNITS, 1.0, "length")
}

/// A length in metres; a bare number is millimetres (motor and rocket diameters).
///
/// # Errors
/// A sentence naming the accepted units.
pub fn diameter_m(input: &str) -> Result<f64, String> {
    parse_with(input, LENGTH_UNITS, 1e-3, "length")
}

/// A mass in kilograms; a bare number is kilograms.
///
/// # Errors
/// A sentence naming the accepted units.
pub fn mass_kg(input: &str) -> Result<f64, String> {
    parse_with(input, MASS_UNITS, 1.0, "mass")
}

const SPEED_UNITS: &[Unit] = &[
    Unit {
        names: &["m/s", "mps"],
        to_si: 1.0,
    },
    Unit {
        names: &["ft/s", "fps"],
        to_si: FOOT_M,
    },
    Unit {
        names: &["km/h", "kph"],
        to_si: 1.0 / 3.6,
    },
    Unit {
        names: &["mph"],
        to_si: 1609.344 / 3600.0,
    },
];

const TIME_UNITS: &[Unit] = &[
    Unit {
        names: &["s", "sec"],
        to_si: 1.0,
    },
    Unit {
        names: &["ms"],
        to_si: 1e-3,
    },
];

/// A speed in m/s: `15m/s`, `50 ft/s`, `50fps`, `54 km/h`, `34 mph`; a bare number is m/s.
///
/// # Errors
/// A sentence naming the accepted units.
pub fn speed_m_s(input: &str) -> Result<f64, String> {
    parse_with(input, SPEED_UNITS, 1.0, "speed")
}

/// A duration in seconds: `1s`, `1.5 s`, `500ms`; a bare number is seconds.
///
/// # Errors
/// A sentence naming the accepted units.
pub fn duration_s(input: &str) -> Result<f64, String> {
    parse_with(input, TIME_UNITS, 1.0, "time")
}

/// A temperature in kelvin: `25C`, `25 °C`, `77F`, `298.15K`. The unit is required (a bare
/// number could be any of them).
///
/// # Errors
/// A sentence naming the accepted units; a temperature below absolute zero.
pub fn temperature_k(input: &str) -> Result<f64, String> {
    let (value, unit) = split_number(input)?;
    let unit = unit.trim_start_matches(['°', 'º']);
    let kelvin = match unit {
        "c" | "degc" | "celsius" => value + CELSIUS_ZERO_K,
        "f" | "degf" | "fahrenheit" => (value - 32.0) * 5.0 / 9.0 + CELSIUS_ZERO_K,
        "k" | "kelvin" => value,
        "" => {
            return Err(format!(
                "`{input}` has no unit: give the temperature as 25C, 77F or 298K"
            ));
        }
        other => {
            return Err(format!(
                "unknown temperature unit `{other}` (use C, F or K)"
            ));
        }
    };
    if kelvin <= 0.0 {
        return Err(format!("`{input}` is below absolute zero"));
    }
    Ok(kelvin)
}

/// A temperature difference in kelvin: `5K`, `5C` (the same), `9F` (5 K); a bare number is K.
///
/// # Errors
/// A sentence naming the accepted units.
pub fn temperature_difference_k(input: &str) -> Result<f64, String> {
    let (value, unit) = split_number(input)?;
    match unit.trim_start_matches(['°', 'º']) {
        "" | "k" | "c" | "kelvin" | "celsius" => Ok(value),
        "f" | "fahrenheit" => Ok(value * 5.0 / 9.0),
        other => Err(format!(
            "unknown temperature unit `{other}` (use K, C or F)"
        )),
    }
}

/// An amount given either absolutely or as a percentage of something: `10%`, or a value in the
/// quantity's own units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Amount {
    /// An absolute value, SI.
    Absolute(f64),
    /// A fraction (`10%` is 0.1).
    Fraction(f64),
}

impl Amount {
    /// The absolute value for a reference value.
    #[must_use]
    pub fn of(self, reference: f64) -> f64 {
        match self {
            Self::Absolute(v) => v,
            Self::Fraction(f) => f * reference,
        }
    }
}

/// `10%` as a fraction, anything else with `absolute` (e.g. [`mass_kg`] for `50g`).
///
/// # Errors
/// The error of `absolute`, or a percentage that is not a number.
pub fn amount(input: &str, absolute: fn(&str) -> Result<f64, String>) -> Result<Amount, String> {
    let s = input.trim();
    if let Some(p) = s.strip_suffix('%') {
        return number(p).map(|v| Amount::Fraction(v / 100.0));
    }
    absolute(s).map(Amount::Absolute)
}

/// A plain finite number (SI values such as `K` in kg/m or a density in kg/m³).
///
/// # Errors
/// When the input is not a finite number.
pub fn number(input: &str) -> Result<f64, String> {
    match split_number(input)? {
        (v, u) if u.is_empty() => Ok(v),
        (_, u) => Err(format!(
            "unexpected unit `{u}`: give a plain number in SI units"
        )),
    }
}

/// The units of the numbers a reader sees (charts, guide tables): SI inside, converted only at
/// the output.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum UnitSystem {
    /// m, kg, g, mm, m/s.
    #[default]
    Metric,
    /// ft, lb, oz, in, ft/s.
    Imperial,
}

rocketgram_core::named_enum!(UnitSystem, "units", [
    Metric => "metric": "m, kg, g, mm, m/s",
    Imperial => "imperial": "ft, lb, oz, in, ft/s",
]);

/// A kind of quantity a report shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Heights and lengths: m or ft.
    Height,
    /// Rocket masses: kg or lb.
    Mass,
    /// Motor and small masses: g or oz.
    SmallMass,
    /// Diameters: mm or in.
    Diameter,
    /// Speeds: m/s or ft/s.
    Speed,
}

impl UnitSystem {
    /// The factor from SI to the shown unit, and the unit's symbol.
    #[must_use]
    pub fn unit(self, q: Quantity) -> (f64, &'static str) {
        match (self, q) {
            (Self::Metric, Quantity::Height) => (1.0, "m"),
            (Self::Metric, Quantity::Mass) => (1.0, "kg"),
            (Self::Metric, Quantity::SmallMass) => (1e3, "g"),
            (Self::Metric, Quantity::Diameter) => (1e3, "mm"),
            (Self::Metric, Quantity::Speed) => (1.0, "m/s"),
            (Self::Imperial, Quantity::Height) => (1.0 / FOOT_M, "ft"),
            (Self::Imperial, Quantity::Mass) => (1.0 / POUND_KG, "lb"),
            (Self::Imperial, Quantity::SmallMass) => (1.0 / OUNCE_KG, "oz"),
            (Self::Imperial, Quantity::Diameter) => (1.0 / INCH_M, "in"),
            (Self::Imperial, Quantity::Speed) => (1.0 / FOOT_M, "ft/s"),
        }
    }

    /// An SI value in the shown unit.
    #[must_use]
    pub fn convert(self, q: Quantity, si: f64) -> f64 {
        si * self.unit(q).0
    }

    /// The shown unit's symbol.
    #[must_use]
    pub fn symbol(self, q: Quantity) -> &'static str {
        self.unit(q).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn lengths_in_every_unit() {
        // Definitions: 1 in = 25.4 mm exactly, 1 ft = 12 in (international yard and pound, 1959).
        assert!(close(length_m("1400m").unwrap(), 1400.0));
        assert!(close(length_m("1400").unwrap(), 1400.0));
        assert!(close(length_m("4600 ft").unwrap(), 4600.0 * 12.0 * 0.0254));
        assert!(close(length_m("120mm").unwrap(), 0.120));
        assert!(close(length_m("12 cm").unwrap(), 0.120));
        assert!(close(length_m("4.5in").unwrap(), 4.5 * 0.0254));
        assert!(close(length_m("1.2km").unwrap(), 1200.0));
        assert!(close(diameter_m("38").unwrap(), 0.038));
        assert!(close(diameter_m("1.5 IN").unwrap(), 0.0381));
    }

    #[test]
    fn masses_in_every_unit() {
        // 1 lb = 0.45359237 kg exactly, 1 oz = 1/16 lb.
        assert!(close(mass_kg("4.5kg").unwrap(), 4.5));
        assert!(close(mass_kg("4.5").unwrap(), 4.5));
        assert!(close(mass_kg("650 g").unwrap(), 0.65));
        assert!(close(mass_kg("16oz").unwrap(), 0.453_592_37));
        assert!(close(mass_kg("10 lb").unwrap(), 4.535_923_7));
        assert!(close(mass_kg("1e3g").unwrap(), 1.0));
    }

    #[test]
    fn speeds_times_temperatures_and_amounts() {
        // 1 ft/s = 0.3048 m/s; 1 mph = 1609.344 m / 3600 s; 0 °C = 273.15 K; 32 °F = 0 °C.
        assert!(close(speed_m_s("15m/s").unwrap(), 15.0));
        assert!(close(speed_m_s("50 ft/s").unwrap(), 15.24));
        assert!(close(speed_m_s("36 km/h").unwrap(), 10.0));
        assert!(close(speed_m_s("1mph").unwrap(), 0.447_04));
        assert!(close(duration_s("500ms").unwrap(), 0.5));
        assert!(close(temperature_k("25C").unwrap(), 298.15));
        assert!(close(temperature_k("25 °C").unwrap(), 298.15));
        assert!(close(temperature_k("212F").unwrap(), 373.15));
        assert!(close(temperature_k("300K").unwrap(), 300.0));
        assert!(temperature_k("25").unwrap_err().contains("no unit"));
        assert!(
            temperature_k("-300C")
                .unwrap_err()
                .contains("absolute zero")
        );
        assert!(close(temperature_difference_k("9F").unwrap(), 5.0));
        assert!(close(temperature_difference_k("5").unwrap(), 5.0));
        assert_eq!(amount("10%", number).unwrap(), Amount::Fraction(0.1));
        assert_eq!(amount("50g", mass_kg).unwrap(), Amount::Absolute(0.05));
        assert!(close(Amount::Fraction(0.1).of(0.55), 0.055));
        assert!(amount("ten%", number).is_err());
    }

    #[test]
    fn shown_units_invert_the_parsers() {
        for (q, text, shown) in [
            (Quantity::Height, "1000ft", 1000.0),
            (Quantity::Mass, "3lb", 3.0),
            (Quantity::SmallMass, "12oz", 12.0),
            (Quantity::Diameter, "2.6in", 2.6),
            (Quantity::Speed, "50ft/s", 50.0),
        ] {
            let si = match q {
                Quantity::Height => length_m(text),
                Quantity::Mass | Quantity::SmallMass => mass_kg(text),
                Quantity::Diameter => diameter_m(text),
                Quantity::Speed => speed_m_s(text),
            }
            .unwrap();
            assert!(close(UnitSystem::Imperial.convert(q, si), shown), "{text}");
        }
        assert_eq!(UnitSystem::Metric.symbol(Quantity::Diameter), "mm");
        assert_eq!(
            "imperial".parse::<UnitSystem>().unwrap(),
            UnitSystem::Imperial
        );
    }

    #[test]
    fn bad_values_are_explained() {
        assert!(
            mass_kg("4.5 stone")
                .unwrap_err()
                .contains("use g, kg, oz, lb")
        );
        assert!(
            length_m("abc")
                .unwrap_err()
                .contains("does not start with a number")
        );
        assert!(length_m("inf").is_err());
        assert!(number("0.005 kg/m").unwrap_err().contains("plain number"));
        assert!(close(number("-0.5").unwrap(), -0.5));
    }
}
