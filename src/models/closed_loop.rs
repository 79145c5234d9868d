//! The closed loop Reference -> controller -> FlexibleJoint as SSP systems:
//! one per controller and case of the paper (section 4), packaged next to
//! the FMUs. Every name comes from the models' declarations.

use super::common::{
    MEASURED_DQ1, MEASURED_DQ2, MEASURED_Q1, MEASURED_Q2, REFERENCE_D2XD, REFERENCE_D3XD, REFERENCE_D4XD,
    REFERENCE_DXD, REFERENCE_XD, TORQUE,
};
use super::{flexible_joint as plant, reference, sliding_mode_controller, synergetic_controller};
use crate::ssp::{Component, Connection, Endpoint, ParameterSet, ParameterValue, System};
use fmi_exporter::model::DefaultExperiment;
use fmi_exporter::{ModelSpec, Variable};

/// Instance names of the three components.
pub const REFERENCE: &str = "reference";
pub const CONTROLLER: &str = "controller";
pub const PLANT: &str = "plant";

/// The communication step of the paper's simulations.
pub const COMMUNICATION_STEP: f64 = 1e-3;

/// A controller FMU and the short name its SSP files carry.
pub struct ControllerChoice {
    pub label: &'static str,
    pub model: &'static ModelSpec,
}

pub const CONTROLLERS: [ControllerChoice; 2] = [
    ControllerChoice { label: "Synergetic", model: &synergetic_controller::SPEC },
    ControllerChoice { label: "SlidingMode", model: &sliding_mode_controller::SPEC },
];

/// One test case of the paper: the plant's initial state (its parameters
/// q1_0..dq2_0) and the reference (the controllers keep their defaults,
/// which are the paper's gains).
pub struct Case {
    pub name: &'static str,
    pub description: &'static str,
    pub stop_time: f64,
    /// q1, dq1, q2, dq2 at t = 0.
    pub initial_state: [f64; 4],
    pub reference: &'static [(reference::Var, f64)],
}

/// The paper's initial state x0 = (q1, dq1, q2, dq2), of case 1.
pub const PAPER_INITIAL_STATE: [f64; 4] = [0.3, 0.5, 0.3, 0.5];

pub const CASES: [Case; 2] = [
    Case {
        name: "regulation",
        description: "Case 1 of the paper: from x0 = (0.3, 0.5, 0.3, 0.5) to the origin",
        stop_time: 10.0,
        initial_state: PAPER_INITIAL_STATE,
        reference: &[(reference::Var::Shape, reference::SHAPE_CONSTANT as f64), (reference::Var::Value, 0.0)],
    },
    Case {
        name: "tracking",
        description: "Case 2 of the paper: q1 follows sin(0.5 t), starting at rest",
        stop_time: 20.0,
        initial_state: [0.0; 4],
        reference: &[
            (reference::Var::Shape, reference::SHAPE_SINE as f64),
            (reference::Var::Amplitude, 1.0),
            (reference::Var::Omega, 0.5),
            (reference::Var::Phase, 0.0),
            (reference::Var::Offset, 0.0),
        ],
    },
];

impl Case {
    /// The case named `name`.
    pub fn named(name: &str) -> &'static Case {
        CASES.iter().find(|case| case.name == name).unwrap_or_else(|| panic!("no case {name}"))
    }

    /// The reference trajectory of the case, as the Reference FMU computes
    /// it from its start values and the case's parameters.
    pub fn trajectory(&self) -> crate::control::Trajectory {
        let mut values = fmi_exporter::Values::from_start_values(reference::SPEC.variables);
        for &(parameter, value) in self.reference {
            values[parameter] = value;
        }
        reference::trajectory(&values)
    }
}

/// Plant outputs and the controller inputs they feed.
const MEASUREMENTS: [(plant::Var, Variable); 4] = [
    (plant::Var::Q1, MEASURED_Q1),
    (plant::Var::Dq1, MEASURED_DQ1),
    (plant::Var::Q2, MEASURED_Q2),
    (plant::Var::Dq2, MEASURED_DQ2),
];

