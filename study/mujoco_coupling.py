"""Co-simulating FMI 2.0 co-simulation FMUs with a MuJoCo model.

A `Coupling` is a MuJoCo model, a few FMU instances and connections between
them. A connection's source is a MuJoCo quantity read at each communication
point (`JointPosition`, `JointVelocity`, `SensorValue`) or an FMU output
(`Port`); its sink is a MuJoCo input held over the step (`ActuatorControl`:
data.ctrl, `JointForce`: data.qfrc_applied) or an FMU input (`Port`):

    coupling = Coupling(
        model=mujoco.MjModel.from_xml_path("models/mujoco/flexible_joint_link.xml"),
        instances=[FmuInstance("reference", "dist/Reference.fmu", {"shape": 0}),
                   FmuInstance("controller", "dist/SynergeticController.fmu")],
        connections=[(JointPosition("link"), Port("controller", "q1")),
                     (JointVelocity("link"), Port("controller", "dq1")),
                     (SensorValue("rotor_angle"), Port("controller", "q2")), ...,
                     (Port("reference", "xd"), Port("controller", "xd")), ...,
                     (Port("controller", "tau"), ActuatorControl("motor"))],
        step=1e-3)
    result = coupling.run(stop_time=10.0)   # result.series["link.qpos"], ...

Every name, unit and value is checked when the coupling is made, before
anything runs; every problem found is refused together in one
`MappingError` whose message names each: a MuJoCo joint, actuator or
sensor the model does not have (or one the coupling cannot give a unit:
only 1-dof hinge and slide joints, unit-gain motors, and jointpos, jointvel,
actuatorfrc, jointactuatorfrc sensors), an FMU variable the FMU does not
have or of the wrong causality, units that differ between a connection's
ends (MuJoCo's are SI: rad, rad/s, N.m for hinges; m, m/s, N for slides),
two connections into one sink, a parameter or initial state that is not a
finite number, a parameter outside the range its FMU declares, a step that is not a whole number of MuJoCo time steps, and
an algebraic loop. A value that becomes non-finite during the run stops it
with `NonFiniteValue` naming the connection and the time; so does a MuJoCo
step after which MuJoCo found its state non-finite or huge (its warnings
mjWARN_BADQPOS, BADQVEL, BADQACC: by default it then resets the state to
the model's initial one and carries on, which would hide the failure),
naming the joint.

The master, at each communication point t: reads every source and sets
every sink in the order of the connections' dependencies (an FMU output
after the FMU inputs it depends on, from the FMU's ModelStructure), records
every connection's value, then advances MuJoCo by step / timestep of its
steps (ctrl and qfrc_applied held) and every FMU by one doStep from t.
"""
from __future__ import annotations

import math
import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar, Union

import mujoco
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


class MappingError(ValueError):
    """A coupling refused before it runs; the message names every problem."""


class NonFiniteValue(RuntimeError):
    """A value that is NaN or infinite reached a connection during the run."""


# ---------------------------------------------------------------------------
# The ends of a connection


@dataclass(frozen=True)
class _MujocoEnd:
    """A MuJoCo quantity, by the name of its joint, sensor or actuator."""

    name: str
    _label: ClassVar[str] = "{}"

    @property
    def label(self) -> str:
        """The quantity's name in a run's series (e.g. "link.qpos")."""
        return self._label.format(self.name)


class JointPosition(_MujocoEnd):
    """Source: data.qpos of a 1-dof MuJoCo joint (hinge [rad] or slide [m])."""

    _label = "{}.qpos"


class JointVelocity(_MujocoEnd):
    """Source: data.qvel of a 1-dof MuJoCo joint ([rad/s] or [m/s])."""

    _label = "{}.qvel"


class SensorValue(_MujocoEnd):
    """Source: data.sensordata of a 1-dimensional MuJoCo sensor (computed by
    mj_forward at the communication point)."""

    _label = "sensor.{}"


class ActuatorControl(_MujocoEnd):
    """Sink: data.ctrl of a MuJoCo motor whose force is ctrl (gain 1, gear
    1, no bias) on a 1-dof joint ([N.m] on a hinge, [N] on a slide)."""

    _label = "{}.ctrl"


