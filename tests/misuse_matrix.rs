//! The misuse matrix: every exported FMI function, in every instance state a
//! host can reach, with valid and with bad arguments (NULL, zero-length, out
//! of range, unknown value references, wrong types, non-finite, foreign
//! pointers, damaged bytes). The expected outcome of each call is data, in
//! `tests/misuse_matrix.tsv`, explained and shown in `docs/MISUSE_MATRIX.md`
//! (whose table this test checks against the data; refresh it with
//! `MISUSE_MATRIX_REFRESH=1 cargo test --test misuse_matrix`).
//!
//! For every row the driver brings a fresh instance of the row's model into
//! the row's state, makes the call and asserts:
//! - the returned status (or instance / NULL / string) is the expected one;
//! - the instance's state afterwards is the expected one;
//! - a refused call (fmi2Error) logged why, naming the function, and had no
//!   effect at all: the instance's complete serialized FMU state is
//!   byte-identical before and after, and a getter wrote nothing;
//! - an fmi2OK call logged no error; an fmi2Discard logged why;
//! - the instance is still usable: fmi2Reset, a new initialization and a
//!   step give exactly the outputs of a fresh instance;
//! - nothing leaked: once the instances are freed, the thread's count of
//!   live heap blocks and bytes is what it was before the row.

mod common;

use common::matrix::{self, Row};
use common::*;
use fmi_exporter::engine::instance::Instance;
use fmi_exporter::engine::state::InstanceState;
use std::collections::BTreeSet;
use std::ffi::{CString, c_void};
use std::ptr;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

const DATA: &str = "tests/misuse_matrix.tsv";

const TABLE: matrix::Table = matrix::Table {
    data: DATA,
    doc: "docs/MISUSE_MATRIX.md",
    test: "misuse_matrix",
    states: &STATES,
    classes: &CLASSES,
};

/// The 44 functions of the FMI 2.0 common, co-simulation and Model Exchange
/// APIs, as the standard lists them (shared with fmu-tests/test_c_header.py).
fn exported() -> Vec<&'static str> {
    matrix::function_list(include_str!("fmi2_functions.txt"), "tests/fmi2_functions.txt", 44)
}

/// The states a host can bring an instance into (see the doc for error and
/// fatal), plus "none": calls without an instance. A state marked "(ME)" is
/// that of a Model Exchange instance; event mode and continuous-time mode
/// are reached only by one.
const STATES: [&str; 11] = [
    "none",
    "instantiated",
    "initialization mode",
    "step complete",
    "step failed",
    "terminated",
    "instantiated (ME)",
    "initialization mode (ME)",
    "event mode",
    "continuous-time mode",
    "terminated (ME)",
];

const ME_MARK: &str = " (ME)";

/// Whether the row's instance is a Model Exchange one.
fn is_model_exchange(state: &str) -> bool {
    state.ends_with(ME_MARK) || state == "event mode" || state == "continuous-time mode"
}

const CLASSES: [&str; 10] = [
    "valid",
    "null",
    "zero_length",
    "out_of_range",
    "unknown_reference",
    "wrong_type",
    "not_settable",
    "non_finite",
    "foreign",
    "damaged",
];

fn read_rows() -> Vec<Row> {
    let rows = matrix::read_rows(&TABLE);
    for row in &rows {
        assert!(exported().contains(&row.function.as_str()), "{DATA}:{}: unknown function {}", row.line, row.function);
    }
    rows
}

#[test]
fn the_document_shows_exactly_the_data() {
    matrix::check_document(&TABLE, &read_rows());
}

// ---------------------------------------------------------------------------
// Coverage of the data

fn state_by_name(name: &str) -> Option<InstanceState> {
    let name = name.strip_suffix(ME_MARK).unwrap_or(name);
    InstanceState::ALL.into_iter().find(|s| s.name() == name)
}

#[test]
fn the_data_covers_every_function_in_every_reachable_state() {
    let rows = read_rows();
    for function in exported() {
        assert!(rows.iter().any(|r| r.function == function), "{function} has no row");
    }
    // Every instance function in every reachable state, and without one.
    for function in fmi_exporter::engine::state::Function::ALL {
        for state in STATES {
            assert!(
                rows.iter()
                    .any(|r| r.function == fmi_exporter::fmi2::standard::function_name(function) && r.state == state),
                "{} has no row in state {state}",
                fmi_exporter::fmi2::standard::function_name(function)
            );
            if let Some(s) = state_by_name(state) {
                // Where the state machine allows the call, a valid call is tried.
                let interface = if is_model_exchange(state) {
                    fmi_exporter::Interface::ModelExchange
                } else {
                    fmi_exporter::Interface::CoSimulation
                };
                if fmi_exporter::fmi2::standard::FMI2.states.allows(function, s)
                    && function.interface().is_none_or(|i| i == interface)
                {
                    assert!(
                        rows.iter().any(|r| r.function == fmi_exporter::fmi2::standard::function_name(function)
                            && r.state == state
                            && r.class != "foreign"),
                        "{} in {state}: no row with the instance's own arguments",
                        fmi_exporter::fmi2::standard::function_name(function)
                    );
                } else {
                    let refused = rows.iter().filter(|r| {
                        r.function == fmi_exporter::fmi2::standard::function_name(function) && r.state == state
                    });
                    for r in refused {
                        assert_eq!(r.expected, "fmi2Error", "{DATA}:{}: not allowed in {state}", r.line);
                    }
                }
            }
        }
    }
    matrix::assert_no_duplicates(&TABLE, &rows);
}

// ---------------------------------------------------------------------------
// Running one row

#[derive(Debug, PartialEq)]
enum Outcome {
    Status(fmi2Status),
    Text(String),
    Instance(bool),
    Freed,
    Ignored,
}

impl Outcome {
    fn label(&self) -> String {
        match self {
            Outcome::Status(s) => fmi_exporter::fmi2::types::status_name(*s).to_string(),
            Outcome::Text(t) => format!("{t:?}"),
            Outcome::Instance(true) => "instance".into(),
            Outcome::Instance(false) => "NULL".into(),
            Outcome::Freed => "freed".into(),
            Outcome::Ignored => "ignored".into(),
        }
    }
}

/// Readable memory that is not an instance or an FMU state of ours, large
/// enough for what api.rs's documented safety contract asks of a pointer.
fn foreign_memory() -> Box<[u64; 1024]> {
    assert!(std::mem::size_of::<Instance>() <= 8 * 1024);
    Box::new([0u64; 1024])
}

struct Ctx {
    model: &'static str,
    fmu: Option<Fmu>,
    /// Another instance of the same model, for "another instance's state".
    other: Option<Fmu>,
    foreign: Box<[u64; 1024]>,
    /// The instance's serialized state and log length just before the call.
    before: Option<(Vec<u8>, usize)>,
    /// Set by getter cases: the output buffer kept its sentinel.
    output_untouched: Option<bool>,
    /// An instance that fmi2Instantiate returned, to free at the end.
    created: Option<(fmi2Component, Box<Log>)>,
}

impl Ctx {
    fn c(&self) -> fmi2Component {
        self.fmu.as_ref().map_or(ptr::null_mut(), |f| f.c)
    }
    fn fmu(&self) -> &Fmu {
        self.fmu.as_ref().expect("the row needs an instance")
    }
    fn foreign(&mut self) -> *mut c_void {
        self.foreign.as_mut_ptr() as *mut c_void
    }
    /// Takes the "before" picture; called right before the call under test
    /// (after any preparation the case needs).
    fn mark(&mut self) {
        if let Some(fmu) = &self.fmu {
            let bytes = fmu.snapshot().expect("every reachable state allows fmi2GetFMUstate");
            self.before = Some((bytes, fmu.log.len()));
        }
    }
    fn vr(&self, name: &str) -> u32 {
        vr(self.model, name)
    }
    fn own_state(&self) -> fmi2FMUstate {
        let mut state = ptr::null_mut();
        // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
        assert_eq!(unsafe { fmi2GetFMUstate(self.c(), &mut state) }, fmi2OK);
        state
    }
    fn other_state(&mut self) -> fmi2FMUstate {
        let other = self.other.get_or_insert_with(|| Fmu::new(self.model));
        let mut state = ptr::null_mut();
        // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
        assert_eq!(unsafe { fmi2GetFMUstate(other.c, &mut state) }, fmi2OK);
        state
    }
}

