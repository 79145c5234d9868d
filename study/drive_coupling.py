"""The FlexibleJointDrive FMU coupled to a link the host carries.

A co-simulation host that models the link itself (a multibody model; here a
rigid link integrated in Python) exchanges with the drive at every
communication point t_n: it gives the drive the link's angle q1 and velocity
dq1, reads the drive's spring torque tau_spring (which depends on them
directly), and then advances both over the step, each with the other's
values held: the drive with q1(t_n), dq1(t_n); the link with tau_spring(t_n).

`RigidLink` is the paper's link, I q1'' = -m g l sin(q1) + tau_spring
(+ tau_ext), integrated by one RK4 step per communication step (its own
error, O(h^4), is far below the coupling's). `run` closes the loop
Reference -> controller -> (drive + link) with the same exchange as
`study.closed_loop.run` (Reference -> controller -> FlexibleJoint), so the two
differ only by the coupling: holding the link's angle (and the spring's
torque) over a step, an error of first order in the step. `compare` measures
that difference; `python -m study.drive_coupling` prints the table of
docs/DRIVE.md.

A host with another link model (MuJoCo, say) needs `Drive` alone: the drive
FMU with its variables by name, `exchange` at each point and `step`.
"""
from __future__ import annotations

import math
import shutil
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from study.closed_loop import REFERENCE, STATE, Component, Scenario, start_value
from study.closed_loop import run as run_plant

DRIVE_FMU = "FlexibleJointDrive"
PLANT_FMU = "FlexibleJoint"
# The drive's inputs from the link and its outputs, by the names it declares.
LINK_INPUTS = ["q1", "dq1"]
DRIVE_OUTPUTS = ["q2", "dq2", "tau_spring"]


@dataclass(frozen=True)
class RigidLink:
    """The paper's link about its joint: mass m at distance l under gravity g,
    inertia I. The defaults are the FlexibleJoint FMU's (one source of truth)."""

    m: float
    l: float
    g: float
    I: float

    @classmethod
    def of_plant(cls, **overrides) -> RigidLink:
        values = {name: start_value(PLANT_FMU, name) for name in ("m", "l", "g", "I")}
        return cls(**{**values, **overrides})

    def acceleration(self, q1: float, torque: float) -> float:
        return (-self.m * self.g * self.l * math.sin(q1) + torque) / self.I

    def step(self, q1: float, dq1: float, torque: float, h: float) -> tuple[float, float]:
        """(q1, dq1) after h with `torque` (on the link) held: one RK4 step."""
        a = self.acceleration
        k1q, k1v = dq1, a(q1, torque)
        k2q, k2v = dq1 + 0.5 * h * k1v, a(q1 + 0.5 * h * k1q, torque)
        k3q, k3v = dq1 + 0.5 * h * k2v, a(q1 + 0.5 * h * k2q, torque)
        k4q, k4v = dq1 + h * k3v, a(q1 + h * k3q, torque)
        return (
            q1 + h / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q),
            dq1 + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v),
        )


class Drive:
    """One FlexibleJointDrive instance (FMI 2.0 co-simulation, or 3.0 with
    `fmi_version=3`) seen by a host that carries the link."""

    def __init__(self, instance_name: str, unpack_root: Path, fmi_version: int = 2):
        self.component = Component(DRIVE_FMU, instance_name, unpack_root, fmi_version)
        self._link_vr = self.component.vrs(LINK_INPUTS)
        self._out_vr = self.component.vrs(DRIVE_OUTPUTS)
        self._tau_vr = self.component.vrs(["tau"])

    def exchange(self, q1: float, dq1: float) -> tuple[float, float, float]:
        """Gives the drive the link's motion at this point; returns (q2, dq2,
        tau_spring) there."""
        self.component.slave.setReal(self._link_vr, [q1, dq1])
        q2, dq2, tau_spring = self.component.slave.getReal(self._out_vr)
        return q2, dq2, tau_spring

    def step(self, t: float, h: float, tau: float) -> None:
        """Advances from t to t + h with the motor torque `tau` (and the link's
        motion of the last `exchange`) held."""
        self.component.slave.setReal(self._tau_vr, [tau])
        self.component.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)


