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
    /// The parameters that make its gain set (the law's own, not the model
    /// of the plant it assumes, the torque limit or the sample period).
    pub gains: fn() -> Vec<&'static str>,
}

pub const CONTROLLERS: [ControllerChoice; 2] = [
    ControllerChoice {
        label: "Synergetic",
        model: &synergetic_controller::SPEC,
        gains: || {
            use synergetic_controller::Var;
            [Var::K, Var::T1, Var::T2, Var::T3, Var::ExactTracking].iter().map(|v| v.name()).collect()
        },
    },
    ControllerChoice {
        label: "SlidingMode",
        model: &sliding_mode_controller::SPEC,
        gains: || {
            use sliding_mode_controller::Var;
            [Var::Alpha1, Var::Alpha2, Var::Alpha3, Var::Gamma, Var::Phi].iter().map(|v| v.name()).collect()
        },
    },
];

/// A named parameter set of the closed loop: one of the paper's cases and
/// a gain set of the controller, the controller's declared defaults (the
/// paper's gains) with `gain_changes` on top. Shipped as SSV files, one per
/// component; each SSP binds the scenario of its case and carries the
/// others its controller has, which a host loads by name.
pub struct Scenario {
    /// The name hosts select the set by (`ssv:ParameterSet name`).
    pub name: &'static str,
    pub description: &'static str,
    pub case: &'static str,
    /// The controllers (labels) it has a gain set for.
    pub controllers: &'static [&'static str],
    pub gain_changes: &'static [(&'static str, f64)],
}

pub const SCENARIOS: [Scenario; 3] = [
    Scenario {
        name: "paper regulation",
        description: "Case 1 of the paper: from x0 = (0.3, 0.5, 0.3, 0.5) to the origin, with the paper's gains",
        case: "regulation",
        controllers: &["Synergetic", "SlidingMode"],
        gain_changes: &[],
    },
    Scenario {
        name: "paper tracking",
        description: "Case 2 of the paper: q1 follows sin(0.5 t), starting at rest, with the paper's gains",
        case: "tracking",
        controllers: &["Synergetic", "SlidingMode"],
        gain_changes: &[],
    },
    Scenario {
        name: "exact tracking",
        description: "Case 2 of the paper with the synergetic controller's exact-tracking outer manifold \
                      (exact_tracking = true), which removes the paper manifold's lag",
        case: "tracking",
        controllers: &["Synergetic"],
        gain_changes: &[("exact_tracking", 1.0)],
    },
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

    let sets = SCENARIOS.iter().filter(|s| s.controllers.contains(&controller.label));
    let (bound, others): (Vec<&Scenario>, Vec<&Scenario>) =
        sets.partition(|s| s.case == case.name && s.gain_changes.is_empty());
    let [bound] = bound.as_slice() else {
        panic!("{}: no single paper scenario of case {}", controller.label, case.name)
    };

    System {
        name: "ClosedLoop",
        description: format!("Reference -> {} -> FlexibleJoint, the paper's {} case", controller.model.name, case.name),
        components: vec![
            Component { name: REFERENCE, model: &reference::SPEC },
            Component { name: CONTROLLER, model: controller.model },
            Component { name: PLANT, model: &plant::SPEC },
        ],
        connections,
        parameters: parameter_set(controller, bound),
        other_parameter_sets: others.iter().map(|s| parameter_set(controller, s)).collect(),
        experiment: DefaultExperiment { start_time: 0.0, stop_time: case.stop_time, step_size: COMMUNICATION_STEP },
    }
}

/// The values of `scenario` for the loop of `controller`: the plant's
/// initial state and the reference of its case, the controller's gain set.
pub fn parameter_set(controller: &ControllerChoice, scenario: &Scenario) -> ParameterSet {
    let case = Case::named(scenario.case);
    let state = plant::INITIAL_STATE.iter().zip(case.initial_state);
    let mut values: Vec<ParameterValue> =
        state.map(|(parameter, value)| ParameterValue { target: at(PLANT, parameter.name()), value }).collect();
    values.extend(
        case.reference
            .iter()
            .map(|&(parameter, value)| ParameterValue { target: at(REFERENCE, parameter.name()), value }),
    );
    for name in (controller.gains)() {
        let declared = controller.model.variable_named(name).and_then(|v| v.start).expect("a gain with a default");
        let changed = scenario.gain_changes.iter().find(|(n, _)| *n == name).map(|&(_, v)| v);
        values.push(ParameterValue { target: at(CONTROLLER, name), value: changed.unwrap_or(declared) });
    }
    // The plant's and the reference's files hold the case alone (initial
    // state, trajectory), not the gains the set's description names.
    let component_descriptions = vec![(PLANT, case.description), (REFERENCE, case.description)];
    ParameterSet { name: scenario.name, description: scenario.description, values, component_descriptions }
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
        let regulation = system(&CONTROLLERS[0], &CASES[0]);
        let ssd = system_structure_description(&regulation);
        assert!(ssd.contains(r#"source="resources/paper_regulation.FlexibleJoint.ssv"/>"#));
        let files = crate::ssp::parameter_set_files(&regulation).unwrap();
        let file = |name: &str| &files.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no {name}")).1;
        let plant = file("resources/paper_regulation.FlexibleJoint.ssv");
        assert!(plant.contains(r#"<ssv:Parameter name="dq2_0"><ssv:Real value="0.5"/></ssv:Parameter>"#));
        let reference = file("resources/paper_regulation.Reference.ssv");
        assert!(reference.contains(r#"<ssv:Parameter name="shape"><ssv:Integer value="0"/></ssv:Parameter>"#));
        // The synergetic loop carries its exact-tracking variant, unbound.
        let exact = file("resources/exact_tracking.SynergeticController.ssv");
        assert!(exact.contains(r#"<ssv:Parameter name="exact_tracking"><ssv:Boolean value="true"/></ssv:Parameter>"#));
        assert!(!ssd.contains("exact_tracking.SynergeticController"));
        let sliding = system(&CONTROLLERS[1], &CASES[1]);
        let names: Vec<&str> =
            std::iter::once(&sliding.parameters).chain(&sliding.other_parameter_sets).map(|s| s.name).collect();
        assert_eq!(names, ["paper tracking", "paper regulation"]);
        assert!(
            ssd.contains(r#"startElement="controller" startConnector="tau" endElement="plant" endConnector="tau""#)
        );
        assert!(ssd.contains(r#"<ssd:DefaultExperiment startTime="0" stopTime="10">"#));
    }
}
