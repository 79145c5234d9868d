//! A small FMI host (FMI 2.0 co-simulation and Model Exchange, and FMI 3.0
//! in `fmi3`) for this workspace's own checks: the
//! Rust integration tests, the benchmarks and the memory-check example.
//! Dev-only: nothing here is shipped.
//!
//! - [`Fmi`]: the FMI 2.0 functions as a table of C function pointers, taken
//!   from a dlopened FMU binary ([`Fmi::loaded`]) or from the exports linked
//!   into the running binary ([`Fmi::linked`]);
//! - the logger: `src/logger.c`, a real variadic C function (stable Rust
//!   cannot define one, and transmuting a Rust function to the variadic type
//!   is undefined behaviour), which formats the message and hands it to a
//!   [`Log`];
//! - [`Fmu`]: one instance with its own log, driven as a host drives it;
//! - [`CountingAllocator`]: tells whether a sequence of calls leaked.

use fmi_exporter::fmi2::types::*;
use fmi_exporter::fmi2::xml;
use fmi_exporter::{ModelSpec, Type};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr;
use std::sync::{Mutex, OnceLock};

pub use fmi_exporter::fmi2::types::{fmi2Discard, fmi2Error, fmi2Fatal, fmi2OK, fmi2Pending, fmi2Warning};

pub mod fmi3;
mod model_exchange;
pub use model_exchange::MeFunctions;

// ---------------------------------------------------------------------------
// The logger

unsafe extern "C" {
    /// `src/logger.c`: formats the message and hands it to the
    /// environment's sink (a [`Log`]), or prints it without one.
    fn fmi2_host_logger(
        environment: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
    fn fmi2_host_log_count() -> u64;
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

/// Messages every instance of this process has sent to the logger so far.
pub fn log_count() -> u64 {
    // SAFETY: reads a counter of logger.c; no arguments, no preconditions.
    unsafe { fmi2_host_log_count() }
}

/// One message as the logger received it.
#[derive(Clone, Debug)]
pub struct Record {
    pub status: fmi2Status,
    pub category: String,
    /// The formatted message; `<format was ...>` if the FMU did not pass
    /// `"%s"` as the format (ours always do: a message may contain '%').
    pub message: String,
    pub instance_name: String,
}

/// The logger's prototype without the variadic part, as logger.c calls it.
type Sink = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, fmi2String);

/// Where one instance's messages go; its address is the
/// `componentEnvironment` the instance hands back to the logger.
#[repr(C)]
pub struct Log {
    /// First field, read by logger.c (`struct fmi2_host_environment`).
    sink: Sink,
    /// Also print every message to stderr (the benchmarks: a message there
    /// means a failed call).
    echo: bool,
    records: Mutex<Vec<Record>>,
}

impl Default for Log {
    fn default() -> Self {
        Log { sink: record_message, echo: false, records: Mutex::default() }
    }
}

impl Log {
    /// A log that also prints every message to stderr.
    pub fn echoing() -> Self {
        Log { echo: true, ..Log::default() }
    }
    pub fn len(&self) -> usize {
        self.records.lock().unwrap().len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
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
    if p.is_null() {
        return "<NULL>".into();
    }
    // SAFETY: non-NULL strings the FMU passes to the logger are
    // NUL-terminated and live for the call (FMI 2.0, 2.1.5).
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// The sink logger.c calls with the format and the formatted message.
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
    // SAFETY: logger.c calls the sink only with an environment that starts
    // with it, and every such environment is a live `Log` (`callbacks`).
    let log = unsafe { &*(environment as *const Log) };
    if log.echo {
        eprintln!("[{}] {} ({:?}): {}", record.instance_name, record.category, record.status, record.message);
    }
    log.records.lock().unwrap().push(record);
}

unsafe extern "C" fn host_calloc(n: usize, size: usize) -> *mut c_void {
    // SAFETY: the C allocator, called as FMI's allocateMemory is.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn host_free(p: *mut c_void) {
    // SAFETY: `p` came from `host_calloc` (or is NULL), as FMI requires.
    unsafe { free(p) }
}

/// Callbacks whose logger appends to `log` (which must outlive the instance).
pub fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(fmi2_host_logger),
        allocateMemory: Some(host_calloc),
        freeMemory: Some(host_free),
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

// ---------------------------------------------------------------------------
// Counting allocator: live blocks and bytes allocated by the current thread.

/// A global allocator that counts, per thread, the blocks and bytes not yet
/// freed: `#[global_allocator] static A: CountingAllocator = CountingAllocator;`.
pub struct CountingAllocator;

thread_local! {
    static LIVE_BLOCKS: Cell<i64> = const { Cell::new(0) };
    static LIVE_BYTES: Cell<i64> = const { Cell::new(0) };
    static ALLOCATIONS_MADE: Cell<u64> = const { Cell::new(0) };
}

fn count(blocks: i64, bytes: i64) {
    // try_with: the thread-locals may be gone while a thread is exiting.
    let _ = LIVE_BLOCKS.try_with(|c| c.set(c.get() + blocks));
    let _ = LIVE_BYTES.try_with(|c| c.set(c.get() + bytes));
    if blocks > 0 || bytes > 0 {
        // An allocation, or a reallocation that grew.
        let _ = ALLOCATIONS_MADE.try_with(|c| c.set(c.get() + 1));
    }
}

// SAFETY: every method forwards to the system allocator with the caller's
// arguments unchanged and only counts on the side.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is GlobalAlloc::alloc's.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(1, layout.size() as i64);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for alloc.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            count(1, layout.size() as i64);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        // SAFETY: `p` was allocated by this allocator, hence by System.
        unsafe { System.dealloc(p, layout) };
        count(-1, -(layout.size() as i64));
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as for dealloc; the caller's contract is GlobalAlloc::realloc's.
        let q = unsafe { System.realloc(p, layout, new_size) };
        if !q.is_null() {
            count(0, new_size as i64 - layout.size() as i64);
        }
        q
    }
}

