"""The controller and Reference FMUs (the real dist/*.fmu files, through
fmpy) on plants that MuJoCo (the real engine) integrates: the paper's single
link against our own FMU closed loop, the two-link arm's task, the coupling's
refusals, and MuJoCo's headless renderer. The bounds are the measurements of
docs/LARGER_SYSTEMS.md with a margin, said at each."""
from __future__ import annotations

import math
import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless; before mujoco is imported

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from conftest import built, fmu_file  # noqa: E402
from study import drive_coupling  # noqa: E402
from study.arm_figures import render_animation, render_frames  # noqa: E402
from study.cases import CASES, CONTROLLERS, scenario  # noqa: E402
from study.closed_loop import run  # noqa: E402
from study.metrics import BAND, settling_time  # noqa: E402
from study.mujoco_coupling import (ActuatorControl, Coupling, FmuInstance, JointPosition, JointVelocity,  # noqa: E402
                                   MappingError, NonFiniteValue, Port, SensorValue)
from study.mujoco_loops import ARM_MOVES, DriveFmu, JointLoop, coupling, run_arm, run_single_link  # noqa: E402
from study.mujoco_models import (ARM, SINGLE_LINK, ArmParameters, arm_mjcf, plant_parameters,  # noqa: E402
                                 single_link_mjcf)


@pytest.fixture(scope="module", autouse=True)
def fmus():
    for name in ("Reference", "SynergeticController", "SlidingModeController", "FlexibleJoint", "FlexibleJointDrive"):
        built(fmu_file(name))


def test_the_committed_mjcf_files_are_what_the_plant_parameters_generate():
    plant = plant_parameters()
    assert SINGLE_LINK.read_text() == single_link_mjcf(plant), "run python -m study.mujoco_models"
    assert ARM.read_text() == arm_mjcf(ArmParameters(), plant), "run python -m study.mujoco_models"


def test_the_mujoco_link_has_the_papers_equations():
    # MuJoCo's accelerations at a state and torque are eq. (6)'s, term by term.
    p = plant_parameters()
    model = mujoco.MjModel.from_xml_path(str(SINGLE_LINK))
    data = mujoco.MjData(model)
    q1, q2, tau = 0.3, -0.2, 2.5
    data.qpos[model.joint("link").qposadr[0]] = q1
    data.qpos[model.joint("rotor").qposadr[0]] = q2
    data.ctrl[model.actuator("motor").id] = tau
    mujoco.mj_forward(model, data)
    link_acc = data.qacc[model.joint("link").dofadr[0]]
    rotor_acc = data.qacc[model.joint("rotor").dofadr[0]]
    assert link_acc == pytest.approx(-(p.m * p.g * p.l / p.I) * math.sin(q1) - (p.k / p.I) * (q1 - q2), rel=1e-8)
    assert rotor_acc == pytest.approx((p.k / p.J) * (q1 - q2) + tau / p.J, rel=1e-8)


# Measured (docs/LARGER_SYSTEMS.md): the largest |q1 MuJoCo - q1 FMU| of the
# regulation case is 2.2e-14 rad: MuJoCo's RK4 and FlexibleJoint's, both at
# 1 ms, integrate the same equations with the same torque held over each
# step, and what is left is round-off (with the models' placeholder inertia
# of the massless bodies at 1e-10 instead of 1e-13 kg.m2 it was 2e-11 rad).
# The bound, 1e-11 rad, leaves a factor 400 for other machines' floating
# point and still fails on any modelling difference (a sign, a parameter off
# by 1e-10 relative, the link's inertia about the wrong point). The settling
# times are the same communication point.
Q1_BOUND = 1e-11
SETTLING_BOUND = 1.5e-3


@pytest.mark.parametrize("controller", ["smc", "synergetic_paper"])
def test_the_single_link_in_mujoco_follows_flexible_joint_under_the_same_controller(controller):
    case = CASES["regulation"]
    mj = run_single_link(plant_parameters(), case, controller)
    fmu = run(scenario(case, CONTROLLERS[controller]))
    assert np.array_equal(mj["time"], fmu["time"])
    assert np.max(np.abs(mj["q1"] - fmu["q1"])) < Q1_BOUND
    assert abs(settling_time(mj["time"], mj["q1"]) - settling_time(fmu["time"], fmu["q1"])) < SETTLING_BOUND