class JointForce(_MujocoEnd):
    """Sink: data.qfrc_applied of a 1-dof MuJoCo joint: a generalized force
    ([N.m] or [N]) held over the step (the way a drive FMU's tau_spring
    reaches a link joint)."""

    _label = "{}.qfrc_applied"


@dataclass(frozen=True)
class Port:
    """Source (an output) or sink (an input) of an FMU instance."""

    instance: str
    variable: str

    @property
    def label(self) -> str:
        return f"{self.instance}.{self.variable}"


Source = Union[JointPosition, JointVelocity, SensorValue, Port]
Sink = Union[ActuatorControl, JointForce, Port]


@dataclass
class FmuInstance:
    """An FMI 2.0 co-simulation FMU (`path`) instantiated as `name`, with
    parameters and start values set before initialization."""

    name: str
    path: Path | str
    parameters: dict = field(default_factory=dict)


@dataclass
class CouplingResult:
    """Each connection's value at every communication point (keyed by the
    source's label, e.g. "link.qpos", "controller.tau"), the time, and
    MuJoCo's qpos at every communication point (for pictures)."""

    series: dict[str, np.ndarray]
    qpos: np.ndarray


# ---------------------------------------------------------------------------
# Units of MuJoCo's quantities

_JOINT_UNITS = {  # joint type -> (position, velocity, generalized force)
    int(mujoco.mjtJoint.mjJNT_HINGE): ("rad", "rad/s", "N.m"),
    int(mujoco.mjtJoint.mjJNT_SLIDE): ("m", "m/s", "N"),
}
_SENSOR_QUANTITY = {  # sensor type -> index into _JOINT_UNITS' tuples
    int(mujoco.mjtSensor.mjSENS_JOINTPOS): 0,
    int(mujoco.mjtSensor.mjSENS_JOINTVEL): 1,
    int(mujoco.mjtSensor.mjSENS_ACTUATORFRC): 2,
    int(mujoco.mjtSensor.mjSENS_JOINTACTFRC): 2,
}


def _finite(value) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def _within(value, low, high) -> bool:
    return (low is None or float(value) >= float(low)) and (high is None or float(value) <= float(high))


