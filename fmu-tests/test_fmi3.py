"""The FMI 3.0 FMUs (dist/fmi3/<Model>.fmu) in real FMI 3.0 hosts: fmpy's
validation (the standard's XSD and fmpy's checks), fmpy's co-simulation and
Model Exchange, the paper's closed loop through fmpy's FMU3Slave, fmi-sim,
FMU states, and misuse through the raw fmi3 functions, each refused with
the proper status and a message naming the FMI 3.0 function.

The FMI 3.0 FMUs come from the same declarations and the same library as the
FMI 2.0 ones, so every result here is compared with the FMI 2.0 FMU's."""
from __future__ import annotations

import ctypes
import math
import re
import subprocess
import tempfile
from ctypes import POINTER, byref, c_double, c_size_t, c_uint32
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Model, FMU3Slave, fmi3Boolean, fmi3LogMessageCallback
from fmpy.validation import validate_fmu

from conftest import DIST, MODELS, OUTPUTS, built
from study import hosts
from study.cases import CASES, CONTROLLERS, scenario
from study.closed_loop import REFERENCE, STATE, run

FMI3 = DIST / "fmi3"
OK, DISCARD, ERROR = 0, 2, 3


def fmi3_fmu(model: str) -> Path:
    return built(FMI3 / f"{model}.fmu")


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validates_each_fmi3_fmu(model):
    assert validate_fmu(str(fmi3_fmu(model))) == []
    description = read_model_description(str(fmi3_fmu(model)))
    assert description.fmiVersion == "3.0"
    assert description.coSimulation is not None and description.modelExchange is not None
    # The same variables, with the same value references, as the FMI 2.0 FMU,
    # plus the independent variable time.
    fmi2 = read_model_description(str(built(DIST / f"{model}.fmu")))
    names3 = {v.name: v.valueReference for v in description.modelVariables}
    assert names3.pop("time") == len(fmi2.modelVariables)
    assert names3 == {v.name: v.valueReference for v in fmi2.modelVariables}
    assert description.instantiationToken != fmi2.guid


# Start values that make each model's outputs move (the plant leaves rest,
# the controllers see a link angle; the reference's default is a sine).
MOVING = {"FlexibleJoint": {"q1_0": 0.3}, "SynergeticController": {"q1": 0.1}, "SlidingModeController": {"q1": 0.1}}
MOVING["Reference"] = {}
MOVING["FlexibleJointDrive"] = {"q2_0": 0.3}


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("model", MODELS)
def test_fmpy_simulates_each_fmi3_fmu_as_the_fmi2_one(model, fmi_type):
    """fmpy's default simulation (a new user's call) of each FMU in each
    interface gives the FMI 2.0 FMU's results bit for bit: the same model
    behind two APIs."""
    options = dict(fmi_type=fmi_type, stop_time=1.0, output_interval=0.01, start_values=MOVING[model])
    fmi3 = simulate_fmu(str(fmi3_fmu(model)), **options)
    fmi2 = simulate_fmu(str(built(DIST / f"{model}.fmu")), **options)
    assert len(fmi3) == len(fmi2) == 101
    for name in ("time", *OUTPUTS[model]):
        assert np.array_equal(fmi3[name], fmi2[name]), name
    # Something was computed: not a run of zeros (a controller with constant
    # inputs gives a constant torque).
    assert any(np.any(fmi3[name] != 0) for name in OUTPUTS[model]), model


