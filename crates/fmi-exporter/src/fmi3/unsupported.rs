//! The FMI 3.0 functions these FMUs do not provide, each refused with the
//! reason of one table (`Unsupported::reason`): `fmi3Error` and the reason
//! logged (or `fmi3Error` alone for NULL or a foreign instance pointer, which
//! has no logger), in every state, with nothing changed. The getters and
//! setters of the types no variable has are the exception their standard
//! allows: with no value reference there is nothing to do (`fmi3OK`).
//!
//! The exports are written out, one line of logic each, because cbindgen
//! declares only the functions it can read in the source (no macro
//! expansion), and the C header must declare every one of them.
//!
//! Safety, for every exported function: as in [`super::api`].
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use super::api::{instance_of, refuse};
use super::types::*;

/// Every refused function, named as its C name without `fmi3`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Unsupported {
    EnterConfigurationMode,
    ExitConfigurationMode,
    GetFloat32,
    GetInt8,
    GetUInt8,
    GetInt16,
    GetUInt16,
    GetUInt32,
    GetInt64,
    GetUInt64,
    GetString,
    SetFloat32,
    SetInt8,
    SetUInt8,
    SetInt16,
    SetUInt16,
    SetUInt32,
    SetInt64,
    SetUInt64,
    SetString,
    GetBinary,
    SetBinary,
    GetClock,
    SetClock,
    GetIntervalDecimal,
    GetIntervalFraction,
    GetShiftDecimal,
    GetShiftFraction,
    SetIntervalDecimal,
    SetIntervalFraction,
    SetShiftDecimal,
    SetShiftFraction,
    ActivateModelPartition,
    EvaluateDiscreteStates,
    EnterStepMode,
    GetOutputDerivatives,
    GetAdjointDerivative,
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
}

