//! The exported FMI 2.0 C API: the common and co-simulation functions here,
//! those of Model Exchange in `model_exchange`.
//!
//! Each function turns its raw arguments into safe values (refusing NULL
//! pointers and foreign instance pointers), asks the state machine whether
//! the call is allowed, and runs the body under `catch_unwind`, so that no
//! panic ever crosses into the host: a panic is logged and answered with
//! `fmi2Fatal`. Which model an instance runs is chosen by the GUID that the
//! host passes to `fmi2Instantiate`, from `crate::registry::models()` (the models `export_models!` names).
//!
//! Safety, for every exported function: the host passes arguments as the
//! FMI 2.0 standard states (an instance pointer that `fmi2Instantiate`
//! returned, or NULL; arrays of the stated length, or NULL). NULL and
//! foreign instance pointers are detected and refused; a dangling pointer
//! or a too-short array cannot be detected.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::instance::{
    BooleanValue, HostValue, INSTANCE_MAGIC, Instance, IntegerValue, LogCallback, Logger, RealValue,
};
use super::state::Function;
use super::types::*;
use super::xml;
use crate::ModelSpec;
use crate::variables::format_number;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use fmi2Status::{fmi2Discard, fmi2Error, fmi2OK};

mod fmu_state;
mod model_exchange;
mod values;
pub use fmu_state::*;
pub use model_exchange::*;
pub use values::*;

/// The instance pointer a host passed: by the standard, NULL or what
/// `fmi2Instantiate` returned. Making one is the single unsafe step of a
/// call's instance handling; [`call`] then only reads through it what the
/// instance marker vouches for.
#[derive(Clone, Copy)]
pub(crate) struct Component(fmi2Component);

impl Component {
    /// # Safety
    /// `c` must be NULL or point to readable memory of at least an
    /// `Instance` (hosts pass back what `fmi2Instantiate` returned), and no
    /// other call may use the same instance meanwhile (FMI 2.0 forbids
    /// concurrent calls on one instance).
    pub(crate) unsafe fn new(c: fmi2Component) -> Self {
        Component(c)
    }

    /// The instance behind the pointer, or `None` for NULL or a pointer
    /// that does not carry the instance marker.
    pub(crate) fn instance<'a>(self) -> Option<&'a mut Instance> {
        let instance = self.0 as *mut Instance;
        // SAFETY: by `Component::new`, a non-NULL pointer is readable for an
        // `Instance`; the marker is its first field.
        if instance.is_null() || unsafe { (*instance).magic } != INSTANCE_MAGIC {
            return None;
        }
        // SAFETY: the marker says it is a live instance of ours, and no other
        // call uses it meanwhile (`Component::new`).
        Some(unsafe { &mut *instance })
    }
}

/// The boundary of an export, in the spirit of rustls-ffi's
/// `ffi_panic_boundary!`: the host's instance pointer made a [`Component`]
/// (the one unsafe step of a call's instance handling: the host passes NULL
/// or what an instantiation returned), then [`call`] (or, with the
/// arguments as text for the call trace, [`call_with`]): the state machine,
/// the body under `catch_unwind`, the trace. What is left in an export is
/// its logic.
macro_rules! boundary {
    ($c:expr, $function:expr, $body:expr $(,)?) => {{
        // SAFETY: the host passes NULL or an instance its instantiation returned.
        let c = unsafe { $crate::fmi2::api::Component::new($c) };
        $crate::fmi2::api::call(c, $function, $body)
    }};
    ($c:expr, $function:expr, $arguments:expr, $body:expr $(,)?) => {{
        // SAFETY: the host passes NULL or an instance its instantiation returned.
        let c = unsafe { $crate::fmi2::api::Component::new($c) };
        $crate::fmi2::api::call_with(c, $function, $arguments, $body)
    }};
}
pub(crate) use boundary;

/// Runs `body` for the instance `c` once the state machine allows
/// `function`, turning a panic into `fmi2Fatal`.
#[inline(always)]
pub(crate) fn call(c: Component, function: Function, body: impl FnOnce(&mut Instance) -> fmi2Status) -> fmi2Status {
    call_with(c, function, |_| String::new(), body)
}

