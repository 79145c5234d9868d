"""Throughput of the robustness study's runs, and where their time goes.

    python -m study.robustness.bench [--runs 40] [--out results/robustness_bench.md] [--json FILE]

Measures, on this machine, with the 10 s regulation case (10,000 steps of
three FMUs):

1. one run through fmpy's FMU2Slave API (`study.closed_loop.run`) against
   one through `ClosedLoop` (fmpy's loaded library, prebuilt ctypes
   arguments, instances reused with fmi2Reset) and one through the native
   master (`study.native_master.NativeClosedLoop`, crates/batch-master), in
   one process, with the FMU-only floor: the native master's step loop alone
   (the FMUs' work and the calls into them, timed inside the master);
2. where a `ClosedLoop` run's time goes: each FMI call of the step loop timed
   alone 10,000 times with the loop's own arguments, the run's fixed part
   (fmi2Reset, parameters, initialization: a 0 s run) and the metrics;
3. the same runs in libcosim and ecos, which step the loop in C++, from the
   SSP files (creating the execution, then 10,000 steps);
4. runs per minute on a Dask LocalCluster of 1 and of 2 worker processes
   (one thread each), from submission to the last result, after a warm-up
   task per worker, with each master;
5. the NumPy peer (study/robustness/numpy_peer.py): the same closed loop
   without FMUs, vectorized in NumPy over a batch of runs, in one process,
   in wall time and in this thread's CPU time, beside the native master;
6. the full study (`python -m study.robustness --full`, 23,844 runs) on a
   LocalCluster of 2 workers with the native master, from start to the
   last part written (`--no-full-study` skips it).

Nothing asserts a time: the figures are printed and written to the file.
The machine's load average is printed with them: other processes on the
2 cores slow every figure here.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

from study.cases import CONTROLLERS
from ctypes import c_double, c_int, c_size_t, c_void_p

from study.closed_loop import REPO, ClosedLoop, initialize, run
from study.native_master import NativeClosedLoop, available
from study.output import markdown_table
from study.robustness import numpy_peer
from study.robustness.design import RunSpec, Task, lhs_deviations
from study.robustness.runner import metrics_of, run_one, run_task, scenario_of, torque_limit

GOAL_RUNS_PER_MIN_PER_CORE = 10_000  # ten-second regulation runs (issue 24)
GOAL_FULL_STUDY_S = 300.0  # the full study on 2 cores


def regulation_specs(controller: str, n: int, seed: int = 1) -> list[RunSpec]:
    return [RunSpec(f"bench/{controller}/{i}", "lhs", controller, "regulation", "none", 0.0, i,
                    tuple(float(v) for v in row)) for i, row in enumerate(lhs_deviations(n, seed))]


def per_run_seconds(function, repeats: int, clock=time.perf_counter) -> list[float]:
    """Each call's time by `clock`: wall time, or time.thread_time, the CPU
    time this thread got (what a run costs a core, less sensitive to the
    other processes on the machine than the wall time)."""
    times = []
    for _ in range(repeats):
        started = clock()
        function()
        times.append(clock() - started)
    return times


def master_comparison(runs: int) -> list[dict]:
    rows = []
    for key, controller in CONTROLLERS.items():
        specs = regulation_specs(key, runs)
        fmpy_api = per_run_seconds(lambda: run(scenario_of(specs[0])), 3)
        with ClosedLoop(controller.fmu) as loop:
            loop.run(scenario_of(specs[0]))  # builds the loop's pointer tables once
            index = iter(range(10**9))
            fast = per_run_seconds(lambda: loop.run(scenario_of(specs[next(index) % runs])), runs)
            fast_cpu = per_run_seconds(lambda: loop.run(scenario_of(specs[next(index) % runs])), runs // 4 or 1,
                                       time.thread_time)
        row = {"closed_loop_run_cpu_s": statistics.median(fast_cpu), "controller": key, "fmpy_api_run_s": statistics.median(fmpy_api),
               "closed_loop_run_s": statistics.median(fast), "closed_loop_runs_per_s": 1.0 / statistics.median(fast)}
        if available():
            many = 10 * runs  # a native run is short: more of them for a steady median
            with NativeClosedLoop(controller.fmu) as native:
                native.run(scenario_of(specs[0]))
                floors, floors_cpu = [], []

                def native_run(i=iter(range(10**9))):
                    native.run(scenario_of(specs[next(i) % runs]))
                    floors.append(native.loop_seconds)
                    floors_cpu.append(native.loop_cpu_seconds)

                native_s = per_run_seconds(native_run, many)
            # What a study's run costs natively: the run, its metrics, its row.
            with_metrics = per_run_seconds(lambda i=iter(range(10**9)): run_one(specs[next(i) % runs]), many)
            study_cpu = per_run_seconds(lambda i=iter(range(10**9)): run_one(specs[next(i) % runs]), many,
                                        time.thread_time)
            row.update(native_run_s=statistics.median(native_s), native_floor_s=statistics.median(floors), native_floor_cpu_s=statistics.median(floors_cpu),
                       native_study_run_s=statistics.median(with_metrics),
                       native_study_run_cpu_s=statistics.median(study_cpu))
        rows.append(row)
    return rows


def numpy_peer_comparison(batch: int) -> list[dict]:
    """Runs per minute of the NumPy peer: one batch of `batch` regulation
    runs of each controller (the Latin hypercube of master_comparison's
    runs, repeated), stepped together, with every series kept as the
    masters keep them (float64, steps + 1 rows per run)."""
    rows = []
    for key, controller in CONTROLLERS.items():
        specs = regulation_specs(key, batch)
        runs = numpy_peer.batch_of([scenario_of(spec) for spec in specs])
        wall, cpu = time.perf_counter(), time.thread_time()
        series = numpy_peer.run_batch(runs)
        wall, cpu = time.perf_counter() - wall, time.thread_time() - cpu
        kept = sum(values.nbytes for values in series.values())
        del series
        rows.append({"controller": key, "batch": batch, "wall_s": wall, "cpu_s": cpu,
                     "runs_per_min": 60 * batch / wall, "runs_per_min_cpu": 60 * batch / cpu, "series_bytes": kept})
    return rows


def time_split(calls: int = 10_000) -> dict:
    """Each FMI call of the loop alone, with the loop's own arguments."""
    key = "synergetic_paper"
    spec = regulation_specs(key, 1)[0]
    with ClosedLoop(CONTROLLERS[key].fmu) as loop:
        result = loop.run(scenario_of(spec))
        whole = statistics.median(per_run_seconds(lambda: loop.run(scenario_of(spec)), 7))
        short = scenario_of(spec)
        short.stop_time = 0.0
        fixed = statistics.median(per_run_seconds(lambda: loop.run(short), 21))
        metrics = statistics.median(per_run_seconds(
            lambda: metrics_of(result.series, torque_limit(CONTROLLERS[key].fmu)), 21))
        # The loop's arguments, as ClosedLoop.run builds them (its private
        # tables, read here on purpose: the figures are of exactly these
        # calls), on instances initialized as for a run and left in step mode.
        _, at_state, at_reference, at_outputs, at_plant_inputs, times = loop._grid(10_000, 1e-3)
        for c in (loop.reference, loop.controller, loop.plant):
            c.slave.reset()
        initialize(loop.reference, loop.controller, loop.plant, scenario_of(spec))
        f, vr = loop._functions, loop._vr
        plant, reference, controller = (c_void_p(c.slave.component) for c in (loop.plant, loop.reference,
                                                                               loop.controller))
        h, one = c_double(1e-3), c_int(1)
        n4, n5, n9, n2 = c_size_t(4), c_size_t(5), c_size_t(9), c_size_t(2)
        calls_of = {
            "plant fmi2GetReal (4 states)": (f[("plant", "fmi2GetReal")], plant, vr["state"], n4, at_state),
            "reference fmi2GetReal (5)": (f[("reference", "fmi2GetReal")], reference, vr["reference"], n5,
                                          at_reference),
            "controller fmi2SetReal (9 inputs)": (f[("controller", "fmi2SetReal")], controller,
                                                  vr["controller_inputs"], n9, at_state),
            "controller fmi2GetReal (5 outputs)": (f[("controller", "fmi2GetReal")], controller,
                                                   vr["controller_outputs"], n5, at_outputs),
            "plant fmi2SetReal (tau, tau_ext)": (f[("plant", "fmi2SetReal")], plant, vr["plant_inputs"], n2,
                                                 at_plant_inputs),
        }
        split, statuses = {}, 0
        for name, (call, component, references, count, pointers) in calls_of.items():
            started = time.perf_counter()
            for i in range(calls):
                statuses |= call(component, references, count, pointers[i])
            split[name] = (time.perf_counter() - started) / calls
        for name, component in (("reference", reference), ("controller", controller), ("plant", plant)):
            step = f[(name, "fmi2DoStep")]
            started = time.perf_counter()
            for i in range(calls):
                statuses |= step(component, times[i], h, one)
            split[f"{name} fmi2DoStep"] = (time.perf_counter() - started) / calls
        if statuses:
            raise RuntimeError(f"a timed FMI call returned status {statuses}")
    per_step_calls = sum(split.values())
    loop_per_step = (whole - fixed) / 10_000
    return {"run_s": whole, "fixed_s": fixed, "metrics_s": metrics, "loop_per_step_s": loop_per_step,
            "calls_per_step_s": split, "sum_of_calls_per_step_s": per_step_calls,
            "python_loop_per_step_s": loop_per_step - per_step_calls}


