"""The robustness study (study/robustness, issue 14) on the built FMUs:

- the sampling is reproducible from a seed, and is a Latin hypercube;
- the reusable master `study.closed_loop.ClosedLoop` gives `run`'s series bit
  for bit, across fmi2Reset, with mismatch, disturbance and sampling;
- the nominal sample gives the main job's metrics exactly;
- failing runs (a diverging plant's discard, a refused parameter) are rows;
- a small study on a LocalCluster gives the table of the same samples run
  serially, and a rerun runs only what is missing;
- with a real `dask scheduler` and two `dask worker`s started on 127.0.0.1 as
  docs/RESULTS.md says (the scheduler outside the checkout, without it on its
  path), one worker killed in the middle, the study finishes with every run
  exactly once.

Bounded: about 300 runs of 10 s in all (a minute or two on 2 cores); every process
started here is stopped here.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from conftest import REPO_ROOT
from study.cases import CASES, CONTROLLERS, scenario
from study.closed_loop import ClosedLoop, run
from study.main_job import case_metrics
from study.output import read_csv, write_csv
from study.robustness import __main__ as robustness
from study.robustness.design import (MISMATCHED, SIZES, SPREAD, RunSpec, Size, Task, build_design, design_digest,
                                     lhs_deviations, sobol_deviations)
from study.robustness.runner import plant_parameters, run_one, run_task, scenario_of
from study.robustness.store import read_all

# A study of 78 runs of the regulation case: 1 Monte Carlo sample and the
# nominal point per configuration, Sobol' base 2.
TINY = ["--lhs-samples", "1", "--sobol-base", "2", "--runs-per-task", "6", "--cases", "regulation", "--no-report"]
TINY_RUNS = 78


def tiny_design(runs_per_task: int = 6):
    return build_design(Size(1, 2, runs_per_task), cases=["regulation"])


def table_of(folder: Path):
    """The study's table in the design's order, without the columns that
    differ from run to run (each run's wall time, the worker's name)."""
    return read_all(folder, tiny_design()).to_pandas().drop(columns=["wall_s", "cpu_s", "worker"])


# ---------------------------------------------------------------------------
# The design


def test_the_sampling_is_reproducible_from_a_seed():
    for size in SIZES.values():
        assert design_digest(build_design(size, seed=7)) == design_digest(build_design(size, seed=7))
    assert design_digest(build_design(SIZES["small"], seed=7)) != design_digest(build_design(SIZES["small"], seed=8))
    np.testing.assert_array_equal(lhs_deviations(50, 3), lhs_deviations(50, 3))
    np.testing.assert_array_equal(sobol_deviations(8, 3), sobol_deviations(8, 3))
    # A Latin hypercube: in each parameter, one sample in each of the n strata.
    n = 50
    samples = lhs_deviations(n, 3)
    assert samples.shape == (n, len(MISMATCHED))
    assert np.all(np.abs(samples) <= SPREAD)
    strata = np.floor((samples + SPREAD) / (2 * SPREAD) * n).astype(int)
    for column in strata.T:
        assert sorted(column) == list(range(n))
    assert sobol_deviations(8, 3).shape == (8 * (len(MISMATCHED) + 2), len(MISMATCHED))


def test_the_full_design_has_at_least_20000_runs_each_once():
    tasks = build_design(SIZES["full"])
    ids = [r.run_id for t in tasks for r in t.runs]
    assert len(ids) >= 20_000
    assert len(ids) == len(set(ids))
    assert len({t.task_id for t in tasks}) == len(tasks)
    small = sum(len(t.runs) for t in build_design(SIZES["small"]))
    assert 100 <= small <= 500, small


# ---------------------------------------------------------------------------
# The master


def test_the_reusable_master_gives_runs_series_bit_for_bit():
    """Every controller, both cases, Ts = 0 and 5 ms, mismatched plant, each
    disturbance; one ClosedLoop per controller reused across all (fmi2Reset)."""
    spec_mismatch = (0.2, -0.25, 0.1, 0.3, -0.15)
    compared = 0
    for key, controller in CONTROLLERS.items():
        with ClosedLoop(controller.fmu) as loop:
            for case in CASES:
                for ts, disturbance in ((0.0, "step"), (5e-3, "sine"), (0.0, "none")):
                    spec = RunSpec("t", "lhs", key, case, disturbance, ts, 0, spec_mismatch)
                    expected = run(scenario_of(spec))
                    got = loop.run(scenario_of(spec))
                    assert got.completed, got.outcome
                    assert list(got.series) == list(expected)
                    for name in expected:
                        assert np.array_equal(got.series[name], expected[name]), f"{key} {case} {ts} {name}"
                    compared += 1
    print(f"ClosedLoop = run bit for bit in {compared} runs")


def test_the_nominal_sample_reproduces_the_main_jobs_metrics_exactly(tmp_path):
    # The main job's path: run, a CSV at full precision, read back, its metrics.
    series = {}
    for case_name, case in CASES.items():
        series[case_name] = {}
        for key, controller in CONTROLLERS.items():
            path = tmp_path / f"{case_name}_{key}.csv"
            write_csv(path, run(scenario(case, controller)))
            series[case_name][key] = read_csv(path)
    main = case_metrics(series)
    for case_name in CASES:
        for key in CONTROLLERS:
            row = run_one(RunSpec("nominal", "lhs", key, case_name, "none", 0.0, -1, (0.0,) * len(MISMATCHED)))
            expected = main[case_name][key]
            settle = expected["settling_time_s" if case_name == "regulation" else "band_time_s"]
            assert row["settled"] == (settle is not None)
            assert (math.isnan(row["settling_time_s"]) if settle is None else row["settling_time_s"] == settle)
            for name in ("peak_abs_tau_Nm", "torque_total_variation_Nm", "saturated_time_s"):
                assert row[name] == expected[name], (case_name, key, name)
            if case_name == "tracking":
                assert row["steady_error_rad"] == expected["steady_error_rad"]
    # The nominal plant is the controller's model: the plant FMU's defaults.
    spec = RunSpec("nominal", "lhs", "smc", "regulation", "none", 0.0, -1, (0.0,) * len(MISMATCHED))
    assert plant_parameters(spec) == {"k": 50.0, "I": 1.0, "J": 1.0, "m": 1.0, "l": 1.0}


def test_failing_runs_are_recorded_outcomes_not_crashes():
    """A stiffness a million times the model's makes RK4 at 1 ms diverge: the
    controller refuses to compute a torque from the diverging state (fmi2Error
    from fmi2GetReal: its law overflows, and no output is handed out
    non-finite), or the plant's step goes non-finite first (fmi2Discard); a
    zero inertia is refused by fmi2SetReal; the task goes on, and its next
    runs equal fresh ones."""
    nominal = RunSpec("ok", "lhs", "synergetic_paper", "regulation", "none", 0.0, -1, (0.0,) * len(MISMATCHED))
    diverging = RunSpec("diverging", "lhs", "synergetic_paper", "regulation", "none", 0.0, 0, (1e6, 0, 0, 0, 0))
    refused = RunSpec("refused", "lhs", "synergetic_paper", "regulation", "none", 0.0, 1, (0, -1.0, 0, 0, 0))
    columns = run_task(Task("failing", "synergetic_paper", "regulation", (nominal, diverging, nominal, refused, nominal)))
    outcomes = columns["outcome"]
    assert outcomes[1] in ("fmi2Error", "fmi2Discard"), outcomes
    assert columns["failed_at_s"][1] >= 0 and not columns["stable"][1] and not columns["settled"][1]
    assert outcomes[3].startswith("exception: ") and "I" in outcomes[3], outcomes
    assert outcomes[0] == outcomes[2] == outcomes[4] == "completed"
    for name in ("settling_time_s", "steady_error_rad", "torque_total_variation_Nm"):
        assert columns[name][0] == columns[name][2] == columns[name][4]


# ---------------------------------------------------------------------------
# The study on Dask


def test_a_small_study_on_a_local_cluster_equals_it_run_serially_and_resumes(tmp_path, capsys):
    serial, cluster = tmp_path / "serial", tmp_path / "cluster"
    assert robustness.main([*TINY, "--out", str(serial), "--serial"]) == 0
    assert robustness.main([*TINY, "--out", str(cluster), "--workers", "2"]) == 0
    a, b = table_of(serial), table_of(cluster)
    assert len(a) == TINY_RUNS and a["run_id"].is_unique
    assert a.equals(b), "the LocalCluster's table differs from the serial one"
    # Two worker processes ran it.
    workers = set(pq.read_table(cluster / "parts").column("worker").to_pylist())
    assert len(workers) == 2, workers

    # A rerun runs nothing; with one part removed, it runs that task only.
    capsys.readouterr()
    assert robustness.main([*TINY, "--out", str(cluster), "--serial"]) == 0
    tasks = len(tiny_design())
    assert f"{tasks} tasks already done" in capsys.readouterr().out
    removed = sorted((cluster / "parts").glob("*.parquet"))[3]
    removed.unlink()
    assert robustness.main([*TINY, "--out", str(cluster), "--serial"]) == 0
    assert f"{tasks - 1} tasks already done" in capsys.readouterr().out and removed.exists()
    assert table_of(cluster).equals(a)
    # Another design in the same folder is refused.
    assert robustness.main(["--lhs-samples", "2", "--no-report", "--out", str(cluster), "--serial"]) == 2


def _start(command: list[str], log: Path, with_checkout: bool = True, cwd: Path = REPO_ROOT) -> subprocess.Popen:
    """A process in a session of its own; with_checkout: PYTHONPATH=<checkout>,
    as docs/RESULTS.md starts the workers; without: no path to `study` at all."""
    environment = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if with_checkout:
        environment["PYTHONPATH"] = str(REPO_ROOT)
    return subprocess.Popen(command, cwd=cwd, env=environment, stdout=log.open("w"), stderr=subprocess.STDOUT,
                            start_new_session=True)


def _stop(process: subprocess.Popen) -> None:
    """Stops the process and whatever it started (a worker's nanny and its worker)."""
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGTERM)
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=15)


