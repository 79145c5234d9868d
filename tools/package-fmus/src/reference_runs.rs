//! The reference results every FMU carries (FMI-LS-REF, written by
//! `fmi_exporter::ls_ref`): each model's default experiment, run at
//! packaging time through the FMI 2.0 C functions of this very code (the
//! exports linked into the packager, driven by `crates/fmi2-host` as a host
//! drives them). The packaged binaries are not run here, so the references
//! are the same in every dist/ whatever platforms it holds; the tests
//! re-simulate the shipped `.fmu` in fmpy and compare.
//!
//! The inputs are the ones the model receives in the paper's regulation
//! case: the plant driven by the synergetic controller's torque, each
//! controller fed by the plant state of its own closed loop. The Reference
//! has no inputs and runs its default experiment (sin(0.5 t)). The drive
//! runs coupled to nothing: fed with the synergetic controller's torque and
//! the link's motion of that same closed loop (the plant's q1, dq1), from
//! the plant's initial motor state, so its q2, dq2 follow the plant's
//! motor to within the coupling error (docs/DRIVE.md).

use crate::closed_loop;
use crate::ssp::System;
use flexjoint_fmu::models::closed_loop::{CONTROLLER, CONTROLLERS, Case, PLANT};
use flexjoint_fmu::models::{
    flexible_joint, flexible_joint_drive, reference, sliding_mode_controller, synergetic_controller,
};
use fmi_exporter::ls_ref::{Comparison, Experiment, TimeSeries};
use fmi_exporter::{Causality, ModelSpec, ssv};
use fmi2_host::{Fmi, Fmu};
use std::ffi::CString;

/// The case whose signals drive the plant and the controllers.
const CASE: &str = "regulation";

/// What a re-simulation must reproduce. The references are reproduced
/// bit for bit by fmpy on the linux64 binary (fmu-tests/test_reference_results.py
/// prints the largest difference); the margin is for the other platforms'
/// libm and FMA, far below what a changed parameter does (1e-4 and more).
pub const COMPARISON: Comparison = Comparison { absolute: 1e-9, relative: 1e-9 };

/// The experiments' communication step and output interval: ten of the
/// models' 1 ms steps. A re-simulation at this step reproduces the results
/// exactly (the plant integrates each step in 1 ms RK4 sub-steps, the
/// others have no state), and the files are a tenth of what 1 ms gives.
const OUTPUT_INTERVAL: f64 = 0.01;

/// How the references were computed: what a host must do to reproduce them.
const PROCEDURE_HTML: &str = "<p>FMI's order (FMI 2.0 co-simulation): <code>fmi2SetupExperiment</code> at the start \
    time (no tolerance, no stop time), the experiment's parameters set, <code>fmi2EnterInitializationMode</code>, the \
    inputs at the start time set, <code>fmi2ExitInitializationMode</code>; then at each communication point t_k = \
    startTime + k stepSize: the inputs at t_k set, the outputs read as the row of t_k, then <code>fmi2DoStep(t_k, \
    stepSize)</code>. So every row holds the outputs at its instant computed with the inputs at the same instant: for \
    a controller's direct feedthrough, the law at that row's inputs.</p>\n\
    <p>The stimuli are piecewise constant and their file gives every jump explicitly (a time written twice: the value \
    before, then the value from that instant on). The plant's inputs jump at the communication points and hold over \
    each step. A controller's inputs jump halfway between two communication points, so their value at every \
    communication point is unambiguous: a host that sets the inputs at t_k before reading the outputs at t_k (FMI's \
    order, also <code>study/closed_loop.py</code>'s) and fmpy's <code>simulate_fmu(fmu, start_time, stop_time, \
    output_interval=stepSize, start_values=&lt;the SSV&gt;, input=&lt;the stimuli&gt;)</code>, which steps to each \
    input jump and sets the new value there, both reproduce the references at the communication points (fmpy also \
    records a row at each jump, which is not a communication point: compare at the references' times).</p>";

