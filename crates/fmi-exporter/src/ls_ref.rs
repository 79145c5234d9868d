//! Reference results inside an FMU, in the layered standard FMI-LS-REF
//! (release v1.0.0-beta.1, whose text gives the version `1.0.0-alpha.1`; the texts followed and where they came from: the
//! repository's `docs/REFERENCE_RESULTS.md`). Nothing here depends on the FMI
//! version: the FMI 2.0 and the FMI 3.0 packagers add the same files.
//!
//! What an FMU gets, all under `extra/org.fmi-standard.fmi-ls-ref/`:
//!
//! - `fmi-ls-manifest.xml`: the manifest, one `<Related>` per file below with
//!   its MIME type and role;
//! - `experiments.exp` (role `experiment`, MIME type
//!   `application/x-ma-hs-experiments`): one transient experiment in the
//!   Experiments Format of MA-HS-Experiments, naming its parameters, stimuli
//!   and references, and (in an annotation, as neither text defines a
//!   comparison) the tolerance a re-simulation must meet;
//! - `<Model>_in.csv` (stimuli, if the model has inputs), `<Model>_out.csv`
//!   (the reference outputs), `<Model>_parameters.ssv` (the experiment's
//!   parameter set, if any; role `parameter`).
//!
//! and `documentation/fmi-ls-ref.html`, which says how the references were
//! made and how to compare (the standard recommends that file).

use crate::fmi2::xml::escape;
use crate::model::ModelSpec;
use crate::ssv;
use std::fmt::Write as _;

/// The folder of the layered standard inside the FMU.
pub const FOLDER: &str = "extra/org.fmi-standard.fmi-ls-ref";
/// `fmi-ls:fmi-ls-name`, fixed by the standard.
pub const NAME: &str = "org.fmi-standard.fmi-ls-ref";
/// `fmi-ls:fmi-ls-version` as the standard's text gives it (its table of
/// the manifest's attributes and its example, unchanged in release
/// v1.0.0-beta.1, the one followed; docs/REFERENCE_RESULTS.md).
pub const VERSION: &str = "1.0.0-alpha.1";
/// `fmi-ls:fmi-ls-description`, fixed by the standard's schema.
pub const DESCRIPTION: &str = "Layered Standard providing information on related files included in an FMU.";
/// The namespace of the `fmi-ls:` attributes (FMI 3.0's layered standard manifest).
pub const MANIFEST_NAMESPACE: &str = "http://fmi-standard.org/fmi-ls-manifest";
/// The MIME type of an experiments file (MA-HS-Experiments).
pub const EXPERIMENTS_MIME_TYPE: &str = "application/x-ma-hs-experiments";
/// The type of the annotation that declares the comparison; its element is
/// `<Comparison absoluteTolerance=".." relativeTolerance=".."/>`.
pub const COMPARISON_ANNOTATION: &str = "org.fmi-exporter.reference-comparison";
/// The experiments file in [`FOLDER`].
pub const EXPERIMENTS_FILE: &str = "experiments.exp";
/// The documentation of the reference results, which the standard recommends.
pub const DOCUMENTATION: &str = "documentation/fmi-ls-ref.html";

/// Signals over time: one row per instant, one column per variable.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TimeSeries {
    /// The variables, named as in the model description.
    pub names: Vec<&'static str>,
    pub times: Vec<f64>,
    /// `rows[i][j]`: variable `names[j]` at `times[i]`.
    pub rows: Vec<Vec<f64>>,
}

impl TimeSeries {
    /// The CSV text of the cross-check convention the Reference FMUs and
    /// fmpy use: comma separated, a header `time,<name>,...`, one row per
    /// instant, numbers as the shortest text that reads back as the same f64.
    pub fn csv(&self) -> String {
        let mut out = String::from("time");
        for name in &self.names {
            let _ = write!(out, ",{name}");
        }
        out.push('\n');
        for (time, row) in self.times.iter().zip(&self.rows) {
            out.push_str(&number_text::compact(*time));
            for value in row {
                out.push(',');
                out.push_str(&number_text::compact(*value));
            }
            out.push('\n');
        }
        out
    }
}

/// How closely a re-simulation must reproduce the references: at every
/// instant and for every variable, `|simulated - reference| <= absolute +
/// relative * |reference|`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comparison {
    pub absolute: f64,
    pub relative: f64,
}

