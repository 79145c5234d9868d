//! The FMI 3.0 misuse matrix: every exported `fmi3*` function in every
//! instance state an FMI 3.0 host can reach (co-simulation and Model
//! Exchange), with valid and with bad arguments, FMI 2.0's argument classes
//! plus FMI 3.0's own (nValues != nValueReferences, NULL outputs of
//! fmi3DoStep, the variable `time`, the refused features). The expected
//! outcomes are data, `tests/misuse_matrix_fmi3.tsv`, shown in
//! `docs/MISUSE_MATRIX_FMI3.md` (refresh: `MISUSE_MATRIX_REFRESH=1 cargo test
//! --release --test misuse_matrix_fmi3`).
//!
//! Every row, on a fresh instance brought into the row's state through the
//! fmi3 functions, asserts: the status (or instance / NULL / text); the
//! state after; a refused call (fmi3Error) logged why, naming the fmi3
//! function, and had no effect (the serialized FMU state is byte-identical,
//! a getter wrote nothing); the instance still works as a fresh one after
//! fmi3Reset; nothing leaked.

mod common;

use common::matrix::{self, Row};
use fmi_exporter::fmi2::types::*;
use fmi_exporter::fmi3::api::*;
use fmi_exporter::fmi3::types::*;
use fmi2_host::fmi3::{Fmu3, fmi3_state_name, instantiation_token, record_message3};
use fmi2_host::{CountingAllocator, Log, live_allocations};
use std::ffi::CString;
use std::ptr;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

// The models of this crate, which the instantiations serve in the test binary.
use flexjoint_fmu as _;

const TABLE: matrix::Table = matrix::Table {
    data: "tests/misuse_matrix_fmi3.tsv",
    doc: "docs/MISUSE_MATRIX_FMI3.md",
    test: "misuse_matrix_fmi3",
    states: &STATES,
    classes: &CLASSES,
};

/// The FMI 3.0 states (FMI 3.0, 4.2.5 and 3.2.5): "none" is a call without
/// an instance; "(ME)" marks a Model Exchange instance; "step mode
/// (discarded)" is Step Mode after a discarded fmi3DoStep (fmi3Discard
/// leaves the instance as it was, in Step Mode; its torque is still too
/// large for a step).
const STATES: [&str; 11] = [
    "none",
    "instantiated",
    "initialization mode",
    "step mode",
    "step mode (discarded)",
    "terminated",
    "instantiated (ME)",
    "initialization mode (ME)",
    "event mode",
    "continuous-time mode",
    "terminated (ME)",
];

const CLASSES: [&str; 12] = [
    "valid",
    "null",
    "zero_length",
    "out_of_range",
    "unknown_reference",
    "wrong_type",
    "non_finite",
    "foreign",
    "damaged",
    "n_values",
    "time",
    "not_provided",
];

/// The 75 functions of FMI 3.0's C API (fmi3FunctionTypes.h).
fn exported() -> Vec<&'static str> {
    matrix::function_list(include_str!("fmi3_functions.txt"), "tests/fmi3_functions.txt", 75)
}

fn rows() -> Vec<Row> {
    let rows = matrix::read_rows(&TABLE);
    let exported = exported();
    for r in &rows {
        assert!(exported.contains(&r.function.as_str()), "{}:{}: unknown function {}", TABLE.data, r.line, r.function);
    }
    rows
}

#[test]
fn the_document_shows_exactly_the_data() {
    matrix::check_document(&TABLE, &rows());
}

#[test]
fn the_data_covers_every_function_in_every_state() {
    let rows = rows();
    for function in exported() {
        for state in STATES {
            let is_instance_function = !function.starts_with("fmi3Instantiate") && function != "fmi3GetVersion";
            if state == "none" || is_instance_function {
                assert!(
                    rows.iter().any(|r| r.function == function && r.state == state),
                    "{function} has no row in state {state}"
                );
            }
        }
    }
    matrix::assert_no_duplicates(&TABLE, &rows);
}

fn is_model_exchange(state: &str) -> bool {
    state.ends_with(" (ME)") || state == "event mode" || state == "continuous-time mode"
}