class _Model:
    """The MuJoCo side: names to indices and units, with problems collected."""

    def __init__(self, model: mujoco.MjModel, problems: list[str]):
        self.model, self.problems = model, problems

    def _id(self, kind: mujoco.mjtObj, name: str, what: str) -> int | None:
        index = mujoco.mj_name2id(self.model, kind, name)
        if index < 0:
            self.problems.append(f"the MuJoCo model has no {what} named '{name}'")
            return None
        return index

    def joint(self, name: str) -> int | None:
        """The joint's index if it is a hinge or a slide, else None (noted)."""
        index = self._id(mujoco.mjtObj.mjOBJ_JOINT, name, "joint")
        if index is not None and int(self.model.jnt_type[index]) not in _JOINT_UNITS:
            self.problems.append(f"MuJoCo joint '{name}' is not a hinge or slide joint (1 degree of freedom)")
            return None
        return index

    def joint_unit(self, index: int, quantity: int) -> str:
        return _JOINT_UNITS[int(self.model.jnt_type[index])][quantity]

    def source(self, source: Source):
        """(reader, unit) of a MuJoCo source, or None (noted)."""
        if isinstance(source, (JointPosition, JointVelocity)):
            index = self.joint(source.name)
            if index is None:
                return None
            if isinstance(source, JointPosition):
                address = self.model.jnt_qposadr[index]
                return (lambda data: data.qpos[address]), self.joint_unit(index, 0)
            address = self.model.jnt_dofadr[index]
            return (lambda data: data.qvel[address]), self.joint_unit(index, 1)
        index = self._id(mujoco.mjtObj.mjOBJ_SENSOR, source.name, "sensor")
        if index is None:
            return None
        kind, dim = int(self.model.sensor_type[index]), int(self.model.sensor_dim[index])
        if dim != 1 or kind not in _SENSOR_QUANTITY:
            self.problems.append(
                f"MuJoCo sensor '{source.name}' ({mujoco.mjtSensor(kind).name}, dimension {dim}): the coupling "
                "knows the units of 1-dimensional jointpos, jointvel, actuatorfrc and jointactuatorfrc sensors only")
            return None
        joint = self._sensor_joint(index)
        if joint is None:
            self.problems.append(f"MuJoCo sensor '{source.name}' is not on a hinge or slide joint")
            return None
        address = self.model.sensor_adr[index]
        return (lambda data: data.sensordata[address]), self.joint_unit(joint, _SENSOR_QUANTITY[kind])

    def _sensor_joint(self, sensor: int) -> int | None:
        objid = self.model.sensor_objid[sensor]
        if self.model.sensor_type[sensor] == int(mujoco.mjtSensor.mjSENS_ACTUATORFRC):
            return self._actuator_joint(objid)
        return objid if int(self.model.jnt_type[objid]) in _JOINT_UNITS else None

    def _actuator_joint(self, actuator: int) -> int | None:
        if self.model.actuator_trntype[actuator] != int(mujoco.mjtTrn.mjTRN_JOINT):
            return None
        joint = self.model.actuator_trnid[actuator, 0]
        return joint if int(self.model.jnt_type[joint]) in _JOINT_UNITS else None

    def sink(self, sink: Sink):
        """(writer, unit) of a MuJoCo sink, or None (noted)."""
        if isinstance(sink, JointForce):
            index = self.joint(sink.name)
            if index is None:
                return None
            address = self.model.jnt_dofadr[index]

            def write_force(data, value):
                data.qfrc_applied[address] = value

            return write_force, self.joint_unit(index, 2)
        index = self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, sink.name, "actuator")
        if index is None:
            return None
        joint = self._actuator_joint(index)
        m = self.model
        plain_motor = (m.actuator_gaintype[index] == int(mujoco.mjtGain.mjGAIN_FIXED)
                       and m.actuator_biastype[index] == int(mujoco.mjtBias.mjBIAS_NONE)
                       and m.actuator_dyntype[index] == int(mujoco.mjtDyn.mjDYN_NONE))
        scale = m.actuator_gainprm[index, 0] * m.actuator_gear[index, 0]
        if joint is None or not plain_motor or scale != 1.0:
            self.problems.append(
                f"MuJoCo actuator '{sink.name}': its ctrl is a force in a known unit only for a motor on a hinge "
                f"or slide joint with gain x gear = 1 (this one: {scale:g}); map the torque to such a motor or to a "
                "JointForce")
            return None

        def write_ctrl(data, value):
            data.ctrl[index] = value

        return write_ctrl, self.joint_unit(joint, 2)


# ---------------------------------------------------------------------------
# The FMU side


