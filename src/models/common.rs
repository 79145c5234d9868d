//! What the FMU adapters share: the variable declarations common to both
//! controller FMUs (declared once, so that the two present the same
//! interface for the same quantity), the conversions from the value store,
//! and the sample-and-hold behaviour of a controller FMU.

use crate::control::{self, ReferenceSample, SampleClock};
use crate::physics::FlexibleJointParams;
use flexjoint_dynamics::parameter::Parameter;
use fmi_exporter::engine::snapshot;
use fmi_exporter::{Interface, Model, ModelLogCategory, Values, Variable, VariableId};

// Measured plant state: named like the plant's outputs so that connecting
// the FMUs is name-to-name.
pub const MEASURED_Q1: Variable =
    Variable::real("q1", "Measured link angle q1").input(0.0).unit("rad").display_unit("deg");
pub const MEASURED_DQ1: Variable = Variable::real("dq1", "Measured link angular velocity").input(0.0).unit("rad/s");
pub const MEASURED_Q2: Variable =
    Variable::real("q2", "Measured motor angle q2").input(0.0).unit("rad").display_unit("deg");
pub const MEASURED_DQ2: Variable = Variable::real("dq2", "Measured motor angular velocity").input(0.0).unit("rad/s");

// Reference and its derivatives: named like the Reference FMU's outputs.
pub const REFERENCE_XD: Variable =
    Variable::real("xd", "Desired link angle").input(0.0).unit("rad").display_unit("deg");
pub const REFERENCE_DXD: Variable = Variable::real("dxd", "First time derivative of xd").input(0.0).unit("rad/s");
pub const REFERENCE_D2XD: Variable = Variable::real("d2xd", "Second time derivative of xd").input(0.0).unit("rad/s2");
pub const REFERENCE_D3XD: Variable = Variable::real("d3xd", "Third time derivative of xd").input(0.0).unit("rad/s3");
pub const REFERENCE_D4XD: Variable = Variable::real("d4xd", "Fourth time derivative of xd").input(0.0).unit("rad/s4");

pub const TORQUE: Variable =
    Variable::real("tau", "Applied motor torque: tau_cmd limited to +-tau_max").feedthrough_output().unit("N.m");
pub const TORQUE_COMMAND: Variable =
    Variable::real("tau_cmd", "Torque the law asks for, before the limit").feedthrough_output().unit("N.m");
pub const TORQUE_LIMIT: Variable =
    parameter(control::TORQUE_LIMIT, "Torque limit: the applied torque is clamped to +-tau_max").unit("N.m");
pub const SAMPLE_PERIOD: Variable = parameter(
    control::SAMPLE_PERIOD,
    "Sample period of the digital controller: 0 = evaluated at every call (direct feedthrough); \
     > 0 = sampled at start time + n Ts and held",
)
.fixed()
.unit("s")
.display_unit("ms");

// The plant model the law inverts; defaults equal the plant's so that model
// mismatch is a deliberate choice.
pub const MODEL_M: Variable = parameter(FlexibleJointParams::M, "Link mass assumed by the law").unit("kg");
pub const MODEL_L: Variable = parameter(FlexibleJointParams::L, "Centre-of-mass distance assumed by the law").unit("m");
pub const MODEL_G: Variable = parameter(FlexibleJointParams::G, "Gravity assumed by the law").unit("m/s2");
pub const MODEL_I: Variable =
    parameter(FlexibleJointParams::LINK_INERTIA, "Link inertia assumed by the law").unit("kg.m2");
pub const MODEL_J: Variable =
    parameter(FlexibleJointParams::MOTOR_INERTIA, "Motor inertia assumed by the law").unit("kg.m2");
pub const MODEL_K: Variable =
    parameter(FlexibleJointParams::STIFFNESS, "Joint stiffness assumed by the law").unit("N.m/rad");

/// The real, tunable FMU parameter of a parameter that flexjoint-dynamics
/// declares: its name, start value and bounds are taken from there.
pub const fn parameter(declared: Parameter, description: &'static str) -> Variable {
    let mut variable = Variable::real(declared.name, description).parameter(declared.default);
    if let Some(lower) = declared.lower {
        variable = if lower.exclusive { variable.above(lower.value) } else { variable.min(lower.value) };
    }
    if let Some(upper) = declared.upper {
        variable = if upper.exclusive { variable.below(upper.value) } else { variable.max(upper.value) };
    }
    variable
}