/// How many allocations (and growing reallocations) this thread has made,
/// freed or not: a step path that allocates and frees shows here.
pub fn allocations_made() -> u64 {
    ALLOCATIONS_MADE.with(Cell::get)
}

/// (blocks, bytes) allocated and not yet freed by this thread.
pub fn live_allocations() -> (i64, i64) {
    (LIVE_BLOCKS.with(Cell::get), LIVE_BYTES.with(Cell::get))
}

// ---------------------------------------------------------------------------
// The FMI functions

pub type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
pub type FreeInstance = unsafe extern "C" fn(fmi2Component);
pub type SetupExperiment =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
pub type Transition = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type GetReal = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status;
pub type SetReal = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status;
pub type SetInteger =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> fmi2Status;
pub type SetBoolean =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean) -> fmi2Status;
pub type DoStep = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
pub type GetFmuState = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
pub type SetFmuState = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
pub type FreeFmuState = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
pub type SerializedSize = unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
pub type Serialize = unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
pub type DeSerialize = unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
pub type GetDirectionalDerivative = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
    *mut fmi2Real,
) -> fmi2Status;

/// The FMI 2.0 functions a co-simulation host calls, as C function
/// pointers: every call of [`Fmu`] goes through one of these, as in a host.
pub struct Fmi {
    pub instantiate: Instantiate,
    pub free_instance: FreeInstance,
    pub setup_experiment: SetupExperiment,
    pub enter_initialization_mode: Transition,
    pub exit_initialization_mode: Transition,
    pub terminate: Transition,
    pub get_real: GetReal,
    pub set_real: SetReal,
    pub set_integer: SetInteger,
    pub set_boolean: SetBoolean,
    pub do_step: DoStep,
    pub get_fmu_state: GetFmuState,
    pub set_fmu_state: SetFmuState,
    pub free_fmu_state: FreeFmuState,
    pub serialized_fmu_state_size: SerializedSize,
    pub serialize_fmu_state: Serialize,
    pub deserialize_fmu_state: DeSerialize,
    pub get_directional_derivative: GetDirectionalDerivative,
    /// The Model Exchange functions.
    pub me: MeFunctions,
}

