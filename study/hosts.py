"""The closed loop in other FMI hosts than our own master, on the SSP files
and FMUs in dist/, each returned on the communication grid t = n h so that
any two runs can be compared sample by sample.

- fmpy: `study.closed_loop.run` over FMU2Slave, and `fmpy.ssp.simulate_ssp`;
- libcosim (libcosimpy), ecos (ecospy) and OMSimulator, from the SSP, each
  in a fresh Python process: libcosim aborts the process when an FMU fails
  to instantiate, OMSimulator when it cannot make sense of an SSD, and a
  test must report that rather than die with it;
- fmi-sim (crates.io), the plant alone, driven by a CSV file of torques.

`python -m study.hosts libcosim|ecos|omsimulator <ssp> <out.npz>` is the
entry point of those child processes. `simulate_ssp_as_shipped` runs an SSP
in fmpy with its own parameter bindings.
"""
from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from study.closed_loop import DIST, INITIAL_STATE, REPO, STATE

# The signals every host's run is compared on: the plant state and the
# torque the controller computed at each communication point.
SIGNALS = [*STATE, "tau"]
PLANT, CONTROLLER, REFERENCE = "plant", "controller", "reference"  # component names in the SSPs
NS_SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"


def _ssp_labels() -> dict[str, str]:
    """The label in the SSP file names (ClosedLoop_<label>_<case>.ssp) of
    each controller FMU, read from the built SSP files themselves (declared
    once, in src/models/closed_loop.rs)."""
    labels = {}
    for path in sorted(DIST.glob("ClosedLoop_*_*.ssp")):
        with zipfile.ZipFile(path) as archive:
            root = etree.fromstring(archive.read("SystemStructure.ssd"))
        (component,) = [c for c in root.iter(f"{{{NS_SSD}}}Component") if c.get("name") == CONTROLLER]
        labels[Path(component.get("source")).stem] = path.stem.split("_")[1]
    return labels


# File names of the SSPs (package-fmus, src/models/closed_loop.rs).
SSP_LABELS = _ssp_labels()
HOST_TIMEOUT = 300  # [s] a child process that hangs is killed and reported

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}


@dataclass
class Trajectory:
    """What one host computed: per signal the communication points n it
    has (t = n * step) and the values there."""

    host: str
    step: float
    signals: dict[str, tuple[np.ndarray, np.ndarray]]
    log: str = ""  # what a host run in a child process printed

    def samples(self, name: str) -> dict[int, float]:
        points, values = self.signals[name]
        return dict(zip(points.tolist(), values.tolist()))


def from_master(result: dict[str, np.ndarray], step: float, host: str) -> Trajectory:
    """A `study.closed_loop.run` result: every signal at every point."""
    points = np.rint(result["time"] / step).astype(int)
    return Trajectory(host, step, {name: (points, result[name]) for name in SIGNALS})


def largest_differences(a: Trajectory, b: Trajectory) -> dict[str, float]:
    """Per signal, the largest |a - b| over the points both have."""
    differences = {}
    for name in SIGNALS:
        if name not in a.signals or name not in b.signals:
            continue
        sa, sb = a.samples(name), b.samples(name)
        common = sorted(sa.keys() & sb.keys())
        if len(common) < 0.99 * min(len(sa), len(sb)):
            raise AssertionError(f"{a.host} and {b.host} share only {len(common)} points of {name}")
        differences[name] = max(abs(sa[n] - sb[n]) for n in common)
    return differences


# ---------------------------------------------------------------------------
# Reading an SSP: its default experiment and its parameter set


@dataclass
class Parameter:
    component: str
    name: str
    kind: str  # "Real", "Integer" or "Boolean"
    value: float


@dataclass
class SspCase:
    path: Path
    system: str  # the name of the SSD's top-level system
    parameter_set: str
    start_time: float
    stop_time: float
    step: float  # the OSP FixedStepAlgorithm's baseStepSize
    parameters: list[Parameter]

    @property
    def steps(self) -> int:
        return int(round((self.stop_time - self.start_time) / self.step))


def ssp_path(controller: str, case: str) -> Path:
    if controller not in SSP_LABELS:
        raise FileNotFoundError(f"no closed-loop SSP file of {controller} in {DIST}: run scripts/build-fmus")
    path = DIST / f"ClosedLoop_{SSP_LABELS[controller]}_{case}.ssp"
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing: run scripts/build-fmus")
    return path