/// A fresh instance of `model` brought into `state` the way a host does.
/// Controllers sample with Ts = 5 ms once initialized.
fn reach(model: &'static str, state: &str) -> Fmu {
    let controller = model.ends_with("Controller");
    let values: &[(&str, f64)] = if controller { &[("Ts", 0.005)] } else { &[] };
    if is_model_exchange(state) {
        let mut fmu = Fmu::new_model_exchange(model);
        match state {
            "instantiated (ME)" => {}
            "initialization mode (ME)" => {
                fmu.setup_experiment(0.0);
                fmu.enter_initialization_mode();
                if controller {
                    assert_eq!(fmu.set_reals(values), fmi2OK);
                }
            }
            "event mode" => fmu.initialize(0.0, values),
            "continuous-time mode" => {
                fmu.initialize_model_exchange(0.0, values);
            }
            "terminated (ME)" => {
                fmu.initialize_model_exchange(0.0, values);
                // SAFETY: `c` is a live instance.
                assert_eq!(unsafe { fmi2Terminate(fmu.c) }, fmi2OK);
            }
            other => panic!("cannot reach state {other}"),
        }
        let name = state.strip_suffix(ME_MARK).unwrap_or(state);
        assert_eq!(fmu.state().name(), name);
        return fmu;
    }
    let mut fmu = Fmu::new(model);
    let init = |fmu: &mut Fmu| fmu.initialize(0.0, values);
    match state {
        "instantiated" => {}
        // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
        "initialization mode" => unsafe {
            assert_eq!(fmi2SetupExperiment(fmu.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
            if controller {
                assert_eq!(fmu.set_reals(&[("Ts", 0.005)]), fmi2OK);
            }
        },
        "step complete" => {
            init(&mut fmu);
            assert_eq!(fmu.step(1e-3), fmi2OK);
        }
        "step failed" => {
            assert_eq!(model, "FlexibleJoint", "step failed is reached on the plant");
            init(&mut fmu);
            assert_eq!(fmu.step(1e-3), fmi2OK);
            assert_eq!(fmu.set_reals(&[("tau", HUGE_TORQUE)]), fmi2OK);
            assert_eq!(fmu.step(1e-3), fmi2Discard);
        }
        "terminated" => {
            init(&mut fmu);
            assert_eq!(fmu.step(1e-3), fmi2OK);
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
            assert_eq!(unsafe { fmi2Terminate(fmu.c) }, fmi2OK);
        }
        other => panic!("cannot reach state {other}"),
    }
    assert_eq!(fmu.state().name(), state);
    fmu
}

/// Parses "vr=[a, b]" and "value=[x, y]" out of a case: names are looked up
/// in the model, numbers are raw value references.
fn parse_list(case: &str, key: &str) -> Option<Vec<String>> {
    let start = case.find(&format!("{key}=["))? + key.len() + 2;
    let end = start + case[start..].find(']')?;
    Some(case[start..end].split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect())
}

fn parse_vrs(model: &str, case: &str) -> Vec<u32> {
    parse_list(case, "vr")
        .unwrap_or_else(|| panic!("case {case:?} names no vr=[...]"))
        .iter()
        .map(|item| item.parse::<u32>().unwrap_or_else(|_| vr(model, item)))
        .collect()
}

fn parse_values(case: &str) -> Vec<f64> {
    parse_list(case, "value")
        .unwrap_or_else(|| panic!("case {case:?} names no value=[...]"))
        .iter()
        .map(|item| match item.as_str() {
            "NaN" => f64::NAN,
            "+inf" => f64::INFINITY,
            "-inf" => f64::NEG_INFINITY,
            "fmi2True" => 1.0,
            number => number.parse().unwrap_or_else(|_| panic!("bad number {number:?}")),
        })
        .collect()
}

const SENTINEL: f64 = -12345.0;
static SENTINEL_TEXT: &std::ffi::CStr = c"untouched";

/// A getter of any type on `nvr` references (`vr`, or NULL); writes into a
/// sentinel-filled buffer (or passes NULL) and tells whether it stayed so.
unsafe fn getter(
    function: &str,
    c: fmi2Component,
    vr: Option<&[u32]>,
    nvr: usize,
    value_null: bool,
) -> (fmi2Status, bool) {
    let vr_ptr = vr.map_or(ptr::null(), |v| v.as_ptr());
    let n = nvr.max(1);
    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
    unsafe {
        match function {
            "fmi2GetReal" | "fmi2GetRealOutputDerivatives" => {
                let mut out = vec![SENTINEL; n];
                let p = if value_null { ptr::null_mut() } else { out.as_mut_ptr() };
                let status = if function == "fmi2GetReal" {
                    fmi2GetReal(c, vr_ptr, nvr, p)
                } else {
                    let order = vec![1; n];
                    fmi2GetRealOutputDerivatives(
                        c,
                        vr_ptr,
                        nvr,
                        if vr.is_none() { ptr::null() } else { order.as_ptr() },
                        p,
                    )
                };
                (status, out.iter().all(|v| *v == SENTINEL))
            }
            "fmi2GetInteger" | "fmi2GetBoolean" => {
                let mut out = vec![SENTINEL as i32; n];
                let p = if value_null { ptr::null_mut() } else { out.as_mut_ptr() };
                let status = if function == "fmi2GetInteger" {
                    fmi2GetInteger(c, vr_ptr, nvr, p)
                } else {
                    fmi2GetBoolean(c, vr_ptr, nvr, p)
                };
                (status, out.iter().all(|v| *v == SENTINEL as i32))
            }
            "fmi2GetString" => {
                let mut out = vec![SENTINEL_TEXT.as_ptr(); n];
                let p = if value_null { ptr::null_mut() } else { out.as_mut_ptr() };
                let status = fmi2GetString(c, vr_ptr, nvr, p);
                (status, out.iter().all(|v| *v == SENTINEL_TEXT.as_ptr()))
            }
            other => panic!("{other} is not a getter"),
        }
    }
}

/// A setter of any type; `values` converted to the function's type.
unsafe fn setter(
    function: &str,
    c: fmi2Component,
    vr: Option<&[u32]>,
    nvr: usize,
    values: Option<&[f64]>,
) -> fmi2Status {
    let vr_ptr = vr.map_or(ptr::null(), |v| v.as_ptr());
    let text = c"text";
    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
    unsafe {
        match function {
            "fmi2SetReal" => fmi2SetReal(c, vr_ptr, nvr, values.map_or(ptr::null(), |v| v.as_ptr())),
            "fmi2SetInteger" | "fmi2SetBoolean" => {
                let ints: Option<Vec<i32>> = values.map(|v| v.iter().map(|x| *x as i32).collect());
                let p = ints.as_ref().map_or(ptr::null(), |v| v.as_ptr());
                if function == "fmi2SetInteger" {
                    fmi2SetInteger(c, vr_ptr, nvr, p)
                } else {
                    fmi2SetBoolean(c, vr_ptr, nvr, p)
                }
            }
            "fmi2SetString" => {
                let strings: Option<Vec<fmi2String>> = values.map(|v| v.iter().map(|_| text.as_ptr()).collect());
                fmi2SetString(c, vr_ptr, nvr, strings.as_ref().map_or(ptr::null(), |v| v.as_ptr()))
            }
            "fmi2SetRealInputDerivatives" => {
                let order = [1];
                let order = if vr.is_none() { ptr::null() } else { order.as_ptr() };
                fmi2SetRealInputDerivatives(c, vr_ptr, nvr, order, values.map_or(ptr::null(), |v| v.as_ptr()))
            }
            other => panic!("{other} is not a setter"),
        }
    }
}

/// Calls `function` on `c` with harmless arguments (used where the state
/// machine or the instance pointer decides the outcome).
unsafe fn call_defaults(function: &str, c: fmi2Component, time: f64) -> Outcome {
    let q1 = 0u32;
    let one = [q1];
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    let mut buffer = [0 as fmi2Byte; 16];
    let mut real = 0.0;
    let mut int = 0;
    let mut status = fmi2OK;
    let mut text: fmi2String = ptr::null();
    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
    let s = unsafe {
        match function {
            "fmi2FreeInstance" => {
                // Only called with NULL or foreign memory (a real instance is
                // freed by its row): nothing happens, nothing is written.
                fmi2FreeInstance(c);
                if !c.is_null() {
                    assert!(std::slice::from_raw_parts(c as *const u64, 1024).iter().all(|w| *w == 0));
                }
                return Outcome::Ignored;
            }
            "fmi2SetDebugLogging" => fmi2SetDebugLogging(c, fmi2True, 0, ptr::null()),
            "fmi2SetupExperiment" => fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            "fmi2EnterInitializationMode" => fmi2EnterInitializationMode(c),
            "fmi2ExitInitializationMode" => fmi2ExitInitializationMode(c),
            "fmi2Terminate" => fmi2Terminate(c),
            "fmi2Reset" => fmi2Reset(c),
            "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" | "fmi2GetRealOutputDerivatives" => {
                getter(function, c, Some(&one), 1, false).0
            }
            "fmi2SetReal" | "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" | "fmi2SetRealInputDerivatives" => {
                setter(function, c, Some(&one), 1, Some(&[0.0]))
            }
            "fmi2GetFMUstate" => fmi2GetFMUstate(c, &mut state),
            "fmi2SetFMUstate" => fmi2SetFMUstate(c, ptr::null_mut()),
            "fmi2FreeFMUstate" => fmi2FreeFMUstate(c, &mut state),
            "fmi2SerializedFMUstateSize" => fmi2SerializedFMUstateSize(c, ptr::null_mut(), &mut size),
            "fmi2SerializeFMUstate" => fmi2SerializeFMUstate(c, ptr::null_mut(), buffer.as_mut_ptr(), buffer.len()),
            "fmi2DeSerializeFMUstate" => fmi2DeSerializeFMUstate(c, buffer.as_ptr(), buffer.len(), &mut state),
            "fmi2GetDirectionalDerivative" => {
                let dv = [1.0];
                fmi2GetDirectionalDerivative(c, one.as_ptr(), 1, one.as_ptr(), 1, dv.as_ptr(), &mut real)
            }
            "fmi2DoStep" => fmi2DoStep(c, time, 1e-3, fmi2True),
            "fmi2CancelStep" => fmi2CancelStep(c),
            "fmi2GetStatus" => fmi2GetStatus(c, fmi2DoStepStatus, &mut status),
            "fmi2GetRealStatus" => fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut real),
            "fmi2GetIntegerStatus" => fmi2GetIntegerStatus(c, fmi2DoStepStatus, &mut int),
            "fmi2GetBooleanStatus" => fmi2GetBooleanStatus(c, fmi2Terminated, &mut int),
            "fmi2GetStringStatus" => fmi2GetStringStatus(c, fmi2PendingStatus, &mut text),
            "fmi2EnterEventMode" => fmi2EnterEventMode(c),
            "fmi2EnterContinuousTimeMode" => fmi2EnterContinuousTimeMode(c),
            "fmi2NewDiscreteStates" => fmi2NewDiscreteStates(c, &mut event_info()),
            "fmi2CompletedIntegratorStep" => fmi2CompletedIntegratorStep(c, fmi2True, &mut int, &mut 0),
            "fmi2SetTime" => fmi2SetTime(c, time),
            "fmi2SetContinuousStates" => fmi2SetContinuousStates(c, [0.0; 4].as_ptr(), 4),
            "fmi2GetContinuousStates" => fmi2GetContinuousStates(c, [0.0; 4].as_mut_ptr(), 4),
            "fmi2GetDerivatives" => fmi2GetDerivatives(c, [0.0; 4].as_mut_ptr(), 4),
            "fmi2GetNominalsOfContinuousStates" => fmi2GetNominalsOfContinuousStates(c, [0.0; 4].as_mut_ptr(), 4),
            "fmi2GetEventIndicators" => fmi2GetEventIndicators(c, ptr::null_mut(), 0),
            other => panic!("no default call for {other}"),
        }
    };
    Outcome::Status(s)
}

/// Turns on the call trace (the category logCalls) of instance `c`.
unsafe fn log_calls(c: fmi2Component) {
    let categories = [c"logCalls".as_ptr()];
    // SAFETY: `c` is the row's live instance; one category name, NUL-terminated.
    assert_eq!(unsafe { fmi2SetDebugLogging(c, fmi2True, 1, categories.as_ptr()) }, fmi2OK);
}

/// An event info the FMU must overwrite.
fn event_info() -> fmi2EventInfo {
    fmi2EventInfo {
        newDiscreteStatesNeeded: 7,
        terminateSimulation: 7,
        nominalsOfContinuousStatesChanged: 7,
        valuesOfContinuousStatesChanged: 7,
        nextEventTimeDefined: 7,
        nextEventTime: SENTINEL,
    }
}

/// The Model Exchange functions with the row's arguments.
unsafe fn model_exchange_case(ctx: &mut Ctx, f: &str, case: &str) -> fmi2Status {
    let c = ctx.c();
    let time = ctx.fmu().time;
    ctx.mark();
    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
    unsafe {
        match f {
            "fmi2NewDiscreteStates" => {
                let mut info = event_info();
                let status = match case {
                    "eventInfo=NULL" => fmi2NewDiscreteStates(c, ptr::null_mut()),
                    // The call trace of a refused call, which has no event info to show.
                    "eventInfo=NULL, logCalls on" => {
                        log_calls(c);
                        ctx.mark();
                        fmi2NewDiscreteStates(c, ptr::null_mut())
                    }
                    "inputs set before" => {
                        assert_eq!(ctx.fmu().set_reals(&[("q1", 0.01)]), fmi2OK);
                        ctx.mark();
                        fmi2NewDiscreteStates(c, &mut info)
                    }
                    other => panic!("no case {other:?}"),
                };
                if status == fmi2OK {
                    assert_eq!(info.newDiscreteStatesNeeded, fmi2False);
                    assert_eq!(info.terminateSimulation, fmi2False);
                    let sampled = ctx.model.ends_with("Controller");
                    assert_eq!(info.nextEventTimeDefined, if sampled { fmi2True } else { fmi2False });
                    if sampled {
                        assert!(info.nextEventTime > time, "the next sample lies ahead");
                    }
                }
                status
            }
            "fmi2CompletedIntegratorStep" => {
                let (mut event, mut terminate) = (7, 7);
                let status = match case {
                    "enterEventMode=NULL" => fmi2CompletedIntegratorStep(c, fmi2True, ptr::null_mut(), &mut terminate),
                    "terminateSimulation=NULL" => fmi2CompletedIntegratorStep(c, fmi2True, &mut event, ptr::null_mut()),
                    "noSetFMUStatePriorToCurrentPoint=fmi2False" => {
                        fmi2CompletedIntegratorStep(c, fmi2False, &mut event, &mut terminate)
                    }
                    other => panic!("no case {other:?}"),
                };
                if status == fmi2OK {
                    assert_eq!((event, terminate), (fmi2False, fmi2False));
                }
                status
            }
            "fmi2SetTime" => {
                let t = match case {
                    "time=t+1e-3" => time + 1e-3,
                    "time=t-1e-3 (back)" => time - 1e-3,
                    "time=1e300" => 1e300,
                    "time=NaN" => f64::NAN,
                    "time=+inf" => f64::INFINITY,
                    other => panic!("no case {other:?}"),
                };
                fmi2SetTime(c, t)
            }
            "fmi2SetContinuousStates" => match case {
                "x=NULL, nx=4" => fmi2SetContinuousStates(c, ptr::null(), 4),
                "nx=0, x=NULL" => fmi2SetContinuousStates(c, ptr::null(), 0),
                _ => {
                    let x = parse_values(case);
                    fmi2SetContinuousStates(c, x.as_ptr(), x.len())
                }
            },
            "fmi2GetContinuousStates"
            | "fmi2GetDerivatives"
            | "fmi2GetNominalsOfContinuousStates"
            | "fmi2GetEventIndicators" => {
                let getter = match f {
                    "fmi2GetContinuousStates" => fmi2GetContinuousStates,
                    "fmi2GetDerivatives" => fmi2GetDerivatives,
                    "fmi2GetNominalsOfContinuousStates" => fmi2GetNominalsOfContinuousStates,
                    _ => fmi2GetEventIndicators,
                };
                let mut out = [SENTINEL; 8];
                let (p, n) = match case {
                    "n=NULL, n=4" => (ptr::null_mut(), 4),
                    "n=0, NULL" => (ptr::null_mut(), 0),
                    "n=0" => (out.as_mut_ptr(), 0),
                    "n=1" => (out.as_mut_ptr(), 1),
                    "n=2" => (out.as_mut_ptr(), 2),
                    "n=4" => (out.as_mut_ptr(), 4),
                    "n=5" => (out.as_mut_ptr(), 5),
                    other => panic!("no case {other:?}"),
                };
                let status = getter(c, p, n);
                if status != fmi2OK {
                    ctx.output_untouched = Some(out.iter().all(|v| *v == SENTINEL));
                } else {
                    assert!(out[..n].iter().all(|v| v.is_finite() && *v != SENTINEL), "{f}: {out:?}");
                }
                status
            }
            other => panic!("no driver for {other}"),
        }
    }
}

/// fmi2Instantiate with one argument changed as the case says.
fn instantiate_case(ctx: &mut Ctx, case: &str) -> Outcome {
    let log = Box::<Log>::default();
    let mut functions = callbacks(&log);
    let mut name = Some(CString::new("instance").unwrap());
    let mut guid_text = Some(guid(ctx.model));
    let mut kind = fmi2CoSimulation;
    let mut resources: Option<CString> = Some(CString::new("file:///tmp/resources").unwrap());
    let mut visible = fmi2False;
    let mut logging_on = fmi2False;
    let mut pass_functions = true;
    match case {
        "defaults" => {}
        "fmuResourceLocation=NULL" => resources = None,
        "fmuResourceLocation=file URI with %20" => {
            resources = Some(CString::new("file:///tmp/my%20fmus/Flexible%20Joint/resources/").unwrap())
        }
        "visible=fmi2True" => visible = fmi2True,
        "loggingOn=fmi2True" => logging_on = fmi2True,
        "loggingOn=2" => logging_on = 2,
        "instanceName=\"%s%n%d\"" => name = Some(CString::new("%s%n%d").unwrap()),
        "allocateMemory=NULL, freeMemory=NULL" => {
            functions.allocateMemory = None;
            functions.freeMemory = None;
        }
        "stepFinished=NULL, componentEnvironment=NULL" => {
            // The logger is then called with a NULL environment, which the
            // test logger reports on stderr; nothing is logged here anyway.
            functions.stepFinished = None;
            functions.componentEnvironment = ptr::null_mut();
        }
        "instanceName=NULL" => name = None,
        "fmuGUID=NULL" => guid_text = None,
        "functions=NULL" => pass_functions = false,
        "logger=NULL" => functions.logger = None,
        "instanceName=\"\"" => name = Some(CString::new("").unwrap()),
        "fmuGUID=\"\"" => guid_text = Some(CString::new("").unwrap()),
        "fmuType=fmi2ModelExchange" => kind = fmi2ModelExchange,
        "fmuType=7" => kind = 7,
        "fmuGUID of no model" => guid_text = Some(CString::new("{00000000-0000-0000-0000-000000000000}").unwrap()),
        other => panic!("no fmi2Instantiate case {other:?}"),
    }
    let p = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
    let c = unsafe {
        fmi2Instantiate(
            p(&name),
            kind,
            p(&guid_text),
            p(&resources),
            if pass_functions { &functions } else { ptr::null() },
            visible,
            logging_on,
        )
    };
    let refused_with_logger = c.is_null() && pass_functions && functions.logger.is_some();
    if refused_with_logger {
        let records = log.all();
        assert!(
            records.iter().any(|r| r.message.starts_with("fmi2Instantiate: ") && r.status == fmi2Error),
            "a refused instantiation says why: {records:?}"
        );
    }
    if !c.is_null() {
        if case == "instanceName=\"%s%n%d\"" {
            // The '%' arrive intact: the FMU passes its messages as "%s" arguments.
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
            let refused = unsafe { fmi2DoStep(c, 0.0, 1e-3, fmi2True) };
            assert_eq!(refused, fmi2Error);
            let records = log.all();
            assert!(records.iter().all(|r| r.instance_name == "%s%n%d"), "{records:?}");
            assert!(records.iter().any(|r| r.message.contains("fmi2DoStep")), "{records:?}");
        }
        ctx.created = Some((c, log));
    }
    Outcome::Instance(!c.is_null())
}

/// A genuine serialized state of `fmu`, and damaged or foreign variants.
fn bytes_for(ctx: &mut Ctx, case: &str) -> Vec<u8> {
    let genuine = ctx.fmu().snapshot().unwrap();
    let reseal = |mut bytes: Vec<u8>| {
        fmi_exporter::engine::snapshot::reseal(&mut bytes);
        bytes
    };
    // Field offsets as snapshot.rs documents them.
    let (state_at, values_at) = snapshot_offsets(&genuine);
    let guid_at = 10 + 1 + usize::from(genuine[10]) + 1; // one-byte varint lengths (short texts)
    let with_value = |name: &str, value: f64| {
        let mut bytes = genuine.clone();
        let at = values_at + 8 * vr(ctx.model, name) as usize;
        bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
        reseal(bytes)
    };
    match case {
        "own bytes, *FMUstate=NULL"
        | "own bytes, *FMUstate=own state (reused)"
        | "size=0"
        | "serializedState=NULL"
        | "FMUstate=NULL"
        | "*FMUstate=foreign pointer" => genuine,
        "bytes of another instance of the model" => {
            ctx.other.get_or_insert_with(|| Fmu::new(ctx.model)).snapshot().unwrap()
        }
        "bytes of model Reference" => {
            let mut reference = Fmu::new("Reference");
            reference.initialize(0.0, &[]);
            reference.snapshot().unwrap()
        }
        "bytes of another interface version" => {
            let mut bytes = genuine.clone();
            bytes[guid_at + 1] = if bytes[guid_at + 1] == b'0' { b'1' } else { b'0' };
            reseal(bytes)
        }
        "bytes of another format version" => {
            let mut bytes = genuine.clone();
            bytes[8..10].copy_from_slice(&(fmi_exporter::engine::snapshot::FORMAT_VERSION + 1).to_le_bytes());
            reseal(bytes)
        }
        "bytes truncated by 1" => genuine[..genuine.len() - 1].to_vec(),
        "bytes truncated to 12" => genuine[..12].to_vec(),
        "one byte flipped" => {
            let mut bytes = genuine.clone();
            bytes[genuine.len() / 2] ^= 0x10;
            bytes
        }
        "not an FMU state" => vec![0x5a; genuine.len()],
        "forged state 'step in progress'" => {
            let mut bytes = genuine.clone();
            bytes[state_at] = InstanceState::StepInProgress as u8;
            reseal(bytes)
        }
        "forged value k=-1" => with_value("k", -1.0),
        "forged value q1=NaN" => with_value("q1", f64::NAN),
        other => panic!("no bytes for case {other:?}"),
    }
}

/// Runs the row's call; the result and what the checks need.
fn run_case(ctx: &mut Ctx, row: &Row) -> Outcome {
    let f = row.function.as_str();
    let case = row.case.as_str();
    let time = ctx.fmu.as_ref().map_or(0.0, |f| f.time);

    // Calls without an instance.
    match (f, case) {
        ("fmi2GetTypesPlatform", _) => {
            // SAFETY: fmi2GetTypesPlatform returns a static NUL-terminated string.
            return Outcome::Text(unsafe { std::ffi::CStr::from_ptr(fmi2GetTypesPlatform()) }.to_str().unwrap().into());
        }
        ("fmi2GetVersion", _) => {
            // SAFETY: fmi2GetVersion returns a static NUL-terminated string.
            return Outcome::Text(unsafe { std::ffi::CStr::from_ptr(fmi2GetVersion()) }.to_str().unwrap().into());
        }
        ("fmi2Instantiate", _) => return instantiate_case(ctx, case),
        // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
        (_, "c=NULL") => return unsafe { call_defaults(f, ptr::null_mut(), 0.0) },
        (_, "c=foreign pointer") => {
            let foreign = ctx.foreign();
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
            return unsafe { call_defaults(f, foreign, 0.0) };
        }
        _ => {}
    }

    let c = ctx.c();
    if case == "defaults" && f != "fmi2ExitInitializationMode" && f != "fmi2EnterInitializationMode" {
        ctx.mark();
        if f == "fmi2FreeInstance" {
            // SAFETY: `c` is a live instance, freed once here.
            unsafe { fmi2FreeInstance(c) };
            ctx.fmu.as_mut().unwrap().c = ptr::null_mut();
            return Outcome::Freed;
        }
        // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
        return unsafe { call_defaults(f, c, time) };
    }

    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
    let status = unsafe {
        match f {
            "fmi2FreeInstance" => {
                assert_eq!(case, "holding 3 FMU states");
                for _ in 0..3 {
                    ctx.own_state();
                }
                fmi2FreeInstance(c);
                ctx.fmu.as_mut().unwrap().c = ptr::null_mut();
                return Outcome::Freed;
            }
            "fmi2SetDebugLogging" => {
                let names: Vec<CString> = match case {
                    "on, categories=[logCalls]" => vec![c"logCalls".into()],
                    "on, categories=[all four]" => {
                        ["logStatusError", "logStatusWarning", "logStatusDiscard", "logCalls"]
                            .iter()
                            .map(|s| CString::new(*s).unwrap())
                            .collect()
                    }
                    "categories=[logStatusError, logNoSuch]" => vec![c"logStatusError".into(), c"logNoSuch".into()],
                    _ => vec![],
                };
                let pointers: Vec<fmi2String> = names.iter().map(|s| s.as_ptr()).collect();
                ctx.mark();
                match case {
                    "on, categories=[logCalls]"
                    | "on, categories=[all four]"
                    | "categories=[logStatusError, logNoSuch]" => {
                        fmi2SetDebugLogging(c, fmi2True, pointers.len(), pointers.as_ptr())
                    }
                    "off, nCategories=0" => fmi2SetDebugLogging(c, fmi2False, 0, ptr::null()),
                    "on, nCategories=0, categories=NULL" => fmi2SetDebugLogging(c, fmi2True, 0, ptr::null()),
                    "nCategories=1, categories=NULL" => fmi2SetDebugLogging(c, fmi2True, 1, ptr::null()),
                    "categories=[NULL]" => {
                        let null: [fmi2String; 1] = [ptr::null()];
                        fmi2SetDebugLogging(c, fmi2True, 1, null.as_ptr())
                    }
                    "loggingOn=2, nCategories=0" => fmi2SetDebugLogging(c, 2, 0, ptr::null()),
                    other => panic!("no case {other:?}"),
                }
            }
            "fmi2SetupExperiment" => {
                ctx.mark();
                let (tol_defined, tol, start, stop_defined, stop) = match case {
                    "startTime=0" => (fmi2False, 0.0, 0.0, fmi2False, 0.0),
                    "tolerance=1e-6, startTime=-1.5, stopTime=10" => (fmi2True, 1e-6, -1.5, fmi2True, 10.0),
                    "stopTime=-5 < startTime=0" => (fmi2False, 0.0, 0.0, fmi2True, -5.0),
                    "tolerance=-1" => (fmi2True, -1.0, 0.0, fmi2False, 0.0),
                    "startTime=NaN" => (fmi2False, 0.0, f64::NAN, fmi2False, 0.0),
                    "startTime=+inf" => (fmi2False, 0.0, f64::INFINITY, fmi2False, 0.0),
                    "startTime=-inf" => (fmi2False, 0.0, f64::NEG_INFINITY, fmi2False, 0.0),
                    "tolerance=NaN, stopTime=NaN" => (fmi2True, f64::NAN, 0.0, fmi2True, f64::NAN),
                    other => panic!("no case {other:?}"),
                };
                fmi2SetupExperiment(c, tol_defined, tol, start, stop_defined, stop)
            }
            "fmi2EnterInitializationMode" => {
                ctx.mark();
                fmi2EnterInitializationMode(c)
            }
            "fmi2ExitInitializationMode" => {
                if case == "alpha1=1000 set before (not Hurwitz)" {
                    assert_eq!(ctx.fmu().set_reals(&[("alpha1", 1000.0)]), fmi2OK);
                } else {
                    assert_eq!(case, "defaults");
                }
                ctx.mark();
                fmi2ExitInitializationMode(c)
            }
            "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" => {
                ctx.mark();
                let (status, untouched) = match case {
                    "nvr=0, vr=NULL, value=NULL" => getter(f, c, None, 0, true),
                    "nvr=1, vr=NULL" => getter(f, c, None, 1, false),
                    "nvr=1, value=NULL" => getter(f, c, Some(&[0]), 1, true),
                    _ => {
                        let vrs = parse_vrs(ctx.model, case);
                        getter(f, c, Some(&vrs), vrs.len(), false)
                    }
                };
                ctx.output_untouched = Some(untouched);
                status
            }
            "fmi2SetReal" | "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => {
                ctx.mark();
                match case {
                    "nvr=0, vr=NULL, value=NULL" => setter(f, c, None, 0, None),
                    "nvr=1, vr=NULL" => setter(f, c, None, 1, Some(&[0.0])),
                    "nvr=1, value=NULL" => setter(f, c, Some(&[ctx.vr(first_variable(ctx.model, f))]), 1, None),
                    _ => {
                        let vrs = parse_vrs(ctx.model, case);
                        let values = if f == "fmi2SetString" || !case.contains("value=[") {
                            vec![0.0; vrs.len()]
                        } else {
                            parse_values(case)
                        };
                        assert_eq!(vrs.len(), values.len(), "case {case:?}");
                        setter(f, c, Some(&vrs), vrs.len(), Some(&values))
                    }
                }
            }
            "fmi2GetFMUstate" => {
                let mut target: fmi2FMUstate = match case {
                    "*FMUstate=NULL" | "FMUstate=NULL" => ptr::null_mut(),
                    "*FMUstate=own state (reused)" => ctx.own_state(),
                    "*FMUstate=foreign pointer" => ctx.foreign(),
                    "*FMUstate=another instance's state" => ctx.other_state(),
                    other => panic!("no case {other:?}"),
                };
                let kept = target;
                ctx.mark();
                let status = fmi2GetFMUstate(c, if case == "FMUstate=NULL" { ptr::null_mut() } else { &mut target });
                match case {
                    "*FMUstate=NULL" => assert!(!target.is_null()),
                    _ => assert_eq!(target, kept, "the handle is reused or left alone"),
                }
                status
            }
            "fmi2SetFMUstate" => {
                let state = match case {
                    "own state saved now" => ctx.own_state(),
                    "own state saved at instantiation" => {
                        // Saved by an instance of this row's model that is
                        // only instantiated, then restored into this one
                        // through its bytes: an own state of this instance.
                        let fresh = Fmu::new(ctx.model);
                        let bytes = fresh.snapshot().unwrap();
                        deserialize_own(ctx, &bytes)
                    }
                    "own state saved after 1 step" => {
                        // SAFETY: `c` is a live instance the exporter made.
                        let interface = fmi_exporter::testing::inspect(c).expect("a live instance").interface;
                        let mut stepped = if interface == fmi_exporter::Interface::ModelExchange {
                            let mut stepped = Fmu::new_model_exchange(ctx.model);
                            stepped.initialize_model_exchange(0.0, &[]);
                            stepped.euler(1e-3, 1e-3);
                            stepped
                        } else {
                            let mut stepped = Fmu::new(ctx.model);
                            stepped.initialize(0.0, &[]);
                            stepped
                        };
                        if interface == fmi_exporter::Interface::CoSimulation {
                            assert_eq!(stepped.step(1e-3), fmi2OK);
                        }
                        let bytes = stepped.snapshot().unwrap();
                        deserialize_own(ctx, &bytes)
                    }
                    "FMUstate=NULL" => ptr::null_mut(),
                    "FMUstate=foreign pointer" => ctx.foreign(),
                    "FMUstate=another instance's state" => ctx.other_state(),
                    "FMUstate=own state, freed" => {
                        let mut state = ctx.own_state();
                        let freed = state;
                        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK);
                        freed
                    }
                    other => panic!("no case {other:?}"),
                };
                ctx.mark();
                fmi2SetFMUstate(c, state)
            }
            "fmi2FreeFMUstate" => {
                let mut state = match case {
                    "*FMUstate=own state" => ctx.own_state(),
                    "*FMUstate=NULL" | "FMUstate=NULL" => ptr::null_mut(),
                    "*FMUstate=foreign pointer" => ctx.foreign(),
                    "*FMUstate=another instance's state" => ctx.other_state(),
                    "*FMUstate=own state, freed" => {
                        let mut state = ctx.own_state();
                        let freed = state;
                        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK);
                        freed
                    }
                    other => panic!("no case {other:?}"),
                };
                let held = ctx.fmu().live_fmu_states();
                ctx.mark();
                let status = fmi2FreeFMUstate(c, if case == "FMUstate=NULL" { ptr::null_mut() } else { &mut state });
                if status == fmi2OK {
                    assert!(state.is_null(), "a freed handle is set to NULL");
                    assert_eq!(ctx.fmu().live_fmu_states(), held.saturating_sub(1));
                } else {
                    assert_eq!(ctx.fmu().live_fmu_states(), held);
                }
                status
            }
            "fmi2SerializedFMUstateSize" => {
                let state = match case {
                    "own state" | "size=NULL" => ctx.own_state(),
                    "FMUstate=NULL" => ptr::null_mut(),
                    "FMUstate=foreign pointer" => ctx.foreign(),
                    other => panic!("no case {other:?}"),
                };
                let mut size = usize::MAX;
                ctx.mark();
                let status =
                    fmi2SerializedFMUstateSize(c, state, if case == "size=NULL" { ptr::null_mut() } else { &mut size });
                if status == fmi2OK {
                    assert_eq!(size, ctx.fmu().snapshot().unwrap().len());
                } else {
                    assert_eq!(size, usize::MAX, "a refused call writes nothing");
                }
                status
            }
            "fmi2SerializeFMUstate" => {
                let state = match case {
                    "FMUstate=NULL" => ptr::null_mut(),
                    "FMUstate=foreign pointer" => ctx.foreign(),
                    _ => ctx.own_state(),
                };
                let exact = ctx.fmu().snapshot().unwrap().len();
                let size = match case {
                    "own state, size=exact" | "serializedState=NULL" | "FMUstate=NULL" | "FMUstate=foreign pointer" => {
                        exact
                    }
                    "own state, size=exact+100" => exact + 100,
                    "own state, size=exact-1" => exact - 1,
                    "own state, size=0" => 0,
                    other => panic!("no case {other:?}"),
                };
                let mut buffer = vec![0xa5u8; exact + 100];
                ctx.mark();
                let p =
                    if case == "serializedState=NULL" { ptr::null_mut() } else { buffer.as_mut_ptr() as *mut fmi2Byte };
                let status = fmi2SerializeFMUstate(c, state, p, size);
                if status == fmi2OK {
                    assert_eq!(&buffer[..exact], &ctx.fmu().snapshot().unwrap()[..]);
                    assert!(buffer[exact..].iter().all(|b| *b == 0xa5), "wrote past the state");
                } else {
                    assert!(buffer.iter().all(|b| *b == 0xa5), "a refused call writes nothing");
                }
                status
            }
            "fmi2DeSerializeFMUstate" => {
                let bytes = bytes_for(ctx, case);
                let mut target: fmi2FMUstate = match case {
                    "own bytes, *FMUstate=own state (reused)" => ctx.own_state(),
                    "*FMUstate=foreign pointer" => ctx.foreign(),
                    _ => ptr::null_mut(),
                };
                let kept = target;
                let held = ctx.fmu().live_fmu_states();
                ctx.mark();
                let data = if case == "serializedState=NULL" { ptr::null() } else { bytes.as_ptr() as *const fmi2Byte };
                let size = if case == "size=0" { 0 } else { bytes.len() };
                let out = if case == "FMUstate=NULL" { ptr::null_mut() } else { &mut target as *mut fmi2FMUstate };
                let status = fmi2DeSerializeFMUstate(c, data, size, out);
                if status == fmi2OK {
                    assert!(!target.is_null());
                    assert_eq!(ctx.fmu().live_fmu_states(), if kept.is_null() { held + 1 } else { held });
                    // The state holds exactly those bytes.
                    let mut n = 0;
                    assert_eq!(fmi2SerializedFMUstateSize(c, target, &mut n), fmi2OK);
                    let mut back = vec![0u8; n];
                    assert_eq!(fmi2SerializeFMUstate(c, target, back.as_mut_ptr() as *mut fmi2Byte, n), fmi2OK);
                    assert_eq!(back, bytes);
                } else {
                    assert_eq!(target, kept, "a refused call leaves *FMUstate alone");
                    assert_eq!(ctx.fmu().live_fmu_states(), held);
                }
                status
            }
            "fmi2GetDirectionalDerivative" => {
                // Cases: vUnknown=[names or numbers], vKnown=[...], value=[seeds]
                // (default 1 each); "X=NULL" passes that array as NULL with
                // its length; "all arrays NULL" passes every array NULL with
                // length 1.
                let references = |key: &str| -> Vec<u32> {
                    parse_list(case, key)
                        .unwrap_or_default()
                        .iter()
                        .map(|item| item.parse::<u32>().unwrap_or_else(|_| vr(ctx.model, item)))
                        .collect()
                };
                let (unknowns, knowns) = (references("vUnknown"), references("vKnown"));
                let seeds = if case.contains("value=[") { parse_values(case) } else { vec![1.0; knowns.len()] };
                let all_null = case == "all arrays NULL";
                let (n_unknown, n_known) = if all_null { (1, 1) } else { (unknowns.len(), knowns.len()) };
                let null = |name: &str| all_null || case.contains(&format!("{name}=NULL"));
                let pointer = |name: &str, data: &[u32]| if null(name) { ptr::null() } else { data.as_ptr() };
                let mut out = vec![SENTINEL; n_unknown];
                // The call trace of an accepted call, with the derivatives written.
                if case.ends_with(", logCalls on") {
                    log_calls(c);
                }
                ctx.mark();
                let status = fmi2GetDirectionalDerivative(
                    c,
                    pointer("vUnknown_ref", &unknowns),
                    n_unknown,
                    pointer("vKnown_ref", &knowns),
                    n_known,
                    if null("dvKnown") { ptr::null() } else { seeds.as_ptr() },
                    if null("dvUnknown") { ptr::null_mut() } else { out.as_mut_ptr() },
                );
                if status == fmi2OK {
                    assert!(out.iter().all(|d| d.is_finite() && *d != SENTINEL), "every derivative written: {out:?}");
                }
                ctx.output_untouched = Some(out.iter().all(|d| *d == SENTINEL));
                status
            }
            "fmi2SetRealInputDerivatives" | "fmi2GetRealOutputDerivatives" => {
                ctx.mark();
                let getter_like = f == "fmi2GetRealOutputDerivatives";
                match case {
                    "all arrays NULL" if getter_like => getter(f, c, None, 1, true).0,
                    "all arrays NULL" => setter(f, c, None, 1, None),
                    "nvr=0" if getter_like => getter(f, c, None, 0, true).0,
                    "nvr=0" => setter(f, c, None, 0, None),
                    _ => {
                        let vrs = parse_vrs(ctx.model, case);
                        if getter_like {
                            let (status, untouched) = getter(f, c, Some(&vrs), vrs.len(), false);
                            ctx.output_untouched = Some(untouched);
                            status
                        } else {
                            setter(f, c, Some(&vrs), vrs.len(), Some(&[1.0]))
                        }
                    }
                }
            }
            "fmi2DoStep" => do_step_case(ctx, case),
            "fmi2NewDiscreteStates"
            | "fmi2CompletedIntegratorStep"
            | "fmi2SetTime"
            | "fmi2SetContinuousStates"
            | "fmi2GetContinuousStates"
            | "fmi2GetDerivatives"
            | "fmi2GetNominalsOfContinuousStates"
            | "fmi2GetEventIndicators" => model_exchange_case(ctx, f, case),
            "fmi2GetStatus"
            | "fmi2GetRealStatus"
            | "fmi2GetIntegerStatus"
            | "fmi2GetBooleanStatus"
            | "fmi2GetStringStatus" => {
                let kind = match case {
                    "s=fmi2DoStepStatus" => fmi2DoStepStatus,
                    "s=fmi2PendingStatus" => fmi2PendingStatus,
                    "s=fmi2LastSuccessfulTime" => fmi2LastSuccessfulTime,
                    "s=fmi2Terminated" => fmi2Terminated,
                    "s=99" => 99,
                    "s=-1" => -1,
                    "value=NULL" => fmi2LastSuccessfulTime,
                    other => panic!("no case {other:?}"),
                };
                let null = case == "value=NULL";
                ctx.mark();
                let (status, written) = status_query(f, c, kind, null);
                if status == fmi2OK {
                    match (f, kind) {
                        ("fmi2GetRealStatus", _) => assert_eq!(written, Some(ctx.fmu().time)),
                        ("fmi2GetBooleanStatus", _) => assert_eq!(written, Some(fmi2False as f64)),
                        _ => panic!("{f} answered fmi2OK"),
                    }
                } else {
                    assert_eq!(written, None, "a refused status query writes nothing");
                }
                status
            }
            other => panic!("no driver for {other}"),
        }
    };
    Outcome::Status(status)
}