impl Fmi {
    /// The exporter's `extern "C"` functions linked into this binary (with
    /// the models of the FMU crate it links): the same code as the `.so`,
    /// but running under this binary's global allocator.
    pub fn linked() -> &'static Fmi {
        use fmi_exporter::fmi2::api;
        static LINKED: Fmi = Fmi {
            instantiate: api::fmi2Instantiate,
            free_instance: api::fmi2FreeInstance,
            setup_experiment: api::fmi2SetupExperiment,
            enter_initialization_mode: api::fmi2EnterInitializationMode,
            exit_initialization_mode: api::fmi2ExitInitializationMode,
            terminate: api::fmi2Terminate,
            get_real: api::fmi2GetReal,
            set_real: api::fmi2SetReal,
            set_integer: api::fmi2SetInteger,
            set_boolean: api::fmi2SetBoolean,
            do_step: api::fmi2DoStep,
            get_fmu_state: api::fmi2GetFMUstate,
            set_fmu_state: api::fmi2SetFMUstate,
            free_fmu_state: api::fmi2FreeFMUstate,
            serialized_fmu_state_size: api::fmi2SerializedFMUstateSize,
            serialize_fmu_state: api::fmi2SerializeFMUstate,
            deserialize_fmu_state: api::fmi2DeSerializeFMUstate,
            get_directional_derivative: api::fmi2GetDirectionalDerivative,
            me: MeFunctions::LINKED,
        };
        &LINKED
    }

    /// The functions of a dlopened FMU binary, resolved by name as a host
    /// does.
    ///
    /// # Safety
    /// `library` must be an FMI 2.0 binary and must stay
    /// loaded as long as the table is used.
    pub unsafe fn loaded(library: &libloading::Library) -> Result<Self, libloading::Error> {
        // SAFETY: the caller promises an FMI 2.0 binary, whose symbols of
        // these names have exactly these types (fmi2FunctionTypes.h).
        unsafe {
            Ok(Fmi {
                instantiate: *library.get(b"fmi2Instantiate")?,
                free_instance: *library.get(b"fmi2FreeInstance")?,
                setup_experiment: *library.get(b"fmi2SetupExperiment")?,
                enter_initialization_mode: *library.get(b"fmi2EnterInitializationMode")?,
                exit_initialization_mode: *library.get(b"fmi2ExitInitializationMode")?,
                terminate: *library.get(b"fmi2Terminate")?,
                get_real: *library.get(b"fmi2GetReal")?,
                set_real: *library.get(b"fmi2SetReal")?,
                set_integer: *library.get(b"fmi2SetInteger")?,
                set_boolean: *library.get(b"fmi2SetBoolean")?,
                do_step: *library.get(b"fmi2DoStep")?,
                get_fmu_state: *library.get(b"fmi2GetFMUstate")?,
                set_fmu_state: *library.get(b"fmi2SetFMUstate")?,
                free_fmu_state: *library.get(b"fmi2FreeFMUstate")?,
                serialized_fmu_state_size: *library.get(b"fmi2SerializedFMUstateSize")?,
                serialize_fmu_state: *library.get(b"fmi2SerializeFMUstate")?,
                deserialize_fmu_state: *library.get(b"fmi2DeSerializeFMUstate")?,
                get_directional_derivative: *library.get(b"fmi2GetDirectionalDerivative")?,
                me: MeFunctions::loaded(library)?,
            })
        }
    }
}

// ---------------------------------------------------------------------------
// Models

/// The model named `name` among those the linked FMU crate exports.
pub fn spec(name: &str) -> &'static ModelSpec {
    fmi_exporter::engine::registry::models()
        .iter()
        .copied()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no model {name}"))
}

/// The GUID of `spec` as the exporter computes it, computed once per model
/// so that what the host does is not counted as the FMU's.
pub fn guid(spec: &ModelSpec) -> &'static CStr {
    static GUIDS: OnceLock<Vec<(&'static str, CString)>> = OnceLock::new();
    let guids = GUIDS.get_or_init(|| {
        fmi_exporter::engine::registry::models().iter().map(|s| (s.name, CString::new(xml::guid(s)).unwrap())).collect()
    });
    guids.iter().find(|(name, _)| *name == spec.name).map(|(_, g)| g.as_c_str()).expect("model not in the registry")
}

/// The value reference of `name` in `spec`, looked up by name as a host
/// reading modelDescription.xml does.
pub fn vr(spec: &ModelSpec, name: &str) -> u32 {
    spec.variable_named(name).unwrap_or_else(|| panic!("{} has no variable {name}", spec.name)).value_reference
}

