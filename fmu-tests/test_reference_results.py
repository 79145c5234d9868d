"""The reference results inside every FMU (FMI-LS-REF, docs/REFERENCE_RESULTS.md):
the manifest and the experiment file as the texts define them, and a
re-simulation of the shipped .fmu in fmpy with the shipped parameters and
stimuli that reproduces the shipped outputs within the tolerance the
experiment declares, and so does the study's own order (study.closed_loop:
inputs set at t, outputs read at t, then the step); a changed parameter does not.

Everything is read from the .fmu the way a host would find it: the manifest
names the experiment file, which names its parameter set, stimuli and
references relative to itself."""
from __future__ import annotations

import io
import posixpath
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.ssp.ssd import read_ssv
from lxml import etree

from conftest import MODELS, built, fmu_file

FOLDER = "extra/org.fmi-standard.fmi-ls-ref"
MANIFEST = f"{FOLDER}/fmi-ls-manifest.xml"
FMI_LS = "http://fmi-standard.org/fmi-ls-manifest"
# The version the standard's text gives (its table of the manifest's
# attributes; release v1.0.0-beta.1 still says so: docs/REFERENCE_RESULTS.md).
VERSION = "1.0.0-alpha.1"
# The roles FMI-LS-REF v1.0.0-beta.1 defines (experiment with its sub-roles).
ROLES = {"document", "requirement", "specification", "model", "parameter", "system", "testcase", "result", "method",
         "rationale", "report", "request", "delivery", "configuration", "signature", "other", "meta-data",
         "experiment", "experiment/smoke-test", "experiment/validation", "experiment/uncertainty-analysis"}
EXPERIMENTS_TYPE = "application/x-ma-hs-experiments"
COMPARISON = "org.fmi-exporter.reference-comparison"

# A parameter per model whose 1 % change the references must notice.
PERTURBED = {"FlexibleJoint": "k", "SynergeticController": "T1", "SlidingModeController": "Gamma",
             "Reference": "omega", "FlexibleJointDrive": "k"}


@dataclass
class Experiment:
    fmu: Path
    name: str
    start: float
    stop: float
    step: float
    parameters: dict[str, float | int | bool]  # from the SSV file, as fmpy reads it
    stimuli: np.ndarray | None  # structured: time, then the inputs, every jump written out (a time twice)
    references: np.ndarray  # structured: time, then the outputs
    absolute: float
    relative: float


def resolve(base: str, source: str) -> str:
    """An archive path from a URI relative to the file at `base`."""
    assert "://" not in source and not source.startswith("/"), source
    return posixpath.normpath(posixpath.join(posixpath.dirname(base), source))


def ssv_value(p) -> float | int | bool:
    """A parameter of fmpy's read_ssv as simulate_fmu's start_values take it."""
    if p.type == "Boolean":
        return str(p.value).lower() in ("true", "1")
    return int(p.value) if p.type == "Integer" else float(p.value)


def read_csv(archive: zipfile.ZipFile, path: str) -> np.ndarray:
    return np.genfromtxt(io.BytesIO(archive.read(path)), delimiter=",", names=True, dtype=float)


def manifest_tree(fmu: Path) -> etree._Element:
    with zipfile.ZipFile(fmu) as archive:
        return etree.fromstring(archive.read(MANIFEST))


def read_experiment(fmu: Path) -> Experiment:
    with zipfile.ZipFile(fmu) as archive:
        manifest = etree.fromstring(archive.read(MANIFEST))
        (related,) = [r for r in manifest.iter("Related") if r.get("role").startswith("experiment")]
        assert related.get("type") == EXPERIMENTS_TYPE
        path = resolve(MANIFEST, related.get("source"))
        root = etree.fromstring(archive.read(path))
        (experiment,) = root.findall("Experiment")
        transient = experiment.find("TransientSimulation")
        parameters = {}
        if (element := experiment.find("Parameters")) is not None:
            parameter_set = read_ssv(str(fmu), resource=resolve(path, element.get("source")))  # validates with SSP 1.0's XSD
            parameters = {p.name: ssv_value(p) for p in parameter_set.parameters}
        stimuli = None
        if (element := experiment.find("Stimuli")) is not None:
            stimuli = read_csv(archive, resolve(path, element.get("source")))
        references_element = experiment.find("References")
        references = read_csv(archive, resolve(path, references_element.get("source")))
        (comparison,) = references_element.findall(f"Annotations/Annotation[@type='{COMPARISON}']/Comparison")
    return Experiment(
        fmu, experiment.get("name"), float(transient.get("startTime")), float(transient.get("stopTime")),
        float(transient.get("stepSize")), parameters, stimuli, references,
        float(comparison.get("absoluteTolerance")), float(comparison.get("relativeTolerance")),
    )


