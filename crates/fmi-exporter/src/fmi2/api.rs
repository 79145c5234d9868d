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

mod model_exchange;
pub use model_exchange::*;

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

/// Runs `body` for the instance `c` once the state machine allows
/// `function`, turning a panic into `fmi2Fatal`.
pub(crate) fn call(c: Component, function: Function, body: impl FnOnce(&mut Instance) -> fmi2Status) -> fmi2Status {
    call_with(c, function, |_| String::new(), body)
}

/// [`call`] for a function with arguments: with logCalls on, the finished
/// call is traced with `arguments(status)` (the arguments as text, and what
/// a getter returned if it succeeded) and the status it returned.
/// `arguments` may only read through pointers that the standard makes valid
/// for the call.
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

pub(crate) fn real_text(value: f64) -> String {
    format_number(value)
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
    let arguments = |_| {
        let show = |p: fmi2String| {
            // SAFETY: a non-NULL category is a NUL-terminated string (FMI 2.0).
            if p.is_null() { "NULL".into() } else { format!("\"{}\"", unsafe { CStr::from_ptr(p) }.to_string_lossy()) }
        };
        // SAFETY: the standard makes `categories` NULL or nCategories strings.
        let names = unsafe { listed(categories, nCategories, show) };
        format!("loggingOn = {loggingOn}, nCategories = {nCategories}, categories = {names}")
    };
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call_with(c, Function::SetDebugLogging, arguments, |instance| {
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
    // The tolerance goes to the model (Model::setup_experiment); a defined
    // stop time is enforced by fmi2DoStep.
    let defined_tolerance = (toleranceDefined != fmi2False).then_some(tolerance);
    let stop_time = (stopTimeDefined != fmi2False).then_some(stopTime);
    let arguments = |_| {
        format!(
            "toleranceDefined = {toleranceDefined}, tolerance = {}, startTime = {}, stopTimeDefined = {stopTimeDefined}, stopTime = {}",
            real_text(tolerance),
            real_text(startTime),
            real_text(stopTime)
        )
    };
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call_with(c, Function::SetupExperiment, arguments, |instance| {
        instance.setup_experiment(defined_tolerance, startTime, stop_time)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, Function::EnterInitializationMode, Instance::enter_initialization_mode)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, Function::ExitInitializationMode, Instance::exit_initialization_mode)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, Function::Terminate, Instance::terminate)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, Function::Reset, Instance::reset)
}

// ---------------------------------------------------------------------------
// Getting and setting values

/// Shared body of the getters: the common case ([`Instance::read_ready`])
/// at the cost of its checks alone, anything else (a refusal, outputs to
/// compute, tracing) through [`get_in_full`].
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(always)]
unsafe fn get<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T::C,
) -> fmi2Status {
    // SAFETY: the caller's contract, passed on.
    if unsafe { get_ready::<T>(c, function, vr, nvr, value) } {
        return fmi2OK;
    }
    // SAFETY: the caller's contract, passed on.
    unsafe { get_in_full::<T>(c, function, vr, nvr, value) }
}

/// The getters' common case ([`Instance::read_ready`]): true if it read
/// the values, false if it did nothing and the full path must decide.
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(always)]
unsafe fn get_ready<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T::C,
) -> bool {
    let Some(instance) = c.instance() else { return false };
    if vr.is_null() || value.is_null() {
        return false;
    }
    // SAFETY: non-NULL, and the caller's contract on `vr` and `value`.
    let (vrs, out) = unsafe { (std::slice::from_raw_parts(vr, nvr), std::slice::from_raw_parts_mut(value, nvr)) };
    instance.read_ready::<T>(function, vrs, out)
}

/// `fmi2GetReal`'s common case, for `fmi3GetFloat64` to try first: true if
/// it read the values (all checks passed), false if it did nothing.
///
/// # Safety
/// `c` as for [`Component::new`]; `vr` and `value` NULL or `nvr` long.
#[inline(always)]
pub(crate) unsafe fn real_read_ready(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> bool {
    // SAFETY: the caller's contract.
    unsafe { get_ready::<RealValue>(Component::new(c), Function::GetReal, vr, nvr, value) }
}

/// The getters in full: checks both arrays, then reads.
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(never)]
unsafe fn get_in_full<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T::C,
) -> fmi2Status {
    let arguments = move |status| {
        // SAFETY: the caller's contract on `vr`.
        let vrs = unsafe { listed(vr, nvr, |v| v.to_string()) };
        if status == fmi2OK {
            // SAFETY: the caller's contract on `value`, which the getter filled.
            let values = unsafe { listed(value, nvr, T::text) };
            format!("vr = {vrs}, nvr = {nvr}) returned (value = {values}")
        } else {
            format!("vr = {vrs}, nvr = {nvr}")
        }
    };
    call_with(c, function, arguments, |instance| {
        // SAFETY: the caller's contract on `vr`.
        let Some(vrs) = (unsafe { array(vr, nvr) }) else { return null_argument(instance, function, "vr") };
        // SAFETY: the caller's contract on `value`.
        let Some(out) = (unsafe { array_mut(value, nvr) }) else { return null_argument(instance, function, "value") };
        instance.get::<T>(function, vrs, out)
    })
}