/// The declared start value of `name` (the FMU's default).
pub fn start(spec: &ModelSpec, name: &str) -> f64 {
    spec.variables[vr(spec, name) as usize].start.unwrap_or_else(|| panic!("{name} has no start value"))
}

/// The value references of every variable of `spec` of type `kind`.
pub fn vrs_of_type(spec: &ModelSpec, kind: Type) -> Vec<u32> {
    spec.variables.iter().filter(|v| v.kind == kind).map(|v| v.value_reference).collect()
}

#[inline(always)]
fn check(status: fmi2Status, function: &'static str, model: &'static str) {
    if status != fmi2OK {
        failed(status, function, model)
    }
}

#[cold]
#[inline(never)]
fn failed(status: fmi2Status, function: &'static str, model: &'static str) -> ! {
    panic!("{function} of {model} returned {status:?} (the logger's message is above)")
}

// ---------------------------------------------------------------------------
// One instance

/// An instance with its own log; freed on drop unless already freed.
pub struct Fmu {
    pub fmi: &'static Fmi,
    pub c: fmi2Component,
    pub spec: &'static ModelSpec,
    /// The model's name.
    pub model: &'static str,
    pub log: Box<Log>,
    /// The host's communication time.
    pub time: f64,
}

impl Fmu {
    /// An instance of `model` through the linked exports, named "instance".
    pub fn new(model: &'static str) -> Self {
        Self::named(model, "instance")
    }

    /// An instance of `model` through the linked exports.
    pub fn named(model: &'static str, name: &str) -> Self {
        Self::with_log(Fmi::linked(), spec(model), &CString::new(name).unwrap(), Log::default())
    }

    /// An instance of `spec` through `fmi` (co-simulation, logging off, the
    /// exporter's GUID of `spec`) whose messages are also printed.
    pub fn instantiate(fmi: &'static Fmi, spec: &'static ModelSpec, instance_name: &CStr) -> Self {
        Self::with_log(fmi, spec, instance_name, Log::echoing())
    }

    /// A co-simulation instance of `spec` through `fmi` whose messages go to `log`.
    pub fn with_log(fmi: &'static Fmi, spec: &'static ModelSpec, instance_name: &CStr, log: Log) -> Self {
        Self::with_type(fmi, spec, instance_name, log, fmi2CoSimulation)
    }

    /// An instance for `fmu_type` (co-simulation or Model Exchange).
    pub fn with_type(
        fmi: &'static Fmi,
        spec: &'static ModelSpec,
        instance_name: &CStr,
        log: Log,
        fmu_type: fmi2Type,
    ) -> Self {
        let log = Box::new(log);
        let functions = callbacks(&log);
        // SAFETY: every pointer is valid for the call; the logger's
        // environment (`log`) is boxed and lives as long as the instance.
        let c = unsafe {
            (fmi.instantiate)(
                instance_name.as_ptr(),
                fmu_type,
                guid(spec).as_ptr(),
                c"file:///".as_ptr(),
                &functions,
                fmi2False,
                fmi2False,
            )
        };
        assert!(
            !c.is_null(),
            "fmi2Instantiate({}) returned NULL ({:?}): does the library know the exporter's GUID? \
             rebuild it (scripts/build-fmus)",
            spec.name,
            log.all()
        );
        Fmu { fmi, c, spec, model: spec.name, log, time: 0.0 }
    }

    /// Wraps an instance of `spec` that the caller instantiated through
    /// `fmi` with `callbacks(&log)`.
    pub fn adopt(fmi: &'static Fmi, spec: &'static ModelSpec, c: fmi2Component, log: Box<Log>) -> Self {
        Fmu { fmi, c, spec, model: spec.name, log, time: 0.0 }
    }

    pub fn vr(&self, name: &str) -> u32 {
        vr(self.spec, name)
    }

    /// The instance's state machine state, as the exporter's test accessor
    /// reads it (only for instances of the linked exports).
    pub fn state(&self) -> fmi_exporter::engine::state::InstanceState {
        self.view().state
    }

    /// How many FMU states the instance holds for the host.
    pub fn live_fmu_states(&self) -> usize {
        self.view().live_fmu_states
    }

    /// The instance as the exporter's test accessor shows it.
    pub fn view(&self) -> fmi_exporter::testing::InstanceView {
        assert!(!self.c.is_null(), "instance already freed");
        // SAFETY: `c` is a live instance that fmi2Instantiate returned.
        unsafe { fmi_exporter::testing::inspect(self.c) }.expect("an instance of the linked exports")
    }

