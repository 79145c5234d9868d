"""A co-simulation master for Reference -> controller -> FlexibleJoint.

At every communication point t the master reads the plant's state and the
reference, hands both to the controller, reads the controller's torque
(direct feedthrough when Ts = 0), gives it to the plant, and then steps
all three FMUs from t to t + h. There is no algebraic loop: the plant's
outputs are its states and do not depend on its input.

Hosts that step every FMU before they exchange values (libcosim, ecos,
fmpy.ssp) hand the controller's torque to the plant one step late; `run`
reproduces that with `connection_delay_steps=1`, and fmpy.ssp's connectors
that start at 0.0 with `connectors_start_at_zero=True` (see docs/HOSTS.md).

`ClosedLoop` is the same master for many runs: it instantiates the three
FMUs once, starts each run with fmi2Reset, and calls the FMI functions of
fmpy's loaded library directly with preallocated ctypes arguments (fmpy's
`FMU2Slave.getReal` builds two ctypes arrays and a list per call). Its
series equal `run`'s bit for bit (fmu-tests/test_robustness.py).
"""
from __future__ import annotations

import ctypes
import os
import shutil
import tempfile
from collections import deque
from ctypes import c_double, c_int, c_size_t, c_uint, c_void_p
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

REPO = Path(__file__).resolve().parent.parent
# The FMUs: the release build's dist/, or FLEXJOINT_DIST (relative to the
# repository), which scripts/main-job sets to dist/native/, this machine's build.
DIST = REPO / os.environ.get("FLEXJOINT_DIST", "dist")

STATE = ["q1", "dq1", "q2", "dq2"]
# The plant's fixed parameters that set its initial state, in STATE's order.
INITIAL_STATE = [f"{name}_0" for name in STATE]
REFERENCE = ["xd", "dxd", "d2xd", "d3xd", "d4xd"]
CONTROLLER_OUTPUTS = {
    "SynergeticController": ["tau", "tau_cmd", "psi3", "psi2", "s1"],
    "SlidingModeController": ["tau", "tau_cmd", "sigma"],
}


