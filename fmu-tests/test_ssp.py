"""The SSP files of the closed loop (dist/ClosedLoop_<controller>_<case>.ssp,
written by package-fmus): valid SSP 1.0, the FMUs of dist/ inside, every
connector and connection a variable of those FMUs with the right causality,
and parameter sets that are the paper's cases."""
from __future__ import annotations

import zipfile
from pathlib import Path

import fmpy.ssp
import pytest
from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssd
from lxml import etree

from conftest import DIST  # conftest also puts the repository root, where `study` is, on sys.path
from study import hosts
from study.cases import CASES, COMMUNICATION_STEP
from study.closed_loop import INITIAL_STATE, REFERENCE, STATE

# fmpy ships the SSP 1.0 schemas it validates with.
SSD_SCHEMA = Path(fmpy.ssp.__file__).parent / "schema" / "SystemStructureDescription.xsd"

SSPS = [(controller, case) for controller in hosts.SSP_LABELS for case in CASES]


def ssd_tree(path: Path) -> etree._Element:
    with zipfile.ZipFile(path) as archive:
        return etree.fromstring(archive.read("SystemStructure.ssd"))


@pytest.fixture(params=SSPS, ids=[f"{hosts.SSP_LABELS[c]}-{case}" for c, case in SSPS])
def ssp(request) -> tuple[str, str, Path]:
    controller, case = request.param
    try:
        return controller, case, hosts.ssp_path(controller, case)
    except FileNotFoundError as missing:
        pytest.fail(str(missing), pytrace=False)


def test_every_closed_loop_ssp_in_dist_is_one_of_the_declared_ones():
    expected = {hosts.ssp_path(c, case).name for c, case in SSPS}
    assert {p.name for p in DIST.glob("*.ssp")} == expected


def test_the_ssd_is_valid_ssp_1_0(ssp):
    _, _, path = ssp
    schema = etree.XMLSchema(etree.parse(str(SSD_SCHEMA)))
    tree = ssd_tree(path)
    assert schema.validate(tree), "\n".join(str(e) for e in schema.error_log)
    assert tree.get("version") == "1.0"
    read_ssd(str(path), validate=True)  # and fmpy reads it


SSV_SCHEMA = Path(fmpy.ssp.__file__).parent / "schema" / "SystemStructureParameterValues.xsd"
PARAMETERS = DIST / "parameters"


def test_the_archive_holds_the_ssd_the_fmus_and_the_parameter_sets_of_dist(ssp):
    controller, _, path = ssp
    with zipfile.ZipFile(path) as archive:
        names = sorted(archive.namelist())
        fmus = [f"resources/{m}.fmu" for m in ("Reference", controller, "FlexibleJoint")]
        parameter_sets = [n for n in names if n.startswith("resources/") and n.endswith(".ssv")]
        assert names == sorted(["SystemStructure.ssd", *fmus, *parameter_sets])
        for name in fmus:
            assert archive.read(name) == (DIST / Path(name).name).read_bytes(), f"{name} is not dist/'s"
        for name in parameter_sets:
            assert archive.read(name) == (PARAMETERS / Path(name).name).read_bytes(), f"{name} is not dist/parameters/'s"


def test_every_parameter_set_file_is_valid_ssp_1_0():
    """dist/parameters/ (which every SSP's resources/ copies, above): each
    file an SSV of SSP 1.0, named <set>.<Model>.ssv, its variables the
    model's parameters."""
    schema = etree.XMLSchema(etree.parse(str(SSV_SCHEMA)))
    files = sorted(PARAMETERS.glob("*.ssv"))
    assert {f.name.split(".")[0] for f in files} == {"paper_regulation", "paper_tracking", "exact_tracking"}
    for file in files:
        tree = etree.parse(str(file))
        assert schema.validate(tree), f"{file.name}: " + "\n".join(str(e) for e in schema.error_log)
        set_name, model = file.name.removesuffix(".ssv").split(".")
        assert tree.getroot().get("name") == set_name.replace("_", " ")
        variables = {v.name: v for v in read_model_description(str(DIST / f"{model}.fmu")).modelVariables}
        for p in tree.getroot().iterfind("ssv:Parameters/ssv:Parameter", hosts.NS):
            assert variables[p.get("name")].causality == "parameter", f"{file.name}: {p.get('name')}"


def test_each_component_binds_its_file_of_the_cases_set(ssp):
    """By reference (source=...), as SSP 1.0's ParameterBinding allows; the
    other sets are in resources/ but not bound (tools/package-fmus/src/ssp.rs says why)."""
    _, case, path = ssp
    tree = ssd_tree(path)
    with zipfile.ZipFile(path) as archive:
        names = set(archive.namelist())
    for component in tree.iterfind(".//ssd:Component", hosts.NS):
        (binding,) = component.findall("ssd:ParameterBindings/ssd:ParameterBinding", hosts.NS)
        model = Path(component.get("source")).stem
        assert binding.get("source") == f"resources/paper_{case}.{model}.ssv"
        assert binding.get("source") in names
        assert binding.find("ssd:ParameterValues", hosts.NS) is None


