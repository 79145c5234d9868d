//! Number text for messages and XML: the shortest decimal that reads back as
//! the same f64, in scientific notation when the plain form would be long
//! (Rust's `Display` writes 1e-300 with 300 zeros). Shared by every layer so
//! that a value reads the same wherever it is reported.

use std::fmt;

/// Displays an f64 compactly: `50`, `0.001`, `1e-300`, `NaN`, `INF`, `-INF`
/// (the spellings of FMI's XML schema for xs:double).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compact(pub f64);

impl fmt::Display for Compact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let value = self.0;
        if value.is_nan() {
            f.write_str("NaN")
        } else if value.is_infinite() {
            f.write_str(if value > 0.0 { "INF" } else { "-INF" })
        } else if value != 0.0 && (value.abs() < 1e-4 || value.abs() >= 1e15) {
            write!(f, "{value:e}")
        } else {
            write!(f, "{value}")
        }
    }
}

/// [`Compact`] as a `String`.
pub fn compact(value: f64) -> String {
    Compact(value).to_string()
}

#[cfg(test)]
mod tests {
    use super::compact;

    #[test]
    fn short_and_round_trip_exact() {
        for (value, text) in [
            (50.0, "50"),
            (0.001, "0.001"),
            (-2.5, "-2.5"),
            (1e-300, "1e-300"),
            (1e300, "1e300"),
            (f64::MAX, "1.7976931348623157e308"),
            (f64::MIN_POSITIVE / 4.0, "5.562684646268003e-309"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-INF"),
        ] {
            assert_eq!(compact(value), text);
        }
        for value in [0.1 + 0.2, 1.0 / 3.0, 123456.789e-10, -7e20, 4.9e-324] {
            let text = compact(value);
            assert!(text.len() <= 24, "{text}");
            assert_eq!(text.parse::<f64>().unwrap(), value, "{text}");
        }
    }
}