/// A fresh instance of `model` brought into `state` as an FMI 3.0 host does.
fn reach(model: &'static str, state: &str) -> Fmu3 {
    let values: &[(&str, f64)] = if model.ends_with("Controller") { &[("Ts", 0.005)] } else { &[] };
    let mut fmu = if is_model_exchange(state) { Fmu3::model_exchange(model) } else { Fmu3::co_simulation(model) };
    let init_only = |fmu: &Fmu3| {
        assert_eq!(fmu.enter_initialization_mode(0.0), fmi2OK);
        assert_eq!(fmu.set_float64(values), fmi2OK);
    };
    match state.strip_suffix(" (ME)").unwrap_or(state) {
        "instantiated" => {}
        "initialization mode" => init_only(&fmu),
        "step mode" | "continuous-time mode" => fmu.initialize(0.0, values),
        "event mode" => {
            init_only(&fmu);
            // SAFETY: `c` is live.
            assert_eq!(unsafe { fmi3ExitInitializationMode(fmu.c) }, fmi2OK);
        }
        "step mode (discarded)" => {
            fmu.initialize(0.0, values);
            assert_eq!(fmu.set_float64(&[("tau", common::HUGE_TORQUE)]), fmi2OK);
            // fmi3Discard writes the outputs: lastSuccessfulTime is where the
            // discarded step started, whose values the instance keeps.
            let (mut event, mut terminate, mut early, mut last) = (true, true, true, SENTINEL);
            // SAFETY: `c` is live; every output is a live local.
            let status =
                unsafe { fmi3DoStep(fmu.c, fmu.time, 1e-3, true, &mut event, &mut terminate, &mut early, &mut last) };
            assert_eq!(status, fmi2Discard);
            assert!(!event && !terminate && !early, "no events, no termination, no early return");
            assert_eq!(last, fmu.time, "lastSuccessfulTime after a discarded step");
            assert_eq!(fmu.state(), "step mode", "fmi3Discard leaves the instance as it was");
            return fmu;
        }
        "terminated" => {
            fmu.initialize(0.0, values);
            // SAFETY: `c` is live.
            assert_eq!(unsafe { fmi3Terminate(fmu.c) }, fmi2OK);
        }
        other => panic!("cannot reach state {other}"),
    }
    assert_eq!(fmu.state(), state.strip_suffix(" (ME)").unwrap_or(state));
    fmu
}

const SENTINEL: f64 = -12345.0;

enum Outcome {
    Status(fmi2Status),
    Text(String),
    Instance(fmi3Instance, Box<Log>),
    Null,
    Freed,
    Ignored,
}

impl Outcome {
    fn label(&self) -> String {
        match self {
            Outcome::Status(s) => fmi_exporter::fmi3::standard::FMI3.status(*s).to_string(),
            Outcome::Text(t) => format!("{t:?}"),
            Outcome::Instance(..) => "instance".into(),
            Outcome::Null => "NULL".into(),
            Outcome::Freed => "freed".into(),
            Outcome::Ignored => "ignored".into(),
        }
    }
}

/// The instantiation functions with one argument changed as the case says.
fn instantiate_case(function: &str, model: &'static str, case: &str) -> Outcome {
    let log = Box::<Log>::default();
    let environment = &*log as *const Log as fmi3InstanceEnvironment;
    let token = match case {
        "instantiationToken=NULL" => None,
        "instantiationToken of no model" => Some(CString::new("{00000000-0000-0000-0000-000000000000}").unwrap()),
        "instantiationToken=FMI 2.0 GUID" => Some(fmi2_host::guid(fmi2_host::spec(model)).to_owned()),
        _ => Some(instantiation_token(fmi2_host::spec(model))),
    };
    let token_ptr = token.as_ref().map_or(ptr::null(), |t| t.as_ptr());
    let name = if case == "instanceName=NULL" { None } else { Some(CString::new("instance").unwrap()) };
    let name_ptr = name.as_ref().map_or(ptr::null(), |n| n.as_ptr());
    let logger = if case == "logMessage=NULL" { None } else { Some(record_message3 as _) };
    let required = [0u32];
    let n_required = if case == "nRequiredIntermediateVariables=1" { 1 } else { 0 };
    // SAFETY: each argument is valid for the call, or NULL as the case says.
    let c = unsafe {
        match function {
            "fmi3InstantiateCoSimulation" => fmi3InstantiateCoSimulation(
                name_ptr,
                token_ptr,
                ptr::null(),
                false,
                case == "loggingOn=true",
                case == "eventModeUsed=true",
                case == "earlyReturnAllowed=true",
                required.as_ptr(),
                n_required,
                environment,
                logger,
                None,
            ),
            "fmi3InstantiateModelExchange" => fmi3InstantiateModelExchange(
                name_ptr,
                token_ptr,
                ptr::null(),
                false,
                case == "loggingOn=true",
                environment,
                logger,
            ),
            _ => fmi3InstantiateScheduledExecution(
                name_ptr,
                token_ptr,
                ptr::null(),
                false,
                false,
                environment,
                logger,
                None,
                None,
                None,
            ),
        }
    };
    if c.is_null() {
        let said_why = log.all().iter().any(|r| r.message.starts_with(&format!("{function}: ")));
        assert!(logger.is_none() || said_why, "{function} ({case}) returned NULL without saying why: {:?}", log.all());
        Outcome::Null
    } else {
        Outcome::Instance(c, log)
    }
}

