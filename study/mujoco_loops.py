"""The project's controller and Reference FMUs closing loops around MuJoCo
models (study/mujoco_models.py) through study/mujoco_coupling.py: the
paper's single flexible-joint link, and the two-link arm under decentralized
control (one Reference and one controller instance per joint).

Each joint's rotor is one of two kinds (`ROTORS`): "tendon", a
`MujocoRotor` (a MuJoCo hinge, spring tendon and motor of the model, the
spring integrated with the link), or "drive", a `DriveFmu` (an instance of
the FlexibleJointDrive FMU: inputs tau, q1, dq1; outputs q2, dq2,
tau_spring, which acts on the rigid MuJoCo link as a generalized force, the
link's motion held over each communication step). docs/LARGER_SYSTEMS.md
measures both.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import mujoco

from study.cases import CONTROLLERS, Case
from study.closed_loop import DIST, REFERENCE, STATE
from study.mujoco_coupling import (ActuatorControl, Coupling, CouplingResult, FmuInstance, JointForce,
                                   JointPosition, JointVelocity, Port, SensorValue)
from study.mujoco_models import (TIMESTEP, ArmParameters, LinkPlant, arm_mjcf, equivalent_single_links,
                                 single_link_mjcf)

# A joint's rotor and spring: MuJoCo's (hinge, tendon, motor) or a drive FMU's.
ROTORS = ("tendon", "drive")


@dataclass(frozen=True)
class MujocoRotor:
    """A joint's rotor modelled in MuJoCo: its hinge `joint`, read through
    the sensors <joint>_angle and <joint>_velocity, driven by `actuator`."""

    joint: str
    actuator: str


@dataclass(frozen=True)
class DriveFmu:
    """A joint's rotor and spring as a drive FMU (inputs tau, q1, dq1;
    outputs q2, dq2, tau_spring), its tau_spring applied to the link joint
    as a generalized force. The model must have no rotor for that joint
    (`single_link_mjcf(external_rotor=True)`, `arm_mjcf(external_rotors=)`)."""

    parameters: dict = field(default_factory=dict)  # J, k, d, q2_0, dq2_0
    path: str | None = None  # default: dist/FlexibleJointDrive.fmu

    @classmethod
    def of(cls, J: float, k: float, d: float, q2_0: float, dq2_0: float) -> "DriveFmu":
        """The drive of a joint whose rotor has inertia J, spring k, d, and
        starts at (q2_0, dq2_0)."""
        return cls({"J": J, "k": k, "d": d, "q2_0": q2_0, "dq2_0": dq2_0})


@dataclass
class JointLoop:
    """One flexible joint under its own Reference and controller instance."""

    name: str  # prefix of the instance names
    link_joint: str  # the MuJoCo hinge of the link (q1)
    rotor: MujocoRotor | DriveFmu
    controller: str  # key of study.cases.CONTROLLERS
    model: LinkPlant  # the single link the controller assumes
    reference: dict  # the Reference FMU's parameters
    controller_parameters: dict = field(default_factory=dict)


def controller_model_parameters(model: LinkPlant) -> dict:
    """The controller FMUs' plant parameters for `model`."""
    return {"m": model.m, "l": model.l, "g": model.g, "I": model.I, "J": model.J, "k": model.k}


