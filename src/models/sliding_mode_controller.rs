//! The `SlidingModeController` FMU: the classical sliding mode law with a
//! sat() boundary layer (`docs/DERIVATION.md` §4), optionally sampled and held.

use super::common::*;
use crate::control::{SlidingModeController, SlidingModeGains};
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
        Sigma = Variable::real("sigma", "Sliding variable sigma = alpha1 e1 + alpha2 e2 + alpha3 e3 + e4")
            .feedthrough_output().unit("rad/s3"),
        Alpha1 = parameter(SlidingModeGains::ALPHA1, "Coefficient of e1 in sigma").unit("1/s3"),
        Alpha2 = parameter(SlidingModeGains::ALPHA2, "Coefficient of e2 in sigma").unit("1/s2"),
        Alpha3 = parameter(SlidingModeGains::ALPHA3, "Coefficient of e3 in sigma; s^3 + alpha3 s^2 + alpha2 s + alpha1 must be Hurwitz")
            .unit("1/s"),
        Gamma = parameter(SlidingModeGains::GAMMA, "Reaching gain: sigma' = -Gamma sat(sigma / Phi)").unit("rad/s4"),
        Phi = parameter(SlidingModeGains::PHI, "Boundary-layer width of sat(sigma / Phi)").unit("rad/s3"),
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
    units: super::units::UNITS,
    provenance: &super::PROVENANCE,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-3 },
    capabilities: fmi_exporter::Capabilities::ALL,
    log_categories: SAMPLED_CONTROLLER_LOG,
    documentation_html: concat!(include_str!("sliding_mode_controller.html"), include_str!("sampled_controller.html")),
    create: || Box::new(SampledController::<SlidingMode>::new()),
};

/// The sliding mode law as a controller FMU.
struct SlidingMode;

shared_controller_ids!();

#[inline]
fn controller(values: &Values) -> SlidingModeController {
    let [alpha1, alpha2, alpha3, gamma, phi] =
        values.read([Var::Alpha1, Var::Alpha2, Var::Alpha3, Var::Gamma, Var::Phi]);
    SlidingModeController {
        gains: SlidingModeGains { alpha1, alpha2, alpha3, gamma, phi },
        model: MODEL.read(values),
        tau_max: values[Var::TauMax],
    }
}

impl ControlLawFmu for SlidingMode {
    type Law = SlidingModeController;

    fn law(values: &Values) -> Self::Law {
        controller(values)
    }

    fn sample_period(values: &Values) -> f64 {
        values[Var::Ts]
    }

    fn validate(values: &Values) -> Result<(), String> {
        controller(values).validate()
    }

    const DIFFERENTIABLE_GAINS: &'static [u32] =
        &[Var::Alpha1 as u32, Var::Alpha2 as u32, Var::Alpha3 as u32, Var::Gamma as u32, Var::Phi as u32];

    fn tangent(law: &Self::Law, values: &Values, seed: &Values, tangent: &mut Values) {
        let [alpha1, alpha2, alpha3, gamma, phi] =
            seed.read([Var::Alpha1, Var::Alpha2, Var::Alpha3, Var::Gamma, Var::Phi]);
        let out = law.tangent(
            &values.read(MEASURED_STATE),
            &reference_sample(values.read(REFERENCE)),
            &input_tangent(seed, MEASURED_STATE, REFERENCE),
            &SlidingModeGains { alpha1, alpha2, alpha3, gamma, phi },
        );
        tangent[Var::Tau] = out.tau;
        tangent[Var::TauCmd] = out.tau_cmd;
        tangent[Var::Sigma] = out.sigma;
    }

    fn evaluate(law: &Self::Law, values: &mut Values) {
        let out = law.compute(&values.read(MEASURED_STATE), &reference_sample(values.read(REFERENCE)));
        values.write([Var::Tau, Var::TauCmd, Var::Sigma], [out.tau, out.tau_cmd, out.sigma]);
    }
}
