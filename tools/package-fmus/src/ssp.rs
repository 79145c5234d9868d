//! A general SSP 1.0 writer: a system of FMU components, the connections
//! between their variables and one parameter set, written as
//! `SystemStructure.ssd` and packed with the FMUs into a `.ssp` archive.
//!
//! Nothing in here knows about flexible joints. Components refer to the
//! [`ModelSpec`] of their FMU, so every connector, connection and parameter
//! value is checked against the FMU's own declaration before anything is
//! written ([`System::check`]).
//!
//! Parameter sets are SSV files (`resources/<set>.<Model>.ssv`, one per
//! component the set gives values to, written by `fmi_exporter::ssv`), which
//! the components' `ssd:ParameterBinding source="..."` refer to.
//!
//! One bound parameter set per file, on purpose: SSP 1.0 applies *all*
//! parameter bindings of a component in order (later ones override earlier
//! ones), so alternative cases bound side by side are not alternatives for a
//! conforming host. Every SSV file of a set carries the set's name in its
//! `ssv:ParameterSet`, which hosts that select sets by name (ecos) and hosts
//! that take the first set (libcosim) read the same way. The other sets a
//! system has (`System::other_parameter_sets`) are in `resources/` too, not
//! bound: a host loads one by name (`study/hosts.py`).

use fmi_exporter::ModelSpec;
use fmi_exporter::fmi2::xml::escape;
use fmi_exporter::model::DefaultExperiment;
use fmi_exporter::ssv;
use fmi_exporter::variables::{Causality, Variable};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// The MIME type SSP 1.0 gives FMUs whose binaries are shared libraries.
const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";

/// The namespace of the Open Simulation Platform's annotations (libcosim).
const OSP_NAMESPACE: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

/// The namespace OMSimulator's schema (`oms.xsd`) and its own SSD files use
/// for its annotations: the schema's address, as OMSimulator writes it.
pub const OMS_NAMESPACE: &str = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// The tolerances of OMSimulator's fixed-step master, its own defaults
/// (the attributes are required; the master uses no error control).
const OMS_TOLERANCE: &str = "0.0001";

/// One FMU instance of the system.
#[derive(Clone, Copy)]
pub struct Component {
    /// The instance name, unique in the system (SSD element name).
    pub name: &'static str,
    pub model: &'static ModelSpec,
}

impl Component {
    /// Where the FMU is stored in the archive.
    pub fn source(&self) -> String {
        format!("resources/{}.fmu", self.model.name)
    }
}

/// A variable of a component, named as in the component's model description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Endpoint {
    pub component: &'static str,
    pub variable: &'static str,
}

/// An output of one component feeding an input of another.
#[derive(Clone, Copy, Debug)]
pub struct Connection {
    pub from: Endpoint,
    pub to: Endpoint,
}

/// The value a parameter set gives one variable (Integers and Booleans as
/// exact f64, as in the FMI layer's value store).
#[derive(Clone, Copy, Debug)]
pub struct ParameterValue {
    pub target: Endpoint,
    pub value: f64,
}

#[derive(Clone, Debug)]
pub struct ParameterSet {
    /// The name hosts select the set by.
    pub name: &'static str,
    pub description: &'static str,
    pub values: Vec<ParameterValue>,
    /// What the set's SSV file for a component says it holds, where that is
    /// less than the whole set (`description`): (component, description).
    pub component_descriptions: Vec<(&'static str, &'static str)>,
}

impl ParameterSet {
    /// The SSV file of the set's values for `component`, in the archive:
    /// `resources/<name, spaces as _>.<Model>.ssv`.
    pub fn file(&self, component: &Component) -> String {
        format!("resources/{}.{}.ssv", self.name.replace(' ', "_"), component.model.name)
    }

    /// The set's values for `component` as an SSV parameter set (each
    /// variable looked up in the component's model).
    pub fn ssv(&self, system: &System, component: &Component) -> Result<ssv::ParameterSet, String> {
        let mut values = Vec::new();
        for p in self.values.iter().filter(|p| p.target.component == component.name) {
            values.push(ssv::Value { variable: system.variable(p.target)?, value: p.value });
        }
        let description = self
            .component_descriptions
            .iter()
            .find(|(name, _)| *name == component.name)
            .map_or(self.description, |&(_, description)| description);
        Ok(ssv::ParameterSet { name: self.name, description, values })
    }
}