def joint_loop(loop: JointLoop) -> tuple[list[FmuInstance], list, list]:
    """(instances, connections, probes) of one joint: the controller reads
    the link's angle and velocity from the MuJoCo joint, the rotor's from
    the rotor's sensors (or the drive FMU's q2, dq2), and the Reference's
    xd..d4xd; its tau drives the rotor's motor (or the drive FMU, whose
    tau_spring acts on the link joint)."""
    controller = CONTROLLERS[loop.controller]
    reference_name, controller_name = f"{loop.name}reference", f"{loop.name}controller"
    instances = [
        FmuInstance(reference_name, DIST / "Reference.fmu", loop.reference),
        FmuInstance(controller_name, DIST / f"{controller.fmu}.fmu",
                    {**controller.parameters, **controller_model_parameters(loop.model), **loop.controller_parameters}),
    ]
    q1, dq1, q2, dq2 = (Port(controller_name, name) for name in STATE)
    connections = [
        (JointPosition(loop.link_joint), q1),
        (JointVelocity(loop.link_joint), dq1),
        *[(Port(reference_name, name), Port(controller_name, name)) for name in REFERENCE],
    ]
    if isinstance(loop.rotor, MujocoRotor):
        connections += [
            (SensorValue(f"{loop.rotor.joint}_angle"), q2),
            (SensorValue(f"{loop.rotor.joint}_velocity"), dq2),
            (Port(controller_name, "tau"), ActuatorControl(loop.rotor.actuator)),
        ]
        return instances, connections, [Port(controller_name, "tau_cmd")]
    drive = f"{loop.name}drive"
    instances.append(FmuInstance(drive, loop.rotor.path or DIST / "FlexibleJointDrive.fmu", loop.rotor.parameters))
    connections += [
        (JointPosition(loop.link_joint), Port(drive, "q1")),
        (JointVelocity(loop.link_joint), Port(drive, "dq1")),
        (Port(drive, "q2"), q2),
        (Port(drive, "dq2"), dq2),
        (Port(controller_name, "tau"), Port(drive, "tau")),
        (Port(drive, "tau_spring"), JointForce(loop.link_joint)),
    ]
    return instances, connections, [Port(controller_name, "tau_cmd")]


def coupling(model: mujoco.MjModel, loops: list[JointLoop], initial: dict | None = None, step: float = 1e-3) -> Coupling:
    """The coupling of `model` with every joint loop; `initial` maps a
    MuJoCo joint to its initial (qpos, qvel)."""
    instances, connections, probes = [], [], []
    for loop in loops:
        i, c, p = joint_loop(loop)
        instances += i
        connections += c
        probes += p
    initial = initial or {}
    return Coupling(model=model, instances=instances, connections=connections, step=step, probes=probes,
                    initial_qpos={j: v[0] for j, v in initial.items()},
                    initial_qvel={j: v[1] for j, v in initial.items()})


def single_link_series(result: CouplingResult, prefix: str = "") -> dict:
    """A joint loop's run under the names study.closed_loop.run uses (time,
    q1, dq1, q2, dq2, xd..d4xd, tau, tau_cmd)."""
    s = result.series
    controller = f"{prefix}controller"
    link, rotor = _joint_names(prefix)
    q2, dq2 = ((f"sensor.{rotor}_angle", f"sensor.{rotor}_velocity") if f"sensor.{rotor}_angle" in s
               else (f"{prefix}drive.q2", f"{prefix}drive.dq2"))
    return {
        "time": s["time"],
        "q1": s[f"{link}.qpos"], "dq1": s[f"{link}.qvel"],
        "q2": s[q2], "dq2": s[dq2],
        **{name: s[f"{prefix}reference.{name}"] for name in REFERENCE},
        "tau": s[f"{controller}.tau"], "tau_cmd": s[f"{controller}.tau_cmd"],
    }


def _joint_names(prefix: str) -> tuple[str, str]:
    index = prefix.rstrip("_").removeprefix("joint")
    return (f"link{index}", f"rotor{index}") if index else ("link", "rotor")


def _check_rotor(rotor: str) -> None:
    if rotor not in ROTORS:
        raise ValueError(f"rotor {rotor!r}: one of {', '.join(ROTORS)}")


def single_link_model(plant: LinkPlant, timestep: float | None = None, integrator: str | None = None,
                      external_rotor: bool = False) -> mujoco.MjModel:
    kwargs = {k: v for k, v in (("timestep", timestep), ("integrator", integrator)) if v is not None}
    return mujoco.MjModel.from_xml_string(single_link_mjcf(plant, external_rotor=external_rotor, **kwargs))


