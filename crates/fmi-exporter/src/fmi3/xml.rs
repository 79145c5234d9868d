//! The FMI 3.0 `modelDescription.xml` from the same [`ModelSpec`] as the
//! FMI 2.0 one ([`crate::fmi2::xml`]): what differs is the schema. Variables
//! are typed elements (`<Float64>`, `<Int32>`, `<Boolean>`) with their
//! attributes on the element, references go by value reference rather
//! than by index, FMI 3.0 wants exactly one independent variable (time,
//! [`time_value_reference`]), and the capability flags have their 3.0 names.
//! Its layout is part of the interface: the instantiation token covers
//! this file's source ([`crate::fmi2::guid`]). Checked by `fmpy validate`
//! in the Python tests and against the committed copies in
//! `modelDescription/fmi3/` by `cargo test`.

use crate::model::ModelSpec;
use crate::provenance::GenerationTime;
use crate::variables::{Causality, Dependencies, Initial, Type, Variable};
use crate::xml_writer::{
    common_attributes, element, finish, flag, full_description, put, root_attributes, type_attributes,
    write_default_experiment, write_log_categories, write_unit_definitions,
};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

/// The `modelDescription.xml` without `generationDateAndTime`, as
/// `modelDescription/fmi3/<Model>.xml` commits it and the token hashes it.
pub fn model_description(spec: &ModelSpec) -> String {
    render(spec, &instantiation_token(spec), None)
}

/// The `modelDescription.xml` packaged in the `.fmu`: [`model_description`]
/// plus the one attribute `generationDateAndTime`.
pub fn packaged_model_description(spec: &ModelSpec, generated: &GenerationTime) -> String {
    render(spec, &instantiation_token(spec), Some(generated))
}

/// The instantiation token: a hash of everything the FMI 3.0 description is
/// written from (the declaration and this writer's code, as the FMI 2.0
/// GUID: [`crate::fmi2::guid`]), so it changes whenever the interface
/// does. It differs from the GUID: an FMI 2.0 instance is not an FMI 3.0 one.
pub fn instantiation_token(spec: &ModelSpec) -> String {
    crate::fmi2::guid::instantiation_token(spec)
}

/// The value reference of the independent variable `time`, which FMI 3.0
/// requires and the model's table does not hold: the one after the last
/// variable's, so every declared variable keeps its value reference.
pub fn time_value_reference(spec: &ModelSpec) -> u32 {
    spec.variables.len() as u32
}

/// The element name of a type in FMI 3.0.
pub fn type_name(kind: Type) -> &'static str {
    match kind {
        Type::Real => "Float64",
        Type::Integer => "Int32",
        Type::Boolean => "Boolean",
    }
}

/// The attributes a variable takes from its declared type rather than
/// carrying them itself: the schema allows both, and hosts whose FMI 3.0
/// reader knows them only on types (fmi-sim 0.7's) read them there.
const ON_THE_TYPE: [&str; 3] = ["unit", "displayUnit", "nominal"];

