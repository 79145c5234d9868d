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
"""
from __future__ import annotations

import shutil
import tempfile
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

REPO = Path(__file__).resolve().parent.parent
DIST = REPO / "dist"

STATE = ["q1", "dq1", "q2", "dq2"]
# The plant's fixed parameters that set its initial state, in STATE's order.
INITIAL_STATE = [f"{name}_0" for name in STATE]
REFERENCE = ["xd", "dxd", "d2xd", "d3xd", "d4xd"]
CONTROLLER_OUTPUTS = {
    "SynergeticController": ["tau", "tau_cmd", "psi3", "psi2", "s1"],
    "SlidingModeController": ["tau", "tau_cmd", "sigma"],
}


class Component:
    """One FMU instance with value references looked up by name."""

    def __init__(self, fmu: str, instance_name: str, unpack_root: Path):
        path = DIST / f"{fmu}.fmu"
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: run scripts/build-fmus")
        self.description = read_model_description(str(path))
        self.variables = {v.name: v for v in self.description.modelVariables}
        directory = extract(str(path), unzipdir=str(unpack_root / instance_name))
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
            {"Real": reals, "Integer": integers, "Boolean": booleans}[kind][name] = value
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


def run(
    scenario: Scenario, connection_delay_steps: int = 0, connectors_start_at_zero: bool = False
) -> dict[str, np.ndarray]:
    """Co-simulates the scenario; returns time series keyed by name (the
    plant state, the reference, and every controller output as the
    controller computed it at each communication point).

    connection_delay_steps: the plant receives the torque the controller
    computed that many communication points earlier; before the first such
    point, the torque of t = 0 (or 0.0 with `connectors_start_at_zero`).
    connectors_start_at_zero: at t = 0 the controller's inputs are 0.0
    instead of the plant's and the reference's initial outputs."""
    if connection_delay_steps < 0:
        raise ValueError(f"connection_delay_steps = {connection_delay_steps} must be >= 0")
    unpack_root = Path(tempfile.mkdtemp(prefix="flexjoint-"))
    components = []
    try:
        reference = Component("Reference", "reference", unpack_root)
        controller = Component(scenario.controller, "controller", unpack_root)
        plant = Component("FlexibleJoint", "plant", unpack_root)
        components = [reference, controller, plant]
        for c in components:
            c.slave.setupExperiment(startTime=0.0)
        reference.set(scenario.reference)
        controller.set(scenario.controller_parameters)
        plant.set({**dict(zip(INITIAL_STATE, scenario.x0)), **scenario.plant_parameters})
        for c in components:
            c.slave.enterInitializationMode()
        for c in components:
            c.slave.exitInitializationMode()

        outputs = CONTROLLER_OUTPUTS[scenario.controller]
        state_vr, ref_vr = plant.vrs(STATE), reference.vrs(REFERENCE)
        ctrl_in_vr = controller.vrs(STATE + REFERENCE)
        ctrl_out_vr, tau_vr = controller.vrs(outputs), plant.vrs(["tau"])
        steps = int(round(scenario.stop_time / scenario.step))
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
            plant.slave.setReal(tau_vr, [applied])
            for c in components:
                c.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        for c in components:
            c.slave.terminate()
        names = ["time", *STATE, *REFERENCE, *outputs]
        return {name: log[:, i] for i, name in enumerate(names)}
    finally:
        for c in components:
            c.slave.freeInstance()
        shutil.rmtree(unpack_root, ignore_errors=True)