/// Runs the row's call on `fmu` (or without an instance); fills in whether a
/// getter left its output untouched.
fn run(fmu: Option<&mut Fmu3>, row: &Row, untouched: &mut Option<bool>) -> Outcome {
    let f = row.function.as_str();
    let case = row.case.as_str();
    if f == "fmi3GetVersion" {
        // SAFETY: no arguments; the result is a static string.
        return Outcome::Text(unsafe { std::ffi::CStr::from_ptr(fmi3GetVersion()) }.to_string_lossy().into());
    }
    if f.starts_with("fmi3Instantiate") {
        return instantiate_case(f, row.model, case);
    }
    let mut foreign = Box::new([0u64; 1024]);
    let (c, time) = match (&fmu, case) {
        (_, "instance=NULL") => (ptr::null_mut(), 0.0),
        (_, "instance=foreign pointer") => (foreign.as_mut_ptr() as fmi3Instance, 0.0),
        (Some(fmu), _) => (fmu.c, fmu.time),
        (None, other) => panic!("case {other:?} needs an instance"),
    };
    if f == "fmi3FreeInstance" {
        // SAFETY: `c` is live (freed once, here), NULL or foreign memory.
        unsafe { fmi3FreeInstance(c) };
        if let Some(fmu) = fmu.filter(|fmu| fmu.c == c) {
            fmu.c = ptr::null_mut();
            return Outcome::Freed;
        }
        assert!(foreign.iter().all(|w| *w == 0), "fmi3FreeInstance wrote into foreign memory");
        return Outcome::Ignored;
    }
    let vr_of = |name: &str| -> u32 {
        match name {
            "time" => fmi_exporter::fmi3::xml::time_value_reference(fmi2_host::spec(row.model)),
            _ => name.parse().unwrap_or_else(|_| fmi2_host::vr(fmi2_host::spec(row.model), name)),
        }
    };
    // SAFETY: (the whole match) each argument is valid for the call, or
    // NULL, too short a count, or a pointer to live memory of the wrong kind,
    // as the case says; the exporter must detect those.
    let status = unsafe {
        match (f, case) {
            (_, "defaults" | "instance=NULL" | "instance=foreign pointer") => {
                call_defaults(f, c, time, row.model, untouched)
            }
            // A type no variable has, with a NULL array of value references:
            // refused as such, before the type is looked at.
            ("fmi3GetInt8", "nvr=1, vr=NULL") => {
                let mut out = [7i8];
                let s = fmi3GetInt8(c, ptr::null(), 1, out.as_mut_ptr(), 1);
                *untouched = Some(out == [7]);
                s
            }
            ("fmi3SetInt8", "nvr=1, vr=NULL") => fmi3SetInt8(c, ptr::null(), 1, [1i8].as_ptr(), 1),
            ("fmi3GetFloat64", _) => {
                let (vrs, nvr, n_values, null_out) = value_case(case, &vr_of);
                let mut out = vec![SENTINEL; nvr.max(n_values).max(1)];
                let p = if null_out { ptr::null_mut() } else { out.as_mut_ptr() };
                let s = fmi3GetFloat64(c, vrs.as_ref().map_or(ptr::null(), |v| v.as_ptr()), nvr, p, n_values);
                *untouched = Some(out.iter().all(|v| *v == SENTINEL));
                if s == fmi2OK {
                    assert!(out[..nvr].iter().all(|v| *v != SENTINEL), "fmi3OK but values not written: {out:?}");
                }
                s
            }
            ("fmi3SetFloat64", _) => {
                let (vrs, nvr, n_values, null_in) = value_case(case, &vr_of);
                let values = parse_values(case).unwrap_or_else(|| vec![0.1; nvr.max(n_values).max(1)]);
                let p = if null_in { ptr::null() } else { values.as_ptr() };
                fmi3SetFloat64(c, vrs.as_ref().map_or(ptr::null(), |v| v.as_ptr()), nvr, p, n_values)
            }
            ("fmi3GetInt32" | "fmi3GetBoolean", _) => {
                let (vrs, nvr, n_values, null_out) = value_case(case, &vr_of);
                let mut out = vec![0x5au8; 4 * nvr.max(n_values).max(1)];
                let vr_ptr = vrs.as_ref().map_or(ptr::null(), |v| v.as_ptr());
                let s = if f == "fmi3GetInt32" {
                    let p = if null_out { ptr::null_mut() } else { out.as_mut_ptr() as *mut i32 };
                    fmi3GetInt32(c, vr_ptr, nvr, p, n_values)
                } else {
                    let p = if null_out { ptr::null_mut() } else { out.as_mut_ptr() as *mut bool };
                    fmi3GetBoolean(c, vr_ptr, nvr, p, n_values)
                };
                *untouched = Some(out.iter().all(|b| *b == 0x5a));
                s
            }
            ("fmi3SetInt32" | "fmi3SetBoolean", _) => {
                let (vrs, nvr, n_values, null_in) = value_case(case, &vr_of);
                let ints = vec![1i32; nvr.max(n_values).max(1)];
                let bools = vec![true; nvr.max(n_values).max(1)];
                let vr_ptr = vrs.as_ref().map_or(ptr::null(), |v| v.as_ptr());
                if f == "fmi3SetInt32" {
                    fmi3SetInt32(c, vr_ptr, nvr, if null_in { ptr::null() } else { ints.as_ptr() }, n_values)
                } else {
                    fmi3SetBoolean(c, vr_ptr, nvr, if null_in { ptr::null() } else { bools.as_ptr() }, n_values)
                }
            }
            ("fmi3DoStep", _) => do_step_case(c, time, case, untouched),
            ("fmi3EnterInitializationMode", _) => {
                let (tolerance_defined, tolerance, start, stop_defined, stop) = match case {
                    "startTime=NaN" => (false, 0.0, f64::NAN, false, 0.0),
                    "stopTime < startTime" => (false, 0.0, 1.0, true, 0.5),
                    "tolerance=-1" => (true, -1.0, 0.0, false, 0.0),
                    _ => (false, 0.0, 0.0, false, 0.0),
                };
                fmi3EnterInitializationMode(c, tolerance_defined, tolerance, start, stop_defined, stop)
            }
            ("fmi3DeserializeFMUState", "damaged bytes" | "truncated bytes" | "valid bytes") => {
                let fmu = fmu.as_ref().expect("an instance");
                let mut bytes = fmu.snapshot().expect("a state");
                match case {
                    "damaged bytes" => {
                        let last = bytes.len() - 1;
                        bytes[last] ^= 0xff;
                        bytes[8] ^= 0x55;
                    }
                    "truncated bytes" => bytes.truncate(bytes.len() / 2),
                    _ => {}
                }
                let mut state = ptr::null_mut();
                let s = fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut state);
                if s == fmi2OK {
                    assert_eq!(fmi3FreeFMUState(c, &mut state), fmi2OK);
                } else {
                    assert!(state.is_null(), "a refused deserialization returned a state");
                }
                s
            }
            ("fmi3GetDirectionalDerivative", "nSeed=2, nKnowns=1") => {
                let (unknown, known) = ([vr_of(derivative_unknown(row.model))], [vr_of(derivative_known(row.model))]);
                let seed = [1.0, 1.0];
                let mut out = [SENTINEL];
                let s = fmi3GetDirectionalDerivative(
                    c,
                    unknown.as_ptr(),
                    1,
                    known.as_ptr(),
                    1,
                    seed.as_ptr(),
                    2,
                    out.as_mut_ptr(),
                    1,
                );
                *untouched = Some(out[0] == SENTINEL);
                s
            }
            ("fmi3UpdateDiscreteStates", "nextEventTime=NULL") => {
                let mut b = [false; 5];
                let [b0, b1, b2, b3, b4] = &mut b;
                fmi3UpdateDiscreteStates(c, b0, b1, b2, b3, b4, ptr::null_mut())
            }
            ("fmi3SetTime", "time=NaN") => fmi3SetTime(c, f64::NAN),
            ("fmi3SetContinuousStates", "x=[NaN, ...]") => fmi3SetContinuousStates(c, [f64::NAN; 4].as_ptr(), 4),
            ("fmi3GetContinuousStates", "nContinuousStates=5") => {
                let mut out = [SENTINEL; 5];
                let s = fmi3GetContinuousStates(c, out.as_mut_ptr(), 5);
                *untouched = Some(out.iter().all(|v| *v == SENTINEL));
                s
            }
            ("fmi3GetNumberOfContinuousStates", "nContinuousStates=NULL") => {
                fmi3GetNumberOfContinuousStates(c, ptr::null_mut())
            }
            (_, other) => panic!("no case {other:?} of {f}"),
        }
    };
    Outcome::Status(status)
}