/// [`call`] for a function with arguments: with logCalls on, the finished
/// call is traced with `arguments(status)` (the arguments as text, and what
/// a getter returned if it succeeded) and the status it returned.
/// `arguments` may only read through pointers that the standard makes valid
/// for the call.
///
/// Always inlined: each use is its own instance (one per body), and since
/// a work function such as `do_step` is run by both standards' exports,
/// the compiler would otherwise keep one shared out-of-line copy and pay
/// a call on every step (callgrind: 87 instructions a Gauss-Seidel step).
#[inline(always)]
pub(crate) fn call_with(
    c: Component,
    function: Function,
    arguments: impl FnOnce(fmi2Status) -> String,
    body: impl FnOnce(&mut Instance) -> fmi2Status,
) -> fmi2Status {
    let Some(instance) = c.instance() else {
        // No instance, hence no logger to explain it to.
        return fmi2Error;
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let state = instance.state;
        let status = match instance.admit(function) {
            Ok(()) => body(&mut *instance),
            Err(status) => status,
        };
        if instance.tracing() {
            trace(instance, function, state, arguments, status);
        }
        status
    }));
    match outcome {
        Ok(status) => status,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "panic".to_string());
            // The borrow inside the closure has ended.
            match c.instance() {
                Some(instance) => instance.fatal(function, &what),
                None => fmi2Status::fmi2Fatal,
            }
        }
    }
}

/// Traces a finished call (logCalls on), out of line: the hot path of every
/// call only tests whether tracing is on.
#[cold]
#[inline(never)]
fn trace(
    instance: &Instance,
    function: Function,
    state: super::state::InstanceState,
    arguments: impl FnOnce(fmi2Status) -> String,
    status: fmi2Status,
) {
    instance.trace_call(function, state, &arguments(status), status);
}

/// The first entries of a host's array as text for the call trace: `NULL`,
/// or `[a, b, ...]` (at most 32 shown).
///
/// # Safety
/// A non-NULL `data` must point to `n` valid elements.
pub(crate) unsafe fn listed<T: Copy>(data: *const T, n: usize, show: impl Fn(T) -> String) -> String {
    const SHOWN: usize = 32;
    if data.is_null() {
        return if n == 0 { "[]".into() } else { "NULL".into() };
    }
    // SAFETY: non-NULL, and the caller promises n valid elements.
    let items = unsafe { std::slice::from_raw_parts(data, n.min(SHOWN)) };
    let mut text: Vec<String> = items.iter().map(|&v| show(v)).collect();
    if n > SHOWN {
        text.push(format!("... ({} more)", n - SHOWN));
    }
    format!("[{}]", text.join(", "))
}

/// A token of the `index`-th registered model (its GUID, or its FMI 3.0
/// instantiation token), from `cache`. Each is worked out (its declaration
/// hashed, a few microseconds) the first time it is needed and kept for the
/// life of the process.
pub(crate) fn registered_token(
    cache: &'static TokenCache,
    index: usize,
    make: fn(&ModelSpec) -> String,
) -> &'static str {
    let models = crate::registry::models();
    let tokens = cache.get_or_init(|| models.iter().map(|_| std::sync::OnceLock::new()).collect());
    tokens[index].get_or_init(|| make(models[index]))
}

/// Each registered model's token, once worked out.
pub(crate) type TokenCache = std::sync::OnceLock<Box<[std::sync::OnceLock<String>]>>;

fn registered_guid(index: usize) -> &'static str {
    static GUIDS: TokenCache = std::sync::OnceLock::new();
    registered_token(&GUIDS, index, xml::guid)
}

/// What an instantiation function was given, made safe (FMI 2.0's
/// `fmi2Instantiate`, FMI 3.0's two).
pub(crate) struct Instantiation {
    /// The C name of the function, for its messages.
    pub function: &'static str,
    pub name: String,
    pub interface: Result<crate::Interface, String>,
    /// What names the interface: "GUID" or "instantiation token".
    pub token_kind: &'static str,
    pub token: Option<String>,
    /// The token of the `index`-th registered model.
    pub token_of: fn(usize) -> &'static str,
    pub logger: Logger,
    pub logging_on: bool,
    /// The call's arguments as text, for the call trace.
    pub arguments: String,
}

/// A new instance for `call`, or NULL with the reason logged; the one
/// instantiation of both standards.
pub(crate) fn instantiate(call: Instantiation) -> fmi2Component {
    let Instantiation { function, name, interface, token_kind, token, token_of, logger, logging_on, arguments } = call;
    let c_name = CString::new(name.clone()).unwrap_or_default();
    let refuse = |message: String| {
        let category = crate::logging::LogCategory::Error.name();
        logger.send(&c_name, fmi2Error, category, &format!("{function}: {message}"));
        None
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if name.is_empty() {
            return refuse("instanceName is NULL or empty".into());
        }
        let interface = match interface {
            Ok(interface) => interface,
            Err(message) => return refuse(message),
        };
        let Some(token) = token else {
            return refuse(format!("the {token_kind} is NULL"));
        };
        let models = crate::registry::models();
        let Some(spec) = (0..models.len()).find(|&index| token_of(index) == token).map(|index| models[index]) else {
            let known: Vec<String> =
                models.iter().enumerate().map(|(index, s)| format!("{} {}", s.name, token_of(index))).collect();
            return refuse(format!(
                "{token_kind} {token} belongs to no model of this binary (known: {}); the FMU's modelDescription.xml does not match its binary",
                known.join(", ")
            ));
        };
        let instance = Box::new(Instance::with_interface(spec, interface, token, c_name.clone(), logger, logging_on));
        if instance.tracing() {
            let message = format!("{function}({arguments}) -> instance of {}", spec.name);
            instance.log(fmi2OK, crate::logging::LogCategory::Calls, &message);
        }
        Some(Box::into_raw(instance) as fmi2Component)
    }));
    outcome.ok().flatten().unwrap_or(ptr::null_mut())
}

