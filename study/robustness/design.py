"""The study's design: which closed-loop runs there are, reproducibly from a seed.

A run is one controller on one of the paper's cases (study/cases.py) with the
plant's parameters k, I, J, m, l off the controller's model by relative
deviations delta in [-SPREAD, +SPREAD], a disturbance torque tau_ext on the
link (none, step, sine), and a controller sample period Ts.

- Monte Carlo ("lhs"): N Latin-hypercube samples of the five deviations
  (scipy.stats.qmc), the same samples for every controller, case,
  disturbance and Ts (common random numbers: differences between
  controllers are not sampling noise), plus the nominal point (delta = 0).
- Sensitivity ("sobol"): SALib's Saltelli/Sobol' sample (first and total
  order, N (D + 2) points) per controller and case, no disturbance, Ts = 0;
  analysed by SALib's Sobol' estimator.

Runs are grouped into tasks (one controller and case each, so a worker
keeps one set of FMU instances for the whole task); a task's id and its
runs follow from the seed and the size alone, which makes a rerun find what
is already done.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass

import numpy as np
from scipy.stats import qmc

from study.cases import CASES, CONTROLLERS

MISMATCHED = ("k", "I", "J", "m", "l")
"""Plant parameters that differ from the controller's model."""
SPREAD = 0.30
"""Largest relative deviation of a plant parameter from the model's value."""
SAMPLE_PERIODS = (0.0, 5e-3)  # [s] controller Ts: continuous, and sampled at 5 ms
DEFAULT_SEED = 14


@dataclass(frozen=True)
class Disturbance:
    """tau_ext(t) on the link [N.m]: 0 before `start`, then a step of
    `amplitude`, or amplitude sin(2 pi frequency (t - start))."""

    kind: str  # "step" or "sine"
    amplitude: float
    start: float = 0.0
    frequency: float = 0.0  # [Hz], for "sine"

    def __call__(self, time: np.ndarray) -> np.ndarray:
        on = time >= self.start
        if self.kind == "step":
            return np.where(on, self.amplitude, 0.0)
        if self.kind == "sine":
            return np.where(on, self.amplitude * np.sin(2 * np.pi * self.frequency * (time - self.start)), 0.0)
        raise ValueError(f"unknown disturbance kind {self.kind!r}")

    def describe(self) -> str:
        if self.kind == "step":
            return f"step of {self.amplitude:g} N.m at t = {self.start:g} s"
        return f"{self.amplitude:g} N.m sin(2 pi {self.frequency:g} Hz t)"


# Neither law has integral action: a constant load on the link leaves an
# error. At the nominal point 1 N.m leaves 0.16 rad (synergetic) and 0.33 rad
# (SMC), ten and twenty times the 0.015 rad band, so every run would fail;
# these amplitudes put the nominal error inside the band for both (0.006 and
# 0.013 rad for the step, about 0.01 rad for the 1 Hz vibration), so the
# mismatch decides.
DISTURBANCES: dict[str, Disturbance | None] = {
    "none": None,
    "step": Disturbance("step", 0.04, start=1.0),
    "sine": Disturbance("sine", 0.3, frequency=1.0),
}


@dataclass(frozen=True)
class Size:
    lhs_samples: int  # Monte Carlo samples per configuration (plus the nominal point)
    sobol_base: int  # SALib's N (a power of 2); N (D + 2) runs per controller and case
    runs_per_task: int


SIZES = {
    "small": Size(lhs_samples=4, sobol_base=4, runs_per_task=12),
    "full": Size(lhs_samples=512, sobol_base=128, runs_per_task=40),
}


@dataclass(frozen=True)
class RunSpec:
    run_id: str
    design: str  # "lhs" or "sobol"
    controller: str  # a key of study.cases.CONTROLLERS
    case: str  # a key of study.cases.CASES
    disturbance: str  # a key of DISTURBANCES
    Ts: float
    sample: int  # row of the design's sample matrix; -1 for the nominal point
    mismatch: tuple[float, ...]  # relative deviations, in the order of MISMATCHED