/// The `<Float64Type>` of a variable with a unit, display unit or nominal
/// value: its name and those attributes. Variables alike share one type.
fn declared_type(v: &Variable) -> Option<(String, Vec<(&'static str, String)>)> {
    let attributes: Vec<(&str, String)> =
        type_attributes(v).into_iter().filter(|(k, _)| ON_THE_TYPE.contains(k)).collect();
    if attributes.is_empty() {
        return None;
    }
    // "rad", "rad in deg", "nominal 2": readable and distinct per combination.
    let name = attributes
        .iter()
        .map(|(k, value)| match *k {
            "unit" => value.clone(),
            "displayUnit" => format!("in {value}"),
            _ => format!("nominal {value}"),
        })
        .collect::<Vec<_>>()
        .join(" ");
    Some((name, attributes))
}

fn write_type_definitions(writer: &mut Writer<Vec<u8>>, spec: &ModelSpec) {
    let mut types: Vec<(String, Vec<(&str, String)>)> = Vec::new();
    for declared in spec.variables.iter().filter_map(declared_type) {
        if !types.iter().any(|(name, _)| *name == declared.0) {
            types.push(declared);
        }
    }
    if types.is_empty() {
        return;
    }
    types.sort_by(|a, b| a.0.cmp(&b.0));
    put(writer, Event::Start(BytesStart::new("TypeDefinitions")));
    for (name, attributes) in &types {
        let mut all = vec![("name", name.as_str())];
        all.extend(attributes.iter().map(|(k, v)| (*k, v.as_str())));
        put(writer, Event::Empty(element("Float64Type", &all)));
    }
    put(writer, Event::End(BytesEnd::new("TypeDefinitions")));
}

fn write_variable(writer: &mut Writer<Vec<u8>>, spec: &ModelSpec, v: &Variable) {
    let value_reference = v.value_reference.to_string();
    let description = full_description(v);
    let typed = type_attributes(v);
    let declared = declared_type(v).map(|(name, _)| name);
    let derivative =
        v.derivative_of.and_then(|name| spec.variable_named(name)).map(|state| state.value_reference.to_string());
    let mut attributes = vec![("name", v.name), ("valueReference", value_reference.as_str())];
    attributes.extend(common_attributes(v, &description));
    if let Some(declared) = &declared {
        attributes.push(("declaredType", declared.as_str()));
    }
    attributes.extend(typed.iter().filter(|(k, _)| !ON_THE_TYPE.contains(k)).map(|(k, v)| (*k, v.as_str())));
    if let Some(derivative) = &derivative {
        // FMI 3.0 names the state by its value reference.
        attributes.push(("derivative", derivative.as_str()));
    }
    put(writer, Event::Empty(element(type_name(v.kind), &attributes)));
}

/// Value references of the variables that match.
fn value_references(spec: &ModelSpec, keep: impl Fn(&Variable) -> bool) -> Vec<u32> {
    spec.variables.iter().filter(|v| keep(v)).map(|v| v.value_reference).collect()
}

fn join(list: &[u32]) -> String {
    list.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
}

fn render(spec: &ModelSpec, token: &str, generated: Option<&GenerationTime>) -> String {
    let mut writer = Writer::new_with_indent(Vec::new(), b' ', 2);
    put(&mut writer, Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
    let generated = generated.map(GenerationTime::iso8601);
    // variableNamingConvention is left to its default, "flat" (fmi-sim 0.7
    // does not read the attribute).
    let root = root_attributes(spec, ("3.0", "instantiationToken", token), generated.as_deref());
    put(&mut writer, Event::Start(element("fmiModelDescription", &root)));

    // Capabilities, stated honestly: what the exporter implements (see the
    // README's FMI 3.0 section) and what the model declares it can do. Not
    // provided: adjoint derivatives, per-element dependencies (no arrays),
    // event mode in co-simulation, early return, intermediate update,
    // fmi3EvaluateDiscreteStates, and Scheduled Execution (no clocks).
    let capabilities = spec.capabilities;
    let fmu_state = flag(capabilities.fmu_state);
    let directional = flag(capabilities.directional_derivative);
    let common = [
        ("modelIdentifier", spec.name),
        ("needsExecutionTool", "false"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canGetAndSetFMUState", fmu_state),
        ("canSerializeFMUState", fmu_state),
        ("providesDirectionalDerivatives", directional),
        ("providesAdjointDerivatives", "false"),
        ("providesPerElementDependencies", "false"),
    ];
    let mut model_exchange = common.to_vec();
    // fmi3CompletedIntegratorStep does nothing: the events are time events.
    model_exchange.extend([("needsCompletedIntegratorStep", "false"), ("providesEvaluateDiscreteStates", "false")]);
    put(&mut writer, Event::Empty(element("ModelExchange", &model_exchange)));
    let mut co_simulation = common.to_vec();
    co_simulation.extend([
        ("canHandleVariableCommunicationStepSize", flag(capabilities.variable_communication_step_size)),
        ("maxOutputDerivativeOrder", "0"),
        ("providesIntermediateUpdate", "false"),
        ("mightReturnEarlyFromDoStep", "false"),
        ("canReturnEarlyAfterIntermediateUpdate", "false"),
        ("hasEventMode", "false"),
        ("providesEvaluateDiscreteStates", "false"),
    ]);
    put(&mut writer, Event::Empty(element("CoSimulation", &co_simulation)));

    write_unit_definitions(&mut writer, spec);
    write_type_definitions(&mut writer, spec);
    write_log_categories(&mut writer, spec, "fmi3");
    write_default_experiment(&mut writer, spec);

    put(&mut writer, Event::Start(BytesStart::new("ModelVariables")));
    let time = time_value_reference(spec).to_string();
    put(
        &mut writer,
        Event::Empty(element(
            "Float64",
            &[
                ("name", "time"),
                ("valueReference", time.as_str()),
                ("description", "Simulation time"),
                ("causality", "independent"),
                ("variability", "continuous"),
            ],
        )),
    );
    for v in spec.variables {
        write_variable(&mut writer, spec, v);
    }
    put(&mut writer, Event::End(BytesEnd::new("ModelVariables")));

    let inputs = value_references(spec, |v| v.causality == Causality::Input);
    let is_state = |v: &Variable| spec.variables.iter().any(|d| d.derivative_of == Some(v.name));
    put(&mut writer, Event::Start(BytesStart::new("ModelStructure")));
    for output in spec.variables.iter().filter(|v| v.causality == Causality::Output) {
        let dependencies = match output.dependencies {
            // An output that is a continuous state depends on that state
            // (a known in Model Exchange), on no input.
            Dependencies::NoInputs if is_state(output) => output.value_reference.to_string(),
            Dependencies::NoInputs => String::new(),
            Dependencies::AllInputs => join(&inputs),
            Dependencies::Knowns(names) => join(&value_references(spec, |v| names.contains(&v.name))),
        };
        let value_reference = output.value_reference.to_string();
        put(
            &mut writer,
            Event::Empty(element(
                "Output",
                &[("valueReference", value_reference.as_str()), ("dependencies", dependencies.as_str())],
            )),
        );
    }
    // The state derivatives, in the order of the states; their dependencies
    // are left to the default (all states and inputs).
    for derivative in value_references(spec, |v| v.derivative_of.is_some()) {
        let value_reference = derivative.to_string();
        put(&mut writer, Event::Empty(element("ContinuousStateDerivative", &[("valueReference", &value_reference)])));
    }
    // The initial unknowns: the calculated outputs, and the calculated states
    // and state derivatives; dependencies left to the default (all knowns).
    let calculated = |v: &Variable| v.initial == Some(Initial::Calculated);
    let initial_unknowns = value_references(spec, |v| {
        calculated(v) && (v.causality == Causality::Output || v.derivative_of.is_some() || is_state(v))
    });
    for unknown in initial_unknowns {
        let value_reference = unknown.to_string();
        put(&mut writer, Event::Empty(element("InitialUnknown", &[("valueReference", &value_reference)])));
    }
    finish(writer)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_token_follows_the_description_and_differs_from_the_guid() {
        let spec = crate::model::test_support::spec(&[]);
        let token = instantiation_token(&spec);
        assert!(model_description(&spec).contains(&format!(" instantiationToken=\"{token}\"")));
        assert_ne!(token, crate::fmi2::xml::guid(&spec));
        let none = ModelSpec { capabilities: crate::Capabilities { fmu_state: false, ..spec.capabilities }, ..spec };
        assert_ne!(instantiation_token(&none), token);
        assert!(model_description(&none).contains(" canGetAndSetFMUState=\"false\" canSerializeFMUState=\"false\""));
    }

    #[test]
    fn time_is_the_one_independent_variable_after_the_declared_ones() {
        let spec = crate::model::test_support::spec(&[]);
        let text = model_description(&spec);
        assert_eq!(text.matches("causality=\"independent\"").count(), 1);
        let time = format!("name=\"time\" valueReference=\"{}\"", spec.variables.len());
        assert!(text.contains(&time), "{text}");
    }
}
