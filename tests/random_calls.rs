//! Random call sequences: proptest drives the exported FMI functions through
//! long random sequences of calls with random arguments, good and bad, on up
//! to three instances of random models at once, and checks every status
//! against a reference model written here from the standard's state machine
//! and the error policy of docs/USING.md (independently of src/: it uses only the
//! models' variable declarations).
//!
//! After every call the test checks: the status is the predicted one; the
//! instance's state is the predicted one; a refusal logged why; every input
//! and parameter holds the predicted value (a refused call changed nothing,
//! a restored FMU state restored them); the instance holds exactly the FMU
//! states the model says it does. After every sequence all instances are
//! freed and the thread's live heap blocks and bytes are what they were
//! before it: no sequence leaks.
//!
//! A second test (module `model_exchange`) does the same for Model Exchange
//! instances: random sequences of the ME calls (time, states, derivatives,
//! events, modes) and the common ones, with the states, the time and the
//! inputs predicted value for value against the standard's ME table.
//!
//! CI runs 2,000 sequences of up to 400 calls (about 4 s) and 500 ME
//! sequences of up to 200 calls. A longer run:
//!     PROPTEST_CASES=20000 cargo test --release --test random_calls -- --nocapture

mod common;

use common::reference_model::*;
use common::*;
use fmi_exporter::engine::state::InstanceState;
use fmi_exporter::{Causality, ModelSpec, Type};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::collections::BTreeMap;
use std::ffi::{CString, c_void};
use std::ptr;
use std::sync::atomic::{AtomicU64, Ordering};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

use InstanceState as S;

const SLOTS: usize = 3;
const DEFAULT_CASES: u32 = 2000;
/// The bounded run in `cargo test` uses a fixed seed, so that CI always
/// tries the same sequences; a run with PROPTEST_CASES set draws fresh ones
/// (or those of PROPTEST_RNG_SEED, to replay a failure).
const DEFAULT_SEED: u64 = 0x464a_4d5f_7365_6564;
const MAX_CALLS: usize = 400;

// ---------------------------------------------------------------------------
// The calls

#[derive(Clone, Debug)]
enum Op {
    Instantiate {
        slot: usize,
        model: usize,
        variant: u8,
    },
    FreeInstance {
        slot: usize,
    },
    SetDebugLogging {
        slot: usize,
        on: bool,
        category: u8,
    },
    SetupExperiment {
        slot: usize,
        start: u8,
    },
    Enter {
        slot: usize,
    },
    Exit {
        slot: usize,
    },
    Terminate {
        slot: usize,
    },
    Reset {
        slot: usize,
    },
    Get {
        slot: usize,
        kind: u8,
        vars: Vec<u16>,
        null: u8,
    },
    Set {
        slot: usize,
        kind: u8,
        items: Vec<(u16, u8)>,
        null: u8,
    },
    DoStep {
        slot: usize,
        h: u8,
        point: u8,
    },
    Status {
        slot: usize,
        function: u8,
        kind: u8,
        null: bool,
    },
    GetFMUstate {
        slot: usize,
        target: u8,
    },
    SetFMUstate {
        slot: usize,
        pick: u8,
    },
    FreeFMUstate {
        slot: usize,
        pick: u8,
    },
    Serialize {
        slot: usize,
        pick: u8,
        size: u8,
    },
    Deserialize {
        slot: usize,
        pick: u8,
        damage: u8,
        reuse: bool,
    },
    NotProvided {
        slot: usize,
        function: u8,
    },
    NullInstance {
        function: u8,
    },
    /// The host's ordinary next call for the instance's state (instantiate,
    /// enter and exit initialization, step, reset after a failed step or
    /// termination), so that sequences reach every state often.
    Advance {
        slot: usize,
        model: usize,
        h: u8,
    },
}

fn op() -> impl Strategy<Value = Op> {
    // Mostly the first instance, so that sequences get deep into its life.
    let slot = prop_oneof![6 => Just(0usize), 2 => Just(1usize), 1 => Just(2usize)];
    prop_oneof![
        3 => (slot.clone(), 0..MODELS.len(), 0..16u8).prop_map(|(slot, model, variant)| Op::Instantiate { slot, model, variant }),
        1 => slot.clone().prop_map(|slot| Op::FreeInstance { slot }),
        1 => (slot.clone(), any::<bool>(), 0..6u8).prop_map(|(slot, on, category)| Op::SetDebugLogging { slot, on, category }),
        3 => (slot.clone(), 0..4u8).prop_map(|(slot, start)| Op::SetupExperiment { slot, start }),
        3 => slot.clone().prop_map(|slot| Op::Enter { slot }),
        3 => slot.clone().prop_map(|slot| Op::Exit { slot }),
        1 => slot.clone().prop_map(|slot| Op::Terminate { slot }),
        1 => slot.clone().prop_map(|slot| Op::Reset { slot }),
        4 => (slot.clone(), 0..4u8, prop::collection::vec(0..40u16, 0..4), 0..6u8)
            .prop_map(|(slot, kind, vars, null)| Op::Get { slot, kind, vars, null }),
        8 => (slot.clone(), 0..4u8, prop::collection::vec((0..40u16, any::<u8>()), 0..4), 0..8u8)
            .prop_map(|(slot, kind, items, null)| Op::Set { slot, kind, items, null }),
        10 => (slot.clone(), 0..12u8, 0..6u8).prop_map(|(slot, h, point)| Op::DoStep { slot, h, point }),
        2 => (slot.clone(), 0..5u8, 0..6u8, any::<bool>()).prop_map(|(slot, function, kind, null)| Op::Status { slot, function, kind, null }),
        3 => (slot.clone(), 0..8u8).prop_map(|(slot, target)| Op::GetFMUstate { slot, target }),
        3 => (slot.clone(), any::<u8>()).prop_map(|(slot, pick)| Op::SetFMUstate { slot, pick }),
        2 => (slot.clone(), any::<u8>()).prop_map(|(slot, pick)| Op::FreeFMUstate { slot, pick }),
        2 => (slot.clone(), any::<u8>(), 0..5u8).prop_map(|(slot, pick, size)| Op::Serialize { slot, pick, size }),
        2 => (slot.clone(), any::<u8>(), 0..6u8, any::<bool>())
            .prop_map(|(slot, pick, damage, reuse)| Op::Deserialize { slot, pick, damage, reuse }),
        1 => (slot.clone(), 0..4u8).prop_map(|(slot, function)| Op::NotProvided { slot, function }),
        1 => (0..8u8).prop_map(|function| Op::NullInstance { function }),
        20 => (slot.clone(), 0..MODELS.len(), 0..6u8).prop_map(|(slot, model, h)| Op::Advance { slot, model, h }),
    ]
}

fn sequence() -> impl Strategy<Value = Vec<Op>> {
    prop::collection::vec(op(), 1..MAX_CALLS)
}

// ---------------------------------------------------------------------------
// The reference model: the standard's state machine and the policy of docs/USING.md

