//! The closed loop Reference -> controller -> FlexibleJoint: its components,
//! wiring, cases and parameter sets, one loop per controller and case of the
//! paper (section 4). The packager (tools/package-fmus) writes each as an SSP
//! next to the FMUs; the benchmarks run the cases. Every name comes from the
//! models' declarations.

use super::common::{
    MEASURED_DQ1, MEASURED_DQ2, MEASURED_Q1, MEASURED_Q2, REFERENCE_D2XD, REFERENCE_D3XD, REFERENCE_D4XD,
    REFERENCE_DXD, REFERENCE_XD, TORQUE,
};
use super::{flexible_joint as plant, reference, sliding_mode_controller, synergetic_controller};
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
pub const MEASUREMENTS: [(plant::Var, Variable); 4] = [
    (plant::Var::Q1, MEASURED_Q1),
    (plant::Var::Dq1, MEASURED_DQ1),
    (plant::Var::Q2, MEASURED_Q2),
    (plant::Var::Dq2, MEASURED_DQ2),
];

/// Reference outputs and the controller inputs they feed.
pub const REFERENCE_SIGNALS: [(reference::Var, Variable); 5] = [
    (reference::Var::Xd, REFERENCE_XD),
    (reference::Var::Dxd, REFERENCE_DXD),
    (reference::Var::D2xd, REFERENCE_D2XD),
    (reference::Var::D3xd, REFERENCE_D3XD),
    (reference::Var::D4xd, REFERENCE_D4XD),
];

/// The controller output and the plant input it drives.
pub const ACTUATION: (Variable, plant::Var) = (TORQUE, plant::Var::Tau);
