//! What a model provides to the exporter: its declaration ([`ModelSpec`])
//! and its behaviour ([`Model`]) on a store of variable values ([`Values`]).

use crate::logging::{LogCategory, MAX_MODEL_LOG_CATEGORIES, ModelLogCategory};
use crate::provenance::Provenance;
use crate::units::Unit;
use crate::variables::{Causality, Dependencies, Type, Variability, Variable};
use std::ops::{Index, IndexMut};

/// A typed handle on a model's variable; implemented by the enums that
/// `declare_variables!` generates.
pub trait VariableId: Copy {
    fn index(self) -> usize;
}

/// The current value of every variable, indexed by value reference.
/// Integers and Booleans are stored as exact f64 (i32 fits in f64, a
/// Boolean is 0 or 1), which keeps one uniform store with no allocation
/// after instantiation.
#[derive(Clone, Debug, PartialEq)]
pub struct Values(Box<[f64]>);

impl Values {
    /// The start values of `variables`; variables without a start value
    /// (calculated outputs) begin at 0 until the model computes them.
    pub fn from_start_values(variables: &[Variable]) -> Self {
        Values(variables.iter().map(|v| v.start.unwrap_or(0.0)).collect())
    }

    /// A store holding `values`, by value reference.
    pub fn from_slice(values: &[f64]) -> Self {
        Values(values.into())
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.0
    }

    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.0
    }

    #[inline]
    pub fn boolean<V: VariableId>(&self, id: V) -> bool {
        self.0[id.index()] != 0.0
    }

    #[inline]
    pub fn integer<V: VariableId>(&self, id: V) -> i32 {
        self.0[id.index()] as i32
    }

    /// The values of several variables at once, in the order asked.
    #[inline]
    pub fn read<V: VariableId, const N: usize>(&self, ids: [V; N]) -> [f64; N] {
        let store = self.covering(&ids);
        // from_fn, not `ids.map`, which is not always inlined (a call per
        // read on the step path).
        std::array::from_fn(|i| store[ids[i].index()])
    }

    /// Stores several values at once, each in the variable beside it.
    #[inline]
    pub fn write<V: VariableId, const N: usize>(&mut self, ids: [V; N], values: [f64; N]) {
        let store = &mut self.0[..end_of(&ids)];
        for (id, value) in ids.into_iter().zip(values) {
            store[id.index()] = value;
        }
    }

    /// The store up to the last of `ids`.
    #[inline]
    fn covering<V: VariableId>(&self, ids: &[V]) -> &[f64] {
        &self.0[..end_of(ids)]
    }
}

/// One past the largest index of `ids`: slicing the store to it is one
/// bounds check for them all (with the ids constants, as at every call
/// site, the compiler then sees each index in range and checks none again).
#[inline]
fn end_of<V: VariableId>(ids: &[V]) -> usize {
    ids.iter().fold(0, |end, id| end.max(id.index() + 1))
}

impl<V: VariableId> Index<V> for Values {
    type Output = f64;
    #[inline]
    fn index(&self, id: V) -> &f64 {
        &self.0[id.index()]
    }
}

impl<V: VariableId> IndexMut<V> for Values {
    #[inline]
    fn index_mut(&mut self, id: V) -> &mut f64 {
        &mut self.0[id.index()]
    }
}

/// The two FMI interfaces an instance can be made for (`fmi2Type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    /// The host steps the model (`fmi2DoStep`), which integrates itself.
    CoSimulation,
    /// The host integrates the model's continuous states with its own
    /// solver and handles its events.
    ModelExchange,
}

impl Interface {
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "co-simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// The behaviour of one model. All methods work on the value store; time is
/// the instance's current communication point.
///
/// Every variable's own range (min/max in its declaration) is checked by the
/// exporter before a value reaches the store; `validate` adds what one
/// variable alone cannot say (a combination of parameters).
pub trait Model: Send {
    /// Checks the parameters as a whole. Called when initialization mode is
    /// left and whenever a parameter changes later; on error the change is
    /// undone and the message (which must name the parameter and its valid
    /// range) goes to the host's logger.
    fn validate(&self, _values: &Values) -> Result<(), String> {
        Ok(())
    }

