//! The C boundary's guards that no model of the FMU crate reaches (each of
//! its models steps without panicking, keeps FMU states and provides
//! directional derivatives), found by the coverage report
//! (docs/COVERAGE.md): a model that panics gets fmi2Fatal with the panic's
//! message, never an unwind into the host; a model without FMU states or
//! directional derivatives has those functions refused as not provided; the
//! call trace shows at most 32 values of an array.

use fmi_exporter::fmi2::api::*;

use fmi_exporter::fmi2::types::*;
use fmi_exporter::{Capabilities, DefaultExperiment, Model, ModelSpec, Values, Variable, declare_variables};
use fmi2_host::Fmu;
use std::ffi::CString;
use std::ptr;

declare_variables! {
    pub enum Var {
        X = Variable::real("x", "The state").state_output("x0"),
        X0 = Variable::real("x0", "Initial value of x").parameter(1.0).fixed(),
    }
}

static PROVENANCE: fmi_exporter::Provenance =
    fmi_exporter::provenance!(tool = "fmi-exporter boundary test", copyright = "Public domain");

/// Steps by panicking, as a model with a bug would; no FMU states, no
/// directional derivatives.
static PANICKING: ModelSpec = ModelSpec {
    name: "Panicking",
    description: "panics in every step",
    variables: Var::VARIABLES,
    units: &[],
    provenance: &PROVENANCE,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 },
    capabilities: Capabilities { fmu_state: false, directional_derivative: false, ..Capabilities::ALL },
    log_categories: &[],
    documentation_html: "<p>A model with a bug.</p>",
    create: || Box::new(Panicking),
};

struct Panicking;

impl Model for Panicking {
    fn do_step(&mut self, _values: &mut Values, _time: f64, _step: f64) -> Result<(), String> {
        panic!("the model's own bug")
    }
}

fmi_exporter::export_models!(PANICKING);

fn initialized() -> Fmu {
    let mut fmu = Fmu::new("Panicking");
    fmu.initialize(0.0, &[]);
    fmu
}

#[test]
fn a_panicking_model_answers_fatal_with_the_panics_message() {
    let mut fmu = initialized();
    let start = fmu.log.len();
    assert_eq!(fmu.step(0.1), fmi2Fatal);
    let messages = fmu.log.since(start);
    assert!(
        messages.iter().any(|r| r.message.contains("fmi2DoStep: internal error (the model's own bug)")),
        "{messages:?}"
    );
    // The instance can no longer be used, and says so; freeing it is fine.
    let start = fmu.log.len();
    assert_eq!(fmu.step(0.1), fmi2Error);
    assert!(!fmu.log.since(start).is_empty());
    fmu.free();
}

#[test]
fn fmu_states_and_directional_derivatives_are_refused_as_not_provided() {
    let fmu = initialized();
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    let mut byte = 0 as fmi2Byte;
    let vr = [Var::X as u32];
    let (seed, mut out) = ([1.0], [0.0]);
    // SAFETY: `c` is live; every pointer is to a live local of the right type and length.
    let statuses = unsafe {
        [
            ("fmi2GetFMUstate", fmi2GetFMUstate(fmu.c, &mut state)),
            ("fmi2SetFMUstate", fmi2SetFMUstate(fmu.c, state)),
            ("fmi2FreeFMUstate", fmi2FreeFMUstate(fmu.c, &mut state)),
            ("fmi2SerializedFMUstateSize", fmi2SerializedFMUstateSize(fmu.c, state, &mut size)),
            ("fmi2SerializeFMUstate", fmi2SerializeFMUstate(fmu.c, state, &mut byte, 1)),
            ("fmi2DeSerializeFMUstate", fmi2DeSerializeFMUstate(fmu.c, &byte, 1, &mut state)),
            (
                "fmi2GetDirectionalDerivative",
                fmi2GetDirectionalDerivative(fmu.c, vr.as_ptr(), 1, vr.as_ptr(), 1, seed.as_ptr(), out.as_mut_ptr()),
            ),
        ]
    };
    for (function, status) in statuses {
        assert_eq!(status, fmi2Error, "{function}");
    }
    let log = fmu.log.all();
    for function in ["fmi2GetFMUstate", "fmi2SerializeFMUstate", "fmi2GetDirectionalDerivative"] {
        assert!(
            log.iter().any(|r| r.message.starts_with(function) && r.message.contains("not provided")),
            "{function}: {log:?}"
        );
    }
}

#[test]
fn the_call_trace_shows_at_most_32_values_of_an_array() {
    let fmu = initialized();
    let calls = CString::new("logCalls").unwrap();
    // SAFETY: `c` is live; one category name.
    assert_eq!(unsafe { fmi2SetDebugLogging(fmu.c, fmi2True, 1, [calls.as_ptr()].as_ptr()) }, fmi2OK);
    let vrs = [Var::X as u32; 40];
    let mut values = [0.0; 40];
    let start = fmu.log.len();
    // SAFETY: both arrays hold 40 elements.
    assert_eq!(unsafe { fmi2GetReal(fmu.c, vrs.as_ptr(), 40, values.as_mut_ptr()) }, fmi2OK);
    let trace = fmu.log.since(start);
    assert!(trace.iter().any(|r| r.message.contains("... (8 more)")), "{trace:?}");
}