/// The value-reference cases of the getters and setters: (vrs, nvr,
/// nValues, values pointer NULL).
fn value_case(case: &str, vr_of: &dyn Fn(&str) -> u32) -> (Option<Vec<u32>>, usize, usize, bool) {
    let vrs: Option<Vec<u32>> = parse_list(case, "vr").map(|items| items.iter().map(|i| vr_of(i)).collect());
    let nvr = vrs.as_ref().map_or(0, Vec::len);
    match case {
        "nvr=1, vr=NULL" => (None, 1, 1, false),
        "nvr=0, vr=NULL, values=NULL" => (None, 0, 0, true),
        _ if case.ends_with("values=NULL") => (vrs, nvr, nvr, true),
        _ if case.ends_with("nValues=nvr+1") => (vrs, nvr, nvr + 1, false),
        _ if case.ends_with("nValues=0") => (vrs, nvr, 0, false),
        _ => (vrs, nvr, nvr, false),
    }
}

fn parse_list(case: &str, key: &str) -> Option<Vec<String>> {
    let start = case.find(&format!("{key}=["))? + key.len() + 2;
    let end = start + case[start..].find(']')?;
    Some(case[start..end].split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect())
}

fn parse_values(case: &str) -> Option<Vec<f64>> {
    Some(
        parse_list(case, "value")?
            .iter()
            .map(|item| match item.as_str() {
                "NaN" => f64::NAN,
                "+inf" => f64::INFINITY,
                number => number.parse().unwrap_or_else(|_| panic!("bad number {number:?}")),
            })
            .collect(),
    )
}

