//! One instance of a model: the state machine, the value store, the checks
//! on every argument, and the messages to the host's logger. Safe Rust: the
//! C exports of each standard (`crate::fmi2::api`, `crate::fmi3::api`) turn
//! raw pointers into slices before calling in, through [`super::boundary`].
//!
//! Error policy (see the README): a call refused with `fmi2Error` because of
//! the call order or a bad argument has no effect at all, so the instance
//! keeps its state and its last good values and stays usable. A step whose
//! integration fails returns `fmi2Discard` and enters `StepFailed` with the
//! state as it was at the start of the step; an FMI 3.0 instance stays in
//! Step Mode instead, as FMI 3.0's `fmi3Discard` promises, unless the model
//! had completed the step (see [`Instance::do_step`]).

use super::access::{self, AccessTable};
use super::computed::ComputedValues;
use super::snapshot::{self, InstanceSnapshot};
use super::standard::Standard;
use super::state::{Function, InstanceState};
use super::status::Status;
use crate::ValueReference;
use crate::logging::{LogCategory, LogFilter};
use crate::model::{Interface, Model, ModelSpec, Values};
use crate::variables::{Causality, Initial, Type, Variability, Variable};
use std::ffi::{CString, c_char, c_void};

mod fmu_state;
mod host_value;
mod model_exchange;
mod step;
mod values;
pub use host_value::{BooleanValue, HostValue, IntegerValue, RealValue};
#[cfg(feature = "unchecked-floor")]
pub mod unchecked_floor;
pub use model_exchange::DiscreteStatesUpdate;

/// Written into every live instance and cleared when it is freed, so that a
/// pointer that is not one of our instances is refused instead of used.
pub const INSTANCE_MAGIC: u64 = u64::from_be_bytes(*b"FMIXINST");

/// How far a host's communication point may lie from the instance's time:
/// an absolute part for hosts that count time in integer nanoseconds (each
/// point rounded by up to 0.5 ns) and a relative part for the rounding of
/// floating-point sums of steps. A real mismatch is far larger.
pub fn time_tolerance(t: f64) -> f64 {
    1e-9 + 1e-12 * t.abs()
}

/// Where log messages go: the host's logger and its environment pointer.
#[derive(Clone, Copy)]
pub struct Logger {
    pub callback: LogCallback,
    pub environment: *mut c_void,
}

/// The host's logging function, in one of the two shapes the standards give it.
#[derive(Clone, Copy)]
pub enum LogCallback {
    /// Variadic, with the instance name and a format (FMI 2.0's
    /// `fmi2CallbackLogger`).
    Formatted(unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...)),
    /// The message as it is, no instance name (FMI 3.0's
    /// `fmi3LogMessageCallback`).
    Plain(unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char)),
}

impl Logger {
    /// Sends one message; to a formatted logger always through a `"%s"` format.
    pub fn send(&self, instance_name: &CString, status: Status, category: &str, message: &str) {
        let category = CString::new(category).unwrap_or_default();
        match self.callback {
            LogCallback::Formatted(callback) => {
                let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
                let format = c"%s";
                // SAFETY: the host promised a valid logger for the instance's
                // life; every string passed is a live, NUL-terminated CString.
                unsafe {
                    callback(
                        self.environment,
                        instance_name.as_ptr(),
                        status,
                        category.as_ptr(),
                        format.as_ptr() as *const c_char,
                        message.as_ptr(),
                    )
                }
            }
            LogCallback::Plain(callback) => {
                let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
                // SAFETY: as above.
                unsafe { callback(self.environment, status, category.as_ptr(), message.as_ptr()) }
            }
        }
    }
}

/// An FMU state handed to the host (`fmi2GetFMUstate`,
/// `fmi2DeSerializeFMUstate`): a snapshot in its serialized form. It belongs
/// to the instance that made it; the host's handle is the address of its
/// box, which is only ever compared with the instance's own states, never
/// dereferenced, so a foreign, stale or other instance's handle is refused
/// without being read.
pub struct FmuState {
    pub bytes: Vec<u8>,
}