def other_hosts() -> list[dict]:
    """libcosim and ecos on the SSP of the regulation case (the synergetic law)."""
    from study.hosts import ssp_path

    path = ssp_path("SynergeticController", "regulation")
    rows = []
    try:
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

        log_output_level(CosimLogLevel.ERROR)
        created, stepped = [], []
        for _ in range(3):
            t0 = time.perf_counter()
            execution = CosimExecution.from_ssp_file(str(path))
            t1 = time.perf_counter()
            execution.step(10_000)
            t2 = time.perf_counter()
            created.append(t1 - t0)
            stepped.append(t2 - t1)
            del execution
        rows.append({"host": "libcosim (libcosimpy)", "create_s": statistics.median(created),
                     "steps_s": statistics.median(stepped)})
    except Exception as exception:  # reported, not fatal: the study does not use it
        rows.append({"host": "libcosim (libcosimpy)", "error": repr(exception)})
    try:
        from ecospy import EcosLib, EcosSimulation

        EcosLib.set_log_level("warn")
        created, stepped = [], []
        for _ in range(3):
            t0 = time.perf_counter()
            simulation = EcosSimulation(ssp_path=str(path), step_size=1e-3)
            simulation.init(parameter_set="paper regulation")
            t1 = time.perf_counter()
            simulation.step(10_000)
            t2 = time.perf_counter()
            simulation.terminate()
            simulation.free()
            created.append(t1 - t0)
            stepped.append(t2 - t1)
        rows.append({"host": "ecos (ecospy)", "create_s": statistics.median(created), "steps_s": statistics.median(stepped)})
    except Exception as exception:
        rows.append({"host": "ecos (ecospy)", "error": repr(exception)})
    return rows