class _Fmu:
    """One FMU instance: its variables by name, units, and which inputs each
    output depends on (ModelStructure)."""

    def __init__(self, spec: FmuInstance, problems: list[str]):
        self.spec, self.name, self.slave = spec, spec.name, None
        path = Path(spec.path)
        if not path.is_file():
            problems.append(f"FMU instance '{spec.name}': no file {path}")
            self.variables = None
            return
        self.description = read_model_description(str(path))
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.output_dependencies = self._dependencies(path)
        for name, value in spec.parameters.items():
            variable = self.variables.get(name)
            if variable is None:
                problems.append(f"FMU instance '{spec.name}' ({path.name}) has no variable '{name}' to set")
            elif variable.causality not in ("parameter", "input") or variable.variability == "constant":
                problems.append(f"'{spec.name}.{name}' is a {variable.causality} {variable.variability} variable: "
                                "it cannot be set")
            elif variable.type == "Real" and not _finite(value):
                problems.append(f"'{spec.name}.{name}' = {value!r} is not a finite number")
            elif variable.type in ("Real", "Integer") and not _within(value, variable.min, variable.max):
                bounds = " and ".join(f"{side} {bound}" for side, bound in ((">=", variable.min), ("<=", variable.max))
                                      if bound is not None)
                problems.append(f"'{spec.name}.{name}' = {value!r} is outside its declared range ({bounds})")

    def _dependencies(self, path: Path) -> dict[str, list[str] | None]:
        """Output name -> the input names it depends on directly (None: all
        of them, as FMI 2.0 reads a missing `dependencies` attribute)."""
        with zipfile.ZipFile(path) as archive:
            root = ET.fromstring(archive.read("modelDescription.xml"))
        ordered = list(self.description.modelVariables)
        result = {}
        for unknown in root.iterfind("ModelStructure/Outputs/Unknown"):
            output = ordered[int(unknown.get("index")) - 1]
            listed = unknown.get("dependencies")
            result[output.name] = None if listed is None else [
                ordered[int(i) - 1].name for i in listed.split() if ordered[int(i) - 1].causality == "input"]
        return result

    def port(self, port: Port, causality: str, problems: list[str]) -> str | None | bool:
        """The unit of `port` ("" if it declares none), or False (noted)."""
        if self.variables is None:
            return False
        variable = self.variables.get(port.variable)
        if variable is None:
            problems.append(f"FMU instance '{self.name}' ({Path(self.spec.path).name}) has no variable "
                            f"'{port.variable}'")
            return False
        if variable.causality != causality or variable.type != "Real":
            problems.append(f"'{port.label}' is a {variable.causality} of type {variable.type}: a connection "
                            f"needs a Real {causality} there")
            return False
        unit = variable.unit or (variable.declaredType.unit if variable.declaredType is not None else None)
        return unit or ""

    def depends_on(self, output: str) -> list[str]:
        listed = self.output_dependencies.get(output)
        if listed is None:
            return [v.name for v in self.description.modelVariables if v.causality == "input"]
        return listed

    def instantiate(self, unpack_root: Path) -> None:
        directory = extract(str(self.spec.path), unzipdir=str(unpack_root / self.name))
        self.slave = FMU2Slave(guid=self.description.guid, unzipDirectory=directory,
                               modelIdentifier=self.description.coSimulation.modelIdentifier,
                               instanceName=self.name)
        self.slave.instantiate()
        self.slave.setupExperiment(startTime=0.0)
        for name, value in self.spec.parameters.items():
            variable = self.variables[name]
            vr = [variable.valueReference]
            if variable.type == "Real":
                self.slave.setReal(vr, [float(value)])
            elif variable.type == "Integer" or variable.type == "Enumeration":
                self.slave.setInteger(vr, [int(value)])
            elif variable.type == "Boolean":
                self.slave.setBoolean(vr, [bool(value)])
            else:
                self.slave.setString(vr, [str(value)])
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference


# ---------------------------------------------------------------------------
# The coupling


class _Level:
    """The connections whose sources are read at the same stage of a
    communication point; columns are the connections' indices + 1 in the
    log's row (column 0 is the time)."""

    def __init__(self, links: list, indices: list[int]):
        self.labels = {index + 1: links[index][0].label for index in indices}
        self.fmu_reads, self.fmu_writes = {}, {}  # fmu -> ([value references], [columns])
        self.mj_reads, self.mj_writes = [], []  # (reader or writer, column)
        for index in indices:
            _, _, reader, writer = links[index]
            column = index + 1
            if isinstance(reader, tuple):
                vrs, columns = self.fmu_reads.setdefault(reader[0], ([], []))
                vrs.append(reader[1])
                columns.append(column)
            else:
                self.mj_reads.append((reader, column))
            if isinstance(writer, tuple):
                vrs, columns = self.fmu_writes.setdefault(writer[0], ([], []))
                vrs.append(writer[1])
                columns.append(column)
            elif writer is not None:
                self.mj_writes.append((writer, column))

    def exchange(self, data, row: np.ndarray, t: float) -> None:
        for fmu, (vrs, columns) in self.fmu_reads.items():
            row[columns] = fmu.slave.getReal(vrs)
        for reader, column in self.mj_reads:
            row[column] = reader(data)
        values = row[list(self.labels)]
        if not np.all(np.isfinite(values)):
            bad = [label for column, label in self.labels.items() if not math.isfinite(row[column])]
            raise NonFiniteValue(f"{', '.join(repr(b) for b in bad)}: not finite ({values.tolist()}) at t = {t:g} s")
        for fmu, (vrs, columns) in self.fmu_writes.items():
            fmu.slave.setReal(vrs, row[columns].tolist())
        for writer, column in self.mj_writes:
            writer(data, row[column])