pub struct Instance {
    pub(crate) magic: u64,
    pub(crate) spec: &'static ModelSpec,
    /// Co-simulation or Model Exchange, as the host asked in fmi2Instantiate.
    pub(crate) interface: Interface,
    /// The standard whose instantiation made the instance: its state
    /// machine and the names its messages use.
    standard: &'static Standard,
    /// The continuous states as (state, derivative) value references, in
    /// the order of the Model Exchange state vector.
    continuous_states: Box<[(ValueReference, ValueReference)]>,
    /// The model's GUID, which names its interface in FMU state snapshots.
    guid: String,
    name: CString,
    logger: Logger,
    filter: LogFilter,
    pub(crate) state: InstanceState,
    time: f64,
    last_successful_time: f64,
    /// The stop time the host declared in fmi2SetupExperiment, if any.
    stop_time: Option<f64>,
    pub(crate) values: Values,
    /// What the getters and setters check, by value reference.
    access: AccessTable,
    /// The values the model computes: what must be finite, and what a
    /// discarded step puts back.
    computed: ComputedValues,
    /// Outputs that depend on inputs or time (and the state derivatives)
    /// must be recomputed before the next read.
    outputs_stale: bool,
    /// Only the state derivatives must be recomputed before one of them is
    /// read (Model Exchange reads them all the time; a co-simulation host
    /// rarely does, so a step or a new input leaves them to be computed
    /// when asked for, not on every step).
    derivatives_stale: bool,
    /// Some output depends directly on the inputs (declared with
    /// [`Dependencies::on_inputs`](crate::Dependencies::on_inputs)), so setting an input makes the outputs
    /// stale; otherwise only a parameter does. (A state derivative depends
    /// on the inputs too, through `derivatives_stale`.)
    inputs_feed_through: bool,
    /// A variable of the store that is not finite, as found when the
    /// outputs were last brought up to date: while there is one, nothing is
    /// read and no step is taken.
    non_finite: Option<ValueReference>,
    model: ModelSlot,
    /// The model's [`Model::outputs_current_after_step`], asked once per
    /// model made.
    outputs_current_after_step: bool,
    /// The FMU states this instance handed out and the host has not freed;
    /// those left are freed with the instance. Boxed: the address of each
    /// box is the host's handle and must not move when the vector grows.
    #[allow(clippy::vec_box)]
    fmu_states: Vec<Box<FmuState>>,
}

// SAFETY: the only non-Send field is the host's environment pointer, which
// this code never dereferences; it is handed back to the host's logger.
unsafe impl Send for Instance {}

/// The instance's model, with the one notification that setters defer:
/// that inputs were set ([`Model::inputs_set`]). A setter only notes it, so
/// that it runs no model code (which could panic) outside the guarded path;
/// the model hears of it before anything else it is asked, so it cannot
/// tell the difference.
struct ModelSlot {
    model: Box<dyn Model>,
    /// Inputs were set since the model was last called.
    inputs_set: bool,
}

impl ModelSlot {
    /// The model, told first of the inputs set since its last call.
    #[inline]
    fn get(&mut self) -> &mut dyn Model {
        if self.inputs_set {
            self.inputs_set = false;
            self.model.inputs_set();
        }
        &mut *self.model
    }

    /// The model, for what it declares of itself (which no input changes).
    #[inline]
    fn declared(&self) -> &dyn Model {
        &*self.model
    }
}

/// What a discarded step left of the model's own state (anything not in the
/// value store).
#[derive(Clone, Copy, PartialEq, Eq)]
enum ModelAfterDiscard {
    /// The step was refused before it ran, or by the model, which then
    /// changed nothing ([`Model::do_step`]).
    Unchanged,
    /// The model completed the step, whose results were found not finite.
    MayHaveMoved,
}

/// A new model in its initial state, told which interface it serves.
fn fresh_model(spec: &ModelSpec, interface: Interface) -> Box<dyn Model> {
    let mut model = (spec.create)();
    model.set_interface(interface);
    model
}

