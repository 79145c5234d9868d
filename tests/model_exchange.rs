//! Model Exchange through the linked exports, driven as a host with its own
//! integrator drives it: the plant's states and derivatives, the sampled
//! controllers' time events, the reference's time dependence, FMU states,
//! and the refusals of calls of the other interface. The misuse matrix
//! (tests/misuse_matrix.rs) tries every function in every ME state; this
//! file checks what the calls compute.

mod common;

use common::*;
use flexjoint_fmu::physics::FlexibleJointParams;
use fmi_exporter::engine::state::InstanceState;

const STATES: [&str; 4] = ["q1", "dq1", "q2", "dq2"];

#[test]
fn the_plant_derivatives_are_its_equations_at_the_states_the_host_sets() {
    let mut plant = Fmu::new_model_exchange("FlexibleJoint");
    assert_eq!(plant.nx(), 4);
    plant.initialize_model_exchange(0.0, &[("q1_0", 0.1), ("q2_0", -0.1)]);
    assert_eq!(plant.continuous_states(), [0.1, 0.0, -0.1, 0.0]);
    let x = [0.3, -0.7, 0.25, 1.5];
    assert_eq!(plant.set_continuous_states(&x), fmi2OK);
    assert_eq!(plant.set_reals(&[("tau", 0.8), ("tau_ext", -0.2)]), fmi2OK);
    let expected = FlexibleJointParams::PAPER.derivative(&x, 0.8, -0.2);
    assert_eq!(plant.derivatives(), expected.to_vec());
    // The outputs are the states set; the derivatives are readable by name too.
    assert_eq!(plant.get_reals(&STATES), x.to_vec());
    assert_eq!(plant.get_reals(&["der(q1)", "der(dq1)", "der(q2)", "der(dq2)"]), expected.to_vec());
    let mut nominals = [0.0; 4];
    // SAFETY: `c` is live and `nominals` holds nx elements.
    assert_eq!(unsafe { fmi2GetNominalsOfContinuousStates(plant.c, nominals.as_mut_ptr(), 4) }, fmi2OK);
    assert_eq!(nominals, [1.0; 4]);
}

#[test]
fn the_plant_integrated_by_the_host_agrees_with_its_own_co_simulation_step() {
    let x0 = [("q1_0", 0.2), ("dq2_0", -0.5)];
    let mut me = Fmu::new_model_exchange("FlexibleJoint");
    me.initialize_model_exchange(0.0, &x0);
    assert_eq!(me.set_reals(&[("tau", 0.3)]), fmi2OK);
    // The classical RK4 by the host at the plant's default max_step: the
    // co-simulation step's own sub-steps.
    let h = 1e-3;
    for _ in 0..500 {
        let (t, x) = (me.time, me.continuous_states());
        let mut stage = |at: f64, dx: &[f64], c: f64| {
            let y: Vec<f64> = x.iter().zip(dx).map(|(x, d)| x + c * h * d).collect();
            assert_eq!(me.set_time(at), fmi2OK);
            assert_eq!(me.set_continuous_states(&y), fmi2OK);
            me.derivatives()
        };
        let k1 = stage(t, &[0.0; 4], 0.0);
        let k2 = stage(t + h / 2.0, &k1, 0.5);
        let k3 = stage(t + h / 2.0, &k2, 0.5);
        let k4 = stage(t + h, &k3, 1.0);
        let next: Vec<f64> = (0..4).map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])).collect();
        assert_eq!(me.set_continuous_states(&next), fmi2OK);
        assert_eq!(me.completed_integrator_step(), (fmi2OK, false, false));
    }
    let mut cs = Fmu::new("FlexibleJoint");
    cs.initialize(0.0, &x0);
    assert_eq!(cs.set_reals(&[("tau", 0.3)]), fmi2OK);
    assert_eq!(cs.step(0.5), fmi2OK);
    let (a, b) = (me.continuous_states(), cs.get_reals(&STATES));
    let error = a.iter().zip(&b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    // The same arithmetic up to the order of the sums.
    assert!(error < 1e-13, "ME (host's RK4) {a:?} vs CS (RK4) {b:?}: {error:e}");
}

/// The controller's torque at the host's current point.
fn tau(controller: &Fmu) -> f64 {
    controller.get_reals(&["tau"])[0]
}

