"""The host's cost of a co-simulation, for the record (issue 6).

Runs the 10 s regulation case through `study.closed_loop.run`, the fmpy
`FMU2Slave` master, with each controller, and splits the time of its
communication loop into our FMUs' share and the host's:

- the loop's time is the time of a 10 s run minus the time of a 0 s run
  (same extraction, instantiation, initialization and teardown, and the
  exchange at the stop time), taken in adjacent pairs;
- our FMUs' share is what `benches/step_cost.rs` measured for exactly the
  same FMI calls on the same 10,000 steps through the C API of the same
  library (`whole_runs[].loop_ms`); this script first counts the calls fmpy
  makes and checks that they are the calls the Rust benchmark made;
- the host's share is the rest: fmpy's Python wrappers, ctypes, the
  master's own bookkeeping (closed_loop.py logs every step into an array).

Usage (scripts/bench runs it after the Rust benchmarks):
    .venv/bin/python study/host_cost.py --rust target/bench/step_cost.json \
        [--json target/bench/host_cost.json] [--repeats 7]
"""
from __future__ import annotations

import argparse
import collections
import contextlib
import json
import platform
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

import fmpy  # noqa: E402
import numpy as np  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from study.cases import CASES, COMMUNICATION_STEP  # noqa: E402
from study.closed_loop import Scenario, run  # noqa: E402

# The paper's case 1, declared once in src/models/closed_loop.rs and read
# back from the SSP files (study/cases.py); benches/common/mod.rs uses the same.
X0 = CASES["regulation"].x0
STOP_TIME = CASES["regulation"].stop_time
STEP = COMMUNICATION_STEP
CONTROLLERS = {"synergetic": "SynergeticController", "sliding_mode": "SlidingModeController"}


def scenario(controller: str, stop_time: float) -> Scenario:
    return Scenario(controller, stop_time, step=STEP, x0=X0, reference=CASES["regulation"].reference)


@contextlib.contextmanager
def counting_calls():
    """Counts the FMU2Slave calls of the step loop per instance and function."""
    counts = collections.Counter()
    originals = {name: getattr(FMU2Slave, name) for name in ("getReal", "setReal", "doStep")}

    def wrap(name, function):
        def counted(self, *args, **kwargs):
            counts[(self.instanceName, name)] += 1
            return function(self, *args, **kwargs)

        return counted

    for name, function in originals.items():
        setattr(FMU2Slave, name, wrap(name, function))
    try:
        yield counts
    finally:
        for name, function in originals.items():
            setattr(FMU2Slave, name, function)


def quantiles(values):
    values = np.asarray(values, dtype=float)
    return {
        "n": int(values.size),
        "median": float(np.median(values)),
        "p10": float(np.quantile(values, 0.1)),
        "p90": float(np.quantile(values, 0.9)),
        "min": float(values.min()),
        "max": float(values.max()),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rust", type=Path, required=True, help="step_cost JSON (benches/step_cost.rs --json)")
    parser.add_argument("--json", type=Path, help="write the split here")
    parser.add_argument("--repeats", type=int, default=7, help="pairs of (10 s, 0 s) runs per controller")
    args = parser.parse_args()

    rust = json.loads(args.rust.read_text())
    rust_runs = {r["law"]: r for r in rust["whole_runs"]}
    results = []
    for key, fmu in CONTROLLERS.items():
        # 1. The calls fmpy makes in the loop (a 10 s run less a 0 s run)
        #    must be the calls the Rust benchmark timed.
        steps = int(round(STOP_TIME / STEP))
        with counting_calls() as counts:
            run(scenario(fmu, STOP_TIME))
        with counting_calls() as setup_counts:
            run(scenario(fmu, 0.0))
        counts.subtract(setup_counts)
        fmpy_calls = {f"{instance}.{function}": n for (instance, function), n in sorted(counts.items()) if n}
        rust_calls = collections.Counter(f"{c['fmu']}.{c['function']}" for c in rust_runs[key]["calls_per_step"])
        rust_calls = {name: n * steps for name, n in sorted(rust_calls.items())}
        if fmpy_calls != rust_calls:
            print(f"{fmu}: fmpy's calls {fmpy_calls} differ from the Rust benchmark's {rust_calls}", file=sys.stderr)
            return 1

        # 2. The loop's time under fmpy, from adjacent (10 s, 0 s) pairs.
        run(scenario(fmu, STOP_TIME))  # warm: files cached, modules loaded
        full, setup, loop = [], [], []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            run(scenario(fmu, STOP_TIME))
            t1 = time.perf_counter()
            run(scenario(fmu, 0.0))
            t2 = time.perf_counter()
            full.append(t1 - t0)
            setup.append(t2 - t1)
            loop.append((t1 - t0) - (t2 - t1))

        # 3. The split. (The Rust loop also makes one exchange at the stop
        #    time, which the difference of runs cancels: 0.01 % of it.)
        calls = sum(fmpy_calls.values())
        loop_s = statistics.median(loop)
        fmu_s = rust_runs[key]["loop_ms"]["median"] * 1e-3
        host_s = loop_s - fmu_s
        results.append(
            {
                "law": key,
                "controller": fmu,
                "steps": steps,
                "fmi_calls": calls,
                "calls": fmpy_calls,
                "run_10s_s": quantiles(full),
                "run_0s_s": quantiles(setup),
                "loop_s": quantiles(loop),
                "fmu_share_s": fmu_s,
                "host_share_s": host_s,
                "fmu_fraction": fmu_s / loop_s,
                "host_fraction": host_s / loop_s,
                "host_us_per_step": host_s / steps * 1e6,
                "host_us_per_call": host_s / calls * 1e6,
                "fmu_us_per_step": fmu_s / steps * 1e6,
            }
        )
        print(
            f"{fmu}: fmpy loop {loop_s * 1e3:.1f} ms for {steps} steps ({calls} FMI calls): "
            f"our FMUs {fmu_s * 1e3:.2f} ms ({100 * fmu_s / loop_s:.1f} %), "
            f"host {host_s * 1e3:.1f} ms ({host_s / calls * 1e6:.2f} us per call)",
            file=sys.stderr,
        )

    output = {
        "python": platform.python_version(),
        "fmpy": fmpy.__version__,
        "numpy": np.__version__,
        "repeats": args.repeats,
        "case": {"x0": X0, "stop_time": STOP_TIME, "step": STEP, "reference": "constant 0"},
        "results": results,
    }
    text = json.dumps(output, indent=2)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text + "\n")
        print(f"wrote {args.json}", file=sys.stderr)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
