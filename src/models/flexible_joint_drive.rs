//! The `FlexibleJointDrive` FMU: the plant's motor rotor and torsion spring
//! (`physics::drive`) for a host that carries the link in its own model (a
//! multibody arm): it takes the motor torque and the link's motion, and
//! gives the torque the spring puts on the link. Integrated by fixed-step
//! RK4 with the inputs held over each communication step.

use super::common::parameter;
use super::flexible_joint::{
    DER_DQ2, DER_Q2, DQ1_NAME, DQ2_0, DQ2_NAME, MOTOR_INERTIA, MOTOR_TORQUE, Q1_NAME, Q2_0, Q2_NAME, STIFFNESS,
};
use crate::physics::{DriveParams, DriveState, LinkMotion, Rk4};
use fmi_exporter::declare_variables;
use fmi_exporter::model::DefaultExperiment;
use fmi_exporter::{Model, ModelSpec, Values, Variable};

declare_variables! {
    pub enum Var {
        Q2 = Variable::real(Q2_NAME, "Motor angle q2").state_output(Q2_0.name).unit("rad").display_unit("deg"),
        Dq2 = Variable::real(DQ2_NAME, "Motor angular velocity dq2/dt").state_output(DQ2_0.name).unit("rad/s"),
        TauSpring = Variable::real(
            "tau_spring",
            "Torque the spring puts on the link: k (q2 - q1) + d (dq2 - dq1); the rotor feels its opposite"
        ).output_of(&[Q1_NAME, DQ1_NAME, Q2_NAME, DQ2_NAME]).unit("N.m"),
        Tau = MOTOR_TORQUE,
        Q1 = Variable::real(Q1_NAME, "Link angle q1, from the model that carries the link, held over each step")
            .input(0.0).unit("rad").display_unit("deg"),
        Dq1 = Variable::real(DQ1_NAME, "Link angular velocity dq1/dt, from the model that carries the link, held over each step")
            .input(0.0).unit("rad/s"),
        J = MOTOR_INERTIA,
        K = STIFFNESS,
        D = parameter(DriveParams::DAMPING, "Viscous damping of the spring, between rotor and link (none in the paper)")
            .unit("N.m.s/rad"),
        MaxStep = parameter(
            Rk4::MAX_STEP,
            "Largest internal RK4 sub-step; each communication step is split into equal sub-steps no longer than this"
        ).unit("s").display_unit("ms"),
        Q2Start = Q2_0,
        Dq2Start = DQ2_0,
        DerQ2 = DER_Q2,
        DerDq2 = DER_DQ2,
    }
}

pub static SPEC: ModelSpec = ModelSpec {
    name: "FlexibleJointDrive",
    description: "Motor rotor and torsion spring of a flexible joint, torque-driven, for a host that models the link",
    variables: Var::VARIABLES,
    units: super::units::UNITS,
    provenance: &super::PROVENANCE,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-3 },
    capabilities: fmi_exporter::Capabilities::ALL,
    log_categories: &[],
    documentation_html: include_str!("flexible_joint_drive.html"),
    create: || Box::new(DriveModel { drive: DriveParams::PAPER, rk4: Rk4 { max_step: Rk4::MAX_STEP.default } }),
};

/// The drive keeps its state in the outputs q2, dq2 (started from q2_0,
/// dq2_0 in initialization); itself it holds only what the parameters give.
struct DriveModel {
    /// The drive and the integrator of the current parameters
    /// (`parameters_changed`, which the exporter calls before any step).
    drive: DriveParams,
    rk4: Rk4,
}

const STATE: [Var; 2] = [Var::Q2, Var::Dq2];
const DERIVATIVE: [Var; 2] = [Var::DerQ2, Var::DerDq2];
/// The inputs in the order of `DriveJacobian`'s columns.
const INPUTS: [Var; 3] = [Var::Tau, Var::Q1, Var::Dq1];

fn params(values: &Values) -> DriveParams {
    let [motor_inertia, stiffness, damping] = values.read([Var::J, Var::K, Var::D]);
    DriveParams { motor_inertia, stiffness, damping }
}

fn link(values: &Values) -> LinkMotion {
    let [q1, dq1] = values.read([Var::Q1, Var::Dq1]);
    LinkMotion { q1, dq1 }
}

impl Model for DriveModel {
    /// The step leaves the spring torque computed at its end (the inputs
    /// are those held over it); the derivatives wait until one is read.
    fn outputs_current_after_step(&self) -> bool {
        true
    }

    /// The spring torque and the derivatives follow the state and inputs.
    fn update_outputs(&mut self, values: &mut Values, _time: f64) {
        let (x, tau, link) = (values.read(STATE), values[Var::Tau], link(values));
        values[Var::TauSpring] = self.drive.spring_torque(&x, link);
        values.write(DERIVATIVE, self.drive.derivative(&x, tau, link));
    }

    fn validate(&self, values: &Values) -> Result<(), String> {
        params(values).validate()
    }

    fn parameters_changed(&mut self, values: &Values) {
        self.drive = params(values);
        self.rk4 = Rk4 { max_step: values[Var::MaxStep] };
    }

    /// q2 and dq2 are the states (identity); tau_spring and the derivatives
    /// follow the drive's constant Jacobian in the states and all three
    /// inputs (tau_spring directly in q1 and dq1, not in tau).
    fn directional_derivative(
        &self,
        _values: &Values,
        _time: f64,
        seed: &Values,
        tangent: &mut Values,
    ) -> Result<(), String> {
        let dx: DriveState = seed.read(STATE);
        tangent.write(STATE, dx);
        let (rates, spring) = self.drive.jacobian().apply(&dx, seed.read(INPUTS));
        tangent.write(DERIVATIVE, rates);
        tangent[Var::TauSpring] = spring;
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, _time: f64, step: f64) -> Result<(), String> {
        let (drive, tau, link) = (self.drive, values[Var::Tau], link(values));
        let mut x: DriveState = values.read(STATE);
        self.rk4.step(&mut x, step, |s| drive.derivative(s, tau, link)).map_err(|e| e.to_string())?;
        values.write(STATE, x);
        values[Var::TauSpring] = drive.spring_torque(&x, link);
        Ok(())
    }
}
