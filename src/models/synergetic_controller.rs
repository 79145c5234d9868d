//! The `SynergeticController` FMU: the ADAR law on serial invariant
//! manifolds (`docs/DERIVATION.md` §3), optionally sampled and held.

use super::common::*;
use crate::control::{OuterManifold, SynergeticController, SynergeticGains};
use fmi_exporter::declare_variables;
use fmi_exporter::model::DefaultExperiment;
use fmi_exporter::{ModelSpec, Values, Variable};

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
        K = parameter(SynergeticGains::K, "Gain of the outer manifold (e1' = K e1 on it)").unit("1/s"),
        T1 = parameter(SynergeticGains::T1, "Time constant of s1").unit("s"),
        T2 = parameter(SynergeticGains::T2, "Time constant of psi2").unit("s"),
        T3 = parameter(SynergeticGains::T3, "Time constant of psi3").unit("s"),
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
    units: super::units::UNITS,
    provenance: &super::PROVENANCE,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-3 },
    capabilities: fmi_exporter::Capabilities::ALL,
    log_categories: SAMPLED_CONTROLLER_LOG,
    documentation_html: concat!(include_str!("synergetic_controller.html"), include_str!("sampled_controller.html")),
    create: || Box::new(SampledController::<Synergetic>::new()),
};

/// The synergetic law as a controller FMU.
struct Synergetic;

shared_controller_ids!();

#[inline]
fn controller(values: &Values) -> SynergeticController {
    let [k, t1, t2, t3] = values.read([Var::K, Var::T1, Var::T2, Var::T3]);
    SynergeticController {
        gains: SynergeticGains { k, t1, t2, t3 },
        manifold: if values.boolean(Var::ExactTracking) { OuterManifold::ExactTracking } else { OuterManifold::Paper },
        model: MODEL.read(values),
        tau_max: values[Var::TauMax],
    }
}

impl ControlLawFmu for Synergetic {
    type Law = SynergeticController;

    fn law(values: &Values) -> Self::Law {
        controller(values)
    }

    fn sample_period(values: &Values) -> f64 {
        values[Var::Ts]
    }

    fn validate(values: &Values) -> Result<(), String> {
        controller(values).validate()
    }

    const DIFFERENTIABLE_GAINS: &'static [u32] = &[Var::K as u32, Var::T1 as u32, Var::T2 as u32, Var::T3 as u32];

    fn tangent(law: &Self::Law, values: &Values, seed: &Values, tangent: &mut Values) {
        let [k, t1, t2, t3] = seed.read([Var::K, Var::T1, Var::T2, Var::T3]);
        let out = law.tangent(
            &values.read(MEASURED_STATE),
            &reference_sample(values.read(REFERENCE)),
            &input_tangent(seed, MEASURED_STATE, REFERENCE),
            &SynergeticGains { k, t1, t2, t3 },
        );
        tangent[Var::Tau] = out.tau;
        tangent[Var::TauCmd] = out.tau_cmd;
        tangent[Var::Psi3] = out.psi3;
        tangent[Var::Psi2] = out.psi2;
        tangent[Var::S1] = out.s1;
    }

    fn evaluate(law: &Self::Law, values: &mut Values) {
        let out = law.compute(&values.read(MEASURED_STATE), &reference_sample(values.read(REFERENCE)));
        values.write(
            [Var::Tau, Var::TauCmd, Var::Psi3, Var::Psi2, Var::S1],
            [out.tau, out.tau_cmd, out.psi3, out.psi2, out.s1],
        );
    }
}