def test_connectors_and_connections_are_variables_of_the_fmus(ssp):
    controller, _, path = ssp
    ssd = read_ssd(str(path))
    variables = {}
    for component in ssd.system.elements:
        description = read_model_description(str(DIST / Path(component.source).name))
        variables[component.name] = {v.name: v for v in description.modelVariables}
        for connector in component.connectors:
            variable = variables[component.name].get(connector.name)
            assert variable is not None, f"{component.name} has no variable {connector.name}"
            assert connector.kind == variable.causality, f"{component.name}.{connector.name}"
    connections = {(c.endElement, c.endConnector): (c.startElement, c.startConnector) for c in ssd.system.connections}
    expected = {("controller", name): ("plant", name) for name in STATE}
    expected |= {("controller", name): ("reference", name) for name in REFERENCE}
    expected[("plant", "tau")] = ("controller", "tau")
    assert connections == expected
    assert len(ssd.system.connections) == len(expected), "an input is fed twice"
    controller_inputs = {n for n, v in variables["controller"].items() if v.causality == "input"}
    assert controller_inputs == set(STATE + REFERENCE)


# The paper's two cases (section 4), stated here independently of
# src/models/closed_loop.rs, which the SSP files and study/cases.py come from.
PAPER_CASES = {
    "regulation": {"stop_time": 10.0, "x0": (0.3, 0.5, 0.3, 0.5), "reference": {"shape": 0, "value": 0.0}},
    "tracking": {"stop_time": 20.0, "x0": (0.0, 0.0, 0.0, 0.0), "reference": {"shape": 1, "amplitude": 1.0, "omega": 0.5}},
}


def test_the_cases_are_the_papers():
    assert set(CASES) == set(PAPER_CASES)
    assert COMMUNICATION_STEP == 1e-3


def test_the_parameter_set_and_the_experiment_are_the_papers_case(ssp):
    controller, case_name, path = ssp
    case, ssp_case = PAPER_CASES[case_name], hosts.read_ssp(path)
    assert ssp_case.parameter_set == f"paper {case_name}"
    assert (ssp_case.start_time, ssp_case.stop_time, ssp_case.step) == (0.0, case["stop_time"], 1e-3)
    values = {(p.component, p.name): p.value for p in ssp_case.parameters}
    assert {name: values[("plant", name)] for name in INITIAL_STATE} == dict(zip(INITIAL_STATE, case["x0"]))
    reference = {name: value for (component, name), value in values.items() if component == "reference"}
    # The SSP may spell out defaults (phase, offset) that the case leaves out.
    assert {name: reference[name] for name in case["reference"]} == case["reference"]
    description = read_model_description(str(DIST / "Reference.fmu"))
    defaults = {v.name: float(v.start) for v in description.modelVariables if v.start is not None}
    assert all(reference[name] == defaults[name] for name in reference.keys() - case["reference"].keys())
    # The controller's gain set is the paper's: its declared defaults.
    starts = {v.name: v.start for v in read_model_description(str(DIST / f"{controller}.fmu")).modelVariables}
    gains = {name: value for (component, name), value in values.items() if component == "controller"}
    assert gains
    for name, value in gains.items():
        start = {"true": 1.0, "false": 0.0}.get(starts[name]) if starts[name] in ("true", "false") else float(starts[name])
        assert value == start, (name, value, starts[name])


def test_every_binding_is_a_parameter_or_an_input(ssp):
    """What every host applies: libcosim takes set entries for parameters
    and inputs only (it ignored, with a warning, the plant's initial state
    when that was the start of its outputs)."""
    _, _, path = ssp
    causality = {}
    for model in ("Reference", "SynergeticController", "SlidingModeController", "FlexibleJoint"):
        description = read_model_description(str(DIST / f"{model}.fmu"))
        causality[model] = {v.name: v.causality for v in description.modelVariables}
    models = {c.name: Path(c.source).stem for c in read_ssd(str(path)).system.elements}
    for p in hosts.read_ssp(path).parameters:
        assert causality[models[p.component]][p.name] in ("parameter", "input"), f"{p.component}.{p.name}"


OMS = hosts.NS["oms"]


def test_the_system_carries_the_annotation_omsimulator_needs(ssp):
    """OMSimulator derives the kind of a system only from its own vendor
    annotation: without it, its import fails with "[NewSystem] internal
    error" and aborts. The form is that of OMSimulator's schema (oms.xsd)
    and of the SSD files it writes: in the system's ssd:Annotations (last
    in ssd:System, after the connections), an ssc:Annotation of type
    org.openmodelica holding oms:Annotations / oms:SimulationInformation /
    oms:FixedStepMaster, its step the SSD's own."""
    _, _, path = ssp
    tree = ssd_tree(path)
    assert tree.nsmap.get("oms") == OMS, "the oms prefix is bound on the root, to OMSimulator's schema namespace"
    system = tree.find("ssd:System", hosts.NS)
    children = [etree.QName(child).localname for child in system]
    assert children[-2:] == ["Connections", "Annotations"], children
    (annotation,) = system.findall("ssd:Annotations/ssc:Annotation", hosts.NS)
    assert annotation.get("type") == "org.openmodelica"
    (master,) = annotation.findall("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", hosts.NS)
    assert master.get("description") == "oms-ma"
    assert float(master.get("stepSize")) == hosts.read_ssp(path).step == COMMUNICATION_STEP
    # oms.xsd makes relativeTolerance required; OMSimulator writes both.
    assert float(master.get("relativeTolerance")) > 0 and float(master.get("absoluteTolerance")) > 0
