"""One run of the design and one task of runs, as a Dask worker executes them.

A worker process keeps one master per controller FMU (per thread) for all
its tasks: the native one (`study.native_master.NativeClosedLoop`) where it
is installed, else the Python `study.closed_loop.ClosedLoop`, the reference
(each row names its master). The FMUs are extracted and instantiated once,
and every run after the first starts with fmi2Reset (the runs of a task
differ in parameters, and the plant's initial state is set before
initialization, so a reset, not a restored FMU state, starts each run; the
reset and the initialization cost about 0.05 ms). A run that fails
(fmi2Discard from a diverging plant, a refused parameter, any exception) is
a row with its outcome, never an exception out of the task.
"""
from __future__ import annotations

import atexit
import math
import os
import pickle
import socket
import threading
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from study.cases import CASES, CONTROLLERS, scenario
from study.closed_loop import ClosedLoop, Scenario, start_value
from study.native_master import NativeClosedLoop, loop_class
from study.metrics import BAND, largest_error_after, peak_abs, saturated_time, settling_time, total_variation
from study.robustness.design import DISTURBANCES, MISMATCHED, RunSpec, Task

STATE_BOUND = 100.0
"""A run is stable if it completes and every state stays below this in
magnitude [rad, rad/s]; a plant the controller lets run away passes it."""

METRICS = ("settled", "settling_time_s", "steady_error_rad", "peak_abs_tau_Nm", "saturated_time_s",
           "torque_total_variation_Nm", "stable", "max_abs_state")
"""The metrics of a run (the table's columns besides the run's description)."""


@lru_cache(maxsize=None)
def model_values(controller_fmu: str) -> dict[str, float]:
    """The controller's model of the plant (its parameters' start values)."""
    return {name: start_value(controller_fmu, name) for name in MISMATCHED}


@lru_cache(maxsize=None)
def torque_limit(controller_fmu: str) -> float:
    return start_value(controller_fmu, "tau_max")


def plant_parameters(spec: RunSpec) -> dict[str, float]:
    """The plant's k, I, J, m, l: the controller's model times (1 + delta)."""
    model = model_values(CONTROLLERS[spec.controller].fmu)
    return {name: model[name] * (1.0 + delta) for name, delta in zip(MISMATCHED, spec.mismatch)}


def scenario_of(spec: RunSpec) -> Scenario:
    """The co-simulation of a run: the paper's case and controller (study/cases.py)."""
    run = scenario(CASES[spec.case], CONTROLLERS[spec.controller], Ts=spec.Ts)
    run.plant_parameters = plant_parameters(spec)
    run.tau_ext = DISTURBANCES[spec.disturbance]
    return run


def metrics_of(series: dict, tau_max: float) -> dict:
    """The metrics of a completed run, from study/metrics.py: with e = q1 - xd,
    settling into the band (None: never), steady error = max |e| over the
    last half of the run (the last 10 s of the 20 s tracking case, as in
    the main job), peak |tau|, time at the limit, torque total variation,
    the largest |state|."""
    time_, error, tau = series["time"], series["q1"] - series["xd"], series["tau"]
    settle = settling_time(time_, error, BAND)
    largest_state = max(peak_abs(series[name]) for name in ("q1", "dq1", "q2", "dq2"))
    return {
        "settled": settle is not None,
        "settling_time_s": math.nan if settle is None else settle,
        "steady_error_rad": largest_error_after(time_, error, None, window=(time_[-1] - time_[0]) / 2),
        "peak_abs_tau_Nm": peak_abs(tau),
        "saturated_time_s": saturated_time(time_, series["tau_cmd"], tau_max),
        "torque_total_variation_Nm": total_variation(tau),
        "stable": bool(np.isfinite(largest_state) and largest_state <= STATE_BOUND),
        "max_abs_state": largest_state,
    }


FAILED = {"settled": False, "settling_time_s": math.nan, "steady_error_rad": math.nan, "peak_abs_tau_Nm": math.nan,
          "saturated_time_s": math.nan, "torque_total_variation_Nm": math.nan, "stable": False,
          "max_abs_state": math.nan}


_local = threading.local()
_every_loop: list[ClosedLoop | NativeClosedLoop] = []  # to free the instances and remove their folders at exit
_every_loop_lock = threading.Lock()