/// Which variables of an FMU hold the six plant parameters, by name (a
/// positional list would let I and J be swapped unnoticed).
pub struct PlantParameters<V> {
    pub m: V,
    pub l: V,
    pub g: V,
    pub link_inertia: V,
    pub motor_inertia: V,
    pub stiffness: V,
}

impl<V: VariableId> PlantParameters<V> {
    /// The plant parameters held in `values`.
    #[inline]
    pub fn read(&self, values: &Values) -> FlexibleJointParams {
        FlexibleJointParams {
            m: values[self.m],
            l: values[self.l],
            g: values[self.g],
            link_inertia: values[self.link_inertia],
            motor_inertia: values[self.motor_inertia],
            stiffness: values[self.stiffness],
        }
    }
}

/// A reference sample from the values of xd, dxd, d2xd, d3xd, d4xd.
pub fn reference_sample([xd, dxd, d2xd, d3xd, d4xd]: [f64; 5]) -> ReferenceSample {
    ReferenceSample { xd, dxd, d2xd, d3xd, d4xd }
}

/// The value-reference lists both controllers read, for the `Var` enum in
/// scope: each controller declares the shared variables (measured state,
/// reference, plant model) under the same enum names, so the lists are
/// written once, here.
macro_rules! shared_controller_ids {
    () => {
        const MEASURED_STATE: [Var; 4] = [Var::Q1, Var::Dq1, Var::Q2, Var::Dq2];
        const REFERENCE: [Var; 5] = [Var::Xd, Var::Dxd, Var::D2xd, Var::D3xd, Var::D4xd];
        const MODEL: PlantParameters<Var> = PlantParameters {
            m: Var::M,
            l: Var::L,
            g: Var::G,
            link_inertia: Var::I,
            motor_inertia: Var::J,
            stiffness: Var::Stiffness,
        };
    };
}
pub(crate) use shared_controller_ids;

/// What distinguishes one controller FMU from another: how it reads its
/// law from the value store and writes the law's outputs back.
pub trait ControlLawFmu: Send + 'static {
    /// The law with its parameters (gains, plant model, limits), as read
    /// from the value store: made again whenever a parameter changes, not
    /// at every evaluation.
    type Law: Send;
    /// The law the parameters in `values` describe.
    fn law(values: &Values) -> Self::Law;
    /// The sample period Ts (0 = evaluate at every call).
    fn sample_period(values: &Values) -> f64;
    /// Checks the law's parameters as a whole (gains, model, limits).
    fn validate(values: &Values) -> Result<(), String>;
    /// Evaluates `law` on the current inputs and stores its outputs.
    fn evaluate(law: &Self::Law, values: &mut Values);
    /// The law's directional derivative at the current inputs: the change
    /// of its outputs along the change `seed` of its inputs and
    /// [`ControlLawFmu::DIFFERENTIABLE_GAINS`], into `tangent` (both by
    /// value reference).
    fn tangent(law: &Self::Law, values: &Values, seed: &Values, tangent: &mut Values);
    /// The gains a host may differentiate the outputs with respect to.
    const DIFFERENTIABLE_GAINS: &'static [u32];
}

/// The measured state and the reference sample of a change `seed` of a
/// controller's inputs, from the value store's layout of the inputs.
pub fn input_tangent<V: VariableId>(seed: &Values, state: [V; 4], reference: [V; 5]) -> control::InputTangent {
    control::InputTangent { x: seed.read(state), r: reference_sample(seed.read(reference)) }
}