@pytest.mark.parametrize("controller", ["synergetic_paper", "smc"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_papers_closed_loop_with_fmi3_fmus_agrees_with_fmi2(case, controller):
    """Reference -> controller -> plant through fmpy's FMU3Slave, against
    the same master over the FMI 2.0 FMUs: within 1e-12 rad (measured:
    equal bit for bit)."""
    chosen = scenario(CASES[case], CONTROLLERS[controller])
    fmi2 = run(chosen)
    fmi3 = run(chosen, fmi_version=3)
    assert len(fmi3["q1"]) == chosen.steps + 1
    for name in (*STATE, *REFERENCE):
        assert np.max(np.abs(fmi3[name] - fmi2[name])) <= 1e-12, name
    assert np.ptp(fmi3["q1"]) > 0.1, "the loop did not move the link"


@pytest.mark.parametrize("interface", ["co-simulation", "model-exchange"])
@pytest.mark.parametrize("model", MODELS)
def test_fmi_sim_runs_each_fmi3_fmu(model, interface):
    executable = hosts.fmi_sim_executable()
    if executable is None:
        pytest.skip("fmi-sim is not installed: scripts/install-hosts builds it and scripts/test sets FMI_SIM")
    with tempfile.TemporaryDirectory(prefix="flexjoint-fmi3-sim-") as directory:
        output = Path(directory) / "out.csv"
        child = subprocess.run(
            [str(executable), "--model", str(fmi3_fmu(model)), "-o", str(output), interface],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert child.returncode == 0, child.stderr[-2000:]
        table = np.genfromtxt(output, delimiter=",", names=True)
    description = read_model_description(str(fmi3_fmu(model)))
    experiment = description.defaultExperiment
    assert table["time"][0] == 0.0
    assert table["time"][-1] == pytest.approx(float(experiment.stopTime))
    for name in OUTPUTS[model]:
        if name in table.dtype.names:
            assert np.all(np.isfinite(table[name])), name


# ---------------------------------------------------------------------------
# Raw fmi3 calls with a logger that keeps every message


class Fmi3Host:
    """One FMI 3.0 co-simulation (or Model Exchange) instance through fmpy,
    its messages kept in `messages` as (status, category, text)."""

    def __init__(self, model: str, directory: str, model_exchange: bool = False):
        self.description = read_model_description(str(fmi3_fmu(model)))
        self.vr = {v.name: v.valueReference for v in self.description.modelVariables}
        unzipped = extract(str(fmi3_fmu(model)), unzipdir=str(Path(directory) / model))
        kind = FMU3Model if model_exchange else FMU3Slave
        self.fmu = kind(
            guid=self.description.instantiationToken,
            unzipDirectory=unzipped,
            modelIdentifier=model,
            instanceName=model,
        )
        self.messages: list[tuple[int, str, str]] = []

        def keep(environment, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self.fmu.instantiate(logMessage=keep)
        self.dll = self.fmu.dll
        self.instance = self.fmu.component

    def last(self) -> str:
        return self.messages[-1][2] if self.messages else ""

    def get(self, names: list[str]) -> tuple[int, list[float]]:
        vrs = (c_uint32 * len(names))(*[self.vr[n] for n in names])
        out = (c_double * len(names))()
        status = self.dll.fmi3GetFloat64(self.instance, vrs, len(names), out, len(names))
        return status, list(out)

    def set(self, names: list[str], values: list[float]) -> int:
        vrs = (c_uint32 * len(names))(*[self.vr[n] for n in names])
        data = (c_double * len(values))(*values)
        return self.dll.fmi3SetFloat64(self.instance, vrs, len(names), data, len(values))

    def initialize(self, start_time: float = 0.0) -> None:
        assert self.dll.fmi3EnterInitializationMode(self.instance, False, 0.0, start_time, False, 0.0) == OK
        assert self.dll.fmi3ExitInitializationMode(self.instance) == OK

    def do_step(self, t: float, h: float) -> tuple[int, float]:
        flags = [fmi3Boolean() for _ in range(3)]
        last = c_double(-1.0)
        status = self.dll.fmi3DoStep(self.instance, t, h, True, *(byref(f) for f in flags), byref(last))
        return status, last.value

    def free(self) -> None:
        self.dll.fmi3FreeInstance(self.instance)


@pytest.fixture
def plant():
    with tempfile.TemporaryDirectory(prefix="flexjoint-fmi3-") as directory:
        host = Fmi3Host("FlexibleJoint", directory)
        yield host
        host.free()


def test_misuse_is_refused_with_fmi3_error_and_a_message_naming_the_fmi3_function(plant):
    # Wrong call order: a step before initialization.
    status, _ = plant.do_step(0.0, 1e-3)
    assert status == ERROR
    assert plant.last().startswith("fmi3DoStep: not allowed in state instantiated"), plant.last()
    # A value that is not finite, and one out of its range: refused, nothing set.
    assert plant.set(["k"], [math.nan]) == ERROR
    assert "fmi3SetFloat64: k = NaN is invalid" in plant.last(), plant.last()
    assert plant.set(["m"], [-1.0]) == ERROR
    assert "m = -1 is invalid" in plant.last()
    # An unknown value reference.
    vrs = (c_uint32 * 1)(99999)
    out = (c_double * 1)()
    plant.dll.fmi3EnterInitializationMode(plant.instance, False, 0.0, 0.0, False, 0.0)
    assert plant.dll.fmi3GetFloat64(plant.instance, vrs, 1, out, 1) == ERROR
    assert "fmi3GetFloat64: value reference 99999 does not exist" in plant.last(), plant.last()
    # NULL arrays, and a value count that is not the number of references.
    vrs = (c_uint32 * 1)(plant.vr["q1"])
    assert plant.dll.fmi3GetFloat64(plant.instance, None, 1, out, 1) == ERROR
    assert "argument vr is NULL" in plant.last()
    assert plant.dll.fmi3GetFloat64(plant.instance, vrs, 1, None, 1) == ERROR
    assert "argument value is NULL" in plant.last()
    assert plant.dll.fmi3GetFloat64(plant.instance, vrs, 1, out, 2) == ERROR
    assert "nValues = 2 differs from nValueReferences = 1" in plant.last()
    # NULL instance: refused (no logger to tell).
    assert plant.dll.fmi3GetFloat64(None, vrs, 1, out, 1) == ERROR
    assert plant.dll.fmi3ExitInitializationMode(plant.instance) == OK
    # NULL outputs of fmi3DoStep: refused before stepping.
    flags = [fmi3Boolean() for _ in range(3)]
    assert plant.dll.fmi3DoStep(plant.instance, 0.0, 1e-3, True, None, *(byref(f) for f in flags[:2]), None) == ERROR
    assert "fmi3DoStep: argument eventHandlingNeeded is NULL" in plant.last()
    # Every refusal went to the error category, as fmi3Error.
    refusals = [m for m in plant.messages if m[0] == ERROR]
    assert refusals and all(category == "logStatusError" for _, category, _ in refusals)
    # Refused calls changed nothing: the instance still steps from t = 0.
    status, last = plant.do_step(0.0, 1e-3)
    assert (status, last) == (OK, 1e-3)
    status, (time,) = plant.get(["time"])
    assert (status, time) == (OK, 1e-3)


def test_features_not_provided_are_refused_with_their_reason(plant):
    dll, instance = plant.dll, plant.instance
    cases = [
        (lambda: dll.fmi3EnterConfigurationMode(instance), "fmi3EnterConfigurationMode: not provided"),
        (lambda: dll.fmi3GetClock(instance, None, 0, None), "fmi3GetClock: not provided: the FMU has no clocks"),
        (lambda: dll.fmi3GetOutputDerivatives(instance, None, 0, None, None, 0), 'maxOutputDerivativeOrder="0"'),
        (
            lambda: dll.fmi3GetAdjointDerivative(instance, None, 0, None, 0, None, 0, None, 0),
            'providesAdjointDerivatives="false"',
        ),
        (lambda: dll.fmi3EnterStepMode(instance), 'hasEventMode="false"'),
        (lambda: dll.fmi3SetFloat32(instance, (c_uint32 * 1)(0), 1, None, 1), "is not a Float32 variable"),
    ]
    for call, expected in cases:
        before = len(plant.messages)
        assert call() == ERROR
        assert len(plant.messages) == before + 1 and expected in plant.last(), plant.last()
    # A Model Exchange function in a co-simulation instance.
    plant.initialize()
    assert plant.dll.fmi3SetTime(plant.instance, 0.5) == ERROR
    assert "fmi3SetTime: a Model Exchange function" in plant.last(), plant.last()
    # Scheduled Execution: NULL, with the reason logged.
    messages = []
    callback = fmi3LogMessageCallback(lambda env, status, category, message: messages.append(message.decode()))
    scheduled = plant.dll.fmi3InstantiateScheduledExecution
    no_callbacks = [kind() for kind in scheduled.argtypes[7:10]]  # NULL function pointers
    instance = scheduled(b"se", plant.description.instantiationToken.encode(), b"", False, False, None, callback, *no_callbacks)
    assert instance is None
    assert "Scheduled Execution is not provided" in messages[-1]
    # The token of another interface (the FMI 2.0 GUID) is refused.
    fmi2_guid = read_model_description(str(built(DIST / "FlexibleJoint.fmu"))).guid
    co_simulation = plant.dll.fmi3InstantiateCoSimulation
    no_update = co_simulation.argtypes[11]()
    instance = co_simulation(b"cs", fmi2_guid.encode(), b"", False, False, False, False, None, 0, None, callback, no_update)
    assert instance is None
    assert f"instantiation token {fmi2_guid} belongs to no model" in messages[-1]


def test_fmu_state_round_trip_and_foreign_bytes(plant):
    """Get, serialize, deserialize and set an FMU state: the same future; bytes
    of the FMI 2.0 FMU's snapshot format name the GUID, not this token, and
    are refused."""
    plant.set(["tau"], [1.0])
    plant.initialize()
    for n in range(10):
        assert plant.do_step(n * 1e-3, 1e-3)[0] == OK
    state = plant.fmu.getFMUState()
    data = plant.fmu.serializeFMUState(state)
    future = []
    for n in range(10, 20):
        assert plant.do_step(n * 1e-3, 1e-3)[0] == OK
        future.append(plant.get(STATE)[1])
    restored = plant.fmu.deserializeFMUState(data)
    plant.fmu.setFMUState(restored)
    again = []
    for n in range(10, 20):
        assert plant.do_step(n * 1e-3, 1e-3)[0] == OK
        again.append(plant.get(STATE)[1])
    assert again == future
    # Corrupted bytes: refused, logged.
    corrupted = bytearray(data)
    corrupted[len(corrupted) // 2] ^= 0xFF
    buffer = (ctypes.c_uint8 * len(corrupted)).from_buffer(corrupted)
    handle = ctypes.c_void_p()
    assert plant.dll.fmi3DeserializeFMUState(plant.instance, buffer, len(corrupted), byref(handle)) == ERROR
    assert plant.last().startswith("fmi3DeserializeFMUState:"), plant.last()
    plant.fmu.freeFMUState(state)
    plant.fmu.freeFMUState(restored)


def test_a_discarded_step_leaves_the_plant_as_it_was_and_the_host_steps_again(plant, tmp_path):
    """FMI 3.0 (4.2.1): fmi3Discard means the FMU is in the same state as
    before the call and the computation may continue. A step that cannot be
    taken (a torque too large for the state to stay finite; a step of more
    than 10^7 sub-steps) is discarded, the instance keeps its time and
    values, takes new inputs, and steps again, shorter or with the new
    inputs, exactly as a fresh instance would."""
    plant.set(["tau"], [1.0])
    plant.initialize()
    assert plant.do_step(0.0, 1e-3)[0] == OK
    before = plant.get(STATE)[1]
    assert plant.set(["tau"], [1.7e308]) == OK
    status, last = plant.do_step(1e-3, 1e-3)
    assert status == DISCARD, plant.last()
    assert last == 1e-3, "lastSuccessfulTime: the start of the discarded step"
    assert "fmi3DoStep: step from t = 0.001 by 0.001 discarded" in plant.last(), plant.last()
    assert "step again" in plant.last(), plant.last()
    assert plant.get(STATE) == (OK, before)
    # New inputs, the same communication point: the step is taken.
    assert plant.set(["tau"], [1.0]) == OK
    assert plant.do_step(1e-3, 1e-3)[0] == OK
    # A step too long for the sub-step limit, then a shorter one.
    status, last = plant.do_step(2e-3, 1e300)
    assert status == DISCARD and last == 2e-3, plant.last()
    assert "sub-steps" in plant.last(), plant.last()
    assert plant.do_step(2e-3, 1e-3)[0] == OK
    after = plant.get(STATE)[1]

    fresh = Fmi3Host("FlexibleJoint", str(tmp_path))
    try:
        fresh.set(["tau"], [1.0])
        fresh.initialize()
        for n in range(3):
            assert fresh.do_step(n * 1e-3, 1e-3)[0] == OK
        assert fresh.get(STATE) == (OK, after), "the discards left no trace"
    finally:
        fresh.free()


def test_model_exchange_through_the_fmi3_functions():
    """fmpy's FMU3Model: the derivatives at a state equal the FMI 2.0 FMU's,
    and the directional derivative of der(dq1) by q1 is what the FMI 2.0
    function gives."""
    with tempfile.TemporaryDirectory(prefix="flexjoint-fmi3-me-") as directory:
        host = Fmi3Host("FlexibleJoint", directory, model_exchange=True)
        try:
            dll, instance = host.dll, host.instance
            assert dll.fmi3EnterInitializationMode(instance, False, 0.0, 0.0, False, 0.0) == OK
            assert dll.fmi3ExitInitializationMode(instance) == OK
            n = c_size_t()
            assert dll.fmi3GetNumberOfContinuousStates(instance, byref(n)) == OK and n.value == 4
            flags = [fmi3Boolean() for _ in range(5)]
            next_time = c_double()
            assert dll.fmi3UpdateDiscreteStates(instance, *(byref(f) for f in flags), byref(next_time)) == OK
            assert dll.fmi3EnterContinuousTimeMode(instance) == OK
            x = (c_double * 4)(0.3, -0.2, 0.1, 0.4)
            assert dll.fmi3SetContinuousStates(instance, x, 4) == OK
            derivatives = (c_double * 4)()
            assert dll.fmi3GetContinuousStateDerivatives(instance, derivatives, 4) == OK
            assert dll.fmi3GetContinuousStateDerivatives(instance, derivatives, 3) == ERROR
            assert "fmi3GetContinuousStateDerivatives:" in host.last(), host.last()
            unknown = (c_uint32 * 1)(host.vr["der(dq1)"])
            known = (c_uint32 * 1)(host.vr["q1"])
            seed, sensitivity = (c_double * 1)(1.0), (c_double * 1)()
            status = dll.fmi3GetDirectionalDerivative(instance, unknown, 1, known, 1, seed, 1, sensitivity, 1)
            assert status == OK and sensitivity[0] != 0.0
            fmi3_values = list(derivatives), sensitivity[0]
        finally:
            host.free()
    # The same through FMI 2.0 (fmpy's FMU2Model).
    from fmpy.fmi2 import FMU2Model

    with tempfile.TemporaryDirectory(prefix="flexjoint-fmi2-me-") as directory:
        description = read_model_description(str(built(DIST / "FlexibleJoint.fmu")))
        vr = {v.name: v.valueReference for v in description.modelVariables}
        fmu = FMU2Model(
            guid=description.guid,
            unzipDirectory=extract(str(built(DIST / "FlexibleJoint.fmu")), unzipdir=directory),
            modelIdentifier="FlexibleJoint",
            instanceName="plant",
        )
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
        x = (c_double * 4)(0.3, -0.2, 0.1, 0.4)
        fmu.setContinuousStates(x, 4)
        derivatives = (c_double * 4)()
        fmu.getDerivatives(derivatives, 4)
        sensitivity = fmu.getDirectionalDerivative([vr["der(dq1)"]], [vr["q1"]], [1.0])
        fmu.terminate()
        fmu.freeInstance()
    assert fmi3_values == (list(derivatives), sensitivity[0])


# ---------------------------------------------------------------------------
# The C header and the binary against the FMI 3.0 standard's headers

STANDARD_FMI3_HEADERS = Path(__file__).resolve().parent.parent / "crates/fmi-exporter/src/fmi3/headers"


def fmi3_functions() -> list[str]:
    """Every function of the standard, from its fmi3FunctionTypes.h."""
    text = (STANDARD_FMI3_HEADERS / "fmi3FunctionTypes.h").read_text()
    return sorted(set(re.findall(r"\b(fmi3\w+)TYPE\b", text)))


def test_the_shipped_fmi3_headers_are_fmpys_copies_of_the_standards(header):
    import fmpy

    fmpy_headers = Path(fmpy.__file__).resolve().parent / "c-code"
    for name in ("fmi3PlatformTypes.h", "fmi3FunctionTypes.h", "fmi3Functions.h"):
        assert (header.parent / name).read_bytes() == (fmpy_headers / name).read_bytes(), name


def test_the_header_declares_every_fmi3_function_with_the_standards_type(c_compiler, header, tmp_path):
    functions = fmi3_functions()
    assert len(functions) == 75
    declared = set(re.findall(r"\b(fmi3\w+)\s*\(", header.read_text()))
    assert declared == set(functions), (sorted(set(functions) - declared), sorted(declared - set(functions)))
    # With only dist/include/ on the include path: our header beside the
    # standard's fmi3Functions.h (a differing declaration is a conflicting-types
    # error), and each function's address as the standard's pointer type.
    lines = ['#include "fmi3Functions.h"', '#include "flexjoint_fmu.h"']
    lines += [f"{name}TYPE *const check_{name} = &{name};" for name in functions]
    source = tmp_path / "check.c"
    source.write_text("\n".join(lines) + "\n")
    command = [c_compiler, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic-errors", "-c", str(source)]
    command += ["-o", str(tmp_path / "check.o"), f"-I{header.parent}"]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    # Negative control: a header with one FMI 3.0 signature altered does not compile.
    text = header.read_text()
    original = "fmi3Boolean *earlyReturn"
    assert original in text
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "flexjoint_fmu.h").write_text(text.replace(original, "int *earlyReturn", 1))
    for name in ("fmi3PlatformTypes.h", "fmi3FunctionTypes.h", "fmi3Functions.h", "fmi2TypesPlatform.h", "fmi2FunctionTypes.h"):
        (broken / name).write_bytes((header.parent / name).read_bytes())
    command[-1] = f"-I{broken}"
    assert subprocess.run(command, capture_output=True, text=True).returncode != 0


@pytest.mark.parametrize("model", MODELS)
def test_each_fmi3_binary_exports_exactly_the_fmi3_functions(model):
    with tempfile.TemporaryDirectory(prefix="flexjoint-fmi3-nm-") as directory:
        unzipped = Path(extract(str(fmi3_fmu(model)), unzipdir=directory))
        library = unzipped / "binaries" / "x86_64-linux" / f"{model}.so"
        listing = subprocess.run(["nm", "-D", "--defined-only", str(library)], capture_output=True, text=True, check=True)
        loaded = ctypes.CDLL(str(library))
        loaded.fmi3GetVersion.restype = ctypes.c_char_p
        assert loaded.fmi3GetVersion() == b"3.0"  # fmi3Version in fmi3Functions.h
    symbols = {fields[-1]: fields[-2] for fields in (line.split() for line in listing.stdout.splitlines()) if len(fields) >= 2}
    fmi3 = {name for name in symbols if name.startswith("fmi3")}
    assert fmi3 == set(fmi3_functions())
    assert all(symbols[name] == "T" for name in fmi3)