/// Reference outputs and the controller inputs they feed.
const REFERENCE_SIGNALS: [(reference::Var, Variable); 5] = [
    (reference::Var::Xd, REFERENCE_XD),
    (reference::Var::Dxd, REFERENCE_DXD),
    (reference::Var::D2xd, REFERENCE_D2XD),
    (reference::Var::D3xd, REFERENCE_D3XD),
    (reference::Var::D4xd, REFERENCE_D4XD),
];

fn at(component: &'static str, variable: &'static str) -> Endpoint {
    Endpoint { component, variable }
}

/// The SSP file of a controller and case, e.g. `ClosedLoop_Synergetic_regulation.ssp`.
pub fn file_name(controller: &ControllerChoice, case: &Case) -> String {
    format!("ClosedLoop_{}_{}.ssp", controller.label, case.name)
}

pub fn system(controller: &ControllerChoice, case: &Case) -> System {
    let mut connections: Vec<Connection> = MEASUREMENTS
        .iter()
        .map(|(output, input)| Connection { from: at(PLANT, output.name()), to: at(CONTROLLER, input.name) })
        .collect();
    connections.extend(
        REFERENCE_SIGNALS
            .iter()
            .map(|(output, input)| Connection { from: at(REFERENCE, output.name()), to: at(CONTROLLER, input.name) }),
    );
    connections.push(Connection { from: at(CONTROLLER, TORQUE.name), to: at(PLANT, plant::Var::Tau.name()) });

    let state = plant::INITIAL_STATE.iter().zip(case.initial_state);
    let mut values: Vec<ParameterValue> =
        state.map(|(parameter, value)| ParameterValue { target: at(PLANT, parameter.name()), value }).collect();
    values.extend(
        case.reference
            .iter()
            .map(|&(parameter, value)| ParameterValue { target: at(REFERENCE, parameter.name()), value }),
    );

    System {
        name: "ClosedLoop",
        description: format!("Reference -> {} -> FlexibleJoint, the paper's {} case", controller.model.name, case.name),
        components: vec![
            Component { name: REFERENCE, model: &reference::SPEC },
            Component { name: CONTROLLER, model: controller.model },
            Component { name: PLANT, model: &plant::SPEC },
        ],
        connections,
        parameters: ParameterSet { name: case.name, description: case.description, values },
        experiment: DefaultExperiment { start_time: 0.0, stop_time: case.stop_time, step_size: COMMUNICATION_STEP },
    }
}

/// Every closed-loop system with its file name.
pub fn all() -> Vec<(String, System)> {
    CONTROLLERS
        .iter()
        .flat_map(|controller| CASES.iter().map(move |case| (file_name(controller, case), system(controller, case))))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ssp::system_structure_description;
    use fmi_exporter::Causality;

    #[test]
    fn every_system_passes_the_checks_and_feeds_every_controller_input() {
        for (name, system) in all() {
            system.check().unwrap_or_else(|e| panic!("{name}: {e}"));
            let controller = system.components.iter().find(|c| c.name == CONTROLLER).unwrap().model;
            for input in controller.variables.iter().filter(|v| v.causality == Causality::Input) {
                assert!(
                    system.connections.iter().any(|c| c.to == at(CONTROLLER, input.name)),
                    "{name}: controller input {} is not connected",
                    input.name
                );
            }
        }
    }

    #[test]
    fn names_the_files_and_binds_the_cases() {
        let names: Vec<String> = all().into_iter().map(|(name, _)| name).collect();
        assert_eq!(
            names,
            [
                "ClosedLoop_Synergetic_regulation.ssp",
                "ClosedLoop_Synergetic_tracking.ssp",
                "ClosedLoop_SlidingMode_regulation.ssp",
                "ClosedLoop_SlidingMode_tracking.ssp"
            ]
        );
        let ssd = system_structure_description(&system(&CONTROLLERS[0], &CASES[0]));
        assert!(ssd.contains(r#"<ssv:Parameter name="dq2_0"><ssv:Real value="0.5"/></ssv:Parameter>"#));
        assert!(ssd.contains(r#"<ssv:Parameter name="shape"><ssv:Integer value="0"/></ssv:Parameter>"#));
        assert!(
            ssd.contains(r#"startElement="controller" startConnector="tau" endElement="plant" endConnector="tau""#)
        );
        assert!(ssd.contains(r#"<ssd:DefaultExperiment startTime="0" stopTime="10">"#));
    }
}
