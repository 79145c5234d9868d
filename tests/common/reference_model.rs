//! The reference model the random call sequences check the exported
//! functions against (tests/random_calls.rs for FMI 2.0,
//! tests/random_calls_fmi3.rs for FMI 3.0): what an instance holds, which
//! values the declarations accept, which variables may be set when, and
//! when the plant's step fails. Written from the standard and the
//! README's error policy, independently of src/: it uses only the models'
//! variable declarations.

use super::{HUGE_TORQUE, vr};
use fmi_exporter::engine::state::InstanceState;
use fmi_exporter::fmi2::types::*;
use fmi_exporter::{Causality, Initial, ModelSpec, Type, Variability, Variable};

use InstanceState as S;

/// What the instance holds, as far as its observable behaviour goes.
#[derive(Clone, Debug, PartialEq)]
pub struct Predicted {
    pub state: InstanceState,
    pub time: f64,
    pub values: Vec<f64>,
}

impl Predicted {
    pub fn fresh(spec: &ModelSpec) -> Self {
        Predicted {
            state: S::Instantiated,
            time: 0.0,
            values: spec.variables.iter().map(|v| v.start.unwrap_or(0.0)).collect(),
        }
    }
}

/// A declared value check: finite, within min/max (strict where declared
/// exclusive), integral for Integers, 0 or 1 for Booleans.
pub fn valid_value(v: &Variable, x: f64) -> bool {
    let above = v.min.is_none_or(|b| x > b.value || (!b.exclusive && x == b.value));
    let below = v.max.is_none_or(|b| x < b.value || (!b.exclusive && x == b.value));
    let typed = match v.kind {
        Type::Real => true,
        Type::Integer => x.fract() == 0.0,
        Type::Boolean => x == 0.0 || x == 1.0,
    };
    x.is_finite() && above && below && typed
}

pub fn settable(v: &Variable, state: InstanceState) -> bool {
    if v.causality == Causality::Input {
        true
    } else if matches!(state, S::Instantiated | S::InitializationMode) {
        v.initial == Some(Initial::Exact)
    } else {
        v.causality == Causality::Parameter && v.variability == Variability::Tunable
    }
}

/// Initialization gives each state output (the plant's q1..dq2) the value
/// of the parameter it starts from (q1_0..dq2_0).
pub fn start_state_outputs(spec: &ModelSpec, values: &mut [f64]) {
    for v in spec.variables {
        if let Some(name) = v.initial_value_from {
            let parameter = spec.variables.iter().find(|p| p.name == name).expect("declared");
            values[v.value_reference as usize] = values[parameter.value_reference as usize];
        }
    }
}

/// Parameters valid together: of these models only the sliding mode
/// controller has a condition no single range states (Routh-Hurwitz).
pub fn consistent(model: &str, values: &[f64]) -> bool {
    if model != "SlidingModeController" {
        return true;
    }
    let a = |name| values[vr(model, name) as usize];
    let (a1, a2, a3) = (a("alpha1"), a("alpha2"), a("alpha3"));
    a1 > 0.0 && a3 > 0.0 && a3 * a2 > a1
}

