//! `modelDescription.xml` generated from a [`ModelSpec`].
//!
//! Written by hand rather than through `fmi-schema`: its FMI 2.0 types
//! cannot carry unit, min or max on a variable. The output is checked by
//! `fmpy validate` in the Python tests and against the committed copies in
//! `modelDescription/` by `cargo test`.

use crate::logging::LogCategory;
use crate::model::ModelSpec;
use crate::provenance::GenerationTime;
use crate::variables::{Causality, Dependencies, Initial, Type, Variable, format_number};
use sha2::{Digest, Sha256};
use std::fmt::Write;

/// The `modelDescription.xml` of a model without `generationDateAndTime`:
/// everything that follows from the code alone. This is what
/// `modelDescription/<Model>.xml` commits and what the GUID hashes.
pub fn model_description(spec: &ModelSpec) -> String {
    render(spec, &guid(spec), None)
}

/// The `modelDescription.xml` packaged in the `.fmu`: [`model_description`]
/// plus the one attribute `generationDateAndTime`.
pub fn packaged_model_description(spec: &ModelSpec, generated: &GenerationTime) -> String {
    render(spec, &guid(spec), Some(generated))
}

/// The GUID: a hash of the model description (with the GUID left empty and
/// without the generation time), so it changes whenever anything in the
/// interface changes, and only then.
pub fn guid(spec: &ModelSpec) -> String {
    let digest = Sha256::digest(render(spec, "", None).as_bytes());
    let hex: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
}

/// Escapes the XML markup characters of an attribute value or text.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The description as written to the XML: the declared text, plus the
/// strictness of a bound that FMI's inclusive min/max cannot express.
pub fn full_description(v: &Variable) -> String {
    let strict = v.min.is_some_and(|b| b.exclusive) || v.max.is_some_and(|b| b.exclusive);
    if strict { format!("{} (valid: {})", v.description, v.range_text()) } else { v.description.to_string() }
}

fn write_variable(out: &mut String, v: &Variable) {
    let _ = write!(
        out,
        "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        escape(v.name),
        v.value_reference,
        escape(&full_description(v)),
        v.causality.name(),
        v.variability.name()
    );
    if let Some(initial) = v.initial {
        out.push_str(match initial {
            Initial::Exact => " initial=\"exact\"",
            Initial::Calculated => " initial=\"calculated\"",
        });
    }
    out.push_str(">\n      <");
    out.push_str(v.kind.name());
    let mut attribute = |name: &str, value: String| {
        let _ = write!(out, " {name}=\"{}\"", escape(&value));
    };
    if let Some(unit) = v.unit {
        attribute("unit", unit.to_string());
    }
    if let Some(display) = v.display_unit {
        attribute("displayUnit", display.to_string());
    }
    let number = |x: f64, kind: Type| match kind {
        Type::Integer => format!("{}", x as i64),
        _ => format_number(x),
    };
    if let Some(min) = v.min {
        attribute("min", number(min.value, v.kind));
    }
    if let Some(max) = v.max {
        attribute("max", number(max.value, v.kind));
    }
    if let Some(nominal) = v.nominal {
        attribute("nominal", format_number(nominal));
    }
    if let Some(start) = v.start {
        let text = match v.kind {
            Type::Boolean => (if start != 0.0 { "true" } else { "false" }).to_string(),
            kind => number(start, kind),
        };
        attribute("start", text);
    }
    out.push_str("/>\n    </ScalarVariable>\n");
}

/// 1-based indices (as ModelStructure counts) of the variables that match.
fn indices(spec: &ModelSpec, keep: impl Fn(&Variable) -> bool) -> Vec<usize> {
    spec.variables.iter().enumerate().filter(|(_, v)| keep(v)).map(|(i, _)| i + 1).collect()
}

fn join(list: &[usize]) -> String {
    list.iter().map(usize::to_string).collect::<Vec<_>>().join(" ")
}

