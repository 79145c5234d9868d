//! FMU states belong to the instance that made it: freed with it, refused
//! by others, and forged bytes (correct checksum, impossible content) are
//! refused like corrupted ones. (Save/restore/serialize continuations are
//! tested through the built FMUs in fmu-tests/test_fmu_state.py.)

mod common;

use common::*;
use fmi_exporter::engine::state::InstanceState;
use std::ptr;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Replaces the checksum (CRC-32, the last 4 bytes) by that of the rest.
use fmi_exporter::engine::snapshot::reseal;

fn deserialize(fmu: &Fmu, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
    let mut state: fmi2FMUstate = ptr::null_mut();
    // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
    let status = unsafe { fmi2DeSerializeFMUstate(fmu.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut state) };
    (status, state)
}

#[test]
fn fmu_states_the_host_did_not_free_are_freed_with_the_instance() {
    let cycle = || {
        let mut fmu = Fmu::new("SynergeticController");
        fmu.initialize(0.0, &[("Ts", 0.005)]);
        assert_eq!(fmu.step(0.001), fmi2OK);
        let mut states = [ptr::null_mut(); 3];
        for state in &mut states {
            // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
            assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, state) }, fmi2OK);
        }
        let bytes = fmu.snapshot().unwrap();
        let (status, _) = deserialize(&fmu, &bytes);
        assert_eq!(status, fmi2OK);
        assert_eq!(fmu.live_fmu_states(), 4);
        fmu.free(); // with four FMU states still held
    };
    cycle(); // first use of anything lazily allocated
    let before = live_allocations();
    for _ in 0..20 {
        cycle();
    }
    assert_eq!(live_allocations(), before, "(blocks, bytes) still allocated after freeing the instances");
}

#[test]
fn an_fmu_state_of_another_instance_is_refused_and_changes_nothing() {
    let mut a = Fmu::new("FlexibleJoint");
    let mut b = Fmu::new("FlexibleJoint");
    a.initialize(0.0, &[("q1_0", 0.3)]);
    b.initialize(0.0, &[("q1_0", -0.3)]);
    let mut state_of_a: fmi2FMUstate = ptr::null_mut();
    // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
    assert_eq!(unsafe { fmi2GetFMUstate(a.c, &mut state_of_a) }, fmi2OK);
    let before = b.snapshot().unwrap();
    let start = b.log.len();
    let mut size = 0usize;
    let mut buffer = vec![0u8; 4096];
    // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
    unsafe {
        assert_eq!(fmi2SetFMUstate(b.c, state_of_a), fmi2Error);
        assert_eq!(fmi2SerializedFMUstateSize(b.c, state_of_a, &mut size), fmi2Error);
        assert_eq!(
            fmi2SerializeFMUstate(b.c, state_of_a, buffer.as_mut_ptr() as *mut fmi2Byte, buffer.len()),
            fmi2Error
        );
        let mut handle = state_of_a;
        assert_eq!(fmi2FreeFMUstate(b.c, &mut handle), fmi2Error);
        assert_eq!(handle, state_of_a, "a refused free must not touch the handle");
        // Reusing a's state as the target of b's save is refused too.
        let mut target = state_of_a;
        assert_eq!(fmi2GetFMUstate(b.c, &mut target), fmi2Error);
    }
    let errors = b.error_messages_since(start);
    assert_eq!(errors.len(), 5, "{errors:?}");
    assert!(errors.iter().all(|r| r.message.contains("an FMU state of this instance")), "{errors:?}");
    assert_eq!(b.snapshot().unwrap(), before);
    assert_eq!(b.get_reals(&["q1"]), vec![-0.3]);
    // a's state is still a's, intact.
    // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
    unsafe {
        assert_eq!(fmi2SetFMUstate(a.c, state_of_a), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(a.c, &mut state_of_a), fmi2OK);
    }
    assert_eq!(a.get_reals(&["q1"]), vec![0.3]);
}

