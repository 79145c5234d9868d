//! The C types of the FMI 3.0 API, named as in the standard's headers
//! (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`), which the C header
//! includes rather than redefines.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

pub use crate::engine::Status;
use std::ffi::{c_char, c_int, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C99 `bool`. Arrays of it that a host passes in are read as bytes
/// (any non-zero byte is true), so that no byte can be an invalid Rust bool.
pub type fmi3Boolean = bool;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
pub type fmi3Clock = bool;
/// Enumerations passed in are plain integers: any value must be refusable.
pub type fmi3DependencyKind = c_int;
pub type fmi3IntervalQualifier = c_int;

/// `fmi3Status` has the values of the engine's [`Status`] (OK 0, Warning 1,
/// Discard 2, Error 3, Fatal 4; FMI 3.0 has no Pending, which this exporter
/// never returns), under the standard's name (the C header names it so).
pub type fmi3Status = Status;
pub const fmi3OK: fmi3Status = Status::OK;
pub const fmi3Warning: fmi3Status = Status::Warning;
pub const fmi3Discard: fmi3Status = Status::Discard;
pub const fmi3Error: fmi3Status = Status::Error;
pub const fmi3Fatal: fmi3Status = Status::Fatal;

pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