def inputs_at(e: Experiment, t: float) -> dict[str, float]:
    """The stimuli's value at t: piecewise constant, the later row at a jump
    (a time written twice)."""
    row = e.stimuli[np.searchsorted(e.stimuli["time"], t, side="right") - 1]
    return {name: float(row[name]) for name in e.stimuli.dtype.names[1:]}


def at_reference_times(e: Experiment, result: np.ndarray) -> np.ndarray:
    """The rows of `result` at the references' times (fmpy also records a row
    at each input jump between them)."""
    keep = np.isin(result["time"], e.references["time"])
    return result[keep]


def resimulate(e: Experiment, **changed) -> np.ndarray:
    """fmpy as a user calls it, with the experiment's files."""
    outputs = [name for name in e.references.dtype.names if name != "time"]
    result = simulate_fmu(
        str(e.fmu), fmi_type="CoSimulation", start_time=e.start, stop_time=e.stop, output_interval=e.step,
        start_values={**e.parameters, **changed}, input=e.stimuli, output=outputs,
    )
    return at_reference_times(e, result)


def resimulate_in_the_studys_order(e: Experiment, lag: float = 0.0) -> dict[str, np.ndarray]:
    """The study's master order (study.closed_loop.run_alone: inputs set at t,
    outputs read at t, then the step) on the shipped files; with `lag`, the
    inputs of that much earlier."""
    from study.closed_loop import run_alone

    outputs = [name for name in e.references.dtype.names if name != "time"]
    stimuli = None if e.stimuli is None else (lambda t: inputs_at(e, max(t - lag, e.start)))
    return run_alone(e.fmu.stem, e.parameters, stimuli, outputs, e.start, e.stop, e.step)


def excess(e: Experiment, result) -> tuple[float, float]:
    """The largest |simulated - reference| and the largest ratio of it to
    what the comparison allows (<= 1 passes)."""
    assert len(result["time"]) == len(e.references), (len(result["time"]), len(e.references))
    assert np.array_equal(result["time"], e.references["time"])
    worst_difference, worst_ratio = 0.0, 0.0
    for name in e.references.dtype.names[1:]:
        difference = np.abs(result[name] - e.references[name])
        allowed = e.absolute + e.relative * np.abs(e.references[name])
        worst_difference = max(worst_difference, float(difference.max()))
        worst_ratio = max(worst_ratio, float((difference / allowed).max()))
    return worst_difference, worst_ratio


@pytest.fixture(scope="module", params=MODELS)
def experiment(request) -> Experiment:
    return read_experiment(built(fmu_file(request.param)))


@pytest.mark.parametrize("model", MODELS)
def test_the_manifest_is_fmi_ls_ref(model):
    fmu = built(fmu_file(model))
    root = manifest_tree(fmu)
    assert root.tag == "fmiReferences"
    assert root.get(f"{{{FMI_LS}}}fmi-ls-name") == "org.fmi-standard.fmi-ls-ref"
    assert root.get(f"{{{FMI_LS}}}fmi-ls-version") == VERSION
    assert root.get(f"{{{FMI_LS}}}fmi-ls-description") == (
        "Layered Standard providing information on related files included in an FMU.")
    related = root.findall("Related")
    assert related and all(child.tag == "Related" for child in root)
    with zipfile.ZipFile(fmu) as archive:
        names = set(archive.namelist())
    for r in related:
        assert r.get("role") in ROLES, r.get("role")
        assert r.get("type") and r.get("description")
        assert resolve(MANIFEST, r.get("source")) in names, r.get("source")
    assert [r.get("role") for r in related].count("experiment/smoke-test") == 1
    # The documentation the standard recommends, linked from the manifest.
    assert "documentation/fmi-ls-ref.html" in names