/// The first variable of the setter's type in `model`.
fn first_variable(model: &str, setter: &str) -> &'static str {
    let kind = match setter {
        "fmi2SetInteger" => fmi_exporter::Type::Integer,
        "fmi2SetBoolean" => fmi_exporter::Type::Boolean,
        _ => fmi_exporter::Type::Real,
    };
    spec(model).variables.iter().find(|v| v.kind == kind).map_or("q1", |v| v.name)
}

/// Deserializes `bytes` into a new FMU state of the row's instance.
fn deserialize_own(ctx: &Ctx, bytes: &[u8]) -> fmi2FMUstate {
    let mut state = ptr::null_mut();
    let status =
        // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
        unsafe { fmi2DeSerializeFMUstate(ctx.c(), bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut state) };
    assert_eq!(status, fmi2OK, "{:?}", ctx.fmu().log.all());
    state
}

/// A status query into a sentinel; returns the status and what was written.
unsafe fn status_query(f: &str, c: fmi2Component, kind: fmi2StatusKind, null: bool) -> (fmi2Status, Option<f64>) {
    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
    unsafe {
        match f {
            "fmi2GetStatus" => {
                let mut v = fmi2Pending;
                let s = fmi2GetStatus(c, kind, if null { ptr::null_mut() } else { &mut v });
                (s, (v != fmi2Pending).then_some(v as i32 as f64))
            }
            "fmi2GetRealStatus" => {
                let mut v = SENTINEL;
                let s = fmi2GetRealStatus(c, kind, if null { ptr::null_mut() } else { &mut v });
                (s, (v != SENTINEL).then_some(v))
            }
            "fmi2GetIntegerStatus" | "fmi2GetBooleanStatus" => {
                let mut v = SENTINEL as i32;
                let p = if null { ptr::null_mut() } else { &mut v as *mut i32 };
                let s = if f == "fmi2GetIntegerStatus" {
                    fmi2GetIntegerStatus(c, kind, p)
                } else {
                    fmi2GetBooleanStatus(c, kind, p)
                };
                (s, (v != SENTINEL as i32).then_some(v as f64))
            }
            "fmi2GetStringStatus" => {
                let mut v: fmi2String = SENTINEL_TEXT.as_ptr();
                let s = fmi2GetStringStatus(c, kind, if null { ptr::null_mut() } else { &mut v });
                (s, (v != SENTINEL_TEXT.as_ptr()).then_some(0.0))
            }
            other => panic!("{other} is not a status query"),
        }
    }
}

