//! Runs N complete life cycles of the FMUs through the exported FMI
//! functions, as a host would, for a memory checker:
//! instantiate, set up, initialize (with parameters), step, save the FMU
//! state, step on, restore it, serialize and deserialize it, a refused call
//! (logged), terminate, free. The cycles rotate over the four models.
//!
//!     cargo run --release --example lifecycle_cycles -- 10000
//!     scripts/memcheck 10000        (the same under valgrind memcheck)
//!
//! Exits non-zero if any call answers other than expected.

use fmi_exporter::fmi2::api::*;
use fmi_exporter::fmi2::types::*;
use fmi_exporter::fmi2::xml;
use fmi2Status::{fmi2Error, fmi2OK};
use std::ffi::{CString, c_char};
use std::ptr;
use std::sync::atomic::{AtomicUsize, Ordering};

static MESSAGES: AtomicUsize = AtomicUsize::new(0);

/// The FMI logger is variadic; these FMUs always call it with the format
/// "%s" and the message as the one variadic argument, which on x86_64
/// System V and AArch64 Linux arrives exactly like a sixth named argument,
/// so this non-variadic function can stand in for it (see tests/common).
unsafe extern "C" fn logger(
    _environment: fmi2ComponentEnvironment,
    _instance: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    format: fmi2String,
    message: fmi2String,
) {
    // Read the strings as a host would (valgrind checks those reads).
    let format = unsafe { std::ffi::CStr::from_ptr(format) };
    assert_eq!(format.to_bytes(), b"%s");
    let message = unsafe { std::ffi::CStr::from_ptr(message as *const c_char) };
    assert!(!message.to_bytes().is_empty());
    MESSAGES.fetch_add(1, Ordering::Relaxed);
}

type Variadic = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
type Fixed = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, fmi2String);

#[cfg(not(any(all(target_arch = "x86_64", not(windows)), all(target_arch = "aarch64", target_os = "linux"))))]
compile_error!("the logger relies on the x86_64 System V or AArch64 Linux calling convention");

fn check(what: &str, got: fmi2Status, want: fmi2Status) {
    if got != want {
        eprintln!("{what}: {got:?}, expected {want:?}");
        std::process::exit(2);
    }
}

fn vr(spec: &fmi_exporter::ModelSpec, name: &str) -> u32 {
    spec.variables.iter().find(|v| v.name == name).expect("declared").value_reference
}

fn cycle(n: usize, guids: &[CString]) {
    let specs = flexjoint_fmu::registry();
    let index = n % specs.len();
    let spec = specs[index];
    let functions = fmi2CallbackFunctions {
        logger: Some(unsafe { std::mem::transmute::<Fixed, Variadic>(logger) }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let name = CString::new(format!("cycle {n}")).unwrap();
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guids[index].as_ptr(),
            ptr::null(),
            &functions,
            fmi2False,
            fmi2False,
        );
        if c.is_null() {
            eprintln!("fmi2Instantiate of {} failed", spec.name);
            std::process::exit(2);
        }
        check("setup", fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
        check("enter", fmi2EnterInitializationMode(c), fmi2OK);
        let (parameter, value) = match spec.name {
            "FlexibleJoint" => ("q1_0", 0.3),
            "Reference" => ("omega", 2.0),
            _ => ("Ts", 0.005),
        };
        check("set parameter", fmi2SetReal(c, &vr(spec, parameter), 1, &value), fmi2OK);
        check("exit", fmi2ExitInitializationMode(c), fmi2OK);
        let step = |c, t: &mut f64, k: usize| {
            for _ in 0..k {
                check("step", fmi2DoStep(c, *t, 1e-3, fmi2True), fmi2OK);
                *t += 1e-3;
            }
        };
        let mut t = 0.0;
        step(c, &mut t, 5);
        let mut state: fmi2FMUstate = ptr::null_mut();
        check("get state", fmi2GetFMUstate(c, &mut state), fmi2OK);
        let t_saved = t;
        step(c, &mut t, 5);
        check("set state", fmi2SetFMUstate(c, state), fmi2OK);
        t = t_saved;
        let mut size = 0usize;
        check("size", fmi2SerializedFMUstateSize(c, state, &mut size), fmi2OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        check("serialize", fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size), fmi2OK);
        let mut copy: fmi2FMUstate = ptr::null_mut();
        check("deserialize", fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut copy), fmi2OK);
        check("deserialize truncated", fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size / 2, &mut copy), fmi2Error);
        check("set copy", fmi2SetFMUstate(c, copy), fmi2OK);
        check("free state", fmi2FreeFMUstate(c, &mut state), fmi2OK);
        // Every other cycle leaves the copy for fmi2FreeInstance to free.
        if n.is_multiple_of(2) {
            check("free copy", fmi2FreeFMUstate(c, &mut copy), fmi2OK);
        }
        step(c, &mut t, 5);
        let mut out = 0.0;
        check("get", fmi2GetReal(c, &0, 1, &mut out), fmi2OK);
        check("refused get", fmi2GetReal(c, &9999, 1, &mut out), fmi2Error);
        check("terminate", fmi2Terminate(c), fmi2OK);
        fmi2FreeInstance(c);
    }
}

fn main() {
    let cycles: usize = std::env::args().nth(1).map(|a| a.parse().expect("the number of cycles")).unwrap_or(1000);
    let guids: Vec<CString> = flexjoint_fmu::registry().iter().map(|s| CString::new(xml::guid(s)).unwrap()).collect();
    let started = std::time::Instant::now();
    for n in 0..cycles {
        cycle(n, &guids);
    }
    let messages = MESSAGES.load(Ordering::Relaxed);
    if messages != 2 * cycles {
        eprintln!("{messages} log messages, expected {}", 2 * cycles);
        std::process::exit(2);
    }
    println!(
        "{cycles} life cycles over {} models in {:.2} s, {messages} refusals logged",
        guids.len(),
        started.elapsed().as_secs_f64()
    );
}