@dataclass(frozen=True)
class Task:
    task_id: str
    controller: str
    case: str
    runs: tuple[RunSpec, ...]


def sobol_problem() -> dict:
    return {
        "num_vars": len(MISMATCHED),
        "names": [f"delta_{p}" for p in MISMATCHED],
        "bounds": [[-SPREAD, SPREAD]] * len(MISMATCHED),
    }


def lhs_deviations(n: int, seed: int) -> np.ndarray:
    """n x 5 Latin-hypercube deviations in [-SPREAD, SPREAD]."""
    if n == 0:
        return np.empty((0, len(MISMATCHED)))
    unit = qmc.LatinHypercube(d=len(MISMATCHED), rng=np.random.default_rng(seed)).random(n)
    return qmc.scale(unit, [-SPREAD] * len(MISMATCHED), [SPREAD] * len(MISMATCHED))


def sobol_deviations(base: int, seed: int) -> np.ndarray:
    """SALib's sample for first- and total-order Sobol' indices: base (D + 2) rows."""
    from SALib.sample import sobol

    if base == 0:
        return np.empty((0, len(MISMATCHED)))
    return sobol.sample(sobol_problem(), base, calc_second_order=False, scramble=True, seed=seed)


def _ms(ts: float) -> str:
    return f"{1e3 * ts:g}ms"


def build_design(size: Size, seed: int = DEFAULT_SEED, controllers=None, cases=None) -> list[Task]:
    """Every task of the study, in a fixed order; `controllers`, `cases`:
    only these keys of study.cases.CONTROLLERS / CASES (default all)."""
    for name, chosen, known in (("controller", controllers, CONTROLLERS), ("case", cases, CASES)):
        unknown = set(chosen or ()) - set(known)
        if unknown:
            raise ValueError(f"unknown {name} {sorted(unknown)}: choose from {sorted(known)}")
    lhs = lhs_deviations(size.lhs_samples, seed)
    sobol = sobol_deviations(size.sobol_base, seed + 1)
    tasks = []
    for controller in [c for c in CONTROLLERS if controllers is None or c in controllers]:
        for case in [c for c in CASES if cases is None or c in cases]:
            runs = []
            for disturbance in DISTURBANCES:
                for ts in SAMPLE_PERIODS:
                    prefix = f"lhs/{controller}/{case}/{disturbance}/Ts{_ms(ts)}"
                    runs.append(RunSpec(f"{prefix}/nominal", "lhs", controller, case, disturbance, ts, -1,
                                        (0.0,) * len(MISMATCHED)))
                    runs += [RunSpec(f"{prefix}/{i:05d}", "lhs", controller, case, disturbance, ts, i,
                                     tuple(float(v) for v in row)) for i, row in enumerate(lhs)]
            prefix = f"sobol/{controller}/{case}/none/Ts0ms"
            runs += [RunSpec(f"{prefix}/{i:05d}", "sobol", controller, case, "none", 0.0, i,
                             tuple(float(v) for v in row)) for i, row in enumerate(sobol)]
            for start in range(0, len(runs), size.runs_per_task):
                chunk = tuple(runs[start:start + size.runs_per_task])
                tasks.append(Task(f"{controller}-{case}-{start // size.runs_per_task:04d}", controller, case, chunk))
    return tasks


def design_digest(tasks: list[Task]) -> str:
    """A hash of every run of the design and of what its names stand for (the
    disturbances, the cases, the controllers): a rerun in the same folder
    must have the same."""
    definitions = {
        "disturbances": {name: d and asdict(d) for name, d in DISTURBANCES.items()},
        "cases": {name: asdict(c) for name, c in CASES.items()},
        "controllers": {name: asdict(c) for name, c in CONTROLLERS.items()},
        "mismatched": MISMATCHED, "spread": SPREAD,
    }
    text = json.dumps([definitions, [[asdict(r) for r in t.runs] for t in tasks]], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]