fn do_step_case(ctx: &mut Ctx, case: &str) -> fmi2Status {
    let c = ctx.c();
    let t = ctx.fmu().time;
    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
    let step = |cp: f64, h: f64, flag: fmi2Boolean| unsafe { fmi2DoStep(c, cp, h, flag) };
    match case {
        "tau=1.7e308 set before" => assert_eq!(ctx.fmu().set_reals(&[("tau", HUGE_TORQUE)]), fmi2OK),
        "max_step=1e-300 set before" => assert_eq!(ctx.fmu().set_reals(&[("max_step", 1e-300)]), fmi2OK),
        _ => {}
    }
    ctx.mark();
    let started = std::time::Instant::now();
    let status = match case {
        "h=1e-3" | "tau=1.7e308 set before" | "max_step=1e-300 set before" => step(t, 1e-3, fmi2True),
        "h=1e-3, noSetFMUStatePriorToCurrentPoint=fmi2False" => step(t, 1e-3, fmi2False),
        "noSetFMUStatePriorToCurrentPoint=2" => step(t, 1e-3, 2),
        "h=1e-12" => step(t, 1e-12, fmi2True),
        "h=0.25" => step(t, 0.25, fmi2True),
        "currentCommunicationPoint=t+1e-10 (rounded)" => step(t + 1e-10, 1e-3, fmi2True),
        "h=1e300" => step(t, 1e300, fmi2True),
        "h=1e300, then h=1e-3 (Ts=5 ms)" => {
            let first = step(t, 1e300, fmi2True);
            assert_eq!(first, fmi2OK);
            // The second step starts at t + 1e300 and must end at once.
            step(t + 1e300, 1e-3, fmi2True)
        }
        "h=0" => step(t, 0.0, fmi2True),
        "h=-1e-3" => step(t, -1e-3, fmi2True),
        "currentCommunicationPoint=t+1" => step(t + 1.0, 1e-3, fmi2True),
        "currentCommunicationPoint=t-1e-3 (replay)" => step(t - 1e-3, 1e-3, fmi2True),
        "h=NaN" => step(t, f64::NAN, fmi2True),
        "h=+inf" => step(t, f64::INFINITY, fmi2True),
        "currentCommunicationPoint=NaN" => step(f64::NAN, 1e-3, fmi2True),
        "currentCommunicationPoint=-inf" => step(f64::NEG_INFINITY, 1e-3, fmi2True),
        other => panic!("no fmi2DoStep case {other:?}"),
    };
    assert!(started.elapsed().as_secs_f64() < 2.0, "fmi2DoStep ({case}) took {:?}", started.elapsed());
    if status == fmi2OK {
        // The host's time follows (the instance's time is checked against it
        // by the continuation).
        let fmu = ctx.fmu.as_mut().unwrap();
        let mut last = 0.0;
        // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
        assert_eq!(unsafe { fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut last) }, fmi2OK);
        fmu.time = last;
    }
    status
}

