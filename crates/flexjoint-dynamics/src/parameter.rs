//! A scalar parameter declared once: its name (as the FMUs call it), its
//! default and its valid range. The checks of this crate read the range from
//! here, and the FMU declarations (`src/models/`) take name, default and
//! bounds from the same constant, so a default or a bound cannot differ
//! between the physics and the interface.

use number_text::Compact;

/// One end of a valid range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    pub value: f64,
    /// Whether the bound value itself is excluded (`> 0` rather than `>= 0`).
    pub exclusive: bool,
}

/// A parameter's name, default value and valid range (every valid value is
/// finite as well).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameter {
    pub name: &'static str,
    pub default: f64,
    pub lower: Option<Bound>,
    pub upper: Option<Bound>,
}

impl Parameter {
    /// Any finite value.
    pub const fn any(name: &'static str, default: f64) -> Self {
        Self { name, default, lower: None, upper: None }
    }

    /// `>= lower`.
    pub const fn at_least(self, lower: f64) -> Self {
        Self { lower: Some(Bound { value: lower, exclusive: false }), ..self }
    }

    /// `> lower`.
    pub const fn above(self, lower: f64) -> Self {
        Self { lower: Some(Bound { value: lower, exclusive: true }), ..self }
    }

    /// `<= upper`.
    pub const fn at_most(self, upper: f64) -> Self {
        Self { upper: Some(Bound { value: upper, exclusive: false }), ..self }
    }

    /// `< upper`.
    pub const fn below(self, upper: f64) -> Self {
        Self { upper: Some(Bound { value: upper, exclusive: true }), ..self }
    }

    /// Whether `value` is finite and in range.
    pub fn admits(&self, value: f64) -> bool {
        let above = self.lower.is_none_or(|b| value > b.value || (!b.exclusive && value == b.value));
        let below = self.upper.is_none_or(|b| value < b.value || (!b.exclusive && value == b.value));
        value.is_finite() && above && below
    }

    /// The range in words: "> 0", ">= 0", "< 0", "in (0, 1]"; empty for any
    /// finite value.
    pub fn range_text(&self) -> String {
        match (self.lower, self.upper) {
            (None, None) => String::new(),
            (Some(lo), None) => format!("{} {}", if lo.exclusive { ">" } else { ">=" }, Compact(lo.value)),
            (None, Some(hi)) => format!("{} {}", if hi.exclusive { "<" } else { "<=" }, Compact(hi.value)),
            (Some(lo), Some(hi)) => format!(
                "in {}{}, {}{}",
                if lo.exclusive { "(" } else { "[" },
                Compact(lo.value),
                Compact(hi.value),
                if hi.exclusive { ")" } else { "]" }
            ),
        }
    }

    /// Refuses `value` unless [`Parameter::admits`] it; the message names the
    /// parameter, its value and the valid range.
    pub fn check(&self, value: f64) -> Result<(), String> {
        if self.admits(value) {
            return Ok(());
        }
        let range = self.range_text();
        let requirement = if range.is_empty() { "finite".to_string() } else { format!("finite and {range}") };
        Err(format!("parameter {} = {} is invalid: it must be {requirement}", self.name, Compact(value)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_parameter_names_itself_and_its_range() {
        let k = Parameter::any("k", 50.0).above(0.0);
        assert!(k.check(50.0).is_ok());
        assert_eq!(k.check(0.0).unwrap_err(), "parameter k = 0 is invalid: it must be finite and > 0");
        assert!(k.check(f64::INFINITY).is_err());
        let free = Parameter::any("phase", 0.0);
        assert_eq!(free.check(f64::NAN).unwrap_err(), "parameter phase = NaN is invalid: it must be finite");
        let step = Parameter::any("max_step", 1e-3).above(0.0).at_most(1.0);
        assert!(step.check(1.0).is_ok() && step.check(1.5).is_err());
        assert_eq!(step.range_text(), "in (0, 1]");
        assert_eq!(Parameter::any("K", -31.0).below(0.0).range_text(), "< 0");
    }
}