def test_the_experiment_file_has_the_structure_of_ma_hs_experiments(experiment):
    """The Experiments Format (MA-HS-Experiments, the format FMI-LS-REF's
    experiments moved to): a root `Experiments` with a name, each
    `Experiment` with a name, its analysis type first (`TransientSimulation`
    with start, stop and step), then Parameters, Stimuli, References and
    Annotations in that order, each source relative to the experiments file;
    no namespace."""
    with zipfile.ZipFile(experiment.fmu) as archive:
        manifest = etree.fromstring(archive.read(MANIFEST))
        (related,) = [r for r in manifest.iter("Related") if r.get("type") == EXPERIMENTS_TYPE]
        path = resolve(MANIFEST, related.get("source"))
        assert path.endswith(".exp")
        root = etree.fromstring(archive.read(path))
        names = set(archive.namelist())
    assert root.tag == "Experiments" and root.get("name")
    for element in root:
        assert element.tag in ("Experiment", "Annotations"), element.tag
        children = [child.tag for child in element]
        assert children[0] == "TransientSimulation", children
        order = ["TransientSimulation", "Parameters", "Stimuli", "References", "Annotations"]
        assert children == sorted(children, key=order.index), children
        assert element.get("name")
        for attribute in ("startTime", "stopTime", "stepSize"):
            float(element.find("TransientSimulation").get(attribute))
        for child in element:
            if child.tag in ("Parameters", "Stimuli", "References"):
                assert resolve(path, child.get("source")) in names, child.get("source")
        annotations = element.findall("References/Annotations/Annotation")
        assert [a.get("type") for a in annotations] == [COMPARISON]


def test_the_fmus_documentation_links_the_reference_results(experiment):
    with zipfile.ZipFile(experiment.fmu) as archive:
        index = archive.read("documentation/index.html").decode()
        text = archive.read("documentation/fmi-ls-ref.html").decode()
    assert '<a href="fmi-ls-ref.html">' in index
    assert "How to compare" in text and "fmi2DoStep" in text


def test_the_experiment_is_the_default_one_on_a_coarser_grid(experiment):
    """The default experiment's start and stop, at a whole multiple of its
    step (the files stay small; the models reproduce at any step: the plant
    integrates in 1 ms sub-steps, the others have no state)."""
    e = experiment
    description = read_model_description(str(e.fmu))
    default = description.defaultExperiment
    assert (e.start, e.stop) == (float(default.startTime), float(default.stopTime))
    ratio = e.step / float(default.stepSize)
    assert ratio >= 1 and abs(ratio - round(ratio)) < 1e-9, (e.step, default.stepSize)
    steps = round((e.stop - e.start) / e.step)
    assert np.array_equal(e.references["time"], e.start + np.arange(steps + 1) * e.step)
    variables = {v.name: v for v in description.modelVariables}
    # Every output but one that an input moves at once in a model with states
    # (reference_runs.rs, output_names: no host order of fmpy's can agree on it).
    fed_through = {
        u.variable.name for u in description.outputs
        if description.derivatives and any(d.causality == "input" for d in (u.dependencies or []))
    }
    outputs = [n for n, v in variables.items() if v.causality == "output" and n not in fed_through]
    assert list(e.references.dtype.names) == ["time", *outputs]
    inputs = {n for n, v in variables.items() if v.causality == "input"}
    if e.stimuli is None:
        assert not inputs or description.modelName == "Reference"
    else:
        times = e.stimuli["time"]
        assert times[0] == e.start and times[-1] == e.stop and np.all(np.diff(times) >= 0)
        assert set(e.stimuli.dtype.names[1:]) == inputs  # every input, so that fmpy warns of none missing
    for name in e.parameters:
        assert variables[name].causality == "parameter", name
    if e.stimuli is not None and "K" in variables:  # the synergetic controller: its paper gains
        assert e.parameters["exact_tracking"] is False and e.parameters["K"] == float(variables["K"].start)
    assert 0 < e.absolute <= 1e-6 and 0 <= e.relative <= 1e-6


def test_the_stimuli_jump_where_every_host_order_sees_one_value(experiment):
    """The plant's inputs jump at the communication points (held over each
    step); a controller's halfway between them, so that at every
    communication point their value is the same just before and after."""
    e = experiment
    if e.stimuli is None:
        return
    times = e.stimuli["time"]
    jumps = times[1:][np.diff(times) == 0]
    assert len(jumps) == round((e.stop - e.start) / e.step)
    on_grid = np.isin(jumps, e.references["time"])
    if "tau" in e.stimuli.dtype.names:
        assert on_grid.all()
    else:
        assert not on_grid.any()
        assert np.allclose(jumps, e.references["time"][1:] - e.step / 2, rtol=0, atol=1e-12)


