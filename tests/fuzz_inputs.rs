//! The fuzz targets fmu_state and model_laws (fuzz/): what each does with
//! an input and what it checks, here so that `cargo test` replays the
//! inputs they keep (their seeds and every fixed finding) and writes their
//! seeds. The random-call targets' entries are in tests/random_calls.rs and
//! tests/random_calls_fmi3.rs.
//!
//! # fmu_state
//! fmi2DeSerializeFMUstate / fmi3DeserializeFMUState of any bytes, into an
//! initialized instance of any model of the binary's registry, then a
//! restore, a read of every Real, a step and a read again. Any bytes must be
//! refused, or restored to a state that behaves: no crash, no hang, no leak,
//! no non-finite value read with OK, no input or parameter outside its
//! declared range (tests/common/reference_model.rs's `valid_value`).
//!
//! Input: byte 0 picks the model (modulo the registry's length), byte 1's
//! bits the interface (bit 0: FMI 3.0), whether the checksum is made right
//! (bit 1, so that the fuzzer gets past it to the content) and the step
//! (bits 4-7); the rest is the serialized state.
//!
//! # model_laws
//! Parameter and input values into each model's law and integrator
//! (crates/flexjoint-dynamics, through the FMU's fmi2 functions as a host
//! sets them): any values, the setters' checks passed or not, then up to 32
//! steps with inputs changed between them. No panic (libfuzzer-sys's panic
//! hook makes one a crash even where the C boundary catches it), no hang
//! (libFuzzer's -timeout: endless sub-stepping), no leak, no non-finite
//! value read with fmi2OK, and every refusal an fmi2Error or fmi2Discard
//! with a logged reason.
//!
//! Input: byte 0 picks the model (modulo the binary's registry, so a new
//! model is fuzzed without a change here); byte 1 a tolerance for
//! fmi2SetupExperiment or none (`tolerance`); then per parameter and input,
//! in value-reference order, a value (see `value`); then per step a step
//! size and a value for each input.

mod common;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

use common::reference_model::valid_value;
use common::*;
use fmi_exporter::fmi3::api::*;
use fmi_exporter::fmi3::types::*;
use fmi_exporter::{Causality, ModelSpec, Type, Variable};
use fmi2_host::fmi3::Fmu3;
use std::ptr;

const STEPS: [f64; 16] = [1e-3, 5e-3, 0.01, 0.1, 1.0, 1e-9, 0.5, 2.0, 1e-3, 1e-3, 1e-3, 1e-3, 0.01, 0.01, 0.1, 1e-6];

/// One input of the fuzz target fmu_state.
pub fn fuzz_fmu_state(input: &[u8]) {
    let models = fmi_exporter::engine::registry::models();
    let (Some(&pick), Some(&flags)) = (input.first(), input.get(1)) else { return };
    let spec: &'static ModelSpec = models[pick as usize % models.len()];
    let mut bytes = input[2..].to_vec();
    if flags & 2 != 0 && bytes.len() >= fmi_exporter::engine::snapshot::CHECKSUM_LEN {
        fmi_exporter::engine::snapshot::reseal(&mut bytes);
    }
    let h = STEPS[(flags >> 4) as usize];
    if flags & 1 == 0 { fmi2(spec, &bytes, h) } else { fmi3(spec, &bytes, h) }
}

/// The Real variables' value references, and which of them are inputs or
/// parameters (whose restored values must be valid for their declaration).
fn reals(spec: &ModelSpec) -> Vec<u32> {
    vrs_of_type(spec.name, Type::Real)
}

fn check_values(spec: &ModelSpec, vrs: &[u32], values: &[f64], when: &str) {
    for (&vr, &x) in vrs.iter().zip(values) {
        let v = &spec.variables[vr as usize];
        assert!(x.is_finite(), "{} of {} is {x} with OK {when}", v.name, spec.name);
        if matches!(v.causality, Causality::Input | Causality::Parameter) {
            assert!(valid_value(v, x), "{} of {} is {x}, outside its declaration, {when}", v.name, spec.name);
        }
    }
}