def run_single_link(plant: LinkPlant, case: Case, controller: str, timestep: float | None = None,
                    integrator: str | None = None, rotor: str = "tendon", step: float = 1e-3) -> dict:
    """A paper case with one controller on the MuJoCo link at the
    communication step `step`, in study.closed_loop.run's series names. The
    rotor and spring: MuJoCo's ("tendon") or the drive FMU's ("drive", the
    link rigid in MuJoCo). MuJoCo's timestep defaults to the committed one,
    or to `step` where that is shorter."""
    _check_rotor(rotor)
    x0 = case.x0
    timestep = timestep if timestep is not None else min(TIMESTEP, step)
    model = single_link_model(plant, timestep, integrator, external_rotor=rotor == "drive")
    if rotor == "drive":
        loop_rotor, initial = DriveFmu.of(plant.J, plant.k, plant.d, x0[2], x0[3]), {"link": (x0[0], x0[1])}
    else:
        loop_rotor, initial = MujocoRotor("rotor", "motor"), {"link": (x0[0], x0[1]), "rotor": (x0[2], x0[3])}
    loop = JointLoop("", "link", loop_rotor, controller, plant, case.reference)
    result = coupling(model, [loop], initial=initial, step=step).run(case.stop_time)
    return single_link_series(result)


# ---------------------------------------------------------------------------
# The two-link arm

@dataclass(frozen=True)
class Move:
    """A point-to-point move of one joint (the Reference FMU's shape 2)."""

    start: float
    end: float
    start_time: float = 0.5
    duration: float = 2.0

    def reference(self) -> dict:
        return {"shape": 2, "start": self.start, "end": self.end, "start_time": self.start_time,
                "duration": self.duration}


# The arm's default task: from hanging straight down to q = (0.6, 0.9) rad.
ARM_MOVES = (Move(0.0, 0.6), Move(0.0, 0.9))
ARM_STOP_TIME = 8.0


def arm_loops(arm: ArmParameters, plant: LinkPlant, controller: str, moves=ARM_MOVES,
              controller_parameters: dict | None = None, q_star=None, rotors: str = "tendon") -> list[JointLoop]:
    """Each joint's loop, its controller given the joint's equivalent single
    link at q_star (default: where the moves end); every joint's rotor of the
    kind `rotors` (ROTORS; a drive starts at rest at its move's start)."""
    _check_rotor(rotors)
    models = equivalent_single_links(arm, plant, target(moves) if q_star is None else q_star)
    resolved = arm.resolved(plant)

    def rotor(i: int):
        if rotors == "tendon":
            return MujocoRotor(f"rotor{i}", f"motor{i}")
        return DriveFmu.of(resolved.J, resolved.k, resolved.d, moves[i - 1].start, 0.0)

    return [JointLoop(f"joint{i}_", f"link{i}", rotor(i), controller, models[i - 1], moves[i - 1].reference(),
                      dict(controller_parameters or {}))
            for i in (1, 2)]


def target(moves) -> tuple[float, ...]:
    """The configuration where the moves end."""
    return tuple(move.end for move in moves)


def run_arm(arm: ArmParameters, plant: LinkPlant, controller: str, moves=ARM_MOVES, stop_time: float = ARM_STOP_TIME,
            controller_parameters: dict | None = None, q_star=None,
            rotors: str = "tendon") -> tuple[list[dict], CouplingResult, mujoco.MjModel]:
    """The arm's task under decentralized control, every joint's rotor of the
    kind `rotors` (ROTORS): one series per joint (in study.closed_loop.run's
    names), the raw result, and the model."""
    drives = rotors == "drive"
    model = mujoco.MjModel.from_xml_string(arm_mjcf(arm, plant, external_rotors=frozenset({1, 2} if drives else ())))
    initial = {}
    for i, move in enumerate(moves, start=1):
        initial[f"link{i}"] = (move.start, 0.0)
        if not drives:
            initial[f"rotor{i}"] = (move.start, 0.0)
    loops = arm_loops(arm, plant, controller, moves, controller_parameters, q_star, rotors)
    result = coupling(model, loops, initial).run(stop_time)
    return [single_link_series(result, loop.name) for loop in loops], result, model
