"""Runs the robustness study on Dask and writes its report.

    python -m study.robustness                 # the small study on a LocalCluster of this machine
    python -m study.robustness --full          # the full study (about 24,000 runs)
    python -m study.robustness --scheduler tcp://HOST:PORT   # on a running Dask cluster

Results stream to <out>/parts/*.parquet, one file per task as it finishes;
running the same command again runs only what is missing. The report is
results/robustness.md with figures results/robustness_*.png.

On an external cluster, the scheduler needs nothing of this project (the
tasks reach it as the standard library's pickle.loads and bytes:
runner.remote_task): `dask scheduler` from any environment with the same
dask and distributed. The workers import this repository's `study` package
and load the FMUs from its dist/ (and the native master from its .venv):
start each from a checkout where scripts/build-fmus and scripts/setup-python
have run, `PYTHONPATH=<checkout> <checkout>/.venv/bin/dask worker tcp://HOST:PORT --nthreads 1`.
"""
from __future__ import annotations

import argparse
import dataclasses
import pickle
import shutil
import sys
import time
import uuid
from pathlib import Path

from study.closed_loop import REPO
from study.robustness import store
from study.robustness.design import DEFAULT_SEED, SIZES, Size, build_design, design_digest
from study.robustness.runner import remote_task, run_task


def parse_arguments(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m study.robustness", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--full", action="store_true", help="the full study instead of the small one")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler, tcp://HOST:PORT "
                                            "(default: a LocalCluster on this machine)")
    parser.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    parser.add_argument("--serial", action="store_true", help="no Dask: every task in this process, in order")
    parser.add_argument("--out", type=Path, help="folder of the parts (default results/robustness-<size>)")
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
    parser.add_argument("--lhs-samples", type=int, help="override the size's Monte Carlo samples")
    parser.add_argument("--sobol-base", type=int, help="override the size's Sobol' base N (a power of 2)")
    parser.add_argument("--runs-per-task", type=int, help="override the size's runs per task")
    parser.add_argument("--controllers", help="comma-separated keys of study.cases.CONTROLLERS (default all)")
    parser.add_argument("--cases", help="comma-separated keys of study.cases.CASES (default all)")
    parser.add_argument("--fresh", action="store_true", help="delete the parts of an earlier run first")
    parser.add_argument("--no-report", action="store_true", help="only run: no figures, no results/robustness.md")
    parser.add_argument("--report-dir", type=Path, default=REPO / "results", help="where the report goes")
    return parser.parse_args(argv)


def size_of(arguments) -> tuple[str, Size]:
    name = "full" if arguments.full else "small"
    size = SIZES[name]
    overrides = {field: value for field, value in (("lhs_samples", arguments.lhs_samples),
                                                   ("sobol_base", arguments.sobol_base),
                                                   ("runs_per_task", arguments.runs_per_task)) if value is not None}
    if overrides:
        size, name = dataclasses.replace(size, **overrides), "custom"
    return name, size


def run_on_dask(tasks, out: Path, arguments) -> None:
    from dask.distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    if arguments.scheduler:
        client, cluster = Client(arguments.scheduler), None
    else:
        import os

        workers = arguments.workers or os.cpu_count() or 1
        # Loopback only: nothing outside this machine needs to reach it.
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1")
        client = Client(cluster)
    try:
        print(f"Dask scheduler {client.scheduler.address}; dashboard {client.dashboard_link}", flush=True)
        nonce = uuid.uuid4().hex[:8]  # a fresh key per submission: a long-lived scheduler may remember old ones
        futures = {client.submit(pickle.loads, remote_task(task), key=f"robustness-{task.task_id}-{nonce}",
                                 pure=False): task for task in tasks}
        total = sum(len(t.runs) for t in tasks)
        with tqdm(total=total, unit="run", desc="robustness", mininterval=1.0, file=sys.stdout) as bar:
            for future in as_completed(futures):
                task = futures.pop(future)
                store.write_part(out, task, future.result())
                future.release()
                bar.update(len(task.runs))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_serially(tasks, out: Path) -> None:
    from tqdm import tqdm

    with tqdm(total=sum(len(t.runs) for t in tasks), unit="run", desc="robustness (serial)", mininterval=1.0,
              file=sys.stdout) as bar:
        for task in tasks:
            store.write_part(out, task, run_task(task))
            bar.update(len(task.runs))


def main(argv=None) -> int:
    arguments = parse_arguments(argv)
    name, size = size_of(arguments)
    out = arguments.out or REPO / "results" / f"robustness-{name}"
    controllers = arguments.controllers.split(",") if arguments.controllers else None
    cases = arguments.cases.split(",") if arguments.cases else None
    if controllers or cases:
        name = "custom"
    tasks = build_design(size, arguments.seed, controllers, cases)
    manifest = {"seed": arguments.seed, "size": dataclasses.asdict(size), "name": name,
                "controllers": controllers, "cases": cases,
                "runs": sum(len(t.runs) for t in tasks), "tasks": len(tasks), "digest": design_digest(tasks)}
    if arguments.fresh:
        shutil.rmtree(out, ignore_errors=True)
    try:
        store.prepare(out, manifest)
    except store.DesignMismatch as refusal:
        print(refusal, file=sys.stderr)
        return 2
    pending = [t for t in tasks if not store.is_done(out, t)]
    print(f"robustness study '{name}' (seed {arguments.seed}): {manifest['runs']} runs in {len(tasks)} tasks; "
          f"{len(tasks) - len(pending)} tasks already done in {out}, {len(pending)} to run", flush=True)
    started = time.perf_counter()
    if pending:
        if arguments.serial:
            run_serially(pending, out)
        else:
            run_on_dask(pending, out, arguments)
    elapsed = time.perf_counter() - started
    table = store.read_all(out, tasks)
    ids = table.column("run_id").to_pylist()
    if len(ids) != len(set(ids)) or set(ids) != {r.run_id for t in tasks for r in t.runs}:
        print(f"the parts in {out} do not hold every run exactly once", file=sys.stderr)
        return 1
    runs_done = sum(len(t.runs) for t in pending)
    if runs_done:
        print(f"ran {runs_done} runs in {elapsed:.1f} s: {60 * runs_done / elapsed:.0f} runs/min", flush=True)
    if not arguments.no_report:
        from study.robustness.report import write_report

        write_report(table.to_pandas(), manifest, arguments.report_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
