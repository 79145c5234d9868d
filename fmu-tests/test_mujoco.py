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
from study.arm_figures import render_animation, render_frames  # noqa: E402
from study.cases import CASES, CONTROLLERS, scenario  # noqa: E402
from study.closed_loop import run  # noqa: E402
from study.metrics import BAND, settling_time  # noqa: E402
from study.mujoco_coupling import (ActuatorControl, Coupling, FmuInstance, JointPosition, JointVelocity,  # noqa: E402
                                   MappingError, Port, SensorValue)
from study.mujoco_loops import ARM_MOVES, DriveFmu, JointLoop, coupling, run_arm, run_single_link  # noqa: E402
from study.mujoco_models import (ARM, SINGLE_LINK, ArmParameters, arm_mjcf, plant_parameters,  # noqa: E402
                                 single_link_mjcf)


@pytest.fixture(scope="module", autouse=True)
def fmus():
    for name in ("Reference", "SynergeticController", "SlidingModeController", "FlexibleJoint"):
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