    pub fn setup_experiment(&self, start_time: f64) {
        // SAFETY: `c` is live; scalar arguments only.
        let status = unsafe { (self.fmi.setup_experiment)(self.c, fmi2False, 0.0, start_time, fmi2False, 0.0) };
        check(status, "fmi2SetupExperiment", self.model);
    }

    pub fn enter_initialization_mode(&self) {
        // SAFETY: `c` is live.
        check(unsafe { (self.fmi.enter_initialization_mode)(self.c) }, "fmi2EnterInitializationMode", self.model);
    }

    pub fn exit_initialization_mode(&self) {
        // SAFETY: `c` is live.
        check(unsafe { (self.fmi.exit_initialization_mode)(self.c) }, "fmi2ExitInitializationMode", self.model);
    }

    /// Sets one variable by name with the setter of its declared type.
    pub fn set(&self, name: &str, value: f64) {
        let vr = [self.vr(name)];
        let status = match self.spec.variables[vr[0] as usize].kind {
            // SAFETY (all three): one value reference and one value, both valid.
            // SAFETY: one value reference and one value of the setter's type, both valid.
            Type::Real => unsafe { (self.fmi.set_real)(self.c, vr.as_ptr(), 1, &value) },
            // SAFETY: one value reference and one value of the setter's type, both valid.
            Type::Integer => unsafe { (self.fmi.set_integer)(self.c, vr.as_ptr(), 1, &(value as fmi2Integer)) },
            // SAFETY: one value reference and one value of the setter's type, both valid.
            Type::Boolean => unsafe {
                (self.fmi.set_boolean)(self.c, vr.as_ptr(), 1, &(if value != 0.0 { fmi2True } else { fmi2False }))
            },
        };
        check(status, "fmi2Set*", self.model);
    }

