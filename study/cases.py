"""The controllers and the two test cases of the paper's section 4, as
co-simulation scenarios for `study.closed_loop.run`."""
from __future__ import annotations

from dataclasses import dataclass, field

from study.closed_loop import Scenario

COMMUNICATION_STEP = 1e-3  # [s]


@dataclass(frozen=True)
class Controller:
    fmu: str
    parameters: dict
    label: str  # for tables and legends


@dataclass(frozen=True)
class Case:
    stop_time: float
    x0: tuple
    reference: dict = field(default_factory=dict)


CONTROLLERS = {
    "smc": Controller("SlidingModeController", {}, "SMC (Phi = 1)"),
    "synergetic_paper": Controller(
        "SynergeticController", {"exact_tracking": False}, "Synergetic, paper manifold"
    ),
    "synergetic_exact": Controller(
        "SynergeticController", {"exact_tracking": True}, "Synergetic, exact tracking"
    ),
}

CASES = {
    # Case 1: from a non-zero state to the origin.
    "regulation": Case(stop_time=10.0, x0=(0.3, 0.5, 0.3, 0.5), reference={"shape": 0, "value": 0.0}),
    # Case 2: q1 follows sin(0.5 t), starting at rest.
    "tracking": Case(
        stop_time=20.0, x0=(0.0, 0.0, 0.0, 0.0), reference={"shape": 1, "amplitude": 1.0, "omega": 0.5}
    ),
}


def scenario(case: Case, controller: Controller, **extra_parameters) -> Scenario:
    """The co-simulation of `controller` on `case` at the 1 ms communication
    step; `extra_parameters` override the controller's parameters."""
    return Scenario(
        controller=controller.fmu,
        stop_time=case.stop_time,
        step=COMMUNICATION_STEP,
        x0=case.x0,
        reference=case.reference,
        controller_parameters={**controller.parameters, **extra_parameters},
    )
