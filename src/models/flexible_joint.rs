//! The `FlexibleJoint` plant FMU: eq. (6) of the paper, integrated with the
//! input torques held over each communication step: by fixed-step RK4
//! (sub-steps of at most `max_step`), or, when the host sets a tolerance in
//! fmi2SetupExperiment, by the error-controlled DOP853 pair
//! (`physics::dop853`), whose memory between steps is this model's state.

use super::common::{PlantParameters, parameter};
use crate::physics::dop853::{LastStep, Memory};
use crate::physics::{Dop853, FlexibleJointParams, Rk4, State};
use fmi_exporter::declare_variables;
use fmi_exporter::engine::snapshot;
use fmi_exporter::model::DefaultExperiment;
use fmi_exporter::{Model, ModelSpec, Values, Variable};

// The initial state: fixed parameters, because hosts that apply parameter
// sets (libcosim, SSP tools) set parameters and inputs, not outputs.
const Q1_0: Variable = Variable::real("q1_0", "Initial link angle q1 at the start time")
    .parameter(0.0)
    .fixed()
    .unit("rad")
    .display_unit("deg");
const DQ1_0: Variable =
    Variable::real("dq1_0", "Initial link angular velocity dq1 at the start time").parameter(0.0).fixed().unit("rad/s");
// The motor's, which the drive FMU (flexible_joint_drive.rs) declares alike.
pub(super) const Q2_0: Variable =
    parameter(FlexibleJointParams::INITIAL_MOTOR_ANGLE, "Initial motor angle q2 at the start time")
        .fixed()
        .unit("rad")
        .display_unit("deg");
pub(super) const DQ2_0: Variable =
    parameter(FlexibleJointParams::INITIAL_MOTOR_VELOCITY, "Initial motor angular velocity dq2 at the start time")
        .fixed()
        .unit("rad/s");

declare_variables! {
    pub enum Var {
        Q1 = Variable::real(Q1_NAME, "Link angle q1 (x1)").state_output(Q1_0.name).unit("rad").display_unit("deg"),
        Dq1 = Variable::real(DQ1_NAME, "Link angular velocity dq1/dt (x2)").state_output(DQ1_0.name).unit("rad/s"),
        Q2 = Variable::real(Q2_NAME, "Motor angle q2 (x3)").state_output(Q2_0.name).unit("rad").display_unit("deg"),
        Dq2 = Variable::real(DQ2_NAME, "Motor angular velocity dq2/dt (x4)").state_output(DQ2_0.name).unit("rad/s"),
        Tau = MOTOR_TORQUE,
        TauExt = Variable::real("tau_ext", "External disturbance torque on the link, held over each step")
            .input(0.0).unit("N.m"),
        M = parameter(FlexibleJointParams::M, "Link mass").unit("kg"),
        L = parameter(FlexibleJointParams::L, "Distance from the joint axis to the link's centre of mass").unit("m"),
        G = parameter(FlexibleJointParams::G, "Gravitational acceleration").unit("m/s2"),
        I = parameter(FlexibleJointParams::LINK_INERTIA, "Link inertia about the joint axis").unit("kg.m2"),
        J = MOTOR_INERTIA,
        K = STIFFNESS,
        MaxStep = parameter(
            Rk4::MAX_STEP,
            "Largest internal RK4 sub-step; each communication step is split into equal sub-steps no longer than this (not used when the host sets a tolerance)"
        ).unit("s").display_unit("ms"),
        Q1Start = Q1_0,
        Dq1Start = DQ1_0,
        Q2Start = Q2_0,
        Dq2Start = DQ2_0,
        // The state derivatives of eq. (6), for Model Exchange hosts (and
        // readable in co-simulation): their order is the state vector's.
        DerQ1 = Variable::real("der(q1)", "Time derivative of q1").derivative_of(Q1_NAME).unit("rad/s"),
        DerDq1 = Variable::real("der(dq1)", "Time derivative of dq1 (link angular acceleration)")
            .derivative_of(DQ1_NAME).unit("rad/s2"),
        DerQ2 = DER_Q2,
        DerDq2 = DER_DQ2,
    }
}

// What the drive FMU declares alike.
pub(super) const MOTOR_INERTIA: Variable =
    parameter(FlexibleJointParams::MOTOR_INERTIA, "Motor rotor inertia").unit("kg.m2");