#[test]
fn forged_bytes_with_a_correct_checksum_are_refused() {
    let mut fmu = Fmu::new("FlexibleJoint");
    fmu.initialize(0.0, &[("q1_0", 0.3)]);
    assert_eq!(fmu.step(0.001), fmi2OK);
    let genuine = fmu.snapshot().unwrap();
    let (at, values_at) = snapshot_offsets(&genuine);
    assert_eq!(genuine[at], InstanceState::StepComplete as u8, "the format is as snapshot.rs documents");

    let mut cases: Vec<(&str, Vec<u8>, &str)> = Vec::new();
    // From step in progress not even fmi2FreeInstance is allowed: such a
    // state would make the instance impossible to free.
    for (state, name) in [(InstanceState::StepInProgress, "step in progress"), (InstanceState::Fatal, "fatal")] {
        let mut forged = genuine.clone();
        forged[at] = state as u8;
        reseal(&mut forged);
        cases.push((name, forged, "in which no FMU state can be saved"));
    }
    // A value outside its declared range: k (value reference of k) = -1.
    let k = fmu.vr("k") as usize;
    let mut forged = genuine.clone();
    forged[values_at + 8 * k..values_at + 8 * k + 8].copy_from_slice(&(-1.0f64).to_le_bytes());
    reseal(&mut forged);
    cases.push(("k = -1", forged, "k = -1 is invalid"));

    for (what, bytes, reason) in cases {
        let start = fmu.log.len();
        let (status, state) = deserialize(&fmu, &bytes);
        assert_eq!(status, fmi2Error, "{what}");
        assert!(state.is_null(), "{what}");
        let errors = fmu.error_messages_since(start);
        assert!(errors.len() == 1 && errors[0].message.contains(reason), "{what}: {errors:?}");
        assert_eq!(fmu.snapshot().unwrap(), genuine, "{what}: the instance changed");
    }
    assert_eq!(fmu.state(), InstanceState::StepComplete);
    assert_eq!(fmu.step(0.001), fmi2OK);
}

#[test]
fn the_genuine_snapshot_of_every_reachable_state_is_accepted() {
    // The checks on forged bytes must not refuse anything an instance saved.
    for model in MODELS {
        let mut fmu = Fmu::new(model);
        let mut saved = vec![fmu.snapshot().unwrap()];
        // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
        unsafe {
            assert_eq!(fmi2SetupExperiment(fmu.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
            saved.push(fmu.snapshot().unwrap());
            assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2OK);
        }
        saved.push(fmu.snapshot().unwrap());
        assert_eq!(fmu.step(0.25), fmi2OK);
        saved.push(fmu.snapshot().unwrap());
        if model == "FlexibleJoint" {
            assert_eq!(fmu.set_reals(&[("tau", HUGE_TORQUE)]), fmi2OK);
            assert_eq!(fmu.step(0.25), fmi2Discard);
            assert_eq!(fmu.state(), InstanceState::StepFailed);
            saved.push(fmu.snapshot().unwrap());
        }
        // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
        assert_eq!(unsafe { fmi2Terminate(fmu.c) }, fmi2OK);
        saved.push(fmu.snapshot().unwrap());
        for bytes in &saved {
            let (status, mut state) = deserialize(&fmu, bytes);
            assert_eq!(status, fmi2OK, "{model}: {:?}", fmu.log.all());
            // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
            unsafe {
                assert_eq!(fmi2SetFMUstate(fmu.c, state), fmi2OK, "{model}: {:?}", fmu.log.all());
                assert_eq!(fmi2FreeFMUstate(fmu.c, &mut state), fmi2OK);
            }
            assert_eq!(&fmu.snapshot().unwrap(), bytes);
        }
    }
}

#[test]
fn a_controller_fed_absurd_inputs_outputs_no_nan_and_its_state_still_restores() {
    // Inputs accept any finite value; 1e308 makes the laws compute NaN and
    // inf. Nothing non-finite may reach the host with fmi2OK: reading is
    // refused, naming the inputs, and so is a step (discarded). The FMU state
    // of such an instance still saves and restores (it once failed with
    // "non-finite numbers").
    for model in ["SynergeticController", "SlidingModeController"] {
        let mut fmu = Fmu::new(model);
        fmu.initialize(0.0, &[]);
        assert_eq!(fmu.set_reals(&[("q1", 1e308), ("dq2", -1e308)]), fmi2OK);
        let tau = [fmu.vr("tau")];
        let mut out = [0.0];
        let start = fmu.log.len();
        // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
        assert_eq!(unsafe { fmi2GetReal(fmu.c, tau.as_ptr(), 1, out.as_mut_ptr()) }, fmi2Error, "{model}");
        let refusal = &fmu.log.since(start)[0].message;
        assert!(refusal.contains("q1 = 1e308") && refusal.contains("dq2 = -1e308"), "{model}: {refusal}");
        let mut state = ptr::null_mut();
        // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
        unsafe {
            assert_eq!(fmi2GetFMUstate(fmu.c, &mut state), fmi2OK);
            assert_eq!(fmu.step(1e-3), fmi2Discard, "{model}");
            assert_eq!(fmi2SetFMUstate(fmu.c, state), fmi2OK, "{model}: {:?}", fmu.log.all());
        }
        let bytes = fmu.snapshot().unwrap();
        let (status, _) = deserialize(&fmu, &bytes);
        assert_eq!(status, fmi2OK, "{model}: {:?}", fmu.log.all());
        // Sensible inputs make it usable again.
        assert_eq!(fmu.set_reals(&[("q1", 0.1), ("dq2", 0.0)]), fmi2OK);
        assert!(fmu.get_reals(&["tau", "tau_cmd"]).iter().all(|v| v.is_finite()), "{model}");
        assert_eq!(fmu.step(1e-3), fmi2OK);
    }
}
