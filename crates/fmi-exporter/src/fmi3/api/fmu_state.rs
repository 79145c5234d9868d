//! The exported FMI 3.0 functions of FMU states and directional derivatives.

use super::*;

// ---------------------------------------------------------------------------
// FMU state: FMI 2.0's functions with FMI 3.0's names (same snapshot format
// and checks; an FMI 2.0 snapshot names the GUID, an FMI 3.0 one the
// instantiation token, so neither restores into the other).

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { calls::get_fmu_state(instance, FMUState) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { calls::set_fmu_state(instance, FMUState) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { calls::free_fmu_state(instance, FMUState) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { calls::serialized_fmu_state_size(instance, FMUState, size) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: the host's contract; bytes either way.
    unsafe { calls::serialize_fmu_state(instance, FMUState, serializedState as *mut c_char, size) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the host's contract; bytes either way.
    unsafe { calls::deserialize_fmu_state(instance, serializedState as *const c_char, size, FMUState) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    const NAME: &str = "fmi3GetDirectionalDerivative";
    if nSeed != nKnowns || nSensitivity != nUnknowns {
        let reason = format!(
            "nSeed = {nSeed} and nSensitivity = {nSensitivity} must equal nKnowns = {nKnowns} and nUnknowns = {nUnknowns}: every variable is a scalar"
        );
        // SAFETY: the host's contract.
        return unsafe { refuse(instance, NAME, &reason) };
    }
    // SAFETY: the host's contract.
    unsafe { calls::get_directional_derivative(instance, unknowns, nUnknowns, knowns, nKnowns, seed, sensitivity) }
}
