"""The one helper layer of the tests that drive the built FMUs through fmpy:
pytest fixtures, and the plain functions and classes behind them, which
child processes and `python test_fmu_state.py` import as `conftest` too.

Everything here works on the real `.fmu` files in `dist/` (built by
`scripts/build-fmus`); nothing is mocked. Value references are always looked
up by variable name in the FMU's own modelDescription.xml.

Logging: the FMUs call the host's logger as a C variadic function with the
format "%s" and the message as its argument. ctypes cannot receive variadic
arguments, so fmpy ships a native proxy (`fmpy.logging.addLoggerProxy`) that
formats the message and forwards it to a Python callback. That proxy keeps the
Python callback in a single static variable shared by all instances, so every
instance here uses the same Python callback, `_route_log_message`, and tells
the instances apart by the `componentEnvironment` pointer it gave each one.
"""

from __future__ import annotations

import atexit
import itertools
import os
import re
import shutil
import sys
import tempfile
from ctypes import byref
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, NamedTuple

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
    fmi2Error,
)
from fmpy.logging import addLoggerProxy

REPO_ROOT = Path(__file__).resolve().parent.parent
if str(REPO_ROOT) not in sys.path:  # the tests import `study`, a package at the repository root
    sys.path.insert(0, str(REPO_ROOT))
# dist/, or the folder FLEXJOINT_DIST names (relative to the repository), as
# study.closed_loop reads it: scripts/coverage --all runs these tests on
# dist/coverage, the FMUs packaged with the coverage-instrumented library.
DIST = REPO_ROOT / os.environ.get("FLEXJOINT_DIST", "dist")
HEADER = DIST / "include" / "flexjoint_fmu.h"
PLANT_FMU = DIST / "FlexibleJoint.fmu"
BUILD_HINT = "run scripts/build-fmus --all-platforms (scripts/test does)"
# The standard's headers as shipped with fmpy (fmi2Functions.h and friends).
FMI_C_HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"

# The models the project builds (dist/<model>.fmu), and the outputs the tests
# compare for each, in this order.
MODELS = ("FlexibleJoint", "SynergeticController", "SlidingModeController", "Reference", "FlexibleJointDrive")
OUTPUTS = {
    "FlexibleJoint": ("q1", "dq1", "q2", "dq2"),
    "SynergeticController": ("tau", "tau_cmd", "psi3", "psi2", "s1"),
    "SlidingModeController": ("tau", "tau_cmd", "sigma"),
    "Reference": ("xd", "dxd", "d2xd", "d3xd", "d4xd"),
    "FlexibleJointDrive": ("q2", "dq2", "tau_spring"),
}

STATUS_NAMES = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"]


def status_name(status: int) -> str:
    return STATUS_NAMES[status] if 0 <= status < len(STATUS_NAMES) else f"status {status}"


def fmu_file(model: str) -> Path:
    return DIST / f"{model}.fmu"


def dist_fmu_paths() -> list[Path]:
    return sorted(DIST.glob("*.fmu"))


def built(path: Path) -> Path:
    """`path`, which the build writes; fails (not skips) when it is missing."""
    if not path.is_file():
        pytest.fail(f"{path} does not exist: {BUILD_HINT}", pytrace=False)
    return path


# ---------------------------------------------------------------------------
# Measured figures: printed when they are measured (visible with -s) and
# collected for a table at the end of every run.


@dataclass
class Figure:
    name: str
    value: float
    limit: float | None
    unit: str


class Figures:
    def __init__(self) -> None:
        self.rows: list[Figure] = []

    def record(self, name: str, value: float, limit: float | None = None, unit: str = "") -> float:
        self.rows.append(Figure(name, float(value), limit, unit))
        bound = "" if limit is None else f"  (limit {limit:.1e})"
        print(f"{name}: {value:.3e} {unit}{bound}")
        return value


_FIGURES = Figures()