def _parameters(parameter_set: etree._Element, component: str) -> list[Parameter]:
    parameters = []
    for p in parameter_set.iterfind("ssv:Parameters/ssv:Parameter", NS):
        (typed,) = list(p)
        kind = etree.QName(typed).localname
        text = typed.get("value")
        value = float(text in ("true", "1")) if kind == "Boolean" else float(text)
        parameters.append(Parameter(component, p.get("name"), kind, value))
    return parameters


def read_ssp(path: Path) -> SspCase:
    """The SSP's experiment and the parameter set it binds: each
    component's bindings, inline or in the SSV file its `source` names
    (relative to the SSD, at the archive's root)."""
    with zipfile.ZipFile(path) as archive:
        root = etree.fromstring(archive.read("SystemStructure.ssd"))
        experiment = root.find("ssd:DefaultExperiment", NS)
        step = experiment.find(".//osp:FixedStepAlgorithm", NS)
        parameters, names = [], set()
        for component in root.iterfind("ssd:System/ssd:Elements/ssd:Component", NS):
            for binding in component.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
                source = binding.get("source")
                if source is not None:
                    sets = [etree.fromstring(archive.read(source))]
                else:
                    sets = binding.findall("ssd:ParameterValues/ssv:ParameterSet", NS)
                for parameter_set in sets:
                    names.add(parameter_set.get("name"))
                    parameters += _parameters(parameter_set, component.get("name"))
    (name,) = names  # one set per file: see tools/package-fmus/src/ssp.rs
    return SspCase(
        path, root.find("ssd:System", NS).get("name"), name, float(experiment.get("startTime")), float(experiment.get("stopTime")),
        float(step.get("baseStepSize")), parameters,
    )


def parameter_set_files(path: Path) -> dict[str, dict[str, str]]:
    """Every parameter set the SSP carries, bound or not: set name ->
    component -> its SSV file in the archive. The files are
    `resources/<set>.<Model>.ssv` (tools/package-fmus/src/ssp.rs), so the component is the one
    whose FMU is `resources/<Model>.fmu`."""
    with zipfile.ZipFile(path) as archive:
        root = etree.fromstring(archive.read("SystemStructure.ssd"))
        components = {Path(c.get("source")).stem: c.get("name") for c in root.iterfind(".//ssd:Component", NS)}
        sets: dict[str, dict[str, str]] = {}
        for name in archive.namelist():
            if name.startswith("resources/") and name.endswith(".ssv"):
                model = name.removesuffix(".ssv").rsplit(".", 1)[1]
                set_name = etree.fromstring(archive.read(name)).get("name")
                sets.setdefault(set_name, {})[components[model]] = name
    return sets


def with_parameter_set(path: Path, name: str, destination: Path) -> Path:
    """A copy of the SSP that binds its parameter set `name` (one of
    `parameter_set_files`) instead of the one it binds: how a host that
    applies only what an SSD binds (libcosim) or selects among the bound sets
    (ecos) loads a set by name. Every component the set has a file for is
    bound to that file; nothing else changes."""
    files = parameter_set_files(path)
    if name not in files:
        raise KeyError(f"{path.name} has no parameter set {name!r}, only {sorted(files)}")
    with zipfile.ZipFile(path) as archive:
        root = etree.fromstring(archive.read("SystemStructure.ssd"))
        for component in root.iterfind(".//ssd:Component", NS):
            source = files[name].get(component.get("name"))
            bindings = component.find("ssd:ParameterBindings", NS)
            if bindings is not None:
                component.remove(bindings)
            if source is not None:  # after the connectors, as SSP 1.0's TComponent orders them
                bindings = etree.Element(f"{{{NS_SSD}}}ParameterBindings")
                etree.SubElement(bindings, f"{{{NS_SSD}}}ParameterBinding", source=source)
                component.insert(list(component).index(component.find("ssd:Connectors", NS)) + 1, bindings)
        with zipfile.ZipFile(destination, "w") as out:
            for item in archive.infolist():
                content = archive.read(item)
                if item.filename == "SystemStructure.ssd":
                    content = etree.tostring(root, xml_declaration=True, encoding="UTF-8")
                out.writestr(item, content)
    return destination


# ---------------------------------------------------------------------------
# fmpy.ssp