/// Where each function is allowed (FMI 2.0 co-simulation, reachable states).
fn allowed(function: &str, state: InstanceState) -> bool {
    let letters = match function {
        "fmi2SetDebugLogging" | "fmi2FreeInstance" | "fmi2Reset" | "FMUstate" => "INCFT",
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => "I",
        "fmi2ExitInitializationMode" => "N",
        "fmi2Terminate" => "CF",
        "get" | "fmi2GetDirectionalDerivative" => "NCFT",
        "set" | "fmi2SetRealInputDerivatives" => "INC",
        "fmi2GetRealOutputDerivatives" => "CFT",
        "fmi2DoStep" => "C",
        "status" => "CFT",
        "fmi2CancelStep" => "",
        other => panic!("no state rule for {other}"),
    };
    let letter = state_letter(state);
    letters.contains(letter)
}

// ---------------------------------------------------------------------------
// The world: real instances beside their predictions

struct Slot {
    fmu: Fmu,
    model: &'static str,
    predicted: Predicted,
    /// The FMU states this instance holds, with what restoring one gives.
    states: Vec<(fmi2FMUstate, Predicted)>,
    /// Which log categories are on: error, warning, discard, calls.
    filter: [bool; 4],
}

struct World {
    slots: [Option<Slot>; SLOTS],
    /// Bytes serialized so far (from any instance), with their prediction.
    serialized: Vec<(&'static str, Predicted, Vec<u8>)>,
    foreign: Box<[u64; 1024]>,
    calls: u64,
}

static SEQUENCES: AtomicU64 = AtomicU64::new(0);
static CALLS: AtomicU64 = AtomicU64::new(0);
static INSTANCES: AtomicU64 = AtomicU64::new(0);
static FMU_STATES: AtomicU64 = AtomicU64::new(0);
static STATUS_COUNTS: [AtomicU64; 5] = [const { AtomicU64::new(0) }; 5];

fn tally(status: fmi2Status) {
    STATUS_COUNTS[status as usize].fetch_add(1, Ordering::Relaxed);
}

impl World {
    fn new() -> Self {
        World { slots: [None, None, None], serialized: Vec::new(), foreign: Box::new([0; 1024]), calls: 0 }
    }

    fn c(&self, slot: usize) -> fmi2Component {
        self.slots[slot].as_ref().map_or(ptr::null_mut(), |s| s.fmu.c)
    }

    fn foreign(&mut self) -> *mut c_void {
        self.foreign.as_mut_ptr() as *mut c_void
    }

    /// Every FMU state handle alive, with its owner slot.
    fn handles(&self) -> Vec<(usize, fmi2FMUstate)> {
        let mut all = Vec::new();
        for (i, slot) in self.slots.iter().enumerate() {
            if let Some(slot) = slot {
                all.extend(slot.states.iter().map(|(h, _)| (i, *h)));
            }
        }
        all
    }

    fn free_slot(&mut self, slot: usize) {
        if let Some(mut s) = self.slots[slot].take() {
            s.fmu.free(); // frees the FMU states it still holds
        }
    }
}

/// Checks a status against the prediction, and the log for a refusal.
fn expect(
    world: &World,
    slot: Option<usize>,
    function: &str,
    got: fmi2Status,
    want: fmi2Status,
    log_start: usize,
    op: &Op,
) {
    tally(got);
    assert_eq!(got, want, "{function}: got {got:?}, predicted {want:?} for {op:?}");
    let Some(s) = slot.and_then(|i| world.slots[i].as_ref()) else { return };
    let since = s.fmu.log.since(log_start);
    let (category, on) = match want {
        Status::Error => ("logStatusError", s.filter[0]),
        Status::Discard => ("logStatusDiscard", s.filter[2]),
        _ => ("", false),
    };
    if on {
        assert!(
            since.iter().any(|r| r.category == category && r.message.starts_with(function)),
            "{function} answered {want:?} without saying why: {since:?}"
        );
    }
    if want == fmi2OK {
        assert!(since.iter().all(|r| r.category != "logStatusError"), "{function}: fmi2OK but {since:?}");
    }
}

fn pick<T: Copy>(items: &[T], index: u8) -> Option<T> {
    (!items.is_empty()).then(|| items[index as usize % items.len()])
}

fn run_op(world: &mut World, op: &Op) {
    world.calls += 1;
    match *op {
        Op::Instantiate { slot, model, variant } => {
            world.free_slot(slot);
            let model = MODELS[model];
            let log = Box::<Log>::default();
            let mut functions = callbacks(&log);
            let mut name = CString::new(["%s%n%d", "plant 1", "x"][variant as usize % 3]).unwrap();
            let mut guid_text = guid(model);
            let mut kind = fmi2CoSimulation;
            let mut succeeds = true;
            match variant {
                3 => {
                    functions.allocateMemory = None;
                    functions.freeMemory = None;
                }
                4 => (guid_text, succeeds) = (CString::new("{not a guid}").unwrap(), false),
                5 => (functions.logger, succeeds) = (None, false),
                // An fmuType that is neither (Model Exchange has its own sequences below).
                6 => (kind, succeeds) = (2, false),
                7 => (name, succeeds) = (CString::new("").unwrap(), false),
                _ => {}
            }
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let c = unsafe {
                fmi2Instantiate(name.as_ptr(), kind, guid_text.as_ptr(), ptr::null(), &functions, fmi2False, fmi2False)
            };
            assert_eq!(!c.is_null(), succeeds, "fmi2Instantiate {op:?}");
            if succeeds {
                INSTANCES.fetch_add(1, Ordering::Relaxed);
                let spec = spec(model);
                world.slots[slot] = Some(Slot {
                    fmu: Fmu::adopt(Fmi::linked(), spec, c, log),
                    model,
                    predicted: Predicted::fresh(spec),
                    states: Vec::new(),
                    filter: [true, true, true, false],
                });
            }
        }
        Op::FreeInstance { slot } => {
            if world.slots[slot].is_none() {
                // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
                unsafe { fmi2FreeInstance(ptr::null_mut()) };
            }
            world.free_slot(slot);
        }
        Op::NullInstance { function } => {
            let c = ptr::null_mut();
            let mut real = 0.0;
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let status = unsafe {
                match function {
                    0 => fmi2DoStep(c, 0.0, 1e-3, fmi2True),
                    1 => fmi2GetReal(c, [0].as_ptr(), 1, &mut real),
                    2 => fmi2SetReal(c, [0].as_ptr(), 1, &real),
                    3 => fmi2Reset(c),
                    4 => fmi2EnterInitializationMode(c),
                    5 => fmi2SetFMUstate(c, ptr::null_mut()),
                    6 => fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut real),
                    _ => fmi2SetDebugLogging(c, fmi2True, 0, ptr::null()),
                }
            };
            expect(world, None, "NULL instance", status, fmi2Error, 0, op);
        }
        Op::Advance { slot, model, h } => {
            let next = match world.slots[slot].as_ref().map(|s| s.predicted.state) {
                None => Op::Instantiate { slot, model, variant: 8 },
                Some(S::Instantiated) => Op::Enter { slot },
                Some(S::InitializationMode) => Op::Exit { slot },
                // Mostly good steps, now and then one of 1e300 or a wrong point.
                Some(S::StepComplete) => {
                    Op::DoStep { slot, h: [0, 1, 3, 4, 11, 10][h as usize], point: if h == 5 { 4 } else { 0 } }
                }
                Some(_) => Op::Reset { slot },
            };
            world.calls -= 1;
            return run_op(world, &next);
        }
        _ => run_instance_op(world, op),
    }
    check_world(world, op);
}

