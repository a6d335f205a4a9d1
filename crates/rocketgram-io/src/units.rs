//! Unit-aware parsing of values people type on the command line.
//!
//! `120mm`, `4.75 in`, `4.5kg`, `12oz`, `1400m`, `4600ft`: a number, optional space, optional unit.
//! Everything is converted to SI at this edge; a bare number is taken in the SI unit of the
//! quantity (m, kg) unless the flag documents otherwise. The error text names the accepted units
//! so clap can show it as "invalid value '...' for '--mass <MASS>': ...".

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
        to_si: 0.0254,
    },
    Unit {
        names: &["ft", "feet", "foot", "'"],
        to_si: 0.3048,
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
        to_si: 0.028_349_523_125,
    },
    Unit {
        names: &["lb", "lbs"],
        to_si: 0.453_592_37,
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
