//! The boundary of every export, for both standards: the host's instance
//! pointer checked (`Component`), the state machine asked, the body run
//! under `catch_unwind` so that no panic crosses into the host, the call
//! traced (`call_with`, through the `boundary!` macro); the host's arrays
//! made slices (`array`, `array_mut`); and the one instantiation
//! (`instantiate`).

use super::instance::{INSTANCE_MAGIC, Instance, Logger};
use super::standard::Standard;
use super::state::{Function, InstanceState};

use super::status::Status;
use crate::ModelSpec;
use std::ffi::{CString, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

/// The instance pointer a host passed: by the standard, NULL or what
/// an instantiation returned. Making one is the single unsafe step of a
/// call's instance handling; [`call`] then only reads through it what the
/// instance marker vouches for.
#[derive(Clone, Copy)]
pub(crate) struct Component(*mut c_void);

impl Component {
    /// # Safety
    /// `c` must be NULL or point to readable memory of at least an
    /// `Instance` (hosts pass back what an instantiation returned), and no
    /// other call may use the same instance meanwhile (FMI 2.0 forbids
    /// concurrent calls on one instance).
    pub(crate) unsafe fn new(c: *mut c_void) -> Self {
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
#[macro_export]
#[doc(hidden)]
macro_rules! boundary {
    ($c:expr, $function:expr, $body:expr $(,)?) => {{
        // SAFETY: the host passes NULL or an instance its instantiation returned.
        let c = unsafe { $crate::engine::boundary::Component::new($c) };
        $crate::engine::boundary::call(c, $function, $body)
    }};
    ($c:expr, $function:expr, $arguments:expr, $body:expr $(,)?) => {{
        // SAFETY: the host passes NULL or an instance its instantiation returned.
        let c = unsafe { $crate::engine::boundary::Component::new($c) };
        $crate::engine::boundary::call_with(c, $function, $arguments, $body)
    }};
}

/// Runs `body` for the instance `c` once the state machine allows
/// `function`, turning a panic into a fatal error.
#[inline(always)]
pub(crate) fn call(c: Component, function: Function, body: impl FnOnce(&mut Instance) -> Status) -> Status {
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
    arguments: impl FnOnce(Status) -> String,
    body: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    let Some(instance) = c.instance() else {
        // No instance, hence no logger to explain it to.
        return Status::Error;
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
                None => Status::Fatal,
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
    state: InstanceState,
    arguments: impl FnOnce(Status) -> String,
    status: Status,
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
    let models = super::registry::models();
    let tokens = cache.get_or_init(|| models.iter().map(|_| std::sync::OnceLock::new()).collect());
    tokens[index].get_or_init(|| make(models[index]))
}

/// Each registered model's token, once worked out.
pub(crate) type TokenCache = std::sync::OnceLock<Box<[std::sync::OnceLock<String>]>>;

/// What an instantiation function was given, made safe (FMI 2.0's
/// one, FMI 3.0's two).
pub(crate) struct Instantiation {
    /// The standard of the instantiation function.
    pub standard: &'static Standard,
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
pub(crate) fn instantiate(call: Instantiation) -> *mut c_void {
    let Instantiation {
        standard,
        function,
        name,
        interface,
        token_kind,
        token,
        token_of,
        logger,
        logging_on,
        arguments,
    } = call;
    let c_name = CString::new(name.clone()).unwrap_or_default();
    let refuse = |message: String| {
        let category = crate::logging::LogCategory::Error.name();
        logger.send(&c_name, Status::Error, category, &format!("{function}: {message}"));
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
        let models = super::registry::models();
        let Some(spec) = (0..models.len()).find(|&index| token_of(index) == token).map(|index| models[index]) else {
            let known: Vec<String> =
                models.iter().enumerate().map(|(index, s)| format!("{} {}", s.name, token_of(index))).collect();
            return refuse(format!(
                "{token_kind} {token} belongs to no model of this binary (known: {}); the FMU's modelDescription.xml does not match its binary",
                known.join(", ")
            ));
        };
        let instance =
            Box::new(Instance::with_interface(spec, interface, standard, token, c_name.clone(), logger, logging_on));
        if instance.tracing() {
            let message = format!("{function}({arguments}) -> instance of {}", spec.name);
            instance.log(Status::OK, crate::logging::LogCategory::Calls, &message);
        }
        Some(Box::into_raw(instance) as *mut c_void)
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

pub(crate) fn null_argument(instance: &Instance, function: Function, name: &str) -> Status {
    instance.error(function, &format!("argument {name} is NULL"))
}