fn fmi2(spec: &'static ModelSpec, bytes: &[u8], h: f64) {
    let mut fmu = Fmu::new(spec.name);
    fmu.initialize(0.0, &[]);
    let mut state: fmi2FMUstate = ptr::null_mut();
    // SAFETY: `c` is live; `bytes` holds `bytes.len()` bytes; `state` is a live local.
    let status = unsafe { fmi2DeSerializeFMUstate(fmu.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut state) };
    assert!(matches!(status, Status::OK | Status::Error), "fmi2DeSerializeFMUstate answered {status:?}");
    if status != fmi2OK {
        assert!(state.is_null(), "a refused deserialization returned a state");
        return;
    }
    // SAFETY: `state` is this instance's own FMU state.
    let restored = unsafe { fmi2SetFMUstate(fmu.c, state) };
    assert_eq!(restored, fmi2OK, "a state this instance deserialized is refused: {:?}", fmu.log.all());
    let vrs = reals(spec);
    let mut values = vec![0.0; vrs.len()];
    let read = |values: &mut [f64]| {
        // SAFETY: both arrays hold vrs.len() elements.
        unsafe { fmi2GetReal(fmu.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
    };
    if read(&mut values) == fmi2OK {
        check_values(spec, &vrs, &values, "after the restore");
    }
    let mut last_time = 0.0;
    // SAFETY: `c` is live; a live local for the output.
    if unsafe { fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut last_time) } == fmi2OK {
        assert!(last_time.is_finite(), "last successful time {last_time}");
        // SAFETY: `c` is live; scalar arguments only.
        let step = unsafe { fmi2DoStep(fmu.c, last_time, h, fmi2True) };
        assert_ne!(step, fmi2Fatal);
        if step == fmi2OK && read(&mut values) == fmi2OK {
            check_values(spec, &vrs, &values, "after a step");
        }
    }
    // SAFETY: the instance's own state, freed once.
    assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut state) }, fmi2OK);
}

fn fmi3(spec: &'static ModelSpec, bytes: &[u8], h: f64) {
    let mut fmu = Fmu3::co_simulation(spec.name);
    fmu.initialize(0.0, &[]);
    let mut state: fmi3FMUState = ptr::null_mut();
    // SAFETY: `c` is live; `bytes` holds `bytes.len()` bytes; `state` is a live local.
    let status = unsafe { fmi3DeserializeFMUState(fmu.c, bytes.as_ptr(), bytes.len(), &mut state) };
    assert!(matches!(status, Status::OK | Status::Error), "fmi3DeserializeFMUState answered {status:?}");
    if status != fmi2OK {
        assert!(state.is_null(), "a refused deserialization returned a state");
        return;
    }
    // SAFETY: `state` is this instance's own FMU state.
    let restored = unsafe { fmi3SetFMUState(fmu.c, state) };
    assert_eq!(restored, fmi2OK, "a state this instance deserialized is refused: {:?}", fmu.log.all());
    let vrs = reals(spec);
    let mut values = vec![0.0; vrs.len()];
    let read = |values: &mut [f64]| {
        // SAFETY: both arrays hold vrs.len() elements.
        unsafe { fmi3GetFloat64(fmu.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), values.len()) }
    };
    if read(&mut values) == fmi2OK {
        check_values(spec, &vrs, &values, "after the restore");
    }
    let mut time = [0.0];
    let time_vr = [fmu.time_vr()];
    // SAFETY: one value reference and one value.
    if unsafe { fmi3GetFloat64(fmu.c, time_vr.as_ptr(), 1, time.as_mut_ptr(), 1) } == fmi2OK {
        assert!(time[0].is_finite(), "time {}", time[0]);
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: `c` is live; every output is a live local.
        let step = unsafe { fmi3DoStep(fmu.c, time[0], h, true, &mut event, &mut terminate, &mut early, &mut last) };
        assert_ne!(step, fmi2Fatal);
        if step == fmi2OK && read(&mut values) == fmi2OK {
            check_values(spec, &vrs, &values, "after a step");
        }
    }
    // SAFETY: the instance's own state, freed once.
    assert_eq!(unsafe { fmi3FreeFMUState(fmu.c, &mut state) }, fmi2OK);
}

const MAX_STEPS: usize = 32;
/// The sub-steps an input may ask for in all (see `fuzz_model_laws`).
const SUBSTEP_BUDGET: f64 = 2e7;