/// Shared body of the setters: the common case ([`Instance::write_ready`])
/// at the cost of its checks alone, anything else (a refusal, a parameter,
/// tracing) through [`set_in_full`].
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(always)]
unsafe fn set<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T::C,
) -> fmi2Status {
    // SAFETY: the caller's contract, passed on.
    if unsafe { set_ready::<T>(c, function, vr, nvr, value) } {
        return fmi2OK;
    }
    // SAFETY: the caller's contract, passed on.
    unsafe { set_in_full::<T>(c, function, vr, nvr, value) }
}

/// The setters' common case ([`Instance::write_ready`]): true if it stored
/// the values, false if it changed nothing and the full path must decide.
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(always)]
unsafe fn set_ready<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T::C,
) -> bool {
    let Some(instance) = c.instance() else { return false };
    if vr.is_null() || value.is_null() {
        return false;
    }
    // SAFETY: non-NULL, and the caller's contract on `vr` and `value`.
    let (vrs, values) = unsafe { (std::slice::from_raw_parts(vr, nvr), std::slice::from_raw_parts(value, nvr)) };
    instance.write_ready::<T>(function, vrs, values)
}

/// `fmi2SetReal`'s common case, for `fmi3SetFloat64` to try first: true if
/// it stored the values (all checks passed), false if it changed nothing.
///
/// # Safety
/// `c` as for [`Component::new`]; `vr` and `value` NULL or `nvr` long.
#[inline(always)]
pub(crate) unsafe fn real_write_ready(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> bool {
    // SAFETY: the caller's contract.
    unsafe { set_ready::<RealValue>(Component::new(c), Function::SetReal, vr, nvr, value) }
}

/// The setters in full: checks both arrays, then writes.
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(never)]
unsafe fn set_in_full<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T::C,
) -> fmi2Status {
    let arguments = move |_| {
        // SAFETY: the caller's contract on `vr` and `value`.
        let (vrs, values) = unsafe { (listed(vr, nvr, |v| v.to_string()), listed(value, nvr, T::text)) };
        format!("vr = {vrs}, nvr = {nvr}, value = {values}")
    };
    call_with(c, function, arguments, |instance| {
        // SAFETY: the caller's contract on `vr`.
        let Some(vrs) = (unsafe { array(vr, nvr) }) else { return null_argument(instance, function, "vr") };
        // SAFETY: the caller's contract on `value`.
        let Some(values) = (unsafe { array(value, nvr) }) else { return null_argument(instance, function, "value") };
        instance.set::<T>(function, vrs, values)
    })
}

