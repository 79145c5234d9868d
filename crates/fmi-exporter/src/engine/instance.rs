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
use crate::variables::{Causality, Initial, Type, Variability, Variable, format_number};
use std::ffi::{CString, c_char, c_int, c_void};

mod model_exchange;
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

/// How the values of one FMI type travel between the host's C arrays and
/// the value store. Getters and setters are generic over it, so each type
/// gets its own specialised loop with no per-value dispatch.
pub trait HostValue {
    /// The C type of the host's array.
    type C: Copy;
    const KIND: Type;
    fn to_store(value: Self::C) -> f64;
    fn from_store(value: f64) -> Self::C;
    /// The value as text, for the call trace.
    fn text(value: Self::C) -> String;
}

pub struct RealValue;
pub struct IntegerValue;
pub struct BooleanValue;

impl HostValue for RealValue {
    type C = f64;
    const KIND: Type = Type::Real;
    fn to_store(value: f64) -> f64 {
        value
    }
    fn from_store(value: f64) -> f64 {
        value
    }
    fn text(value: f64) -> String {
        format_number(value)
    }
}

impl HostValue for IntegerValue {
    type C = c_int;
    const KIND: Type = Type::Integer;
    fn to_store(value: c_int) -> f64 {
        value as f64
    }
    fn from_store(value: f64) -> c_int {
        value as c_int
    }
    fn text(value: c_int) -> String {
        value.to_string()
    }
}