/// One transient experiment and its results.
#[derive(Clone, Debug)]
pub struct Experiment {
    pub name: &'static str,
    /// What the experiment is, for a user (also in the documentation).
    pub description: String,
    pub start_time: f64,
    pub stop_time: f64,
    /// The communication step: one step per row of the time series.
    pub step_size: f64,
    /// Applied before initialization; `None` for the model's defaults.
    pub parameters: Option<ssv::ParameterSet>,
    /// The inputs, piecewise constant: a row per communication point, or
    /// with every jump written out (a time twice: the value before, then
    /// after), from the start to the stop time; `None` for a model without inputs.
    pub stimuli: Option<TimeSeries>,
    /// The outputs at each communication point.
    pub references: TimeSeries,
    pub comparison: Comparison,
    /// How the references were computed (the host's sequence of calls), HTML.
    pub procedure_html: String,
}

impl Experiment {
    /// Checks that the experiment is complete and consistent with `spec`:
    /// every column a variable of the model (stimuli inputs, references
    /// outputs), one row per communication point, a valid parameter set.
    pub fn check(&self, spec: &ModelSpec) -> Result<(), String> {
        let place = format!("{}: reference experiment {}", spec.name, self.name);
        let steps = ((self.stop_time - self.start_time) / self.step_size).round();
        if !(self.step_size > 0.0 && steps >= 1.0) {
            return Err(format!("{place}: no step from {} to {}", self.start_time, self.stop_time));
        }
        let expected_rows = steps as usize + 1;
        let series = [
            ("stimuli", self.stimuli.as_ref(), crate::Causality::Input),
            ("references", Some(&self.references), crate::Causality::Output),
        ];
        for (what, series, causality) in series {
            let Some(series) = series else { continue };
            for name in &series.names {
                match spec.variable_named(name) {
                    Some(v) if v.causality == causality => {}
                    _ => {
                        return Err(format!(
                            "{place}: {what} column {name} is not an {} of the model",
                            causality.name()
                        ));
                    }
                }
            }
            let rows_fit = match causality {
                // The stimuli may write out their jumps: more rows, in time order, start to stop.
                crate::Causality::Input => {
                    series.rows.len() >= expected_rows
                        && series.times.windows(2).all(|w| w[0] <= w[1])
                        && series.times.first() == Some(&self.start_time)
                        && series.times.last().is_some_and(|&t| (t - self.stop_time).abs() <= 1e-9 * self.step_size)
                }
                _ => series.rows.len() == expected_rows,
            };
            if !rows_fit || series.times.len() != series.rows.len() {
                return Err(format!("{place}: {what} have {} rows, not {expected_rows}", series.rows.len()));
            }
            if let Some(row) = series.rows.iter().find(|row| row.len() != series.names.len()) {
                return Err(format!(
                    "{place}: a row of the {what} has {} values for {} columns",
                    row.len(),
                    series.names.len()
                ));
            }
            if series.rows.iter().flatten().any(|v| !v.is_finite()) {
                return Err(format!("{place}: the {what} hold a value that is not finite"));
            }
        }
        if let Some(set) = &self.parameters {
            set.check().map_err(|e| format!("{place}: {e}"))?;
        }
        let c = self.comparison;
        if !(c.absolute >= 0.0 && c.relative >= 0.0 && c.absolute + c.relative > 0.0) {
            return Err(format!("{place}: comparison {c:?} accepts nothing"));
        }
        Ok(())
    }
}

fn stimuli_file(spec: &ModelSpec) -> String {
    format!("{}_in.csv", spec.name)
}
fn references_file(spec: &ModelSpec) -> String {
    format!("{}_out.csv", spec.name)
}
fn parameters_file(spec: &ModelSpec) -> String {
    format!("{}_parameters.ssv", spec.name)
}

/// The manifest, `fmi-ls-manifest.xml`.
pub fn manifest(spec: &ModelSpec, experiment: &Experiment) -> String {
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiReferences\n    xmlns:fmi-ls=\"{MANIFEST_NAMESPACE}\"\n    \
         fmi-ls:fmi-ls-name=\"{NAME}\"\n    fmi-ls:fmi-ls-version=\"{VERSION}\"\n    \
         fmi-ls:fmi-ls-description=\"{DESCRIPTION}\">\n"
    );
    let mut related = |mime: &str, source: &str, role: &str, description: &str| {
        let _ = writeln!(
            out,
            "    <Related type=\"{mime}\" source=\"{}\" role=\"{role}\" description=\"{}\"/>",
            escape(source),
            escape(description)
        );
    };
    related(
        EXPERIMENTS_MIME_TYPE,
        EXPERIMENTS_FILE,
        "experiment/smoke-test",
        "The default experiment with its stimuli and reference outputs, and the tolerance a re-simulation must meet",
    );
    if let Some(set) = &experiment.parameters {
        related(ssv::MIME_TYPE, &parameters_file(spec), "parameter", set.description);
    }
    related(
        "text/html",
        "../../documentation/fmi-ls-ref.html",
        "document",
        "How the reference results were computed and how to compare with them",
    );
    out.push_str("</fmiReferences>\n");
    out
}

