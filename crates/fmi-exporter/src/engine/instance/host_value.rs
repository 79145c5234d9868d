//! How the values of each type cross between the host's C arrays and the
//! value store.

use crate::variables::Type;
use std::ffi::c_int;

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
        number_text::compact(value)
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