    /// The host called `fmi2SetupExperiment` and the exporter accepted its
    /// times; `tolerance` is its relative tolerance if `toleranceDefined`.
    /// A model with an error-controlled solver integrates to it (anything it
    /// keeps from it is model state: save it in `save_state`); the default
    /// ignores it. On error the call is refused with fmi2Error and the
    /// message; nothing has changed. A reset makes a fresh model, which has
    /// seen no tolerance.
    fn setup_experiment(&mut self, _tolerance: Option<f64>) -> Result<(), String> {
        Ok(())
    }

    /// Called once the parameters are valid, when initialization mode is
    /// left, with the start time.
    fn initialize(&mut self, _values: &mut Values, _time: f64) {}

    /// The host has set one or more inputs at the current communication
    /// point (called after the values are stored).
    fn inputs_set(&mut self) {}

    /// The parameters in `values` are new: the model was just made (at
    /// instantiation, reset or restore, on the values then in the store) or
    /// the host set one or more parameters (called after they are stored
    /// and, after initialization, validated). A model that works quantities
    /// out of its parameters once, instead of at every step, does so here;
    /// every later call sees these parameters until the next call of this.
    /// Before initialization ends the parameters are each in their range
    /// but not yet validated together (`validate`), so what is worked out
    /// here must not assume that they are.
    fn parameters_changed(&mut self, _values: &Values) {}

    /// The host switched the model's own log categories: bit j stands for
    /// `ModelSpec::log_categories[j]`. Called at instantiation, on every
    /// change, and on a fresh model after a reset or a restore.
    fn set_logging(&mut self, _enabled: u64) {}

    /// Hands over the messages logged since the last call, each with the
    /// index of its category in `ModelSpec::log_categories`. Called after
    /// each call into the model while one of its categories is on.
    fn drain_log(&mut self, _out: &mut dyn FnMut(usize, &str)) {}

    /// Brings outputs that depend directly on inputs (or on time) up to date
    /// with the current inputs. Called before any output is read after a
    /// parameter, a step, or an input changed something; after an input
    /// only if some output is declared to depend on the inputs
    /// ([`Dependencies::on_inputs`](crate::Dependencies::on_inputs)), or
    /// a state derivative is read.
    fn update_outputs(&mut self, _values: &mut Values, _time: f64) {}

    /// Whether the outputs are up to date once `do_step` has returned: true
    /// for a model whose step leaves them as `update_outputs` would compute
    /// them at the step's end (outputs that depend on the inputs and the
    /// model's own state only, or a step that computes them at its end). The exporter then
    /// does not compute them again before the next read, so a feedthrough
    /// output is computed at most once per set of inputs. The state
    /// derivatives are not meant here: after a step or a new input the
    /// exporter calls `update_outputs` for them only when one is read.
    /// Asked once of every model made (at instantiation, reset and restore),
    /// so the answer must not change.
    fn outputs_current_after_step(&self) -> bool {
        false
    }

    /// Which interface the instance was made for. Called on every fresh
    /// model (at instantiation, reset and restore) before anything else. In
    /// Model Exchange the host integrates the continuous states (the
    /// variables that a `derivative_of` variable names) and `do_step` is
    /// never called; `update_outputs` then computes the state derivatives
    /// and the continuous outputs, and discrete values change only in
    /// `update_discrete_states`.
    fn set_interface(&mut self, _interface: Interface) {}

    /// Model Exchange, event mode (`fmi2NewDiscreteStates`) at `time`: takes
    /// the discrete changes due now (a sampled controller's sample) and
    /// returns the time of the model's next time event, if it has one.
    fn update_discrete_states(&mut self, _values: &mut Values, _time: f64) -> Option<f64> {
        None
    }

