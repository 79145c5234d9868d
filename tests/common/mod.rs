//! What the integration tests share: the workspace's one FMI host
//! (crates/fmi2-host: the function table, the C logger, the instance
//! wrapper, the counting allocator), which calls the exporter's `extern "C"`
//! functions linked into the test binary exactly as a C host would through
//! the `.so`, and the few facts about this project's models the tests use.
// Each test binary uses a different part of this module.
#![allow(dead_code, unused_imports)]

pub use fmi_exporter::fmi2::api::*;
pub use fmi_exporter::fmi2::types::*;
use fmi_exporter::{ModelSpec, Type};
pub use fmi2_host::{CountingAllocator, Fmi, Fmu, Log, Record, allocations_made, callbacks, live_allocations};

use std::ffi::CString;

pub mod fuzzing;
pub mod matrix;
pub mod model_exchange_ops;
pub mod reference_model;

// The models of this crate, which fmi2Instantiate serves in the test binary.
use flexjoint_fmu as _;

pub fn spec(model: &str) -> &'static ModelSpec {
    fmi2_host::spec(model)
}

pub fn guid(model: &str) -> CString {
    fmi2_host::guid(spec(model)).to_owned()
}

pub fn vr(model: &str, name: &str) -> u32 {
    fmi2_host::vr(spec(model), name)
}

/// The value references of every variable of `model` of type `kind`.
pub fn vrs_of_type(model: &str, kind: Type) -> Vec<u32> {
    fmi2_host::vrs_of_type(spec(model), kind)
}

pub const MODELS: [&str; 5] =
    ["FlexibleJoint", "SynergeticController", "SlidingModeController", "Reference", "FlexibleJointDrive"];

/// The torque that makes the plant's step non-finite (fmi2Discard).
pub const HUGE_TORQUE: f64 = 1.7e308;

/// Where a serialized FMU state's instance-state byte and its first value
/// are, as crates/fmi-exporter/src/engine/snapshot.rs documents the format: magic
/// 8, version 2, then (postcard) model name and GUID, each a varint length
/// and the text, the state byte, time and last good time (f64 each), the
/// outputs flag, and the values' varint count.
pub fn snapshot_offsets(bytes: &[u8]) -> (usize, usize) {
    let varint = |at: &mut usize| {
        let (mut value, mut shift) = (0usize, 0);
        loop {
            let byte = bytes[*at];
            *at += 1;
            value |= usize::from(byte & 0x7f) << shift;
            if byte & 0x80 == 0 {
                return value;
            }
            shift += 7;
        }
    };
    let mut at = 10;
    for _ in 0..2 {
        let n = varint(&mut at);
        at += n;
    }
    let state_at = at;
    at += 1 + 8 + 8 + 1;
    varint(&mut at);
    (state_at, at)
}