/// A call on a live instance, with what its prediction starts from.
struct Call<'a> {
    slot: &'a mut Slot,
    c: fmi2Component,
    spec: &'static ModelSpec,
    state: InstanceState,
}

/// A call's function name, the status it returned and the one predicted.
type Outcome = (&'static str, fmi2Status, fmi2Status);

/// A call on an instance of a slot (or on NULL if the slot is empty),
/// passed to the function of its group and checked by `expect`.
fn run_instance_op(world: &mut World, op: &Op) {
    let slot_index = match *op {
        Op::SetDebugLogging { slot, .. }
        | Op::SetupExperiment { slot, .. }
        | Op::Enter { slot }
        | Op::Exit { slot }
        | Op::Terminate { slot }
        | Op::Reset { slot }
        | Op::Get { slot, .. }
        | Op::Set { slot, .. }
        | Op::DoStep { slot, .. }
        | Op::Status { slot, .. }
        | Op::GetFMUstate { slot, .. }
        | Op::SetFMUstate { slot, .. }
        | Op::FreeFMUstate { slot, .. }
        | Op::Serialize { slot, .. }
        | Op::Deserialize { slot, .. }
        | Op::NotProvided { slot, .. } => slot,
        _ => unreachable!(),
    };
    let c = world.c(slot_index);
    if c.is_null() {
        // The slot is empty: the call goes to a NULL instance.
        // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
        let status = unsafe { fmi2Terminate(c) };
        expect(world, None, "NULL instance", status, fmi2Error, 0, op);
        return;
    }
    let handles = world.handles();
    let foreign = world.foreign();
    let slot = world.slots[slot_index].as_mut().unwrap();
    let log_start = slot.fmu.log.len();
    let call = Call { spec: spec(slot.model), state: slot.predicted.state, slot, c };
    let (function, status, want) = match *op {
        Op::SetDebugLogging { .. }
        | Op::SetupExperiment { .. }
        | Op::Enter { .. }
        | Op::Exit { .. }
        | Op::Terminate { .. }
        | Op::Reset { .. } => lifecycle_call(call, op),
        Op::Get { .. } => get_call(call, op),
        Op::Set { .. } => set_call(call, op),
        Op::DoStep { .. } | Op::Status { .. } => step_call(call, op),
        Op::GetFMUstate { .. } | Op::SetFMUstate { .. } | Op::FreeFMUstate { .. } => {
            fmu_state_call(call, slot_index, &handles, foreign, op)
        }
        Op::Serialize { .. } | Op::Deserialize { .. } => serialization_call(call, &mut world.serialized, op),
        Op::NotProvided { function, .. } => not_provided_call(c, function),
        _ => unreachable!(),
    };
    expect(world, Some(slot_index), function, status, want, log_start, op);
}

/// The lifecycle: logging, experiment, initialization, termination, reset.
fn lifecycle_call(call: Call, op: &Op) -> Outcome {
    let Call { slot, c, spec, state } = call;
    let model = slot.model;
    match *op {
        Op::SetDebugLogging { on, category, .. } => {
            let names = ["logStatusError", "logStatusWarning", "logStatusDiscard", "logCalls", "logNoSuch"];
            let mut want = fmi2OK;
            let status = if category == 0 {
                // Unnamed: on switches all; off only the call trace (the
                // status categories explain refusals and stay on).
                if on {
                    slot.filter = [true; 4];
                } else {
                    slot.filter[3] = false;
                }
                // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
                unsafe { fmi2SetDebugLogging(c, on as fmi2Boolean, 0, ptr::null()) }
            } else {
                let index = category as usize - 1;
                let name = CString::new(names[index]).unwrap();
                if index < 4 {
                    slot.filter[index] = on;
                } else {
                    want = fmi2Error;
                }
                // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
                unsafe { fmi2SetDebugLogging(c, on as fmi2Boolean, 1, [name.as_ptr()].as_ptr()) }
            };
            ("fmi2SetDebugLogging", status, want)
        }
        Op::SetupExperiment { start, .. } => {
            let t = [0.0, 1.5, f64::NAN, f64::NEG_INFINITY][start as usize];
            let mut want = fmi2Error;
            if allowed("fmi2SetupExperiment", state) && t.is_finite() {
                want = fmi2OK;
                slot.predicted.time = t;
                slot.fmu.time = t;
            }
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let status = unsafe { fmi2SetupExperiment(c, fmi2False, 0.0, t, fmi2False, 0.0) };
            ("fmi2SetupExperiment", status, want)
        }
        Op::Enter { .. } => {
            let want = if allowed("fmi2EnterInitializationMode", state) { fmi2OK } else { fmi2Error };
            if want == fmi2OK {
                slot.predicted.state = S::InitializationMode;
            }
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            ("fmi2EnterInitializationMode", unsafe { fmi2EnterInitializationMode(c) }, want)
        }
        Op::Exit { .. } => {
            let want = if allowed("fmi2ExitInitializationMode", state) && consistent(model, &slot.predicted.values) {
                fmi2OK
            } else {
                fmi2Error
            };
            if want == fmi2OK {
                slot.predicted.state = S::StepComplete;
                start_state_outputs(spec, &mut slot.predicted.values);
            }
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            ("fmi2ExitInitializationMode", unsafe { fmi2ExitInitializationMode(c) }, want)
        }
        Op::Terminate { .. } => {
            let want = if allowed("fmi2Terminate", state) { fmi2OK } else { fmi2Error };
            if want == fmi2OK {
                slot.predicted.state = S::Terminated;
            }
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            ("fmi2Terminate", unsafe { fmi2Terminate(c) }, want)
        }
        Op::Reset { .. } => {
            let want = if allowed("fmi2Reset", state) { fmi2OK } else { fmi2Error };
            if want == fmi2OK {
                slot.predicted = Predicted::fresh(spec);
                slot.fmu.time = 0.0;
            }
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            ("fmi2Reset", unsafe { fmi2Reset(c) }, want)
        }
        _ => unreachable!(),
    }
}

/// fmi2Get{Real,Integer,Boolean,String}: inputs and parameters read back as predicted.
fn get_call(call: Call, op: &Op) -> Outcome {
    let Call { slot, c, spec, state } = call;
    let model = slot.model;
    match *op {
        Op::Get { kind, ref vars, null, .. } => {
            let kind = [Type::Real, Type::Integer, Type::Boolean, Type::Real][kind as usize];
            let string = matches!(*op, Op::Get { kind: 3, .. });
            let n = spec.variables.len() as u16;
            let vrs: Vec<u32> =
                vars.iter().map(|v| if v % (n + 1) == n { 9999 } else { (v % (n + 1)) as u32 }).collect();
            let (vr_null, value_null) = (null == 1 && !vrs.is_empty(), null == 2 && !vrs.is_empty());
            let known = |vr: u32| spec.variable(vr).filter(|v| v.kind == kind && !string);
            let want = if allowed("get", state)
                && !vr_null
                && !value_null
                && vrs.iter().all(|vr| known(*vr).is_some())
                && !vrs.iter().any(|&vr| plant_derivative_overflows(spec, &slot.predicted, vr))
            {
                fmi2OK
            } else {
                fmi2Error
            };
            let vr_ptr = if vr_null { ptr::null() } else { vrs.as_ptr() };
            let nvr = vrs.len();
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let (function, status) = unsafe {
                let mut reals = vec![0.0; nvr];
                let mut ints = vec![0; nvr];
                let mut texts = vec![ptr::null(); nvr];
                match (kind, string) {
                    (_, true) => {
                        let p = if value_null { ptr::null_mut() } else { texts.as_mut_ptr() };
                        ("fmi2GetString", fmi2GetString(c, vr_ptr, nvr, p))
                    }
                    (Type::Real, _) => {
                        let p = if value_null { ptr::null_mut() } else { reals.as_mut_ptr() };
                        let status = fmi2GetReal(c, vr_ptr, nvr, p);
                        if status == fmi2OK {
                            // Inputs and parameters read back as predicted.
                            for (vr, got) in vrs.iter().zip(&reals) {
                                let v = &spec.variables[*vr as usize];
                                if matches!(v.causality, Causality::Input | Causality::Parameter) {
                                    assert_eq!(
                                        got.to_bits(),
                                        slot.predicted.values[*vr as usize].to_bits(),
                                        "{} of {model}",
                                        v.name
                                    );
                                }
                            }
                        }
                        ("fmi2GetReal", status)
                    }
                    (Type::Integer, _) => {
                        let p = if value_null { ptr::null_mut() } else { ints.as_mut_ptr() };
                        ("fmi2GetInteger", fmi2GetInteger(c, vr_ptr, nvr, p))
                    }
                    (Type::Boolean, _) => {
                        let p = if value_null { ptr::null_mut() } else { ints.as_mut_ptr() };
                        ("fmi2GetBoolean", fmi2GetBoolean(c, vr_ptr, nvr, p))
                    }
                }
            };
            (function, status, want)
        }
        _ => unreachable!(),
    }
}

/// fmi2Set{Real,Integer,Boolean,String}, predicted by the reference model.
fn set_call(call: Call, op: &Op) -> Outcome {
    let Call { slot, c, spec, state } = call;
    let model = slot.model;
    match *op {
        Op::Set { kind, ref items, null, .. } => {
            let string = kind == 3;
            let kind = [Type::Real, Type::Integer, Type::Boolean, Type::Real][kind as usize];
            let n = spec.variables.len() as u16;
            // The value each item passes, as the setter's C type, and as
            // the instance receives it.
            let mut vrs = Vec::new();
            let mut values = Vec::new();
            for &(var, value) in items {
                let index = var % (n + 1);
                if index == n {
                    vrs.push(9999u32);
                    values.push(0.5);
                } else {
                    let v = &spec.variables[index as usize];
                    vrs.push(index as u32);
                    let pool = value_pool(model, v);
                    values.push(pool[value as usize % pool.len()]);
                }
            }
            let ints: Vec<i32> = values.iter().map(|x| *x as i32).collect();
            let received: Vec<f64> = match kind {
                Type::Real => values.clone(),
                Type::Integer => ints.iter().map(|i| *i as f64).collect(),
                Type::Boolean => ints.iter().map(|i| (*i != 0) as i32 as f64).collect(),
            };
            let (vr_null, value_null) = (null == 1 && !vrs.is_empty(), null == 2 && !vrs.is_empty());
            let mut want = fmi2Error;
            if allowed("set", state)
                && !vr_null
                && !value_null
                && let Some(next) = predict_set(spec, &slot.predicted, &vrs, &received, (!string).then_some(kind))
            {
                want = fmi2OK;
                slot.predicted.values = next;
            }
            let vr_ptr = if vr_null { ptr::null() } else { vrs.as_ptr() };
            let nvr = vrs.len();
            let texts: Vec<fmi2String> = vrs.iter().map(|_| c"x".as_ptr()).collect();
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let (function, status) = unsafe {
                match (kind, string) {
                    (_, true) => (
                        "fmi2SetString",
                        fmi2SetString(c, vr_ptr, nvr, if value_null { ptr::null() } else { texts.as_ptr() }),
                    ),
                    (Type::Real, _) => (
                        "fmi2SetReal",
                        fmi2SetReal(c, vr_ptr, nvr, if value_null { ptr::null() } else { values.as_ptr() }),
                    ),
                    (Type::Integer, _) => (
                        "fmi2SetInteger",
                        fmi2SetInteger(c, vr_ptr, nvr, if value_null { ptr::null() } else { ints.as_ptr() }),
                    ),
                    (Type::Boolean, _) => (
                        "fmi2SetBoolean",
                        fmi2SetBoolean(c, vr_ptr, nvr, if value_null { ptr::null() } else { ints.as_ptr() }),
                    ),
                }
            };
            (function, status, want)
        }
        _ => unreachable!(),
    }
}

/// fmi2DoStep and the status getters.
fn step_call(call: Call, op: &Op) -> Outcome {
    let Call { slot, c, state, .. } = call;
    let model = slot.model;
    match *op {
        Op::DoStep { h, point, .. } => {
            let h = STEP_SIZES[h as usize];
            let t = slot.predicted.time;
            let (cp, on_time) = communication_point(t, point);
            let mut want = fmi2Error;
            if allowed("fmi2DoStep", state) && on_time {
                want = predict_step(model, &mut slot.predicted, cp, h, S::StepFailed);
                slot.fmu.time = slot.predicted.time;
            }
            let started = std::time::Instant::now();
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let status = unsafe { fmi2DoStep(c, cp, h, fmi2True) };
            assert!(started.elapsed().as_secs_f64() < 2.0, "fmi2DoStep took {:?}: {op:?}", started.elapsed());
            ("fmi2DoStep", status, want)
        }
        Op::Status { function, kind, null, .. } => {
            let kind =
                [fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated, 99, -1][kind as usize];
            let names = [
                "fmi2GetStatus",
                "fmi2GetRealStatus",
                "fmi2GetIntegerStatus",
                "fmi2GetBooleanStatus",
                "fmi2GetStringStatus",
            ];
            let answers =
                (function == 1 && kind == fmi2LastSuccessfulTime) || (function == 3 && kind == fmi2Terminated);
            let want = match (allowed("status", state), null) {
                (false, _) | (true, true) => fmi2Error,
                (true, false) if answers => fmi2OK,
                _ => fmi2Discard,
            };
            let mut real = -1.0;
            let mut int = -1;
            let mut status_value = fmi2Pending;
            let mut text = ptr::null();
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let status = unsafe {
                match (function, null) {
                    (0, false) => fmi2GetStatus(c, kind, &mut status_value),
                    (1, false) => fmi2GetRealStatus(c, kind, &mut real),
                    (2, false) => fmi2GetIntegerStatus(c, kind, &mut int),
                    (3, false) => fmi2GetBooleanStatus(c, kind, &mut int),
                    (4, false) => fmi2GetStringStatus(c, kind, &mut text),
                    (0, true) => fmi2GetStatus(c, kind, ptr::null_mut()),
                    (1, true) => fmi2GetRealStatus(c, kind, ptr::null_mut()),
                    (2, true) => fmi2GetIntegerStatus(c, kind, ptr::null_mut()),
                    (3, true) => fmi2GetBooleanStatus(c, kind, ptr::null_mut()),
                    _ => fmi2GetStringStatus(c, kind, ptr::null_mut()),
                }
            };
            if status == fmi2OK && function == 1 {
                assert_eq!(real.to_bits(), slot.predicted.time.to_bits(), "last successful time");
            }
            if status == fmi2OK && function == 3 {
                assert_eq!(int, fmi2False);
            }
            (names[function as usize], status, want)
        }
        _ => unreachable!(),
    }
}

/// Getting, setting and freeing FMU states, the own, another instance's
/// and a pointer to foreign memory.
fn fmu_state_call(
    call: Call,
    slot_index: usize,
    handles: &[(usize, fmi2FMUstate)],
    foreign: *mut c_void,
    op: &Op,
) -> Outcome {
    let Call { slot, c, state, .. } = call;
    match *op {
        Op::GetFMUstate { target, .. } => {
            let own: Vec<fmi2FMUstate> = slot.states.iter().map(|(h, _)| *h).collect();
            let others: Vec<fmi2FMUstate> = handles.iter().filter(|(i, _)| *i != slot_index).map(|(_, h)| *h).collect();
            let mut handle: fmi2FMUstate = match target {
                0..=3 => ptr::null_mut(),
                4 => pick(&own, 0).unwrap_or(ptr::null_mut()),
                5 => pick(&others, 0).unwrap_or(ptr::null_mut()),
                6 => foreign,
                _ => ptr::null_mut(), // with FMUstate itself NULL
            };
            let pointer_null = target == 7;
            let before = handle;
            let legal = handle.is_null() || own.contains(&handle);
            let want = if allowed("FMUstate", state) && !pointer_null && legal { fmi2OK } else { fmi2Error };
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let status = unsafe { fmi2GetFMUstate(c, if pointer_null { ptr::null_mut() } else { &mut handle }) };
            if status == fmi2OK {
                if before.is_null() {
                    FMU_STATES.fetch_add(1, Ordering::Relaxed);
                    slot.states.push((handle, slot.predicted.clone()));
                } else {
                    assert_eq!(handle, before);
                    slot.states.iter_mut().find(|(h, _)| *h == handle).unwrap().1 = slot.predicted.clone();
                }
            } else {
                assert_eq!(handle, before, "a refused fmi2GetFMUstate touched *FMUstate");
            }
            ("fmi2GetFMUstate", status, want)
        }
        Op::SetFMUstate { pick: which, .. } => {
            let candidates: Vec<fmi2FMUstate> =
                handles.iter().map(|(_, h)| *h).chain([ptr::null_mut(), foreign]).collect();
            let handle = pick(&candidates, which).unwrap();
            let own = slot.states.iter().find(|(h, _)| *h == handle).map(|(_, p)| p.clone());
            let want = if allowed("FMUstate", state) && own.is_some() { fmi2OK } else { fmi2Error };
            if let (Status::OK, Some(restored)) = (want, own) {
                slot.fmu.time = restored.time;
                slot.predicted = restored;
            }
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            ("fmi2SetFMUstate", unsafe { fmi2SetFMUstate(c, handle) }, want)
        }
        Op::FreeFMUstate { pick: which, .. } => {
            let candidates: Vec<fmi2FMUstate> =
                handles.iter().map(|(_, h)| *h).chain([ptr::null_mut(), foreign]).collect();
            let mut handle = pick(&candidates, which).unwrap();
            let own = slot.states.iter().position(|(h, _)| *h == handle);
            let want =
                if allowed("FMUstate", state) && (handle.is_null() || own.is_some()) { fmi2OK } else { fmi2Error };
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let status = unsafe { fmi2FreeFMUstate(c, &mut handle) };
            if status == fmi2OK {
                assert!(handle.is_null());
                if let Some(i) = own {
                    slot.states.swap_remove(i);
                }
            }
            ("fmi2FreeFMUstate", status, want)
        }
        _ => unreachable!(),
    }
}

/// Serializing FMU states and deserializing bytes, intact or damaged
/// (`serialized`: the bytes serialized so far, from any instance).
fn serialization_call(call: Call, serialized: &mut Vec<(&'static str, Predicted, Vec<u8>)>, op: &Op) -> Outcome {
    let Call { slot, c, spec, state } = call;
    let model = slot.model;
    match *op {
        Op::Serialize { pick: which, size, .. } => {
            let own: Vec<fmi2FMUstate> = slot.states.iter().map(|(h, _)| *h).collect();
            let Some(handle) = pick(&own, which) else {
                // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
                let status = unsafe { fmi2SerializeFMUstate(c, ptr::null_mut(), ptr::null_mut(), 0) };
                return ("fmi2SerializeFMUstate", status, fmi2Error);
            };
            let mut exact = 0usize;
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let size_status = unsafe { fmi2SerializedFMUstateSize(c, handle, &mut exact) };
            assert_eq!(size_status, if allowed("FMUstate", state) { fmi2OK } else { fmi2Error });
            let (given, null_buffer) = match size {
                0 => (exact, false),
                1 => (exact + 10, false),
                2 => (exact.saturating_sub(1), false),
                3 => (0, false),
                _ => (exact, true),
            };
            let want = if allowed("FMUstate", state) && given >= exact && exact > 0 && !null_buffer {
                fmi2OK
            } else {
                fmi2Error
            };
            let mut buffer = vec![0u8; exact + 10];
            let p = if null_buffer { ptr::null_mut() } else { buffer.as_mut_ptr() as *mut fmi2Byte };
            // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
            let status = unsafe { fmi2SerializeFMUstate(c, handle, p, given) };
            if status == fmi2OK {
                buffer.truncate(exact);
                let predicted = slot.states.iter().find(|(h, _)| *h == handle).unwrap().1.clone();
                serialized.push((model, predicted, buffer));
                if serialized.len() > 16 {
                    serialized.remove(0);
                }
            }
            ("fmi2SerializeFMUstate", status, want)
        }
        Op::Deserialize { pick: which, damage, reuse, .. } => {
            let own: Vec<fmi2FMUstate> = slot.states.iter().map(|(h, _)| *h).collect();
            let chosen = pick(&serialized.iter().map(|(m, p, b)| (*m, p, b)).collect::<Vec<_>>(), which)
                .map(|(m, p, b)| (m, p.clone(), b.clone()));
            let (source_model, source, mut bytes) = chosen.unwrap_or(("none", Predicted::fresh(spec), Vec::new()));
            match damage {
                1 if !bytes.is_empty() => bytes.truncate(bytes.len() - 1),
                2 if !bytes.is_empty() => {
                    let middle = bytes.len() / 2;
                    bytes[middle] ^= 0x01;
                }
                3 => bytes.clear(),
                _ => {}
            }
            let intact = matches!(damage, 0 | 4 | 5) && !bytes.is_empty();
            let mut handle = if reuse { pick(&own, which).unwrap_or(ptr::null_mut()) } else { ptr::null_mut() };
            let before = handle;
            let want = if allowed("FMUstate", state) && intact && source_model == model { fmi2OK } else { fmi2Error };
            let status =
                // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
                unsafe { fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut handle) };
            if status == fmi2OK {
                if before.is_null() {
                    FMU_STATES.fetch_add(1, Ordering::Relaxed);
                    slot.states.push((handle, source));
                } else {
                    assert_eq!(handle, before);
                    slot.states.iter_mut().find(|(h, _)| *h == handle).unwrap().1 = source;
                }
            } else {
                assert_eq!(handle, before, "a refused fmi2DeSerializeFMUstate touched *FMUstate");
            }
            ("fmi2DeSerializeFMUstate", status, want)
        }
        _ => unreachable!(),
    }
}

/// Calls refused in every state: the two functions no FMU provides,
/// fmi2CancelStep (no step is ever in progress), and a directional
/// derivative with a known that no model has (the valid ones are the
/// misuse matrix's and fmu-tests/test_directional_derivatives.py's).
fn not_provided_call(c: fmi2Component, function: u8) -> Outcome {
    let one = [0u32];
    let no_such_known = [u32::MAX];
    let order = [1];
    let mut out = [0.0];
    // SAFETY: each argument is valid for the call, or NULL or a pointer to live memory of the wrong kind, as the operation says; the exporter must detect those.
    let (name, status) = unsafe {
        match function {
            0 => (
                "fmi2GetDirectionalDerivative",
                fmi2GetDirectionalDerivative(
                    c,
                    one.as_ptr(),
                    1,
                    no_such_known.as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    out.as_mut_ptr(),
                ),
            ),
            1 => (
                "fmi2SetRealInputDerivatives",
                fmi2SetRealInputDerivatives(c, one.as_ptr(), 1, order.as_ptr(), [1.0].as_ptr()),
            ),
            2 => (
                "fmi2GetRealOutputDerivatives",
                fmi2GetRealOutputDerivatives(c, one.as_ptr(), 1, order.as_ptr(), out.as_mut_ptr()),
            ),
            _ => ("fmi2CancelStep", fmi2CancelStep(c)),
        }
    };
    (name, status, fmi2Error)
}

/// After every call: each instance is in the predicted state and holds
/// exactly the predicted FMU states.
fn check_world(world: &World, op: &Op) {
    for slot in world.slots.iter().flatten() {
        let instance = slot.fmu.view();
        assert_eq!(instance.state, slot.predicted.state, "{} after {op:?}", slot.model);
        assert_eq!(instance.live_fmu_states, slot.states.len(), "FMU states held by {} after {op:?}", slot.model);
    }
}

fn run_sequence(ops: &[Op]) {
    let before = live_allocations();
    {
        let mut world = World::new();
        for op in ops {
            run_op(&mut world, op);
        }
        // Read every input and parameter back once more, then free all.
        for slot in world.slots.iter().flatten() {
            if allowed("get", slot.predicted.state) {
                let spec = spec(slot.model);
                for v in spec.variables.iter().filter(|v| v.kind == Type::Real) {
                    if matches!(v.causality, Causality::Input | Causality::Parameter) {
                        let got = slot.fmu.get_reals(&[v.name])[0];
                        assert_eq!(
                            got.to_bits(),
                            slot.predicted.values[v.value_reference as usize].to_bits(),
                            "{}",
                            v.name
                        );
                    }
                }
            }
        }
        CALLS.fetch_add(world.calls, Ordering::Relaxed);
        for i in 0..SLOTS {
            world.free_slot(i);
        }
    }
    assert_eq!(live_allocations(), before, "the sequence leaked (blocks, bytes)");
    SEQUENCES.fetch_add(1, Ordering::Relaxed);
}

/// Allocates what is allocated once per process (by std, and each model's
/// GUID on its first fmi2Instantiate), so that the leak check leaves it out.
fn warm_up() {
    for model in 0..MODELS.len() {
        let mut world = World::new();
        run_op(&mut world, &Op::Instantiate { slot: 0, model, variant: 0 });
        world.free_slot(0);
    }
}

// ---------------------------------------------------------------------------
// The fuzz targets fmi2_cs_calls and fmi2_me_calls (fuzz/) run these
// sequences, decoded from the fuzzer's bytes, against this reference model.

/// One input of the fuzz target fmi2_cs_calls: the sequence its bytes
/// choose (tests/common/fuzzing.rs), checked call by call as above.
pub fn fuzz_co_simulation(bytes: &[u8]) {
    static WARM_UP: std::sync::Once = std::sync::Once::new();
    WARM_UP.call_once(warm_up);
    run_sequence(&fuzzing::decode_sequence(&op(), bytes, MAX_CALLS));
}

/// One input of the fuzz target fmi2_me_calls.
pub fn fuzz_model_exchange(bytes: &[u8]) {
    model_exchange::fuzz(bytes);
}

#[test]
fn the_fuzzers_kept_inputs_pass() {
    assert!(fuzzing::replay_kept_inputs("fmi2_cs_calls", fuzz_co_simulation) > 0);
    assert!(fuzzing::replay_kept_inputs("fmi2_me_calls", fuzz_model_exchange) > 0);
}

#[test]
fn the_fuzzers_seeds_decode_to_whole_sequences() {
    for bytes in fuzzing::seed_corpus("fmi2_cs_calls", 8, MAX_CALLS) {
        assert_eq!(fuzzing::decode_sequence(&op(), &bytes, MAX_CALLS).len(), MAX_CALLS);
    }
    // A model byte, then the calls.
    use common::model_exchange_ops::{MAX_ME_CALLS, Standard, me_op};
    for bytes in fuzzing::seed_corpus("fmi2_me_calls", 8, MAX_ME_CALLS + 1) {
        let calls = fuzzing::decode_sequence(&me_op(Standard::Fmi2), &bytes[1..], MAX_ME_CALLS);
        assert_eq!(calls.len(), MAX_ME_CALLS);
    }
}

#[test]
fn random_call_sequences_match_the_reference_model() {
    let cases: Option<u32> = std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok());
    let seed: Option<u64> = std::env::var("PROPTEST_RNG_SEED").ok().and_then(|s| s.parse().ok());
    let rng_seed = match (seed, cases) {
        (Some(seed), _) => RngSeed::Fixed(seed),
        (None, Some(_)) => RngSeed::Random,
        (None, None) => RngSeed::Fixed(DEFAULT_SEED),
    };
    let config =
        Config { cases: cases.unwrap_or(DEFAULT_CASES), rng_seed, failure_persistence: None, ..Config::default() };
    warm_up();
    SEQUENCES.store(0, Ordering::Relaxed);
    CALLS.store(0, Ordering::Relaxed);
    let started = std::time::Instant::now();
    let mut runner = TestRunner::new(config);
    let result = runner.run(&sequence(), |ops| {
        run_sequence(&ops);
        Ok(())
    });
    if let Err(failure) = result {
        panic!("{failure}");
    }
    let counts: BTreeMap<&str, u64> = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal"]
        .into_iter()
        .zip(STATUS_COUNTS.iter().map(|c| c.load(Ordering::Relaxed)))
        .collect();
    println!(
        "random call sequences: {} sequences, {} calls ({} instances, {} FMU states created, all freed), statuses {:?}, \
         every one predicted; 0 crashes, 0 leaks; {:.1} s",
        SEQUENCES.load(Ordering::Relaxed),
        CALLS.load(Ordering::Relaxed),
        INSTANCES.load(Ordering::Relaxed),
        FMU_STATES.load(Ordering::Relaxed),
        counts,
        started.elapsed().as_secs_f64()
    );
    assert_eq!(counts["fmi2Fatal"], 0);
}

