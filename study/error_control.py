"""Accuracy of the error-controlled plant (issue 11): the built
FlexibleJoint.fmu simulated by fmpy with a relative tolerance (fmpy passes
`relative_tolerance` to fmi2SetupExperiment for co-simulation), against
scipy's DOP853 at rtol = atol = 1e-13.

The case of the issue: x0 = [0.1, 0, -0.1, 0], h = 2.5 ms, 5 s, the plant's
defaults but k, under three torques set by the host at each communication
point: held at 1 N.m, changed at every point (a smooth signal sampled there)
and held for 8 points at a time (the same signal sampled every 20 ms). The
error is the largest component of the state's error at 5 s; the state's
magnitude is its largest component at 5 s.

fmu-tests/test_error_control.py checks these figures; this module also
writes them for the benchmark report:
    .venv/bin/python -m study.error_control --json target/bench/error_control_accuracy.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu
from scipy.integrate import solve_ivp

from study.closed_loop import DIST

H = 2.5e-3
STOP = 5.0
X0 = [0.1, 0.0, -0.1, 0.0]
STIFFNESSES = [50.0, 400.0, 5000.0]
TOLERANCES = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
STEPS = round(STOP / H)
# The plant's defaults (modelDescription), written out for the reference.
M, L, G, I, J = 1.0, 1.0, 9.81, 1.0, 1.0
FMU = DIST / "FlexibleJoint.fmu"


def rhs(_t, x, k, tau):
    spring = k * (x[0] - x[2])
    return [x[1], (-M * G * L * np.sin(x[0]) - spring) / I, x[3], (spring + tau) / J]


def smooth(t):
    return np.sin(2.0 * t) + 0.5 * np.cos(7.0 * t)


# The torque the host sets at communication point n.
TORQUES = {
    "tau=1": lambda n: 1.0,
    "changing": lambda n: smooth(n * H),
    "held 8 steps": lambda n: smooth((n // 8) * 8 * H),
}


def reference(k: float, torque: str) -> np.ndarray:
    """The state at 5 s, by scipy's DOP853 at 1e-13, over each stretch of
    communication steps with the same torque."""
    value = TORQUES[torque]
    x, start = np.array(X0), 0
    for n in range(1, STEPS + 1):
        if n == STEPS or value(n) != value(start):
            span = (start * H, n * H)
            x = solve_ivp(rhs, span, x, method="DOP853", rtol=1e-13, atol=1e-13, args=(k, value(start))).y[:, -1]
            start = n
    return x


def simulate(k: float, tolerance: float | None, torque: str, fmu: Path = FMU, **options) -> np.ndarray:
    """The FMU's state at 5 s under fmpy, with `relative_tolerance=tolerance`."""
    times = np.arange(STEPS + 1) * H
    tau = [TORQUES[torque](n) for n in range(STEPS + 1)]
    signal = np.array([(t, u, 0.0) for t, u in zip(times, tau)], dtype=[("time", float), ("tau", float), ("tau_ext", float)])
    result = simulate_fmu(
        str(fmu),
        stop_time=STOP,
        output_interval=H,
        relative_tolerance=tolerance,
        start_values={"k": k, "q1_0": X0[0], "q2_0": X0[2]},
        input=signal,
        output=["q1", "dq1", "q2", "dq2"],
        **options,
    )
    if abs(result["time"][-1] - STOP) > 1e-9:
        raise RuntimeError(f"the run ended at {result['time'][-1]}, not {STOP}")
    return np.array([result[name][-1] for name in ("q1", "dq1", "q2", "dq2")])


def accuracy_rows(fmu: Path = FMU) -> list[dict]:
    rows = []
    for k in STIFFNESSES:
        for torque in TORQUES:
            exact = reference(k, torque)
            magnitude = float(np.max(np.abs(exact)))
            for tolerance in [None, *TOLERANCES]:
                error = float(np.max(np.abs(simulate(k, tolerance, torque, fmu) - exact)))
                ratio = None if tolerance is None else error / (tolerance * magnitude)
                rows.append(dict(k=k, torque=torque, tolerance=tolerance, error=error, magnitude=magnitude, ratio=ratio))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", type=Path, required=True)
    parser.add_argument("--fmu", type=Path, default=FMU)
    args = parser.parse_args()
    rows = accuracy_rows(args.fmu)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(dict(step=H, stop=STOP, x0=X0, rows=rows), indent=1) + "\n")
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
