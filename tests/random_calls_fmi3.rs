//! Random FMI 3.0 call sequences: proptest drives the exported `fmi3*`
//! functions (co-simulation) through random sequences of calls with random
//! arguments, good and bad, on an instance of a random model, and checks
//! every status against FMI 3.0's state machine (the table in `allowed`,
//! from the standard's co-simulation state machine) and the reference model
//! the FMI 2.0 sequences use (tests/common/reference_model.rs: which values
//! the declarations accept, what may be set when, when the plant's step
//! fails).
//!
//! After every call: the status is the predicted one, the state is, a
//! refusal logged why naming the fmi3 function, inputs and parameters read
//! back as predicted (a refused call changed nothing, a restored FMU state
//! restored them), `time` reads as the predicted time, the instance holds the
//! FMU states predicted. After every sequence the thread's live heap blocks
//! and bytes are what they were before it.
//!
//! A second test (module `model_exchange`) does the same for Model
//! Exchange: one ME instance of a random model per sequence, FMI 3.0's ME
//! state table (`me_allowed`), the continuous states, the time, the inputs
//! and the parameters predicted value for value.
//!
//! CI runs 1,000 co-simulation and 500 Model Exchange sequences of up to 200
//! calls with a fixed seed. A longer run:
//!     PROPTEST_CASES=20000 cargo test --release --test random_calls_fmi3 -- --nocapture

mod common;

use common::reference_model::*;
use common::{HUGE_TORQUE, MODELS, fuzzing};
use fmi_exporter::engine::state::InstanceState;
use fmi_exporter::fmi2::types::*;
use fmi_exporter::fmi3::api::*;
use fmi_exporter::fmi3::types::*;
use fmi_exporter::{Causality, ModelSpec, Type};
use fmi2_host::fmi3::{instantiation_token, record_message3};
use fmi2_host::{CountingAllocator, Log, live_allocations};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::ptr;
use std::sync::atomic::{AtomicU64, Ordering};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

// The models of this crate, which the instantiations serve in the test binary.
use flexjoint_fmu as _;

use InstanceState as S;

const DEFAULT_CASES: u32 = 1000;
const DEFAULT_SEED: u64 = 0x464d_4933_7365_6564;
const MAX_CALLS: usize = 200;

#[derive(Clone, Debug)]
enum Op {
    Instantiate {
        model: usize,
        variant: u8,
    },
    FreeInstance,
    SetDebugLogging {
        on: bool,
    },
    EnterInitializationMode {
        start: u8,
    },
    ExitInitializationMode,
    Terminate,
    Reset,
    /// vars: indices into the variables, `time` (n) and an unknown one (n+1).
    GetFloat64 {
        vars: Vec<u16>,
        flaw: u8,
    },
    SetFloat64 {
        items: Vec<(u16, u8)>,
        flaw: u8,
    },
    DoStep {
        h: u8,
        point: u8,
        null_output: u8,
    },
    GetFMUState,
    SetFMUState {
        pick: u8,
    },
    FreeFMUState {
        pick: u8,
    },
    /// Serialize one of the instance's FMU states, deserialize it (damaged
    /// or not) and restore it.
    RoundTrip {
        pick: u8,
        damage: u8,
    },
    NotProvided {
        function: u8,
    },
    /// The host's ordinary next call, so that sequences reach every state.
    Advance {
        model: usize,
        h: u8,
    },
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        2 => (0..MODELS.len(), 0..10u8).prop_map(|(model, variant)| Op::Instantiate { model, variant }),
        1 => Just(Op::FreeInstance),
        1 => any::<bool>().prop_map(|on| Op::SetDebugLogging { on }),
        3 => (0..4u8).prop_map(|start| Op::EnterInitializationMode { start }),
        3 => Just(Op::ExitInitializationMode),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        4 => (prop::collection::vec(0..60u16, 0..4), 0..8u8).prop_map(|(vars, flaw)| Op::GetFloat64 { vars, flaw }),
        8 => (prop::collection::vec((0..60u16, any::<u8>()), 0..4), 0..8u8)
            .prop_map(|(items, flaw)| Op::SetFloat64 { items, flaw }),
        8 => (0..12u8, 0..6u8, 0..10u8).prop_map(|(h, point, null_output)| Op::DoStep { h, point, null_output }),
        2 => Just(Op::GetFMUState),
        2 => any::<u8>().prop_map(|pick| Op::SetFMUState { pick }),
        1 => any::<u8>().prop_map(|pick| Op::FreeFMUState { pick }),
        2 => (any::<u8>(), 0..4u8).prop_map(|(pick, damage)| Op::RoundTrip { pick, damage }),
        1 => (0..8u8).prop_map(|function| Op::NotProvided { function }),
        16 => (0..MODELS.len(), 0..6u8).prop_map(|(model, h)| Op::Advance { model, h }),
    ]
}

/// FMI 3.0 co-simulation (no event mode): where each function is allowed.
/// A discarded step leaves the instance in Step Mode (C). F is FMI 2.0's
/// step failed, which an FMI 3.0 instance enters only after a step the
/// model completed with results that are not finite (fmi3Error; no model
/// here does that, so no sequence reaches it): the getters, fmi3Terminate,
/// fmi3Reset and the FMU state functions.
fn allowed(function: &str, state: InstanceState) -> bool {
    let letters = match function {
        "fmi3SetDebugLogging" | "fmi3Reset" | "FMUState" => "INCFT",
        "fmi3EnterInitializationMode" => "I",
        "fmi3ExitInitializationMode" => "N",
        "fmi3Terminate" => "CF",
        "get" => "NCFT",
        "set" => "INC",
        "fmi3DoStep" => "C",
        other => panic!("no state rule for {other}"),
    };
    let letter = state_letter(state);
    letters.contains(letter)
}