#[test]
fn a_sampled_controller_announces_its_instants_and_samples_only_at_events() {
    let mut c = Fmu::new_model_exchange("SynergeticController");
    c.initialize(0.0, &[("Ts", 0.005)]);
    assert_eq!(c.state(), InstanceState::EventMode);
    assert_eq!(c.set_reals(&[("q1", 0.001)]), fmi2OK);
    let (status, next) = c.new_discrete_states();
    assert_eq!((status, next), (fmi2OK, Some(0.005)));
    let first = tau(&c);
    assert_eq!(c.enter_continuous_time_mode(), fmi2OK);
    // Between events the torque is held, whatever the inputs do.
    assert_eq!(c.set_time(0.003), fmi2OK);
    assert_eq!(c.set_reals(&[("q1", 0.004)]), fmi2OK);
    assert_eq!(tau(&c), first);
    // At the time event the inputs of the instant are sampled.
    assert_eq!(c.set_time(0.005), fmi2OK);
    assert_eq!(c.enter_event_mode(), fmi2OK);
    assert_eq!(c.new_discrete_states(), (fmi2OK, Some(0.01)));
    let second = tau(&c);
    assert_ne!(second, first);
    // A later set in the same event mode samples again, as in co-simulation.
    assert_eq!(c.set_reals(&[("q1", 0.001)]), fmi2OK);
    assert_eq!(tau(&c), second, "discrete outputs change only in fmi2NewDiscreteStates");
    assert_eq!(c.new_discrete_states(), (fmi2OK, Some(0.01)));
    assert_eq!(tau(&c), first);
    // The same instants as the co-simulation controller's samples.
    let mut cs = Fmu::new("SynergeticController");
    cs.initialize(0.0, &[("Ts", 0.005)]);
    assert_eq!(cs.set_reals(&[("q1", 0.001)]), fmi2OK);
    assert_eq!(tau(&cs), first);
    assert!(first.abs() < 9.0, "below the torque limit: {first}");
}

#[test]
fn an_unsampled_controller_is_direct_feedthrough_and_has_no_time_event() {
    for model in ["SynergeticController", "SlidingModeController"] {
        let mut c = Fmu::new_model_exchange(model);
        assert_eq!(c.initialize_model_exchange(0.0, &[]), None, "{model}");
        assert_eq!(c.nx(), 0);
        let mut cs = Fmu::new(model);
        cs.initialize(0.0, &[]);
        for q1 in [0.1, -0.3, 0.7] {
            assert_eq!(c.set_reals(&[("q1", q1), ("xd", 0.2)]), fmi2OK);
            assert_eq!(cs.set_reals(&[("q1", q1), ("xd", 0.2)]), fmi2OK);
            assert_eq!(tau(&c), tau(&cs), "{model} at q1 = {q1}");
        }
    }
}

#[test]
fn the_reference_follows_the_time_the_host_sets() {
    let mut me = Fmu::new_model_exchange("Reference");
    me.initialize_model_exchange(0.0, &[]);
    let mut cs = Fmu::new("Reference");
    cs.initialize(0.0, &[]);
    let outputs = ["xd", "dxd", "d2xd", "d3xd", "d4xd"];
    for _ in 0..4 {
        assert_eq!(cs.step(0.25), fmi2OK);
        assert_eq!(me.set_time(cs.time), fmi2OK);
        assert_eq!(me.get_reals(&outputs), cs.get_reals(&outputs), "t = {}", cs.time);
    }
}

/// The error messages logged since `start`, joined.
fn errors_since(fmu: &Fmu, start: usize) -> String {
    fmu.error_messages_since(start).iter().map(|r| r.message.clone()).collect::<Vec<_>>().join("\n")
}

#[test]
fn bad_states_and_sizes_are_refused_with_a_reason_and_change_nothing() {
    let mut plant = Fmu::new_model_exchange("FlexibleJoint");
    plant.initialize_model_exchange(0.0, &[("q1_0", 0.1)]);
    let before = plant.snapshot().unwrap();
    let start = plant.log.len();
    assert_eq!(plant.set_continuous_states(&[0.0, f64::NAN, 0.0, 0.0]), fmi2Error);
    assert_eq!(plant.set_continuous_states(&[0.0, 0.0, 0.0]), fmi2Error);
    assert_eq!(plant.set_time(f64::INFINITY), fmi2Error);
    let mut dx = [0.0; 5];
    // SAFETY: `c` is live and `dx` holds 5 elements.
    assert_eq!(unsafe { fmi2GetDerivatives(plant.c, dx.as_mut_ptr(), 5) }, fmi2Error);
    // SAFETY: `c` is live; nx = 4 with a NULL array.
    assert_eq!(unsafe { fmi2GetContinuousStates(plant.c, std::ptr::null_mut(), 4) }, fmi2Error);
    // SAFETY: `c` is live; one event indicator asked of a model with none.
    assert_eq!(unsafe { fmi2GetEventIndicators(plant.c, dx.as_mut_ptr(), 1) }, fmi2Error);
    assert_eq!(dx, [0.0; 5], "a refused getter writes nothing");
    let messages = errors_since(&plant, start);
    for expected in [
        "fmi2SetContinuousStates: x[1]: dq1 = NaN is invalid",
        "fmi2SetContinuousStates: nx = 3, but FlexibleJoint has 4 continuous states",
        "fmi2SetTime: time INF is not finite",
        "fmi2GetDerivatives: nx = 5, but FlexibleJoint has 4 continuous states",
        "fmi2GetContinuousStates: argument x is NULL",
        "fmi2GetEventIndicators: ni = 1, but FlexibleJoint has 0 event indicators",
    ] {
        assert!(messages.contains(expected), "{expected:?} not in\n{messages}");
    }
    assert_eq!(plant.snapshot().unwrap(), before, "a refused call changed the instance");
}