fn derivative_unknown(model: &str) -> &'static str {
    match model {
        "FlexibleJoint" => "q1",
        "FlexibleJointDrive" => "tau_spring",
        _ => "u",
    }
}

fn derivative_known(model: &str) -> &'static str {
    if model == "FlexibleJoint" { "tau" } else { "q1" }
}

/// An fmi3DoStep; a refused one (fmi3Error) must leave its four outputs as
/// they were (the flags start true, which the FMU never writes).
unsafe fn do_step_case(c: fmi3Instance, t: f64, case: &str, untouched: &mut Option<bool>) -> fmi2Status {
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, SENTINEL);
    let (mut e, mut te, mut er, mut l) =
        (&mut event as *mut bool, &mut terminate as *mut bool, &mut early as *mut bool, &mut last as *mut f64);
    let (mut point, mut h) = (t, 1e-3);
    match case {
        "eventHandlingNeeded=NULL" => e = ptr::null_mut(),
        "terminateSimulation=NULL" => te = ptr::null_mut(),
        "earlyReturn=NULL" => er = ptr::null_mut(),
        "lastSuccessfulTime=NULL" => l = ptr::null_mut(),
        "h=NaN" => h = f64::NAN,
        "h=0" => h = 0.0,
        "h=-1e-3" => h = -1e-3,
        "currentCommunicationPoint=t+1" => point = t + 1.0,
        _ => {}
    }
    // SAFETY: each pointer is a live local or NULL as the case says.
    let status = unsafe { fmi3DoStep(c, point, h, true, e, te, er, l) };
    if status == fmi2OK {
        assert!(!event && !terminate && !early, "no events, no termination, no early return");
        assert!((last - (t + h)).abs() < 1e-12, "lastSuccessfulTime {last} after a step to {}", t + h);
    }
    if status == fmi2Error {
        *untouched = Some(event && terminate && early && last == SENTINEL);
    }
    status
}