@pytest.fixture(scope="module")
def arm_run():
    return run_arm(ArmParameters(), plant_parameters(), "synergetic_exact")


# Measured (docs/LARGER_SYSTEMS.md, synergetic controller with exact
# tracking, equivalent links at the moves' end): joint 1 settles at 2.488 s,
# joint 2 at 3.176 s (the moves end at 2.5 s; joint 2 overshoots by 0.056 rad
# after it), both within 7e-4 rad of the target at 8 s. The bound allows 0.3 s
# more: a change in the coupling, the models or the master moves them by more
# (a payload of 0.05 kg alone moves joint 2's to 3.52 s). Decentralized SMC
# does not settle on this arm at all (measured, docs/LARGER_SYSTEMS.md).
ARM_SETTLING = (2.488, 3.176)


def test_the_arm_settles_where_the_measurement_says(arm_run):
    joints, _, _ = arm_run
    for series, move, measured in zip(joints, ARM_MOVES, ARM_SETTLING):
        error = series["q1"] - series["xd"]
        settled = settling_time(series["time"], error)
        assert settled is not None and settled < measured + 0.3, settled
        assert abs(series["q1"][-1] - move.end) < BAND / 10
        assert np.max(np.abs(series["tau"])) <= 10.0


def _link_coupling(**changes):
    """A valid single-link coupling with `changes` to its fields."""
    fields = dict(
        model=mujoco.MjModel.from_xml_path(str(SINGLE_LINK)),
        instances=[FmuInstance("controller", fmu_file("SlidingModeController"))],
        connections=[(JointPosition("link"), Port("controller", "q1")),
                     (JointVelocity("link"), Port("controller", "dq1")),
                     (SensorValue("rotor_angle"), Port("controller", "q2")),
                     (SensorValue("rotor_velocity"), Port("controller", "dq2")),
                     (Port("controller", "tau"), ActuatorControl("motor"))],
    )
    fields.update(changes)
    return Coupling(**fields)


def test_a_valid_coupling_runs():
    result = _link_coupling(initial_qpos={"link": 0.1, "rotor": 0.1}).run(0.01)
    assert set(result.series) == {"time", "link.qpos", "link.qvel", "sensor.rotor_angle", "sensor.rotor_velocity",
                                  "controller.tau"}
    assert result.series["link.qpos"][0] == 0.1 and result.qpos.shape == (11, 2)


@pytest.mark.parametrize("change, message", [
    ({"connections": [(JointPosition("elbow"), Port("controller", "q1"))]},
     "the MuJoCo model has no joint named 'elbow'"),
    ({"connections": [(SensorValue("rotor_torque"), Port("controller", "q1"))]},
     "the MuJoCo model has no sensor named 'rotor_torque'"),
    ({"connections": [(Port("controller", "tau"), ActuatorControl("motor2"))]},
     "the MuJoCo model has no actuator named 'motor2'"),
    ({"connections": [(JointPosition("link"), Port("controller", "theta"))]},
     "FMU instance 'controller' (SlidingModeController.fmu) has no variable 'theta'"),
    ({"connections": [(JointPosition("link"), Port("plant", "q1"))]},
     "'plant.q1': there is no FMU instance named 'plant'"),
    ({"connections": [(JointVelocity("link"), Port("controller", "q1"))]},
     "units do not match: 'link.qvel' [rad/s] -> 'controller.q1' [rad]"),
    ({"connections": [(JointPosition("link"), Port("controller", "tau"))]},
     "'controller.tau' is a output of type Real: a connection needs a Real input there"),
    ({"instances": [FmuInstance("controller", fmu_file("SlidingModeController"), {"Gamma": float("nan")})]},
     "'controller.Gamma' = nan is not a finite number"),
    ({"instances": [FmuInstance("controller", fmu_file("SlidingModeController"), {"tau_max": -1.0})]},
     "'controller.tau_max' = -1.0 is outside its declared range (>= 0)"),
    ({"initial_qpos": {"link": float("inf")}}, "initial_qpos['link'] = inf is not a finite number"),
    ({"step": 1.5e-3}, "the communication step 0.0015 s is not a whole number of MuJoCo's timestep 0.001 s"),
])
def test_a_bad_mapping_is_refused_before_the_run_with_a_message_naming_it(change, message):
    with pytest.raises(MappingError) as refused:
        _link_coupling(**change)
    assert message in str(refused.value), str(refused.value)


