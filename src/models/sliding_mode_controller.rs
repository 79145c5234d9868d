//! The `SlidingModeController` FMU: the classical sliding mode law with a
//! sat() boundary layer (`DERIVATION.md` §2), optionally sampled and held.

use super::common::*;
use crate::control::{ReferenceSample, SampleClock, SlidingModeController, SlidingModeGains};
use crate::declare_variables;
use crate::fmi2::model::DefaultExperiment;
use crate::fmi2::{Model, ModelSpec, Values, Variable};
use crate::physics::{FlexibleJointParams, State};

declare_variables! {
    pub enum Var {
        Q1 = MEASURED_Q1,
        Dq1 = MEASURED_DQ1,
        Q2 = MEASURED_Q2,
        Dq2 = MEASURED_DQ2,
        Xd = REFERENCE_XD,
        Dxd = REFERENCE_DXD,
        D2xd = REFERENCE_D2XD,
        D3xd = REFERENCE_D3XD,
        D4xd = REFERENCE_D4XD,
        Tau = TORQUE,
        TauCmd = TORQUE_COMMAND,
        Sigma = Variable::real("sigma", "Sliding variable sigma = alpha1 e1 + alpha2 e2 + alpha3 e3 + e4")
            .feedthrough_output().unit("rad/s3"),
        Alpha1 = Variable::real("alpha1", "Coefficient of e1 in sigma").parameter(27.0).above(0.0).unit("1/s3"),
        Alpha2 = Variable::real("alpha2", "Coefficient of e2 in sigma").parameter(27.0).above(0.0).unit("1/s2"),
        Alpha3 = Variable::real("alpha3", "Coefficient of e3 in sigma; s^3 + alpha3 s^2 + alpha2 s + alpha1 must be Hurwitz")
            .parameter(9.0).above(0.0).unit("1/s"),
        Gamma = Variable::real("Gamma", "Reaching gain: sigma' = -Gamma sat(sigma / Phi)").parameter(1040.0).above(0.0).unit("rad/s4"),
        Phi = Variable::real("Phi", "Boundary-layer width of sat(sigma / Phi)").parameter(1.0).above(0.0).unit("rad/s3"),
        TauMax = TORQUE_LIMIT,
        Ts = SAMPLE_PERIOD,
        M = MODEL_M,
        L = MODEL_L,
        G = MODEL_G,
        I = MODEL_I,
        J = MODEL_J,
        Stiffness = MODEL_K,
    }
}

pub static SPEC: ModelSpec = ModelSpec {
    name: "SlidingModeController",
    description: "Classical sliding mode controller with a boundary layer for a flexible joint",
    variables: Var::VARIABLES,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-3 },
    documentation_html: include_str!("sliding_mode_controller.html"),
    create: || Box::new(SlidingModeModel { clock: SampleClock::new(0.0, 0.0) }),
};

struct SlidingModeModel {
    clock: SampleClock,
}

fn controller(values: &Values) -> SlidingModeController {
    SlidingModeController {
        gains: SlidingModeGains {
            alpha1: values[Var::Alpha1],
            alpha2: values[Var::Alpha2],
            alpha3: values[Var::Alpha3],
            gamma: values[Var::Gamma],
            phi: values[Var::Phi],
        },
        model: FlexibleJointParams {
            m: values[Var::M],
            l: values[Var::L],
            g: values[Var::G],
            link_inertia: values[Var::I],
            motor_inertia: values[Var::J],
            stiffness: values[Var::Stiffness],
        },
        tau_max: values[Var::TauMax],
    }
}

fn measured_state(values: &Values) -> State {
    [values[Var::Q1], values[Var::Dq1], values[Var::Q2], values[Var::Dq2]]
}

fn reference(values: &Values) -> ReferenceSample {
    ReferenceSample {
        xd: values[Var::Xd],
        dxd: values[Var::Dxd],
        d2xd: values[Var::D2xd],
        d3xd: values[Var::D3xd],
        d4xd: values[Var::D4xd],
    }
}

impl Model for SlidingModeModel {
    fn validate(&self, values: &Values) -> Result<(), String> {
        controller(values).validate()
    }

    fn initialize(&mut self, values: &mut Values, time: f64) {
        self.clock = SampleClock::new(values[Var::Ts], time);
    }

    fn update_outputs(&mut self, values: &mut Values, time: f64) {
        if self.clock.is_sample_due(time) {
            let out = controller(values).compute(&measured_state(values), &reference(values));
            values[Var::Tau] = out.tau;
            values[Var::TauCmd] = out.tau_cmd;
            values[Var::Sigma] = out.sigma;
        }
    }

    fn do_step(&mut self, _values: &mut Values, time: f64, _step: f64) -> Result<(), String> {
        self.clock.leave(time);
        Ok(())
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        save_clock(&self.clock, out);
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.clock = restore_clock(bytes)?;
        Ok(())
    }
}
