"""The native master (crates/batch-master, the Python module `flexjoint_batch`)
under the interface of `study.closed_loop.ClosedLoop`, which stays the
reference: the same calls in the same order on the same FMU binaries, the
same series bit for bit (fmu-tests/test_native_master.py), at the FMUs' own
speed instead of eight ctypes calls per step.

scripts/setup-python builds and installs the module (scripts/build-batch-master,
maturin). Where it is not installed, `loop_class()` gives the Python master,
so the studies run either way; FLEXJOINT_MASTER=python forces the Python
master, FLEXJOINT_MASTER=native refuses to run without the native one.
"""
from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from functools import lru_cache
from pathlib import Path

import numpy as np
from fmpy.fmi1 import FMICallException

from study.closed_loop import (CONTROLLER_OUTPUTS, DIST, REFERENCE, STATE, ClosedLoop, LoopRun, Scenario,
                               plant_initial_state, run)

try:
    import flexjoint_batch
except ImportError:  # not built here: the Python master runs the studies
    flexjoint_batch = None


def available() -> bool:
    return flexjoint_batch is not None


def loop_class() -> type:
    """The master the studies use: the native one where it is installed,
    unless FLEXJOINT_MASTER=python."""
    choice = os.environ.get("FLEXJOINT_MASTER", "")
    if choice not in ("", "native", "python"):
        raise ValueError(f"FLEXJOINT_MASTER={choice!r}: 'native' or 'python'")
    if choice == "native" and not available():
        raise ImportError("FLEXJOINT_MASTER=native but flexjoint_batch is not installed: run scripts/setup-python")
    return NativeClosedLoop if available() and choice != "python" else ClosedLoop


def _numbers(values: dict) -> list[tuple[str, float]]:
    """(name, value) pairs as the module takes them; bools and integers are
    exact as floats, and the module sets each with its declared type."""
    return [(name, float(value)) for name, value in values.items()]


class NativeClosedLoop:
    """`ClosedLoop` (study/closed_loop.py) run by the native master: the
    FMUs of dist/ loaded and instantiated once, fmi2Reset before every run
    after the first. `run(scenario)` returns the same `LoopRun`; an FMI call
    that fails outside the step loop raises fmpy's FMICallException, as in
    the Python master. Not thread-safe: one per thread."""

    def __init__(self, controller: str, unpack_root: Path | None = None):
        self.controller_fmu = controller
        self._own_root = unpack_root is None
        self._root = Path(tempfile.mkdtemp(prefix="flexjoint-native-")) if self._own_root else unpack_root
        self._outputs = CONTROLLER_OUTPUTS[controller]
        others = [name for name in self._outputs if name != "tau"]
        columns = ["time", *STATE, *REFERENCE, *others, "tau", "tau_ext"]
        self._col = {name: i for i, name in enumerate(columns)}
        paths = [DIST / f"{fmu}.fmu" for fmu in ("Reference", controller, "FlexibleJoint")]
        for path in paths:
            if not path.exists():
                raise FileNotFoundError(f"{path} is missing: run scripts/build-fmus")
        try:
            self._loop = flexjoint_batch.ClosedLoop(*map(str, paths), str(self._root), self._outputs)
        except BaseException:
            self.close()
            raise
        assert self._loop.width == len(columns)
        self._logs: dict[int, np.ndarray] = {}
        # The last run's step loop alone, wall and CPU time (the bench's FMU-only floor).
        self.loop_seconds = self.loop_cpu_seconds = 0.0

    def close(self) -> None:
        self._loop = None  # frees the instances
        if self._own_root:
            shutil.rmtree(self._root, ignore_errors=True)

    def __enter__(self) -> "NativeClosedLoop":
        return self

    def __exit__(self, *exception) -> None:
        self.close()

    def run(self, scenario: Scenario, copy: bool = True) -> LoopRun:
        """The run's series, copies; with copy=False views into the loop's
        log, valid until its next run (for metrics computed at once, as the
        study does: no copy of the series at all)."""
        if scenario.controller != self.controller_fmu:
            raise ValueError(f"this loop runs {self.controller_fmu}, not {scenario.controller}")
        disturbance = scenario.disturbance()
        if scenario.steps not in self._logs:  # one log per run length, reused
            self._logs[scenario.steps] = np.zeros((scenario.steps + 1, len(self._col)))
        log = self._logs[scenario.steps]
        try:
            status, failed_at, rows, self.loop_seconds, self.loop_cpu_seconds = self._loop.run(log,
                _numbers(scenario.reference), _numbers(scenario.controller_parameters),
                _numbers({**plant_initial_state(scenario.x0), **scenario.plant_parameters}),
                scenario.steps, scenario.step,
                None if disturbance is None else np.ascontiguousarray(disturbance, dtype=float).tobytes())
        except flexjoint_batch.CallError as error:
            function, status, _message = error.args
            raise FMICallException(function=function, status=status) from error
        log = log[:rows]
        names = ["time", *STATE, *REFERENCE, *self._outputs, *(["tau_ext"] if disturbance is not None else [])]
        series = {name: log[:, self._col[name]] for name in names}
        if copy:
            series = {name: values.copy() for name, values in series.items()}
        return LoopRun(series, status, None if failed_at is None else failed_at * scenario.step)


@lru_cache(maxsize=None)
def _shared_loop(controller: str) -> NativeClosedLoop:
    loop = NativeClosedLoop(controller)
    atexit.register(loop.close)  # its unpack folder
    return loop


def run_series(scenario: Scenario) -> dict[str, np.ndarray]:
    """`study.closed_loop.run(scenario)`'s series (no connection delay), from
    the native master where it is installed (one loop per controller kept for
    the process), else from `run` itself."""
    if loop_class() is not NativeClosedLoop:
        return run(scenario)
    result = _shared_loop(scenario.controller).run(scenario)
    if not result.completed:
        raise RuntimeError(f"{scenario.controller}: {result.outcome} at t = {result.failed_at} s")
    return result.series
