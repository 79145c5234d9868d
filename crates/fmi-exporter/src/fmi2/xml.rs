//! `modelDescription.xml` generated from a [`ModelSpec`].
//!
//! Written through quick-xml's event writer (escaping, indentation) rather
//! than `fmi-schema`, whose FMI 2.0 types cannot carry unit, min or max on
//! a variable. Its layout (attribute order, two-space indentation,
//! `<!-- Index n -->`) is part of the interface: the GUID covers this
//! file's source ([`super::guid`]). The output is checked by
//! `fmpy validate` in the Python tests and against the committed copies in
//! `modelDescription/` by `cargo test`.

use crate::model::ModelSpec;
use crate::provenance::GenerationTime;
use crate::variables::{Causality, Dependencies, Initial, Variable};
use crate::xml_writer::{
    common_attributes, element, finish, flag, put, root_attributes, type_attributes, write_default_experiment,
    write_log_categories, write_unit_definitions,
};
pub use crate::xml_writer::{escape, full_description};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};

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

/// The GUID: a hash of everything the model description is written from
/// (see [`super::guid`]), so it changes whenever anything in the interface
/// changes, and is cheap enough to work out in `fmi2Instantiate`.
pub fn guid(spec: &ModelSpec) -> String {
    super::guid::guid(spec)
}

fn write_variable(writer: &mut Writer<Vec<u8>>, spec: &ModelSpec, v: &Variable) {
    let value_reference = v.value_reference.to_string();
    let description = full_description(v);
    let mut attributes = vec![("name", v.name), ("valueReference", value_reference.as_str())];
    attributes.extend(common_attributes(v, &description));
    put(writer, Event::Start(element("ScalarVariable", &attributes)));
    let mut typed = type_attributes(v);
    if let Some(state) = v.derivative_of.and_then(|name| spec.variable_named(name)) {
        // The 1-based index of the state in ModelVariables.
        typed.push(("derivative", (state.value_reference + 1).to_string()));
    }
    let typed: Vec<(&str, &str)> = typed.iter().map(|(k, v)| (*k, v.as_str())).collect();
    put(writer, Event::Empty(element(v.kind.name(), &typed)));
    put(writer, Event::End(BytesEnd::new("ScalarVariable")));
}

/// 1-based indices (as ModelStructure counts) of the variables that match.
fn indices(spec: &ModelSpec, keep: impl Fn(&Variable) -> bool) -> Vec<usize> {
    spec.variables.iter().enumerate().filter(|(_, v)| keep(v)).map(|(i, _)| i + 1).collect()
}

fn join(list: &[usize]) -> String {
    list.iter().map(usize::to_string).collect::<Vec<_>>().join(" ")
}

