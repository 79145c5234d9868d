//! Runs N complete life cycles of the FMUs through the exported FMI
//! functions, as a host would, for a memory checker:
//! instantiate, set up, initialize (with parameters), step, save the FMU
//! state, step on, restore it, serialize and deserialize it, a refused call
//! (logged), terminate, free. The cycles rotate over every model of the binary. The
//! host is the workspace's one test host (crates/fmi2-host) with its C
//! logger, so valgrind also checks how the messages are read.
//!
//!     cargo run --release --example lifecycle_cycles -- 10000
//!     scripts/memcheck 10000        (the same under valgrind memcheck)
//!
//! Exits non-zero if any call answers other than expected.

use fmi_exporter::fmi2::types::*;
use fmi2_host::{Fmi, Fmu, Log};

use std::ffi::CString;
use std::ptr;

// The models of this crate, which fmi2Instantiate serves in this binary.
use flexjoint_fmu as _;

fn check(what: &str, got: fmi2Status, want: fmi2Status) {
    if got != want {
        eprintln!("{what}: {got:?}, expected {want:?}");
        std::process::exit(2);
    }
}

/// One life cycle; returns the number of messages logged.
fn cycle(n: usize) -> usize {
    let specs = fmi_exporter::engine::registry::models();
    let spec = specs[n % specs.len()];
    let fmi = Fmi::linked();
    let mut fmu = Fmu::with_log(fmi, spec, &CString::new(format!("cycle {n}")).unwrap(), Log::default());
    let c = fmu.c;
    let (parameter, value) = match spec.name {
        "FlexibleJoint" => ("q1_0", 0.3),
        "Reference" => ("omega", 2.0),
        "FlexibleJointDrive" => ("q2_0", 0.3),
        _ => ("Ts", 0.005),
    };
    fmu.initialize(0.0, &[(parameter, value)]);
    for _ in 0..5 {
        check("step", fmu.step(1e-3), fmi2OK);
    }
    // SAFETY: every pointer is valid for its call, `bytes` holds `size`
    // bytes, and every FMU state is this instance's and freed at most once.
    unsafe {
        let mut state: fmi2FMUstate = ptr::null_mut();
        check("get state", (fmi.get_fmu_state)(c, &mut state), fmi2OK);
        let t_saved = fmu.time;
        for _ in 0..5 {
            check("step", fmu.step(1e-3), fmi2OK);
        }
        check("set state", (fmi.set_fmu_state)(c, state), fmi2OK);
        fmu.time = t_saved;
        let mut size = 0usize;
        check("size", (fmi.serialized_fmu_state_size)(c, state, &mut size), fmi2OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        check("serialize", (fmi.serialize_fmu_state)(c, state, bytes.as_mut_ptr(), size), fmi2OK);
        let mut copy: fmi2FMUstate = ptr::null_mut();
        check("deserialize", (fmi.deserialize_fmu_state)(c, bytes.as_ptr(), size, &mut copy), fmi2OK);
        check("deserialize truncated", (fmi.deserialize_fmu_state)(c, bytes.as_ptr(), size / 2, &mut copy), fmi2Error);
        check("set copy", (fmi.set_fmu_state)(c, copy), fmi2OK);
        check("free state", (fmi.free_fmu_state)(c, &mut state), fmi2OK);
        // Every other cycle leaves the copy for fmi2FreeInstance to free.
        if n.is_multiple_of(2) {
            check("free copy", (fmi.free_fmu_state)(c, &mut copy), fmi2OK);
        }
    }
    for _ in 0..5 {
        check("step", fmu.step(1e-3), fmi2OK);
    }
    let mut out = 0.0;
    // SAFETY: one value reference and one value, both valid.
    check("get", unsafe { (fmi.get_real)(c, &0, 1, &mut out) }, fmi2OK);
    // SAFETY: as above (the value reference is unknown, which is refused).
    check("refused get", unsafe { (fmi.get_real)(c, &9999, 1, &mut out) }, fmi2Error);
    fmu.terminate();
    fmu.free();
    let records = fmu.log.all();
    if records.iter().any(|r| r.message.starts_with("<format was") || r.message.is_empty()) {
        eprintln!("a message not passed as \"%s\" or empty: {records:?}");
        std::process::exit(2);
    }
    records.len()
}

fn main() {
    let cycles: usize = std::env::args().nth(1).map(|a| a.parse().expect("the number of cycles")).unwrap_or(1000);
    let started = std::time::Instant::now();
    let messages: usize = (0..cycles).map(cycle).sum();
    if messages != 2 * cycles {
        eprintln!("{messages} log messages, expected {}", 2 * cycles);
        std::process::exit(2);
    }
    println!(
        "{cycles} life cycles over {} models in {:.2} s, {messages} refusals logged",
        fmi_exporter::engine::registry::models().len(),
        started.elapsed().as_secs_f64()
    );
}