def dask_scaling(runs: int, runs_per_task: int, master: str) -> list[dict]:
    """Runs per minute on 1 and 2 workers with `master` ("python" or
    "native": FLEXJOINT_MASTER, which the worker processes inherit)."""
    from dask.distributed import Client, LocalCluster, wait

    os.environ["FLEXJOINT_MASTER"] = master

    key = "synergetic_paper"
    specs = regulation_specs(key, runs, seed=2)
    tasks = [Task(f"bench-{i}", key, "regulation", tuple(specs[i:i + runs_per_task]))
             for i in range(0, runs, runs_per_task)]
    rows = []
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster, Client(cluster) as client:
            # Warm-up: every worker imports the study and instantiates its FMUs.
            warm = [Task(f"warm-{w}", key, "regulation", tuple(specs[:1])) for w in range(workers)]
            addresses = list(client.scheduler_info()["workers"])
            wait([client.submit(run_task, t, workers=[a], pure=False) for t, a in zip(warm, addresses)])
            started = time.perf_counter()
            futures = [client.submit(run_task, t, pure=False) for t in tasks]
            results = client.gather(futures)
            elapsed = time.perf_counter() - started
            inside = sum(sum(r["wall_s"]) for r in results)
        if {m for r in results for m in r["master"]} != {master}:
            raise RuntimeError(f"the workers did not all run the {master} master")
        rows.append({"master": master, "workers": workers, "runs": runs, "elapsed_s": elapsed,
                     "runs_per_min": 60 * runs / elapsed,
                     "runs_per_s_per_worker": runs / elapsed / workers, "mean_run_in_worker_s": inside / runs})
    os.environ.pop("FLEXJOINT_MASTER")
    return rows


