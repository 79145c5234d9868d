//! The work of the getters and setters: the common case of each at the
//! cost of its checks alone (`*_fast_path`), anything else through the full path
//! (`*_full_path`), which decides and says why.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::prelude::*;

// ---------------------------------------------------------------------------
// Getting and setting values

/// Shared body of the getters: the common case ([`Instance::read_fast_path`])
/// at the cost of its checks alone, anything else (a refusal, outputs to
/// compute, tracing) through [`get_full_path`].
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut T::C,
) -> Status {
    // SAFETY: the caller's contract, passed on.
    if unsafe { get_fast_path::<T>(c, function, vr, nvr, value) } {
        return Status::OK;
    }
    // SAFETY: the caller's contract, passed on.
    unsafe { get_full_path::<T>(c, function, vr, nvr, value) }
}

/// The getters' common case ([`Instance::read_fast_path`]): true if it read
/// the values, false if it did nothing and the full path must decide.
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_fast_path<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut T::C,
) -> bool {
    let Some(instance) = c.instance() else { return false };
    if vr.is_null() || value.is_null() {
        return false;
    }
    // SAFETY: non-NULL, and the caller's contract on `vr` and `value`.
    let (vrs, out) = unsafe { (std::slice::from_raw_parts(vr, nvr), std::slice::from_raw_parts_mut(value, nvr)) };
    instance.read_fast_path::<T>(function, vrs, out)
}

/// `fmi2GetReal`'s common case, for `fmi3GetFloat64` to try first: true if
/// it read the values (all checks passed), false if it did nothing.
///
/// # Safety
/// `c` as for [`Component::new`]; `vr` and `value` NULL or `nvr` long.
#[inline(always)]
pub(crate) unsafe fn real_read_fast_path(
    c: *mut c_void,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut f64,
) -> bool {
    // SAFETY: the caller's contract.
    unsafe { get_fast_path::<RealValue>(Component::new(c), Function::GetReal, vr, nvr, value) }
}