pub(super) const STIFFNESS: Variable =
    parameter(FlexibleJointParams::STIFFNESS, "Torsional stiffness of the joint").unit("N.m/rad");
/// The motor's torque input, which the drive FMU declares alike.
pub(super) const MOTOR_TORQUE: Variable =
    Variable::real("tau", "Motor torque applied to the motor shaft, held over each step").input(0.0).unit("N.m");

// The state variables' names, which their derivatives refer to (the drive
// FMU's q1, dq1 inputs and q2, dq2 states carry the same names).
pub(super) const Q1_NAME: &str = "q1";
pub(super) const DQ1_NAME: &str = "dq1";
pub(super) const Q2_NAME: &str = "q2";
pub(super) const DQ2_NAME: &str = "dq2";
/// The motor's state derivatives, which the drive FMU declares alike.
pub(super) const DER_Q2: Variable =
    Variable::real("der(q2)", "Time derivative of q2").derivative_of(Q2_NAME).unit("rad/s");
pub(super) const DER_DQ2: Variable = Variable::real("der(dq2)", "Time derivative of dq2 (motor angular acceleration)")
    .derivative_of(DQ2_NAME)
    .unit("rad/s2");

pub static SPEC: ModelSpec = ModelSpec {
    name: "FlexibleJoint",
    description: "Single flexible-joint manipulator (link and motor coupled by a torsion spring), torque-driven",
    variables: Var::VARIABLES,
    units: super::units::UNITS,
    provenance: &super::PROVENANCE,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-3 },
    capabilities: fmi_exporter::Capabilities::ALL,
    log_categories: &[],
    documentation_html: include_str!("flexible_joint.html"),
    create: || Box::new(FlexibleJointModel::new()),
};

/// The plant's state is in the outputs q1..dq2 (which the exporter starts
/// from q1_0..dq2_0 in initialization). Without a tolerance the model holds
/// nothing else; with one, it holds the error-controlled integrator's memory
/// (step-size proposal, last internal step) and what the last step was
/// computed with, to tell whether the next may continue it.
struct FlexibleJointModel {
    /// The host's relative tolerance, if it set one.
    tolerance: Option<f64>,
    memory: Memory,
    /// tau, tau_ext and the plant's parameters of the last step, if any.
    last_inputs: Option<StepInputs>,
    /// The plant and the RK4 integrator of the current parameters
    /// (`parameters_changed`, which the exporter calls before any step).
    plant: FlexibleJointParams,
    rk4: Rk4,
}

impl FlexibleJointModel {
    fn new() -> Self {
        FlexibleJointModel {
            tolerance: None,
            memory: Memory::default(),
            last_inputs: None,
            plant: FlexibleJointParams::PAPER,
            rk4: Rk4 { max_step: Rk4::MAX_STEP.default },
        }
    }
}

/// What the right-hand side of a step depends on besides the state.
type StepInputs = [f64; 8];

fn step_inputs(values: &Values) -> StepInputs {
    let p = params(values);
    [values[Var::Tau], values[Var::TauExt], p.m, p.l, p.g, p.link_inertia, p.motor_inertia, p.stiffness]
}

/// `Memory` as plain data for the FMU state: (proposed step, last step as
/// (t0, t1, y0, y1, crossed, f1, dense)).
type LastStepParts = (f64, f64, State, State, bool, State, [State; 7]);
type SavedState = (Option<f64>, f64, Option<LastStepParts>, Option<StepInputs>);

const STATE: [Var; 4] = [Var::Q1, Var::Dq1, Var::Q2, Var::Dq2];
/// The derivatives of STATE, in its order.
const DERIVATIVE: [Var; 4] = [Var::DerQ1, Var::DerDq1, Var::DerQ2, Var::DerDq2];
/// The parameters of the initial state, in the order of STATE.
pub const INITIAL_STATE: [Var; 4] = [Var::Q1Start, Var::Dq1Start, Var::Q2Start, Var::Dq2Start];

const PARAMETERS: PlantParameters<Var> =
    PlantParameters { m: Var::M, l: Var::L, g: Var::G, link_inertia: Var::I, motor_inertia: Var::J, stiffness: Var::K };

#[inline]
fn params(values: &Values) -> FlexibleJointParams {
    PARAMETERS.read(values)
}