impl Instance {
    /// An instance of `spec` for `interface`, made by `standard`'s
    /// instantiation (whose state machine and names it keeps).
    pub fn with_interface(
        spec: &'static ModelSpec,
        interface: Interface,
        standard: &'static Standard,
        guid: String,
        name: CString,
        logger: Logger,
        logging_on: bool,
    ) -> Self {
        let mut instance = Self {
            magic: INSTANCE_MAGIC,
            spec,
            interface,
            standard,
            continuous_states: spec.continuous_states().into(),
            guid,
            name,
            logger,
            filter: LogFilter::at_instantiation(logging_on, spec.log_categories.len()),
            state: InstanceState::Instantiated,
            time: 0.0,
            last_successful_time: 0.0,
            stop_time: None,
            values: Values::from_start_values(spec.variables),
            access: AccessTable::of(spec),
            computed: ComputedValues::of(spec),
            outputs_stale: true,
            derivatives_stale: true,
            inputs_feed_through: spec.variables.iter().any(|v| v.dependencies.on_inputs()),
            non_finite: None,
            model: ModelSlot { model: fresh_model(spec, interface), inputs_set: false },
            outputs_current_after_step: false,
            fmu_states: Vec::new(),
        };
        instance.settle_model();
        instance
    }

    /// Makes `model` (fresh, or restored from an FMU state) the instance's,
    /// on the values now in the store.
    fn install(&mut self, model: Box<dyn Model>) {
        // Inputs set before belong to the model replaced (or, restored, to
        // the model's saved state).
        self.model = ModelSlot { model, inputs_set: false };
        self.settle_model();
    }

    /// Tells a model just made what it is to know before anything else: the
    /// log categories on and the parameters.
    fn settle_model(&mut self) {
        let model = self.model.get();
        model.set_logging(self.filter.model_mask());
        model.parameters_changed(&self.values);
        self.outputs_current_after_step = model.outputs_current_after_step();
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn log(&self, status: Status, category: LogCategory, message: &str) {
        if self.filter.enabled(category) {
            self.logger.send(&self.name, status, category.name(), message);
        }
    }

    /// Logs `message` as the reason for refusing `function` and returns
    /// an error.
    pub fn error(&self, function: Function, message: &str) -> Status {
        self.log(Status::Error, LogCategory::Error, &format!("{}: {message}", self.function_name(function)));
        Status::Error
    }

    /// The standard the instance was made by, which names everything its
    /// messages mention.
    #[inline]
    pub fn standard(&self) -> &'static Standard {
        self.standard
    }