struct Slot {
    c: fmi3Instance,
    log: Box<Log>,
    model: &'static str,
    spec: &'static ModelSpec,
    predicted: Predicted,
    states: Vec<(fmi3FMUState, Predicted)>,
}

impl Drop for Slot {
    fn drop(&mut self) {
        // SAFETY: `c` is live and freed once, here (with its FMU states).
        unsafe { fmi3FreeInstance(self.c) };
    }
}

static SEQUENCES: AtomicU64 = AtomicU64::new(0);
static CALLS: AtomicU64 = AtomicU64::new(0);
static STATUS_COUNTS: [AtomicU64; 5] = [const { AtomicU64::new(0) }; 5];

fn pick<T: Copy>(items: &[T], index: u8) -> Option<T> {
    (!items.is_empty()).then(|| items[index as usize % items.len()])
}

fn instantiate(model: &'static str, variant: u8) -> Option<Slot> {
    let spec = fmi2_host::spec(model);
    let log = Box::<Log>::default();
    let environment = &*log as *const Log as fmi3InstanceEnvironment;
    let token = match variant {
        7 => std::ffi::CString::new("{not a token}").unwrap(),
        _ => instantiation_token(spec),
    };
    let logger = if variant == 8 { None } else { Some(record_message3 as _) };
    // SAFETY: every pointer is valid for the call or NULL as the variant says.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"instance".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            variant == 1,
            variant == 9,
            variant == 2,
            ptr::null(),
            0,
            environment,
            logger,
            None,
        )
    };
    let succeeds = !matches!(variant, 7..=9);
    assert_eq!(!c.is_null(), succeeds, "fmi3InstantiateCoSimulation variant {variant}: {:?}", log.all());
    succeeds.then(|| Slot { c, log, model, spec, predicted: Predicted::fresh(spec), states: Vec::new() })
}

