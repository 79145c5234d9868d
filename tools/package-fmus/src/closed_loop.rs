//! The closed loops of `flexjoint_fmu::models::closed_loop` as SSP systems
//! (crate::ssp), one per controller and case, written next to the FMUs.

use crate::ssp::{Component, Connection, Endpoint, ParameterSet, ParameterValue, System};
use flexjoint_fmu::models::closed_loop::{
    ACTUATION, CASES, COMMUNICATION_STEP, CONTROLLER, CONTROLLERS, Case, ControllerChoice, MEASUREMENTS, PLANT,
    REFERENCE, REFERENCE_SIGNALS, SCENARIOS, Scenario,
};
use flexjoint_fmu::models::{flexible_joint as plant, reference};
use fmi_exporter::model::DefaultExperiment;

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
    let (torque, tau) = ACTUATION;
    connections.push(Connection { from: at(CONTROLLER, torque.name), to: at(PLANT, tau.name()) });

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