/// The experiments file, `experiments.exp` (MA-HS-Experiments).
pub fn experiments(spec: &ModelSpec, experiment: &Experiment) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Experiments name=\"{} reference results\" \
         description=\"Re-simulate and compare with the references, within the tolerance of the comparison annotation\">",
        escape(spec.name)
    );
    let _ = writeln!(
        out,
        "    <Experiment name=\"{}\" description=\"{}\">\n        \
         <TransientSimulation startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        escape(experiment.name),
        escape(&experiment.description),
        number_text::compact(experiment.start_time),
        number_text::compact(experiment.stop_time),
        number_text::compact(experiment.step_size)
    );
    if experiment.parameters.is_some() {
        let _ = writeln!(out, "        <Parameters source=\"{}\"/>", parameters_file(spec));
    }
    if experiment.stimuli.is_some() {
        let _ = writeln!(out, "        <Stimuli source=\"{}\"/>", stimuli_file(spec));
    }
    let c = experiment.comparison;
    let _ = writeln!(
        out,
        "        <References source=\"{}\">\n            <Annotations>\n                \
         <Annotation type=\"{COMPARISON_ANNOTATION}\">\n                    \
         <Comparison absoluteTolerance=\"{}\" relativeTolerance=\"{}\"/>\n                \
         </Annotation>\n            </Annotations>\n        </References>\n    </Experiment>\n</Experiments>",
        references_file(spec),
        number_text::compact(c.absolute),
        number_text::compact(c.relative)
    );
    out
}

/// `documentation/fmi-ls-ref.html`: what the experiment is, how its
/// references were computed, how to compare.
pub fn documentation(spec: &ModelSpec, experiment: &Experiment) -> String {
    let c = experiment.comparison;
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{name}: reference results</title>\n\
         </head>\n<body>\n<h1>{name}: reference results (FMI-LS-REF)</h1>\n\
         <p>Files in <code>{FOLDER}/</code>, listed in <code>fmi-ls-manifest.xml</code>:\n<code>{EXPERIMENTS_FILE}</code> \
         (one experiment, MA-HS-Experiments format), ",
        name = escape(spec.name)
    );
    if experiment.parameters.is_some() {
        let _ = write!(out, "<code>{}</code> (its parameters, SSP 1.0 SSV), ", parameters_file(spec));
    }
    if experiment.stimuli.is_some() {
        let _ = write!(out, "<code>{}</code> (its inputs), ", stimuli_file(spec));
    }
    let _ = write!(
        out,
        "<code>{}</code> (its outputs). The CSV files: comma separated, a header <code>time,&lt;variable&gt;,...</code> \
         with the names of the model description, one row per communication point (in the inputs, a time written twice \
         is a jump: the value before, then the value from that instant on), SI units as declared.</p>\n\
         <h2>The experiment</h2>\n<p>{}</p>\n<p>From t = {} to {} s in steps of {} s.</p>\n\
         <h2>How the references were computed</h2>\n{}\n\
         <h2>How to compare</h2>\n<p>Re-simulate the same way, then at every row and for every output: \
         |simulated - reference| &lt;= {} + {} |reference|. These tolerances are in the experiment file's annotation \
         <code>{COMPARISON_ANNOTATION}</code>; the experiment has no <code>tolerance</code> attribute: this FMU's \
         results do not depend on a solver tolerance.</p>\n</body>\n</html>\n",
        references_file(spec),
        escape(&experiment.description),
        number_text::compact(experiment.start_time),
        number_text::compact(experiment.stop_time),
        number_text::compact(experiment.step_size),
        experiment.procedure_html,
        number_text::compact(c.absolute),
        number_text::compact(c.relative),
    );
    out
}