def run(scenario: Scenario, link: RigidLink | None = None, fmi_version: int = 2) -> dict[str, np.ndarray]:
    """Reference -> controller -> drive FMU + rigid link, co-simulated at the
    scenario's step: the series of `study.closed_loop.run` (the state, the
    reference, the torque) plus tau_spring. The link starts from the
    scenario's q1, dq1; the drive from its q2, dq2 (q2_0, dq2_0)."""
    link = link or RigidLink.of_plant(**{k: v for k, v in scenario.plant_parameters.items() if k in "m l g I".split()})
    unpack_root = Path(tempfile.mkdtemp(prefix="flexjoint-drive-"))
    components = []
    try:
        reference = Component("Reference", "reference", unpack_root, fmi_version)
        controller = Component(scenario.controller, "controller", unpack_root, fmi_version)
        drive = Drive("drive", unpack_root, fmi_version)
        components = [reference, controller, drive.component]
        q1, dq1, q2_0, dq2_0 = (float(v) for v in scenario.x0)
        drive_parameters = {k: v for k, v in scenario.plant_parameters.items() if k in ("J", "k")}
        for c in components:
            c.slave.setupExperiment(startTime=0.0)
        reference.set(scenario.reference)
        controller.set(scenario.controller_parameters)
        drive.component.set({"q2_0": q2_0, "dq2_0": dq2_0, **drive_parameters})
        for c in components:
            c.slave.enterInitializationMode()
        for c in components:
            c.slave.exitInitializationMode()
        ref_vr = reference.vrs(REFERENCE)
        ctrl_in_vr, tau_vr = controller.vrs(STATE + REFERENCE), controller.vrs(["tau"])
        h, steps = scenario.step, scenario.steps
        log = np.empty((steps + 1, 1 + len(STATE) + len(REFERENCE) + 2))
        for n in range(steps + 1):
            t = n * h
            q2, dq2, tau_spring = drive.exchange(q1, dq1)
            r = reference.slave.getReal(ref_vr)
            controller.slave.setReal(ctrl_in_vr, [q1, dq1, q2, dq2, *r])
            (tau,) = controller.slave.getReal(tau_vr)
            log[n] = [t, q1, dq1, q2, dq2, *r, tau, tau_spring]
            if n == steps:
                break
            drive.step(t, h, tau)
            reference.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            controller.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            q1, dq1 = link.step(q1, dq1, tau_spring, h)
        for c in components:
            c.slave.terminate()
        names = ["time", *STATE, *REFERENCE, "tau", "tau_spring"]
        return {name: log[:, i] for i, name in enumerate(names)}
    finally:
        for c in components:
            c.slave.freeInstance()
        shutil.rmtree(unpack_root, ignore_errors=True)


@dataclass(frozen=True)
class Difference:
    """The coupled loop against FlexibleJoint's closed loop at one step."""

    step: float
    q1: float  # largest |q1 difference| over the run [rad]
    q2: float  # largest |q2 difference| [rad]
    tau: float  # largest |torque difference| [N.m]


def compare(scenario: Scenario, step: float, stop_time: float | None = None) -> Difference:
    """The drive + rigid link loop and the FlexibleJoint loop, both at the
    communication step `step` (and to `stop_time`, default the scenario's):
    the largest differences over the common grid."""
    at = replace(scenario, step=step, stop_time=stop_time or scenario.stop_time)
    coupled, plant = run(at), run_plant(at)
    largest = lambda name: float(np.max(np.abs(coupled[name] - plant[name])))  # noqa: E731
    return Difference(step=step, q1=largest("q1"), q2=largest("q2"), tau=largest("tau"))


def main() -> None:
    from study import cases

    controllers = {"Synergetic": cases.CONTROLLERS["synergetic_paper"], "SMC": cases.CONTROLLERS["smc"]}
    print("| case | controller | step | max abs q1 difference [rad] | max abs q2 difference [rad] | max abs tau difference [N.m] |")
    print("|---|---|---|---|---|---|")
    for case_name, case in cases.CASES.items():
        for label, controller in controllers.items():
            scenario = cases.scenario(case, controller)
            for step in (1e-3, 1e-4):
                d = compare(scenario, step)
                print(f"| {case_name} | {label} | {step * 1e3:g} ms | {d.q1:.3e} | {d.q2:.3e} | {d.tau:.3e} |", flush=True)


if __name__ == "__main__":
    main()