fn render(spec: &ModelSpec, guid: &str, generated: Option<&GenerationTime>) -> String {
    let mut writer = Writer::new_with_indent(Vec::new(), b' ', 2);
    put(&mut writer, Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
    let generated = generated.map(GenerationTime::iso8601);
    let mut root = root_attributes(spec, ("2.0", "guid", guid), generated.as_deref());
    root.extend([("variableNamingConvention", "flat"), ("numberOfEventIndicators", "0")]);
    put(&mut writer, Event::Start(element("fmiModelDescription", &root)));

    // Capabilities, stated honestly: what the exporter implements (see the
    // README's table of functions) and what the model declares it can do.
    let capabilities = spec.capabilities;
    // Model Exchange from the same binary and declaration: the continuous
    // states are the variables their derivatives name; the events are time
    // events (no event indicators); fmi2CompletedIntegratorStep does nothing.
    put(
        &mut writer,
        Event::Empty(element(
            "ModelExchange",
            &[
                ("modelIdentifier", spec.name),
                ("needsExecutionTool", "false"),
                ("completedIntegratorStepNotNeeded", "true"),
                ("canBeInstantiatedOnlyOncePerProcess", "false"),
                ("canNotUseMemoryManagementFunctions", "true"),
                ("canGetAndSetFMUstate", flag(capabilities.fmu_state)),
                ("canSerializeFMUstate", flag(capabilities.fmu_state)),
                ("providesDirectionalDerivative", flag(capabilities.directional_derivative)),
            ],
        )),
    );
    put(
        &mut writer,
        Event::Empty(element(
            "CoSimulation",
            &[
                ("modelIdentifier", spec.name),
                ("needsExecutionTool", "false"),
                ("canHandleVariableCommunicationStepSize", flag(capabilities.variable_communication_step_size)),
                ("canInterpolateInputs", "false"),
                ("maxOutputDerivativeOrder", "0"),
                ("canRunAsynchronuously", "false"),
                ("canBeInstantiatedOnlyOncePerProcess", "false"),
                ("canNotUseMemoryManagementFunctions", "true"),
                ("canGetAndSetFMUstate", flag(capabilities.fmu_state)),
                ("canSerializeFMUstate", flag(capabilities.fmu_state)),
                ("providesDirectionalDerivative", flag(capabilities.directional_derivative)),
            ],
        )),
    );

    write_unit_definitions(&mut writer, spec);
    write_log_categories(&mut writer, spec, "fmi2");
    write_default_experiment(&mut writer, spec);

    put(&mut writer, Event::Start(BytesStart::new("ModelVariables")));
    for (index, v) in spec.variables.iter().enumerate() {
        put(&mut writer, Event::Comment(BytesText::from_escaped(format!(" Index {} ", index + 1))));
        write_variable(&mut writer, spec, v);
    }
    put(&mut writer, Event::End(BytesEnd::new("ModelVariables")));

    let inputs = indices(spec, |v| v.causality == Causality::Input);
    let outputs = indices(spec, |v| v.causality == Causality::Output);
    put(&mut writer, Event::Start(BytesStart::new("ModelStructure")));
    if !outputs.is_empty() {
        put(&mut writer, Event::Start(BytesStart::new("Outputs")));
        for &index in &outputs {
            let output = &spec.variables[index - 1];
            let deps = match output.dependencies {
                // An output that is a continuous state depends on that
                // state (a known in Model Exchange), on no input.
                Dependencies::NoInputs if spec.variables.iter().any(|d| d.derivative_of == Some(output.name)) => {
                    index.to_string()
                }
                Dependencies::NoInputs => String::new(),
                Dependencies::AllInputs => join(&inputs),
                Dependencies::Knowns(names) => join(&indices(spec, |v| names.contains(&v.name))),
            };
            let index = index.to_string();
            put(
                &mut writer,
                Event::Empty(element("Unknown", &[("index", index.as_str()), ("dependencies", deps.as_str())])),
            );
        }
        put(&mut writer, Event::End(BytesEnd::new("Outputs")));
    }
    // The state derivatives (Model Exchange), in the order of the states;
    // their dependencies are left to the default (all states and inputs).
    let derivatives = indices(spec, |v| v.derivative_of.is_some());
    if !derivatives.is_empty() {
        put(&mut writer, Event::Start(BytesStart::new("Derivatives")));
        for index in &derivatives {
            let index = index.to_string();
            put(&mut writer, Event::Empty(element("Unknown", &[("index", index.as_str())])));
        }
        put(&mut writer, Event::End(BytesEnd::new("Derivatives")));
    }
    // The initial unknowns are the outputs and state derivatives computed
    // during initialization; they may depend on any input or exact
    // parameter, so their dependencies are left to the default (all knowns).
    let initial_unknowns = indices(spec, |v| {
        (v.causality == Causality::Output && v.initial == Some(Initial::Calculated)) || v.derivative_of.is_some()
    });
    if !initial_unknowns.is_empty() {
        put(&mut writer, Event::Start(BytesStart::new("InitialUnknowns")));
        for index in initial_unknowns {
            let index = index.to_string();
            put(&mut writer, Event::Empty(element("Unknown", &[("index", index.as_str())])));
        }
        put(&mut writer, Event::End(BytesEnd::new("InitialUnknowns")));
    }
    finish(writer)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::format_number;

    #[test]
    fn the_model_declares_its_capabilities() {
        let mut spec = crate::model::test_support::spec(&[]);
        let all = model_description(&spec);
        assert!(all.contains(" canHandleVariableCommunicationStepSize=\"true\""), "{all}");
        assert!(all.contains(" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\""), "{all}");
        assert!(all.contains(" providesDirectionalDerivative=\"true\""), "{all}");
        spec.capabilities = crate::Capabilities {
            variable_communication_step_size: false,
            fmu_state: false,
            directional_derivative: false,
        };
        let none = model_description(&spec);
        assert!(none.contains(" providesDirectionalDerivative=\"false\""), "{none}");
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