/// One model's experiment: its parameters and inputs from the closed loop
/// `system` (those of the component `component`, whose variables of the
/// same names it takes; an input the component does not receive is taken
/// from another component that receives one of that name), or none.
struct Source {
    system: System,
    component: &'static str,
}

/// The reference experiment of `spec`.
pub fn experiment(spec: &'static ModelSpec) -> Result<Experiment, String> {
    let case = Case::named(CASE);
    let loop_of = |label: &str| {
        let controller = CONTROLLERS.iter().find(|c| c.label == label).expect("declared controller");
        closed_loop::system(controller, case)
    };
    let (source, description) = match spec.name {
        name if name == flexible_joint::SPEC.name => (
            Some(Source { system: loop_of("Synergetic"), component: PLANT }),
            format!(
                "The plant from the initial state of the paper's {CASE} case, driven by the torque the synergetic \
                 controller (paper's gains) applied to it in that closed loop"
            ),
        ),
        name if name == synergetic_controller::SPEC.name || name == sliding_mode_controller::SPEC.name => {
            let label = CONTROLLERS.iter().find(|c| c.model.name == name).expect("declared controller").label;
            (
                Some(Source { system: loop_of(label), component: CONTROLLER }),
                format!(
                    "The controller with the paper's gains (its defaults), fed with the plant state and the reference it received \
                     in its own closed loop of the paper's {CASE} case"
                ),
            )
        }
        name if name == reference::SPEC.name => (None, "The reference with its default parameters".to_string()),
        name if name == flexible_joint_drive::SPEC.name => (
            Some(Source { system: loop_of("Synergetic"), component: PLANT }),
            format!(
                "The drive coupled to nothing, from the plant's initial motor state of the paper's {CASE} case, fed with \
                 the torque the synergetic controller (paper's gains) applied to the plant in that closed loop and with \
                 the plant's link angle q1 and velocity dq1 there: q2, dq2 follow the plant's motor, the link's angle held \
                 over each step"
            ),
        ),
        other => return Err(format!("no reference experiment declared for {other}")),
    };
    let e = spec.default_experiment;
    let interval = OUTPUT_INTERVAL;
    let steps = ((e.stop_time - e.start_time) / interval).round() as usize;
    let (parameters, stimuli) = match &source {
        Some(source) => {
            let loop_step = source.system.experiment.step_size;
            let every = (interval / loop_step).round() as usize;
            if every == 0 || (every as f64 * loop_step - interval).abs() > 1e-12 * interval {
                return Err(format!(
                    "{}: the closed loop steps by {loop_step} s, not a divisor of {interval} s",
                    spec.name
                ));
            }
            let inputs = run_closed_loop(&source.system, e.start_time, loop_step, steps * every)?;
            let component = source.system.components.iter().find(|c| c.name == source.component).expect("declared");
            let mut set = source.system.parameters.ssv(&source.system, component)?;
            // The component's parameters this model has too (the drive has
            // the plant's q2_0, dq2_0, not its q1_0, dq1_0).
            set.values = set
                .values
                .iter()
                .filter_map(|p| Some(ssv::Value { variable: spec.variable_named(p.variable.name)?, value: p.value }))
                .collect();
            let parameters = (!set.values.is_empty()).then_some(set);
            // The component's own inputs first, then what the others receive,
            // each at the experiment's communication points.
            let times = grid(e.start_time, interval, steps);
            let mut received: Vec<TimeSeries> = Vec::new();
            for (name, series) in inputs {
                let series = every_nth(series, every, times.clone());
                if name == source.component { received.insert(0, series) } else { received.push(series) }
            }
            let has_inputs = spec.variables.iter().any(|v| v.causality == Causality::Input);
            (parameters, has_inputs.then(|| with_every_input(spec, &received)))
        }
        None => (None, None),
    };
    let references = run_alone(spec, parameters.as_ref(), stimuli.as_ref(), e.start_time, interval, steps);
    // A controller's inputs are shipped held around each communication
    // point, the plant's over each step (PROCEDURE_HTML).
    let held_around_points = source.as_ref().is_some_and(|s| s.component == CONTROLLER);
    let stimuli = stimuli.map(|series| with_jumps(series, if held_around_points { interval / 2.0 } else { 0.0 }));
    Ok(Experiment {
        name: "default",
        description,
        start_time: e.start_time,
        stop_time: e.stop_time,
        step_size: interval,
        parameters,
        stimuli,
        references,
        comparison: COMPARISON,
        procedure_html: PROCEDURE_HTML.to_string(),
    })
}