/// Why a function is refused.
pub(crate) enum Reason {
    /// `not provided: <why>`.
    NotProvided(&'static str),
    /// A getter or setter of a type no variable of these FMUs has.
    NoVariableOf(&'static str),
    /// Said as it is.
    Other(&'static str),
}

impl Unsupported {
    /// The table: each function's C name and why it is refused. (One arm a
    /// function, so longer than a function is kept: it is data.)
    pub(crate) const fn reason(self) -> (&'static str, Reason) {
        use Reason::*;
        match self {
            Self::EnterConfigurationMode => {
                ("fmi3EnterConfigurationMode", NotProvided("the FMU has no structural parameters"))
            }
            Self::ExitConfigurationMode => {
                ("fmi3ExitConfigurationMode", Other("not in Configuration Mode (never entered: not provided)"))
            }
            Self::GetFloat32 => ("fmi3GetFloat32", NoVariableOf("Float32")),
            Self::GetInt8 => ("fmi3GetInt8", NoVariableOf("Int8")),
            Self::GetUInt8 => ("fmi3GetUInt8", NoVariableOf("UInt8")),
            Self::GetInt16 => ("fmi3GetInt16", NoVariableOf("Int16")),
            Self::GetUInt16 => ("fmi3GetUInt16", NoVariableOf("UInt16")),
            Self::GetUInt32 => ("fmi3GetUInt32", NoVariableOf("UInt32")),
            Self::GetInt64 => ("fmi3GetInt64", NoVariableOf("Int64")),
            Self::GetUInt64 => ("fmi3GetUInt64", NoVariableOf("UInt64")),
            Self::GetString => ("fmi3GetString", NoVariableOf("String")),
            Self::SetFloat32 => ("fmi3SetFloat32", NoVariableOf("Float32")),
            Self::SetInt8 => ("fmi3SetInt8", NoVariableOf("Int8")),
            Self::SetUInt8 => ("fmi3SetUInt8", NoVariableOf("UInt8")),
            Self::SetInt16 => ("fmi3SetInt16", NoVariableOf("Int16")),
            Self::SetUInt16 => ("fmi3SetUInt16", NoVariableOf("UInt16")),
            Self::SetUInt32 => ("fmi3SetUInt32", NoVariableOf("UInt32")),
            Self::SetInt64 => ("fmi3SetInt64", NoVariableOf("Int64")),
            Self::SetUInt64 => ("fmi3SetUInt64", NoVariableOf("UInt64")),
            Self::SetString => ("fmi3SetString", NoVariableOf("String")),
            Self::GetBinary => ("fmi3GetBinary", NoVariableOf("Binary")),
            Self::SetBinary => ("fmi3SetBinary", NoVariableOf("Binary")),
            Self::GetClock => ("fmi3GetClock", NotProvided("the FMU has no clocks")),
            Self::SetClock => ("fmi3SetClock", NotProvided("the FMU has no clocks")),
            Self::GetIntervalDecimal => ("fmi3GetIntervalDecimal", NotProvided("the FMU has no clocks")),
            Self::GetIntervalFraction => ("fmi3GetIntervalFraction", NotProvided("the FMU has no clocks")),
            Self::GetShiftDecimal => ("fmi3GetShiftDecimal", NotProvided("the FMU has no clocks")),
            Self::GetShiftFraction => ("fmi3GetShiftFraction", NotProvided("the FMU has no clocks")),
            Self::SetIntervalDecimal => ("fmi3SetIntervalDecimal", NotProvided("the FMU has no clocks")),
            Self::SetIntervalFraction => ("fmi3SetIntervalFraction", NotProvided("the FMU has no clocks")),
            Self::SetShiftDecimal => ("fmi3SetShiftDecimal", NotProvided("the FMU has no clocks")),
            Self::SetShiftFraction => ("fmi3SetShiftFraction", NotProvided("the FMU has no clocks")),
            Self::ActivateModelPartition => {
                ("fmi3ActivateModelPartition", NotProvided("no Scheduled Execution (the FMU has no clocks)"))
            }
            Self::EvaluateDiscreteStates => {
                ("fmi3EvaluateDiscreteStates", NotProvided("providesEvaluateDiscreteStates=\"false\""))
            }
            Self::EnterStepMode => (
                "fmi3EnterStepMode",
                NotProvided(
                    "co-simulation has no event mode here (hasEventMode=\"false\"), so the instance is always in Step Mode",
                ),
            ),
            Self::GetOutputDerivatives => ("fmi3GetOutputDerivatives", NotProvided("maxOutputDerivativeOrder=\"0\"")),
            Self::GetAdjointDerivative => {
                ("fmi3GetAdjointDerivative", NotProvided("providesAdjointDerivatives=\"false\""))
            }
            Self::GetNumberOfVariableDependencies => (
                "fmi3GetNumberOfVariableDependencies",
                NotProvided("providesPerElementDependencies=\"false\" (the dependencies are in modelDescription.xml)"),
            ),
            Self::GetVariableDependencies => (
                "fmi3GetVariableDependencies",
                NotProvided("providesPerElementDependencies=\"false\" (the dependencies are in modelDescription.xml)"),
            ),
        }
    }
}

/// Refuses `function`, logged with its reason.
///
/// # Safety
/// As [`instance_of`].
unsafe fn refused(instance: fmi3Instance, function: Unsupported) -> fmi3Status {
    let (name, reason) = function.reason();
    let text = match reason {
        Reason::NotProvided(why) => format!("not provided: {why}"),
        Reason::Other(why) => why.to_string(),
        Reason::NoVariableOf(type_name) => format!("no variable is a {type_name}"),
    };
    // SAFETY: the caller's contract.
    unsafe { refuse(instance, name, &text) }
}

/// Refuses a getter or setter of a type no variable has, naming the first
/// value reference; with no value reference there is nothing to do.
///
/// # Safety
/// As [`instance_of`]; `vr` NULL or `nvr` long.
unsafe fn refused_values(
    instance: fmi3Instance,
    function: Unsupported,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    let (name, Reason::NoVariableOf(type_name)) = function.reason() else {
        // SAFETY: the caller's contract.
        return unsafe { refused(instance, function) };
    };
    // SAFETY: the caller's contract.
    let Some(me) = (unsafe { instance_of(instance) }) else { return fmi3Error };
    // SAFETY: the caller's contract.
    match unsafe { crate::engine::boundary::array(vr, nvr) } {
        // SAFETY: the caller's contract.
        None => unsafe { refuse(instance, name, "argument valueReferences is NULL") },
        Some([]) => fmi3OK,
        Some([first, ..]) => {
            let reason = format!("value reference {first} is not a {type_name} variable ({} has none)", me.spec.name);
            // SAFETY: the caller's contract.
            unsafe { refuse(instance, name, &reason) }
        }
    }
}

/// Configuration Mode is for structural parameters, which these FMUs do not
/// have.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::EnterConfigurationMode) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::ExitConfigurationMode) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetFloat32, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetInt8, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetUInt8, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetInt16, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetUInt16, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetUInt32, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetInt64, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetUInt64, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetString, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetFloat32, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetInt8, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetUInt8, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetInt16, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetUInt16, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetUInt32, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetInt64, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetUInt64, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetString, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueSizes, values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::GetBinary, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueSizes, values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused_values(instance, Unsupported::SetBinary, valueReferences, nValueReferences) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    let _ = (vr, nvr, values);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::GetClock) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    let _ = (vr, nvr, values);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::SetClock) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (vr, nvr, intervals, qualifiers);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::GetIntervalDecimal) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (vr, nvr, counters, resolutions, qualifiers);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::GetIntervalFraction) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    shifts: *mut fmi3Float64,
) -> fmi3Status {
    let _ = (vr, nvr, shifts);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::GetShiftDecimal) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    let _ = (vr, nvr, counters, resolutions);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::GetShiftFraction) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    intervals: *const fmi3Float64,
) -> fmi3Status {
    let _ = (vr, nvr, intervals);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::SetIntervalDecimal) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (vr, nvr, counters, resolutions);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::SetIntervalFraction) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    shifts: *const fmi3Float64,
) -> fmi3Status {
    let _ = (vr, nvr, shifts);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::SetShiftDecimal) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (vr, nvr, counters, resolutions);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::SetShiftFraction) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    clockReference: fmi3ValueReference,
    activationTime: fmi3Float64,
) -> fmi3Status {
    let _ = (clockReference, activationTime);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::ActivateModelPartition) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::EvaluateDiscreteStates) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::EnterStepMode) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let _ = (vr, nvr, orders, values, nValues);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::GetOutputDerivatives) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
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
    let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::GetAdjointDerivative) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    let _ = (dependent, nDependencies);
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::GetNumberOfVariableDependencies) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    let _ = (
        dependent,
        elementIndicesOfDependent,
        independents,
        elementIndicesOfIndependents,
        dependencyKinds,
        nDependencies,
    );
    // SAFETY: the host's contract.
    unsafe { refused(instance, Unsupported::GetVariableDependencies) }
}