/// The fuzzer's bytes, read front to back (zeros once used up).
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn byte(&mut self) -> u8 {
        let (&first, rest) = self.0.split_first().unwrap_or((&0, &[]));
        self.0 = rest;
        first
    }

    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// A value for `v`: mostly one near its start value or an edge case
    /// (zero, signs, tiny, huge, subnormal, NaN, infinities), sometimes any
    /// 64 bits.
    fn value(&mut self, v: &Variable) -> f64 {
        let s = v.start.unwrap_or(0.0);
        let pool = [
            s,
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            2.0,
            10.0,
            -10.0,
            1e-3,
            1e-9,
            1e-300,
            5e-324,
            1e3,
            1e9,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            s * 1.001,
            -s,
            s * 1e3,
            s * 1e-3,
            s + 1.0,
            s - 1.0,
        ];
        let tag = self.byte() as usize;
        if tag < 224 { pool[tag % pool.len()] } else { f64::from_le_bytes(std::array::from_fn(|_| self.byte())) }
    }

    /// No tolerance (tag 0, mostly), or one of the edge cases, or any 64 bits.
    fn tolerance(&mut self) -> Option<f64> {
        const TOLERANCES: [f64; 15] = [
            1e-3,
            1e-6,
            1e-9,
            1e-12,
            1e-15,
            1e-300,
            5e-324,
            0.0,
            -1e-6,
            1.0,
            10.0,
            1e300,
            f64::NAN,
            f64::INFINITY,
            1e-4,
        ];
        match self.byte() as usize {
            0..128 => None,
            tag @ 128..240 => Some(TOLERANCES[(tag - 128) % TOLERANCES.len()]),
            _ => Some(f64::from_le_bytes(std::array::from_fn(|_| self.byte()))),
        }
    }

    fn step_size(&mut self) -> f64 {
        const SIZES: [f64; 12] = [1e-3, 5e-3, 0.01, 0.05, 0.1, 0.5, 1.0, 2.0, 1e-6, 1e-9, 1e-4, 0.2];
        let tag = self.byte() as usize;
        if tag < 240 { SIZES[tag % SIZES.len()] } else { f64::from_le_bytes(std::array::from_fn(|_| self.byte())) }
    }
}

/// One input of the fuzz target model_laws.
pub fn fuzz_model_laws(input: &[u8]) {
    let models = fmi_exporter::engine::registry::models();
    let mut bytes = Bytes(input);
    let spec: &'static ModelSpec = models[bytes.byte() as usize % models.len()];
    let mut fmu = Fmu::new(spec.name);
    // A tolerance (the plant's error-controlled integrator) or none (fixed
    // sub-steps); a refused one leaves the instance as it was.
    let tolerance = bytes.tolerance();
    let start = fmu.log.len();
    // SAFETY: `c` is live; scalar arguments only.
    let setup = unsafe {
        fmi2SetupExperiment(fmu.c, tolerance.is_some() as fmi2Boolean, tolerance.unwrap_or(0.0), 0.0, fmi2False, 0.0)
    };
    refusal_explained(&fmu, setup, start, "fmi2SetupExperiment");
    fmu.enter_initialization_mode();
    let tunable: Vec<&Variable> =
        spec.variables.iter().filter(|v| matches!(v.causality, Causality::Parameter | Causality::Input)).collect();
    // The sub-step cap in force, as the setters left it: reading it back
    // could be refused (an output the accepted inputs make infinite, the
    // drive's tau_spring from q1 = 1.8e308, refuses every read).
    let mut max_step = spec.variable_named("max_step").map(|v| v.start.unwrap_or(0.0));
    for v in &tunable {
        let x = bytes.value(v);
        if set(&fmu, v, x) == fmi2OK && v.name == "max_step" {
            max_step = Some(x);
        }
    }
    let start = fmu.log.len();
    // SAFETY: `c` is live.
    let exit = unsafe { fmi2ExitInitializationMode(fmu.c) };
    refusal_explained(&fmu, exit, start, "fmi2ExitInitializationMode");
    if exit != fmi2OK {
        return;
    }
    check_outputs(&fmu, "after initialization");
    let inputs: Vec<&Variable> = tunable.iter().copied().filter(|v| v.causality == Causality::Input).collect();
    let mut substeps = 0.0;
    for _ in 0..MAX_STEPS {
        if bytes.is_empty() {
            break;
        }
        let h = bytes.step_size();
        // A model that sub-steps (a `max_step` parameter) may take up to
        // its cap of sub-steps per step by design (seconds for 10^7): keep
        // an input to about two such steps, so that a slow input is a hang.
        if let Some(max_step) = max_step {
            substeps += (h / max_step).min(1e8);
            if substeps > SUBSTEP_BUDGET {
                break;
            }
        }
        for v in &inputs {
            let x = bytes.value(v);
            set(&fmu, v, x);
        }
        let start = fmu.log.len();
        let status = fmu.step(h);
        refusal_explained(&fmu, status, start, "fmi2DoStep");
        match status {
            Status::OK => check_outputs(&fmu, "after a step"),
            Status::Discard | Status::Error => {
                // SAFETY: `c` is live.
                unsafe { fmi2Reset(fmu.c) };
                break;
            }
            other => panic!("fmi2DoStep answered {other:?}"),
        }
    }
}