/// `f` with harmless arguments: the state or the instance decides.
unsafe fn call_defaults(f: &str, c: fmi3Instance, time: f64, model: &str, untouched: &mut Option<bool>) -> fmi2Status {
    let one = [0u32];
    let vr = one.as_ptr();
    let mut state: fmi3FMUState = ptr::null_mut();
    let mut size = 0usize;
    let mut f64s = [SENTINEL; 8];
    let mut bytes = [0x5au8; 64];
    let mut sizes = [7usize; 1];
    let mut texts = [ptr::null::<fmi3Char>(); 1];
    let mut binaries = [ptr::null::<fmi3Byte>(); 1];
    let mut u64s = [7u64; 2];
    let mut qualifiers = [7 as fmi3IntervalQualifier; 1];
    let (b, b2, b3, b4, b5) = (&mut false, &mut false, &mut false, &mut false, &mut false);
    let out = bytes.as_mut_ptr();
    let n_states = common::spec(model).continuous_states().len();
    // SAFETY: each argument is valid for the call (or NULL where the
    // function is refused whatever its arguments).
    let status = unsafe {
        match f {
            "fmi3SetDebugLogging" => fmi3SetDebugLogging(c, true, 0, ptr::null()),
            "fmi3EnterInitializationMode" => fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            "fmi3ExitInitializationMode" => fmi3ExitInitializationMode(c),
            "fmi3Terminate" => fmi3Terminate(c),
            "fmi3Reset" => fmi3Reset(c),
            "fmi3EnterConfigurationMode" => fmi3EnterConfigurationMode(c),
            "fmi3ExitConfigurationMode" => fmi3ExitConfigurationMode(c),
            "fmi3GetFloat64" => fmi3GetFloat64(c, vr, 1, f64s.as_mut_ptr(), 1),
            "fmi3SetFloat64" => {
                let input = [fmi2_host::vr(fmi2_host::spec(model), derivative_known(model))];
                fmi3SetFloat64(c, input.as_ptr(), 1, [0.1].as_ptr(), 1)
            }
            "fmi3GetInt32" => fmi3GetInt32(c, vr, 1, out as *mut i32, 1),
            "fmi3SetInt32" => fmi3SetInt32(c, vr, 1, [1].as_ptr(), 1),
            "fmi3GetBoolean" => fmi3GetBoolean(c, vr, 1, out as *mut bool, 1),
            "fmi3SetBoolean" => fmi3SetBoolean(c, vr, 1, [true].as_ptr(), 1),
            "fmi3GetFloat32" => fmi3GetFloat32(c, vr, 1, out as *mut f32, 1),
            "fmi3GetInt8" => fmi3GetInt8(c, vr, 1, out as *mut i8, 1),
            "fmi3GetUInt8" => fmi3GetUInt8(c, vr, 1, out, 1),
            "fmi3GetInt16" => fmi3GetInt16(c, vr, 1, out as *mut i16, 1),
            "fmi3GetUInt16" => fmi3GetUInt16(c, vr, 1, out as *mut u16, 1),
            "fmi3GetUInt32" => fmi3GetUInt32(c, vr, 1, out as *mut u32, 1),
            "fmi3GetInt64" => fmi3GetInt64(c, vr, 1, out as *mut i64, 1),
            "fmi3GetUInt64" => fmi3GetUInt64(c, vr, 1, out as *mut u64, 1),
            "fmi3GetString" => fmi3GetString(c, vr, 1, texts.as_mut_ptr(), 1),
            "fmi3SetFloat32" => fmi3SetFloat32(c, vr, 1, [0.1f32].as_ptr(), 1),
            "fmi3SetInt8" => fmi3SetInt8(c, vr, 1, [1i8].as_ptr(), 1),
            "fmi3SetUInt8" => fmi3SetUInt8(c, vr, 1, [1u8].as_ptr(), 1),
            "fmi3SetInt16" => fmi3SetInt16(c, vr, 1, [1i16].as_ptr(), 1),
            "fmi3SetUInt16" => fmi3SetUInt16(c, vr, 1, [1u16].as_ptr(), 1),
            "fmi3SetUInt32" => fmi3SetUInt32(c, vr, 1, [1u32].as_ptr(), 1),
            "fmi3SetInt64" => fmi3SetInt64(c, vr, 1, [1i64].as_ptr(), 1),
            "fmi3SetUInt64" => fmi3SetUInt64(c, vr, 1, [1u64].as_ptr(), 1),
            "fmi3SetString" => fmi3SetString(c, vr, 1, [c"x".as_ptr()].as_ptr(), 1),
            "fmi3GetBinary" => fmi3GetBinary(c, vr, 1, sizes.as_mut_ptr(), binaries.as_mut_ptr(), 1),
            "fmi3SetBinary" => fmi3SetBinary(c, vr, 1, [1usize].as_ptr(), [bytes.as_ptr()].as_ptr(), 1),
            "fmi3GetClock" => fmi3GetClock(c, vr, 1, out as *mut bool),
            "fmi3SetClock" => fmi3SetClock(c, vr, 1, [true].as_ptr()),
            "fmi3GetIntervalDecimal" => fmi3GetIntervalDecimal(c, vr, 1, f64s.as_mut_ptr(), qualifiers.as_mut_ptr()),
            "fmi3GetIntervalFraction" => {
                let [counter, resolution] = &mut u64s;
                fmi3GetIntervalFraction(c, vr, 1, counter, resolution, qualifiers.as_mut_ptr())
            }
            "fmi3GetShiftDecimal" => fmi3GetShiftDecimal(c, vr, 1, f64s.as_mut_ptr()),
            "fmi3GetShiftFraction" => {
                let [counter, resolution] = &mut u64s;
                fmi3GetShiftFraction(c, vr, 1, counter, resolution)
            }
            "fmi3SetIntervalDecimal" => fmi3SetIntervalDecimal(c, vr, 1, [1.0].as_ptr()),
            "fmi3SetIntervalFraction" => fmi3SetIntervalFraction(c, vr, 1, [1u64].as_ptr(), [10u64].as_ptr()),
            "fmi3SetShiftDecimal" => fmi3SetShiftDecimal(c, vr, 1, [1.0].as_ptr()),
            "fmi3SetShiftFraction" => fmi3SetShiftFraction(c, vr, 1, [1u64].as_ptr(), [10u64].as_ptr()),
            "fmi3ActivateModelPartition" => fmi3ActivateModelPartition(c, 0, time),
            "fmi3EvaluateDiscreteStates" => fmi3EvaluateDiscreteStates(c),
            "fmi3EnterStepMode" => fmi3EnterStepMode(c),
            "fmi3GetOutputDerivatives" => fmi3GetOutputDerivatives(c, vr, 1, [1].as_ptr(), f64s.as_mut_ptr(), 1),
            "fmi3GetAdjointDerivative" => {
                fmi3GetAdjointDerivative(c, vr, 1, vr, 1, [1.0].as_ptr(), 1, f64s.as_mut_ptr(), 1)
            }
            "fmi3GetNumberOfVariableDependencies" => fmi3GetNumberOfVariableDependencies(c, 0, &mut size),
            "fmi3GetVariableDependencies" => fmi3GetVariableDependencies(
                c,
                0,
                sizes.as_mut_ptr(),
                out as *mut u32,
                sizes.as_mut_ptr(),
                out as *mut fmi3DependencyKind,
                1,
            ),
            "fmi3GetFMUState" => {
                let s = fmi3GetFMUState(c, &mut state);
                if s == fmi2OK {
                    assert_eq!(fmi3FreeFMUState(c, &mut state), fmi2OK);
                }
                s
            }
            "fmi3SetFMUState" => fmi3SetFMUState(c, ptr::null_mut()),
            "fmi3FreeFMUState" => fmi3FreeFMUState(c, &mut state),
            "fmi3SerializedFMUStateSize" => fmi3SerializedFMUStateSize(c, ptr::null_mut(), &mut size),
            "fmi3SerializeFMUState" => fmi3SerializeFMUState(c, ptr::null_mut(), out, bytes.len()),
            "fmi3DeserializeFMUState" => fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut state),
            "fmi3GetDirectionalDerivative" => {
                let unknown = [fmi2_host::vr(fmi2_host::spec(model), derivative_unknown(model))];
                let known = [fmi2_host::vr(fmi2_host::spec(model), derivative_known(model))];
                let s = fmi3GetDirectionalDerivative(
                    c,
                    unknown.as_ptr(),
                    1,
                    known.as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    1,
                    f64s.as_mut_ptr(),
                    1,
                );
                *untouched = Some(f64s[0] == SENTINEL);
                s
            }
            "fmi3DoStep" => do_step_case(c, time, "h=1e-3", untouched),
            "fmi3EnterEventMode" => fmi3EnterEventMode(c),
            "fmi3EnterContinuousTimeMode" => fmi3EnterContinuousTimeMode(c),
            "fmi3UpdateDiscreteStates" => fmi3UpdateDiscreteStates(c, b, b2, b3, b4, b5, &mut f64s[0]),
            "fmi3CompletedIntegratorStep" => fmi3CompletedIntegratorStep(c, true, b, b2),
            "fmi3SetTime" => fmi3SetTime(c, time + 1e-3),
            "fmi3SetContinuousStates" => fmi3SetContinuousStates(c, [0.0; 4].as_ptr(), n_states),
            "fmi3GetContinuousStateDerivatives" => fmi3GetContinuousStateDerivatives(c, f64s.as_mut_ptr(), n_states),
            "fmi3GetEventIndicators" => fmi3GetEventIndicators(c, f64s.as_mut_ptr(), 0),
            "fmi3GetContinuousStates" => fmi3GetContinuousStates(c, f64s.as_mut_ptr(), n_states),
            "fmi3GetNominalsOfContinuousStates" => fmi3GetNominalsOfContinuousStates(c, f64s.as_mut_ptr(), n_states),
            "fmi3GetNumberOfContinuousStates" => fmi3GetNumberOfContinuousStates(c, &mut size),
            "fmi3GetNumberOfEventIndicators" => fmi3GetNumberOfEventIndicators(c, &mut size),
            other => panic!("no default call for {other}"),
        }
    };
    if status != fmi2OK && untouched.is_none() {
        *untouched = Some(f64s.iter().all(|v| *v == SENTINEL) && bytes.iter().all(|b| *b == 0x5a));
    }
    status
}