class Fmi3Slave:
    """fmpy's FMI 3.0 co-simulation instance (`FMU3Slave`) under the names of
    FMI 2.0's (`FMU2Slave`) that the masters here call, so that one master
    runs either version: `setupExperiment` keeps the start time for
    `enterInitializationMode`, which FMI 3.0 gives it to; Real is Float64,
    Integer is Int32."""

    def __init__(self, description, directory: str, instance_name: str):
        self.fmu = FMU3Slave(
            guid=description.instantiationToken,
            unzipDirectory=directory,
            modelIdentifier=description.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.fmu.instantiate()
        self.start_time = 0.0

    def setupExperiment(self, startTime: float = 0.0):
        self.start_time = startTime

    def enterInitializationMode(self):
        self.fmu.enterInitializationMode(startTime=self.start_time)

    def exitInitializationMode(self):
        self.fmu.exitInitializationMode()

    def getReal(self, vrs):
        return self.fmu.getFloat64(vrs)

    def setReal(self, vrs, values):
        self.fmu.setFloat64(vrs, values)

    def setInteger(self, vrs, values):
        self.fmu.setInt32(vrs, values)

    def setBoolean(self, vrs, values):
        self.fmu.setBoolean(vrs, values)

    def doStep(self, currentCommunicationPoint: float, communicationStepSize: float):
        self.fmu.doStep(currentCommunicationPoint, communicationStepSize)

    def terminate(self):
        self.fmu.terminate()

    def freeInstance(self):
        self.fmu.freeInstance()


class Component:
    """One FMU instance with value references looked up by name: of
    dist/<fmu>.fmu (FMI 2.0), or of dist/fmi3/<fmu>.fmu with `fmi_version=3`."""

    def __init__(self, fmu: str, instance_name: str, unpack_root: Path, fmi_version: int = 2):
        path = (DIST / "fmi3" if fmi_version == 3 else DIST) / f"{fmu}.fmu"
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: run scripts/build-fmus")
        self.description = read_model_description(str(path))
        self.variables = {v.name: v for v in self.description.modelVariables}
        directory = extract(str(path), unzipdir=str(unpack_root / instance_name))
        if fmi_version == 3:
            self.slave = Fmi3Slave(self.description, directory, instance_name)
            return
        self.slave = FMU2Slave(
            guid=self.description.guid,
            unzipDirectory=directory,
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.slave.instantiate()

    def vrs(self, names):
        return [self.variables[n].valueReference for n in names]

    def set(self, values: dict):
        reals, integers, booleans = {}, {}, {}
        for name, value in values.items():
            kind = self.variables[name].type
            # FMI 3.0's names of the same types.
            {"Real": reals, "Float64": reals, "Integer": integers, "Int32": integers, "Boolean": booleans}[kind][
                name
            ] = value
        if reals:
            self.slave.setReal(self.vrs(reals), [float(v) for v in reals.values()])
        if integers:
            self.slave.setInteger(self.vrs(integers), [int(v) for v in integers.values()])
        if booleans:
            self.slave.setBoolean(self.vrs(booleans), [bool(v) for v in booleans.values()])


def start_value(fmu: str, name: str) -> float:
    """The default (start) value of the Real variable `name` of dist/<fmu>.fmu."""
    description = read_model_description(str(DIST / f"{fmu}.fmu"))
    variable = next(v for v in description.modelVariables if v.name == name)
    return float(variable.start)


@dataclass
class Scenario:
    controller: str  # "SynergeticController" or "SlidingModeController"
    stop_time: float
    step: float = 1e-3
    x0: tuple = (0.0, 0.0, 0.0, 0.0)  # q1, dq1, q2, dq2 at t = 0: the plant's q1_0..dq2_0
    reference: dict = field(default_factory=lambda: {"shape": 0, "value": 0.0})
    controller_parameters: dict = field(default_factory=dict)
    plant_parameters: dict = field(default_factory=dict)
    # The disturbance torque on the link (the plant's input tau_ext): a
    # function of the communication points' times (an array) giving the
    # value held over each step. None: tau_ext is never set (it stays 0).
    tau_ext: Callable[[np.ndarray], np.ndarray] | None = None

    @property
    def steps(self) -> int:
        return int(round(self.stop_time / self.step))

    def disturbance(self) -> np.ndarray | None:
        """tau_ext at every communication point, or None."""
        if self.tau_ext is None:
            return None
        times = np.arange(self.steps + 1) * self.step
        return np.broadcast_to(np.asarray(self.tau_ext(times), dtype=float), times.shape).copy()


def plant_initial_state(x0) -> dict:
    """The values that put the plant in the initial state x0 = (q1, dq1, q2,
    dq2), set before initialization: the one place that says how (the fixed
    parameters q1_0..dq2_0)."""
    return dict(zip(INITIAL_STATE, (float(v) for v in x0)))


def initialize(reference: Component, controller: Component, plant: Component, scenario: Scenario) -> None:
    """Sets up the experiment, sets the scenario's values and takes the three
    instances through initialization mode (every master here does this)."""
    components = [reference, controller, plant]
    for c in components:
        c.slave.setupExperiment(startTime=0.0)
    reference.set(scenario.reference)
    controller.set(scenario.controller_parameters)
    plant.set({**plant_initial_state(scenario.x0), **scenario.plant_parameters})
    for c in components:
        c.slave.enterInitializationMode()
    for c in components:
        c.slave.exitInitializationMode()


def run(
    scenario: Scenario, connection_delay_steps: int = 0, connectors_start_at_zero: bool = False, fmi_version: int = 2
) -> dict[str, np.ndarray]:
    """Co-simulates the scenario; returns time series keyed by name (the
    plant state, the reference, and every controller output as the
    controller computed it at each communication point).

    connection_delay_steps: the plant receives the torque the controller
    computed that many communication points earlier; before the first such
    point, the torque of t = 0 (or 0.0 with `connectors_start_at_zero`).
    connectors_start_at_zero: at t = 0 the controller's inputs are 0.0
    instead of the plant's and the reference's initial outputs.
    fmi_version: 3 runs the FMI 3.0 FMUs (dist/fmi3/) instead."""
    if connection_delay_steps < 0:
        raise ValueError(f"connection_delay_steps = {connection_delay_steps} must be >= 0")
    unpack_root = Path(tempfile.mkdtemp(prefix="flexjoint-"))
    components = []
    try:
        reference = Component("Reference", "reference", unpack_root, fmi_version)
        controller = Component(scenario.controller, "controller", unpack_root, fmi_version)
        plant = Component("FlexibleJoint", "plant", unpack_root, fmi_version)
        components = [reference, controller, plant]
        initialize(reference, controller, plant, scenario)

        outputs = CONTROLLER_OUTPUTS[scenario.controller]
        state_vr, ref_vr = plant.vrs(STATE), reference.vrs(REFERENCE)
        ctrl_in_vr = controller.vrs(STATE + REFERENCE)
        ctrl_out_vr, tau_vr = controller.vrs(outputs), plant.vrs(["tau"])
        steps = scenario.steps
        disturbance = scenario.disturbance()
        if disturbance is not None:
            tau_vr = plant.vrs(["tau", "tau_ext"])
        log = np.empty((steps + 1, 1 + len(STATE) + len(REFERENCE) + len(outputs)))
        h = scenario.step
        torques_in_flight: deque[float] = deque()
        for n in range(steps + 1):
            t = n * h
            x = plant.slave.getReal(state_vr)
            r = reference.slave.getReal(ref_vr)
            zero_start = connectors_start_at_zero and n == 0
            controller.slave.setReal(ctrl_in_vr, [0.0] * len(ctrl_in_vr) if zero_start else x + r)
            u = controller.slave.getReal(ctrl_out_vr)
            log[n] = [t, *x, *r, *u]
            if n == steps:
                break
            if n == 0:
                torque_before_first = 0.0 if connectors_start_at_zero else u[0]
            torques_in_flight.append(u[0])
            if len(torques_in_flight) > connection_delay_steps:
                applied = torques_in_flight.popleft()
            else:
                applied = torque_before_first
            plant.slave.setReal(tau_vr, [applied] if disturbance is None else [applied, disturbance[n]])
            for c in components:
                c.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        for c in components:
            c.slave.terminate()
        names = ["time", *STATE, *REFERENCE, *outputs]
        series = {name: log[:, i] for i, name in enumerate(names)}
        if disturbance is not None:
            series["tau_ext"] = disturbance
        return series
    finally:
        for c in components:
            c.slave.freeInstance()
        shutil.rmtree(unpack_root, ignore_errors=True)


def run_alone(fmu: str, parameters: dict, inputs_at: Callable[[float], dict] | None, outputs: list[str],
              start: float, stop: float, step: float) -> dict[str, np.ndarray]:
    """One FMU alone in `run`'s order, which is FMI's: at every communication
    point t the inputs at t set (`inputs_at(t)`, a dict by name), the
    outputs read, then the step from t. For a controller's direct
    feedthrough that gives the law at the inputs of the same instant.
    Returns the outputs keyed by name, and "time"."""
    unpack_root = Path(tempfile.mkdtemp(prefix="flexjoint-"))
    component = None
    try:
        component = Component(fmu, "alone", unpack_root)
        slave, out_vr = component.slave, component.vrs(outputs)
        steps = int(round((stop - start) / step))
        slave.setupExperiment(startTime=start)
        component.set(parameters)
        slave.enterInitializationMode()
        if inputs_at is not None:
            component.set(inputs_at(start))
        slave.exitInitializationMode()
        log = np.empty((steps + 1, 1 + len(outputs)))
        for k in range(steps + 1):
            t = start + k * step
            if inputs_at is not None and k > 0:
                component.set(inputs_at(t))
            log[k] = [t, *slave.getReal(out_vr)]
            if k < steps:
                slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        slave.terminate()
        return {name: log[:, i] for i, name in enumerate(["time", *outputs])}
    finally:
        if component is not None:
            component.slave.freeInstance()
        shutil.rmtree(unpack_root, ignore_errors=True)


# ---------------------------------------------------------------------------
# The same master for many runs, with the per-call overhead taken out


# fmpy's functions keep their argtypes (FMU2Slave's wrappers need them); the
# loop calls the same C functions through pointers without argtypes, with
# every argument a prebuilt ctypes object, so ctypes converts nothing.
_FMI_FUNCTION = ctypes.CFUNCTYPE(c_int)
FMI2_OK = 0
STATUS_NAMES = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"]


def _bare(slave: FMU2Slave, name: str):
    function = _FMI_FUNCTION(ctypes.cast(getattr(slave.dll, name), c_void_p).value)
    function.argtypes = None
    return function


@dataclass
class LoopRun:
    """What `ClosedLoop.run` returns: the series `run` would return (up to the
    last communication point reached), and how the run ended."""

    series: dict[str, np.ndarray]
    status: int = FMI2_OK  # of the FMI call that stopped the run, if any
    failed_at: float | None = None  # the communication point of that call [s]

    @property
    def completed(self) -> bool:
        return self.status == FMI2_OK

    @property
    def outcome(self) -> str:
        return "completed" if self.completed else STATUS_NAMES[self.status] if self.status < 6 else str(self.status)


class ClosedLoop:
    """Reference -> controller -> FlexibleJoint with fmpy's FMU2Slave, for many
    runs: the FMUs are extracted and instantiated once, each run after the
    first starts with fmi2Reset (which restores the start values) and sets
    the scenario's values again, so runs with different parameters and
    initial states share the instances. The exchange and the order of the
    calls are those of `run` without delay; the series are `run`'s bit for
    bit. Not thread-safe: one per thread."""

    def __init__(self, controller: str, unpack_root: Path | None = None):
        self.controller_fmu = controller
        self._own_root = unpack_root is None
        self._root = Path(tempfile.mkdtemp(prefix="flexjoint-loop-")) if self._own_root else unpack_root
        self._components: list[Component] = []
        try:
            self.reference = Component("Reference", "reference", self._root)
            self._components.append(self.reference)
            self.controller = Component(controller, "controller", self._root)
            self._components.append(self.controller)
            self.plant = Component("FlexibleJoint", "plant", self._root)
            self._components.append(self.plant)
        except BaseException:
            self.close()
            raise
        self.runs = 0
        outputs = CONTROLLER_OUTPUTS[controller]
        # One row per communication point; the controller's outputs are read
        # with tau last, next to tau_ext, so that the plant's inputs
        # (tau, tau_ext) are one contiguous pair in the row.
        self._others = [name for name in outputs if name != "tau"]
        self._columns = ["time", *STATE, *REFERENCE, *self._others, "tau", "tau_ext"]
        self._col = {name: i for i, name in enumerate(self._columns)}
        self._outputs = outputs

        def vr_array(component, names):
            return (c_uint * len(names))(*component.vrs(names))

        self._vr = {
            "state": vr_array(self.plant, STATE),
            "reference": vr_array(self.reference, REFERENCE),
            "controller_inputs": vr_array(self.controller, STATE + REFERENCE),
            "controller_outputs": vr_array(self.controller, [*self._others, "tau"]),
            "plant_inputs": vr_array(self.plant, ["tau", "tau_ext"]),
        }
        self._functions = {
            (c.slave.instanceName, name): _bare(c.slave, name)
            for c in self._components
            for name in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep")
        }
        self._grids: dict[tuple[int, float], tuple] = {}

    def close(self) -> None:
        for c in self._components:
            c.slave.freeInstance()
        self._components = []
        if self._own_root:
            shutil.rmtree(self._root, ignore_errors=True)

    def __enter__(self) -> "ClosedLoop":
        return self

    def __exit__(self, *exception) -> None:
        self.close()

    def _grid(self, steps: int, h: float):
        """The log array and, per communication point, the ctypes pointers
        into its row and the time, built once per (steps, h)."""
        key = (steps, h)
        if key not in self._grids:
            width = len(self._columns)
            log = np.zeros((steps + 1, width))
            row0, row_bytes, item = log.ctypes.data, log.strides[0], log.itemsize

            def pointers(column):
                return [c_void_p(row0 + n * row_bytes + column * item) for n in range(steps + 1)]

            self._grids[key] = (
                log,
                pointers(self._col["q1"]),
                pointers(self._col["xd"]),
                pointers(self._col["tau"] - len(self._others)),
                pointers(self._col["tau"]),
                [c_double(n * h) for n in range(steps + 1)],
            )
        return self._grids[key]

    def run(self, scenario: Scenario, copy: bool = True) -> LoopRun:
        """The run's series, copies; with copy=False views into the loop's
        log, valid until its next run (for metrics computed at once)."""
        if scenario.controller != self.controller_fmu:
            raise ValueError(f"this loop runs {self.controller_fmu}, not {scenario.controller}")
        if self.runs:
            for c in self._components:
                c.slave.reset()
        self.runs += 1
        initialize(self.reference, self.controller, self.plant, scenario)

        steps, h = scenario.steps, scenario.step
        log, at_state, at_reference, at_outputs, at_plant_inputs, times = self._grid(steps, h)
        log[:, 0] = np.arange(steps + 1) * h
        disturbance = scenario.disturbance()
        log[:, -1] = 0.0 if disturbance is None else disturbance

        f = self._functions
        plant_get, plant_set, plant_step = (f[("plant", n)] for n in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep"))
        reference_get, reference_step = f[("reference", "fmi2GetReal")], f[("reference", "fmi2DoStep")]
        controller_get, controller_set, controller_step = (
            f[("controller", n)] for n in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep")
        )
        reference, controller, plant = (c_void_p(c.slave.component) for c in self._components)
        vr = self._vr
        state_vr, n_state = vr["state"], c_size_t(len(STATE))
        reference_vr, n_reference = vr["reference"], c_size_t(len(REFERENCE))
        inputs_vr, n_inputs = vr["controller_inputs"], c_size_t(len(STATE) + len(REFERENCE))
        outputs_vr, n_outputs = vr["controller_outputs"], c_size_t(len(self._outputs))
        plant_inputs_vr, n_plant_inputs = vr["plant_inputs"], c_size_t(2)
        step, no_set_prior = c_double(h), c_int(1)

        status, failed_at, last = FMI2_OK, None, steps
        for n in range(steps + 1):
            # The exchange at t_n, in run's order; `or` yields the first
            # status that is not fmi2OK (0), and skips the calls after it.
            status = (
                plant_get(plant, state_vr, n_state, at_state[n])
                or reference_get(reference, reference_vr, n_reference, at_reference[n])
                or controller_set(controller, inputs_vr, n_inputs, at_state[n])
                or controller_get(controller, outputs_vr, n_outputs, at_outputs[n])
            )
            if status or n == steps:
                break
            t = times[n]
            status = (
                plant_set(plant, plant_inputs_vr, n_plant_inputs, at_plant_inputs[n])
                or reference_step(reference, t, step, no_set_prior)
                or controller_step(controller, t, step, no_set_prior)
                or plant_step(plant, t, step, no_set_prior)
            )
            if status:
                break
        if status:
            failed_at, last = n * h, n
        else:
            for c in self._components:
                c.slave.terminate()
        rows = log[: last + 1]
        series = {name: rows[:, self._col[name]] for name in ["time", *STATE, *REFERENCE, *self._outputs]}
        if disturbance is not None:
            series["tau_ext"] = rows[:, -1]
        if copy:
            series = {name: values.copy() for name, values in series.items()}
        return LoopRun(series, status, failed_at)
