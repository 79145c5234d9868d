"""The native master (crates/batch-master, module flexjoint_batch, through
study/native_master.py) against the Python master it mirrors
(study.closed_loop.ClosedLoop, and `run` through fmpy's API):

- the same series bit for bit on the paper's cases and on random
  parameter sets (plant mismatch, controller gains and limits, disturbance,
  sample period), one loop reused across runs (fmi2Reset);
- a failing run (a diverging plant's discard or error, a refused value, an
  unknown name) is reported the same way by both, as a run of the study;
- an FMU whose binary is missing, of another platform (the win64 DLL, the
  aarch64 .so of an --all-platforms build) or garbage is refused with a
  message that says so.
"""
from __future__ import annotations

import math
import zipfile
from pathlib import Path

import flexjoint_batch  # built by scripts/setup-python; a missing module is a failure here
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from study.cases import CASES, CONTROLLERS, scenario
from study.closed_loop import CONTROLLER_OUTPUTS, DIST, ClosedLoop, run
from study.native_master import NativeClosedLoop, run_series
from study.robustness import runner
from study.robustness.design import DISTURBANCES, MISMATCHED, RunSpec, Task

RANDOM_RUNS_PER_CONTROLLER = 6


def assert_same_run(expected, got, what: str) -> None:
    assert (got.status, got.failed_at) == (expected.status, expected.failed_at), what
    assert list(got.series) == list(expected.series), what
    rows = len(expected.series["time"])
    assert all(len(v) == rows for v in got.series.values()), what
    # A failed run's last row is the point whose call failed: its values
    # after that call are whatever the master's buffer held, so only the
    # rows before it are compared.
    compared = rows if expected.completed else rows - 1
    for name, values in expected.series.items():
        assert np.array_equal(got.series[name][:compared], values[:compared]), f"{what}: {name}"


def random_scenarios(key: str, rng: np.random.Generator, n: int):
    """Random runs of controller `key`: either case, the plant off its model
    by up to +-30 %, a disturbance, Ts of 0 or 1-10 ms, and random controller
    gains and torque limit within their valid ranges."""
    for i in range(n):
        spec = RunSpec(f"random/{i}", "lhs", key, str(rng.choice(list(CASES))), str(rng.choice(list(DISTURBANCES))),
                       float(rng.choice([0.0, rng.uniform(1e-3, 1e-2)])), i,
                       tuple(float(v) for v in rng.uniform(-0.3, 0.3, len(MISMATCHED))))
        s = runner.scenario_of(spec)
        s.controller_parameters["tau_max"] = float(rng.uniform(5.0, 15.0))
        if CONTROLLERS[key].fmu == "SlidingModeController":
            s.controller_parameters.update(Gamma=float(rng.uniform(20.0, 80.0)), Phi=float(rng.uniform(0.3, 3.0)))
        else:
            s.controller_parameters.update(K=float(rng.uniform(-8.0, -1.0)), T1=float(rng.uniform(0.05, 0.5)))
        yield spec.run_id, s


def test_both_masters_give_the_same_series_bit_for_bit():
    rng = np.random.default_rng(24)
    compared = 0
    for key, controller in CONTROLLERS.items():
        with ClosedLoop(controller.fmu) as python, NativeClosedLoop(controller.fmu) as native:
            cases = [(f"paper {name}", scenario(case, controller)) for name, case in CASES.items()]
            for what, s in [*cases, *random_scenarios(key, rng, RANDOM_RUNS_PER_CONTROLLER)]:
                expected = python.run(s)
                assert expected.completed, (what, expected.outcome)
                assert_same_run(expected, native.run(s), f"{key} {what}")
                compared += 1
    print(f"native = Python master bit for bit in {compared} runs")


def test_the_main_jobs_runs_equal_fmpys_api_bit_for_bit():
    """The main job's path (run_series, native here) against `run` through
    fmpy's FMU2Slave API, on the paper's cases."""
    for key, controller in CONTROLLERS.items():
        for name, case in CASES.items():
            expected, got = run(scenario(case, controller)), run_series(scenario(case, controller))
            assert list(got) == list(expected)
            for column in expected:
                assert np.array_equal(got[column], expected[column]), (key, name, column)