fn instance(spec: &'static ModelSpec, name: &str) -> Fmu {
    Fmu::with_log(Fmi::linked(), spec, &CString::new(name).expect("no NUL"), fmi2_host::Log::echoing())
}

/// The outputs the references hold: every output but one that an input moves
/// at once in a model with states (the drive's `tau_spring`). Its inputs must
/// hold over each step for the states, and fmpy's `simulate_fmu` reads the
/// outputs at t_k+1 before it sets the inputs of t_k+1, so no placing of the
/// stimuli's jumps makes fmpy's order and FMI's agree on such an output
/// (docs/REFERENCE_RESULTS.md). fmu-tests/test_reference_results.py checks
/// the same rule from the model description.
fn output_names(spec: &ModelSpec) -> Vec<&'static str> {
    let has_states = spec.variables.iter().any(|v| v.derivative_of.is_some());
    spec.variables
        .iter()
        .filter(|v| v.causality == Causality::Output && !(has_states && v.dependencies.on_inputs()))
        .map(|v| v.name)
        .collect()
}

/// The stimuli with a column for every input of the model, each from the
/// first of the `received` series that has it: those the loop does not feed
/// (the plant's disturbance `tau_ext`) hold their start value, so that a
/// host finds every input in the file.
fn with_every_input(spec: &ModelSpec, received: &[TimeSeries]) -> TimeSeries {
    let inputs: Vec<&'static fmi_exporter::Variable> =
        spec.variables.iter().filter(|v| v.causality == Causality::Input).collect();
    let column =
        |name: &str| received.iter().find_map(|series| Some((series, series.names.iter().position(|n| *n == name)?)));
    let columns: Vec<_> = inputs.iter().map(|v| column(v.name)).collect();
    let times = received[0].times.clone();
    let rows = (0..times.len())
        .map(|k| {
            inputs
                .iter()
                .zip(&columns)
                .map(|(v, found)| found.map_or(v.start.unwrap_or(0.0), |(series, j)| series.rows[k][j]))
                .collect()
        })
        .collect();
    TimeSeries { names: inputs.iter().map(|v| v.name).collect(), times, rows }
}

/// Every `n`-th row of `series` (the first included), at `times` (the
/// experiment's grid, computed as hosts compute it: start + k step).
fn every_nth(series: TimeSeries, n: usize, times: Vec<f64>) -> TimeSeries {
    let rows: Vec<Vec<f64>> = series.rows.into_iter().step_by(n).collect();
    assert_eq!(rows.len(), times.len(), "one row per communication point");
    TimeSeries { names: series.names, times, rows }
}

/// The piecewise-constant signal whose value at each time of `series` is
/// that row's, written with its jumps explicit: the value of row k holds
/// from `lead` before t_k (0: from t_k) until the next jump. A jump is a
/// time written twice, the value before and then the value after, which is
/// how fmpy and the FMI cross-check read a discontinuity.
fn with_jumps(series: TimeSeries, lead: f64) -> TimeSeries {
    let mut held = TimeSeries { names: series.names, times: Vec::new(), rows: Vec::new() };
    for (k, (&t, row)) in series.times.iter().zip(&series.rows).enumerate() {
        if k > 0 {
            let previous = held.rows.last().expect("row 0 is in").clone();
            held.times.push(t - lead);
            held.rows.push(previous);
            held.times.push(t - lead);
            held.rows.push(row.clone());
        }
        if k == 0 || (lead > 0.0 && k + 1 == series.times.len()) {
            held.times.push(t);
            held.rows.push(row.clone());
        }
    }
    held
}