/// After the row: the instance still works like a fresh one.
fn assert_usable(fmu: &mut Fmu, row: &Row) {
    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
    let status = unsafe { fmi2Reset(fmu.c) };
    assert_eq!(status, fmi2OK, "{DATA}:{}: fmi2Reset after the call: {:?}", row.line, fmu.log.all());
    let input = matrix::usable_run_input(row.model);
    let me = is_model_exchange(&row.state);
    let run = |fmu: &mut Fmu| {
        if me {
            fmu.initialize_model_exchange(0.0, &[]);
            if let Some(input) = input {
                assert_eq!(fmu.set_reals(&[input]), fmi2OK);
            }
            fmu.euler(1e-3, 1e-3);
        } else {
            fmu.initialize(0.0, &[]);
            if let Some(input) = input {
                assert_eq!(fmu.set_reals(&[input]), fmi2OK);
            }
            assert_eq!(fmu.step(1e-3), fmi2OK, "{DATA}:{}: {:?}", row.line, fmu.log.all());
        }
        fmu.all_reals()
    };
    let mut fresh = if me { Fmu::new_model_exchange(row.model) } else { Fmu::new(row.model) };
    let expected = run(&mut fresh);
    let got = run(fmu);
    matrix::assert_runs_as_fresh(&TABLE, row, &got, &expected);
}

