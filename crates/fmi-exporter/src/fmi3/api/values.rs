//! The exported FMI 3.0 getters and setters, over their work in
//! `crate::engine::calls`.

use super::*;

// ---------------------------------------------------------------------------
// Getting and setting values

/// Whether `nValues` matches `nvr` (every variable is a scalar), refusing
/// the call if not.
///
/// # Safety
/// As [`instance_of`].
unsafe fn scalars(instance: fmi3Instance, function: &str, nvr: usize, nValues: usize) -> bool {
    nvr == nValues || {
        let reason = format!("nValues = {nValues} differs from nValueReferences = {nvr}: every variable is a scalar");
        // SAFETY: the caller's contract.
        unsafe { refuse(instance, function, &reason) };
        false
    }
}

/// The value references of `vr` as a slice, if it is one.
///
/// # Safety
/// `vr` must be NULL or hold `nvr` elements.
unsafe fn references<'a>(vr: *const fmi3ValueReference, nvr: usize) -> Option<&'a [fmi3ValueReference]> {
    // SAFETY: the caller's contract.
    unsafe { array(vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const NAME: &str = "fmi3GetFloat64";
    // The common case first, as fmi2GetReal's: all checks passed (a `time`
    // among the references is no variable of the store and fails them).
    if nValueReferences == nValues
        // SAFETY: the host's contract on the instance and on both arrays.
        && unsafe { calls::real_read_fast_path(instance, valueReferences, nValueReferences, values) }
    {
        return fmi3OK;
    }
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, NAME, nValueReferences, nValues) } {
        return fmi3Error;
    }
    // SAFETY: the host's contract on the instance and on both arrays.
    let (me, vrs, out) =
        unsafe { (instance_of(instance), references(valueReferences, nValueReferences), array_mut(values, nValues)) };
    // The independent variable `time`, which the value store does not hold:
    // the others are read by fmi2GetReal (checked before anything is
    // written), then time is filled in.
    if let (Some(me), Some(vrs), Some(out)) = (me, vrs, out) {
        let time = xml::time_value_reference(me.spec);
        if vrs.contains(&time) {
            let now = me.time();
            let others: Vec<fmi3ValueReference> = vrs.iter().copied().filter(|&v| v != time).collect();
            let mut read = vec![0.0; others.len()];
            // SAFETY: both arrays are ours and `others.len()` long.
            let status = unsafe { calls::get_real(instance, others.as_ptr(), others.len(), read.as_mut_ptr()) };
            if status == fmi3OK {
                let mut read = read.into_iter();
                for (slot, &v) in out.iter_mut().zip(vrs) {
                    *slot = if v == time { now } else { read.next().unwrap_or(now) };
                }
            }
            return status;
        }
    }
    // SAFETY: the host's contract; nValues == nValueReferences.
    unsafe { calls::real_read_full_path(instance, valueReferences, nValueReferences, values) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const NAME: &str = "fmi3SetFloat64";
    // The common case first, as fmi2SetReal's: all checks passed (a `time`
    // among the references is no variable of the store and fails them,
    // changing nothing).
    if nValueReferences == nValues
        // SAFETY: the host's contract on the instance and on both arrays.
        && unsafe { calls::real_write_fast_path(instance, valueReferences, nValueReferences, values) }
    {
        return fmi3OK;
    }
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, NAME, nValueReferences, nValues) } {
        return fmi3Error;
    }
    // SAFETY: the host's contract on the instance and on `valueReferences`.
    if let (Some(me), Some(vrs)) = unsafe { (instance_of(instance), references(valueReferences, nValueReferences)) }
        && vrs.contains(&xml::time_value_reference(me.spec))
    {
        let reason = "time is the independent variable: the host sets it through fmi3DoStep or fmi3SetTime";
        // SAFETY: the host's contract.
        return unsafe { refuse(instance, NAME, reason) };
    }
    // SAFETY: the host's contract; nValues == nValueReferences.
    unsafe { calls::real_write_full_path(instance, valueReferences, nValueReferences, values) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, "fmi3GetInt32", nValueReferences, nValues) } {
        return fmi3Error;
    }
    // SAFETY: the host's contract; fmi3Int32 is fmi2Integer.
    unsafe { calls::get_integer(instance, valueReferences, nValueReferences, values) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, "fmi3SetInt32", nValueReferences, nValues) } {
        return fmi3Error;
    }
    // SAFETY: the host's contract; fmi3Int32 is fmi2Integer.
    unsafe { calls::set_integer(instance, valueReferences, nValueReferences, values) }
}

/// fmi3Boolean is a one-byte C bool, fmi2Boolean an int: the values go
/// through a copy.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, "fmi3GetBoolean", nValueReferences, nValues) } {
        return fmi3Error;
    }
    let mut read = vec![FALSE; nValues];
    // A NULL `values` stays NULL, for fmi2GetBoolean to refuse.
    let target = if values.is_null() && nValues > 0 { ptr::null_mut() } else { read.as_mut_ptr() };
    // SAFETY: the host's contract on `valueReferences`; `target` is ours.
    let status = unsafe { calls::get_boolean(instance, valueReferences, nValueReferences, target) };
    if status == fmi3OK
        // SAFETY: the host's contract on `values`.
        && let Some(out) = unsafe { array_mut(values, nValues) }
    {
        for (slot, value) in out.iter_mut().zip(read) {
            *slot = value != FALSE;
        }
    }
    status
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, "fmi3SetBoolean", nValueReferences, nValues) } {
        return fmi3Error;
    }
    // Read as bytes: any non-zero byte is true.
    // SAFETY: the host's contract on `values` (one byte each).
    let copied: Option<Vec<c_int>> =
        unsafe { array(values as *const u8, nValues) }.map(|bytes| bytes.iter().map(|&b| boolean(b != 0)).collect());
    let source = copied.as_ref().map_or(ptr::null(), |v| v.as_ptr());
    // SAFETY: the host's contract on `valueReferences`; `source` is ours or NULL.
    unsafe { calls::set_boolean(instance, valueReferences, nValueReferences, source) }
}