/// A slice from a C array; `None` if it is NULL while `n > 0`.
///
/// # Safety
/// A non-NULL `data` must point to `n` valid elements.
pub(crate) unsafe fn array<'a, T>(data: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if data.is_null() {
        None
    } else {
        // SAFETY: non-NULL, and the caller promises n valid elements.
        Some(unsafe { std::slice::from_raw_parts(data, n) })
    }
}

/// A mutable slice from a C array; `None` if it is NULL while `n > 0`.
///
/// # Safety
/// A non-NULL `data` must point to `n` writable elements.
pub(crate) unsafe fn array_mut<'a, T>(data: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if data.is_null() {
        None
    } else {
        // SAFETY: non-NULL, and the caller promises n writable elements.
        Some(unsafe { std::slice::from_raw_parts_mut(data, n) })
    }
}

pub(crate) fn null_argument(instance: &Instance, function: Function, name: &str) -> fmi2Status {
    instance.error(function, &format!("argument {name} is NULL"))
}

// ---------------------------------------------------------------------------
// Inquiry, creation and destruction

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = (fmuResourceLocation, visible); // no resources, no GUI
    // Without callbacks or a logger there is no way to report anything, so
    // the instance is refused.
    // SAFETY: the standard makes `functions` NULL or a valid callback struct.
    let Some(functions) = (unsafe { functions.as_ref() }) else { return ptr::null_mut() };
    let Some(callback) = functions.logger else { return ptr::null_mut() };
    let text = |p: fmi2String| {
        // SAFETY: the standard's strings are NUL-terminated (here: non-NULL).
        (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    };
    let name = text(instanceName).unwrap_or_default();
    let token = text(fmuGUID);
    let interface = if fmuType == fmi2CoSimulation {
        Ok(crate::Interface::CoSimulation)
    } else if fmuType == fmi2ModelExchange {
        Ok(crate::Interface::ModelExchange)
    } else {
        Err(format!("fmuType {fmuType} is unknown: fmi2ModelExchange = 0 or fmi2CoSimulation = 1"))
    };
    let arguments = format!(
        "instanceName = \"{name}\", fmuType = {fmuType}, fmuGUID = \"{}\", loggingOn = {loggingOn}",
        token.as_deref().unwrap_or("")
    );
    instantiate(Instantiation {
        function: "fmi2Instantiate",
        name,
        interface,
        token_kind: "GUID",
        token,
        token_of: registered_guid,
        logger: Logger { callback: LogCallback::Fmi2(callback), environment: functions.componentEnvironment },
        logging_on: loggingOn != fmi2False,
        arguments,
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: the host's contract, passed on.
    unsafe { free_instance(c) }
}

/// The work of `fmi2FreeInstance`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2FreeInstance` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn free_instance(c: fmi2Component) {
    let raw = c;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    let mut allowed = false;
    call(c, Function::FreeInstance, |_| {
        allowed = true;
        fmi2OK
    });
    if allowed {
        // SAFETY: `call` found a live instance at `raw`, made by Box::into_raw
        // in fmi2Instantiate and freed only here.
        let mut instance = unsafe { Box::from_raw(raw as *mut Instance) };
        instance.magic = 0;
        let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { set_debug_logging(c, loggingOn, nCategories, categories) }
}

/// The work of `fmi2SetDebugLogging`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetDebugLogging` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_debug_logging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let arguments = |_| {
        let show = |p: fmi2String| {
            // SAFETY: a non-NULL category is a NUL-terminated string (FMI 2.0).
            if p.is_null() { "NULL".into() } else { format!("\"{}\"", unsafe { CStr::from_ptr(p) }.to_string_lossy()) }
        };
        // SAFETY: the standard makes `categories` NULL or nCategories strings.
        let names = unsafe { listed(categories, nCategories, show) };
        format!("loggingOn = {loggingOn}, nCategories = {nCategories}, categories = {names}")
    };
    boundary!(c, Function::SetDebugLogging, arguments, |instance| {
        // SAFETY: the standard makes `categories` NULL or nCategories strings.
        let Some(categories) = (unsafe { array(categories, nCategories) }) else {
            return null_argument(instance, Function::SetDebugLogging, "categories");
        };
        let mut names = Vec::with_capacity(categories.len());
        for &category in categories {
            if category.is_null() {
                return null_argument(instance, Function::SetDebugLogging, "categories[i]");
            }
            // SAFETY: a non-NULL category is a NUL-terminated string (FMI 2.0).
            names.push(unsafe { CStr::from_ptr(category) }.to_string_lossy().into_owned());
        }
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        instance.set_debug_logging(loggingOn != fmi2False, &names)
    })
}