/// `fmi2GetReal` past its common case, for `fmi3GetFloat64`, which has
/// tried that case already.
///
/// # Safety
/// `c` as for [`Component::new`]; `vr` and `value` NULL or `nvr` long.
pub(crate) unsafe fn real_read_full_path(
    c: *mut c_void,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Status {
    // SAFETY: the caller's contract.
    unsafe { get_full_path::<RealValue>(Component::new(c), Function::GetReal, vr, nvr, value) }
}

/// The getters in full: checks both arrays, then reads.
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(never)]
pub(crate) unsafe fn get_full_path<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut T::C,
) -> Status {
    let arguments = move |status| {
        // SAFETY: the caller's contract on `vr`.
        let vrs = unsafe { listed(vr, nvr, |v| v.to_string()) };
        if status == Status::OK {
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

/// Shared body of the setters: the common case ([`Instance::write_fast_path`])
/// at the cost of its checks alone, anything else (a refusal, a parameter,
/// tracing) through [`set_full_path`].
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const ValueReference,
    nvr: usize,
    value: *const T::C,
) -> Status {
    // SAFETY: the caller's contract, passed on.
    if unsafe { set_fast_path::<T>(c, function, vr, nvr, value) } {
        return Status::OK;
    }
    // SAFETY: the caller's contract, passed on.
    unsafe { set_full_path::<T>(c, function, vr, nvr, value) }
}

/// The setters' common case ([`Instance::write_fast_path`]): true if it stored
/// the values, false if it changed nothing and the full path must decide.
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_fast_path<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const ValueReference,
    nvr: usize,
    value: *const T::C,
) -> bool {
    let Some(instance) = c.instance() else { return false };
    if vr.is_null() || value.is_null() {
        return false;
    }
    // SAFETY: non-NULL, and the caller's contract on `vr` and `value`.
    let (vrs, values) = unsafe { (std::slice::from_raw_parts(vr, nvr), std::slice::from_raw_parts(value, nvr)) };
    instance.write_fast_path::<T>(function, vrs, values)
}

/// `fmi2SetReal`'s common case, for `fmi3SetFloat64` to try first: true if
/// it stored the values (all checks passed), false if it changed nothing.
///
/// # Safety
/// `c` as for [`Component::new`]; `vr` and `value` NULL or `nvr` long.
#[inline(always)]
pub(crate) unsafe fn real_write_fast_path(
    c: *mut c_void,
    vr: *const ValueReference,
    nvr: usize,
    value: *const f64,
) -> bool {
    // SAFETY: the caller's contract.
    unsafe { set_fast_path::<RealValue>(Component::new(c), Function::SetReal, vr, nvr, value) }
}

/// `fmi2SetReal` past its common case, for `fmi3SetFloat64`, which has
/// tried that case already: so a parameter's value references are walked
/// by the fast path once, not twice.
///
/// # Safety
/// `c` as for [`Component::new`]; `vr` and `value` NULL or `nvr` long.
pub(crate) unsafe fn real_write_full_path(
    c: *mut c_void,
    vr: *const ValueReference,
    nvr: usize,
    value: *const f64,
) -> Status {
    // SAFETY: the caller's contract.
    unsafe { set_full_path::<RealValue>(Component::new(c), Function::SetReal, vr, nvr, value) }
}

/// The setters in full: checks both arrays, then writes.
///
/// # Safety
/// `vr` and `value` must each be NULL or hold `nvr` elements (FMI 2.0).
#[inline(never)]
pub(crate) unsafe fn set_full_path<T: HostValue>(
    c: Component,
    function: Function,
    vr: *const ValueReference,
    nvr: usize,
    value: *const T::C,
) -> Status {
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

/// The work of `fmi2GetReal`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetReal` (FMI 2.0).
#[inline(always)]
#[cfg_attr(feature = "unchecked-floor", allow(unreachable_code, unused_variables))]
pub(crate) unsafe fn get_real(c: *mut c_void, vr: *const ValueReference, nvr: usize, value: *mut f64) -> Status {
    #[cfg(feature = "unchecked-floor")]
    // SAFETY: the benchmark's host only (see the module).
    return unsafe { crate::engine::instance::unchecked_floor::get_real(c, vr, nvr, value) };
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { get::<RealValue>(c, Function::GetReal, vr, nvr, value) }
}

/// The work of `fmi2GetInteger`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetInteger` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_integer(c: *mut c_void, vr: *const ValueReference, nvr: usize, value: *mut c_int) -> Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { get::<IntegerValue>(c, Function::GetInteger, vr, nvr, value) }
}

/// The work of `fmi2GetBoolean`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetBoolean` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_boolean(c: *mut c_void, vr: *const ValueReference, nvr: usize, value: *mut c_int) -> Status {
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
pub(crate) unsafe fn no_string_variables(
    c: Component,
    function: Function,
    vr: *const ValueReference,
    nvr: usize,
    value_is_null: bool,
) -> Status {
    call(c, function, |instance| {
        // SAFETY: the caller's contract on `vr`.
        let Some(vrs) = (unsafe { array(vr, nvr) }) else { return null_argument(instance, function, "vr") };
        if nvr > 0 && value_is_null {
            return null_argument(instance, function, "value");
        }
        match vrs.first() {
            None => Status::OK,
            Some(vr) => instance.error(
                function,
                &format!("value reference {vr} is not a String variable ({} has none)", instance.spec.name),
            ),
        }
    })
}

/// The work of `fmi2SetReal`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetReal` (FMI 2.0).
#[inline(always)]
#[cfg_attr(feature = "unchecked-floor", allow(unreachable_code, unused_variables))]
pub(crate) unsafe fn set_real(c: *mut c_void, vr: *const ValueReference, nvr: usize, value: *const f64) -> Status {
    #[cfg(feature = "unchecked-floor")]
    // SAFETY: the benchmark's host only (see the module).
    return unsafe { crate::engine::instance::unchecked_floor::set_real(c, vr, nvr, value) };
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { set::<RealValue>(c, Function::SetReal, vr, nvr, value) }
}

/// The work of `fmi2SetInteger`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetInteger` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_integer(c: *mut c_void, vr: *const ValueReference, nvr: usize, value: *const c_int) -> Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { set::<IntegerValue>(c, Function::SetInteger, vr, nvr, value) }
}

/// The work of `fmi2SetBoolean`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetBoolean` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_boolean(c: *mut c_void, vr: *const ValueReference, nvr: usize, value: *const c_int) -> Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `vr` and `value` NULL or nvr elements long.
    unsafe { set::<BooleanValue>(c, Function::SetBoolean, vr, nvr, value) }
}