/// Every file of the reference results, with its path in the FMU.
pub fn files(spec: &ModelSpec, experiment: &Experiment) -> Result<Vec<(String, Vec<u8>)>, String> {
    experiment.check(spec)?;
    let at = |name: &str| format!("{FOLDER}/{name}");
    let mut files = vec![
        (at("fmi-ls-manifest.xml"), manifest(spec, experiment).into_bytes()),
        (at(EXPERIMENTS_FILE), experiments(spec, experiment).into_bytes()),
    ];
    if let Some(set) = &experiment.parameters {
        files.push((at(&parameters_file(spec)), ssv::parameter_set_file(set).into_bytes()));
    }
    if let Some(stimuli) = &experiment.stimuli {
        files.push((at(&stimuli_file(spec)), stimuli.csv().into_bytes()));
    }
    files.push((at(&references_file(spec)), experiment.references.csv().into_bytes()));
    files.push((DOCUMENTATION.to_string(), documentation(spec, experiment).into_bytes()));
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::declare_variables;
    use crate::model::test_support;
    use crate::variables::Variable;

    declare_variables! {
        enum Var {
            U = Variable::real("u", "an input").input(0.0),
            Y = Variable::real("y", "an output").computed_output(),
            P = Variable::real("p", "a parameter").parameter(1.0),
        }
    }
    const VARIABLES: &[Variable] = Var::VARIABLES;

    fn experiment() -> Experiment {
        let series = |name| TimeSeries { names: vec![name], times: vec![0.0, 0.5, 1.0], rows: vec![vec![1.0]; 3] };
        Experiment {
            name: "default",
            description: "a test".into(),
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.5,
            parameters: Some(ssv::ParameterSet {
                name: "set",
                description: "a set",
                values: vec![ssv::Value { variable: &VARIABLES[Var::P as usize], value: 2.0 }],
            }),
            stimuli: Some(series(Var::U.name())),
            references: series(Var::Y.name()),
            comparison: Comparison { absolute: 1e-9, relative: 0.0 },
            procedure_html: "<p>how</p>".into(),
        }
    }

    #[test]
    fn writes_the_manifest_the_experiment_and_its_files() {
        let spec = test_support::spec(VARIABLES);
        let files = files(&spec, &experiment()).unwrap();
        let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
        let at = |name: &str| format!("{FOLDER}/{name}");
        assert_eq!(
            names,
            [
                at("fmi-ls-manifest.xml").as_str(),
                &at("experiments.exp"),
                &at(&format!("{}_parameters.ssv", spec.name)),
                &at(&format!("{}_in.csv", spec.name)),
                &at(&format!("{}_out.csv", spec.name)),
                DOCUMENTATION
            ]
        );
        let text = |i: usize| String::from_utf8(files[i].1.clone()).unwrap();
        assert!(text(0).contains(r#"fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref""#));
        assert!(text(0).contains(
            r#"<Related type="application/x-ma-hs-experiments" source="experiments.exp" role="experiment/smoke-test""#
        ));
        assert!(text(1).contains(r#"<TransientSimulation startTime="0" stopTime="1" stepSize="0.5"/>"#));
        assert!(text(1).contains(r#"<Comparison absoluteTolerance="1e-9" relativeTolerance="0"/>"#));
        assert_eq!(text(3), "time,u\n0,1\n0.5,1\n1,1\n");
    }

    #[test]
    fn refuses_an_experiment_the_model_cannot_run() {
        let spec = test_support::spec(VARIABLES);
        let refused = |change: fn(&mut Experiment), expected: &str| {
            let mut e = experiment();
            change(&mut e);
            let message = e.check(&spec).unwrap_err();
            assert!(message.contains(expected), "{message:?} does not say {expected:?}");
        };
        refused(|e| e.references.names = vec!["u"], "references column u is not an output");
        refused(|e| e.stimuli.as_mut().unwrap().names = vec!["y"], "stimuli column y is not an input");
        refused(|e| e.step_size = 0.25, "have 3 rows, not 5");
        refused(|e| e.references.rows[1][0] = f64::NAN, "not finite");
        refused(|e| e.comparison = Comparison { absolute: 0.0, relative: 0.0 }, "accepts nothing");
        refused(|e| e.parameters.as_mut().unwrap().values[0].value = f64::INFINITY, "p = INF is invalid");
        // Stimuli with their jumps written out: in time order, from start to stop.
        refused(|e| e.stimuli.as_mut().unwrap().times = vec![0.0, 1.0, 0.5], "stimuli have 3 rows");
        refused(|e| e.stimuli.as_mut().unwrap().times = vec![0.0, 0.5, 0.75], "stimuli have 3 rows");
        let mut held = experiment();
        held.stimuli = Some(TimeSeries {
            names: vec![Var::U.name()],
            times: vec![0.0, 0.25, 0.25, 0.75, 0.75, 1.0],
            rows: [1.0, 1.0, 2.0, 2.0, 3.0, 3.0].iter().map(|&v| vec![v]).collect(),
        });
        assert_eq!(held.check(&spec), Ok(()));
        held.references.rows.pop();
        assert!(held.check(&spec).unwrap_err().contains("references have 2 rows, not 3"));
    }

    #[test]
    fn csv_has_a_time_column_and_round_trip_numbers() {
        let series = TimeSeries {
            names: vec!["x", "y"],
            times: vec![0.0, 0.1],
            rows: vec![vec![1.0, -0.5], vec![0.1 + 0.2, 1e-20]],
        };
        let csv = series.csv();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("time,x,y"));
        assert_eq!(lines.next(), Some("0,1,-0.5"));
        let last: Vec<f64> = lines.next().unwrap().split(',').map(|t| t.parse().unwrap()).collect();
        assert_eq!(last, [0.1, 0.1 + 0.2, 1e-20]);
    }
}