fn run_op(slot: &mut Option<Slot>, op: &Op) {
    CALLS.fetch_add(1, Ordering::Relaxed);
    match *op {
        Op::Instantiate { model, variant } => {
            *slot = None;
            *slot = instantiate(MODELS[model], variant);
            return;
        }
        Op::FreeInstance => {
            if slot.is_none() {
                // SAFETY: NULL is ignored.
                unsafe { fmi3FreeInstance(ptr::null_mut()) };
            }
            *slot = None;
            return;
        }
        Op::Advance { model, h } => {
            let next = match slot.as_ref().map(|s| s.predicted.state) {
                None => Op::Instantiate { model, variant: 0 },
                Some(S::Instantiated) => Op::EnterInitializationMode { start: 0 },
                Some(S::InitializationMode) => Op::ExitInitializationMode,
                Some(S::StepComplete) => Op::DoStep { h: [0, 1, 3, 4, 11, 10][h as usize], point: 0, null_output: 9 },
                Some(_) => Op::Reset,
            };
            return run_op(slot, &next);
        }
        _ => {}
    }
    let Some(s) = slot.as_mut() else {
        // No instance: the call goes to NULL.
        // SAFETY: NULL is refused.
        assert_eq!(unsafe { fmi3Terminate(ptr::null_mut()) }, fmi2Error);
        return;
    };
    let (c, spec, model, state) = (s.c, s.spec, s.model, s.predicted.state);
    let log_start = s.log.len();
    let n = spec.variables.len() as u16;
    let time_vr = n as u32;
    let (function, status, want): (&str, fmi2Status, fmi2Status) = match *op {
        Op::SetDebugLogging { on } => {
            // SAFETY: no categories.
            ("fmi3SetDebugLogging", unsafe { fmi3SetDebugLogging(c, on, 0, ptr::null()) }, fmi2OK)
        }
        Op::EnterInitializationMode { start } => {
            let t = [0.0, 1.5, f64::NAN, f64::NEG_INFINITY][start as usize];
            let mut want = fmi2Error;
            if allowed("fmi3EnterInitializationMode", state) && t.is_finite() {
                want = fmi2OK;
                s.predicted.time = t;
                s.predicted.state = S::InitializationMode;
            }
            // SAFETY: scalar arguments only.
            let status = unsafe { fmi3EnterInitializationMode(c, false, 0.0, t, false, 0.0) };
            ("fmi3EnterInitializationMode", status, want)
        }
        Op::ExitInitializationMode => {
            let want = if allowed("fmi3ExitInitializationMode", state) && consistent(model, &s.predicted.values) {
                s.predicted.state = S::StepComplete;
                start_state_outputs(spec, &mut s.predicted.values);
                fmi2OK
            } else {
                fmi2Error
            };
            // SAFETY: `c` is live.
            ("fmi3ExitInitializationMode", unsafe { fmi3ExitInitializationMode(c) }, want)
        }
        Op::Terminate => {
            let want = if allowed("fmi3Terminate", state) { fmi2OK } else { fmi2Error };
            if want == fmi2OK {
                s.predicted.state = S::Terminated;
            }
            // SAFETY: `c` is live.
            ("fmi3Terminate", unsafe { fmi3Terminate(c) }, want)
        }
        Op::Reset => {
            let states = std::mem::take(&mut s.states);
            s.predicted = Predicted::fresh(spec);
            s.states = states; // FMU states survive a reset
            // SAFETY: `c` is live.
            ("fmi3Reset", unsafe { fmi3Reset(c) }, fmi2OK)
        }
        Op::GetFloat64 { ref vars, flaw } => {
            let vrs: Vec<u32> =
                vars.iter().map(|v| [(v % (n + 2)) as u32, 9999][(v % (n + 2) == n + 1) as usize]).collect();
            let nvr = vrs.len();
            // flaw: 1 vr NULL, 2 values NULL, 3 nValues = nvr + 1.
            let (vr_null, out_null, n_values) = match flaw {
                1 if nvr > 0 => (true, false, nvr),
                2 if nvr > 0 => (false, true, nvr),
                3 => (false, false, nvr + 1),
                _ => (false, false, nvr),
            };
            let known = |vr: u32| vr == time_vr || spec.variable(vr).is_some_and(|v| v.kind == Type::Real);
            let want = if n_values == nvr
                && allowed("get", state)
                && !vr_null
                && !out_null
                && vrs.iter().all(|vr| known(*vr))
                && !vrs.iter().any(|&vr| vr != time_vr && plant_derivative_overflows(spec, &s.predicted, vr))
            {
                fmi2OK
            } else {
                fmi2Error
            };
            let mut out = vec![-7.0; n_values.max(1)];
            let vr_ptr = if vr_null { ptr::null() } else { vrs.as_ptr() };
            let p = if out_null { ptr::null_mut() } else { out.as_mut_ptr() };
            // SAFETY: the arrays hold what is passed, or are NULL as the flaw says.
            let status = unsafe { fmi3GetFloat64(c, vr_ptr, nvr, p, n_values) };
            if status == fmi2OK {
                for (vr, got) in vrs.iter().zip(&out) {
                    if *vr == time_vr {
                        assert_eq!(got.to_bits(), s.predicted.time.to_bits(), "time of {model} after {op:?}");
                    } else if matches!(spec.variables[*vr as usize].causality, Causality::Input | Causality::Parameter)
                    {
                        assert_eq!(got.to_bits(), s.predicted.values[*vr as usize].to_bits(), "vr {vr} of {model}");
                    }
                }
            } else {
                assert!(out.iter().all(|v| *v == -7.0), "a refused fmi3GetFloat64 wrote {out:?}");
            }
            ("fmi3GetFloat64", status, want)
        }
        Op::SetFloat64 { ref items, flaw } => {
            let mut vrs = Vec::new();
            let mut values = Vec::new();
            for &(var, value) in items {
                let index = var % (n + 2);
                if index >= n {
                    vrs.push(if index == n { time_vr } else { 9999 });
                    values.push(0.5);
                } else {
                    let v = &spec.variables[index as usize];
                    vrs.push(index as u32);
                    let pool = value_pool(model, v);
                    values.push(pool[value as usize % pool.len()]);
                }
            }
            let nvr = vrs.len();
            let (vr_null, in_null, n_values) = match flaw {
                1 if nvr > 0 => (true, false, nvr),
                2 if nvr > 0 => (false, true, nvr),
                3 => (false, false, nvr + 1),
                _ => (false, false, nvr),
            };
            values.resize(n_values.max(1), 0.5);
            let mut want = fmi2Error;
            if n_values == nvr
                && allowed("set", state)
                && !vr_null
                && !in_null
                && let Some(next) = predict_set(spec, &s.predicted, &vrs, &values, Some(Type::Real))
            {
                want = fmi2OK;
                s.predicted.values = next;
            }
            let vr_ptr = if vr_null { ptr::null() } else { vrs.as_ptr() };
            let p = if in_null { ptr::null() } else { values.as_ptr() };
            // SAFETY: the arrays hold what is passed, or are NULL as the flaw says.
            ("fmi3SetFloat64", unsafe { fmi3SetFloat64(c, vr_ptr, nvr, p, n_values) }, want)
        }
        Op::DoStep { h, point, null_output } => {
            let h = STEP_SIZES[h as usize];
            let t = s.predicted.time;
            let (cp, on_time) = communication_point(t, point);
            let null_output = (null_output < 4).then_some(null_output);
            let mut want = fmi2Error;
            if null_output.is_none() && allowed("fmi3DoStep", state) && on_time {
                want = predict_step(model, &mut s.predicted, cp, h, S::StepComplete);
            }
            let (mut event, mut terminate, mut early, mut last) = (true, true, true, -1.0f64);
            let mut outputs = [
                &mut event as *mut bool,
                &mut terminate as *mut bool,
                &mut early as *mut bool,
                &mut last as *mut f64 as *mut bool,
            ];
            if let Some(i) = null_output {
                outputs[i as usize] = ptr::null_mut();
            }
            let [e, te, er, l] = outputs;
            // SAFETY: each output is a live local or NULL as the operation says.
            let status = unsafe { fmi3DoStep(c, cp, h, true, e, te, er, l as *mut f64) };
            if status == fmi2OK {
                assert!(!event && !terminate && !early);
                assert_eq!(last.to_bits(), s.predicted.time.to_bits(), "lastSuccessfulTime");
            }
            ("fmi3DoStep", status, want)
        }
        Op::GetFMUState => {
            let mut handle: fmi3FMUState = ptr::null_mut();
            // SAFETY: a live local for the handle.
            let status = unsafe { fmi3GetFMUState(c, &mut handle) };
            if status == fmi2OK {
                s.states.push((handle, s.predicted.clone()));
            }
            ("fmi3GetFMUState", status, fmi2OK)
        }
        Op::SetFMUState { pick: which } => {
            let candidates: Vec<fmi3FMUState> = s.states.iter().map(|(h, _)| *h).chain([ptr::null_mut()]).collect();
            let handle = pick(&candidates, which).unwrap();
            let own = s.states.iter().find(|(h, _)| *h == handle).map(|(_, p)| p.clone());
            let want = if own.is_some() { fmi2OK } else { fmi2Error };
            if let Some(restored) = own {
                s.predicted = restored;
            }
            // SAFETY: the instance's own state, or NULL.
            ("fmi3SetFMUState", unsafe { fmi3SetFMUState(c, handle) }, want)
        }
        Op::FreeFMUState { pick: which } => {
            let candidates: Vec<fmi3FMUState> = s.states.iter().map(|(h, _)| *h).chain([ptr::null_mut()]).collect();
            let mut handle = pick(&candidates, which).unwrap();
            if let Some(i) = s.states.iter().position(|(h, _)| *h == handle) {
                s.states.swap_remove(i);
            }
            // SAFETY: the instance's own state, or NULL (ignored).
            let status = unsafe { fmi3FreeFMUState(c, &mut handle) };
            assert!(handle.is_null());
            ("fmi3FreeFMUState", status, fmi2OK)
        }
        Op::RoundTrip { pick: which, damage } => {
            let own: Vec<(fmi3FMUState, Predicted)> = s.states.clone();
            let Some((handle, saved)) = (!own.is_empty()).then(|| own[which as usize % own.len()].clone()) else {
                let mut size = 0;
                // SAFETY: NULL state, refused.
                let status = unsafe { fmi3SerializedFMUStateSize(c, ptr::null_mut(), &mut size) };
                return check(s, "fmi3SerializedFMUStateSize", status, fmi2Error, log_start, op);
            };
            let mut size = 0usize;
            // SAFETY: the instance's own state; a live local.
            assert_eq!(unsafe { fmi3SerializedFMUStateSize(c, handle, &mut size) }, fmi2OK);
            let mut bytes = vec![0u8; size];
            // SAFETY: `bytes` holds `size` bytes.
            assert_eq!(unsafe { fmi3SerializeFMUState(c, handle, bytes.as_mut_ptr(), size) }, fmi2OK);
            match damage {
                1 => bytes[0] ^= 1,
                2 => bytes.truncate(size / 2),
                _ => {}
            }
            let mut restored: fmi3FMUState = ptr::null_mut();
            // SAFETY: `bytes` as long as passed; a live local.
            let status = unsafe { fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut restored) };
            let want = if matches!(damage, 1 | 2) { fmi2Error } else { fmi2OK };
            if status == fmi2OK {
                s.states.push((restored, saved));
            } else {
                assert!(restored.is_null());
            }
            ("fmi3DeserializeFMUState", status, want)
        }
        Op::NotProvided { function } => {
            let mut size = 0usize;
            // SAFETY: each refused whatever its arguments; live locals or NULL.
            let (name, status) = unsafe {
                match function {
                    0 => ("fmi3EnterConfigurationMode", fmi3EnterConfigurationMode(c)),
                    1 => ("fmi3GetClock", fmi3GetClock(c, [0].as_ptr(), 1, ptr::null_mut())),
                    2 => ("fmi3EnterStepMode", fmi3EnterStepMode(c)),
                    3 => (
                        "fmi3GetOutputDerivatives",
                        fmi3GetOutputDerivatives(c, [0].as_ptr(), 1, [1].as_ptr(), [0.0].as_mut_ptr(), 1),
                    ),
                    4 => ("fmi3EvaluateDiscreteStates", fmi3EvaluateDiscreteStates(c)),
                    5 => ("fmi3GetNumberOfVariableDependencies", fmi3GetNumberOfVariableDependencies(c, 0, &mut size)),
                    6 => ("fmi3GetFloat32", fmi3GetFloat32(c, [0].as_ptr(), 1, [0.0f32].as_mut_ptr(), 1)),
                    _ => ("fmi3ActivateModelPartition", fmi3ActivateModelPartition(c, 0, 0.0)),
                }
            };
            (name, status, fmi2Error)
        }
        _ => unreachable!(),
    };
    check(s, function, status, want, log_start, op);
}