#[derive(Clone)]
pub struct System {
    /// The name of the SSD and of its top-level system.
    pub name: &'static str,
    pub description: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    /// The parameter set the SSD binds.
    pub parameters: ParameterSet,
    /// Further sets, shipped in `resources/` but not bound.
    pub other_parameter_sets: Vec<ParameterSet>,
    /// Start and stop time, and the fixed communication step, written as
    /// two vendor annotations: OSP's, which libcosim reads its step size
    /// from, and OpenModelica's, without which OMSimulator cannot tell what
    /// kind of system it is loading.
    pub experiment: DefaultExperiment,
}

impl System {
    fn component(&self, name: &str) -> Result<&Component, String> {
        self.components
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| format!("{}: no component named {name}", self.name))
    }

    fn variable(&self, endpoint: Endpoint) -> Result<&'static Variable, String> {
        let model = self.component(endpoint.component)?.model;
        model.variables.iter().find(|v| v.name == endpoint.variable).ok_or_else(|| {
            format!("{}: {} ({}) has no variable {}", self.name, endpoint.component, model.name, endpoint.variable)
        })
    }

    /// Checks that the system is what its FMUs can do: unique component
    /// names; each connection from an output to an input of the same type,
    /// each input fed at most once; each parameter value aimed at a
    /// variable SSP 1.0 lets a parameter set change (not constant, and an
    /// input or `initial="exact"`), once, within its declared range.
    pub fn check(&self) -> Result<(), String> {
        for (i, c) in self.components.iter().enumerate() {
            if self.components[..i].iter().any(|d| d.name == c.name) {
                return Err(format!("{}: component name {} used twice", self.name, c.name));
            }
        }
        for (i, connection) in self.connections.iter().enumerate() {
            let (from, to) = (self.variable(connection.from)?, self.variable(connection.to)?);
            let text = |e: Endpoint| format!("{}.{}", e.component, e.variable);
            let described = format!("{}: connection {} -> {}", self.name, text(connection.from), text(connection.to));
            if from.causality != Causality::Output || to.causality != Causality::Input {
                return Err(format!("{described} does not lead from an output to an input"));
            }
            if from.kind != to.kind {
                return Err(format!("{described} joins a {} to a {}", from.kind.name(), to.kind.name()));
            }
            if self.connections[..i].iter().any(|c| c.to == connection.to) {
                return Err(format!("{described}: {} is already fed by another connection", text(connection.to)));
            }
        }
        let sets = || std::iter::once(&self.parameters).chain(&self.other_parameter_sets);
        for (i, set) in sets().enumerate() {
            if sets().take(i).any(|other| other.name.replace(' ', "_") == set.name.replace(' ', "_")) {
                return Err(format!("{}: two parameter sets named {}", self.name, set.name));
            }
            for component in &self.components {
                set.ssv(self, component)?.check().map_err(|e| format!("{}: {}: {e}", self.name, component.name))?;
            }
            if let Some(p) = set.values.iter().find(|p| self.component(p.target.component).is_err()) {
                return Err(format!(
                    "{}: parameter set {}: no component named {}",
                    self.name, set.name, p.target.component
                ));
            }
        }
        let e = self.experiment;
        if !(e.start_time.is_finite() && e.stop_time > e.start_time && e.step_size > 0.0) {
            return Err(format!("{}: default experiment {e:?} is not a forward run with a positive step", self.name));
        }
        Ok(())
    }
}

/// The type element of a connector: `<ssc:Real unit="rad"/>`. Units refer
/// to the SSD's `<Units>`.
fn type_element(out: &mut String, variable: &Variable) {
    let _ = write!(out, "<ssc:{}", variable.kind.name());
    if let Some(unit) = variable.unit {
        let _ = write!(out, " unit=\"{}\"", escape(unit));
    }
    out.push_str("/>");
}

/// The connectors of a component: every output, and the inputs that a
/// connection feeds. Unconnected inputs are left out because fmpy 0.3.32's
/// `simulate_ssp` wires a connector without a connection to the source of
/// the connector before it.
fn connectors<'a>(system: &'a System, component: &'a Component) -> impl Iterator<Item = &'static Variable> + 'a {
    component.model.variables.iter().filter(move |v| match v.causality {
        Causality::Output => true,
        Causality::Input => {
            system.connections.iter().any(|c| c.to == Endpoint { component: component.name, variable: v.name })
        }
        _ => false,
    })
}