/// Sets `v` to `x` with the setter of its type: fmi2OK, or a logged
/// fmi2Error, which it returns.
fn set(fmu: &Fmu, v: &Variable, x: f64) -> fmi2Status {
    let vr = [v.value_reference];
    let start = fmu.log.len();
    // SAFETY: one value reference and one value of the setter's type.
    let status = unsafe {
        match v.kind {
            Type::Real => fmi2SetReal(fmu.c, vr.as_ptr(), 1, &x),
            Type::Integer => fmi2SetInteger(fmu.c, vr.as_ptr(), 1, &(x as fmi2Integer)),
            Type::Boolean => fmi2SetBoolean(fmu.c, vr.as_ptr(), 1, &((x != 0.0) as fmi2Boolean)),
        }
    };
    refusal_explained(fmu, status, start, "fmi2Set*");
    assert!(matches!(status, Status::OK | Status::Error), "setting {} to {x} answered {status:?}", v.name);
    status
}

/// A refusal comes with a message through the logger.
fn refusal_explained(fmu: &Fmu, status: fmi2Status, start: usize, function: &str) {
    assert_ne!(status, fmi2Fatal, "{function} answered fmi2Fatal: {:?}", fmu.log.since(start));
    if status != fmi2OK {
        assert!(!fmu.log.since(start).is_empty(), "{function} answered {status:?} without a message");
    }
}

/// Every Real the instance answers with fmi2OK is finite.
fn check_outputs(fmu: &Fmu, when: &str) {
    let vrs = vrs_of_type(fmu.model, Type::Real);
    let mut values = vec![0.0; vrs.len()];
    // SAFETY: both arrays hold vrs.len() elements.
    let status = unsafe { fmi2GetReal(fmu.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
    if status == fmi2OK {
        for (vr, x) in vrs.iter().zip(&values) {
            assert!(
                x.is_finite(),
                "{} of {} is {x} with fmi2OK {when}",
                fmu.spec.variables[*vr as usize].name,
                fmu.model
            );
        }
    }
}

// ---------------------------------------------------------------------------
// The kept inputs and the seeds

#[test]
fn the_fuzzers_kept_inputs_pass() {
    assert!(fuzzing::replay_kept_inputs("fmu_state", fuzz_fmu_state) > 0);
    assert!(fuzzing::replay_kept_inputs("model_laws", fuzz_model_laws) > 0);
}

/// The seeds of fmu_state: each model's state after a step, serialized
/// through FMI 2.0 and FMI 3.0, as is and with one value changed (the
/// checksum made right again by the target's flag); of model_laws: each
/// model with its start values and ten steps of each step size, without a
/// tolerance and with 1e-6.
#[test]
fn the_fuzzers_seeds_are_each_models_states_and_defaults() {
    let models = fmi_exporter::engine::registry::models();
    let mut states = Vec::new();
    let mut laws = Vec::new();
    for (index, spec) in models.iter().enumerate() {
        let mut fmu = Fmu::new(spec.name);
        fmu.initialize(0.0, &[]);
        assert_eq!(fmu.step(1e-3), fmi2OK);
        let fmi2_bytes = fmu.snapshot().unwrap();
        let mut fmu3 = Fmu3::co_simulation(spec.name);
        fmu3.initialize(0.0, &[]);
        assert_eq!(fmu3.step(1e-3), fmi2OK);
        let fmi3_bytes = fmu3.snapshot().unwrap();
        for (interface, bytes) in [(0u8, fmi2_bytes), (1, fmi3_bytes)] {
            let (_, value_at) = snapshot_offsets(&bytes);
            let mut changed = bytes.clone();
            changed[value_at..value_at + 8].copy_from_slice(&0.25f64.to_le_bytes());
            for (flags, body) in [(interface, bytes), (interface | 2, changed)] {
                let input = [&[index as u8, flags][..], &body].concat();
                fuzz_fmu_state(&input);
                states.push(input);
            }
        }
        let tunable = spec.variables.iter().filter(|v| matches!(v.causality, Causality::Parameter | Causality::Input));
        let inputs = tunable.clone().filter(|v| v.causality == Causality::Input).count();
        for (size, tolerance) in (0..12u8).flat_map(|size| [(size, 0u8), (size, 128 + 1)]) {
            // Tag 0 is each variable's start value.
            let mut input = vec![index as u8, tolerance];
            input.extend(tunable.clone().map(|_| 0u8));
            for _ in 0..10 {
                input.push(size);
                input.extend(std::iter::repeat_n(0u8, inputs));
            }
            fuzz_model_laws(&input);
            laws.push(input);
        }
    }
    fuzzing::write_seeds("fmu_state", &states);
    fuzzing::write_seeds("model_laws", &laws);
}