def simulate_ssp_as_shipped(path: Path | str, parameter_set: str | None = None, **options):
    """Runs the SSP in fmpy with its own parameter bindings, in one call:
    `fmpy.ssp.simulate_ssp` applies only the parameter set its caller
    passes and ignores the SSD's bindings, so they are read from the SSD
    and passed, each named `component.variable`. `parameter_set` names
    another set the SSP carries ("exact tracking": `parameter_set_files`) to
    apply instead. Start and stop time come
    from the SSD's DefaultExperiment and the step from its fixed-step
    annotation; `options` go to `simulate_ssp` and override those. Returns
    fmpy's result (a structured array: "time", "plant.q1", ...)."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter as FmpyParameter, ParameterSet as FmpyParameterSet

    path = Path(path)
    if parameter_set is not None:
        with tempfile.TemporaryDirectory(prefix="flexjoint-set-") as directory:
            copy = with_parameter_set(path, parameter_set, Path(directory) / path.name)
            return simulate_ssp_as_shipped(copy, **options)
    case = read_ssp(path)
    bindings = FmpyParameterSet(
        name=case.parameter_set,
        parameters=[
            FmpyParameter(name=f"{p.component}.{p.name}", type=p.kind, value=_fmpy_literal(p))
            for p in case.parameters
        ],
    )
    arguments = {"start_time": case.start_time, "stop_time": case.stop_time, "step_size": case.step}
    return simulate_ssp(str(path), parameter_set=bindings, **{**arguments, **options})


def run_fmpy_ssp(path: Path) -> Trajectory:
    """fmpy.ssp.simulate_ssp on the SSP, with its bindings
    (`simulate_ssp_as_shipped`). Its connectors start at 0.0; each
    step it sets a component's inputs, steps it and reads its outputs,
    and exchanges values once every component has stepped. Row k is
    labelled t_k but holds the outputs read after the step, so the plant
    state there is that of t_(k+1) while the torque is the one computed
    from the inputs of t_k."""
    case = read_ssp(path)
    rows = simulate_ssp_as_shipped(path)
    # simulate_ssp adds up its time; a last row can fall past the stop.
    rows = rows[: case.steps]
    k = np.arange(len(rows))
    signals = {name: (k + 1, rows[f"{PLANT}.{name}"]) for name in STATE}
    signals["tau"] = (k, rows[f"{CONTROLLER}.tau"])
    return Trajectory("fmpy.ssp", case.step, signals)


def _fmpy_literal(p: Parameter):
    # fmpy converts the text with float()/int(); it would take any Boolean
    # text as true (`value != 0.0`), so Booleans go in as numbers.
    return p.value if p.kind != "Integer" else int(p.value)


# ---------------------------------------------------------------------------
# libcosim and ecos, each in a child process


class HostFailed(RuntimeError):
    """A host's child process ended without a result (error or crash)."""


def _run_child(host: str, path: Path) -> Trajectory:
    with tempfile.TemporaryDirectory(prefix=f"flexjoint-{host}-") as directory:
        out = Path(directory) / "trajectory.npz"
        try:
            child = subprocess.run(
                [sys.executable, "-m", "study.hosts", host, str(path), str(out)],
                cwd=REPO, capture_output=True, text=True, timeout=HOST_TIMEOUT,
            )
        except subprocess.TimeoutExpired as timeout:
            raise HostFailed(f"{host} on {path.name} did not finish within {HOST_TIMEOUT} s") from timeout
        if child.returncode != 0 or not out.exists():
            how = f"signal {-child.returncode}" if child.returncode < 0 else f"exit code {child.returncode}"
            tail = "\n".join((child.stdout + child.stderr).strip().splitlines()[-15:])
            raise HostFailed(f"{host} on {path.name} ended with {how}:\n{tail}")
        data = np.load(out)
        step = float(data["step"])
        signals = {name: (data[f"{name}_n"], data[name]) for name in SIGNALS}
        return Trajectory(host, step, signals, log=child.stdout + child.stderr)


def run_libcosim(path: Path) -> Trajectory:
    return _run_child("libcosim", path)


def run_ecos(path: Path) -> Trajectory:
    return _run_child("ecos", path)


def run_omsimulator(path: Path) -> Trajectory:
    return _run_child("omsimulator", path)