def _close_every_loop() -> None:
    with _every_loop_lock:
        for loop in _every_loop:
            try:
                loop.close()
            except Exception:
                pass
        _every_loop.clear()


atexit.register(_close_every_loop)


def _unpack_root(controller_fmu: str) -> Path | None:
    """In a Dask worker, a folder in the worker's local directory, which Dask
    removes even after the worker was killed; elsewhere None (a temporary
    folder that ClosedLoop removes when closed)."""
    try:
        from distributed import get_worker

        directory = Path(get_worker().local_directory)
    except (ImportError, ValueError):  # not in a worker
        return None
    root = directory / f"flexjoint-{controller_fmu}-{threading.get_ident()}"
    root.mkdir(parents=True, exist_ok=True)
    return root


def loop_for(controller_fmu: str) -> ClosedLoop | NativeClosedLoop:
    """This thread's master (`loop_class()`) of the controller, made on first use and kept
    for every later run and task of the thread (one extraction and one
    instantiation per worker thread and controller)."""
    loops = getattr(_local, "loops", None)
    if loops is None:
        loops = _local.loops = {}
    if controller_fmu not in loops:
        loops[controller_fmu] = loop_class()(controller_fmu, _unpack_root(controller_fmu))
        with _every_loop_lock:
            _every_loop.append(loops[controller_fmu])
    return loops[controller_fmu]


def discard_loop(controller_fmu: str) -> None:
    """Drops this thread's master (after an exception left it in doubt)."""
    loop = getattr(_local, "loops", {}).pop(controller_fmu, None)
    if loop is not None:
        with _every_loop_lock:
            if loop in _every_loop:
                _every_loop.remove(loop)
        try:
            loop.close()
        except Exception:
            pass


def run_one(spec: RunSpec) -> dict:
    """One run: its description, its outcome and its metrics."""
    fmu = CONTROLLERS[spec.controller].fmu
    row = {
        "run_id": spec.run_id, "design": spec.design, "controller": spec.controller, "case": spec.case,
        "disturbance": spec.disturbance, "Ts_s": spec.Ts, "sample": spec.sample,
        **{f"delta_{name}": delta for name, delta in zip(MISMATCHED, spec.mismatch)},
    }
    started, started_cpu = time.perf_counter(), time.thread_time()
    row["master"] = "none"
    try:
        loop = loop_for(fmu)
        row["master"] = "native" if isinstance(loop, NativeClosedLoop) else "python"
        result = loop.run(scenario_of(spec), copy=False)  # the metrics only: no copy of the series
        if result.completed:
            row.update(outcome="completed", failed_at_s=math.nan, **metrics_of(result.series, torque_limit(fmu)))
        else:
            row.update(outcome=result.outcome, failed_at_s=result.failed_at, **FAILED)
    except Exception as exception:  # a recorded outcome, not a crash of the task
        discard_loop(fmu)
        row.update(outcome=f"exception: {type(exception).__name__}: {exception}"[:300], failed_at_s=math.nan, **FAILED)
    row["wall_s"] = time.perf_counter() - started
    row["cpu_s"] = time.thread_time() - started_cpu  # the core's time it took, whatever else runs on the machine
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


def run_task(task: Task) -> dict[str, list]:
    """Every run of the task, as columns (what pyarrow.Table.from_pydict takes)."""
    rows = [run_one(spec) for spec in task.runs]
    return {name: [row[name] for row in rows] for name in rows[0]}


class _Call:
    """`function(*args)`, made when unpickled (pickle's __reduce__)."""

    def __init__(self, function, *args):
        self.function, self.args = function, args

    def __reduce__(self):
        return self.function, self.args


def remote_task(task: Task) -> bytes:
    """The task as a Dask cluster is given it: `client.submit(pickle.loads,
    remote_task(task))` makes the worker run `run_task(task)`. Dask's
    scheduler unpickles every task it receives, function and arguments, and
    importing their modules there would need this checkout on the scheduler's
    path too; wrapped so, it sees only the standard library's pickle.loads and
    bytes, so a `dask scheduler` started anywhere, the ordinary way, serves
    the study (only the workers import `study`)."""
    return pickle.dumps(_Call(run_task, task))