#[unsafe(no_mangle)]
#[cfg_attr(feature = "unchecked-floor", allow(unreachable_code, unused_variables))]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    #[cfg(feature = "unchecked-floor")]
    // SAFETY: the benchmark's host only (see the module).
    return unsafe { super::instance::unchecked_floor::get_real(c, vr, nvr, value) };
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { get::<RealValue>(c, Function::GetReal, vr, nvr, value) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { get::<IntegerValue>(c, Function::GetInteger, vr, nvr, value) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { get::<BooleanValue>(c, Function::GetBoolean, vr, nvr, value) }
}

/// Shared body of `fmi2GetString` and `fmi2SetString`. The models declare
/// no String variable, so every value reference is refused; the pointer
/// checks are the same as for the other types.
///
/// # Safety
/// `vr` must be NULL or hold `nvr` elements (FMI 2.0).
unsafe fn no_string_variables(
    c: Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value_is_null: bool,
) -> fmi2Status {
    call(c, function, |instance| {
        // SAFETY: the caller's contract on `vr`.
        let Some(vrs) = (unsafe { array(vr, nvr) }) else { return null_argument(instance, function, "vr") };
        if nvr > 0 && value_is_null {
            return null_argument(instance, function, "value");
        }
        match vrs.first() {
            None => fmi2OK,
            Some(vr) => instance.error(
                function,
                &format!("value reference {vr} is not a String variable ({} has none)", instance.spec.name),
            ),
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` NULL or nvr elements long.
    unsafe { no_string_variables(c, Function::GetString, vr, nvr, value.is_null()) }
}

#[unsafe(no_mangle)]
#[cfg_attr(feature = "unchecked-floor", allow(unreachable_code, unused_variables))]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    #[cfg(feature = "unchecked-floor")]
    // SAFETY: the benchmark's host only (see the module).
    return unsafe { super::instance::unchecked_floor::set_real(c, vr, nvr, value) };
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { set::<RealValue>(c, Function::SetReal, vr, nvr, value) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { set::<IntegerValue>(c, Function::SetInteger, vr, nvr, value) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { set::<BooleanValue>(c, Function::SetBoolean, vr, nvr, value) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` NULL or nvr elements long.
    unsafe { no_string_variables(c, Function::SetString, vr, nvr, value.is_null()) }
}

// ---------------------------------------------------------------------------
// Capabilities declared false in modelDescription.xml: refused with a reason.

fn not_provided(c: Component, function: Function, capability: &str) -> fmi2Status {
    call(c, function, |instance| {
        instance.error(function, &format!("not provided ({capability} in modelDescription.xml)"))
    })
}

// ---------------------------------------------------------------------------
// FMU state: a snapshot is kept in its serialized form (see `snapshot`) by
// the instance that made it (`Instance::keep_fmu_state`). A handle the host
// passes in is looked up among that instance's states before anything is
// read through it, so a foreign pointer, a freed state or another
// instance's state is refused; states the host has not freed are freed
// with the instance.

/// `Some(fmi2Error)`, logged, if the model declares no FMU states
/// (`Capabilities::fmu_state`): the six FMU state functions are then not
/// provided.
fn without_fmu_states(instance: &Instance, function: Function) -> Option<fmi2Status> {
    (!instance.spec.capabilities.fmu_state).then(|| {
        let flag = instance.standard().fmu_state_flag();
        instance.error(function, &format!("not provided ({flag}=\"false\" in modelDescription.xml)"))
    })
}

const NOT_OURS: &str = "is NULL or not an FMU state of this instance (a state belongs to the instance that made it; serialize it to move it to another)";

/// Stores `bytes` in `*FMUstate`: into the state already there if the host
/// passes one back (as the standard allows), else into a new one.
///
/// # Safety
/// `FMUstate` must be valid for reads and writes.
unsafe fn store_fmu_state(
    instance: &mut Instance,
    function: Function,
    FMUstate: *mut fmi2FMUstate,
    bytes: Vec<u8>,
) -> fmi2Status {
    // SAFETY: the caller's contract on `FMUstate`.
    match instance.keep_fmu_state(unsafe { *FMUstate }, bytes) {
        Some(handle) => {
            // SAFETY: as above.
            unsafe { *FMUstate = handle };
            fmi2OK
        }
        None => instance.error(function, "*FMUstate is neither NULL nor an FMU state of this instance"),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    let function = Function::GetFMUstate;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if FMUstate.is_null() {
            return null_argument(instance, function, "FMUstate");
        }
        let bytes = instance.save();
        // SAFETY: non-NULL, and the standard makes it a writable fmi2FMUstate.
        unsafe { store_fmu_state(instance, function, FMUstate, bytes) }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    let function = Function::SetFMUstate;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // The handle is looked up among the instance's own states, never read.
    call(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        match instance.fmu_state(FMUstate) {
            Some(state) => {
                let bytes = state.bytes.clone();
                instance.restore(function, &bytes)
            }
            None => instance.error(function, &format!("FMUstate {NOT_OURS}")),
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    let function = Function::FreeFMUstate;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if FMUstate.is_null() {
            return null_argument(instance, function, "FMUstate");
        }
        // SAFETY: non-NULL, and the standard makes it a readable and
        // writable fmi2FMUstate.
        let state = unsafe { &mut *FMUstate };
        if state.is_null() {
            return fmi2OK; // nothing to free
        }
        if instance.free_fmu_state(*state) {
            *state = ptr::null_mut();
            fmi2OK
        } else {
            instance.error(function, &format!("*FMUstate {NOT_OURS}"))
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let function = Function::SerializedFMUstateSize;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if size.is_null() {
            return null_argument(instance, function, "size");
        }
        match instance.fmu_state(FMUstate) {
            Some(state) => {
                // SAFETY: non-NULL, and the standard makes it a writable size_t.
                unsafe { size.write(state.bytes.len()) };
                fmi2OK
            }
            None => instance.error(function, &format!("FMUstate {NOT_OURS}")),
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let function = Function::SerializeFMUstate;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        let Some(state) = instance.fmu_state(FMUstate) else {
            return instance.error(function, &format!("FMUstate {NOT_OURS}"));
        };
        let needed = state.bytes.len();
        if size < needed {
            return instance.error(
                function,
                &format!(
                    "size {size} is too small: the FMU state needs {needed} bytes ({})",
                    instance.function_name(Function::SerializedFMUstateSize)
                ),
            );
        }
        // SAFETY: the standard makes `serializedState` NULL or `size`
        // (>= needed) writable bytes.
        let Some(buffer) = (unsafe { array_mut(serializedState as *mut u8, needed) }) else {
            return null_argument(instance, function, "serializedState");
        };
        buffer.copy_from_slice(&state.bytes);
        fmi2OK
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    let function = Function::DeSerializeFMUstate;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if FMUstate.is_null() {
            return null_argument(instance, function, "FMUstate");
        }
        // SAFETY: the standard makes `serializedState` NULL or `size` bytes.
        let Some(bytes) = (unsafe { array(serializedState as *const u8, size) }) else {
            return null_argument(instance, function, "serializedState");
        };
        // Bytes of another model, another interface version, truncated or
        // corrupted are refused here, before anything is stored.
        if let Err(message) = instance.check_snapshot(bytes) {
            return instance.error(function, &message);
        }
        // SAFETY: non-NULL, and the standard makes it a writable fmi2FMUstate.
        unsafe { store_fmu_state(instance, function, FMUstate, bytes.to_vec()) }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let function = Function::GetDirectionalDerivative;
    let arguments = |status| {
        // SAFETY: the standard makes each array NULL or of its stated length.
        let (unknowns, knowns, seeds) = unsafe {
            (
                listed(vUnknown_ref, nUnknown, |v| v.to_string()),
                listed(vKnown_ref, nKnown, |v| v.to_string()),
                listed(dvKnown, nKnown, real_text),
            )
        };
        // SAFETY: as above; on fmi2OK the output array was written.
        let derivatives = if status == fmi2OK { unsafe { listed(dvUnknown, nUnknown, real_text) } } else { "-".into() };
        format!(
            "vUnknown_ref = {unknowns}, nUnknown = {nUnknown}, vKnown_ref = {knowns}, nKnown = {nKnown}, \
             dvKnown = {seeds} -> dvUnknown = {derivatives}"
        )
    };
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call_with(c, function, arguments, |instance| {
        if !instance.spec.capabilities.directional_derivative {
            let flag = instance.standard().directional_derivatives_flag();
            return instance.error(function, &format!("not provided ({flag}=\"false\" in modelDescription.xml)"));
        }
        // SAFETY: the standard makes each array NULL or of its stated length.
        let (unknowns, knowns, seeds, out) = unsafe {
            (
                array(vUnknown_ref, nUnknown),
                array(vKnown_ref, nKnown),
                array(dvKnown, nKnown),
                array_mut(dvUnknown, nUnknown),
            )
        };
        let Some(unknowns) = unknowns else { return null_argument(instance, function, "vUnknown_ref") };
        let Some(knowns) = knowns else { return null_argument(instance, function, "vKnown_ref") };
        let Some(seeds) = seeds else { return null_argument(instance, function, "dvKnown") };
        let Some(out) = out else { return null_argument(instance, function, "dvUnknown") };
        instance.directional_derivative(function, unknowns, knowns, seeds, out)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    not_provided(c, Function::SetRealInputDerivatives, "canInterpolateInputs=\"false\"")
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    not_provided(c, Function::GetRealOutputDerivatives, "maxOutputDerivativeOrder=\"0\"")
}

// ---------------------------------------------------------------------------
// Stepping and status

#[unsafe(no_mangle)]
#[cfg_attr(feature = "unchecked-floor", allow(unreachable_code, unused_variables))]
pub unsafe extern "C" fn fmi2DoStep(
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
            real_text(currentCommunicationPoint),
            real_text(communicationStepSize)
        )
    };
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call_with(c, Function::DoStep, arguments, |instance| {
        instance.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// Steps are synchronous, so no step is ever in progress to cancel; the
/// state machine refuses the call in every state this FMU can be in.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call(c, Function::CancelStep, |instance| instance.error(Function::CancelStep, "no asynchronous step to cancel"))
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