def omsimulator_installed() -> bool:
    """Whether the OMSimulator Python package can be imported here. Its
    PyPI releases fetch their binaries from OpenModelica's own server when
    they are installed, so on a machine that reaches only the package
    registries they do not install."""
    import importlib.util

    return importlib.util.find_spec("OMSimulator") is not None


def _libcosim_child(path: Path) -> dict[str, np.ndarray]:
    """libcosim loads the SSP itself: components, connections, the first
    parameter set of each component (it applies entries to parameters and
    inputs, and warns about any other) and the step of the OSP annotation.
    Like ecos and fmpy.ssp it steps every FMU before it exchanges values,
    so the plant receives the controller's torque one step late. Its
    warnings go to the child's output, which the caller keeps."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    case = read_ssp(path)
    execution = CosimExecution.from_ssp_file(str(path))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {name: execution.slave_index_from_instance_name(name) for name in (PLANT, CONTROLLER)}
    variables = {
        name: {v.name.decode(): v for v in execution.slave_variables(i)} for name, i in index.items()
    }
    state_refs = [variables[PLANT][name].reference for name in STATE]
    tau_ref = [variables[CONTROLLER]["tau"].reference]
    states, torques = np.empty((case.steps, len(STATE))), np.empty(case.steps)
    for k in range(case.steps):
        assert execution.step(1), f"libcosim step {k} failed"
        states[k] = observer.last_real_values(index[PLANT], state_refs)
        torques[k] = observer.last_real_values(index[CONTROLLER], tau_ref)[0]
    # Read after step k: the state of t_(k+1), the torque computed from the
    # inputs set at t_k.
    k = np.arange(case.steps)
    return {"step": case.step, **_columns(k + 1, states, k, torques)}


def _ecos_child(path: Path) -> dict[str, np.ndarray]:
    """ecos loads the SSP and applies the parameter set it is told by name
    (to any variable), in initialization mode.
    It takes the step from its caller, adds it up to count time, and after
    each step exchanges values and reads the outputs again, so the torque
    read at t_(k+1) is computed from the inputs of t_(k+1)."""
    from ecospy import EcosLib, EcosSimulation

    EcosLib.set_log_level("warn")
    case = read_ssp(path)
    simulation = EcosSimulation(ssp_path=str(path), step_size=case.step)
    try:
        if not simulation.init(start_time=case.start_time, parameter_set=case.parameter_set):
            raise RuntimeError(f"ecos could not initialize: {EcosLib.get_last_error()}")
        # ecos carries on when an FMU fails to instantiate (its values stay
        # 0): reading the parameter set back tells.
        read = {"Integer": simulation.get_integer, "Boolean": simulation.get_bool, "Real": simulation.get_real}
        for p in case.parameters:
            value = float(read[p.kind](f"{p.component}::{p.name}"))
            if value != p.value:
                raise RuntimeError(
                    f"ecos did not apply {case.parameter_set}: {p.component}.{p.name} reads {value}, not {p.value}"
                    " (did an FMU fail to instantiate? ecos logs the FMU's messages at debug level)"
                )
        names = [f"{PLANT}::{name}" for name in STATE]
        states, torques = np.empty((case.steps + 1, len(STATE))), np.empty(case.steps + 1)
        for k in range(case.steps + 1):
            if k > 0:
                simulation.step(1)
            states[k] = [simulation.get_real(name) for name in names]
            torques[k] = simulation.get_real(f"{CONTROLLER}::tau")
        simulation.terminate()
    finally:
        simulation.free()
    k = np.arange(case.steps + 1)
    return {"step": case.step, **_columns(k, states, k, torques)}


def _omsimulator_child(path: Path) -> dict[str, np.ndarray]:
    """OMSimulator imports the SSP itself: components, connections, the
    parameter bindings, and the kind of system and its fixed-step master
    from the SSD's OpenModelica annotation (without which its import fails
    with "[NewSystem] internal error" and aborts the process). Variables
    are named model.system.component.variable; the model is what
    importFile returns."""
    from OMSimulator import OMSimulator

    case = read_ssp(path)
    with tempfile.TemporaryDirectory(prefix="flexjoint-oms-") as directory:
        oms = OMSimulator()
        oms.setTempDirectory(directory)
        oms.setWorkingDirectory(directory)
        model, status = oms.importFile(str(path))
        if status != oms.status_ok:
            raise RuntimeError(f"OMSimulator could not import {path.name} (status {status})")
        cref = f"{model}.{case.system}"
        for call in (lambda: oms.setResultFile(model, ""), lambda: oms.setStopTime(model, case.stop_time),
                     lambda: oms.instantiate(model), lambda: oms.initialize(model)):
            status = call()
            if status != oms.status_ok:
                raise RuntimeError(f"OMSimulator failed on {path.name} (status {status})")

        def read(component: str, name: str) -> float:
            value, status = oms.getReal(f"{cref}.{component}.{name}")
            if status != oms.status_ok:
                raise RuntimeError(f"OMSimulator cannot read {component}.{name} (status {status})")
            return value

        states, torques = np.empty((case.steps + 1, len(STATE))), np.empty(case.steps + 1)
        for k in range(case.steps + 1):
            if k > 0 and oms.doStep(model) != oms.status_ok:
                raise RuntimeError(f"OMSimulator step {k} failed")
            states[k] = [read(PLANT, name) for name in STATE]
            torques[k] = read(CONTROLLER, "tau")
        oms.terminate(model)
        oms.delete(model)
    k = np.arange(case.steps + 1)
    return {"step": case.step, **_columns(k, states, k, torques)}


def _columns(state_points, states, torque_points, torques) -> dict[str, np.ndarray]:
    columns = {f"{name}_n": state_points for name in STATE}
    columns.update({name: states[:, i] for i, name in enumerate(STATE)})
    return {**columns, "tau_n": torque_points, "tau": torques}


# ---------------------------------------------------------------------------
# fmi-sim: the plant alone


def fmi_sim_executable() -> Path | None:
    """$FMI_SIM (scripts/test sets it from scripts/install-hosts), or
    fmi-sim on PATH."""
    found = os.environ.get("FMI_SIM") or shutil.which("fmi-sim")
    return Path(found) if found else None


def run_fmi_sim(torque: Trajectory, x0: tuple, stop_time: float, fmu: Path = DIST / "FlexibleJoint.fmu") -> Trajectory:
    """The FlexibleJoint FMU in fmi-sim, driven by the torques of `torque`
    (its "tau" signal) from a CSV input file, starting from x0 (its
    parameters q1_0..dq2_0). fmi-sim sets inputs and start values before
    fmi2SetupExperiment, counts time
    as start + n h, and applies an input linearly interpolated at each
    communication point (at the points of the file: its values)."""
    executable = fmi_sim_executable()
    if executable is None:
        raise FileNotFoundError("fmi-sim is not installed: run scripts/install-hosts and set FMI_SIM")
    h = torque.step
    points, values = torque.signals["tau"]
    with tempfile.TemporaryDirectory(prefix="flexjoint-fmi-sim-") as directory:
        inputs, outputs = Path(directory) / "tau.csv", Path(directory) / "out.csv"
        with inputs.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["time", "tau"])
            writer.writerows((repr(n * h), repr(float(v))) for n, v in zip(points.tolist(), values))
        initial = [
            arg for name, value in zip(INITIAL_STATE, x0) for arg in ("--init-values", f"{name}={float(value)!r}")
        ]
        command = [
            str(executable), "--model", str(fmu), "-i", str(inputs), "-o", str(outputs),
            "co-simulation", "-s", "0", "-f", repr(stop_time), "--output-interval", repr(h), *initial,
        ]
        # fmi-sim logs the FMU's messages through RUST_LOG only.
        environment = {**os.environ, "RUST_LOG": os.environ.get("RUST_LOG", "warn")}
        child = subprocess.run(command, capture_output=True, text=True, timeout=HOST_TIMEOUT, env=environment)
        if child.returncode != 0:
            raise HostFailed(f"fmi-sim ended with exit code {child.returncode}:\n{child.stderr[-2000:]}")
        table = np.genfromtxt(outputs, delimiter=",", names=True)
    n = np.rint(table["time"] / h).astype(int)
    return Trajectory("fmi-sim", h, {name: (n, table[name]) for name in STATE})


if __name__ == "__main__":
    host, ssp, out = sys.argv[1:]
    child = {
        "libcosim": _libcosim_child,
        "ecos": _ecos_child,
        "omsimulator": _omsimulator_child,
    }[host]
    np.savez(out, **child(Path(ssp)))