/// After the row: fmi3Reset, then the instance runs as a fresh one.
fn assert_usable(fmu: &mut Fmu3, row: &Row) {
    // SAFETY: `c` is live.
    assert_eq!(unsafe { fmi3Reset(fmu.c) }, fmi2OK, "{}:{}: fmi3Reset: {:?}", TABLE.data, row.line, fmu.log.all());
    let me = fmu.model_exchange;
    let input = matrix::usable_run_input(row.model);
    let run = |fmu: &mut Fmu3| {
        fmu.time = 0.0;
        fmu.initialize(0.0, &[]);
        if let Some(input) = input {
            assert_eq!(fmu.set_float64(&[input]), fmi2OK);
        }
        if me {
            fmu.euler(1e-3, 1e-3);
        } else {
            assert_eq!(fmu.step(1e-3), fmi2OK, "{:?}", fmu.log.all());
        }
        fmu.all_float64()
    };
    let mut fresh = if me { Fmu3::model_exchange(row.model) } else { Fmu3::co_simulation(row.model) };
    let expected = run(&mut fresh);
    let got = run(fmu);
    matrix::assert_runs_as_fresh(&TABLE, row, &got, &expected);
}

/// Runs one row, asserting everything that does not depend on the data;
/// returns what it observed as (expected, after) labels if `differs` says
/// they differ from the data.
fn observe(row: &Row, differs: impl Fn(&str, &str) -> bool) -> Option<(String, String)> {
    let here = format!("{}:{} ({} in {}, {})", TABLE.data, row.line, row.function, row.state, row.case);
    let mut fmu = (row.state != "none").then(|| reach(row.model, &row.state));
    let before = fmu
        .as_ref()
        .map(|f| (f.snapshot().expect("every reachable state allows fmi3GetFMUState"), f.log.len(), f.state()));
    let mut untouched = None;
    let outcome = run(fmu.as_mut(), row, &mut untouched);
    let after: String = match (&outcome, fmu.as_ref().filter(|f| !f.c.is_null())) {
        (Outcome::Instance(c, _), _) => {
            // SAFETY: a live instance the exporter made.
            let view = unsafe { fmi_exporter::testing::inspect(*c) }.expect("a live instance");
            fmi3_state_name(view.state.name()).into()
        }
        (Outcome::Freed, _) => "freed".into(),
        (_, Some(f)) if before.as_ref().map(|b| b.2) == Some(f.state()) => "same".into(),
        (_, Some(f)) => f.state().into(),
        _ => "none".into(),
    };
    if let (Some(f), Some((bytes, start, _))) = (fmu.as_ref().filter(|f| !f.c.is_null()), &before) {
        let since = f.log.since(*start);
        let errors: Vec<_> = since.iter().filter(|r| r.category == "logStatusError").collect();
        match &outcome {
            Outcome::Status(Status::Error) => {
                let foreign = row.case.starts_with("instance=");
                assert!(
                    foreign || errors.iter().any(|r| r.message.starts_with(&format!("{}: ", row.function))),
                    "{here}: refused without a message naming {}: {since:?}",
                    row.function
                );
                assert!(since.iter().all(|r| !r.message.contains("fmi2")), "{here}: an FMI 2.0 name in {since:?}");
                // FMI 3.0's value references run to `time`, one past the declared variables.
                let named = |text: &str| errors.iter().any(|r| r.message.contains(text));
                let time_vr = f.time_vr();
                match row.class.as_str() {
                    "unknown_reference" if named("does not exist") => {
                        assert!(named(&format!("and {time_vr} for time)")), "{here}: {errors:?}")
                    }
                    "time" if !named("not allowed in state") => {
                        assert!(named("time is the independent variable"), "{here}: {errors:?}")
                    }
                    _ => {}
                }
                assert_eq!(&f.snapshot().unwrap(), bytes, "{here}: a refused call changed the instance");
                if let Some(untouched) = untouched {
                    assert!(untouched, "{here}: a refused call wrote into the host's array or output arguments");
                }
            }
            Outcome::Status(Status::OK) => assert!(errors.is_empty(), "{here}: fmi3OK but logged {errors:?}"),
            _ => {}
        }
    }
    if let Some(f) = fmu.as_mut().filter(|f| !f.c.is_null()) {
        assert_usable(f, row);
    }
    let label = outcome.label();
    if let Outcome::Instance(c, log) = outcome {
        // SAFETY: a live instance, freed once here.
        unsafe { fmi3FreeInstance(c) };
        drop(log);
    }
    differs(&label, &after).then_some((label, after))
}