    /// The C name of `function` in the instance's standard.
    pub fn function_name(&self, function: Function) -> &'static str {
        self.standard().function(function)
    }

    /// The state machine's verdict on calling `function` now.
    #[inline]
    pub fn admit(&self, function: Function) -> Result<(), Status> {
        if self.allows(function) { Ok(()) } else { Err(self.refuse_in_state(function)) }
    }

    /// Whether the state machine allows `function` now.
    #[inline]
    pub(crate) fn allows(&self, function: Function) -> bool {
        // `function` is a constant at every call site, so the interface test
        // folds away for the common functions, and the state table's row is
        // one load.
        self.standard.states.allows(function, self.state) && function.interface().is_none_or(|i| i == self.interface)
    }

    /// Whether calls are traced (category logCalls).
    #[inline]
    pub fn tracing(&self) -> bool {
        self.filter.enabled(LogCategory::Calls)
    }

    /// Traces a finished call: its arguments, the state it was made in and
    /// the status it returned, which the message also carries.
    #[cold]
    #[inline(never)]
    pub fn trace_call(&self, function: Function, state: InstanceState, arguments: &str, status: Status) {
        let standard = self.standard();
        let message = format!(
            "{}({arguments}) in state {} -> {}",
            standard.function(function),
            standard.state(state),
            standard.status(status)
        );
        self.log(status, LogCategory::Calls, &message);
    }

    #[cold]
    #[inline(never)]
    fn refuse_in_state(&self, function: Function) -> Status {
        match function.interface() {
            Some(interface) if interface != self.interface => self.error(
                function,
                &format!(
                    "a {} function, and this instance was made for {} ({})",
                    interface.name(),
                    self.interface.name(),
                    self.standard().interface_chosen_by()
                ),
            ),
            _ => self.error(function, &format!("not allowed in state {}", self.standard().state(self.state))),
        }
    }

    /// Marks the instance unusable after an internal error.
    pub fn fatal(&mut self, function: Function, what: &str) -> Status {
        self.state = InstanceState::Fatal;
        self.log(
            Status::Fatal,
            LogCategory::Error,
            &format!("{}: internal error ({what}); the instance can no longer be used", self.function_name(function)),
        );
        Status::Fatal
    }

    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Status {
        let mut filter = self.filter;
        if categories.is_empty() {
            filter.set_all(logging_on);
        }
        for name in categories {
            if let Some(category) = LogCategory::from_name(name) {
                filter.set(category, logging_on);
            } else if let Some(j) = self.spec.log_categories.iter().position(|c| c.name == *name) {
                filter.set_model(j, logging_on);
            } else {
                let exporters = LogCategory::ALL.iter().map(|c| c.name());
                let known: Vec<_> = exporters.chain(self.spec.log_categories.iter().map(|c| c.name)).collect();
                return self.error(
                    Function::SetDebugLogging,
                    &format!("unknown log category \"{name}\" (declared: {})", known.join(", ")),
                );
            }
        }
        self.filter = filter;
        self.model.get().set_logging(filter.model_mask());
        Status::OK
    }

    /// Passes the model's own messages to the host's logger, if any of its
    /// categories is on (they are debug messages: status fmi2OK).
    fn forward_model_log(&mut self) {
        if self.filter.model_mask() == 0 {
            return;
        }
        let (logger, name, categories) = (self.logger, &self.name, self.spec.log_categories);
        self.model.get().drain_log(&mut |j, message| {
            if let Some(category) = categories.get(j) {
                logger.send(name, Status::OK, category.name, message);
            }
        });
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Status {
        let function = Function::SetupExperiment;
        if !start_time.is_finite() {
            return self.error(function, &format!("startTime {} is not finite", number_text::compact(start_time)));
        }
        if let Some(stop) = stop_time
            && !(stop.is_finite() && stop >= start_time)
        {
            return self.error(
                function,
                &format!(
                    "stopTime {} is not a finite time at or after startTime {}",
                    number_text::compact(stop),
                    number_text::compact(start_time)
                ),
            );
        }
        if let Err(message) = self.model.get().setup_experiment(tolerance) {
            return self.error(function, &message);
        }
        self.time = start_time;
        self.last_successful_time = start_time;
        self.stop_time = stop_time;
        Status::OK
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.state = InstanceState::InitializationMode;
        self.outputs_stale = true;
        Status::OK
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        if let Err(message) = self.model.get().validate(&self.values) {
            return self.error(Function::ExitInitializationMode, &message);
        }
        self.spec.start_state_outputs(&mut self.values);
        self.model.get().initialize(&mut self.values, self.time);
        self.forward_model_log();
        self.outputs_stale = true;
        self.state = match self.interface {
            Interface::CoSimulation => InstanceState::StepComplete,
            // The host then takes the discrete changes at the start time
            // (fmi2NewDiscreteStates) before it integrates.
            Interface::ModelExchange => InstanceState::EventMode,
        };
        Status::OK
    }

    pub fn terminate(&mut self) -> Status {
        self.state = InstanceState::Terminated;
        Status::OK
    }

    /// Back to the state right after instantiation, keeping the logger, the
    /// log filter and the FMU states (a host may restore one after a reset).
    pub fn reset(&mut self) -> Status {
        self.state = InstanceState::Instantiated;
        self.time = 0.0;
        self.last_successful_time = 0.0;
        self.stop_time = None;
        self.values = Values::from_start_values(self.spec.variables);
        self.install(fresh_model(self.spec, self.interface));
        self.outputs_stale = true;
        self.non_finite = None;
        Status::OK
    }
}