def test_every_problem_of_a_mapping_is_named_at_once():
    with pytest.raises(MappingError) as refused:
        _link_coupling(connections=[(JointPosition("elbow"), Port("controller", "q1")),
                                    (Port("controller", "torque"), ActuatorControl("motor"))])
    text = str(refused.value)
    assert "no joint named 'elbow'" in text and "has no variable 'torque'" in text, text


def test_the_renderer_writes_images_whose_pixels_change_from_frame_to_frame(arm_run, tmp_path):
    _, result, model = arm_run
    gif = tmp_path / "arm.gif"
    render_animation(model, result, gif, fps=2, width=160, height=120)
    with Image.open(gif) as image:
        frames = []
        for index in range(image.n_frames):
            image.seek(index)
            frames.append(np.asarray(image.convert("RGB"), dtype=int))
    # 17 frames at 2 per second over 8 s; Pillow merges the first two (the arm
    # rests until 0.5 s), and would merge any other identical neighbours.
    assert 10 <= len(frames) <= 17 and frames[0].shape == (120, 160, 3), len(frames)
    # The arm moves from 0.5 s to 2.5 s: the frames there differ in many pixels.
    moving = [int(np.count_nonzero(np.any(a != b, axis=2))) for a, b in zip(frames[1:6], frames[2:7])]
    assert min(moving) > 50, moving
    # Not a blank image: the arm's pixels differ from the background's.
    assert len(np.unique(frames[0].reshape(-1, 3), axis=0)) > 10
    first, last = render_frames(model, result.qpos[[0, -1]], width=160, height=120)
    assert np.count_nonzero(np.any(first != last, axis=2)) > 50


def test_a_joint_can_leave_its_rotor_to_a_drive_fmu():
    # The models without a joint's rotor, spring and motor (for a drive FMU
    # whose tau_spring acts on the link joint), and the drive's loop refused
    # by name while its FMU file is not there.
    plant = plant_parameters()
    rigid = mujoco.MjModel.from_xml_string(single_link_mjcf(plant, external_rotor=True))
    assert (rigid.njnt, rigid.nu, rigid.ntendon) == (1, 0, 0)
    arm = mujoco.MjModel.from_xml_string(arm_mjcf(ArmParameters(), plant, external_rotors=frozenset({2})))
    assert [arm.joint(i).name for i in range(arm.njnt)] == ["link1", "link2", "rotor1"] and arm.nu == 1
    loop = JointLoop("", "link", DriveFmu({"J": plant.J, "k": plant.k}, path="no/Drive.fmu"), "smc", plant,
                     CASES["regulation"].reference)
    with pytest.raises(MappingError) as refused:
        coupling(rigid, [loop])
    assert "FMU instance 'drive': no file no/Drive.fmu" in str(refused.value), str(refused.value)


# Measured (docs/LARGER_SYSTEMS.md, "The link rigid in MuJoCo, driven by the
# FlexibleJointDrive FMU"): the SMC regulation case, rigid MuJoCo link + drive
# FMU at 1 ms, differs from the FlexibleJoint loop by DRIVE_Q1_MEASURED rad in
# q1: the coupling's first-order error (the link's motion held inside the
# drive over each step, the spring torque held on the link), as with
# study/drive_coupling.py's Python rigid link, from which it differs by
# round-off only (measured PYTHON_LINK_MEASURED rad: the same exchange, the
# same RK4 at 1 ms on the same link). The bound on the FlexibleJoint
# difference is 1.5 times the measurement (test_drive.py's margin); the one
# on the Python link's fails on any difference in the coupling itself (the
# order of the exchange, a sign of tau_spring, a parameter not passed).
DRIVE_Q1_MEASURED = 3.342e-4
DRIVE_Q1_BOUND = 1.5 * DRIVE_Q1_MEASURED
PYTHON_LINK_MEASURED = 2.1e-14
PYTHON_LINK_BOUND = 1e-11  # Q1_BOUND's margin for round-off
# The settling times: 2.161 s against FlexibleJoint's 2.155 s (measured: a
# settling time is the last crossing of the band's edge, which q1 nears
# slowly, so 3e-4 rad moves it by 6 steps); bound 10 ms.
DRIVE_SETTLING_BOUND = 0.010