/// A controller FMU: the law evaluated whenever its sample clock says so
/// and its outputs held in between (the semantics: `control::sampling`).
///
/// With Ts > 0, a sample instant inside a step is evaluated by that step
/// from the inputs held over it. A sample instant at a communication point
/// is evaluated from the inputs the host sets there: as soon as the host
/// sets one (and again at every later set until the step), or, if it sets
/// none, by the step that starts there. Read there before any input is set,
/// the outputs still hold the previous sample, since the inputs of that
/// instant are not known yet; the first instant has no previous sample and
/// uses the inputs as they are.
///
/// In Model Exchange the host integrates and stops at events: with Ts > 0
/// each sample instant is a time event (`nextEventTime`), and the sample is
/// taken in event mode (`fmi2NewDiscreteStates`) from the inputs the host
/// has set by then; a later set in the same event mode takes it again, as
/// at a communication point in co-simulation. Between events the outputs
/// are held (the first instant, before any event, uses the inputs as they
/// are). With Ts = 0 the outputs follow the inputs at every read.
pub struct SampledController<L: ControlLawFmu> {
    interface: Interface,
    /// The law of the current parameters (`Model::parameters_changed`,
    /// which the exporter calls before anything is evaluated).
    law: Option<L::Law>,
    clock: SampleClock,
    /// The host set an input at the current communication point.
    inputs_set_here: bool,
    /// The host switched `logSamples` on; the messages not yet handed over.
    log_samples: bool,
    log: Vec<String>,
}

/// The controllers' own log category: when and from which inputs they
/// sample, to check a host's call order against the semantics above.
pub const SAMPLED_CONTROLLER_LOG: &[ModelLogCategory] = &[ModelLogCategory {
    name: "logSamples",
    description: "Each sample a sampled controller (Ts > 0) takes: its instant and which inputs it used",
}];

impl<L: ControlLawFmu> SampledController<L> {
    pub fn new() -> Self {
        Self {
            interface: Interface::CoSimulation,
            law: None,
            clock: SampleClock::new(0.0, 0.0),
            inputs_set_here: false,
            log_samples: false,
            log: Vec::new(),
        }
    }

    fn note(&mut self, message: impl FnOnce() -> String) {
        if self.log_samples {
            self.log.push(message());
        }
    }

    /// Evaluates the law on the inputs in `values`.
    #[inline]
    fn evaluate(&self, values: &mut Values) {
        if let Some(law) = &self.law {
            L::evaluate(law, values);
        }
    }

    /// The step of a sampled controller (Ts > 0), out of line so that a
    /// continuous one's step costs only the test.
    #[inline(never)]
    fn sample_over_step(&mut self, values: &mut Values, time: f64, step: f64) {
        let end = time + step;
        // Every instant sampled in this step (at its start or inside it)
        // sees the same held inputs, so one evaluation serves them all.
        if self.clock.has_instant_before(end) {
            self.evaluate(values);
            let (first, first_index) = (self.clock.next_instant(), self.clock.parts().2);
            self.clock.pass_instants_before(end);
            let count = self.clock.parts().2 - first_index;
            let last = self.clock.instant(first_index + count.saturating_sub(1));
            self.note(|| {
                let instants = if count > 1 {
                    format!(
                        "samples at t = {} to {} ({count})",
                        number_text::compact(first),
                        number_text::compact(last)
                    )
                } else {
                    format!("sample at t = {}", number_text::compact(first))
                };
                format!(
                    "{instants} taken for good from the inputs held over the step from t = {} to {}",
                    number_text::compact(time),
                    number_text::compact(end)
                )
            });
        }
        self.clock.pass_instants_before(end);
        self.inputs_set_here = false;
    }
}

impl<L: ControlLawFmu> Model for SampledController<L> {
    fn validate(&self, values: &Values) -> Result<(), String> {
        L::validate(values)
    }

    fn initialize(&mut self, values: &mut Values, time: f64) {
        self.clock = SampleClock::new(L::sample_period(values), time);
    }

    fn inputs_set(&mut self) {
        self.inputs_set_here = true;
    }

    fn parameters_changed(&mut self, values: &Values) {
        self.law = Some(L::law(values));
    }

    fn set_logging(&mut self, enabled: u64) {
        self.log_samples = enabled & 1 != 0;
    }

    fn drain_log(&mut self, out: &mut dyn FnMut(usize, &str)) {
        for message in self.log.drain(..) {
            out(0, &message);
        }
    }

    fn set_interface(&mut self, interface: Interface) {
        self.interface = interface;
    }

