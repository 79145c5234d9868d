//! The `SynergeticController` FMU: the ADAR law on serial invariant
//! manifolds (`DERIVATION.md` §1), optionally sampled and held.

use super::common::*;
use crate::control::{OuterManifold, ReferenceSample, SampleClock, SynergeticController, SynergeticGains};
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
        Psi3 = Variable::real("psi3", "Outer manifold psi3 (paper: x2 - K (x1 - xd); exact tracking: (x2 - xd') - K (x1 - xd))")
            .feedthrough_output().unit("rad/s"),
        Psi2 = Variable::real("psi2", "Middle manifold psi2 = x3 - phi2").feedthrough_output().unit("rad"),
        S1 = Variable::real("s1", "Inner manifold s1 = x4 - phi1").feedthrough_output().unit("rad/s"),
        K = Variable::real("K", "Gain of the outer manifold (e1' = K e1 on it)").parameter(-31.0).below(0.0).unit("1/s"),
        T1 = Variable::real("T1", "Time constant of s1").parameter(0.2).above(0.0).unit("s"),
        T2 = Variable::real("T2", "Time constant of psi2").parameter(0.2).above(0.0).unit("s"),
        T3 = Variable::real("T3", "Time constant of psi3").parameter(0.3).above(0.0).unit("s"),
        ExactTracking = Variable::boolean(
            "exact_tracking",
            "false: the paper's outer manifold psi3 = x2 - K (x1 - xd), which lags a moving reference; \
             true: psi3 = (x2 - xd') - K (x1 - xd), which tracks it exactly"
        ).parameter(0.0).fixed(),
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
    name: "SynergeticController",
    description: "Synergetic (ADAR) controller on serial invariant manifolds for a flexible joint",
    variables: Var::VARIABLES,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-3 },
    documentation_html: include_str!("synergetic_controller.html"),
    create: || Box::new(SynergeticModel { clock: SampleClock::new(0.0, 0.0) }),
};

struct SynergeticModel {
    clock: SampleClock,
}

fn controller(values: &Values) -> SynergeticController {
    SynergeticController {
        gains: SynergeticGains { k: values[Var::K], t1: values[Var::T1], t2: values[Var::T2], t3: values[Var::T3] },
        manifold: if values.boolean(Var::ExactTracking) { OuterManifold::ExactTracking } else { OuterManifold::Paper },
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

impl Model for SynergeticModel {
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
            values[Var::Psi3] = out.psi3;
            values[Var::Psi2] = out.psi2;
            values[Var::S1] = out.s1;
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