/// The status as predicted, a refusal explained, and the instance's state
/// and FMU states as predicted (white-box: the FMI 2.0 instance under it).
fn check(s: &Slot, function: &str, got: fmi2Status, want: fmi2Status, log_start: usize, op: &Op) {
    STATUS_COUNTS[got as usize].fetch_add(1, Ordering::Relaxed);
    assert_eq!(got, want, "{function}: got {got:?}, predicted {want:?} for {op:?}: {:?}", s.log.since(log_start));
    let since = s.log.since(log_start);
    if want == fmi2Error {
        assert!(
            since.iter().any(|r| r.category == "logStatusError" && r.message.starts_with(&format!("{function}: "))),
            "{function} refused without saying why: {since:?}"
        );
    }
    if want == fmi2OK {
        assert!(since.iter().all(|r| r.category != "logStatusError"), "{function}: fmi3OK but {since:?}");
    }
    assert!(since.iter().all(|r| !r.message.contains("fmi2")), "an FMI 2.0 name in {since:?}");
    // SAFETY: `c` is a live instance an instantiation returned.
    let instance = unsafe { fmi_exporter::testing::inspect(s.c) }.expect("a live instance");
    assert_eq!(instance.state, s.predicted.state, "{} after {op:?}", s.model);
    assert_eq!(instance.live_fmu_states, s.states.len(), "FMU states of {} after {op:?}", s.model);
}