# MuJoCo's warnings for a state it found non-finite or huge (it resets the
# state then, unless the model disables autoreset).
_BAD_STATE = {int(w): w.name for w in (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
                                        mujoco.mjtWarning.mjWARN_BADQACC)}


def _check_mujoco_state(model: mujoco.MjModel, data: mujoco.MjData, t: float, step: float) -> None:
    """Raises NonFiniteValue if MuJoCo reported a bad state in the step from t."""
    for warning, name in _BAD_STATE.items():
        if data.warning[warning].number:
            dof = int(data.warning[warning].lastinfo)
            joint = model.joint(int(model.dof_jntid[dof])).name if 0 <= dof < model.nv else f"DOF {dof}"
            raise NonFiniteValue(f"MuJoCo joint '{joint}': its state became non-finite or huge ({name}) in the "
                                 f"step from t = {t:g} s to {t + step:g} s (MuJoCo resets a state it finds so, unless the model "
                                 "disables autoreset)")


@dataclass
class Coupling:
    """A MuJoCo model and FMU instances co-simulated with a fixed
    communication step (see the module's docstring). `initial_qpos` and
    `initial_qvel` set MuJoCo joints' initial state by joint name."""

    model: mujoco.MjModel
    instances: list[FmuInstance]
    connections: list[tuple[Source, Sink]]
    step: float = 1e-3
    initial_qpos: dict[str, float] = field(default_factory=dict)
    initial_qvel: dict[str, float] = field(default_factory=dict)
    # Sources recorded without a sink (e.g. a controller's tau_cmd).
    probes: list[Source] = field(default_factory=list)

    def __post_init__(self):
        problems: list[str] = []
        mj = _Model(self.model, problems)
        names = [spec.name for spec in self.instances]
        for name in {n for n in names if names.count(n) > 1}:
            problems.append(f"two FMU instances are named '{name}'")
        self._fmus = {spec.name: _Fmu(spec, problems) for spec in self.instances}
        self._links = []  # (source, sink or None, reader, writer or None)
        sinks_seen = set()
        for source, sink in self.connections:
            read = self._end(source, mj, problems, "output")
            write = self._end(sink, mj, problems, "input")
            if sink in sinks_seen:
                problems.append(f"two connections into '{sink.label}'")
            sinks_seen.add(sink)
            if read is None or write is None:
                continue
            (reader, source_unit), (writer, sink_unit) = read, write
            if source_unit != sink_unit:
                problems.append(f"units do not match: '{source.label}' [{source_unit or 'no unit'}] -> "
                                f"'{sink.label}' [{sink_unit or 'no unit'}]")
            self._links.append((source, sink, reader, writer))
        for probe in self.probes:
            read = self._end(probe, mj, problems, "output")
            if read is not None:
                self._links.append((probe, None, read[0], None))
        for label, values, quantity in (("initial_qpos", self.initial_qpos, 0), ("initial_qvel", self.initial_qvel, 1)):
            for joint, value in values.items():
                if mj.joint(joint) is not None and not _finite(value):
                    problems.append(f"{label}['{joint}'] = {value!r} is not a finite number")
        if not (_finite(self.step) and self.step > 0):
            problems.append(f"the communication step {self.step!r} is not a positive number")
        else:
            substeps = self.step / self.model.opt.timestep
            if abs(substeps - round(substeps)) > 1e-9 * substeps or round(substeps) < 1:
                problems.append(f"the communication step {self.step:g} s is not a whole number of MuJoCo's "
                                f"timestep {self.model.opt.timestep:g} s")
            self.substeps = max(1, round(substeps))
        if not problems:
            self._order(problems)
        if problems:
            raise MappingError("coupling refused:\n  - " + "\n  - ".join(problems))

    def _end(self, end, mj: _Model, problems: list[str], causality: str):
        """(reader or writer, unit) of one end of a connection, or None."""
        if isinstance(end, Port):
            fmu = self._fmus.get(end.instance)
            if fmu is None:
                problems.append(f"'{end.label}': there is no FMU instance named '{end.instance}'")
                return None
            unit = fmu.port(end, causality, problems)
            if unit is False:
                return None
            return (fmu, fmu.vr(end.variable)), unit  # read or written in batches, per FMU
        if causality == "output" and isinstance(end, (JointPosition, JointVelocity, SensorValue)):
            return mj.source(end)
        if causality == "input" and isinstance(end, (ActuatorControl, JointForce)):
            return mj.sink(end)
        problems.append(f"'{end!r}' cannot be a connection's {'source' if causality == 'output' else 'sink'}")
        return None

    def _order(self, problems: list[str]) -> None:
        """Sorts the connections so that each FMU output is read after every
        connected input it depends on is set (Kahn's algorithm)."""
        into = {sink: index for index, (_, sink, _, _) in enumerate(self._links) if sink is not None}
        needs = []
        for source, _, _, _ in self._links:
            if isinstance(source, Port):
                inputs = self._fmus[source.instance].depends_on(source.variable)
                needs.append({into[Port(source.instance, name)] for name in inputs if Port(source.instance, name) in into})
            else:
                needs.append(set())
        levels, done = [], set()
        while len(done) < len(self._links):
            ready = [i for i in range(len(self._links)) if i not in done and needs[i] <= done]
            if not ready:
                loop = [self._links[i][0].label for i in range(len(self._links)) if i not in done]
                problems.append(f"algebraic loop: {', '.join(loop)} depend on each other within a step")
                return
            levels.append(ready)
            done |= set(ready)
        # Each level's sources can all be read once the levels before it are
        # written: one getReal and one setReal per FMU and level.
        self._levels = [_Level(self._links, level) for level in levels]
        self._uses_sensors = any(isinstance(source, SensorValue) for source, _, _, _ in self._links)

    def run(self, stop_time: float) -> CouplingResult:
        """Co-simulates from 0 to stop_time; see the module's docstring."""
        steps = int(round(stop_time / self.step))
        data = mujoco.MjData(self.model)
        for joint, value in self.initial_qpos.items():
            data.qpos[self.model.jnt_qposadr[mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, joint)]] = value
        for joint, value in self.initial_qvel.items():
            data.qvel[self.model.jnt_dofadr[mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, joint)]] = value
        unpack_root = Path(tempfile.mkdtemp(prefix="mujoco-coupling-"))
        fmus = list(self._fmus.values())
        log = np.empty((steps + 1, 1 + len(self._links)))
        qpos = np.empty((steps + 1, self.model.nq))
        try:
            for fmu in fmus:
                fmu.instantiate(unpack_root)
            mujoco.mj_forward(self.model, data)
            for n in range(steps + 1):
                t = n * self.step
                if n > 0 and self._uses_sensors:
                    mujoco.mj_forward(self.model, data)  # sensors at the state reached
                log[n, 0] = t
                row = log[n]
                for level in self._levels:
                    level.exchange(data, row, t)
                qpos[n] = data.qpos
                if n == steps:
                    break
                mujoco.mj_step(self.model, data, nstep=self.substeps)
                _check_mujoco_state(self.model, data, t, self.step)
                for fmu in fmus:
                    fmu.slave.doStep(currentCommunicationPoint=t, communicationStepSize=self.step)
            for fmu in fmus:
                fmu.slave.terminate()
        finally:
            for fmu in fmus:
                if fmu.slave is not None:
                    fmu.slave.freeInstance()
            shutil.rmtree(unpack_root, ignore_errors=True)
        series = {"time": log[:, 0]}
        for column, (source, _, _, _) in enumerate(self._links, start=1):
            series.setdefault(source.label, log[:, column])
        return CouplingResult(series=series, qpos=qpos)