/// `SystemStructure.ssd` of a system (which must pass [`System::check`]).
pub fn system_structure_description(system: &System) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <ssd:SystemStructureDescription version=\"1.0\" name=\"{name}\" generationTool=\"{tool}\"\n    \
         xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\"\n    \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\"\n    \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\"\n    \
         xmlns:osp=\"{OSP_NAMESPACE}\"\n    \
         xmlns:oms=\"{OMS_NAMESPACE}\">",
        name = escape(system.name),
        tool = system.components.first().map_or("", |c| c.model.provenance.generation_tool),
    );
    let _ = writeln!(
        out,
        "  <ssd:System name=\"{}\" description=\"{}\">",
        escape(system.name),
        escape(&system.description)
    );
    out.push_str("    <ssd:Elements>\n");
    for component in &system.components {
        let _ = writeln!(
            out,
            "      <ssd:Component name=\"{}\" type=\"{FMU_TYPE}\" source=\"{}\">",
            escape(component.name),
            escape(&component.source())
        );
        out.push_str("        <ssd:Connectors>\n");
        for v in connectors(system, component) {
            let _ =
                write!(out, "          <ssd:Connector name=\"{}\" kind=\"{}\">", escape(v.name), v.causality.name());
            type_element(&mut out, v);
            out.push_str("</ssd:Connector>\n");
        }
        out.push_str("        </ssd:Connectors>\n");
        let set = &system.parameters;
        if set.values.iter().any(|p| p.target.component == component.name) {
            let _ = writeln!(
                out,
                "        <ssd:ParameterBindings>\n          \
                 <ssd:ParameterBinding type=\"{}\" source=\"{}\"/>\n        </ssd:ParameterBindings>",
                ssv::MIME_TYPE,
                escape(&set.file(component))
            );
        }
        out.push_str("      </ssd:Component>\n");
    }
    out.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for c in &system.connections {
        let _ = writeln!(
            out,
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
            escape(c.from.component),
            escape(c.from.variable),
            escape(c.to.component),
            escape(c.to.variable)
        );
    }
    out.push_str("    </ssd:Connections>\n");
    // Annotations come last in an ssd:System (SSP 1.0's TSystem).
    let _ = writeln!(
        out,
        "    <ssd:Annotations>\n      <ssc:Annotation type=\"org.openmodelica\">\n        <oms:Annotations>\n          \
         <oms:SimulationInformation>\n            <oms:FixedStepMaster description=\"oms-ma\" stepSize=\"{}\" \
         absoluteTolerance=\"{OMS_TOLERANCE}\" relativeTolerance=\"{OMS_TOLERANCE}\"/>\n          \
         </oms:SimulationInformation>\n        </oms:Annotations>\n      </ssc:Annotation>\n    </ssd:Annotations>",
        number_text::compact(system.experiment.step_size)
    );
    out.push_str("  </ssd:System>\n");

    // The units the components declare, each once.
    let mut declared: Vec<&fmi_exporter::Unit> = Vec::new();
    for unit in system.components.iter().flat_map(|c| c.model.units) {
        if !declared.iter().any(|d| d.name == unit.name) {
            declared.push(unit);
        }
    }
    let mut used_units: Vec<&fmi_exporter::Unit> = declared
        .into_iter()
        .filter(|u| system.components.iter().any(|c| connectors(system, c).any(|v| v.unit == Some(u.name))))
        .collect();
    used_units.sort_by_key(|u| u.name);
    if !used_units.is_empty() {
        out.push_str("  <ssd:Units>\n");
        for unit in used_units {
            let _ = write!(out, "    <ssc:Unit name=\"{}\"><ssc:BaseUnit", escape(unit.name));
            for (name, exponent) in unit.base.exponents() {
                if exponent != 0 {
                    let _ = write!(out, " {name}=\"{exponent}\"");
                }
            }
            out.push_str("/></ssc:Unit>\n");
        }
        out.push_str("  </ssd:Units>\n");
    }

    let e = system.experiment;
    let _ = write!(
        out,
        "  <ssd:DefaultExperiment startTime=\"{}\" stopTime=\"{}\">\n    <ssd:Annotations>\n      \
         <ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm>\n          \
         <osp:FixedStepAlgorithm baseStepSize=\"{}\"/>\n        </osp:Algorithm>\n      </ssc:Annotation>\n    \
         </ssd:Annotations>\n  </ssd:DefaultExperiment>\n</ssd:SystemStructureDescription>\n",
        number_text::compact(e.start_time),
        number_text::compact(e.stop_time),
        number_text::compact(e.step_size)
    );
    out
}

/// The SSV files of every parameter set of the system (bound or not), each
/// with its path in the archive (`resources/<set>.<Model>.ssv`): one per
/// set and component it gives values to.
pub fn parameter_set_files(system: &System) -> Result<Vec<(String, String)>, String> {
    let mut files = Vec::new();
    for set in std::iter::once(&system.parameters).chain(&system.other_parameter_sets) {
        for component in &system.components {
            let values = set.ssv(system, component)?;
            if !values.values.is_empty() {
                files.push((set.file(component), ssv::parameter_set_file(&values)));
            }
        }
    }
    Ok(files)
}