def test_the_rigid_mujoco_link_on_the_drive_fmu_follows_flexible_joint():
    case, controller = CASES["regulation"], "smc"
    mj = run_single_link(plant_parameters(), case, controller, rotor="drive")
    at = scenario(case, CONTROLLERS[controller])
    fmu, python = run(at), drive_coupling.run(at)
    assert np.array_equal(mj["time"], fmu["time"])
    assert np.max(np.abs(mj["q1"] - fmu["q1"])) < DRIVE_Q1_BOUND
    assert np.max(np.abs(mj["q1"] - python["q1"])) < PYTHON_LINK_BOUND
    assert abs(settling_time(mj["time"], mj["q1"]) - settling_time(fmu["time"], fmu["q1"])) < DRIVE_SETTLING_BOUND


# Measured (docs/LARGER_SYSTEMS.md, the arm with a FlexibleJointDrive FMU
# per joint, synergetic controller with exact tracking): joint 1 settles at
# 2.498 s, joint 2 at 3.152 s (the tendon arm's: 2.488 s, 3.176 s; the two
# arms' q1 differ by at most 1.0e-3 / 3.9e-3 rad, the drives' first-order
# exchange error at 1 ms), within 7.4e-4 rad of the target at 8 s. The same
# margin of 0.3 s as ARM_SETTLING.
DRIVE_ARM_SETTLING = (2.498, 3.152)


def test_the_arm_on_drive_fmus_settles_where_the_measurement_says():
    joints, result, _ = run_arm(ArmParameters(), plant_parameters(), "synergetic_exact", rotors="drive")
    assert "joint1_drive.tau_spring" in result.series and "joint2_drive.tau_spring" in result.series
    for series, move, measured in zip(joints, ARM_MOVES, DRIVE_ARM_SETTLING):
        settled = settling_time(series["time"], series["q1"] - series["xd"])
        assert settled is not None and settled < measured + 0.3, settled
        assert abs(series["q1"][-1] - move.end) < BAND / 10
        assert np.max(np.abs(series["tau"])) <= 10.0


# MuJoCo's warning of a bad state, and what the coupling names.
UNSTABLE_LINK = ("MuJoCo joint 'link': its state became non-finite or huge (mjWARN_BADQACC) in the step from "
                 "t = 0.001 s to 0.002 s")


@pytest.mark.parametrize("autoreset", [True, False])
def test_a_mujoco_state_that_turns_huge_during_the_run_stops_it_naming_the_joint(autoreset, tmp_path, monkeypatch):
    # The link joint given a stiffness of 1e9 N.m/rad under MuJoCo's explicit
    # Euler at 1 ms: unstable from the start. By default MuJoCo resets the
    # state it finds huge and carries on (which would hide the failure); with
    # autoreset disabled it carries the huge state on. The coupling stops both.
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to MUJOCO_LOG.TXT in the working directory
    xml = single_link_mjcf(plant_parameters(), integrator="Euler").replace(
        '<joint name="link" type="hinge" axis="0 1 0"/>', '<joint name="link" type="hinge" axis="0 1 0" stiffness="1e9"/>')
    if not autoreset:
        xml = xml.replace('<flag contact="disable"/>', '<flag contact="disable" autoreset="disable"/>')
    coupling = _link_coupling(model=mujoco.MjModel.from_xml_string(xml), initial_qpos={"link": 0.1, "rotor": 0.1})
    with pytest.raises(NonFiniteValue) as stopped:
        coupling.run(1.0)
    assert UNSTABLE_LINK in str(stopped.value), str(stopped.value)


def test_a_non_finite_value_at_a_connection_stops_the_run_naming_the_connection():
    # A NaN in the model itself (the rotor's reference angle, qpos0), which
    # no check of the mapping sees: it reaches the rotor's angle sensor at the
    # first communication point, and the run stops before the controller gets it.
    model = mujoco.MjModel.from_xml_path(str(SINGLE_LINK))
    model.qpos0[model.joint("rotor").qposadr[0]] = float("nan")
    with pytest.raises(NonFiniteValue) as stopped:
        _link_coupling(model=model).run(0.01)
    assert "'sensor.rotor_angle': not finite" in str(stopped.value) and "at t = 0 s" in str(stopped.value), \
        str(stopped.value)