fn run_sequence(ops: &[Op]) {
    let before = live_allocations();
    {
        let mut slot = None;
        for op in ops {
            run_op(&mut slot, op);
        }
    }
    assert_eq!(live_allocations(), before, "the sequence leaked (blocks, bytes)");
    SEQUENCES.fetch_add(1, Ordering::Relaxed);
}

/// Allocates what is allocated once per process (by std, and each model's
/// token on its first instantiation), so that the leak check leaves it out.
fn warm_up() {
    for model in MODELS {
        drop(instantiate(model, 0));
    }
}

fn sequence() -> impl Strategy<Value = Vec<Op>> {
    prop::collection::vec(op(), 1..MAX_CALLS)
}

// ---------------------------------------------------------------------------
// The fuzz targets fmi3_cs_calls and fmi3_me_calls (fuzz/) run these
// sequences, decoded from the fuzzer's bytes, against this reference model.

/// One input of the fuzz target fmi3_cs_calls: the sequence its bytes
/// choose (tests/common/fuzzing.rs), checked call by call as above.
pub fn fuzz_co_simulation(bytes: &[u8]) {
    static WARM_UP: std::sync::Once = std::sync::Once::new();
    WARM_UP.call_once(warm_up);
    run_sequence(&fuzzing::decode_sequence(&op(), bytes, MAX_CALLS));
}

/// One input of the fuzz target fmi3_me_calls.
pub fn fuzz_model_exchange(bytes: &[u8]) {
    model_exchange::fuzz(bytes);
}

#[test]
fn the_fuzzers_kept_inputs_pass() {
    assert!(fuzzing::replay_kept_inputs("fmi3_cs_calls", fuzz_co_simulation) > 0);
    assert!(fuzzing::replay_kept_inputs("fmi3_me_calls", fuzz_model_exchange) > 0);
}

#[test]
fn the_fuzzers_seeds_decode_to_whole_sequences() {
    for bytes in fuzzing::seed_corpus("fmi3_cs_calls", 8, MAX_CALLS) {
        assert_eq!(fuzzing::decode_sequence(&op(), &bytes, MAX_CALLS).len(), MAX_CALLS);
    }
    // A model byte, then the calls.
    use common::model_exchange_ops::{MAX_ME_CALLS, Standard, me_op};
    for bytes in fuzzing::seed_corpus("fmi3_me_calls", 8, MAX_ME_CALLS + 1) {
        let calls = fuzzing::decode_sequence(&me_op(Standard::Fmi3), &bytes[1..], MAX_ME_CALLS);
        assert_eq!(calls.len(), MAX_ME_CALLS);
    }
}