#[test]
fn every_row_of_the_fmi3_misuse_matrix() {
    let rows = rows();
    // What is allocated once per process (std, each model's token) first.
    for model in common::MODELS {
        let fmu = Fmu3::co_simulation(model);
        drop(fmu);
        drop(Fmu3::model_exchange(model));
        // The host's GUIDs (for the FMI 2.0 GUID row), computed once.
        fmi2_host::guid(fmi2_host::spec(model));
    }
    observe(&rows[0], |_, _| false);
    let mut leaks = Vec::new();
    let mut wrong = Vec::new();
    for row in &rows {
        let before = live_allocations();
        // Compared inside, so that no text is alive while the heap is counted.
        let differs = observe(row, |expected, after| expected != row.expected || after != row.after);
        let now = live_allocations();
        if let Some((expected, after)) = differs {
            wrong.push(format!(
                "{}:{}: {} in {} ({}): got {expected} / {after}, the data says {} / {}",
                TABLE.data, row.line, row.function, row.state, row.case, row.expected, row.after
            ));
        } else if now != before {
            leaks.push(format!(
                "{}:{}: {} blocks / {} bytes",
                TABLE.data,
                row.line,
                now.0 - before.0,
                now.1 - before.1
            ));
        }
    }
    assert!(leaks.is_empty(), "rows that leaked:\n{}", leaks.join("\n"));
    assert!(wrong.is_empty(), "{} rows differ from the data:\n{}", wrong.len(), wrong.join("\n"));
    println!("{}", matrix::summary(&rows));
}