    /// Advances the model from `time` to `time + step` with the inputs held.
    /// On error nothing in `values` or `self` may have changed.
    fn do_step(&mut self, values: &mut Values, time: f64, step: f64) -> Result<(), String>;

    /// Appends the model's internal state (anything not in the value
    /// store) to an FMU state snapshot, in an explicit encoding.
    fn save_state(&self, _out: &mut Vec<u8>) {}

    /// Directional derivatives (`fmi2GetDirectionalDerivative`), for a model
    /// whose spec declares `Capabilities::directional_derivative`: writes
    /// into `tangent` the change of every value the model computes (its
    /// outputs and, with states, their derivatives) along the change `seed`
    /// of its knowns, both indexed by value reference like `values` (which
    /// holds the current values, outputs up to date). `seed` is zero but
    /// for the knowns the host named: inputs, continuous states, and the
    /// parameters of [`Model::differentiable_parameters`]. `tangent` comes
    /// in as zeros; what is left zero has no first-order change.
    fn directional_derivative(
        &self,
        _values: &Values,
        _time: f64,
        _seed: &Values,
        _tangent: &mut Values,
    ) -> Result<(), String> {
        Err("not provided by this model".into())
    }

    /// The value references of the parameters a host may name as knowns of
    /// [`Model::directional_derivative`] (beside inputs and states).
    fn differentiable_parameters(&self) -> &'static [u32] {
        &[]
    }

    /// Restores what `save_state` wrote. Called on a fresh model; an error
    /// leaves the instance as it was.
    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        if bytes.is_empty() {
            Ok(())
        } else {
            Err(format!("{} bytes of model state for a model that keeps none", bytes.len()))
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// What a model can do that the exporter cannot know by itself: the
/// model-dependent capability flags of `modelDescription.xml`. (What the
/// exporter itself does or does not implement, such as directional
/// derivatives or asynchronous steps, is stated by the exporter.)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Capabilities {
    /// `canHandleVariableCommunicationStepSize`: any step size, not only a
    /// fixed one.
    pub variable_communication_step_size: bool,
    /// `canGetAndSetFMUstate` and `canSerializeFMUstate`: everything the
    /// model holds is in the value store or written by `Model::save_state`.
    /// If false, the FMU state functions are refused as not provided.
    pub fmu_state: bool,
    /// `providesDirectionalDerivative`: the model implements
    /// [`Model::directional_derivative`]. If false,
    /// `fmi2GetDirectionalDerivative` is refused as not provided.
    pub directional_derivative: bool,
}

impl Capabilities {
    /// Variable steps, FMU states and directional derivatives: what a model
    /// that keeps its state in the value store (or saves it) and implements
    /// [`Model::directional_derivative`] can do.
    pub const ALL: Self =
        Capabilities { variable_communication_step_size: true, fmu_state: true, directional_derivative: true };
}

/// Everything the exporter needs to know about one model, declared once.
pub struct ModelSpec {
    /// Model name and modelIdentifier (the binary's file name).
    pub name: &'static str,
    /// One-line description, for the XML and the documentation.
    pub description: &'static str,
    pub variables: &'static [Variable],
    /// The units the variables may name, with their base units and display
    /// units (`<UnitDefinitions>` lists those that are used).
    pub units: &'static [Unit],
    /// Who generated the FMU, its version and terms (see [`provenance!`](macro@crate::provenance)).
    pub provenance: &'static Provenance,
    pub default_experiment: DefaultExperiment,
    pub capabilities: Capabilities,
    /// The model's own log categories, declared beside the exporter's
    /// (`logStatusError`, ..., `logCalls`): see [`Model::drain_log`].
    pub log_categories: &'static [ModelLogCategory],
    /// HTML fragment for `documentation/index.html`: what the model is, its
    /// equations, assumptions and limits. The variable table is generated.
    pub documentation_html: &'static str,
    /// A fresh model in its initial internal state.
    pub create: fn() -> Box<dyn Model>,
}

impl ModelSpec {
    pub fn variable(&self, value_reference: u32) -> Option<&'static Variable> {
        self.variables.get(value_reference as usize)
    }