// ---------------------------------------------------------------------------
// Model Exchange: random sequences on one ME instance of a random model,
// against the standard's ME state machine (FMI 2.0.4, 3.2.3) and the same
// error policy, with the continuous states, the time and the inputs
// predicted value for value.

mod model_exchange {
    use super::*;
    use common::model_exchange_ops::{self as ops, MeOp, Standard};
    use fmi_exporter::engine::state::Function;

    /// The ME table, written from the standard independently of state.rs:
    /// I instantiated, N initialization mode, V event mode, K continuous-time
    /// mode, T terminated.
    fn me_allowed(function: Function, state: InstanceState) -> bool {
        let letters = match function {
            Function::SetupExperiment | Function::EnterInitializationMode => "I",
            Function::ExitInitializationMode => "N",
            Function::Terminate | Function::EnterEventMode | Function::SetTime => "VK",
            Function::NewDiscreteStates | Function::EnterContinuousTimeMode => "V",
            Function::CompletedIntegratorStep | Function::SetContinuousStates => "K",
            Function::GetContinuousStates | Function::GetEventIndicators => "NVKT",
            Function::GetDerivatives => "VKT",
            Function::GetNominalsOfContinuousStates => "IVKT",
            Function::SetReal => "INVK",
            Function::DoStep => "",
            Function::Reset | Function::GetFMUstate | Function::SetFMUstate => "INVKT",
            other => panic!("no ME rule for {other:?}"),
        };
        let letter = match state {
            S::Instantiated => 'I',
            S::InitializationMode => 'N',
            S::EventMode => 'V',
            S::ContinuousTimeMode => 'K',
            S::Terminated => 'T',
            other => panic!("the ME model never predicts {other:?}"),
        };
        letters.contains(letter)
    }

