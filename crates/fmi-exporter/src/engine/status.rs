//! The status every function returns, in neither standard's spelling.

/// What a call returned, ordered by severity. `repr(C)` with the values
/// both standards give their status enumerations (OK 0, Warning 1, Discard
/// 2, Error 3, Fatal 4; Pending 5 is FMI 2.0's only, and never returned
/// here), so each standard's C status type is this enum under its own name
/// and the value crosses the C ABI as it is, with no conversion.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    OK = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}