    /// fmi2GetReal into `out`, which must be as long as `vrs`; panics
    /// unless fmi2OK.
    #[inline(always)]
    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) {
        debug_assert_eq!(vrs.len(), out.len());
        let n = vrs.len().min(out.len());
        // SAFETY: both arrays hold at least n elements.
        let status = unsafe { (self.fmi.get_real)(self.c, vrs.as_ptr(), n, out.as_mut_ptr()) };
        check(status, "fmi2GetReal", self.model);
    }

    /// fmi2SetReal of `values`, as long as `vrs`; panics unless fmi2OK.
    #[inline(always)]
    pub fn set_real(&self, vrs: &[u32], values: &[f64]) {
        debug_assert_eq!(vrs.len(), values.len());
        let n = vrs.len().min(values.len());
        // SAFETY: both arrays hold at least n elements.
        let status = unsafe { (self.fmi.set_real)(self.c, vrs.as_ptr(), n, values.as_ptr()) };
        check(status, "fmi2SetReal", self.model);
    }

    /// fmi2DoStep from `t` by `h`; panics unless fmi2OK.
    #[inline(always)]
    pub fn do_step(&self, t: f64, h: f64) {
        // SAFETY: `c` is live; scalar arguments only.
        check(unsafe { (self.fmi.do_step)(self.c, t, h, fmi2True) }, "fmi2DoStep", self.model);
    }

    pub fn terminate(&self) {
        // SAFETY: `c` is live.
        check(unsafe { (self.fmi.terminate)(self.c) }, "fmi2Terminate", self.model);
    }

    /// fmi2GetDirectionalDerivative of the variables named `unknowns` along
    /// the change `seed` of those named `knowns`: the status and the
    /// derivatives (one per unknown).
    pub fn directional_derivative(&self, unknowns: &[&str], knowns: &[&str], seed: &[f64]) -> (fmi2Status, Vec<f64>) {
        assert_eq!(knowns.len(), seed.len());
        let unknown_vrs: Vec<u32> = unknowns.iter().map(|n| self.vr(n)).collect();
        let known_vrs: Vec<u32> = knowns.iter().map(|n| self.vr(n)).collect();
        let mut out = vec![0.0; unknowns.len()];
        // SAFETY: every array holds the number of elements passed with it.
        let status = unsafe {
            (self.fmi.get_directional_derivative)(
                self.c,
                unknown_vrs.as_ptr(),
                unknown_vrs.len(),
                known_vrs.as_ptr(),
                known_vrs.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (status, out)
    }

    /// fmi2SetReal by name; returns the status.
    pub fn set_reals(&self, values: &[(&str, f64)]) -> fmi2Status {
        let vrs: Vec<u32> = values.iter().map(|(n, _)| self.vr(n)).collect();
        let vals: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
        // SAFETY: both arrays hold vrs.len() elements.
        unsafe { (self.fmi.set_real)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }

    /// fmi2GetReal by name; asserts fmi2OK.
    pub fn get_reals(&self, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| self.vr(n)).collect();
        self.get_vrs(&vrs)
    }

    /// Every Real variable's value, by value reference.
    pub fn all_reals(&self) -> Vec<f64> {
        self.get_vrs(&vrs_of_type(self.spec, Type::Real))
    }

    fn get_vrs(&self, vrs: &[u32]) -> Vec<f64> {
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements.
        let status = unsafe { (self.fmi.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(status, fmi2OK, "{:?}", self.log.all());
        out
    }

    /// setupExperiment(start), initialization mode with `values`, exit.
    pub fn initialize(&mut self, start: f64, values: &[(&str, f64)]) {
        self.setup_experiment(start);
        self.initialize_after_setup(start, values);
    }

    /// As [`Fmu::initialize`], with a tolerance defined in fmi2SetupExperiment.
    pub fn initialize_with_tolerance(&mut self, start: f64, tolerance: f64, values: &[(&str, f64)]) {
        // SAFETY: `c` is live; scalar arguments only.
        let status = unsafe { (self.fmi.setup_experiment)(self.c, fmi2True, tolerance, start, fmi2False, 0.0) };
        check(status, "fmi2SetupExperiment", self.model);
        self.initialize_after_setup(start, values);
    }

    fn initialize_after_setup(&mut self, start: f64, values: &[(&str, f64)]) {
        self.enter_initialization_mode();
        if !values.is_empty() {
            assert_eq!(self.set_reals(values), fmi2OK, "{:?}", self.log.all());
        }
        // SAFETY: `c` is live.
        let status = unsafe { (self.fmi.exit_initialization_mode)(self.c) };
        assert_eq!(status, fmi2OK, "{:?}", self.log.all());
        self.time = start;
    }

    /// One step from the host's time; the time advances on fmi2OK.
    pub fn step(&mut self, h: f64) -> fmi2Status {
        // SAFETY: `c` is live; scalar arguments only.
        let status = unsafe { (self.fmi.do_step)(self.c, self.time, h, fmi2True) };
        if status == fmi2OK {
            self.time += h;
        }
        status
    }

    /// The instance's complete state as serialized bytes (get, serialize,
    /// free), or None if the FMU state cannot be taken now.
    pub fn snapshot(&self) -> Option<Vec<u8>> {
        let mut state: fmi2FMUstate = ptr::null_mut();
        let fmi = self.fmi;
        // SAFETY: every pointer is valid for its call; `bytes` holds `size`
        // bytes; the state is the instance's own and freed once.
        unsafe {
            if (fmi.get_fmu_state)(self.c, &mut state) != fmi2OK {
                return None;
            }
            let mut size = 0usize;
            assert_eq!((fmi.serialized_fmu_state_size)(self.c, state, &mut size), fmi2OK);
            let mut bytes = vec![0u8; size];
            assert_eq!((fmi.serialize_fmu_state)(self.c, state, bytes.as_mut_ptr() as *mut fmi2Byte, size), fmi2OK);
            assert_eq!((fmi.free_fmu_state)(self.c, &mut state), fmi2OK);
            assert!(state.is_null());
            Some(bytes)
        }
    }

    /// The messages of category logStatusError logged from `start` on.
    pub fn error_messages_since(&self, start: usize) -> Vec<Record> {
        self.log.since(start).into_iter().filter(|r| r.category == "logStatusError").collect()
    }

    /// fmi2FreeInstance, once.
    pub fn free(&mut self) {
        if !self.c.is_null() {
            // SAFETY: `c` is live and freed only here, once.
            unsafe { (self.fmi.free_instance)(self.c) };
            self.c = ptr::null_mut();
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        self.free();
    }
}