fn grid(start: f64, step: f64, steps: usize) -> Vec<f64> {
    (0..=steps).map(|k| start + k as f64 * step).collect()
}

/// Co-simulates `system` as the study's master does: at each communication
/// point, every component in order gets its inputs from the outputs of the
/// others as they are now, then all step. Returns each component's
/// connected inputs at every point.
fn run_closed_loop(
    system: &System,
    start: f64,
    step: f64,
    steps: usize,
) -> Result<Vec<(&'static str, TimeSeries)>, String> {
    let fmus: Vec<Fmu> = system.components.iter().map(|c| instance(c.model, c.name)).collect();
    let index = |name: &str| system.components.iter().position(|c| c.name == name).expect("checked by System::check");
    for (component, fmu) in system.components.iter().zip(&fmus) {
        fmu.setup_experiment(start);
        for p in system.parameters.values.iter().filter(|p| p.target.component == component.name) {
            fmu.set(p.target.variable, p.value);
        }
        fmu.enter_initialization_mode();
        fmu.exit_initialization_mode();
    }
    let mut logs: Vec<TimeSeries> = system
        .components
        .iter()
        .map(|c| TimeSeries {
            names: system.connections.iter().filter(|k| k.to.component == c.name).map(|k| k.to.variable).collect(),
            times: grid(start, step, steps),
            rows: Vec::with_capacity(steps + 1),
        })
        .collect();
    for k in 0..=steps {
        for (i, component) in system.components.iter().enumerate() {
            let mut row = Vec::new();
            for name in &logs[i].names {
                let connection = system
                    .connections
                    .iter()
                    .find(|c| c.to.component == component.name && c.to.variable == *name)
                    .expect("listed above");
                let value = fmus[index(connection.from.component)].get_reals(&[connection.from.variable])[0];
                row.push(value);
            }
            let names: Vec<(&str, f64)> = logs[i].names.iter().copied().zip(row.iter().copied()).collect();
            if !names.is_empty() && fmus[i].set_reals(&names) != fmi2_host::fmi2OK {
                return Err(format!("{}: setting the inputs of {} at step {k} failed", system.name, component.name));
            }
            logs[i].rows.push(row);
        }
        if k < steps {
            for fmu in &fmus {
                fmu.do_step(start + k as f64 * step, step);
            }
        }
    }
    for fmu in &fmus {
        fmu.terminate();
    }
    Ok(system.components.iter().map(|c| c.name).zip(logs).collect())
}

/// The model alone, in FMI's order (see [`PROCEDURE_HTML`]): at each
/// communication point the inputs set, then every output read, then the step.
fn run_alone(
    spec: &'static ModelSpec,
    parameters: Option<&ssv::ParameterSet>,
    stimuli: Option<&TimeSeries>,
    start: f64,
    step: f64,
    steps: usize,
) -> TimeSeries {
    let fmu = instance(spec, "reference-run");
    let names = output_names(spec);
    let set_inputs = |k: usize| {
        if let Some(stimuli) = stimuli {
            let values: Vec<(&str, f64)> = stimuli.names.iter().copied().zip(stimuli.rows[k].iter().copied()).collect();
            assert_eq!(fmu.set_reals(&values), fmi2_host::fmi2OK, "{} refused its stimuli at row {k}", spec.name);
        }
    };
    fmu.setup_experiment(start);
    for p in parameters.map_or(&[][..], |set| &set.values) {
        fmu.set(p.variable.name, p.value);
    }
    fmu.enter_initialization_mode();
    set_inputs(0);
    fmu.exit_initialization_mode();
    let mut rows = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        if k > 0 {
            set_inputs(k);
        }
        rows.push(fmu.get_reals(&names));
        if k < steps {
            fmu.do_step(start + k as f64 * step, step);
        }
    }
    fmu.terminate();
    TimeSeries { names, times: grid(start, step, steps), rows }
}
