//! The declaration of one model variable: everything the XML, the value
//! store, the setters' checks and the documentation need to know about it.
//! Built with `const fn` builders so that a model's table is a constant.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
}

impl Type {
    pub fn name(self) -> &'static str {
        match self {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::Boolean => "Boolean",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Local,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Causality {
    /// The attribute value in modelDescription.xml.
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

impl Variability {
    /// The attribute value in modelDescription.xml.
    pub fn name(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

/// Which inputs an output depends on directly, within the same
/// communication point (for `<ModelStructure><Outputs>`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dependencies {
    /// The output is a state: no direct feedthrough from any input.
    NoInputs,
    /// The output is computed from the current values of all inputs.
    AllInputs,
    /// The output is computed from these knowns, by name: inputs (a direct
    /// feedthrough from each) and continuous states (see
    /// [`Variable::output_of`]).
    Knowns(&'static [&'static str]),
}

impl Dependencies {
    /// Whether setting an input can change the output at once.
    pub fn on_inputs(self) -> bool {
        !matches!(self, Dependencies::NoInputs)
    }
}

/// A bound of a variable's valid range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    pub value: f64,
    /// True when the bound itself is not allowed (k > 0 rather than k >= 0).
    /// FMI's min/max are inclusive, so the XML carries the value and the
    /// description says the bound is strict; the setters enforce it.
    pub exclusive: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// Filled in by `declare_variables!` from the enum discriminant.
    pub value_reference: u32,
    pub name: &'static str,
    pub description: &'static str,
    pub kind: Type,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` where FMI forbids the attribute (inputs).
    pub initial: Option<Initial>,
    pub start: Option<f64>,
    pub unit: Option<&'static str>,
    pub display_unit: Option<&'static str>,
    pub min: Option<Bound>,
    pub max: Option<Bound>,
    pub nominal: Option<f64>,
    pub dependencies: Dependencies,
    /// For an output holding a state: the name of the fixed parameter
    /// whose value is its initial value ([`Variable::state_output`]).
    pub initial_value_from: Option<&'static str>,
    /// For the time derivative of a continuous state: the name of that
    /// state's variable ([`Variable::derivative_of`]). The states of a
    /// model are exactly the variables some derivative names, in the order
    /// of their derivatives (FMI 2.0's `derivative` attribute).
    pub derivative_of: Option<&'static str>,
}

impl Variable {
    const fn new(kind: Type, name: &'static str, description: &'static str) -> Self {
        Self {
            value_reference: 0,
            name,
            description,
            kind,
            causality: Causality::Local,
            variability: if matches!(kind, Type::Real) { Variability::Continuous } else { Variability::Discrete },
            initial: Some(Initial::Calculated),
            start: None,
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            nominal: None,
            dependencies: Dependencies::NoInputs,
            initial_value_from: None,
            derivative_of: None,
        }
    }

    pub const fn real(name: &'static str, description: &'static str) -> Self {
        Self::new(Type::Real, name, description)
    }

    pub const fn integer(name: &'static str, description: &'static str) -> Self {
        Self::new(Type::Integer, name, description)
    }

    pub const fn boolean(name: &'static str, description: &'static str) -> Self {
        Self::new(Type::Boolean, name, description)
    }

    /// An input with its start value, used until the host sets it.
    pub const fn input(self, start: f64) -> Self {
        Self { causality: Causality::Input, initial: None, start: Some(start), ..self }
    }

    /// A tunable parameter: settable before initialization and between steps.
    pub const fn parameter(self, start: f64) -> Self {
        Self {
            causality: Causality::Parameter,
            variability: Variability::Tunable,
            initial: Some(Initial::Exact),
            start: Some(start),
            ..self
        }
    }

    /// A parameter that can only be set before initialization ends.
    pub const fn fixed(self) -> Self {
        Self { variability: Variability::Fixed, ..self }
    }

    /// An output holding a state, computed by the model (`initial =
    /// "calculated"`, so hosts cannot set it): in initialization mode it
    /// takes the value of the fixed parameter named `initial_value_from`,
    /// its initial value, and from then on the model advances it. No
    /// direct feedthrough.
    pub const fn state_output(self, initial_value_from: &'static str) -> Self {
        Self {
            causality: Causality::Output,
            initial: Some(Initial::Calculated),
            start: None,
            dependencies: Dependencies::NoInputs,
            initial_value_from: Some(initial_value_from),
            ..self
        }
    }

    /// The time derivative of the continuous state named `state`, which the
    /// model computes from the states, inputs and parameters (a local,
    /// `initial = "calculated"`). Its order among the derivatives is the
    /// order of the states in `fmi2GetContinuousStates` and the others.
    pub const fn derivative_of(self, state: &'static str) -> Self {
        Self {
            causality: Causality::Local,
            variability: Variability::Continuous,
            initial: Some(Initial::Calculated),
            start: None,
            derivative_of: Some(state),
            ..self
        }
    }

    /// An output computed from the inputs at the current communication point.
    pub const fn feedthrough_output(self) -> Self {
        Self {
            causality: Causality::Output,
            initial: Some(Initial::Calculated),
            start: None,
            dependencies: Dependencies::AllInputs,
            ..self
        }
    }

    /// An output computed from the current values of the `knowns` it names:
    /// some inputs (not necessarily all) and continuous states.
    /// `ModelSpec::check_declaration` refuses a name that is neither.
    pub const fn output_of(self, knowns: &'static [&'static str]) -> Self {
        Self {
            causality: Causality::Output,
            initial: Some(Initial::Calculated),
            start: None,
            dependencies: Dependencies::Knowns(knowns),
            ..self
        }
    }

    /// An output computed from parameters and time only (no inputs).
    pub const fn computed_output(self) -> Self {
        Self {
            causality: Causality::Output,
            initial: Some(Initial::Calculated),
            start: None,
            dependencies: Dependencies::NoInputs,
            ..self
        }
    }

    pub const fn unit(self, unit: &'static str) -> Self {
        Self { unit: Some(unit), ..self }
    }

    pub const fn display_unit(self, display_unit: &'static str) -> Self {
        Self { display_unit: Some(display_unit), ..self }
    }

    pub const fn min(self, value: f64) -> Self {
        Self { min: Some(Bound { value, exclusive: false }), ..self }
    }

    /// Values must be strictly greater than `value`.
    pub const fn above(self, value: f64) -> Self {
        Self { min: Some(Bound { value, exclusive: true }), ..self }
    }

    pub const fn max(self, value: f64) -> Self {
        Self { max: Some(Bound { value, exclusive: false }), ..self }
    }

    /// Values must be strictly less than `value`.
    pub const fn below(self, value: f64) -> Self {
        Self { max: Some(Bound { value, exclusive: true }), ..self }
    }

    pub const fn nominal(self, value: f64) -> Self {
        Self { nominal: Some(value), ..self }
    }

    /// The valid range in words, e.g. "> 0" or "in [0, 2]"; empty if any
    /// finite value is valid.
    pub fn range_text(&self) -> String {
        let num = |b: &Bound| format_number(b.value);
        match (&self.min, &self.max) {
            (None, None) => String::new(),
            (Some(lo), None) => format!("{} {}", if lo.exclusive { ">" } else { ">=" }, num(lo)),
            (None, Some(hi)) => format!("{} {}", if hi.exclusive { "<" } else { "<=" }, num(hi)),
            (Some(lo), Some(hi)) => format!(
                "in {}{}, {}{}",
                if lo.exclusive { "(" } else { "[" },
                num(lo),
                num(hi),
                if hi.exclusive { ")" } else { "]" }
            ),
        }
    }

    /// Checks a value against type and range; the error names the variable.
    /// The test is on the hot path of every setter; the message is built
    /// out of line, only when needed.
    #[inline]
    pub fn check(&self, value: f64) -> Result<(), String> {
        let within = |b: &Option<Bound>, above: bool| match b {
            None => true,
            Some(b) if above => value > b.value || (!b.exclusive && value == b.value),
            Some(b) => value < b.value || (!b.exclusive && value == b.value),
        };
        let valid = value.is_finite()
            && within(&self.min, true)
            && within(&self.max, false)
            && match self.kind {
                Type::Real => true,
                Type::Integer => value.fract() == 0.0,
                Type::Boolean => value == 0.0 || value == 1.0,
            };
        if valid { Ok(()) } else { Err(self.invalid_value_message(value)) }
    }

    #[cold]
    #[inline(never)]
    fn invalid_value_message(&self, value: f64) -> String {
        let range = self.range_text();
        let requirement = if range.is_empty() { "finite".to_string() } else { format!("finite and {range}") };
        format!("{} = {} is invalid: it must be {}", self.name, format_number(value), requirement)
    }
}

/// Shortest text that reads back as the same f64, as FMI's XML schema wants
/// for xs:double (and compact in messages: see the crate `number-text`).
pub fn format_number(value: f64) -> String {
    number_text::compact(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_bounds_types_and_finiteness() {
        let k = Variable::real("k", "stiffness").parameter(50.0).above(0.0);
        assert!(k.check(50.0).is_ok());
        assert!(k.check(1e-300).is_ok());
        let msg = k.check(0.0).unwrap_err();
        assert_eq!(msg, "k = 0 is invalid: it must be finite and > 0");
        assert!(k.check(f64::NAN).unwrap_err().contains("k = NaN"));
        assert!(k.check(f64::INFINITY).is_err());

        let m = Variable::real("m", "mass").parameter(1.0).min(0.0);
        assert!(m.check(0.0).is_ok());
        assert!(m.check(-1e-12).is_err());

        let shape = Variable::integer("shape", "").parameter(1.0).min(0.0).max(2.0);
        assert!(shape.check(2.0).is_ok());
        assert!(shape.check(1.5).is_err());
        assert_eq!(shape.check(3.0).unwrap_err(), "shape = 3 is invalid: it must be finite and in [0, 2]");

        let flag = Variable::boolean("exact", "").parameter(0.0);
        assert!(flag.check(1.0).is_ok() && flag.check(2.0).is_err());
    }
}