def test_a_study_with_a_worker_killed_in_the_middle_has_every_run_exactly_once(tmp_path):
    dask = str(Path(sys.executable).parent / "dask")
    scheduler_file = tmp_path / "scheduler.json"
    out = tmp_path / "study"
    processes: list[subprocess.Popen] = []
    try:
        # The scheduler as docs/RESULTS.md starts it: plain `dask scheduler`, here
        # outside the checkout and without it on the path (loopback, a free
        # port, its address in a file for the test).
        processes.append(_start([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                 "--scheduler-file", str(scheduler_file)], tmp_path / "scheduler.log",
                                with_checkout=False, cwd=tmp_path))
        deadline = time.monotonic() + 60
        while not scheduler_file.exists():
            assert time.monotonic() < deadline, (tmp_path / "scheduler.log").read_text()
            time.sleep(0.2)
        time.sleep(0.5)
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        workers = []
        for name in ("w1", "w2"):
            # The worker of docs/RESULTS.md (with its nanny), named and on loopback.
            worker = _start([dask, "worker", address, "--nthreads", "1", "--name", name, "--no-dashboard",
                             "--host", "127.0.0.1"], tmp_path / f"{name}.log")
            processes.append(worker)
            workers.append(worker)
        from dask.distributed import Client

        with Client(address, timeout=60) as observer:
            observer.wait_for_workers(2, timeout=60)
            w1 = next(a for a, w in observer.scheduler_info()["workers"].items() if w["name"] == "w1")
            pid_of = observer.run(os.getpid)  # the worker processes (under their nannies)
            # More Monte Carlo samples than TINY: native runs are short, and the
            # kill needs the study still running after a few tasks.
            study = _start([sys.executable, "-m", "study.robustness", *TINY, "--lhs-samples", "8",
                            "--runs-per-task", "4", "--out", str(out), "--scheduler", address],
                           tmp_path / "study.log")
            processes.append(study)
            # Kill w1 once a few tasks are done and while it runs one.
            deadline = time.monotonic() + 120
            while len(list((out / "parts").glob("*.parquet"))) < 4 or not observer.processing([w1])[w1]:
                assert study.poll() is None, (tmp_path / "study.log").read_text()
                assert time.monotonic() < deadline, "the study made no progress"
                time.sleep(0.05)
            in_progress = observer.processing([w1])[w1]
            done_before_kill = len(list((out / "parts").glob("*.parquet")))
            os.killpg(workers[0].pid, signal.SIGKILL)  # the worker and its nanny: no restart
            workers[0].wait(timeout=15)
            assert study.wait(timeout=300) == 0, (tmp_path / "study.log").read_text()[-3000:]
    finally:
        for process in reversed(processes):
            _stop(process)

    tasks = build_design(Size(8, 2, 4), cases=["regulation"])
    assert done_before_kill < len(tasks), "the kill came after the end: nothing was tested"
    table = pq.read_table(out / "parts").to_pandas()
    expected = {r.run_id for t in tasks for r in t.runs}
    assert len(table) == len(expected) and set(table["run_id"]) == expected, "a run is missing or duplicated"
    pids = {w.split(":")[-1] for w in table["worker"]}
    killed, survivor = (pid_of[a] for a in (w1, next(a for a in pid_of if a != w1)))
    # The killed worker's rows are there only if the client fetched them
    # before the kill (else its tasks ran again on the survivor).
    assert str(survivor) in pids and pids <= {str(killed), str(survivor)}, (pids, pid_of)
    assert set(table["master"]) == {"native"}, "the workers ran the Python master: is flexjoint_batch installed?"
    survivor_runs = int((table["worker"].str.endswith(f":{survivor}")).sum())
    print(f"killed w1 after {done_before_kill} of {len(tasks)} tasks, while it had {list(in_progress)}; "
          f"w2 ran {survivor_runs} of {len(table)} runs")
    # And the same runs as in one process (here: one of its tasks).
    sample = tasks[-1]
    serial = run_task(sample)
    got = table.set_index("run_id").loc[[r.run_id for r in sample.runs]]
    np.testing.assert_array_equal(got["steady_error_rad"].to_numpy(), np.array(serial["steady_error_rad"]))