def test_the_stimuli_are_the_signals_of_the_regulation_case(experiment):
    """The plant gets the synergetic controller's torque, the controllers
    the plant state of their loop, the drive that torque and the plant's
    link motion: signals, not constants."""
    e = experiment
    if e.stimuli is None:
        return
    if e.fmu.stem == "FlexibleJointDrive":
        assert e.parameters == {"q2_0": 0.3, "dq2_0": 0.5}
        assert np.ptp(e.stimuli["tau"]) > 1.0 and e.stimuli["q1"][0] == 0.3 and np.ptp(e.stimuli["dq1"]) > 0.1
    elif "tau" in e.stimuli.dtype.names:
        assert e.parameters == {"q1_0": 0.3, "dq1_0": 0.5, "q2_0": 0.3, "dq2_0": 0.5}
        assert np.ptp(e.stimuli["tau"]) > 1.0
    else:
        assert e.stimuli["q1"][0] == 0.3 and abs(e.stimuli["q1"][-1]) < 0.015  # regulated to the origin
        assert np.ptp(e.stimuli["dq2"]) > 0.1


def test_the_stimuli_are_what_the_studys_master_gives_in_the_regulation_case(experiment):
    """The inputs, computed by the packager's own loop, against the study's
    fmpy master (study/closed_loop.py) on the same case: the torque the
    synergetic controller gives the plant, the state each controller sees."""
    from study.cases import CASES, CONTROLLERS, scenario
    from study.closed_loop import run

    e = experiment
    if e.stimuli is None:
        return
    name = e.fmu.stem
    controller = CONTROLLERS["smc" if name == "SlidingModeController" else "synergetic_paper"]
    master = run(scenario(CASES["regulation"], controller))
    every = round(e.step / (master["time"][1] - master["time"][0]))
    times = e.references["time"]
    assert np.allclose(master["time"][::every], times, rtol=0, atol=1e-12)
    columns = ["tau"] if name == "FlexibleJoint" else [n for n in e.stimuli.dtype.names[1:]]
    shipped = [inputs_at(e, t) for t in times]
    for column in columns:
        values = np.array([row[column] for row in shipped])
        assert np.max(np.abs(master[column][::every] - values)) <= 1e-12, column


def test_fmpy_reproduces_the_shipped_references(experiment):
    difference, ratio = excess(experiment, resimulate(experiment))
    print(f"{experiment.fmu.name}: fmpy's simulate_fmu: largest difference {difference:.3g}, {ratio:.3g} of the tolerance")
    assert ratio <= 1.0, f"{experiment.fmu.name} differs by {difference:.3g} from its references"


def test_the_studys_order_reproduces_the_shipped_references(experiment):
    """The second host order: inputs set at t, outputs read at t
    (study.closed_loop's), on the same files; the same references."""
    difference, ratio = excess(experiment, resimulate_in_the_studys_order(experiment))
    print(f"{experiment.fmu.name}: the study's order: largest difference {difference:.3g}, {ratio:.3g} of the tolerance")
    assert ratio <= 1.0, f"{experiment.fmu.name} differs by {difference:.3g} from its references"


@pytest.mark.parametrize("model", ["SynergeticController", "SlidingModeController"])
def test_the_inputs_of_the_row_before_fail_the_controllers(model):
    """Negative control of the convention: a controller's row is the law at
    that row's inputs (direct feedthrough), so the old convention (the inputs
    of the row before, as fmpy's order read plain per-point stimuli) fails by far."""
    experiment = read_experiment(built(fmu_file(model)))
    difference, ratio = excess(experiment, resimulate_in_the_studys_order(experiment, lag=experiment.step))
    print(f"{experiment.fmu.name}: the inputs one row late: largest difference {difference:.3g}")
    assert ratio > 1000.0, f"one row late moved the outputs by only {difference:.3g}"


def test_a_changed_parameter_fails_the_comparison(experiment):
    name = PERTURBED[experiment.fmu.stem]
    description = read_model_description(str(experiment.fmu))
    (variable,) = [v for v in description.modelVariables if v.name == name]
    difference, ratio = excess(experiment, resimulate(experiment, **{name: float(variable.start) * 1.01}))
    assert ratio > 1000.0, f"changing {name} by 1 % moved the outputs by only {difference:.3g}"
