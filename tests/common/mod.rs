//! A small FMI 2.0 host for the integration tests: it calls the crate's
//! exported `extern "C"` functions directly, exactly as a C host would
//! through the `.so`, with a logger that records every message, and a
//! counting allocator that tells whether a sequence of calls leaked.
#![allow(dead_code, non_snake_case)]

use fmi_exporter::fmi2::api::*;
use fmi_exporter::fmi2::instance::Instance;
use fmi_exporter::fmi2::state::InstanceState;
use fmi_exporter::fmi2::types::*;
use fmi_exporter::fmi2::xml;
use fmi_exporter::{ModelSpec, Type};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr;
use std::sync::Mutex;

pub use fmi2Status::*;

// ---------------------------------------------------------------------------
// Counting allocator: live blocks and bytes allocated by the current thread.

pub struct CountingAllocator;

thread_local! {
    static LIVE_BLOCKS: Cell<i64> = const { Cell::new(0) };
    static LIVE_BYTES: Cell<i64> = const { Cell::new(0) };
}

fn count(blocks: i64, bytes: i64) {
    // try_with: the thread-locals may be gone while a thread is exiting.
    let _ = LIVE_BLOCKS.try_with(|c| c.set(c.get() + blocks));
    let _ = LIVE_BYTES.try_with(|c| c.set(c.get() + bytes));
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(1, layout.size() as i64);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            count(1, layout.size() as i64);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) };
        count(-1, -(layout.size() as i64));
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let q = unsafe { System.realloc(p, layout, new_size) };
        if !q.is_null() {
            count(0, new_size as i64 - layout.size() as i64);
        }
        q
    }
}

/// (blocks, bytes) allocated and not yet freed by this thread.
pub fn live_allocations() -> (i64, i64) {
    (LIVE_BLOCKS.with(Cell::get), LIVE_BYTES.with(Cell::get))
}

// ---------------------------------------------------------------------------
// The logger

#[derive(Clone, Debug)]
pub struct Record {
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
    pub instance_name: String,
}

/// Where one instance's messages go; its address is the
/// `componentEnvironment` the instance hands back to the logger.
#[derive(Default)]
pub struct Log {
    records: Mutex<Vec<Record>>,
}

impl Log {
    pub fn len(&self) -> usize {
        self.records.lock().unwrap().len()
    }
    pub fn since(&self, start: usize) -> Vec<Record> {
        self.records.lock().unwrap()[start..].to_vec()
    }
    pub fn all(&self) -> Vec<Record> {
        self.since(0)
    }
    pub fn clear(&self) {
        self.records.lock().unwrap().clear();
    }
}

fn text(p: *const c_char) -> String {
    if p.is_null() { "<NULL>".into() } else { unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned() }
}

/// The logger as a test defines it: the FMI logger type is variadic, which
/// stable Rust cannot define, but these FMUs always call it with the format
/// `"%s"` and exactly one variadic argument, the message. On x86_64 System V
/// (and on AArch64 Linux, AAPCS64) a variadic argument of pointer type is
/// passed exactly like a sixth named argument, and a callee that reads
/// exactly its declared arguments ignores the vector-register count (`%al`)
/// a variadic call sets, so this non-variadic function receives a variadic
/// call correctly. Test-only; a real host writes its logger in C.
unsafe extern "C" fn record_message(
    environment: fmi2ComponentEnvironment,
    instance_name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    message: fmi2String,
) {
    let format = text(format);
    let message = if format == "%s" { text(message) } else { format!("<format was {format:?}, not \"%s\">") };
    let record = Record { status, category: text(category), message, instance_name: text(instance_name) };
    if environment.is_null() {
        eprintln!("message without environment: {record:?}");
        return;
    }
    // SAFETY: every environment these tests pass is a live `Log`.
    let log = unsafe { &*(environment as *const Log) };
    log.records.lock().unwrap().push(record);
}

#[cfg(not(any(all(target_arch = "x86_64", not(windows)), all(target_arch = "aarch64", target_os = "linux"))))]
compile_error!("the test logger relies on the x86_64 System V or AArch64 Linux calling convention; see record_message");

type VariadicLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
type FixedLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, fmi2String);

pub fn logger() -> VariadicLogger {
    // SAFETY: see `record_message`.
    unsafe { std::mem::transmute::<FixedLogger, VariadicLogger>(record_message) }
}

/// Callbacks whose logger appends to `log`.
pub fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(logger()),
        allocateMemory: Some(host_calloc),
        freeMemory: Some(host_free),
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

unsafe extern "C" fn host_calloc(n: usize, size: usize) -> *mut c_void {
    unsafe extern "C" {
        fn calloc(n: usize, size: usize) -> *mut c_void;
    }
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn host_free(p: *mut c_void) {
    unsafe extern "C" {
        fn free(p: *mut c_void);
    }
    unsafe { free(p) }
}

// ---------------------------------------------------------------------------
// Models

pub fn spec(model: &str) -> &'static ModelSpec {
    flexjoint_fmu::registry().iter().copied().find(|s| s.name == model).unwrap_or_else(|| panic!("no model {model}"))
}

