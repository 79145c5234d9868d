"""A small fmpy host for the hardening tests (test_fmu_state.py,
test_host_edge_cases.py): the built .fmu files in dist/, one FMU2Slave per
instance, values by variable name, and a logger that records every message.

The logger. FMI's logger is a C variadic function; the FMUs always call it
with the format "%s" and the message as the one variadic argument. ctypes
cannot declare a variadic callback, but on x86_64 System V (and AArch64
Linux) a variadic pointer argument travels exactly like a sixth named one,
so a callback declared with six arguments receives the message directly.
Each instance gets its own callback (fmpy's logger proxy keeps one Python
callback for the whole process, which tests that also use it would share).
"""

from __future__ import annotations

import atexit
import platform
import tempfile
from ctypes import CFUNCTYPE, c_char_p, c_int, c_void_p, cast
from pathlib import Path
from typing import NamedTuple

import fmpy
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException  # fmpy.fmi2 raises the FMI 1 class
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

REPO_ROOT = Path(__file__).resolve().parent.parent
DIST = REPO_ROOT / "dist"
BUILD_HINT = "run scripts/build-fmus"
MODELS = ("FlexibleJoint", "SynergeticController", "SlidingModeController", "Reference")
STATUS_NAMES = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"]
HUGE_TORQUE = 1.7e308  # makes the plant's step non-finite: fmi2Discard

assert platform.machine() in ("x86_64", "AMD64", "aarch64"), "the six-argument logger needs x86_64 or AArch64 Linux"


class Record(NamedTuple):
    status: int
    category: str
    message: str
    instance_name: str


def _text(raw: bytes | None) -> str:
    return "" if raw is None else raw.decode("utf-8", errors="surrogateescape")


_LoggerWithMessage = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p, c_char_p)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(fmpy.free)


def recording_callbacks(log: list[Record], allocate: bool = True, free: bool = True):
    """Callbacks whose logger appends to `log`; returns (callbacks, keep),
    where `keep` must stay alive as long as the instance."""

    def on_message(environment, instance_name, status, category, format_, message):
        try:  # never raise inside a ctypes callback
            text = _text(message) if _text(format_) == "%s" else f"<format {format_!r} was not %s>"
            log.append(Record(status, _text(category), text, _text(instance_name)))
        except Exception as exception:  # pragma: no cover - diagnostic only
            print(f"logger callback failed: {exception!r}")

    thunk = _LoggerWithMessage(on_message)
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = cast(thunk, fmi2CallbackLoggerTYPE)
    if allocate:
        callbacks.allocateMemory = _ALLOCATE
    if free:
        callbacks.freeMemory = _FREE
    callbacks.componentEnvironment = None
    return callbacks, thunk


class Extracted(NamedTuple):
    path: Path
    directory: Path
    model_description: object

    @property
    def guid(self) -> str:
        return self.model_description.guid

    @property
    def model_identifier(self) -> str:
        return self.model_description.coSimulation.modelIdentifier

    @property
    def vr(self) -> dict[str, int]:
        return {v.name: v.valueReference for v in self.model_description.modelVariables}


_EXTRACTED: dict[str, Extracted] = {}
_TEMP = tempfile.TemporaryDirectory(prefix="fmu-host-")
atexit.register(_TEMP.cleanup)


def extracted(model: str) -> Extracted:
    """dist/<model>.fmu, extracted once per process; fails when not built."""
    if model not in _EXTRACTED:
        path = DIST / f"{model}.fmu"
        if not path.is_file():
            pytest.fail(f"{path} does not exist: {BUILD_HINT}", pytrace=False)
        directory = Path(_TEMP.name) / model
        fmpy.extract(str(path), unzipdir=str(directory))
        _EXTRACTED[model] = Extracted(path, directory, read_model_description(str(path)))
    return _EXTRACTED[model]


class Slave:
    """One instance of a built FMU with its own log; values by name."""

    def __init__(self, model: str, instance_name: str = "instance", allocate: bool = True, free: bool = True):
        self.fmu_files = extracted(model)
        self.model = model
        self.vr = self.fmu_files.vr
        self.log: list[Record] = []
        self.callbacks, self._thunk = recording_callbacks(self.log, allocate, free)
        self.fmu = FMU2Slave(
            guid=self.fmu_files.guid,
            unzipDirectory=str(self.fmu_files.directory),
            modelIdentifier=self.fmu_files.model_identifier,
            instanceName=instance_name,
        )
        self.time = 0.0
        self.freed = False

    def instantiate(self, logging_on: bool = False) -> "Slave":
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        return self

    def initialize(self, start_time: float = 0.0, **values: float) -> "Slave":
        self.fmu.setupExperiment(startTime=start_time)
        self.time = start_time
        self.fmu.enterInitializationMode()
        if values:
            self.set(**values)
        self.fmu.exitInitializationMode()
        return self

    def refs(self, names) -> list[int]:
        return [self.vr[n] for n in names]

    def set(self, **values: float) -> None:
        self.fmu.setReal(self.refs(values), [float(v) for v in values.values()])

    def get(self, *names: str) -> list[float]:
        return self.fmu.getReal(self.refs(names))

    def step(self, h: float) -> None:
        self.fmu.doStep(self.time, h)
        self.time += h

    def errors(self, start: int = 0) -> list[Record]:
        return [r for r in self.log[start:] if r.category == "logStatusError"]

    def free(self) -> None:
        if not self.freed:
            self.freed = True
            if self.fmu.component is not None:
                self.fmu.freeInstance()  # also unloads the library (refcounted)
            else:
                self.fmu.freeLibrary()


@pytest.fixture
def make_slave():
    """Factory of instantiated Slaves, freed at the end of the test."""
    created: list[Slave] = []

    def make(model: str, instance_name: str = "instance", **kwargs) -> Slave:
        slave = Slave(model, instance_name, **kwargs).instantiate()
        created.append(slave)
        return slave

    yield make
    for slave in reversed(created):
        slave.free()


def refused(call, *args, status: int = 3):
    """call(*args) must fail with `status` (fmi2Error by default)."""
    with pytest.raises(FMICallException) as info:
        call(*args)
    assert info.value.status == status, (
        f"{info.value.function} returned {STATUS_NAMES[info.value.status]}, expected {STATUS_NAMES[status]}"
    )