def test_a_failing_run_is_reported_the_same_way_by_both(monkeypatch):
    """A stiffness a million times the model's (the plant's step or the
    controller's law refuses the diverging state), a zero inertia (refused by
    fmi2SetReal before initialization), an unknown parameter: directly, and
    as rows of a study task, with runs after them unharmed."""
    fmu = CONTROLLERS["synergetic_paper"].fmu
    nominal = RunSpec("ok", "lhs", "synergetic_paper", "regulation", "none", 0.0, -1, (0.0,) * len(MISMATCHED))
    diverging = RunSpec("diverging", "lhs", "synergetic_paper", "regulation", "step", 0.0, 0, (1e6, 0, 0, 0, 0))
    refused = RunSpec("refused", "lhs", "synergetic_paper", "regulation", "none", 0.0, 1, (0, -1.0, 0, 0, 0))
    with ClosedLoop(fmu) as python, NativeClosedLoop(fmu) as native:
        expected, got = python.run(runner.scenario_of(diverging)), native.run(runner.scenario_of(diverging))
        assert not expected.completed and expected.outcome in ("fmi2Error", "fmi2Discard")
        assert_same_run(expected, got, "diverging")
        for loop in (python, native):
            with pytest.raises(FMICallException) as raised:
                loop.run(runner.scenario_of(refused))
            s = runner.scenario_of(nominal)
            s.controller_parameters["no_such_gain"] = 1.0
            with pytest.raises(KeyError) as unknown:
                loop.run(s)
            if loop is python:
                refusal, unknown_name = str(raised.value), str(unknown.value)
        assert (str(raised.value), str(unknown.value)) == (refusal, unknown_name)
        assert_same_run(python.run(runner.scenario_of(nominal)), native.run(runner.scenario_of(nominal)), "after")

    task = Task("failing", "synergetic_paper", "regulation", (nominal, diverging, nominal, refused, nominal))
    tables = {}
    for master in ("python", "native"):
        monkeypatch.setenv("FLEXJOINT_MASTER", master)
        runner.discard_loop(fmu)
        columns = runner.run_task(task)
        assert set(columns["master"]) == {master}
        tables[master] = {k: v for k, v in columns.items() if k not in ("wall_s", "cpu_s", "worker", "master")}
    runner.discard_loop(fmu)
    python_rows, native_rows = tables["python"], tables["native"]
    assert python_rows["outcome"][3].startswith("exception: FMICallException")
    assert python_rows.keys() == native_rows.keys()
    for name in python_rows:
        for a, b in zip(python_rows[name], native_rows[name]):
            assert a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b)), (name, a, b)


# ---------------------------------------------------------------------------
# Refused libraries


def fmu_with_binary(tmp_path: Path, binary: bytes | None) -> Path:
    """dist/Reference.fmu with its linux64 binary replaced by `binary`
    (None: removed)."""
    source, target = DIST / "Reference.fmu", tmp_path / "Reference.fmu"
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(target, "w") as zout:
        for item in zin.infolist():
            if item.filename == "binaries/linux64/Reference.so":
                if binary is not None:
                    zout.writestr(item, binary)
            else:
                zout.writestr(item, zin.read(item))
    return target


def refusal(tmp_path: Path, reference: Path) -> str:
    with pytest.raises(flexjoint_batch.LoadError) as raised:
        flexjoint_batch.ClosedLoop(str(reference), str(DIST / "SynergeticController.fmu"),
                                   str(DIST / "FlexibleJoint.fmu"), str(tmp_path / "unpacked"),
                                   CONTROLLER_OUTPUTS["SynergeticController"])
    return str(raised.value)


def member(archive: Path, name: str) -> bytes:
    with zipfile.ZipFile(archive) as z:
        return z.read(name)


def test_a_missing_or_garbage_binary_is_refused_with_a_clear_message(tmp_path):
    message = refusal(tmp_path, fmu_with_binary(tmp_path, None))
    assert "has no binary for x86-64 Linux" in message and "binaries/linux64/Reference.so is missing" in message
    message = refusal(tmp_path, fmu_with_binary(tmp_path, b"this is not a library\n" * 8))
    assert "binaries/linux64/Reference.so is not a shared library (no ELF, PE or Mach-O header)" in message
    message = refusal(tmp_path, tmp_path / "nowhere.fmu")
    assert "cannot open" in message and "nowhere.fmu" in message
    (tmp_path / "plain.fmu").write_text("not a zip")
    assert "is not an FMU (a zip archive)" in refusal(tmp_path, tmp_path / "plain.fmu")


def test_a_binary_of_another_platform_is_refused_with_a_clear_message(tmp_path):
    """The other platforms' binaries of an --all-platforms build (scripts/test
    builds them) in the linux64 slot."""
    windows = "binaries/win64/Reference.dll"
    aarch64 = DIST / "aarch64" / "Reference.fmu"  # aarch64 .so in linux64/
    if windows not in zipfile.ZipFile(DIST / "Reference.fmu").namelist() or not aarch64.exists():
        pytest.skip("dist/ was built for this platform only: scripts/build-fmus --all-platforms")
    message = refusal(tmp_path, fmu_with_binary(tmp_path, member(DIST / "Reference.fmu", windows)))
    assert "is a Windows (PE/COFF) binary, not a shared library for x86-64 Linux" in message, message
    message = refusal(tmp_path, aarch64)
    assert "is an ELF binary for AArch64 (e_machine 183), not a shared library for x86-64 Linux" in message, message