pub fn guid(model: &str) -> CString {
    CString::new(xml::guid(spec(model))).unwrap()
}

pub fn vr(model: &str, name: &str) -> u32 {
    spec(model)
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{model} has no variable {name}"))
        .value_reference
}

/// The value references of every variable of `model` of type `kind`.
pub fn vrs_of_type(model: &str, kind: Type) -> Vec<u32> {
    spec(model).variables.iter().filter(|v| v.kind == kind).map(|v| v.value_reference).collect()
}

pub const MODELS: [&str; 4] = ["FlexibleJoint", "SynergeticController", "SlidingModeController", "Reference"];

// ---------------------------------------------------------------------------
// One instance

/// An instance with its own log; freed on drop unless already freed.
pub struct Fmu {
    pub c: fmi2Component,
    pub model: &'static str,
    pub log: Box<Log>,
    /// The host's communication time.
    pub time: f64,
}

impl Fmu {
    pub fn new(model: &'static str) -> Self {
        Self::named(model, "instance")
    }

    pub fn named(model: &'static str, name: &str) -> Self {
        let log = Box::<Log>::default();
        let functions = callbacks(&log);
        let name = CString::new(name).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmi2CoSimulation,
                guid(model).as_ptr(),
                ptr::null(),
                &functions,
                fmi2False,
                fmi2False,
            )
        };
        assert!(!c.is_null(), "instantiating {model} failed: {:?}", log.all());
        Fmu { c, model, log, time: 0.0 }
    }

    pub fn vr(&self, name: &str) -> u32 {
        vr(self.model, name)
    }

    /// The instance's state machine state, read from the instance itself.
    pub fn state(&self) -> InstanceState {
        assert!(!self.c.is_null(), "instance already freed");
        unsafe { (*(self.c as *const Instance)).state }
    }

    pub fn live_fmu_states(&self) -> usize {
        unsafe { (*(self.c as *const Instance)).live_fmu_states() }
    }

    pub fn set_reals(&self, values: &[(&str, f64)]) -> fmi2Status {
        let vrs: Vec<u32> = values.iter().map(|(n, _)| self.vr(n)).collect();
        let vals: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }

    pub fn get_reals(&self, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| self.vr(n)).collect();
        let mut out = vec![0.0; vrs.len()];
        let status = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(status, fmi2OK, "{:?}", self.log.all());
        out
    }

    /// Every Real variable's value, by value reference.
    pub fn all_reals(&self) -> Vec<f64> {
        let vrs = vrs_of_type(self.model, Type::Real);
        let mut out = vec![0.0; vrs.len()];
        let status = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(status, fmi2OK, "{:?}", self.log.all());
        out
    }

    /// setupExperiment(start), initialization mode with `values`, exit.
    pub fn initialize(&mut self, start: f64, values: &[(&str, f64)]) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, fmi2False, 0.0, start, fmi2False, 0.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), fmi2OK);
            if !values.is_empty() {
                assert_eq!(self.set_reals(values), fmi2OK, "{:?}", self.log.all());
            }
            assert_eq!(fmi2ExitInitializationMode(self.c), fmi2OK, "{:?}", self.log.all());
        }
        self.time = start;
    }

    /// One step from the host's time; the time advances on fmi2OK.
    pub fn step(&mut self, h: f64) -> fmi2Status {
        let status = unsafe { fmi2DoStep(self.c, self.time, h, fmi2True) };
        if status == fmi2OK {
            self.time += h;
        }
        status
    }

    /// The instance's complete state as serialized bytes (get, serialize,
    /// free), or None if the FMU state cannot be taken now.
    pub fn snapshot(&self) -> Option<Vec<u8>> {
        let mut state: fmi2FMUstate = ptr::null_mut();
        unsafe {
            if fmi2GetFMUstate(self.c, &mut state) != fmi2OK {
                return None;
            }
            let mut size = 0usize;
            assert_eq!(fmi2SerializedFMUstateSize(self.c, state, &mut size), fmi2OK);
            let mut bytes = vec![0u8; size];
            assert_eq!(fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr() as *mut fmi2Byte, size), fmi2OK);
            assert_eq!(fmi2FreeFMUstate(self.c, &mut state), fmi2OK);
            assert!(state.is_null());
            Some(bytes)
        }
    }

    pub fn error_messages_since(&self, start: usize) -> Vec<Record> {
        self.log.since(start).into_iter().filter(|r| r.category == "logStatusError").collect()
    }

    pub fn free(&mut self) {
        if !self.c.is_null() {
            unsafe { fmi2FreeInstance(self.c) };
            self.c = ptr::null_mut();
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        self.free();
    }
}

/// The torque that makes the plant's step non-finite (fmi2Discard).
pub const HUGE_TORQUE: f64 = 1.7e308;