/// Writes the `.ssp` archive: `SystemStructure.ssd`, the SSV files of its
/// parameter sets, and every component's
/// FMU under `resources/`, read from `<fmu_folder>/<Model>.fmu` (each model
/// stored once, however many components use it).
pub fn write_ssp(system: &System, fmu_folder: &Path, destination: &Path) -> Result<(), String> {
    system.check()?;
    let io = |e: &dyn std::fmt::Display| format!("{}: {e}", destination.display());
    let mut zip = zip::ZipWriter::new(std::fs::File::create(destination).map_err(|e| io(&e))?);
    let deflated = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("SystemStructure.ssd", deflated).map_err(|e| io(&e))?;
    zip.write_all(system_structure_description(system).as_bytes()).map_err(|e| io(&e))?;
    for (name, content) in parameter_set_files(system)? {
        zip.start_file(name, deflated).map_err(|e| io(&e))?;
        zip.write_all(content.as_bytes()).map_err(|e| io(&e))?;
    }
    let mut stored: Vec<&str> = Vec::new();
    for component in &system.components {
        if stored.contains(&component.model.name) {
            continue;
        }
        stored.push(component.model.name);
        let fmu = fmu_folder.join(format!("{}.fmu", component.model.name));
        let bytes = std::fs::read(&fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
        // An FMU is already compressed: stored as it is.
        zip.start_file(
            component.source(),
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored),
        )
        .map_err(|e| io(&e))?;
        zip.write_all(&bytes).map_err(|e| io(&e))?;
    }
    zip.finish().map_err(|e| io(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_exporter::declare_variables;
    use fmi_exporter::{Model, Values};

    declare_variables! {
        enum Source {
            Out = Variable::real("y", "an output").state_output("y0").unit("rad"),
            Flag = Variable::boolean("on", "a Boolean output").computed_output(),
            Gain = Variable::real("gain", "a parameter").parameter(2.0).above(0.0),
            Mode = Variable::integer("mode", "a fixed parameter").parameter(0.0).fixed().min(0.0).max(2.0),
            Start = Variable::real("y0", "the initial value of y").parameter(1.0).fixed(),
        }
    }
    declare_variables! {
        enum Sink {
            In = Variable::real("u", "an input").input(0.0).unit("rad"),
            Computed = Variable::real("z", "a calculated output").feedthrough_output(),
        }
    }

    struct Inert;
    impl Model for Inert {
        fn do_step(&mut self, _: &mut Values, _: f64, _: f64) -> Result<(), String> {
            Ok(())
        }
    }

    static SOURCE: ModelSpec = ModelSpec {
        name: "Source",
        description: "test source",
        variables: Source::VARIABLES,
        units: flexjoint_fmu::models::units::UNITS,
        provenance: &flexjoint_fmu::models::PROVENANCE,
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 },
        capabilities: fmi_exporter::Capabilities::ALL,
        log_categories: &[],
        documentation_html: "",
        create: || Box::new(Inert),
    };
    static SINK: ModelSpec = ModelSpec { name: "Sink", variables: Sink::VARIABLES, ..SOURCE };

    fn at(component: &'static str, variable: &'static str) -> Endpoint {
        Endpoint { component, variable }
    }

    fn system() -> System {
        System {
            name: "Pair",
            description: "a source feeding a sink".into(),
            components: vec![Component { name: "a", model: &SOURCE }, Component { name: "b", model: &SINK }],
            connections: vec![Connection { from: at("a", Source::Out.name()), to: at("b", Sink::In.name()) }],
            parameters: ParameterSet {
                name: "case",
                description: "a case",
                values: vec![
                    ParameterValue { target: at("a", "y0"), value: 0.5 },
                    ParameterValue { target: at("a", "mode"), value: 2.0 },
                    ParameterValue { target: at("b", "u"), value: -1.0 },
                ],
                component_descriptions: vec![("b", "the sink part of a case")],
            },
            other_parameter_sets: vec![ParameterSet {
                name: "other case",
                description: "another case",
                values: vec![ParameterValue { target: at("a", "gain"), value: 3.0 }],
                component_descriptions: Vec::new(),
            }],
            experiment: DefaultExperiment { start_time: 0.0, stop_time: 2.0, step_size: 1e-3 },
        }
    }

    #[test]
    fn writes_components_connections_parameters_and_experiment() {
        let system = system();
        system.check().unwrap();
        let ssd = system_structure_description(&system);
        for fragment in [
            r#"<ssd:Component name="a" type="application/x-fmu-sharedlibrary" source="resources/Source.fmu">"#,
            r#"<ssd:Connector name="y" kind="output"><ssc:Real unit="rad"/></ssd:Connector>"#,
            r#"<ssd:Connector name="on" kind="output"><ssc:Boolean/></ssd:Connector>"#,
            r#"<ssd:Connector name="u" kind="input"><ssc:Real unit="rad"/></ssd:Connector>"#,
            r#"<ssd:ParameterBinding type="application/x-ssp-parameter-set" source="resources/case.Source.ssv"/>"#,
            r#"<ssd:ParameterBinding type="application/x-ssp-parameter-set" source="resources/case.Sink.ssv"/>"#,
            r#"<ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>"#,
            r#"<ssc:Unit name="rad"><ssc:BaseUnit rad="1"/></ssc:Unit>"#,
            r#"<ssd:DefaultExperiment startTime="0" stopTime="2">"#,
            r#"<osp:FixedStepAlgorithm baseStepSize="0.001"/>"#,
            r#"<oms:FixedStepMaster description="oms-ma" stepSize="0.001" absoluteTolerance="0.0001" relativeTolerance="0.0001"/>"#,
        ] {
            assert!(ssd.contains(fragment), "missing {fragment} in\n{ssd}");
        }
        // Only the bound set is bound; every set is a file, one per component it sets.
        assert!(!ssd.contains("other_case"));
        let files = parameter_set_files(&system).unwrap();
        let names: Vec<&str> = files.iter().map(|(name, _)| name.as_str()).collect();
        assert_eq!(names, ["resources/case.Source.ssv", "resources/case.Sink.ssv", "resources/other_case.Source.ssv"]);
        for fragment in [
            r#"version="1.0" name="case" description="a case">"#,
            r#"<ssv:Parameter name="y0"><ssv:Real value="0.5"/></ssv:Parameter>"#,
            r#"<ssv:Parameter name="mode"><ssv:Integer value="2"/></ssv:Parameter>"#,
        ] {
            assert!(files[0].1.contains(fragment), "missing {fragment} in\n{}", files[0].1);
        }
        assert!(files[1].1.contains(r#"<ssv:Parameter name="u"><ssv:Real value="-1"/></ssv:Parameter>"#));
        // A component's file may say what it holds of the set.
        assert!(files[1].1.contains(r#"name="case" description="the sink part of a case">"#), "{}", files[1].1);
        // Parameters are not connectors, nor are inputs nothing feeds.
        assert!(!ssd.contains(r#"Connector name="gain""#));
        let mut unconnected = system.clone();
        unconnected.connections.clear();
        assert!(!system_structure_description(&unconnected).contains(r#"Connector name="u""#));
    }

    #[test]
    fn refuses_what_the_fmus_cannot_do() {
        let refused = |change: fn(&mut System), expected: &str| {
            let mut system = system();
            change(&mut system);
            let message = system.check().unwrap_err();
            assert!(message.contains(expected), "{message:?} does not say {expected:?}");
        };
        refused(|s| s.connections[0].to = at("b", "nothing"), "b (Sink) has no variable nothing");
        refused(|s| s.connections[0].from = at("c", "y"), "no component named c");
        refused(
            |s| s.connections[0] = Connection { from: at("b", "u"), to: at("a", "y") },
            "does not lead from an output to an input",
        );
        refused(|s| s.connections[0].from = at("a", "on"), "joins a Boolean to a Real");
        refused(|s| s.connections.push(s.connections[0]), "already fed by another connection");
        refused(|s| s.components.push(s.components[0]), "component name a used twice");
        refused(
            |s| s.parameters.values[0].target = at("b", "z"),
            "neither an input nor a variable with initial=\"exact\"",
        );
        refused(|s| s.parameters.values.push(s.parameters.values[0]), "y0 is given twice");
        refused(|s| s.other_parameter_sets[0].values[0].value = -1.0, "gain = -1 is invalid");
        refused(|s| s.other_parameter_sets[0].name = "case", "two parameter sets named case");
        refused(|s| s.parameters.values[0].target = at("c", "y0"), "no component named c");
        // A state output is computed: its initial value is a parameter's.
        refused(
            |s| s.parameters.values[0].target = at("a", "y"),
            "neither an input nor a variable with initial=\"exact\"",
        );
        refused(|s| s.parameters.values[1].value = 3.0, "mode = 3 is invalid");
        refused(|s| s.experiment.step_size = 0.0, "positive step");
    }
}