fn check_row(row: &Row) {
    let here = format!("{DATA}:{} ({} in {}, {}: {})", row.line, row.function, row.state, row.class, row.case);
    let fmu = (row.state != "none").then(|| reach(row.model, &row.state));
    let mut ctx = Ctx {
        model: row.model,
        fmu,
        other: None,
        foreign: foreign_memory(),
        before: None,
        output_untouched: None,
        created: None,
    };
    let state_before = ctx.fmu.as_ref().map(|f| f.state());

    let outcome = run_case(&mut ctx, row);
    assert_eq!(outcome.label(), row.expected, "{here}: {:?}", ctx.fmu.as_ref().map(|f| f.log.all()));

    // The state afterwards.
    let alive = ctx.fmu.as_ref().filter(|f| !f.c.is_null());
    let after = match (&outcome, alive, &ctx.created) {
        (Outcome::Instance(true), _, Some((c, _))) => {
            // SAFETY: `c` is a live instance the exporter made.
            unsafe { fmi_exporter::testing::inspect(*c) }.expect("a live instance").state.name().to_string()
        }
        (Outcome::Freed, ..) => "freed".into(),
        (_, Some(fmu), _) if Some(fmu.state()) == state_before => "same".into(),
        (_, Some(fmu), _) => fmu.state().name().into(),
        _ => "none".into(),
    };
    let expected_after = if row.after == "same" { "same" } else { row.after.as_str() };
    let same_named = state_before.map(|s| s.name()) == Some(expected_after);
    assert!(
        after == expected_after || (after == "same" && same_named),
        "{here}: state after is {after}, expected {}",
        row.after
    );

    // Messages, and no effect of a refusal.
    if let (Some(fmu), Some((bytes, start))) = (alive, &ctx.before) {
        let since = fmu.log.since(*start);
        let errors: Vec<_> = since.iter().filter(|r| r.category == "logStatusError").collect();
        match &outcome {
            Outcome::Status(Status::Error) => {
                let logging_off = row.case.starts_with("off");
                assert!(
                    logging_off
                        || errors
                            .iter()
                            .any(|r| r.status == fmi2Error && r.message.starts_with(&format!("{}: ", row.function))),
                    "{here}: refused without saying why: {since:?}"
                );
                assert_eq!(&fmu.snapshot().unwrap(), bytes, "{here}: a refused call changed the instance");
                if let Some(untouched) = ctx.output_untouched {
                    assert!(untouched, "{here}: a refused getter wrote into the host's array");
                }
            }
            Outcome::Status(Status::Discard) => {
                assert!(
                    since.iter().any(|r| r.category == "logStatusDiscard" && r.status == fmi2Discard),
                    "{here}: {since:?}"
                );
            }
            Outcome::Status(Status::OK) => assert!(errors.is_empty(), "{here}: fmi2OK but logged {errors:?}"),
            _ => {}
        }
    }

    // Still usable; then everything is freed.
    if let Some(fmu) = ctx.fmu.as_mut().filter(|f| !f.c.is_null()) {
        assert_usable(fmu, row);
    }
    if let Some((c, log)) = ctx.created.take() {
        // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the case says; the exporter must detect those.
        assert_eq!(unsafe { fmi2Reset(c) }, fmi2OK, "{here}");
        // SAFETY: `c` is a live instance, freed once here.
        unsafe { fmi2FreeInstance(c) };
        drop(log);
    }
}

#[test]
fn every_row_of_the_misuse_matrix() {
    let rows = read_rows();
    // Anything allocated once per process (by std, and each model's GUID,
    // worked out on the first fmi2Instantiate that needs it) happens here
    // first: one instantiation of every model.
    check_row(&rows[0]);
    for model in fmi_exporter::engine::registry::models() {
        let first_instantiation = rows
            .iter()
            .find(|row| row.function == "fmi2Instantiate" && row.model == model.name)
            .expect("an fmi2Instantiate row of every model");
        check_row(first_instantiation);
    }
    let mut leaks = Vec::new();
    for row in &rows {
        let before = live_allocations();
        check_row(row);
        let after = live_allocations();
        if after != before {
            leaks.push(format!("{DATA}:{}: {} blocks / {} bytes", row.line, after.0 - before.0, after.1 - before.1));
        }
    }
    assert!(leaks.is_empty(), "rows that leaked:\n{}", leaks.join("\n"));

    println!("{}", matrix::summary(&rows));
    let functions = rows.iter().map(|r| &r.function).collect::<BTreeSet<_>>().len();
    assert_eq!(functions, 44);
}