    fn update_outputs(&mut self, values: &mut Values, time: f64) {
        let clock = &self.clock;
        if clock.is_continuous() {
            self.evaluate(values);
        } else if self.interface == Interface::ModelExchange {
            // Held between events; before the first one the outputs follow
            // the inputs, as at the first instant in co-simulation.
            if clock.before_first_sample() {
                self.evaluate(values);
            }
        } else if clock.is_due(time) && (clock.before_first_sample() || self.inputs_set_here) {
            self.evaluate(values);
            let source = if self.inputs_set_here { "the inputs set at this point" } else { "the start values" };
            self.note(|| {
                format!(
                    "sample at t = {} from {source} (a later set before the step takes it again)",
                    number_text::compact(time)
                )
            });
        }
    }

    /// Model Exchange, event mode: samples if an instant is due (every
    /// instant up to `time` is then passed) or if the host set an input
    /// since the sample taken at this same instant.
    fn update_discrete_states(&mut self, values: &mut Values, time: f64) -> Option<f64> {
        if self.clock.is_continuous() {
            return None;
        }
        let again = self.inputs_set_here && self.clock.sampled_last_at(time);
        if self.clock.is_due(time) || again {
            self.evaluate(values);
            self.clock.pass_instants_until(time);
            let source = if again { "the inputs set again at this event" } else { "the inputs at this event" };
            self.note(|| format!("sample at t = {} (event mode) from {source}", number_text::compact(time)));
        }
        self.inputs_set_here = false;
        Some(self.clock.next_instant())
    }

    /// The law depends on the inputs only, not on time: with Ts = 0 the
    /// outputs computed before the step still hold; with Ts > 0 the step
    /// itself has taken every sample before its end, and one at its end
    /// waits for the inputs the host sets there, which mark the outputs
    /// stale again.
    fn outputs_current_after_step(&self) -> bool {
        true
    }

    fn do_step(&mut self, values: &mut Values, time: f64, step: f64) -> Result<(), String> {
        if self.clock.is_continuous() {
            // No sample instants: the outputs computed from these inputs hold.
            self.inputs_set_here = false;
        } else {
            self.sample_over_step(values, time, step);
        }
        Ok(())
    }

    /// The outputs follow the law's inputs where they are computed from the
    /// current inputs: with Ts = 0, and at a sample instant not yet taken
    /// for good (setting an input there takes the sample again). Between
    /// samples they hold the last sample, which no change of the current
    /// inputs or gains moves: the derivative is 0 there, what a host sees by
    /// perturbing an input. A host linearizing the sampled loop reads the
    /// law's gain at a sample instant (t0, or a communication point on the
    /// sample grid), or sets Ts = 0 for the continuous law. In Model
    /// Exchange a sample is taken only by an event (`fmi2NewDiscreteStates`),
    /// so the outputs follow the inputs only before the first one.
    fn directional_derivative(
        &self,
        values: &Values,
        time: f64,
        seed: &Values,
        tangent: &mut Values,
    ) -> Result<(), String> {
        let follows_inputs = self.clock.is_continuous()
            || match self.interface {
                Interface::CoSimulation => self.clock.is_due(time),
                Interface::ModelExchange => self.clock.before_first_sample(),
            };
        if follows_inputs && let Some(law) = &self.law {
            L::tangent(law, values, seed, tangent);
        }
        Ok(())
    }

    fn differentiable_parameters(&self) -> &'static [u32] {
        L::DIFFERENTIABLE_GAINS
    }

    /// The sample clock (period, first sample instant, next sample index)
    /// and whether the host set an input at this point.
    fn save_state(&self, out: &mut Vec<u8>) {
        snapshot::append(&(self.clock.parts(), self.inputs_set_here), out);
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let (parts, inputs_set_here): ((f64, f64, u64), bool) = snapshot::read(bytes, "the controller's state")?;
        if !(parts.0 >= 0.0 && parts.1.is_finite()) {
            return Err("the controller's sample clock in the FMU state is malformed".into());
        }
        self.clock = SampleClock::from_parts(parts);
        self.inputs_set_here = inputs_set_here;
        Ok(())
    }
}
