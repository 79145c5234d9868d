//! What a discarded step leaves an FMI 3.0 instance, by who refused the
//! step: the two kinds of discard that `Instance::do_step` tells apart, one
//! of which (a model that completes a step with results that are not
//! finite) no model of this project reaches. (FMI 2.0 enters step failed
//! after either: tests/misuse_matrix.rs and tests/random_calls.rs.)

use super::standard::FMI3;
use super::types::*;
use crate::engine::instance::{Instance, LogCallback, Logger};
use crate::engine::state::{Function, InstanceState};
use crate::model::test_support::spec;
use crate::{Interface, Model, ModelSpec, Values, Variable};
use std::cell::RefCell;

crate::declare_variables! {
    enum Var {
        Y = Variable::real("y", "an output the step computes").computed_output(),
    }
}

/// Refuses every step, changing nothing.
struct Refusing;
impl Model for Refusing {
    fn do_step(&mut self, _: &mut Values, _: f64, _: f64) -> Result<(), String> {
        Err("the model refused the step".into())
    }
}

/// Completes every step, with a result that is not finite.
struct CompletesWithNaN;
impl Model for CompletesWithNaN {
    fn do_step(&mut self, values: &mut Values, _: f64, _: f64) -> Result<(), String> {
        values[Var::Y] = f64::NAN;
        Ok(())
    }
}

thread_local! {
    static MESSAGES: RefCell<Vec<(fmi3Status, String)>> = const { RefCell::new(Vec::new()) };
}

fn text(message: fmi3String) -> String {
    // SAFETY: the instance passes NUL-terminated strings.
    unsafe { std::ffi::CStr::from_ptr(message) }.to_string_lossy().into_owned()
}

unsafe extern "C" fn fmi3_logger(_: fmi3InstanceEnvironment, status: fmi3Status, _: fmi3String, message: fmi3String) {
    MESSAGES.with(|m| m.borrow_mut().push((status, text(message))));
}

/// An FMI 3.0 instance of a model `create` makes, initialized and ready to
/// step from t = 0.
fn stepping(create: fn() -> Box<dyn Model>) -> Instance {
    let spec: &'static ModelSpec = Box::leak(Box::new(ModelSpec { create, ..spec(Var::VARIABLES) }));
    let logger = Logger { callback: LogCallback::Plain(fmi3_logger), environment: std::ptr::null_mut() };
    let mut instance =
        Instance::with_interface(spec, Interface::CoSimulation, &FMI3, "guid".into(), c"i".into(), logger, false);
    assert_eq!(instance.setup_experiment(None, 0.0, None), fmi3OK);
    assert_eq!(instance.enter_initialization_mode(), fmi3OK);
    assert_eq!(instance.exit_initialization_mode(), fmi3OK);
    assert_eq!(instance.state, InstanceState::StepComplete);
    MESSAGES.with(|m| m.borrow_mut().clear());
    instance
}

fn last_message() -> (fmi3Status, String) {
    MESSAGES.with(|m| m.borrow().last().cloned()).expect("a message")
}

#[test]
fn fmi3_a_step_the_model_refused_leaves_the_instance_in_step_mode_to_step_again() {
    let mut instance = stepping(|| Box::new(Refusing));
    let y = instance.values[Var::Y];
    for _ in 0..2 {
        assert_eq!(instance.do_step(0.0, 0.1), fmi3Discard);
        assert_eq!(instance.state, InstanceState::StepComplete, "as it was: Step Mode");
        assert_eq!((instance.time(), instance.last_successful_time()), (0.0, 0.0));
        assert_eq!(instance.values[Var::Y].to_bits(), y.to_bits());
        let (status, message) = last_message();
        assert_eq!(status, fmi3Discard);
        assert!(message.contains("the model refused the step") && message.contains("step again"), "{message}");
    }
}

#[test]
fn fmi3_a_step_the_model_completed_with_a_nan_is_an_error_and_waits_for_a_restore() {
    let mut instance = stepping(|| Box::new(CompletesWithNaN));
    let y = instance.values[Var::Y];
    assert_eq!(instance.do_step(0.0, 0.1), fmi3Error);
    assert_eq!(instance.state, InstanceState::StepFailed);
    assert_eq!(instance.time(), 0.0);
    assert_eq!(instance.values[Var::Y].to_bits(), y.to_bits(), "the values at t = 0 are kept");
    let (status, message) = last_message();
    assert_eq!(status, fmi3Error);
    // The FMI 3.0 logger hears FMI 3.0's names.
    assert!(message.starts_with("fmi3DoStep: the step from t = 0 by 0.1 failed"), "{message}");
    assert!(message.contains(&format!("{} cannot be computed", Var::Y.name())), "{message}");
    assert!(message.contains("may not be as it was") && message.contains("fmi3SetFMUState"), "{message}");
    assert!(!instance.allows(Function::DoStep) && !instance.allows(Function::SetReal));
    assert!(instance.allows(Function::SetFMUstate) && instance.allows(Function::Reset));
}