@pytest.fixture(scope="session")
def figures() -> Figures:
    return _FIGURES


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if not _FIGURES.rows:
        return
    terminalreporter.write_sep("=", "measured figures")
    width = max(len(f.name) for f in _FIGURES.rows)
    for f in _FIGURES.rows:
        limit = "" if f.limit is None else f"  limit {f.limit:.1e}"
        verdict = "" if f.limit is None else ("  ok" if f.value < f.limit else "  EXCEEDED")
        terminalreporter.write_line(f"{f.name:<{width}}  {f.value:11.3e} {f.unit:<5}{limit}{verdict}")


# ---------------------------------------------------------------------------
# Locating and extracting the FMUs


@pytest.fixture(scope="session")
def dist_fmus() -> list[Path]:
    """Every FMU in dist/; fails (not skips) when there is none."""
    paths = dist_fmu_paths()
    if not paths:
        pytest.fail(f"no .fmu in {DIST}: {BUILD_HINT}", pytrace=False)
    return paths


def pytest_generate_tests(metafunc):
    # Tests taking `fmu_path` run once per FMU found in dist/ (FMUs another
    # engineer adds are covered automatically).
    if "fmu_path" in metafunc.fixturenames:
        paths = dist_fmu_paths()
        metafunc.parametrize("fmu_path", paths or [None], ids=[p.stem for p in paths] or ["no-fmu"], indirect=True)


@pytest.fixture
def fmu_path(request) -> Path:
    if request.param is None:
        pytest.fail(f"no .fmu in {DIST}: {BUILD_HINT}", pytrace=False)
    return request.param


@dataclass
class ExtractedFMU:
    path: Path
    directory: Path
    model_description: object  # fmpy.model_description.ModelDescription

    @property
    def model_identifier(self) -> str:
        return self.model_description.coSimulation.modelIdentifier

    @property
    def guid(self) -> str:
        return self.model_description.guid

    @property
    def value_references(self) -> dict[str, int]:
        return {v.name: v.valueReference for v in self.model_description.modelVariables}

    def variable(self, name: str):
        for v in self.model_description.modelVariables:
            if v.name == name:
                return v
        raise KeyError(f"{self.path.name} has no variable {name!r}")


_EXTRACTED: dict[Path, ExtractedFMU] = {}
_EXTRACT_ROOT: Path | None = None


def _extract_root() -> Path:
    """This process's folder of extracted FMUs: made on first use, removed at exit."""
    global _EXTRACT_ROOT
    if _EXTRACT_ROOT is None:
        _EXTRACT_ROOT = Path(tempfile.mkdtemp(prefix="fmu-tests-"))
        atexit.register(shutil.rmtree, _EXTRACT_ROOT, ignore_errors=True)
    return _EXTRACT_ROOT


def extracted(fmu: str | Path) -> ExtractedFMU:
    """A model name ("FlexibleJoint": dist/FlexibleJoint.fmu) or the path of
    an .fmu, extracted once per process, with its model description; fails
    (not skips) when the file was not built."""
    path = Path(fmu) if isinstance(fmu, Path) or str(fmu).endswith(".fmu") else fmu_file(fmu)
    path = built(path.resolve())
    if path not in _EXTRACTED:
        directory = Path(tempfile.mkdtemp(prefix=f"{path.stem}-", dir=_extract_root()))
        fmpy.extract(str(path), unzipdir=str(directory))
        _EXTRACTED[path] = ExtractedFMU(path, directory, read_model_description(str(path)))
    return _EXTRACTED[path]


@pytest.fixture(scope="session")
def extract_fmu() -> Callable[[str | Path], ExtractedFMU]:
    """`extracted`: an FMU (path or model name) extracted once, with its model description."""
    return extracted


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def plant_path() -> Path:
    """dist/FlexibleJoint.fmu; fails (not skips) when it was not built."""
    return built(PLANT_FMU)