#[test]
fn a_function_of_the_other_interface_is_refused_by_name() {
    let mut me = Fmu::new_model_exchange("FlexibleJoint");
    me.initialize_model_exchange(0.0, &[]);
    let start = me.log.len();
    assert_eq!(me.step(1e-3), fmi2Error);
    assert!(
        errors_since(&me, start)
            .contains("fmi2DoStep: a co-simulation function, and this instance was made for Model Exchange"),
        "{}",
        errors_since(&me, start)
    );
    let mut cs = Fmu::new("FlexibleJoint");
    cs.initialize(0.0, &[]);
    let start = cs.log.len();
    assert_eq!(cs.set_time(0.5), fmi2Error);
    assert_eq!(cs.enter_event_mode(), fmi2Error);
    let messages = errors_since(&cs, start);
    assert!(
        messages.contains("fmi2SetTime: a Model Exchange function, and this instance was made for co-simulation"),
        "{messages}"
    );
}

#[test]
fn a_tunable_parameter_changes_in_event_mode_not_in_continuous_time_mode() {
    let mut c = Fmu::new_model_exchange("SynergeticController");
    c.initialize_model_exchange(0.0, &[]);
    let start = c.log.len();
    assert_eq!(c.set_reals(&[("K", -2.0)]), fmi2Error);
    assert!(errors_since(&c, start).contains("K is a tunable parameter, which can be set in event mode"));
    assert_eq!(c.enter_event_mode(), fmi2OK);
    assert_eq!(c.set_reals(&[("K", -2.0)]), fmi2OK);
}

#[test]
fn an_fmu_state_restores_the_states_and_the_sample_clock_in_model_exchange() {
    let mut plant = Fmu::new_model_exchange("FlexibleJoint");
    plant.initialize_model_exchange(0.0, &[("q1_0", 0.3)]);
    plant.euler(0.1, 1e-4);
    let saved = plant.snapshot().unwrap();
    let at_save = (plant.time, plant.continuous_states());
    plant.euler(0.2, 1e-4);
    let (status, state) = deserialize(&plant, &saved);
    assert_eq!(status, fmi2OK);
    // SAFETY: `state` is an FMU state of this instance.
    assert_eq!(unsafe { fmi2SetFMUstate(plant.c, state) }, fmi2OK);
    assert_eq!(plant.state(), InstanceState::ContinuousTimeMode);
    assert_eq!(plant.continuous_states(), at_save.1);
    // A Model Exchange state does not restore into a co-simulation instance.
    let cs = Fmu::new("FlexibleJoint");
    let (status, _) = deserialize(&cs, &saved);
    assert_eq!(status, fmi2Error);
    let refusal = errors_since(&cs, 0);
    assert!(refusal.contains("the FMU state is in state continuous-time mode of Model Exchange"), "{refusal}");

    // The sampled controller's clock travels in its FMU state.
    let mut c = Fmu::new_model_exchange("SlidingModeController");
    assert_eq!(c.initialize_model_exchange(0.0, &[("Ts", 0.01)]), Some(0.01));
    let saved = c.snapshot().unwrap();
    assert_eq!(c.set_time(0.01), fmi2OK);
    assert_eq!(c.enter_event_mode(), fmi2OK);
    assert_eq!(c.new_discrete_states().1, Some(0.02));
    let (status, state) = deserialize(&c, &saved);
    assert_eq!(status, fmi2OK);
    // SAFETY: `state` is an FMU state of this instance.
    assert_eq!(unsafe { fmi2SetFMUstate(c.c, state) }, fmi2OK);
    assert_eq!(c.set_time(0.01), fmi2OK);
    assert_eq!(c.enter_event_mode(), fmi2OK);
    assert_eq!(c.new_discrete_states().1, Some(0.02), "the instant 0.01 was still to sample");
}

/// Deserializes `bytes` into a new FMU state of `fmu`.
fn deserialize(fmu: &Fmu, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
    let mut state = std::ptr::null_mut();
    // SAFETY: `c` is live; `bytes` holds its length; `state` is writable.
    let status = unsafe { fmi2DeSerializeFMUstate(fmu.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut state) };
    (status, state)
}