fn render(spec: &ModelSpec, guid: &str, generated: Option<&GenerationTime>) -> String {
    let mut out = String::new();
    let generated = generated.map(|time| format!(" generationDateAndTime=\"{}\"", time.iso8601())).unwrap_or_default();
    let _ = write!(
        out,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <fmiModelDescription fmiVersion=\"2.0\" modelName=\"{name}\" guid=\"{guid}\" description=\"{description}\" \
         author=\"{author}\" version=\"{version}\" copyright=\"{copyright}\" license=\"{license}\" \
         generationTool=\"{tool}\"{generated} variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n",
        name = escape(spec.name),
        description = escape(spec.description),
        author = escape(spec.provenance.author),
        version = escape(spec.provenance.version),
        copyright = escape(spec.provenance.copyright),
        license = escape(spec.provenance.license),
        tool = spec.provenance.generation_tool,
    );
    // Capabilities, stated honestly: what the exporter implements (see the
    // README's table of functions) and what the model declares it can do.
    let flag = |on: bool| if on { "true" } else { "false" };
    let capabilities = spec.capabilities;
    let _ = writeln!(
        out,
        "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
         canHandleVariableCommunicationStepSize=\"{}\" canInterpolateInputs=\"false\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"{}\" canSerializeFMUstate=\"{}\" providesDirectionalDerivative=\"false\"/>",
        escape(spec.name),
        flag(capabilities.variable_communication_step_size),
        flag(capabilities.fmu_state),
        flag(capabilities.fmu_state),
    );

    let mut used_units: Vec<&crate::Unit> =
        spec.units.iter().filter(|u| spec.variables.iter().any(|v| v.unit == Some(u.name))).collect();
    used_units.sort_by_key(|u| u.name);
    if !used_units.is_empty() {
        out.push_str("  <UnitDefinitions>\n");
        for unit in used_units {
            let _ = write!(out, "    <Unit name=\"{}\">\n      <BaseUnit", escape(unit.name));
            for (name, exponent) in unit.base.exponents() {
                if exponent != 0 {
                    let _ = write!(out, " {name}=\"{exponent}\"");
                }
            }
            out.push_str("/>\n");
            for display in unit.display_units {
                let _ = writeln!(
                    out,
                    "      <DisplayUnit name=\"{}\" factor=\"{}\"/>",
                    escape(display.name),
                    format_number(display.factor)
                );
            }
            out.push_str("    </Unit>\n");
        }
        out.push_str("  </UnitDefinitions>\n");
    }

    out.push_str("  <LogCategories>\n");
    for category in LogCategory::ALL {
        let _ = writeln!(
            out,
            "    <Category name=\"{}\" description=\"{}\"/>",
            category.name(),
            escape(category.description())
        );
    }
    out.push_str("  </LogCategories>\n");

    let experiment = spec.default_experiment;
    let _ = writeln!(
        out,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        format_number(experiment.start_time),
        format_number(experiment.stop_time),
        format_number(experiment.step_size)
    );

    out.push_str("  <ModelVariables>\n");
    for (index, v) in spec.variables.iter().enumerate() {
        let _ = writeln!(out, "    <!-- Index {} -->", index + 1);
        write_variable(&mut out, v);
    }
    out.push_str("  </ModelVariables>\n");

    let inputs = indices(spec, |v| v.causality == Causality::Input);
    let outputs = indices(spec, |v| v.causality == Causality::Output);
    out.push_str("  <ModelStructure>\n");
    if !outputs.is_empty() {
        out.push_str("    <Outputs>\n");
        for &index in &outputs {
            let deps = match spec.variables[index - 1].dependencies {
                Dependencies::NoInputs => String::new(),
                Dependencies::AllInputs => join(&inputs),
            };
            let _ = writeln!(out, "      <Unknown index=\"{index}\" dependencies=\"{deps}\"/>");
        }
        out.push_str("    </Outputs>\n");
    }
    // In co-simulation the initial unknowns are the outputs computed during
    // initialization; they may depend on any input or exact parameter, so
    // their dependencies are left to the default (all knowns).
    let initial_unknowns =
        indices(spec, |v| v.causality == Causality::Output && v.initial == Some(Initial::Calculated));
    if !initial_unknowns.is_empty() {
        out.push_str("    <InitialUnknowns>\n");
        for index in initial_unknowns {
            let _ = writeln!(out, "      <Unknown index=\"{index}\"/>");
        }
        out.push_str("    </InitialUnknowns>\n");
    }
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_declares_its_capabilities() {
        struct Inert;
        impl crate::Model for Inert {
            fn do_step(&mut self, _: &mut crate::Values, _: f64, _: f64) -> Result<(), String> {
                Ok(())
            }
        }
        static PROVENANCE: crate::Provenance = crate::provenance!(tool = "test", copyright = "");
        let mut spec = ModelSpec {
            name: "M",
            description: "",
            variables: &[],
            units: &[],
            provenance: &PROVENANCE,
            default_experiment: crate::DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 },
            capabilities: crate::Capabilities::ALL,
            documentation_html: "",
            create: || Box::new(Inert),
        };
        let all = model_description(&spec);
        assert!(all.contains(" canHandleVariableCommunicationStepSize=\"true\""), "{all}");
        assert!(all.contains(" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\""), "{all}");
        spec.capabilities = crate::Capabilities { variable_communication_step_size: false, fmu_state: false };
        let none = model_description(&spec);
        assert!(none.contains(" canHandleVariableCommunicationStepSize=\"false\""), "{none}");
        assert!(none.contains(" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\""), "{none}");
        assert_ne!(guid(&spec), guid(&ModelSpec { capabilities: crate::Capabilities::ALL, ..spec }));
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(escape("a<b & \"c\" > 'd'"), "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
    }

    #[test]
    fn formats_numbers_round_trip() {
        for x in [0.0, 1.0, -31.0, 0.2, 9.81, 1e-3, 57.29577951308232, 1e-9, 1e300, -2.5e-7] {
            assert_eq!(format_number(x).parse::<f64>().unwrap(), x, "{x}");
        }
        assert_eq!(format_number(1e-9), "1e-9");
    }
}
