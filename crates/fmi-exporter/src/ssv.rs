//! Parameter sets as SSV files (SSP 1.0, "System Structure Parameter
//! Values", namespace `http://ssp-standard.org/SSP1/SystemStructureParameterValues`):
//! one `ssv:ParameterSet` with a name and a description, one `ssv:Parameter`
//! per variable, its value typed as the variable is (`ssv:Real`,
//! `ssv:Integer`, `ssv:Boolean`). Written for the reference results inside an
//! FMU (FMI-LS-REF, role `parameter`) and for the parameter sets an SSP binds.
//!
//! Every value is checked against its variable's declaration first, so a
//! set can always be applied as it is.

use crate::fmi2::xml::escape;
use crate::variables::{Causality, Initial, Type, Variable};
use std::fmt::Write as _;

/// The MIME type SSP gives SSV files (and FMI-LS-REF takes over).
pub const MIME_TYPE: &str = "application/x-ssp-parameter-set";

/// The value a parameter set gives one variable (Integers and Booleans as
/// exact f64, as in the exporter's value store).
#[derive(Clone, Copy, Debug)]
pub struct Value {
    pub variable: &'static Variable,
    pub value: f64,
}

/// A named parameter set of one model's variables.
#[derive(Clone, Debug)]
pub struct ParameterSet {
    /// The name hosts select the set by (`ssv:ParameterSet name`).
    pub name: &'static str,
    pub description: &'static str,
    pub values: Vec<Value>,
}

impl ParameterSet {
    /// Checks what SSP 1.0 lets a parameter set change: each variable an
    /// input or one with `initial="exact"` (a parameter), given once, its
    /// value within the declared range.
    pub fn check(&self) -> Result<(), String> {
        for (i, p) in self.values.iter().enumerate() {
            let variable = p.variable;
            let place = format!("parameter set {}: {}", self.name, variable.name);
            if !(variable.causality == Causality::Input || variable.initial == Some(Initial::Exact)) {
                return Err(format!("{place} is neither an input nor a variable with initial=\"exact\""));
            }
            if self.values[..i].iter().any(|q| q.variable.name == variable.name) {
                return Err(format!("{place} is given twice"));
            }
            variable.check(p.value).map_err(|e| format!("{place}: {e}"))?;
        }
        Ok(())
    }
}

/// The value element of one parameter, `<ssv:Real value="50"/>` and the like.
pub fn value_element(variable: &Variable, value: f64) -> String {
    let text = match variable.kind {
        Type::Real => number_text::compact(value),
        Type::Integer => format!("{}", value as i64),
        Type::Boolean => (if value != 0.0 { "true" } else { "false" }).to_string(),
    };
    format!("<ssv:{} value=\"{text}\"/>", variable.kind.name())
}

/// The SSV file of `set` (which must pass [`ParameterSet::check`]).
pub fn parameter_set_file(set: &ParameterSet) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         version=\"1.0\" name=\"{}\" description=\"{}\">\n  <ssv:Parameters>",
        escape(set.name),
        escape(set.description)
    );
    for p in &set.values {
        let _ = writeln!(
            out,
            "    <ssv:Parameter name=\"{}\">{}</ssv:Parameter>",
            escape(p.variable.name),
            value_element(p.variable, p.value)
        );
    }
    out.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    static GAIN: Variable = Variable::real("gain", "a gain").parameter(2.0).above(0.0);
    static MODE: Variable = Variable::integer("mode", "a mode").parameter(0.0).fixed().min(0.0).max(2.0);
    static ON: Variable = Variable::boolean("on", "a switch").parameter(0.0);
    static OUT: Variable = Variable::real("y", "an output").computed_output();

    #[test]
    fn writes_one_typed_element_per_parameter() {
        let set = ParameterSet {
            name: "fast & loose",
            description: "a test",
            values: vec![
                Value { variable: &GAIN, value: 0.5 },
                Value { variable: &MODE, value: 2.0 },
                Value { variable: &ON, value: 1.0 },
            ],
        };
        set.check().unwrap();
        let file = parameter_set_file(&set);
        for fragment in [
            r#"version="1.0" name="fast &amp; loose" description="a test">"#,
            r#"<ssv:Parameter name="gain"><ssv:Real value="0.5"/></ssv:Parameter>"#,
            r#"<ssv:Parameter name="mode"><ssv:Integer value="2"/></ssv:Parameter>"#,
            r#"<ssv:Parameter name="on"><ssv:Boolean value="true"/></ssv:Parameter>"#,
        ] {
            assert!(file.contains(fragment), "missing {fragment} in\n{file}");
        }
    }

    #[test]
    fn refuses_what_a_parameter_set_cannot_change() {
        let refused = |values: Vec<Value>, expected: &str| {
            let message = ParameterSet { name: "s", description: "", values }.check().unwrap_err();
            assert!(message.contains(expected), "{message:?} does not say {expected:?}");
        };
        refused(vec![Value { variable: &OUT, value: 1.0 }], "neither an input nor");
        refused(vec![Value { variable: &GAIN, value: 1.0 }, Value { variable: &GAIN, value: 3.0 }], "given twice");
        refused(vec![Value { variable: &GAIN, value: -1.0 }], "gain = -1 is invalid");
        refused(vec![Value { variable: &MODE, value: 3.0 }], "mode = 3 is invalid");
    }
}