def full_study(workers: int = 2) -> dict:
    """The full study with the native master on a LocalCluster, into a
    temporary folder, timed from the first task submitted to the last part
    written (the design's construction and the report are left out)."""
    import tempfile

    from study.robustness import __main__ as study

    os.environ["FLEXJOINT_MASTER"] = "native"  # no silent fallback to the Python master
    with tempfile.TemporaryDirectory(prefix="robustness-full-") as out:
        started = time.perf_counter()
        status = study.main(["--full", "--no-report", "--workers", str(workers), "--out", out])
        elapsed = time.perf_counter() - started
        os.environ.pop("FLEXJOINT_MASTER")
        table = study.store.read_all(Path(out), study.build_design(study.SIZES["full"]))
        runs = table.num_rows
        cpu = float(sum(table.column("cpu_s").to_pylist()))  # each run's own CPU time (runner.py)
    if status != 0:
        raise RuntimeError(f"the full study failed (status {status})")
    return {"workers": workers, "runs": runs, "elapsed_s": elapsed, "runs_per_min": 60 * runs / elapsed,
            "runs_cpu_s": cpu}


def peer_section(peer: list[dict], masters: list[dict], batch: int, load: tuple) -> list[str]:
    """The report's lines on the NumPy peer beside the native master."""
    native_cpu = {r["controller"]: 60 / r["native_study_run_cpu_s"] for r in masters}
    floor_cpu = {r["controller"]: 60 / r["native_floor_cpu_s"] for r in masters}
    beaten = [r["controller"] for r in peer if native_cpu[r["controller"]] > r["runs_per_min_cpu"]]
    floor_beaten = [r["controller"] for r in peer if floor_cpu[r["controller"]] > r["runs_per_min_cpu"]]
    return [
        "",
        "## The NumPy peer",
        "",
        "The same closed loop without FMUs (study/robustness/numpy_peer.py: the plant, the laws, the reference and "
        "RK4 of crates/flexjoint-dynamics in the same order of operations, its series equal to the FMUs' "
        f"(fmu-tests/test_numpy_peer.py)), vectorized in NumPy over a batch of {batch:,} regulation "
        "runs, one batch per controller in this process, every series kept "
        f"({peer[0]['series_bytes'] / 2**20:,.0f} MiB per batch). Load average {load[0]:.1f} after it.",
        "",
        markdown_table(["controller", "batch", "NumPy peer [runs/min]", "NumPy peer, CPU time [runs/min]",
                        "native study run, CPU time [runs/min]", "native floor, CPU time [runs/min]",
                        "native study run / peer (CPU time)"],
                       [[r["controller"], f"{r['batch']:,}", f"{r['runs_per_min']:,.0f}", f"{r['runs_per_min_cpu']:,.0f}",
                         f"{native_cpu[r['controller']]:,.0f}", f"{floor_cpu[r['controller']]:,.0f}",
                         f"{native_cpu[r['controller']] / r['runs_per_min_cpu']:.2f}x"] for r in peer]),
        f"The native master beats the NumPy peer (CPU time per run) for {len(beaten)} of {len(peer)} controllers"
        + (f" ({', '.join(beaten)})" if beaten else "")
        + f", its FMU-only floor for {len(floor_beaten)} of {len(peer)}. The peer's runs have no metrics (the study "
        "runs' do) and no FMI calls. The peer's cost per run falls with the batch (NumPy's cost per operation is shared by the batch's "
        "runs) and its memory grows with it; the native master's cost is the same for one run as for many.",
    ]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=40, help="runs per controller (serial), x 4 for the Dask figure")
    parser.add_argument("--out", type=Path, default=REPO / "results" / "robustness_bench.md")
    parser.add_argument("--json", type=Path, help="also write the figures as JSON here")
    parser.add_argument("--peer-batch", type=int, default=2048,
                        help="runs per batch of the NumPy peer (its series take 0.7 MB per run)")
    parser.add_argument("--no-full-study", action="store_true", help="skip the full study's timing")
    arguments = parser.parse_args(argv)
    if not available():
        raise SystemExit("the native master (flexjoint_batch) is not installed: run scripts/setup-python")
    load_before = os.getloadavg()
    masters = master_comparison(arguments.runs)
    peer = numpy_peer_comparison(arguments.peer_batch)
    load_peer = os.getloadavg()
    split = time_split()
    hosts = other_hosts()
    scaling = dask_scaling(4 * arguments.runs, 10, "python")
    load_python_dask = os.getloadavg()
    native_scaling = dask_scaling(25 * arguments.runs, 40, "native")
    load_native_dask = os.getloadavg()
    full = None if arguments.no_full_study else full_study()
    load_after = os.getloadavg()
    report = {"machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(),
                          "python": platform.python_version(), "load_average_before": load_before,
                          "load_average_after": load_after},
              "goals": {"runs_per_min_per_core": GOAL_RUNS_PER_MIN_PER_CORE, "full_study_s": GOAL_FULL_STUDY_S},
              "masters": masters, "numpy_peer": peer, "load_average_after_numpy_peer": load_peer, "split": split, "other_hosts": hosts, "dask": scaling,
              "dask_native": native_scaling, "full_study": full,
              "load_average_after_python_dask": load_python_dask, "load_average_after_native_dask": load_native_dask}
    us = 1e6
    one, two = scaling
    native_one, native_two = native_scaling

    def per_min(seconds: float) -> str:
        return f"{60 / seconds:,.0f}"

    def verdict(met: bool) -> str:
        return "met" if met else "missed"

    best_native_per_core = max(60 / r["native_study_run_s"] for r in masters)
    best_native_cpu = max(60 / r["native_study_run_cpu_s"] for r in masters)
    lines = [
        "# Throughput of the robustness study's runs",
        "",
        f"`python -m study.robustness.bench --runs {arguments.runs}` on {os.cpu_count()} cores "
        f"({report['machine']['processor']}, Python {report['machine']['python']}); load average "
        f"{load_before[0]:.1f} before and {load_after[0]:.1f} after (other processes share the cores: every "
        "figure here is slower than on an idle machine). "
        "The 10 s regulation case: 10,000 communication steps of three FMUs.",
        "",
        "## The native master against the goals (issue 24)",
        "",
        "Runs per minute on one core, each from the median time of a run in one process: the native master "
        "(crates/batch-master: the Python master's calls, in Rust, over the same FMU binaries), the Python "
        "master `ClosedLoop` (ctypes), and the FMU-only floor (the native master's 10,000-step loop alone, timed "
        "inside it: the FMUs' work and the calls into them, without reset, initialization, the series' hand-over "
        "or the metrics). \"Study run\" is a whole run of the study: scenario, run, metrics, row.",
        "",
        markdown_table(["controller", "FMU-only floor [runs/min]", "floor, CPU time", "native run [runs/min]",
                        "native study run [runs/min]", "native study run, CPU time [runs/min]",
                        "Python master [runs/min]", "Python master, CPU time [runs/min]", "native / Python"],
                       [[r["controller"], per_min(r["native_floor_s"]), per_min(r["native_floor_cpu_s"]),
                         per_min(r["native_run_s"]),
                         per_min(r["native_study_run_s"]), per_min(r["native_study_run_cpu_s"]),
                         per_min(r["closed_loop_run_s"]), per_min(r["closed_loop_run_cpu_s"]),
                         f"{r['closed_loop_run_s'] / r['native_run_s']:.1f}x"] for r in masters]),
        "The CPU-time columns count only the time the measuring thread ran (time.thread_time): what a run costs a "
        "core, less inflated than the wall time by the other processes that share the cores.",
        "",
        f"- Goal: at least {GOAL_RUNS_PER_MIN_PER_CORE:,} ten-second regulation runs per minute per core: "
        f"{verdict(best_native_per_core >= GOAL_RUNS_PER_MIN_PER_CORE)} in wall time in one process "
        f"({min(60 / r['native_study_run_s'] for r in masters):,.0f} to {best_native_per_core:,.0f} study runs/min), "
        f"{verdict(best_native_cpu >= GOAL_RUNS_PER_MIN_PER_CORE)} in CPU time "
        f"({min(60 / r['native_study_run_cpu_s'] for r in masters):,.0f} to {best_native_cpu:,.0f}); "
        f"on a LocalCluster {native_one['runs_per_min']:,.0f} runs/min with 1 worker "
        f"({verdict(native_one['runs_per_min'] >= GOAL_RUNS_PER_MIN_PER_CORE)}) and "
        f"{native_two['runs_per_min']:,.0f} with 2 (load average {load_native_dask[0]:.1f} after these).",
    ]
    if full is not None:
        lines.append(
            f"- Goal: the full study ({full['runs']:,} runs, half of them 20 s tracking runs) in under "
            f"{GOAL_FULL_STUDY_S / 60:.0f} minutes on 2 cores: {full['elapsed_s']:.0f} s on a LocalCluster of "
            f"{full['workers']} workers, {full['runs_per_min']:,.0f} runs/min "
            f"({verdict(full['elapsed_s'] < GOAL_FULL_STUDY_S)}; load average {load_after[0]:.1f} after it). The runs "
            f"themselves took {full['runs_cpu_s']:.0f} s of CPU time in all, {full['runs_cpu_s'] / full['workers']:.0f} s "
            f"per worker: the study's floor on {full['workers']} cores of its own, Dask's cost per task aside.")
    lines += peer_section(peer, masters, arguments.peer_batch, load_peer)
    lines += [
        "",
        "## One process",
        "",
        markdown_table(["controller", "fmpy FMU2Slave API (closed_loop.run) [s/run]", "ClosedLoop [s/run]",
                        "ClosedLoop runs/s (one core)"],
                       [[r["controller"], f"{r['fmpy_api_run_s']:.3f}", f"{r['closed_loop_run_s']:.4f}",
                         f"{r['closed_loop_runs_per_s']:.1f}"] for r in masters]),
        "## Where a ClosedLoop run's time goes (synergetic law)",
        "",
        f"A run: {split['run_s'] * 1e3:.1f} ms; its fixed part (fmi2Reset, parameters, initialization, the "
        f"exchange at t = 0; a 0 s run) {split['fixed_s'] * 1e3:.2f} ms; the metrics afterwards "
        f"{split['metrics_s'] * 1e3:.2f} ms; the step loop {split['loop_per_step_s'] * us:.2f} µs per step. The "
        f"eight FMI calls of a step, each timed alone in a Python loop of its own with the run's arguments (so each "
        f"figure includes one loop iteration), add up to {split['sum_of_calls_per_step_s'] * us:.2f} µs: the step "
        "loop is its FMI calls, and each call costs about the same whatever it does.",
        "",
        markdown_table(["call (per step)", "µs"], [[name, f"{v * us:.3f}"] for name, v in
                                                   split["calls_per_step_s"].items()]),
        "The FMUs' own computation of a whole closed-loop step is about 0.2 µs (BENCHMARKS.md, through the C API "
        "from Rust): the rest, about 0.4 µs per call, is the cost of a foreign call from Python through ctypes "
        "(libffi), which no host driven call by call from Python avoids. fmpy's own `FMU2Slave.getReal` adds the "
        "building of two ctypes arrays and a list per call, which is what makes closed_loop.run slower.",
        "",
        "## Other hosts (their loop in C++), the same case from the SSP file",
        "",
        markdown_table(["host", "create and initialize [s]", "10,000 steps [s]"],
                       [[r["host"], f"{r.get('create_s', float('nan')):.3f}", f"{r.get('steps_s', float('nan')):.3f}"]
                        if "error" not in r else [r["host"], r["error"], "-"] for r in hosts]),
        "## Dask LocalCluster",
        "",
        markdown_table(["master", "workers", "runs", "wall time [s]", "runs/min", "runs/s per worker",
                        "mean run inside the worker [s]"],
                       [[r["master"], str(r["workers"]), str(r["runs"]), f"{r['elapsed_s']:.2f}",
                         f"{r['runs_per_min']:.0f}", f"{r['runs_per_s_per_worker']:.1f}",
                         f"{r['mean_run_in_worker_s']:.4f}"] for r in [*scaling, *native_scaling]]),
        f"Scaling from 1 to 2 workers: {two['runs_per_min'] / one['runs_per_min']:.2f}x (Python master, load "
        f"average {load_python_dask[0]:.1f} after), {native_two['runs_per_min'] / native_one['runs_per_min']:.2f}x "
        "(native; the client and the scheduler share the 2 cores with the workers, and a native run is short "
        "beside Dask's cost per task).",
        "",
    ]
    arguments.out.parent.mkdir(parents=True, exist_ok=True)
    arguments.out.write_text("\n".join(lines))
    if arguments.json:
        arguments.json.write_text(json.dumps(report, indent=2) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