// ---------------------------------------------------------------------------
// Initialization, termination, reset

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { setup_experiment(c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime) }
}

/// The work of `fmi2SetupExperiment`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetupExperiment` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn setup_experiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    // The tolerance goes to the model (Model::setup_experiment); a defined
    // stop time is enforced by fmi2DoStep.
    let defined_tolerance = (toleranceDefined != fmi2False).then_some(tolerance);
    let stop_time = (stopTimeDefined != fmi2False).then_some(stopTime);
    let arguments = |_| {
        format!(
            "toleranceDefined = {toleranceDefined}, tolerance = {}, startTime = {}, stopTimeDefined = {stopTimeDefined}, stopTime = {}",
            format_number(tolerance),
            format_number(startTime),
            format_number(stopTime)
        )
    };
    boundary!(c, Function::SetupExperiment, arguments, |instance| {
        instance.setup_experiment(defined_tolerance, startTime, stop_time)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { enter_initialization_mode(c) }
}

/// The work of `fmi2EnterInitializationMode`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2EnterInitializationMode` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn enter_initialization_mode(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::EnterInitializationMode, Instance::enter_initialization_mode)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { exit_initialization_mode(c) }
}

/// The work of `fmi2ExitInitializationMode`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2ExitInitializationMode` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn exit_initialization_mode(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::ExitInitializationMode, Instance::exit_initialization_mode)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { terminate(c) }
}

/// The work of `fmi2Terminate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2Terminate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn terminate(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::Terminate, Instance::terminate)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { reset(c) }
}

/// The work of `fmi2Reset`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2Reset` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn reset(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::Reset, Instance::reset)
}

// ---------------------------------------------------------------------------
// Stepping and status

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { do_step(c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint) }
}

/// The work of `fmi2DoStep`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2DoStep` (FMI 2.0).
#[inline(always)]
#[cfg_attr(feature = "unchecked-floor", allow(unreachable_code, unused_variables))]
pub(crate) unsafe fn do_step(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    #[cfg(feature = "unchecked-floor")]
    // SAFETY: the benchmark's host only (see the module).
    return unsafe { super::instance::unchecked_floor::do_step(c, currentCommunicationPoint, communicationStepSize) };
    let _ = noSetFMUStatePriorToCurrentPoint;
    let arguments = move |_| {
        format!(
            "currentCommunicationPoint = {}, communicationStepSize = {}, noSetFMUStatePriorToCurrentPoint = {noSetFMUStatePriorToCurrentPoint}",
            format_number(currentCommunicationPoint),
            format_number(communicationStepSize)
        )
    };
    boundary!(c, Function::DoStep, arguments, |instance| {
        instance.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// Steps are synchronous, so no step is ever in progress to cancel; the
/// state machine refuses the call in every state this FMU can be in.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::CancelStep, |instance| instance
        .error(Function::CancelStep, "no asynchronous step to cancel"))
}

/// Shared body of the status queries: checks the output pointer and answers
/// with `answer`, or `fmi2Discard` when the status kind is not available.
///
/// # Safety
/// `value` must be NULL or writable for one `T` (FMI 2.0).
unsafe fn status_query<T>(
    c: Component,
    function: Function,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    call_with(
        c,
        function,
        |_| format!("s = {kind}"),
        |instance| {
            if value.is_null() {
                return null_argument(instance, function, "value");
            }
            match answer(instance, kind) {
                Some(result) => {
                    // SAFETY: non-NULL, and the caller's contract on `value`.
                    unsafe { value.write(result) };
                    fmi2OK
                }
                None => {
                    instance.log(
                        fmi2Discard,
                        crate::logging::LogCategory::Discard,
                        &format!(
                            "{}: status kind {kind} is not available (steps are synchronous)",
                            instance.function_name(function)
                        ),
                    );
                    fmi2Discard
                }
            }
        },
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe { status_query(c, Function::GetStatus, s, value, |_, _| None) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe {
        status_query(c, Function::GetRealStatus, s, value, |instance, kind| {
            (kind == fmi2LastSuccessfulTime).then(|| instance.last_successful_time())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe { status_query(c, Function::GetIntegerStatus, s, value, |_, _| None) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // The model never asks to end the simulation.
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe {
        status_query(c, Function::GetBooleanStatus, s, value, |_, kind| (kind == fmi2Terminated).then_some(fmi2False))
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe { status_query(c, Function::GetStringStatus, s, value, |_, _| None) }
}