    /// The variable named `name`.
    pub fn variable_named(&self, name: &str) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The continuous states as (state, derivative) value-reference pairs,
    /// in the order of the derivatives' declarations: the order of the
    /// state vector in the Model Exchange functions.
    pub fn continuous_states(&self) -> Vec<(u32, u32)> {
        self.variables
            .iter()
            .filter_map(|d| {
                let state = self.variable_named(d.derivative_of?)?;
                Some((state.value_reference, d.value_reference))
            })
            .collect()
    }

    /// Gives every state output the value of the parameter it starts from
    /// ([`Variable::state_output`]): what initialization computes.
    pub fn start_state_outputs(&self, values: &mut Values) {
        for output in self.variables {
            if let Some(parameter) = output.initial_value_from.and_then(|name| self.variable_named(name)) {
                values.0[output.value_reference as usize] = values.0[parameter.value_reference as usize];
            }
        }
    }

    /// Checks the declaration's internal consistency: value references in
    /// order, unique names, start values valid, every unit defined.
    pub fn check_declaration(&self) -> Result<(), String> {
        for (index, v) in self.variables.iter().enumerate() {
            if v.value_reference as usize != index {
                return Err(format!(
                    "{}: {} has value reference {} at index {index}",
                    self.name, v.name, v.value_reference
                ));
            }
            if self.variables[..index].iter().any(|w| w.name == v.name) {
                return Err(format!("{}: variable name {} declared twice", self.name, v.name));
            }
            if let Some(start) = v.start {
                v.check(start).map_err(|e| format!("{}: start value: {e}", self.name))?;
            }
            if let Some(unit) = v.unit {
                let known = crate::units::find(self.units, unit)
                    .ok_or_else(|| format!("{}: unknown unit {unit}", self.name))?;
                if let Some(display) = v.display_unit
                    && !known.display_units.iter().any(|d| d.name == display)
                {
                    return Err(format!("{}: {display} is not a display unit of {unit}", self.name));
                }
            } else if v.display_unit.is_some() {
                return Err(format!("{}: {} has a display unit but no unit", self.name, v.name));
            }
            if v.kind == Type::Boolean && (v.unit.is_some() || v.min.is_some() || v.max.is_some()) {
                return Err(format!("{}: Boolean {} cannot have a unit or range", self.name, v.name));
            }
            if let Some(name) = v.initial_value_from {
                // A tunable parameter would change nothing after initialization.
                let starts = self.variable_named(name).is_some_and(|p| {
                    p.causality == Causality::Parameter && p.variability == Variability::Fixed && p.kind == v.kind
                });
                if !starts {
                    return Err(format!(
                        "{}: {} starts from {name}, which is no fixed parameter of the same type",
                        self.name, v.name
                    ));
                }
            }
        }
        for (index, derivative) in self.variables.iter().enumerate() {
            let Some(name) = derivative.derivative_of else { continue };
            let state = self.variable_named(name).filter(|s| {
                s.kind == Type::Real && s.variability == Variability::Continuous && s.derivative_of.is_none()
            });
            if state.is_none() || derivative.kind != Type::Real {
                return Err(format!(
                    "{}: {} is the derivative of {name}, which is no continuous Real variable of this model (or is itself a derivative)",
                    self.name, derivative.name
                ));
            }
            if self.variables[..index].iter().any(|w| w.derivative_of == Some(name)) {
                return Err(format!("{}: {name} has two derivatives", self.name));
            }
        }
        for output in self.variables {
            let Dependencies::Knowns(names) = output.dependencies else { continue };
            let is_state = |name: &str| self.variables.iter().any(|d| d.derivative_of == Some(name));
            let known = |name: &&str| {
                self.variable_named(name).is_some_and(|v| v.causality == Causality::Input || is_state(v.name))
            };
            if let Some(name) = names.iter().find(|name| !known(name)) {
                return Err(format!(
                    "{}: {} depends on {name}, which is no input or continuous state of this model",
                    self.name, output.name
                ));
            }
        }
        for (j, category) in self.log_categories.iter().enumerate() {
            let taken = LogCategory::from_name(category.name).is_some()
                || self.log_categories[..j].iter().any(|c| c.name == category.name);
            if taken || j >= MAX_MODEL_LOG_CATEGORIES {
                return Err(format!(
                    "{}: log category {} is declared twice, is the exporter's, or is past the {MAX_MODEL_LOG_CATEGORIES} allowed",
                    self.name, category.name
                ));
            }
        }
        let values = Values::from_start_values(self.variables);
        (self.create)().validate(&values).map_err(|e| format!("{}: start values rejected: {e}", self.name))
    }
}

