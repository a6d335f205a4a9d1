//! The one number syntax of both motor file formats.
//!
//! Real files write `38.`, `.0052`, `5.0E-4`, `-0.` and binary-float artefacts such as
//! `0.009800000000000001`. Rust's `f64` parser accepts all of these but also `inf`, `NaN` and
//! `infinity`, which no motor file contains and no computation can use, so the characters are
//! checked first and the value must be finite (`1e999` overflows to infinity and is rejected).

/// Parses a decimal number: optional sign, digits with an optional `.`, optional exponent.
///
/// Returns `None` for anything else and for values that are not finite. `-0` becomes `0`.
pub(crate) fn parse_number(token: &str) -> Option<f64> {
    let bytes = token.as_bytes();
    let mantissa_end = bytes
        .iter()
        .position(|&b| b == b'e' || b == b'E')
        .unwrap_or(bytes.len());
    let (mantissa, exponent) = bytes.split_at(mantissa_end);
    let mantissa = mantissa
        .strip_prefix(b"-")
        .or_else(|| mantissa.strip_prefix(b"+"))
        .unwrap_or(mantissa);
    let digits = mantissa.iter().filter(|b| b.is_ascii_digit()).count();
    let dots = mantissa.iter().filter(|&&b| b == b'.').count();
    if digits == 0 || dots > 1 || digits + dots != mantissa.len() {
        return None;
    }
    if let Some(exp) = exponent.get(1..) {
        let exp = exp
            .strip_prefix(b"-")
            .or_else(|| exp.strip_prefix(b"+"))
            .unwrap_or(exp);
        if exp.is_empty() || !exp.iter().all(u8::is_ascii_digit) {
            return None;
        }
    }
    let value: f64 = token.parse().ok()?;
    // `+ 0.0` turns `-0.0` into `0.0`, so no `-0` ever reaches a curve or a message.
    value.is_finite().then_some(value + 0.0)
}

#[cfg(test)]
mod tests {
    use super::parse_number;

    #[test]
    fn accepts_the_forms_of_the_real_files() {
        assert_eq!(parse_number("38."), Some(38.0));
        assert_eq!(parse_number(".0052"), Some(0.0052));
        assert_eq!(parse_number("5.0E-4"), Some(5.0e-4));
        assert_eq!(parse_number("1e3"), Some(1000.0));
        assert_eq!(parse_number("+2"), Some(2.0));
        assert_eq!(
            parse_number("0.009800000000000001"),
            Some(0.009_800_000_000_000_001)
        );
        let minus_zero = parse_number("-0.").unwrap();
        assert!(minus_zero == 0.0 && minus_zero.is_sign_positive());
    }

    #[test]
    fn rejects_everything_else() {
        for bad in [
            "", ".", "-", "+.", "inf", "-inf", "NaN", "nan", "infinity", "1e999", "-1e400", "0x10",
            "1,5", "1.2.3", "1e", "1e+", "e5", "1 2", "--1", "1-", "12a", "١",
        ] {
            assert_eq!(parse_number(bad), None, "{bad:?}");
        }
    }
}
