"""Helpers shared by the controller and independent-model tests: the
paper's experiments and the analysis of their time series.

Closed-loop runs go through the project's own co-simulation master
(`study.closed_loop.run`), so what is tested is the real `.fmu` files driven
by fmpy. Everything here is analysis of the recorded time series (fits,
analytic solutions, chatter indicators); nothing calls the Rust laws. The
FMUs, the instances and their logs are conftest's.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

import conftest  # noqa: F401 (puts the repository root, where `study` is, on sys.path)
from study.cases import CASES
from study.closed_loop import Scenario, run

SYNERGETIC = "SynergeticController"
SLIDING_MODE = "SlidingModeController"

# The paper's initial state and references (Table 1, section 4), as the
# closed-loop SSP files carry them (declared once, src/models/closed_loop.rs).
PAPER_X0 = CASES["regulation"].x0
PAPER_SINE = CASES["tracking"].reference
REGULATION = CASES["regulation"].reference
# Large enough that the limit is never reached: the law is "unsaturated".
NO_LIMIT = 1e6

# Plant values of Table 1, as the FMUs declare them by default.
PLANT = dict(m=1.0, l=1.0, g=9.81, I=1.0, J=1.0, k=50.0)


_RUNS: dict[str, dict[str, np.ndarray]] = {}


def cached_run(controller: str, stop_time: float, **kwargs) -> dict[str, np.ndarray]:
    """`run(Scenario(...))`, memoised per argument set: several tests look at
    the same closed-loop experiment from different sides."""
    key = repr((controller, stop_time, sorted(kwargs.items())))
    if key not in _RUNS:
        _RUNS[key] = run(Scenario(controller=controller, stop_time=stop_time, **kwargs))
    return _RUNS[key]


def tracking_error(result: dict[str, np.ndarray]) -> np.ndarray:
    return result["q1"] - result["xd"]


# ---------------------------------------------------------------------------
# Fits


def log_slope(t: np.ndarray, y: np.ndarray) -> float:
    """Least-squares slope of log|y| against t."""
    return float(np.polyfit(t, np.log(np.abs(y)), 1)[0])


def decay_window(y: np.ndarray, fraction: float) -> slice:
    """From the sample where |y| peaks to the first one where it has decayed
    below `fraction` of that peak."""
    peak = int(np.argmax(np.abs(y)))
    below = np.nonzero(np.abs(y[peak:]) < fraction * abs(y[peak]))[0]
    if below.size == 0:
        raise AssertionError(f"signal never decayed below {fraction} of its peak {y[peak]:.3e}")
    return slice(peak, peak + int(below[0]))


def harmonic_fit(t: np.ndarray, y: np.ndarray, omega: float) -> tuple[complex, float]:
    """Fits y = a cos(omega t) + b sin(omega t) + c by least squares. Returns
    the complex amplitude E = a - j b (so y = Re{E exp(j omega t)} + c) and
    the largest residual."""
    basis = np.column_stack([np.cos(omega * t), np.sin(omega * t), np.ones_like(t)])
    (a, b, c), *_ = np.linalg.lstsq(basis, y, rcond=None)
    residual = float(np.max(np.abs(basis @ np.array([a, b, c]) - y)))
    return complex(a, -b), residual


def settling_time(t: np.ndarray, y: np.ndarray, band: float) -> float:
    """First time after which |y| stays below `band` until the end; inf if
    it is outside the band at the end."""
    outside = np.nonzero(np.abs(y) >= band)[0]
    if outside.size == 0:
        return float(t[0])
    if outside[-1] == len(t) - 1:
        return float("inf")
    return float(t[outside[-1] + 1])


# ---------------------------------------------------------------------------
# Theory


def cascade_matrix(T1: float, T2: float, T3: float, b: float) -> np.ndarray:
    """The closed loop of docs/DERIVATION.md §3.4 in z = (s1, psi2, psi3):
    s1' = -s1/T1, psi2' = s1 - psi2/T2, psi3' = b psi2 - psi3/T3, b = k/I."""
    return np.array([[-1.0 / T1, 0.0, 0.0], [1.0, -1.0 / T2, 0.0], [0.0, b, -1.0 / T3]])


def linear_solution(A: np.ndarray, z0, t: np.ndarray) -> np.ndarray:
    """Exact solution z(t) = expm(A t) z0 of z' = A z, one column per time.
    The matrix exponential is exact for a Jordan block too (T1 = T2)."""
    z0 = np.asarray(z0, dtype=float)
    exponentials = expm(A[None, :, :] * np.asarray(t, dtype=float)[:, None, None])  # batched over t
    return (exponentials @ z0).T


def companion(alpha1: float, alpha2: float, alpha3: float) -> np.ndarray:
    """e''' + alpha3 e'' + alpha2 e' + alpha1 e = 0 as a first-order system in
    (e, e', e'')."""
    return np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-alpha1, -alpha2, -alpha3]])


def link_acceleration(q1, q2, m=PLANT["m"], l=PLANT["l"], g=PLANT["g"], I=PLANT["I"], k=PLANT["k"]):
    """f1 = x2' of eq. (6) without disturbance."""
    return -(m * g * l / I) * np.sin(q1) - (k / I) * (q1 - q2)


# ---------------------------------------------------------------------------
# Chatter indicators, on the torque at the controller's sample instants


def torque_at_samples(result: dict[str, np.ndarray], Ts: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """The held torque once per sample period (the communication points
    that are sample instants)."""
    every = int(round(Ts / step))
    return result["time"][::every], result["tau"][::every]


def chatter_indicators(t: np.ndarray, tau: np.ndarray) -> tuple[float, float]:
    """(reversals of the torque increment per second, RMS increment in N.m)
    over the given samples. A smooth torque reverses its increment only at
    its extrema; the sampled boundary-layer instability reverses it at
    nearly every sample."""
    d = np.diff(tau)
    reversals = np.count_nonzero(np.sign(d[1:]) * np.sign(d[:-1]) < 0)
    duration = t[-1] - t[0]
    return reversals / duration, float(np.sqrt(np.mean(d**2)))