/// Values a setter tries on a variable: good ones that keep the plant's
/// integration and the laws finite (so that a step's outcome is
/// predictable), bad ones, and for the plant's inputs and states one that
/// makes the step non-finite.
pub fn value_pool(model: &str, v: &Variable) -> Vec<f64> {
    let plant_state =
        model == "FlexibleJoint" && ["tau", "tau_ext", "q1_0", "dq1_0", "q2_0", "dq2_0"].contains(&v.name);
    match v.kind {
        Type::Integer => vec![0.0, 1.0, 2.0, 3.0, -1.0, i32::MIN as f64],
        Type::Boolean => vec![0.0, 1.0, 2.0],
        Type::Real if plant_state => vec![0.5, -2.0, 10.0, HUGE_TORQUE, f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
        Type::Real if v.name == "max_step" => vec![1e-3, 5e-4, 1e-300, 2.0, 0.0, f64::NAN],
        Type::Real if v.name == "Ts" => vec![0.0, 0.005, 1e-3, -1.0, f64::NAN],
        Type::Real if v.name == "alpha1" => vec![27.0, 1000.0, 0.5, -1.0, f64::NAN],
        // Controllers' inputs stay where the laws are finite: an input like
        // 1e308 makes them overflow, which this reference model does not
        // predict (the refusal that follows is tested on its own in
        // tests/fmu_state.rs and fmu-tests/test_controllers.py).
        Type::Real if v.causality == Causality::Input => vec![0.5, -2.0, 10.0, 1e3, f64::NAN, f64::INFINITY],
        Type::Real => {
            let s = v.start.unwrap_or(0.0);
            let (a, b) = if s == 0.0 { (0.5, -0.5) } else { (1.5 * s, 0.5 * s) };
            vec![s, a, b, 0.0, -1.0, f64::NAN, f64::INFINITY]
        }
    }
}

/// What fmi2DoStep does on the plant: refuses in bounded time a step of
/// more than 10^7 sub-steps, and fails one whose state goes non-finite
/// (with this test's values: one that starts from a huge input or state).
pub fn plant_step_fails(values: &[f64], h: f64) -> bool {
    let x = |name| values[vr("FlexibleJoint", name) as usize];
    let substeps = ((h / x("max_step")) * (1.0 - 1e-12)).ceil().max(1.0);
    // The angles enter the dynamics through sin q1 (always finite) and the
    // spring torque k (q1 - q2): equal huge angles leave the step finite.
    let huge =
        ["tau", "tau_ext", "dq1", "dq2"].iter().any(|n| x(n).abs() >= 1e300) || (x("q1") - x("q2")).abs() >= 1e300;
    substeps > 1e7 || huge
}

/// What fmi2DoStep does on the drive: refuses a step of more than 10^7
/// sub-steps (its inputs in this test's pools keep it finite).
pub fn drive_step_fails(values: &[f64], h: f64) -> bool {
    let max_step = values[vr("FlexibleJointDrive", "max_step") as usize];
    ((h / max_step) * (1.0 - 1e-12)).ceil().max(1.0) > 1e7
}

/// Whether `vr` is one of the plant's state derivatives and not finite at
/// the predicted state and inputs (a read of it is then refused): with this
/// test's huge inputs and states the right-hand side can overflow.
pub fn plant_derivative_overflows(spec: &ModelSpec, predicted: &Predicted, vr: u32) -> bool {
    let Some(derivative) = spec.variable(vr).filter(|v| spec.name == "FlexibleJoint" && v.derivative_of.is_some())
    else {
        return false;
    };
    let mut values = predicted.values.clone();
    if predicted.state == S::InitializationMode {
        start_state_outputs(spec, &mut values);
    }
    let x = |name: &str| values[vr_of(spec, name) as usize];
    let plant = flexjoint_fmu::physics::FlexibleJointParams {
        m: x("m"),
        l: x("l"),
        g: x("g"),
        link_inertia: x("I"),
        motor_inertia: x("J"),
        stiffness: x("k"),
    };
    let dx = plant.derivative(&[x("q1"), x("dq1"), x("q2"), x("dq2")], x("tau"), x("tau_ext"));
    let index = spec.continuous_states().iter().position(|&(_, d)| d == derivative.value_reference).expect("a state");
    !dx[index].is_finite()
}

pub fn vr_of(spec: &ModelSpec, name: &str) -> u32 {
    spec.variable_named(name).unwrap_or_else(|| panic!("{} has no {name}", spec.name)).value_reference
}

pub const STEP_SIZES: [f64; 12] =
    [1e-3, 1e-3, 1e-3, 0.01, 0.25, 1e-12, 0.0, -1e-3, f64::NAN, f64::INFINITY, 1e300, 5e-3];

/// The letter of a predicted state in the state tables of the sequences
/// ("INCFT": instantiated, initialization mode, step complete / Step Mode,
/// step failed / Step Mode after a discarded step, terminated).
pub fn state_letter(state: InstanceState) -> char {
    match state {
        S::Instantiated => 'I',
        S::InitializationMode => 'N',
        S::StepComplete => 'C',
        S::StepFailed => 'F',
        S::Terminated => 'T',
        other => panic!("the model never predicts state {other:?}"),
    }
}

/// What a setter of `kind` (allowed in the state) does with `received` for
/// `vrs`: the instance's values afterwards, or None if it is refused.
pub fn predict_set(
    spec: &ModelSpec,
    predicted: &Predicted,
    vrs: &[u32],
    received: &[f64],
    kind: Option<Type>,
) -> Option<Vec<f64>> {
    let state = predicted.state;
    let checks = vrs.iter().zip(received).all(|(vr, x)| {
        spec.variable(*vr).is_some_and(|v| Some(v.kind) == kind && settable(v, state) && valid_value(v, *x))
    });
    if !checks {
        return None;
    }
    let mut next = predicted.values.clone();
    let mut parameter = false;
    for (vr, x) in vrs.iter().zip(received) {
        next[*vr as usize] = *x;
        parameter |= spec.variables[*vr as usize].causality == Causality::Parameter;
    }
    (!(parameter && state == S::StepComplete) || consistent(spec.name, &next)).then_some(next)
}

/// The communication point a step operation passes: the host's time, within
/// the documented tolerance of it (docs/USING.md), far from it, or NaN.
pub fn communication_point(t: f64, point: u8) -> (f64, bool) {
    let tolerance = 1e-9 + 1e-12 * t.abs();
    let cp = match point {
        0..=2 => t,
        3 => t + 0.5 * tolerance,
        4 => t + 1.0,
        _ => f64::NAN,
    };
    (cp, cp.is_finite() && (cp - t).abs() <= tolerance)
}

/// What a step (allowed in the state, from a valid communication point
/// `cp`) of `h` does: the status, with `predicted` updated. A discarded step
/// leaves the instance in `after_discard`: FMI 2.0's step failed, or FMI
/// 3.0's Step Mode (the FMU as it was before the call).
pub fn predict_step(
    model: &str,
    predicted: &mut Predicted,
    cp: f64,
    h: f64,
    after_discard: InstanceState,
) -> fmi2Status {
    if !(h > 0.0 && h.is_finite()) {
        fmi2Error
    } else if (model == "FlexibleJoint" && plant_step_fails(&predicted.values, h))
        || (model == "FlexibleJointDrive" && drive_step_fails(&predicted.values, h))
    {
        predicted.state = after_discard;
        fmi2Discard
    } else {
        predicted.time = cp + h;
        fmi2OK
    }
}

// ---------------------------------------------------------------------------
// Model Exchange: what the ME sequences of both standards share

/// The continuous states' values the ME sequences set (finite, huge, not
/// finite), and the times they set.
pub const ME_STATE_VALUES: [f64; 8] = [0.5, -2.0, 10.0, 0.0, 1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
pub const ME_TIMES: [f64; 6] = [1e-3, 0.5, 2.0, -1.0, f64::NAN, f64::INFINITY];

/// One of `items` by a random byte, or None if there is none.
pub fn pick_from<T>(items: &[T], pick: u8) -> Option<&T> {
    (!items.is_empty()).then(|| &items[pick as usize % items.len()])
}

/// The continuous states as an ME instance holds them: in initialization
/// mode they follow their start parameters.
pub fn predicted_continuous_states(spec: &ModelSpec, predicted: &Predicted) -> Vec<f64> {
    let mut values = predicted.values.clone();
    if predicted.state == S::InitializationMode {
        start_state_outputs(spec, &mut values);
    }
    spec.continuous_states().iter().map(|&(s, _)| values[s as usize]).collect()
}

/// Whether a read of all the state derivatives is refused (one of them
/// overflows at the predicted values).
pub fn continuous_derivatives_overflow(spec: &ModelSpec, predicted: &Predicted) -> bool {
    spec.continuous_states().iter().any(|&(_, d)| plant_derivative_overflows(spec, predicted, d))
}

/// The model's inputs, and its tunable Real parameters.
pub fn inputs(spec: &ModelSpec) -> Vec<&Variable> {
    spec.variables.iter().filter(|v| v.causality == Causality::Input).collect()
}

pub fn tunable_reals(spec: &ModelSpec) -> Vec<&Variable> {
    spec.variables.iter().filter(|v| v.variability == Variability::Tunable && v.kind == Type::Real).collect()
}

/// Whether an ME instance takes a tunable parameter set to its own start
/// value (valid alone and together with the others): before and in
/// initialization, and in event mode if the parameters are consistent.
pub fn me_tunable_set_valid(model: &str, predicted: &Predicted) -> bool {
    matches!(predicted.state, S::Instantiated | S::InitializationMode | S::EventMode)
        && (predicted.state != S::EventMode || consistent(model, &predicted.values))
}