impl HostValue for BooleanValue {
    type C = c_int;
    const KIND: Type = Type::Boolean;
    /// Any non-zero C int is true.
    fn to_store(value: c_int) -> f64 {
        if value != 0 { 1.0 } else { 0.0 }
    }
    fn from_store(value: f64) -> c_int {
        if value != 0.0 { 1 } else { 0 }
    }
    fn text(value: c_int) -> String {
        value.to_string()
    }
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
            return self.error(function, &format!("startTime {} is not finite", format_number(start_time)));
        }
        if let Some(stop) = stop_time
            && !(stop.is_finite() && stop >= start_time)
        {
            return self.error(
                function,
                &format!(
                    "stopTime {} is not a finite time at or after startTime {}",
                    format_number(stop),
                    format_number(start_time)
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

    /// Looks up `vr` and checks that it is of the type the caller uses.
    /// On the hot path of every getter and setter: the refusal is out of line.
    #[inline]
    fn lookup(&self, function: Function, vr: ValueReference, kind: Type) -> Result<&'static Variable, Status> {
        match self.spec.variable(vr) {
            Some(variable) if variable.kind == kind => Ok(variable),
            found => Err(self.refuse_lookup(function, vr, kind, found)),
        }
    }

    #[cold]
    #[inline(never)]
    fn refuse_lookup(&self, function: Function, vr: ValueReference, kind: Type, found: Option<&Variable>) -> Status {
        let message = match found {
            // A standard that declares the independent variable `time`
            // numbers it after the declared ones (FMI 3.0).
            None if self.standard.time_after_declared_variables => format!(
                "value reference {vr} does not exist in {} (valid: 0 to {}, and {} for time)",
                self.spec.name,
                self.spec.variables.len().saturating_sub(1),
                self.spec.variables.len()
            ),
            None => format!(
                "value reference {vr} does not exist in {} (valid: 0 to {})",
                self.spec.name,
                self.spec.variables.len().saturating_sub(1)
            ),
            Some(variable) => {
                format!(
                    "value reference {vr} ({}) is of type {}, not {}",
                    variable.name,
                    variable.kind.name(),
                    kind.name()
                )
            }
        };
        self.error(function, &message)
    }

    /// Brings every computed value up to date, the state derivatives too.
    #[inline]
    fn refresh_outputs(&mut self) {
        if self.outputs_stale || self.derivatives_stale {
            self.compute_outputs();
        }
    }

    /// Marks the state derivatives (if the model has any) as to be computed
    /// before one is read.
    #[inline]
    fn derivatives_changed(&mut self) {
        self.derivatives_stale = !self.continuous_states.is_empty();
    }

    /// The body of [`Self::refresh_outputs`], out of line so that a call
    /// with the outputs up to date costs only the test.
    #[inline(never)]
    fn compute_outputs(&mut self) {
        if self.state == InstanceState::InitializationMode {
            self.spec.start_state_outputs(&mut self.values);
        }
        self.model.get().update_outputs(&mut self.values, self.time);
        self.forward_model_log();
        self.outputs_stale = false;
        self.derivatives_stale = false;
        self.non_finite = self.first_non_finite();
    }

    /// The common case of a getter, with nothing but its checks: `function`
    /// allowed, calls not traced, the outputs up to date and finite, and
    /// `vrs` naming variables of type `T` but no state derivative; then
    /// reads them into `out` (of the same length) as [`Self::get`] does and
    /// returns true. Otherwise returns false having done nothing, and the
    /// caller takes [`Self::get`], which decides and says why. The C API
    /// runs this outside its unwinding guard: it calls no model code, and
    /// nothing in it can panic.
    #[inline(always)]
    pub fn read_fast_path<T: HostValue>(&self, function: Function, vrs: &[ValueReference], out: &mut [T::C]) -> bool {
        let ready = self.allows(function) && !self.tracing() && !self.outputs_stale && self.non_finite.is_none();
        match self.access.readable(vrs, T::KIND) {
            Some(flags) if ready && flags & access::DERIVATIVE == 0 => {
                self.copy_out::<T>(vrs, out);
                true
            }
            _ => false,
        }
    }

    /// Copies the values of `vrs`, which [`AccessTable::readable`] has
    /// found, into `out`.
    #[inline(always)]
    fn copy_out<T: HostValue>(&self, vrs: &[ValueReference], out: &mut [T::C]) {
        let values = self.values.as_slice();
        debug_assert_eq!(values.len(), self.access.variable_count());
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            // SAFETY: `readable` found every vr in the table, which has an
            // entry for each value of the store (both are made from the
            // declaration, and the store never changes length).
            *slot = T::from_store(unsafe { *values.get_unchecked(vr as usize) });
        }
    }

    /// Reads the values of `vrs` into `out` (of the same length).
    #[inline(always)]
    pub fn get<T: HostValue>(&mut self, function: Function, vrs: &[ValueReference], out: &mut [T::C]) -> Status {
        // All references are checked before anything is written.
        let Some(flags) = self.access.readable(vrs, T::KIND) else {
            return self.refuse_get(function, vrs, T::KIND);
        };
        // The state derivatives are computed only when one is asked for.
        let derivative_asked = flags & access::DERIVATIVE != 0;
        if !vrs.is_empty() && (self.outputs_stale || (derivative_asked && self.derivatives_stale)) {
            self.compute_outputs();
        }
        // No output is handed out while one is not finite: it is either
        // asked for, or the others were computed along with it.
        if let Some(vr) = self.non_finite
            && !vrs.is_empty()
        {
            return self.refuse_non_finite(function, vr);
        }
        let values = self.values.as_slice();
        // A state derivative is checked only when asked for (see
        // `ComputedValues`); every other value is finite here.
        if derivative_asked && let Some(&vr) = vrs.iter().find(|&&vr| !values[vr as usize].is_finite()) {
            return self.refuse_non_finite(function, vr);
        }
        self.copy_out::<T>(vrs, out);
        Status::OK
    }

    /// Why [`AccessTable::readable`] refused `vrs`: the first of them that
    /// is no variable of type `kind`.
    #[cold]
    #[inline(never)]
    fn refuse_get(&self, function: Function, vrs: &[ValueReference], kind: Type) -> Status {
        vrs.iter().find_map(|&vr| self.lookup(function, vr, kind).err()).unwrap_or(Status::Error)
    }

    /// The first variable in the store that is not finite, if any. Inputs
    /// and parameters are checked when set, so this finds a computed output
    /// that the model could not compute (absurd inputs or parameters).
    #[inline]
    fn first_non_finite(&self) -> Option<ValueReference> {
        self.computed.first_non_finite(self.values.as_slice())
    }

    /// Why `vr` could not be computed: its value and what it was computed
    /// from (the inputs, largest first, or the time and the parameters).
    #[cold]
    #[inline(never)]
    fn non_finite_reason(&self, vr: ValueReference) -> String {
        let values = self.values.as_slice();
        let name = self.spec.variable(vr).map_or("?", |v| v.name);
        let mut inputs: Vec<(&str, f64)> = self
            .spec
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .map(|v| (v.name, values[v.value_reference as usize]))
            .collect();
        let source = if inputs.is_empty() {
            format!("at t = {} from the parameters", format_number(self.time))
        } else {
            inputs.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            let listed: Vec<String> = inputs.iter().map(|(n, v)| format!("{n} = {}", format_number(*v))).collect();
            format!("from the inputs {} (largest first)", listed.join(", "))
        };
        format!(
            "{name} cannot be computed {source}: it came out as {}; these values are beyond what the model \
             can compute, so set smaller ones",
            format_number(values[vr as usize])
        )
    }

    #[cold]
    #[inline(never)]
    fn refuse_non_finite(&self, function: Function, vr: ValueReference) -> Status {
        self.error(function, &format!("{}; nothing was read", self.non_finite_reason(vr)))
    }

    /// Whether a host may name `variable` as a known of
    /// `fmi2GetDirectionalDerivative`: an input, a continuous state, or a
    /// parameter the model differentiates with respect to.
    fn is_known(&self, variable: &Variable) -> bool {
        variable.causality == Causality::Input
            || self.is_state(variable)
            || (variable.causality == Causality::Parameter
                && self.model.declared().differentiable_parameters().contains(&variable.value_reference))
    }

    /// Whether `variable` is a continuous state (a derivative names it).
    fn is_state(&self, variable: &Variable) -> bool {
        self.spec.variables.iter().any(|d| d.derivative_of == Some(variable.name))
    }

    /// Whether a host may name `variable` as an unknown: an output, or the
    /// derivative of a state.
    fn is_unknown(&self, variable: &Variable) -> bool {
        variable.causality == Causality::Output || variable.derivative_of.is_some()
    }

    /// The directional derivatives of the `unknowns` along the change
    /// `seed` (one per known) of the `knowns`, into `out` (one per unknown),
    /// at the current values. Every argument is checked before anything is
    /// computed; a refused call writes nothing.
    pub fn directional_derivative(
        &mut self,
        function: Function,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let knowns_text = || {
            let names: Vec<&str> = self
                .spec
                .variables
                .iter()
                .filter(|v| v.kind == Type::Real && self.is_known(v))
                .map(|v| v.name)
                .collect();
            if names.is_empty() { "none".to_string() } else { names.join(", ") }
        };
        for (i, &vr) in knowns.iter().enumerate() {
            let variable = match self.lookup(function, vr, Type::Real) {
                Ok(variable) => variable,
                Err(status) => return status,
            };
            if !self.is_known(variable) {
                return self.error(
                    function,
                    &format!(
                        "vKnown_ref[{i}] = {vr} ({}) is not an input, a continuous state or a parameter {} is \
                         differentiated with respect to (knowns: {})",
                        variable.name,
                        self.spec.name,
                        knowns_text()
                    ),
                );
            }
            if knowns[..i].contains(&vr) {
                return self.error(function, &format!("vKnown_ref[{i}] = {vr} ({}) is listed twice", variable.name));
            }
            if !seed[i].is_finite() {
                return self.error(
                    function,
                    &format!("dvKnown[{i}] = {} (for {}) is not finite", format_number(seed[i]), variable.name),
                );
            }
        }
        for (i, &vr) in unknowns.iter().enumerate() {
            let variable = match self.lookup(function, vr, Type::Real) {
                Ok(variable) => variable,
                Err(status) => return status,
            };
            if !self.is_unknown(variable) {
                let unknowns: Vec<&str> =
                    self.spec.variables.iter().filter(|v| self.is_unknown(v)).map(|v| v.name).collect();
                return self.error(
                    function,
                    &format!(
                        "vUnknown_ref[{i}] = {vr} ({}) is not an output or the derivative of a state (unknowns: {})",
                        variable.name,
                        unknowns.join(", ")
                    ),
                );
            }
        }
        if unknowns.is_empty() {
            return Status::OK;
        }
        self.refresh_outputs();
        if let Some(vr) = self.non_finite {
            return self.refuse_non_finite(function, vr);
        }
        let count = self.spec.variables.len();
        let mut direction = Values::from_slice(&vec![0.0; count]);
        for (&vr, &dv) in knowns.iter().zip(seed) {
            direction.as_mut_slice()[vr as usize] = dv;
        }
        let mut tangent = Values::from_slice(&vec![0.0; count]);
        if let Err(message) = self.model.get().directional_derivative(&self.values, self.time, &direction, &mut tangent)
        {
            return self.error(function, &message);
        }
        self.forward_model_log();
        let tangent = tangent.as_slice();
        if let Some(&vr) = unknowns.iter().find(|&&vr| !tangent[vr as usize].is_finite()) {
            let name = self.spec.variable(vr).map_or("?", |v| v.name);
            return self.error(
                function,
                &format!(
                    "the derivative of {name} came out as {}: the seeds or the current values are beyond what \
                     the model can differentiate",
                    format_number(tangent[vr as usize])
                ),
            );
        }
        for (slot, &vr) in out.iter_mut().zip(unknowns) {
            *slot = tangent[vr as usize];
        }
        Status::OK
    }

    /// Why [`AccessTable::settable`] refused `incoming` for `vrs`: the
    /// checks of [`Self::set`] in full, on the declarations, up to the
    /// first value that fails one, for the message.
    #[cold]
    #[inline(never)]
    fn refuse_set<T: HostValue>(&self, function: Function, vrs: &[ValueReference], incoming: &[T::C]) -> Status {
        for (&vr, &value) in vrs.iter().zip(incoming) {
            let value = T::to_store(value);
            let variable = match self.lookup(function, vr, T::KIND) {
                Ok(variable) => variable,
                Err(status) => return status,
            };
            if !access::settable_in(variable, self.state) {
                return self.refuse_setting(function, variable);
            }
            if let Err(reason) = variable.check(value) {
                return self.error(function, &format!("{reason}; the value was not applied"));
            }
        }
        self.error(function, "the values were refused")
    }

    #[cold]
    #[inline(never)]
    fn refuse_setting(&self, function: Function, variable: &Variable) -> Status {
        let reason = if let Some(parameter) = variable.initial_value_from {
            format!(
                "{} is computed by the model and cannot be set; its initial value is the parameter {parameter}",
                variable.name
            )
        } else if variable.initial == Some(Initial::Calculated) {
            format!("{} is computed by the model and cannot be set", variable.name)
        } else if variable.variability == Variability::Tunable && self.state == InstanceState::ContinuousTimeMode {
            format!(
                "{} is a tunable parameter, which can be set in event mode ({}) but not in continuous-time mode",
                variable.name,
                self.function_name(Function::EnterEventMode)
            )
        } else {
            let state = self.standard().state(self.state);
            format!("{} can only be set before initialization ends (state is {state})", variable.name)
        };
        self.error(function, &reason)
    }

    /// The common case of a setter, with nothing but its checks: `function`
    /// allowed, calls not traced, and `vrs` naming no parameter but
    /// variables of type `T` that a host may set now to the values beside
    /// them in `incoming` (of the same length); then stores them as
    /// [`Self::set`] does and returns true. Otherwise returns false having
    /// done nothing, and the caller takes [`Self::set`], which decides and
    /// says why. The C API runs this outside its unwinding guard: it calls
    /// no model code (the model hears of the inputs at its next call, see
    /// `ModelSlot`), and nothing in it can panic.
    #[inline(always)]
    pub fn write_fast_path<T: HostValue>(
        &mut self,
        function: Function,
        vrs: &[ValueReference],
        incoming: &[T::C],
    ) -> bool {
        if !self.allows(function) || self.tracing() {
            return false;
        }
        let wanted = access::state_bit(self.state) | access::kind_bit(T::KIND);
        let as_stored = incoming.iter().map(|&value| T::to_store(value));
        let stored = self.access.store_inputs(self.values.as_mut_slice(), vrs, as_stored, wanted, T::KIND);
        if stored && !vrs.is_empty() {
            self.note_set(access::INPUT);
        }
        stored
    }

    /// Stores `incoming` (of the same length as `vrs`) after checking all.
    #[inline(always)]
    pub fn set<T: HostValue>(&mut self, function: Function, vrs: &[ValueReference], incoming: &[T::C]) -> Status {
        let wanted = access::state_bit(self.state) | access::kind_bit(T::KIND);
        // Every value is checked before any is stored: a refused call
        // changes nothing.
        let as_stored = incoming.iter().map(|&value| T::to_store(value));
        let Some(flags) = self.access.settable(vrs, as_stored, wanted, T::KIND) else {
            return self.refuse_set::<T>(function, vrs, incoming);
        };
        let parameter_changed = flags & access::PARAMETER != 0;
        // Parameters set after initialization are checked together at once;
        // before that, only when initialization mode is left.
        let check_now =
            parameter_changed && matches!(self.state, InstanceState::StepComplete | InstanceState::EventMode);
        let previous = check_now.then(|| self.values.clone());
        self.store::<T>(vrs, incoming);
        if let Some(previous) = previous
            && let Err(message) = self.model.get().validate(&self.values)
        {
            self.values = previous;
            return self.error(function, &format!("{message}; the change was not applied"));
        }
        if parameter_changed {
            self.model.get().parameters_changed(&self.values);
        }
        self.note_set(flags);
        Status::OK
    }

    /// Stores `incoming` for `vrs`, which [`AccessTable::settable`] has
    /// found.
    #[inline(always)]
    fn store<T: HostValue>(&mut self, vrs: &[ValueReference], incoming: &[T::C]) {
        let values = self.values.as_mut_slice();
        debug_assert_eq!(values.len(), self.access.variable_count());
        for (&vr, &value) in vrs.iter().zip(incoming) {
            // SAFETY: `settable` found every vr in the table, which has an
            // entry for each value of the store (both are made from the
            // declaration, and the store never changes length).
            unsafe { *values.get_unchecked_mut(vr as usize) = T::to_store(value) };
        }
    }

    /// What a stored set of values with the [`AccessTable`] flags `flags`
    /// makes stale, and the model to be told of new inputs.
    #[inline(always)]
    fn note_set(&mut self, flags: u32) {
        let (parameter_changed, input_set) = (flags & access::PARAMETER != 0, flags & access::INPUT != 0);
        if input_set {
            self.model.inputs_set = true;
            self.derivatives_changed();
        }
        if parameter_changed || (input_set && self.inputs_feed_through) {
            self.outputs_stale = true;
        }
    }

    #[inline(always)]
    pub fn do_step(&mut self, current_communication_point: f64, step: f64) -> Status {
        let end = current_communication_point + step;
        // Comparisons that NaN and the infinities fail (the time is finite).
        let valid = step > 0.0
            && step <= f64::MAX
            && (current_communication_point - self.time).abs() <= time_tolerance(self.time)
            && self.stop_time.is_none_or(|stop| end <= stop + time_tolerance(stop));
        if !valid {
            return self.refuse_step(current_communication_point, step);
        }
        // Bring feedthrough outputs up to date so that what the step starts
        // from is what the host could have read (the state derivatives are
        // not part of that: the step computes its own).
        if self.outputs_stale {
            self.compute_outputs();
        }
        self.computed.keep(self.values.as_slice());
        // A step refused before it ran, or by the model (which then changed
        // nothing), leaves the model as it was; one the model completed but
        // whose results are not finite may have moved the model's own state.
        let outcome = match self.non_finite {
            Some(vr) => Err((self.non_finite_reason(vr), ModelAfterDiscard::Unchanged)),
            None => match self.model.get().do_step(&mut self.values, current_communication_point, step) {
                Err(message) => Err((message, ModelAfterDiscard::Unchanged)),
                Ok(()) => {
                    self.forward_model_log();
                    // What the step computed must be finite too.
                    self.first_non_finite()
                        .map_or(Ok(()), |vr| Err((self.non_finite_reason(vr), ModelAfterDiscard::MayHaveMoved)))
                }
            },
        };
        match outcome {
            Ok(()) => {
                self.time = current_communication_point + step;
                self.last_successful_time = self.time;
                // The store was just found finite.
                self.non_finite = None;
                self.outputs_stale = !self.outputs_current_after_step;
                self.derivatives_changed();
                Status::OK
            }
            Err((message, model)) => self.discard_step(current_communication_point, step, &message, model),
        }
    }

    /// Why [`Self::do_step`] refuses its arguments (out of line: the step's
    /// checks are on the hot path, the messages are not).
    #[cold]
    #[inline(never)]
    fn refuse_step(&self, current_communication_point: f64, step: f64) -> Status {
        let function = Function::DoStep;
        if !(step > 0.0 && step.is_finite()) {
            return self.error(
                function,
                &format!("communicationStepSize {} must be positive and finite", format_number(step)),
            );
        }
        let end = current_communication_point + step;
        match self.stop_time {
            _ if !current_communication_point.is_finite()
                || (current_communication_point - self.time).abs() > time_tolerance(self.time) =>
            {
                self.error(
                    function,
                    &format!(
                        "currentCommunicationPoint {} is not the instance's time {}",
                        format_number(current_communication_point),
                        format_number(self.time)
                    ),
                )
            }
            Some(stop) => self.error(
                function,
                &format!(
                    "the step would end at {}, after the stopTime {} declared in {}",
                    format_number(end),
                    format_number(stop),
                    self.function_name(Function::SetupExperiment)
                ),
            ),
            None => self.error(function, "the step was refused"),
        }
    }

    /// A step that did not happen: the values the model computes are put
    /// back. FMI 2.0 then enters step failed (`fmi2Discard`). FMI 3.0's
    /// `fmi3Discard` says the FMU is as it was before the call and the
    /// computation may go on, so an FMI 3.0 instance stays in Step Mode,
    /// where a host may step again (shorter, or with other inputs); but
    /// if the model had completed the step, its own state may have moved on
    /// and the instance is not as before: `fmi3Error`, and step failed until
    /// an FMU state is restored or the instance reset.
    #[cold]
    #[inline(never)]
    fn discard_step(&mut self, from: f64, step: f64, reason: &str, model: ModelAfterDiscard) -> Status {
        self.computed.put_back(self.values.as_mut_slice());
        self.derivatives_changed();
        let (from, step, kept) = (format_number(from), format_number(step), format_number(self.time));
        let [do_step, set_fmu_state, reset] =
            [Function::DoStep, Function::SetFMUstate, Function::Reset].map(|f| self.function_name(f));
        if self.standard.discarded_step_stays_in_step_mode {
            if model == ModelAfterDiscard::Unchanged {
                self.log(
                    Status::Discard,
                    LogCategory::Discard,
                    &format!(
                        "{do_step}: step from t = {from} by {step} discarded: {reason}; the instance is as it was \
                         at t = {kept}: step again from there (a shorter step, other inputs), restore an earlier \
                         FMU state with {set_fmu_state}, or start again with {reset}"
                    ),
                );
                return Status::Discard;
            }
            self.state = InstanceState::StepFailed;
            return self.error(
                Function::DoStep,
                &format!(
                    "the step from t = {from} by {step} failed: {reason}; the values at t = {kept} are kept, but \
                     the model had completed the step and may not be as it was: restore an earlier FMU state \
                     with {set_fmu_state}, or start again with {reset}"
                ),
            );
        }
        self.state = InstanceState::StepFailed;
        self.log(
            Status::Discard,
            LogCategory::Discard,
            &format!(
                "{do_step}: step from t = {from} by {step} discarded: {reason}; the values at t = {kept} are \
                 kept. To go on, restore an earlier FMU state with {set_fmu_state}, or start again with {reset}"
            ),
        );
        Status::Discard
    }

    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// The instance's complete state in the serialized snapshot format.
    pub fn save(&mut self) -> Vec<u8> {
        let mut model_state = Vec::new();
        self.model.get().save_state(&mut model_state);
        let snapshot = InstanceSnapshot {
            state: self.state,
            time: self.time,
            last_successful_time: self.last_successful_time,
            outputs_stale: self.outputs_stale,
            values: self.values.as_slice().to_vec(),
            model_state,
        };
        snapshot::encode(self.spec.name, &self.guid, &snapshot)
    }

    /// Checks that `bytes` are a snapshot this instance can restore,
    /// returning the decoded snapshot and the model it describes. Beyond the
    /// format (`snapshot::decode`), what the bytes say must be something
    /// this instance could have saved: a state in which `fmi2GetFMUstate`
    /// is allowed (no other state could be left again: from *step in
    /// progress* not even `fmi2FreeInstance` is allowed), every value a host
    /// can set and every state output valid for its variable (other computed outputs may be anything,
    /// NaN included: a law fed absurd inputs computes NaN, and its state
    /// must still restore), and, once initialization is over, the
    /// parameters valid together. Only a host that forges bytes with a
    /// correct checksum can fail these checks.
    pub fn check_snapshot(&self, bytes: &[u8]) -> Result<(InstanceSnapshot, Box<dyn Model>), String> {
        let snapshot = snapshot::decode(bytes, self.spec.name, &self.guid, self.spec.variables.len())?;
        if !self.standard.states.allows(Function::GetFMUstate, snapshot.state) {
            return Err(format!(
                "the FMU state is in state {}, in which no FMU state can be saved",
                self.standard().state(snapshot.state)
            ));
        }
        let values = Values::from_slice(&snapshot.values);
        for (variable, &value) in self.spec.variables.iter().zip(values.as_slice()) {
            let settable = matches!(variable.causality, Causality::Input | Causality::Parameter)
                || variable.initial == Some(Initial::Exact);
            // A state output always holds a valid state: steps that would
            // leave the finite numbers are discarded.
            if settable || variable.initial_value_from.is_some() {
                variable.check(value).map_err(|reason| format!("the FMU state holds an invalid value: {reason}"))?;
            }
        }
        if let Some(interface) = snapshot.state.interface()
            && interface != self.interface
        {
            return Err(format!(
                "the FMU state is in state {} of {}, and this instance was made for {}",
                self.standard().state(snapshot.state),
                interface.name(),
                self.interface.name()
            ));
        }
        let mut model = fresh_model(self.spec, self.interface);
        if !matches!(snapshot.state, InstanceState::Instantiated | InstanceState::InitializationMode) {
            model.validate(&values).map_err(|reason| format!("the FMU state holds invalid parameters: {reason}"))?;
        }
        model.restore_state(&snapshot.model_state)?;
        Ok((snapshot, model))
    }

    /// Keeps `bytes` as an FMU state of this instance: in `existing` if the
    /// host passes one of ours back (the standard allows reusing it), else
    /// in a new one. Returns the handle, or `None` if `existing` is neither
    /// NULL nor one of this instance's FMU states.
    pub fn keep_fmu_state(&mut self, existing: *mut c_void, bytes: Vec<u8>) -> Option<*mut c_void> {
        if existing.is_null() {
            let mut state = Box::new(FmuState { bytes });
            let handle = &mut *state as *mut FmuState as *mut c_void;
            self.fmu_states.push(state);
            return Some(handle);
        }
        let index = self.fmu_state_index(existing)?;
        self.fmu_states[index].bytes = bytes;
        Some(existing)
    }

    fn fmu_state_index(&self, handle: *const c_void) -> Option<usize> {
        self.fmu_states.iter().position(|state| std::ptr::eq(&**state as *const FmuState as *const c_void, handle))
    }

    /// The FMU state behind `handle` if it is one of this instance's.
    pub fn fmu_state(&self, handle: *const c_void) -> Option<&FmuState> {
        self.fmu_state_index(handle).map(|index| &*self.fmu_states[index])
    }

    /// Frees one of this instance's FMU states; false if `handle` is not one.
    pub fn free_fmu_state(&mut self, handle: *const c_void) -> bool {
        match self.fmu_state_index(handle) {
            Some(index) => {
                self.fmu_states.swap_remove(index);
                true
            }
            None => false,
        }
    }

    /// How many FMU states this instance holds for the host.
    pub fn live_fmu_states(&self) -> usize {
        self.fmu_states.len()
    }

    /// Restores a snapshot; on error the instance is unchanged.
    pub fn restore(&mut self, function: Function, bytes: &[u8]) -> Status {
        match self.check_snapshot(bytes) {
            Ok((snapshot, model)) => {
                self.state = snapshot.state;
                self.time = snapshot.time;
                self.last_successful_time = snapshot.last_successful_time;
                self.outputs_stale = snapshot.outputs_stale;
                // Not in the snapshot: computed again when asked for.
                self.derivatives_changed();
                self.values.as_mut_slice().copy_from_slice(&snapshot.values);
                self.non_finite = self.first_non_finite();
                self.install(model);
                Status::OK
            }
            Err(message) => self.error(function, &format!("{message}; the instance was left as it was")),
        }
    }
}
