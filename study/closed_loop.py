"""A co-simulation master for Reference -> controller -> FlexibleJoint.

At every communication point t the master reads the plant's state and the
reference, hands both to the controller, reads the controller's torque
(direct feedthrough when Ts = 0), gives it to the plant, and then steps
all three FMUs from t to t + h. There is no algebraic loop: the plant's
outputs are its states and do not depend on its input.
"""
from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

REPO = Path(__file__).resolve().parent.parent
DIST = REPO / "dist"

STATE = ["q1", "dq1", "q2", "dq2"]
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
    x0: tuple = (0.0, 0.0, 0.0, 0.0)
    reference: dict = field(default_factory=lambda: {"shape": 0, "value": 0.0})
    controller_parameters: dict = field(default_factory=dict)
    plant_parameters: dict = field(default_factory=dict)


def run(scenario: Scenario) -> dict[str, np.ndarray]:
    """Co-simulates the scenario; returns time series keyed by name (the
    plant state, the reference, and every controller output)."""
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
        plant.set({**dict(zip(STATE, scenario.x0)), **scenario.plant_parameters})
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
        for n in range(steps + 1):
            t = n * h
            x = plant.slave.getReal(state_vr)
            r = reference.slave.getReal(ref_vr)
            controller.slave.setReal(ctrl_in_vr, x + r)
            u = controller.slave.getReal(ctrl_out_vr)
            log[n] = [t, *x, *r, *u]
            if n == steps:
                break
            plant.slave.setReal(tau_vr, u[:1])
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