@pytest.fixture(scope="session")
def plant(extract_fmu, plant_path) -> ExtractedFMU:
    """The FlexibleJoint plant FMU, extracted."""
    return extract_fmu(plant_path)


# ---------------------------------------------------------------------------
# The logger


class LogRecord(NamedTuple):
    status: int
    category: str
    message: str
    instance_name: str


class Records(list):
    """Log records, with the assertion the tests make on them."""

    def expect(self, *fragments: str, status: int | None = None, category: str | None = None) -> LogRecord:
        """One record contains every fragment (and has the status/category)."""
        for r in self:
            if all(f in r.message for f in fragments) and status in (None, r.status) and category in (None, r.category):
                return r
        shown = "\n  ".join(f"[{status_name(r.status)} {r.category}] {r.message}" for r in self) or "(nothing logged)"
        wanted = f"{fragments!r}" + (f", status {status_name(status)}" if status is not None else "") + (
            f", category {category}" if category is not None else ""
        )
        raise AssertionError(f"no log message with {wanted}; got:\n  {shown}")


def names_as_word(message: str, name: str) -> bool:
    """The message names `name` as a word (K, not the K in "OK")."""
    return re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", message) is not None


def _text(raw: bytes | None) -> str:
    # surrogateescape keeps any byte, so "arrived intact" can be checked exactly.
    return "" if raw is None else raw.decode("utf-8", errors="surrogateescape")


_LOG_SINKS: dict[int, list[LogRecord]] = {}
# Messages whose environment is none of ours, e.g. from fmpy.simulate_fmu,
# whose default callbacks share the native proxy and hence this callback.
UNROUTED_LOG: list[LogRecord] = []
_environment_ids = itertools.count(1)


def _route_log_message(environment, instance_name, status, category, message):
    # Must never raise: an exception inside a ctypes callback is only printed.
    try:
        record = LogRecord(status, _text(category), _text(message), _text(instance_name))
        _LOG_SINKS.get(environment or 0, UNROUTED_LOG).append(record)
    except Exception as exception:  # pragma: no cover - diagnostic only
        print(f"logger callback failed: {exception!r}")


# One thunk for the whole session: the native proxy keeps a raw pointer to it.
_LOGGER_THUNK = fmi2CallbackLoggerTYPE(_route_log_message)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(fmpy.free)


def recording_callbacks(memory_callbacks: bool = True) -> tuple[fmi2CallbackFunctions, list[LogRecord]]:
    """Callbacks whose logger appends (status, category, message, name) to the
    returned list; the environment pointer routes messages to that list.
    Without `memory_callbacks`, allocateMemory and freeMemory are NULL."""
    environment = next(_environment_ids)
    log: list[LogRecord] = []
    _LOG_SINKS[environment] = log
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _LOGGER_THUNK
    if memory_callbacks:
        callbacks.allocateMemory = _ALLOCATE
        callbacks.freeMemory = _FREE
    callbacks.componentEnvironment = environment
    addLoggerProxy(byref(callbacks))  # replaces .logger by the formatting proxy
    return callbacks, log


# ---------------------------------------------------------------------------
# One FMU2Slave with its own log, addressed by variable names