/// A minimal model declaration for the exporter's own unit tests.
#[cfg(test)]
pub(crate) mod test_support {
    use super::*;

    struct Inert;
    impl Model for Inert {
        fn do_step(&mut self, _: &mut Values, _: f64, _: f64) -> Result<(), String> {
            Ok(())
        }
    }

    const PROVENANCE: Provenance = crate::provenance!(tool = "test", copyright = "");

    /// A model "M" with `variables`, every capability and a model that does nothing.
    pub fn spec(variables: &'static [Variable]) -> ModelSpec {
        ModelSpec {
            name: "M",
            description: "",
            variables,
            units: &[],
            provenance: &PROVENANCE,
            default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 },
            capabilities: Capabilities::ALL,
            log_categories: &[],
            documentation_html: "",
            create: || Box::new(Inert),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::spec;
    use super::*;
    use crate::declare_variables;

    declare_variables! {
        enum Good {
            X = Variable::real("x", "a state").state_output("x0"),
            X0 = Variable::real("x0", "its initial value").parameter(0.5).fixed(),
        }
    }
    declare_variables! {
        enum Tunable {
            X = Variable::real("x", "a state").state_output("x0"),
            X0 = Variable::real("x0", "a tunable parameter").parameter(0.5),
        }
    }
    declare_variables! {
        enum Missing {
            X = Variable::real("x", "a state").state_output("nothing"),
        }
    }

    declare_variables! {
        enum WithState {
            DerX = Variable::real("der(x)", "its derivative").derivative_of("x"),
            X = Variable::real("x", "a state").state_output("x0"),
            X0 = Variable::real("x0", "its initial value").parameter(0.5).fixed(),
        }
    }
    declare_variables! {
        enum DerivativeOfNothing {
            DerX = Variable::real("der(x)", "a derivative of no variable").derivative_of("x"),
        }
    }
    declare_variables! {
        enum TwoDerivatives {
            X = Variable::real("x", "a state").state_output("x0"),
            X0 = Variable::real("x0", "its initial value").parameter(0.5).fixed(),
            A = Variable::real("a", "one derivative").derivative_of("x"),
            B = Variable::real("b", "another").derivative_of("x"),
        }
    }

    #[test]
    fn a_derivative_names_its_state_once() {
        let good = spec(WithState::VARIABLES);
        good.check_declaration().unwrap();
        assert_eq!(
            good.continuous_states(),
            [(WithState::X as u32, WithState::DerX as u32)],
            "{}",
            WithState::X0.name()
        );
        let nothing = spec(DerivativeOfNothing::VARIABLES).check_declaration().unwrap_err();
        let expected =
            format!("{} is the derivative of x, which is no continuous Real", DerivativeOfNothing::DerX.name());
        assert!(nothing.contains(&expected), "{nothing}");
        let two = spec(TwoDerivatives::VARIABLES).check_declaration().unwrap_err();
        let expected = format!("{} has two derivatives", TwoDerivatives::X.name());
        assert!(
            two.contains(&expected),
            "{two}: {} {} {}",
            TwoDerivatives::X0.name(),
            TwoDerivatives::A.name(),
            TwoDerivatives::B.name()
        );
        assert!(spec(Good::VARIABLES).continuous_states().is_empty());
    }

    declare_variables! {
        enum Feedthrough {
            DerX = Variable::real("der(x)", "its derivative").derivative_of("x"),
            X = Variable::real("x", "a state").state_output("x0"),
            X0 = Variable::real("x0", "its initial value").parameter(0.5).fixed(),
            U = Variable::real("u", "an input").input(0.0),
            W = Variable::real("w", "an input y does not read").input(0.0),
            Y = Variable::real("y", "x + u").output_of(&["u", "x"]),
            Z = Variable::real("z", "on a parameter").output_of(&["x0"]),
        }
    }

    #[test]
    fn an_output_depends_on_the_inputs_and_states_it_names() {
        let mut feedthrough = spec(Feedthrough::VARIABLES);
        let error = feedthrough.check_declaration().unwrap_err();
        let expected = format!("{} depends on x0, which is no input or continuous state", Feedthrough::Z.name());
        assert!(error.contains(&expected), "{error}");
        feedthrough.variables = &Feedthrough::VARIABLES[..Feedthrough::Z as usize];
        feedthrough.check_declaration().unwrap();
        // ModelStructure lists u and x (1-based indices in FMI 2.0, value
        // references in FMI 3.0), not w.
        let (x, u) = (Feedthrough::X as usize, Feedthrough::U as usize);
        let y = Feedthrough::Y as usize;
        let fmi2 = crate::fmi2::xml::model_description(&feedthrough);
        let listed = format!("<Unknown index=\"{}\" dependencies=\"{} {}\"/>", y + 1, x + 1, u + 1);
        assert!(fmi2.contains(&listed), "{fmi2}");
        let fmi3 = crate::fmi3::xml::model_description(&feedthrough);
        assert!(fmi3.contains(&format!("<Output valueReference=\"{y}\" dependencies=\"{x} {u}\"/>")), "{fmi3}");
        assert_ne!(
            crate::fmi2::xml::guid(&feedthrough),
            crate::fmi2::xml::guid(&ModelSpec {
                variables: &Feedthrough::VARIABLES[..y],
                ..spec(Feedthrough::VARIABLES)
            }),
            "{} {} {}",
            Feedthrough::DerX.name(),
            Feedthrough::X0.name(),
            Feedthrough::W.name()
        );
    }

    #[test]
    fn a_model_declares_its_own_log_categories_once_and_none_of_the_exporters() {
        const SAMPLES: ModelLogCategory = ModelLogCategory { name: "logSamples", description: "" };
        const CALLS: ModelLogCategory = ModelLogCategory { name: "logCalls", description: "" };
        let with = |log_categories| ModelSpec { log_categories, ..spec(Good::VARIABLES) };
        with(&[SAMPLES]).check_declaration().unwrap();
        assert!(with(&[SAMPLES, SAMPLES]).check_declaration().unwrap_err().contains("logSamples"));
        assert!(with(&[CALLS]).check_declaration().unwrap_err().contains("the exporter's"));
    }

    #[test]
    fn a_state_output_starts_from_a_fixed_parameter_of_its_type() {
        let good = spec(Good::VARIABLES);
        good.check_declaration().unwrap();
        let mut values = Values::from_start_values(good.variables);
        assert_eq!(values[Good::X], 0.0, "computed: no start value of its own");
        good.start_state_outputs(&mut values);
        assert_eq!(values[Good::X], 0.5, "{} starts from {}", Good::X.name(), Good::X0.name());
        let tunable = spec(Tunable::VARIABLES).check_declaration().unwrap_err();
        let expected = format!("{} starts from {}, which is no fixed parameter", Tunable::X.name(), Tunable::X0.name());
        assert!(tunable.contains(&expected), "{tunable}");
        let missing = spec(Missing::VARIABLES).check_declaration().unwrap_err();
        let expected = format!("{} starts from nothing, which is no fixed parameter", Missing::X.name());
        assert!(missing.contains(&expected), "{missing}");
    }
}