    struct MeWorld {
        fmu: Fmu,
        model: &'static str,
        predicted: Predicted,
        saved: Vec<(fmi2FMUstate, Predicted)>,
    }

    fn run(world: &mut MeWorld, op: &MeOp) {
        let c = world.fmu.c;
        let state = world.predicted.state;
        let nx = world.fmu.spec.continuous_states().len();
        let log_start = world.fmu.log.len();
        let spec = world.fmu.spec;
        let ok = |allowed: bool| if allowed { fmi2OK } else { fmi2Error };
        // SAFETY: `c` is a live instance; each pointer below is valid for its call, or NULL where the operation says, which the exporter must detect.
        let (name, got, want) = unsafe {
            match *op {
                MeOp::Setup => {
                    let want = ok(me_allowed(Function::SetupExperiment, state));
                    ("fmi2SetupExperiment", fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), want)
                }
                MeOp::Enter => {
                    let want = ok(me_allowed(Function::EnterInitializationMode, state));
                    if want == fmi2OK {
                        world.predicted.state = S::InitializationMode;
                    }
                    ("fmi2EnterInitializationMode", fmi2EnterInitializationMode(c), want)
                }
                MeOp::Exit | MeOp::Advance if state == S::InitializationMode => {
                    let valid = consistent(world.model, &world.predicted.values);
                    let want = ok(valid);
                    if valid {
                        world.predicted.state = S::EventMode;
                        start_state_outputs(spec, &mut world.predicted.values);
                    }
                    ("fmi2ExitInitializationMode", fmi2ExitInitializationMode(c), want)
                }
                MeOp::Exit => ("fmi2ExitInitializationMode", fmi2ExitInitializationMode(c), fmi2Error),
                MeOp::Advance => match state {
                    S::Instantiated => {
                        world.predicted.state = S::InitializationMode;
                        ("fmi2EnterInitializationMode", fmi2EnterInitializationMode(c), fmi2OK)
                    }
                    S::EventMode => {
                        world.predicted.state = S::ContinuousTimeMode;
                        let mut info = std::mem::zeroed::<fmi2EventInfo>();
                        assert_eq!(fmi2NewDiscreteStates(c, &mut info), fmi2OK);
                        ("fmi2EnterContinuousTimeMode", fmi2EnterContinuousTimeMode(c), fmi2OK)
                    }
                    S::ContinuousTimeMode => {
                        let t = world.predicted.time + 1e-3;
                        world.predicted.time = t;
                        ("fmi2SetTime", fmi2SetTime(c, t), fmi2OK)
                    }
                    _ => {
                        world.predicted = Predicted::fresh(spec);
                        ("fmi2Reset", fmi2Reset(c), fmi2OK)
                    }
                },
                MeOp::EnterEventMode => {
                    let want = ok(me_allowed(Function::EnterEventMode, state));
                    if want == fmi2OK {
                        world.predicted.state = S::EventMode;
                    }
                    ("fmi2EnterEventMode", fmi2EnterEventMode(c), want)
                }
                MeOp::DiscreteStates { null } => {
                    let null = null.is_some();
                    let want = ok(me_allowed(Function::NewDiscreteStates, state) && !null);
                    let mut info = std::mem::zeroed::<fmi2EventInfo>();
                    let p = if null { ptr::null_mut() } else { &mut info as *mut fmi2EventInfo };
                    ("fmi2NewDiscreteStates", fmi2NewDiscreteStates(c, p), want)
                }
                MeOp::EnterContinuousTimeMode => {
                    let want = ok(me_allowed(Function::EnterContinuousTimeMode, state));
                    if want == fmi2OK {
                        world.predicted.state = S::ContinuousTimeMode;
                    }
                    ("fmi2EnterContinuousTimeMode", fmi2EnterContinuousTimeMode(c), want)
                }
                MeOp::CompletedIntegratorStep { null } => {
                    let null = null.is_some();
                    let want = ok(me_allowed(Function::CompletedIntegratorStep, state) && !null);
                    let (mut event, mut terminate) = (7, 7);
                    let p = if null { ptr::null_mut() } else { &mut event as *mut fmi2Boolean };
                    let status = fmi2CompletedIntegratorStep(c, fmi2True, p, &mut terminate);
                    if status == fmi2OK {
                        assert_eq!((event, terminate), (fmi2False, fmi2False));
                    }
                    ("fmi2CompletedIntegratorStep", status, want)
                }
                MeOp::SetTime { pick } => {
                    let t = ME_TIMES[pick as usize % ME_TIMES.len()];
                    let want = ok(me_allowed(Function::SetTime, state) && t.is_finite());
                    if want == fmi2OK {
                        world.predicted.time = t;
                    }
                    ("fmi2SetTime", fmi2SetTime(c, t), want)
                }
                MeOp::SetStates { ref values, null } => {
                    let x: Vec<f64> =
                        values.iter().map(|&v| ME_STATE_VALUES[v as usize % ME_STATE_VALUES.len()]).collect();
                    let valid = me_allowed(Function::SetContinuousStates, state)
                        && x.len() == nx
                        && !(null && nx > 0)
                        && x.iter().all(|v| v.is_finite());
                    if valid {
                        for (&(s, _), &v) in spec.continuous_states().iter().zip(&x) {
                            world.predicted.values[s as usize] = v;
                        }
                    }
                    let p = if null { ptr::null() } else { x.as_ptr() };
                    ("fmi2SetContinuousStates", fmi2SetContinuousStates(c, p, x.len()), ok(valid))
                }
                MeOp::GetStates { function, n, null } => {
                    let n = n as usize;
                    let (name, f, which): (_, unsafe extern "C" fn(fmi2Component, *mut f64, usize) -> fmi2Status, _) =
                        match function {
                            0 => ("fmi2GetContinuousStates", fmi2GetContinuousStates, Function::GetContinuousStates),
                            1 => ("fmi2GetDerivatives", fmi2GetDerivatives, Function::GetDerivatives),
                            _ => (
                                "fmi2GetNominalsOfContinuousStates",
                                fmi2GetNominalsOfContinuousStates,
                                Function::GetNominalsOfContinuousStates,
                            ),
                        };
                    let overflow =
                        which == Function::GetDerivatives && continuous_derivatives_overflow(spec, &world.predicted);
                    let valid = me_allowed(which, state) && n == nx && !(null && n > 0) && !overflow;
                    let mut out = vec![-7.0; n.max(1)];
                    let p = if null { ptr::null_mut() } else { out.as_mut_ptr() };
                    let status = f(c, p, n);
                    if status == fmi2OK && which == Function::GetContinuousStates {
                        let predicted = predicted_continuous_states(spec, &world.predicted);
                        assert!(
                            out[..n].iter().zip(&predicted).all(|(a, b)| a.to_bits() == b.to_bits()),
                            "{:?} vs {predicted:?}",
                            &out[..n]
                        );
                    }
                    if status != fmi2OK {
                        assert!(out.iter().all(|v| *v == -7.0), "a refused getter wrote");
                    }
                    (name, status, ok(valid))
                }
                MeOp::EventIndicators { n } => {
                    let want = ok(me_allowed(Function::GetEventIndicators, state) && n == 0);
                    let mut out = [0.0; 2];
                    ("fmi2GetEventIndicators", fmi2GetEventIndicators(c, out.as_mut_ptr(), n as usize), want)
                }
                MeOp::SetInput { pick } => {
                    let Some(&v) = pick_from(&inputs(spec), pick) else { return };
                    let value = [0.5, -2.0, f64::NAN][pick as usize % 3];
                    let valid = me_allowed(Function::SetReal, state) && value.is_finite();
                    if valid {
                        world.predicted.values[v.value_reference as usize] = value;
                    }
                    ("fmi2SetReal", fmi2SetReal(c, &v.value_reference, 1, &value), ok(valid))
                }
                MeOp::SetTunable { pick } => {
                    let Some(&v) = pick_from(&tunable_reals(spec), pick) else { return };
                    let value = v.start.unwrap_or(0.0);
                    let valid = me_tunable_set_valid(world.model, &world.predicted);
                    if valid {
                        world.predicted.values[v.value_reference as usize] = value;
                    }
                    ("fmi2SetReal", fmi2SetReal(c, &v.value_reference, 1, &value), ok(valid))
                }
                MeOp::DoStep => ("fmi2DoStep", fmi2DoStep(c, world.predicted.time, 1e-3, fmi2True), fmi2Error),
                MeOp::Terminate => {
                    let want = ok(me_allowed(Function::Terminate, state));
                    if want == fmi2OK {
                        world.predicted.state = S::Terminated;
                    }
                    ("fmi2Terminate", fmi2Terminate(c), want)
                }
                MeOp::Reset => {
                    world.predicted = Predicted::fresh(spec);
                    ("fmi2Reset", fmi2Reset(c), fmi2OK)
                }
                MeOp::SaveState => {
                    let mut handle = ptr::null_mut();
                    let status = fmi2GetFMUstate(c, &mut handle);
                    if status == fmi2OK {
                        world.saved.push((handle, world.predicted.clone()));
                    }
                    ("fmi2GetFMUstate", status, fmi2OK)
                }
                MeOp::RestoreState { pick } => {
                    let Some((handle, predicted)) = pick_from(&world.saved, pick).cloned() else { return };
                    world.predicted = predicted;
                    ("fmi2SetFMUstate", fmi2SetFMUstate(c, handle), fmi2OK)
                }
            }
        };
        assert_eq!(got, want, "{name} in {state:?}: got {got:?}, predicted {want:?} for {op:?}");
        let since = world.fmu.log.since(log_start);
        if want == fmi2Error {
            assert!(
                since.iter().any(|r| r.category == "logStatusError" && r.message.starts_with(name)),
                "{name} refused without saying why: {since:?}"
            );
        } else {
            assert!(since.iter().all(|r| r.category != "logStatusError"), "{name}: fmi2OK but {since:?}");
        }
        // SAFETY: `c` is a live instance the exporter made.
        let instance = unsafe { fmi_exporter::testing::inspect(c) }.expect("a live instance");
        assert_eq!(instance.state, world.predicted.state, "{} after {op:?}", world.model);
        // Inputs and parameters hold exactly the predicted values.
        if !matches!(world.predicted.state, S::Instantiated) {
            for v in spec.variables.iter().filter(|v| matches!(v.causality, Causality::Input | Causality::Parameter)) {
                if v.kind == Type::Real {
                    let got = world.fmu.get_reals(&[v.name])[0];
                    assert_eq!(
                        got.to_bits(),
                        world.predicted.values[v.value_reference as usize].to_bits(),
                        "{}",
                        v.name
                    );
                }
            }
        }
    }

    fn run_me_sequence(model: usize, ops: &[MeOp]) {
        let before = live_allocations();
        {
            let model = MODELS[model];
            let fmu = Fmu::new_model_exchange(model);
            // Every refusal must be logged: logging on for errors.
            let mut world = MeWorld { predicted: Predicted::fresh(fmu.spec), fmu, model, saved: Vec::new() };
            for op in ops {
                run(&mut world, op);
            }
            for (mut handle, _) in world.saved.drain(..) {
                // SAFETY: an FMU state of this live instance, freed once.
                assert_eq!(unsafe { fmi2FreeFMUstate(world.fmu.c, &mut handle) }, fmi2OK);
            }
        }
        assert_eq!(live_allocations(), before, "the ME sequence leaked (blocks, bytes)");
    }

    /// Works out the GUIDs (once per process) before the leak check counts.
    fn warm_up() {
        ops::warm_up(Fmu::new_model_exchange);
    }

    /// One input of the fuzz target fmi2_me_calls.
    pub(super) fn fuzz(bytes: &[u8]) {
        static WARM_UP: std::sync::Once = std::sync::Once::new();
        WARM_UP.call_once(warm_up);
        ops::fuzz_input(Standard::Fmi2, bytes, run_me_sequence);
    }

    #[test]
    fn random_model_exchange_sequences_match_the_reference_model() {
        warm_up();
        ops::run_sequences(Standard::Fmi2, DEFAULT_SEED, run_me_sequence);
    }
}