class HostedSlave:
    """An fmpy FMU2Slave on an extracted FMU (or a model name or .fmu path,
    see `extracted`), with a recording logger, the host's communication time,
    and setters/getters by variable name."""

    def __init__(
        self,
        fmu: ExtractedFMU | str | Path,
        instance_name: str | None = None,
        guid: str | None = None,
        *,
        memory_callbacks: bool = True,
    ):
        fmu = fmu if isinstance(fmu, ExtractedFMU) else extracted(fmu)
        self.extracted = fmu
        self.vr = fmu.value_references
        self.callbacks, self.log = recording_callbacks(memory_callbacks)
        self.fmu = FMU2Slave(
            guid=fmu.guid if guid is None else guid,
            unzipDirectory=str(fmu.directory),
            modelIdentifier=fmu.model_identifier,
            instanceName=instance_name,
        )
        self.time = 0.0
        self.freed = False

    @property
    def model(self) -> str:
        return self.extracted.model_identifier

    # -- life cycle --------------------------------------------------------
    def instantiate(self, logging_on: bool = False) -> "HostedSlave":
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        return self

    def initialize(self, start_time: float = 0.0, tolerance: float | None = None, **values: float) -> "HostedSlave":
        """setupExperiment (with `tolerance` if given), initialization mode with `values` set, exit."""
        self.fmu.setupExperiment(tolerance=tolerance, startTime=start_time)
        self.time = start_time
        self.fmu.enterInitializationMode()
        if values:
            self.set(**values)
        self.fmu.exitInitializationMode()
        return self

    def step(self, h: float) -> None:
        """doStep from the host's time; the time advances only on success."""
        self.fmu.doStep(self.time, h)
        self.time += h

    def free(self) -> None:
        if self.freed:
            return
        self.freed = True
        if self.fmu.component is not None:
            self.fmu.freeInstance()  # also unloads the library (refcounted)
        else:
            self.fmu.freeLibrary()

    # -- values by name ------------------------------------------------------
    def refs(self, names) -> list[int]:
        missing = [n for n in names if n not in self.vr]
        if missing:
            raise KeyError(f"{self.extracted.path.name} declares no variable {missing}")
        return [self.vr[n] for n in names]

    def set(self, **values: float) -> None:
        self.fmu.setReal(self.refs(values), [float(v) for v in values.values()])

    def get(self, *names: str) -> list[float]:
        return self.fmu.getReal(self.refs(names))

    def get1(self, name: str) -> float:
        return self.get(name)[0]

    # -- the log -------------------------------------------------------------
    def clear_log(self) -> None:
        self.log.clear()

    def messages(self, category: str | None = None, status: int | None = None) -> Records:
        return Records(
            r
            for r in self.log
            if (category is None or r.category == category) and (status is None or r.status == status)
        )

    def refused(self, call: Callable, *args, status: int = fmi2Error) -> Records:
        """Runs call(*args), which must raise FMICallException with `status`;
        returns the log records emitted during the call."""
        start = len(self.log)
        with pytest.raises(FMICallException) as info:
            call(*args)
        assert info.value.status == status, (
            f"{info.value.function} returned {status_name(info.value.status)}, expected {status_name(status)}"
        )
        return Records(self.log[start:])


@pytest.fixture
def make_slave() -> Callable[..., HostedSlave]:
    """Factory of HostedSlave objects (not yet instantiated), freed at the end of the test."""
    created: list[HostedSlave] = []

    def make(fmu: ExtractedFMU | str | Path, instance_name: str | None = None, guid: str | None = None, *,
             memory_callbacks: bool = True) -> HostedSlave:
        slave = HostedSlave(fmu, instance_name=instance_name, guid=guid, memory_callbacks=memory_callbacks)
        created.append(slave)
        return slave

    yield make
    for slave in reversed(created):
        slave.free()


@pytest.fixture(scope="session")
def header() -> Path:
    """dist/include/flexjoint_fmu.h, the cbindgen header of the exported API."""
    return built(HEADER)


@pytest.fixture(scope="session")
def standard_headers() -> Path:
    """fmpy's copy of the standard's fmi2Functions.h and the headers it includes."""
    for name in ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
        assert (FMI_C_HEADERS / name).is_file(), f"fmpy ships no {name} in {FMI_C_HEADERS}"
    return FMI_C_HEADERS


@pytest.fixture(scope="session")
def c_compiler() -> str:
    for name in ("cc", "gcc", "clang"):
        found = shutil.which(name)
        if found:
            return found
    pytest.fail("no C compiler (cc, gcc or clang) on PATH: scripts/install-system-packages installs gcc",
                pytrace=False)