#[test]
fn random_fmi3_call_sequences_match_the_reference_model() {
    warm_up();
    let _ = HUGE_TORQUE;
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok());
    let mut config = Config { cases: cases.unwrap_or(DEFAULT_CASES), failure_persistence: None, ..Config::default() };
    if cases.is_none() {
        config.rng_seed = RngSeed::Fixed(DEFAULT_SEED);
    }
    let mut runner = TestRunner::new(config);
    let result = runner.run(&sequence(), |ops| {
        run_sequence(&ops);
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let counts: Vec<u64> = STATUS_COUNTS.iter().map(|c| c.load(Ordering::Relaxed)).collect();
    println!(
        "random fmi3 calls: {} sequences, {} calls; statuses OK {} / Warning {} / Discard {} / Error {} / Fatal {}",
        SEQUENCES.load(Ordering::Relaxed),
        CALLS.load(Ordering::Relaxed),
        counts[0],
        counts[1],
        counts[2],
        counts[3],
        counts[4]
    );
    assert_eq!(counts[4], 0, "no call may answer fmi3Fatal");
}

// ---------------------------------------------------------------------------
// Model Exchange: random sequences on one FMI 3.0 ME instance of a random
// model, against FMI 3.0's Model Exchange state machine and the same error
// policy, with the continuous states, the time and the inputs predicted
// value for value (the FMI 2.0 sequences' ME module, through the fmi3
// functions and FMI 3.0's rules).

mod model_exchange {
    use super::*;
    use common::model_exchange_ops::{self as ops, MeOp, Standard};
    use fmi2_host::fmi3::Fmu3;

    /// FMI 3.0's Model Exchange table, written from the standard (2.3, the
    /// states' lists of allowed functions, and 3.2) independently of
    /// state.rs: I instantiated, N initialization mode, V event mode, K
    /// continuous-time mode, T terminated. Where it differs from FMI 2.0's
    /// (docs/MISUSE_MATRIX_FMI3.md): fmi3EnterEventMode only from K, the
    /// derivatives also in N, the nominals in N but not in I.
    fn me_allowed(function: &str, state: InstanceState) -> bool {
        let letters = match function {
            "fmi3EnterInitializationMode" => "I",
            "fmi3ExitInitializationMode" => "N",
            "fmi3Terminate" | "fmi3SetTime" => "VK",
            "fmi3EnterEventMode" => "K",
            "fmi3UpdateDiscreteStates" | "fmi3EnterContinuousTimeMode" => "V",
            "fmi3CompletedIntegratorStep" | "fmi3SetContinuousStates" => "K",
            "fmi3GetContinuousStates"
            | "fmi3GetEventIndicators"
            | "fmi3GetContinuousStateDerivatives"
            | "fmi3GetNominalsOfContinuousStates" => "NVKT",
            "fmi3SetFloat64" => "INVK",
            "fmi3DoStep" => "",
            "fmi3Reset" | "fmi3GetFMUState" | "fmi3SetFMUState" => "INVKT",
            other => panic!("no ME rule for {other}"),
        };
        letters.contains(me_letter(state))
    }

    const ME_LETTERS: [char; 5] = ['I', 'N', 'V', 'K', 'T'];

    fn me_letter(state: InstanceState) -> char {
        match state {
            S::Instantiated => 'I',
            S::InitializationMode => 'N',
            S::EventMode => 'V',
            S::ContinuousTimeMode => 'K',
            S::Terminated => 'T',
            other => panic!("the ME model never predicts {other:?}"),
        }
    }

    static ME_SEQUENCES: AtomicU64 = AtomicU64::new(0);
    static ME_CALLS: AtomicU64 = AtomicU64::new(0);
    static ME_STATUS_COUNTS: [AtomicU64; 5] = [const { AtomicU64::new(0) }; 5];
    /// Calls made in each predicted state (I, N, V, K, T).
    static ME_STATE_COUNTS: [AtomicU64; 5] = [const { AtomicU64::new(0) }; 5];

    struct MeWorld {
        fmu: Fmu3,
        predicted: Predicted,
        saved: Vec<(fmi3FMUState, Predicted)>,
    }

    fn run(world: &mut MeWorld, op: &MeOp) {
        let c = world.fmu.c;
        let state = world.predicted.state;
        let nx = world.fmu.spec.continuous_states().len();
        let log_start = world.fmu.log.len();
        let spec = world.fmu.spec;
        let model = world.fmu.model;
        let ok = |allowed: bool| if allowed { fmi2OK } else { fmi2Error };
        // SAFETY: `c` is a live instance; each pointer below is valid for its
        // call, or NULL where the operation says, which the exporter must detect.
        let (name, got, want): (&str, fmi2Status, fmi2Status) = unsafe {
            match *op {
                MeOp::Setup => unreachable!("FMI 3.0 sets the experiment up in fmi3EnterInitializationMode"),
                MeOp::Enter => {
                    let want = ok(me_allowed("fmi3EnterInitializationMode", state));
                    if want == fmi2OK {
                        world.predicted.state = S::InitializationMode;
                        world.predicted.time = 0.0;
                    }
                    let status = fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0);
                    ("fmi3EnterInitializationMode", status, want)
                }
                MeOp::Exit | MeOp::Advance if state == S::InitializationMode => {
                    let valid = consistent(model, &world.predicted.values);
                    if valid {
                        world.predicted.state = S::EventMode;
                        start_state_outputs(spec, &mut world.predicted.values);
                    }
                    ("fmi3ExitInitializationMode", fmi3ExitInitializationMode(c), ok(valid))
                }
                MeOp::Exit => ("fmi3ExitInitializationMode", fmi3ExitInitializationMode(c), fmi2Error),
                MeOp::Advance => match state {
                    S::Instantiated => {
                        world.predicted.state = S::InitializationMode;
                        world.predicted.time = 0.0;
                        let status = fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0);
                        ("fmi3EnterInitializationMode", status, fmi2OK)
                    }
                    S::EventMode => {
                        world.predicted.state = S::ContinuousTimeMode;
                        assert_eq!(world.fmu.update_discrete_states(), fmi2OK, "{:?}", world.fmu.log.all());
                        ("fmi3EnterContinuousTimeMode", fmi3EnterContinuousTimeMode(c), fmi2OK)
                    }
                    S::ContinuousTimeMode => {
                        let t = world.predicted.time + 1e-3;
                        world.predicted.time = t;
                        ("fmi3SetTime", fmi3SetTime(c, t), fmi2OK)
                    }
                    _ => {
                        world.predicted = Predicted::fresh(spec);
                        ("fmi3Reset", fmi3Reset(c), fmi2OK)
                    }
                },
                MeOp::EnterEventMode => {
                    let want = ok(me_allowed("fmi3EnterEventMode", state));
                    if want == fmi2OK {
                        world.predicted.state = S::EventMode;
                    }
                    ("fmi3EnterEventMode", fmi3EnterEventMode(c), want)
                }
                MeOp::DiscreteStates { null } => {
                    let null = null.map(usize::from);
                    let want = ok(me_allowed("fmi3UpdateDiscreteStates", state) && null.is_none());
                    let (mut flags, mut next_event_time) = ([true; 5], -1.0f64);
                    let [a, b, cc, d, e] = &mut flags;
                    let mut outputs: [*mut bool; 6] = [a, b, cc, d, e, &mut next_event_time as *mut f64 as *mut bool];
                    if let Some(i) = null {
                        outputs[i] = ptr::null_mut();
                    }
                    let [p0, p1, p2, p3, p4, p5] = outputs;
                    let status = fmi3UpdateDiscreteStates(c, p0, p1, p2, p3, p4, p5 as *mut f64);
                    if status == fmi2OK {
                        // No discrete iteration, no termination, no state change.
                        assert_eq!(flags[..4], [false; 4], "fmi3UpdateDiscreteStates flags");
                    } else {
                        assert!(flags.iter().all(|f| *f) && next_event_time == -1.0, "a refused call wrote");
                    }
                    ("fmi3UpdateDiscreteStates", status, want)
                }
                MeOp::EnterContinuousTimeMode => {
                    let want = ok(me_allowed("fmi3EnterContinuousTimeMode", state));
                    if want == fmi2OK {
                        world.predicted.state = S::ContinuousTimeMode;
                    }
                    ("fmi3EnterContinuousTimeMode", fmi3EnterContinuousTimeMode(c), want)
                }
                MeOp::CompletedIntegratorStep { null } => {
                    let want = ok(me_allowed("fmi3CompletedIntegratorStep", state) && null.is_none());
                    let (mut enter, mut terminate) = (true, true);
                    let p = if null == Some(0) { ptr::null_mut() } else { &mut enter as *mut bool };
                    let q = if null == Some(1) { ptr::null_mut() } else { &mut terminate as *mut bool };
                    let status = fmi3CompletedIntegratorStep(c, true, p, q);
                    if status == fmi2OK {
                        assert_eq!((enter, terminate), (false, false));
                    }
                    ("fmi3CompletedIntegratorStep", status, want)
                }
                MeOp::SetTime { pick } => {
                    let t = ME_TIMES[pick as usize % ME_TIMES.len()];
                    let want = ok(me_allowed("fmi3SetTime", state) && t.is_finite());
                    if want == fmi2OK {
                        world.predicted.time = t;
                    }
                    ("fmi3SetTime", fmi3SetTime(c, t), want)
                }
                MeOp::SetStates { ref values, null } => {
                    let x: Vec<f64> =
                        values.iter().map(|&v| ME_STATE_VALUES[v as usize % ME_STATE_VALUES.len()]).collect();
                    let valid = me_allowed("fmi3SetContinuousStates", state)
                        && x.len() == nx
                        && !(null && nx > 0)
                        && x.iter().all(|v| v.is_finite());
                    if valid {
                        for (&(s, _), &v) in spec.continuous_states().iter().zip(&x) {
                            world.predicted.values[s as usize] = v;
                        }
                    }
                    let p = if null { ptr::null() } else { x.as_ptr() };
                    ("fmi3SetContinuousStates", fmi3SetContinuousStates(c, p, x.len()), ok(valid))
                }
                MeOp::GetStates { function, n, null } => {
                    let n = n as usize;
                    type Getter = unsafe extern "C" fn(fmi3Instance, *mut f64, usize) -> fmi2Status;
                    let (name, f): (&str, Getter) = match function {
                        0 => ("fmi3GetContinuousStates", fmi3GetContinuousStates),
                        1 => ("fmi3GetContinuousStateDerivatives", fmi3GetContinuousStateDerivatives),
                        _ => ("fmi3GetNominalsOfContinuousStates", fmi3GetNominalsOfContinuousStates),
                    };
                    let overflow = function == 1 && continuous_derivatives_overflow(spec, &world.predicted);
                    let valid = me_allowed(name, state) && n == nx && !(null && n > 0) && !overflow;
                    let mut out = vec![-7.0; n.max(1)];
                    let p = if null { ptr::null_mut() } else { out.as_mut_ptr() };
                    let status = f(c, p, n);
                    if status == fmi2OK && function == 0 {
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
                    let want = ok(me_allowed("fmi3GetEventIndicators", state) && n == 0);
                    let mut out = [0.0; 2];
                    ("fmi3GetEventIndicators", fmi3GetEventIndicators(c, out.as_mut_ptr(), n as usize), want)
                }
                MeOp::SetInput { pick } => {
                    let Some(&v) = pick_from(&inputs(spec), pick) else { return };
                    let value = [0.5, -2.0, f64::NAN][pick as usize % 3];
                    let valid = me_allowed("fmi3SetFloat64", state) && value.is_finite();
                    if valid {
                        world.predicted.values[v.value_reference as usize] = value;
                    }
                    ("fmi3SetFloat64", fmi3SetFloat64(c, &v.value_reference, 1, &value, 1), ok(valid))
                }
                MeOp::SetTunable { pick } => {
                    let Some(&v) = pick_from(&tunable_reals(spec), pick) else { return };
                    let value = v.start.unwrap_or(0.0);
                    let valid = me_tunable_set_valid(model, &world.predicted);
                    if valid {
                        world.predicted.values[v.value_reference as usize] = value;
                    }
                    ("fmi3SetFloat64", fmi3SetFloat64(c, &v.value_reference, 1, &value, 1), ok(valid))
                }
                MeOp::DoStep => {
                    let (mut event, mut terminate, mut early, mut last) = (true, true, true, -1.0);
                    let t = world.predicted.time;
                    let status = fmi3DoStep(c, t, 1e-3, true, &mut event, &mut terminate, &mut early, &mut last);
                    ("fmi3DoStep", status, fmi2Error)
                }
                MeOp::Terminate => {
                    let want = ok(me_allowed("fmi3Terminate", state));
                    if want == fmi2OK {
                        world.predicted.state = S::Terminated;
                    }
                    ("fmi3Terminate", fmi3Terminate(c), want)
                }
                MeOp::Reset => {
                    world.predicted = Predicted::fresh(spec);
                    ("fmi3Reset", fmi3Reset(c), fmi2OK)
                }
                MeOp::SaveState => {
                    let mut handle = ptr::null_mut();
                    let status = fmi3GetFMUState(c, &mut handle);
                    if status == fmi2OK {
                        world.saved.push((handle, world.predicted.clone()));
                    }
                    ("fmi3GetFMUState", status, fmi2OK)
                }
                MeOp::RestoreState { pick } => {
                    let Some((handle, predicted)) = pick_from(&world.saved, pick).cloned() else { return };
                    world.predicted = predicted;
                    ("fmi3SetFMUState", fmi3SetFMUState(c, handle), fmi2OK)
                }
            }
        };
        ME_STATUS_COUNTS[got as usize].fetch_add(1, Ordering::Relaxed);
        let letter = ME_LETTERS.iter().position(|&l| l == me_letter(state)).unwrap();
        ME_STATE_COUNTS[letter].fetch_add(1, Ordering::Relaxed);
        assert_eq!(
            got,
            want,
            "{name} in {state:?}: got {got:?}, predicted {want:?} for {op:?}: {:?}",
            world.fmu.log.since(log_start)
        );
        let since = world.fmu.log.since(log_start);
        if want == fmi2Error {
            assert!(
                since.iter().any(|r| r.category == "logStatusError" && r.message.starts_with(&format!("{name}: "))),
                "{name} refused without saying why: {since:?}"
            );
        } else {
            assert!(since.iter().all(|r| r.category != "logStatusError"), "{name}: fmi3OK but {since:?}");
        }
        assert!(since.iter().all(|r| !r.message.contains("fmi2")), "an FMI 2.0 name in {since:?}");
        // SAFETY: `c` is a live instance the exporter made.
        let instance = unsafe { fmi_exporter::testing::inspect(c) }.expect("a live instance");
        assert_eq!(instance.state, world.predicted.state, "{model} after {op:?}");
        // Inputs and parameters hold exactly the predicted values, and `time` the predicted time.
        if !matches!(world.predicted.state, S::Instantiated) {
            let values = world.fmu.all_float64();
            let real_vrs: Vec<u32> =
                spec.variables.iter().filter(|v| v.kind == Type::Real).map(|v| v.value_reference).collect();
            for (&vr, got) in real_vrs.iter().zip(&values) {
                let v = &spec.variables[vr as usize];
                if matches!(v.causality, Causality::Input | Causality::Parameter) {
                    assert_eq!(got.to_bits(), world.predicted.values[vr as usize].to_bits(), "{} of {model}", v.name);
                }
            }
            let time = values.last().unwrap();
            assert_eq!(time.to_bits(), world.predicted.time.to_bits(), "time of {model} after {op:?}");
        }
    }

    fn run_me_sequence(model: usize, ops: &[MeOp]) {
        let before = live_allocations();
        {
            let fmu = Fmu3::model_exchange(MODELS[model]);
            let mut world = MeWorld { predicted: Predicted::fresh(fmu.spec), fmu, saved: Vec::new() };
            for op in ops {
                ME_CALLS.fetch_add(1, Ordering::Relaxed);
                run(&mut world, op);
            }
            for (mut handle, _) in world.saved.drain(..) {
                // SAFETY: an FMU state of this live instance, freed once.
                assert_eq!(unsafe { fmi3FreeFMUState(world.fmu.c, &mut handle) }, fmi2OK);
            }
        }
        assert_eq!(live_allocations(), before, "the ME sequence leaked (blocks, bytes)");
        ME_SEQUENCES.fetch_add(1, Ordering::Relaxed);
    }

    /// Allocates each model's token (once per process) before the leak check counts.
    fn warm_up() {
        ops::warm_up(Fmu3::model_exchange);
    }

    /// One input of the fuzz target fmi3_me_calls.
    pub(super) fn fuzz(bytes: &[u8]) {
        static WARM_UP: std::sync::Once = std::sync::Once::new();
        WARM_UP.call_once(warm_up);
        ops::fuzz_input(Standard::Fmi3, bytes, run_me_sequence);
    }

    #[test]
    fn random_fmi3_model_exchange_sequences_match_the_reference_model() {
        warm_up();
        ops::run_sequences(Standard::Fmi3, DEFAULT_SEED, run_me_sequence);
        let count = |c: &AtomicU64| c.load(Ordering::Relaxed);
        let statuses: Vec<u64> = ME_STATUS_COUNTS.iter().map(count).collect();
        let states: Vec<u64> = ME_STATE_COUNTS.iter().map(count).collect();
        println!(
            "random fmi3 ME calls: {} sequences, {} calls; statuses OK {} / Error {}; calls in I {} / N {} / V {} / K {} / T {}",
            count(&ME_SEQUENCES),
            count(&ME_CALLS),
            statuses[0],
            statuses[3],
            states[0],
            states[1],
            states[2],
            states[3],
            states[4]
        );
        assert_eq!(statuses[1] + statuses[2] + statuses[4], 0, "ME calls answer fmi3OK or fmi3Error only");
        // The sequences reach every state, and each with some calls.
        assert!(states.iter().all(|&n| n >= 100), "calls per state {states:?}");
    }
}