/// Computes the state derivatives from the state and inputs in the store,
/// for `plant` (that of the current parameters).
fn store_derivatives(plant: &FlexibleJointParams, values: &mut Values) {
    let x: State = values.read(STATE);
    let [tau, tau_ext] = values.read([Var::Tau, Var::TauExt]);
    let dx = plant.derivative(&x, tau, tau_ext);
    values.write(DERIVATIVE, dx);
}

impl Model for FlexibleJointModel {
    /// The outputs are the state, which the step updates. The state
    /// derivatives are left to `update_outputs`, which the exporter calls
    /// only when one is read: a co-simulation step costs no extra
    /// right-hand side.
    fn outputs_current_after_step(&self) -> bool {
        true
    }

    /// The derivatives follow the state and the inputs.
    fn update_outputs(&mut self, values: &mut Values, _time: f64) {
        store_derivatives(&self.plant, values);
    }

    fn validate(&self, values: &Values) -> Result<(), String> {
        params(values).validate()
    }

    fn setup_experiment(&mut self, tolerance: Option<f64>) -> Result<(), String> {
        if let Some(tolerance) = tolerance
            && !(tolerance > 0.0 && tolerance.is_finite())
        {
            return Err(format!(
                "tolerance {} is not a positive finite relative tolerance",
                crate::numbers::Compact(tolerance)
            ));
        }
        self.tolerance = tolerance;
        Ok(())
    }

    /// The outputs are the states themselves: the identity in the states,
    /// no feedthrough from the torques. The derivatives follow the plant's
    /// Jacobian (`FlexibleJointParams::jacobian`) in the states and both
    /// torques.
    fn directional_derivative(
        &self,
        values: &Values,
        _time: f64,
        seed: &Values,
        tangent: &mut Values,
    ) -> Result<(), String> {
        for id in STATE {
            tangent[id] = seed[id];
        }
        let jacobian = params(values).jacobian(&values.read(STATE));
        let rates = jacobian.apply(&seed.read(STATE), seed[Var::Tau], seed[Var::TauExt]);
        for (id, rate) in DERIVATIVE.into_iter().zip(rates) {
            tangent[id] = rate;
        }
        Ok(())
    }

    fn parameters_changed(&mut self, values: &Values) {
        self.plant = params(values);
        self.rk4 = Rk4 { max_step: values[Var::MaxStep] };
    }

    fn do_step(&mut self, values: &mut Values, time: f64, step: f64) -> Result<(), String> {
        let plant = self.plant;
        let [tau, tau_ext] = values.read([Var::Tau, Var::TauExt]);
        let mut x: State = values.read(STATE);
        let rhs = |s: &State| plant.derivative(s, tau, tau_ext);
        match self.tolerance {
            None => self.rk4.step(&mut x, step, rhs).map_err(|e| e.to_string())?,
            Some(tolerance) => {
                let inputs = step_inputs(values);
                let unchanged = self.last_inputs == Some(inputs);
                // Dop853::step changes nothing on error.
                Dop853::for_run_tolerance(tolerance)
                    .step(&mut self.memory, &mut x, time, step, unchanged, rhs)
                    .map_err(|e| e.to_string())?;
                self.last_inputs = Some(inputs);
            }
        }
        values.write(STATE, x);
        Ok(())
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        let last = self.memory.last_step.map(|l| (l.t0, l.t1, l.y0, l.y1, l.crossed, l.f1, l.dense));
        let saved: SavedState = (self.tolerance, self.memory.proposed_step, last, self.last_inputs);
        snapshot::append(&saved, out);
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let (tolerance, proposed_step, last, last_inputs): SavedState = snapshot::read(bytes, "the plant's state")?;
        let last_step =
            last.map(|(t0, t1, y0, y1, crossed, f1, dense)| LastStep { t0, t1, y0, y1, crossed, f1, dense });
        let memory = Memory { proposed_step, last_step };
        let tolerance_ok = tolerance.is_none_or(|t| t > 0.0 && t.is_finite());
        let inputs_ok = last_inputs.is_none_or(|i| i.iter().all(|v| v.is_finite()));
        if !(tolerance_ok && inputs_ok && memory.is_consistent()) {
            return Err("the plant's integrator state in the FMU state is malformed".into());
        }
        (self.tolerance, self.memory, self.last_inputs) = (tolerance, memory, last_inputs);
        Ok(())
    }
}
