"""The FlexibleJointDrive FMU through fmpy: its equations with the link held,
its declared direct dependencies, and, coupled in a Python host to a rigid
link (study/drive_coupling.py), the FlexibleJoint closed loop it reproduces.

The bounds on the coupling come from the measurement in docs/DRIVE.md: the
host holds the link's angle (and the drive's spring torque) over each
communication step, so the loops differ by an error of first order in the
step (10 times smaller at 0.1 ms than at 1 ms)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import fmu_file, built
from fmpy import read_model_description, simulate_fmu

from study import cases
from study.drive_coupling import compare

DRIVE = "FlexibleJointDrive"
CONTROLLERS = {"Synergetic": "synergetic_paper", "SMC": "smc"}
# The largest q1 difference measured at 1 ms (docs/DRIVE.md), of either
# controller, is 3.3e-4 rad in the regulation case and 7.6e-4 rad in the
# tracking case; each bound is 1.5 times that (room for other platforms'
# rounding and small changes of the laws, none for an error of a higher
# order or a wrong sign, which would show as 1e-2 and more), and far below
# the cases' own scale (0.3 rad regulated, 1 rad tracked).
BOUND_Q1_1MS = {"regulation": 5e-4, "tracking": 1.2e-3}


@pytest.mark.parametrize("case", ["regulation", "tracking"])
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_the_drive_and_a_rigid_link_reproduce_the_flexible_joint_loop(case, controller, figures):
    scenario = cases.scenario(cases.CASES[case], cases.CONTROLLERS[CONTROLLERS[controller]])
    difference = compare(scenario, 1e-3)
    figures.record(f"drive + rigid link vs FlexibleJoint, {case}, {controller}, 1 ms: max |q1 diff|", difference.q1,
                   BOUND_Q1_1MS[case], "rad")
    assert difference.q1 < BOUND_Q1_1MS[case]
    # Not zero: the difference is the coupling's, not a copy of the plant.
    assert difference.q1 > 1e-9


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_the_coupling_error_is_first_order_in_the_step(controller, figures):
    # Over the first 2 s of the regulation case (the transient, where the
    # error is made): a tenth of the step, a tenth of the difference.
    scenario = cases.scenario(cases.CASES["regulation"], cases.CONTROLLERS[CONTROLLERS[controller]])
    coarse, fine = compare(scenario, 1e-3, stop_time=2.0), compare(scenario, 1e-4, stop_time=2.0)
    ratio = coarse.q1 / fine.q1
    figures.record(f"drive coupling, regulation, {controller}: q1 difference at 1 ms / at 0.1 ms", ratio)
    assert 7.0 < ratio < 14.0, (coarse, fine)


def test_with_the_link_held_the_rotor_swings_as_the_equations_say():
    # q1 held at 0.2 rad, dq1 = 0, tau = 3 N.m, d = 0: the rotor oscillates
    # about q1 + tau / k at sqrt(k / J), in closed form.
    path = str(built(fmu_file(DRIVE)))
    q1, tau, k, J, q2_0, dq2_0 = 0.2, 3.0, 40.0, 0.8, -0.1, 0.5
    signals = np.array([(0.0, tau, q1, 0.0)], dtype=[("time", float), ("tau", float), ("q1", float), ("dq1", float)])
    result = simulate_fmu(path, stop_time=2.0, output_interval=1e-3, input=signals,
                          start_values={"k": k, "J": J, "q2_0": q2_0, "dq2_0": dq2_0}, output=["q2", "dq2", "tau_spring"])
    omega, rest = math.sqrt(k / J), q1 + tau / k
    t = result["time"]
    exact = rest + (q2_0 - rest) * np.cos(omega * t) + dq2_0 / omega * np.sin(omega * t)
    assert np.max(np.abs(result["q2"] - exact)) < 1e-9
    assert np.allclose(result["tau_spring"], k * (result["q2"] - q1), rtol=0, atol=1e-12)


def test_the_spring_torque_reads_the_link_inputs_at_once_with_its_damping():
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    path = str(built(fmu_file(DRIVE)))
    description = read_model_description(path)
    vr = {v.name: v.valueReference for v in description.modelVariables}
    slave = FMU2Slave(guid=description.guid, unzipDirectory=extract(path), modelIdentifier=DRIVE)
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["d"], vr["k"], vr["q2_0"], vr["dq2_0"]], [0.5, 60.0, 0.3, -0.2])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    for q1, dq1 in [(0.0, 0.0), (0.1, 0.4), (-0.2, 1.0)]:
        slave.setReal([vr["q1"], vr["dq1"]], [q1, dq1])
        (spring,) = slave.getReal([vr["tau_spring"]])
        assert spring == pytest.approx(60.0 * (0.3 - q1) + 0.5 * (-0.2 - dq1), abs=1e-12)
    slave.terminate()
    slave.freeInstance()


@pytest.mark.parametrize("version", [2, 3])
def test_model_structure_says_the_spring_torque_depends_on_the_link_inputs(version):
    folder = fmu_file(DRIVE).parent / "fmi3" if version == 3 else fmu_file(DRIVE).parent
    description = read_model_description(str(built(folder / f"{DRIVE}.fmu")))
    outputs = {u.variable.name: sorted(d.name for d in u.dependencies) for u in description.outputs}
    assert outputs == {"q2": ["q2"], "dq2": ["dq2"], "tau_spring": ["dq1", "dq2", "q1", "q2"]}
