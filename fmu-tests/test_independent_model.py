"""The FMU co-simulation against an independent model of the same loop.

Plant (eq. 6), reference, the synergetic law (both outer manifolds) and the
sliding mode law are re-implemented here from the formulas in
docs/DERIVATION.md, in plain Python; nothing calls the Rust
code. The loop uses the co-simulation's discrete-time semantics: at each
1 ms communication point the torque is computed from the state and the
reference there (or, with Ts > 0, only at multiples of Ts), limited to
+-tau_max and held constant over the step, while the plant is integrated by
its own classical RK4 with 10 sub-steps per communication step (the plant
FMU uses one 1 ms RK4 step; that integrator is in turn checked against
scipy's DOP853 at tight tolerances below).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from controller_helpers import (
    PAPER_SINE,
    PAPER_X0,
    PLANT,
    REGULATION,
    SLIDING_MODE,
    SYNERGETIC,
    cached_run,
)

STEP = 1e-3
SUBSTEPS = 10


# ---------------------------------------------------------------------------
# The independent model


@dataclass(frozen=True)
class Model:
    """Physical parameters (of the plant, or of the plant a law assumes)."""

    m: float = PLANT["m"]
    l: float = PLANT["l"]
    g: float = PLANT["g"]
    I: float = PLANT["I"]
    J: float = PLANT["J"]
    k: float = PLANT["k"]

    @property
    def a(self) -> float:  # m g l / I
        return self.m * self.g * self.l / self.I

    @property
    def b(self) -> float:  # k / I = d f1 / d x3
        return self.k / self.I


def plant_rhs(x, tau, p: Model):
    """Eq. (6): x1' = x2, x2' = -(mgl/I) sin x1 - (k/I)(x1 - x3),
    x3' = x4, x4' = (k/J)(x1 - x3) + tau/J."""
    x1, x2, x3, x4 = x
    spring = x1 - x3
    return (x2, -p.a * math.sin(x1) - p.b * spring, x4, (p.k * spring + tau) / p.J)


def rk4_step(x, tau, h, p: Model, substeps=SUBSTEPS):
    """Classical RK4 over h in `substeps` equal sub-steps, tau held."""
    dt = h / substeps
    for _ in range(substeps):
        k1 = plant_rhs(x, tau, p)
        k2 = plant_rhs([xi + 0.5 * dt * ki for xi, ki in zip(x, k1)], tau, p)
        k3 = plant_rhs([xi + 0.5 * dt * ki for xi, ki in zip(x, k2)], tau, p)
        k4 = plant_rhs([xi + dt * ki for xi, ki in zip(x, k3)], tau, p)
        x = [xi + dt / 6.0 * (a + 2 * b + 2 * c + d) for xi, a, b, c, d in zip(x, k1, k2, k3, k4)]
    return x


def dop853_step(x, tau, h, p: Model):
    """The same step by scipy's DOP853 at tight tolerances."""
    sol = solve_ivp(lambda _t, y: plant_rhs(y, tau, p), (0.0, h), x, method="DOP853", rtol=1e-12, atol=1e-14)
    return list(sol.y[:, -1])


def reference_sample(reference: dict, t: float):
    """xd and its first four derivatives (constant or sine)."""
    if reference["shape"] == 0:
        return (reference["value"], 0.0, 0.0, 0.0, 0.0)
    A, w = reference.get("amplitude", 1.0), reference.get("omega", 0.5)
    phase, offset = reference.get("phase", 0.0), reference.get("offset", 0.0)
    s, c = math.sin(w * t + phase), math.cos(w * t + phase)
    return (offset + A * s, A * w * c, -A * w**2 * s, -A * w**3 * c, A * w**4 * s)


def clamp(value, limit):
    return max(-limit, min(limit, value))


def tau_synergetic(x, r, gains: dict, p: Model, exact_tracking: bool) -> float:
    """docs/DERIVATION.md §3, `tau_adar` (variant A: paper, B: exact tracking)."""
    K, T1, T2, T3 = gains["K"], gains["T1"], gains["T2"], gains["T3"]
    x1, x2, x3, x4 = x
    r0, r1, r2, r3, r4 = r
    A_G, B_K = p.a, p.b
    c0 = K / T3
    c1 = K - 1.0 / T3
    w, w1, w2 = (r2, r3, r4) if exact_tracking else (-r1 / T3, -r2 / T3, -r3 / T3)
    e1, e2 = x1 - r0, x2 - r1
    f1 = -A_G * math.sin(x1) - B_K * (x1 - x3)
    e3 = f1 - r2
    df1 = -(A_G * math.cos(x1) + B_K) * x2 + B_K * x4
    e4 = df1 - r3
    v = c0 * e1 + c1 * e2 + w
    phi2 = x1 + (A_G / B_K) * math.sin(x1) + v / B_K
    psi2 = x3 - phi2
    dphi2 = x2 * (1 + (A_G / B_K) * math.cos(x1)) + (c0 * e2 + c1 * e3 + w1) / B_K
    ddphi2 = f1 * (1 + (A_G / B_K) * math.cos(x1)) - (A_G / B_K) * x2**2 * math.sin(x1) + (c0 * e3 + c1 * e4 + w2) / B_K
    phi1 = dphi2 - psi2 / T2
    s1 = x4 - phi1
    dphi1 = ddphi2 - (x4 - dphi2) / T2
    return -p.k * (x1 - x3) + p.J * dphi1 - (p.J / T1) * s1


def tau_sliding_mode(x, r, gains: dict, p: Model) -> float:
    """docs/DERIVATION.md §4."""
    a1, a2, a3, Gamma, Phi = (gains[n] for n in ("alpha1", "alpha2", "alpha3", "Gamma", "Phi"))
    x1, x2, x3, x4 = x
    r0, r1, r2, r3, r4 = r
    A_G, B_K = p.a, p.b
    e1, e2 = x1 - r0, x2 - r1
    f1 = -A_G * math.sin(x1) - B_K * (x1 - x3)
    e3 = f1 - r2
    e4 = -(A_G * math.cos(x1) + B_K) * x2 + B_K * x4 - r3
    sigma = a1 * e1 + a2 * e2 + a3 * e3 + e4
    sat = min(1.0, max(-1.0, sigma / Phi))
    return (p.I * p.J / p.k) * (
        -Gamma * sat - a1 * e2 - a2 * e3 - a3 * e4 - A_G * x2**2 * math.sin(x1) + (A_G * math.cos(x1) + B_K) * f1 + r4
    ) - p.k * (x1 - x3)


SYNERGETIC_DEFAULTS = {"K": -31.0, "T1": 0.2, "T2": 0.2, "T3": 0.3}
SLIDING_MODE_DEFAULTS = {"alpha1": 27.0, "alpha2": 27.0, "alpha3": 9.0, "Gamma": 1040.0, "Phi": 1.0}


@dataclass
class Case:
    controller: str
    stop_time: float
    reference: dict
    parameters: dict = field(default_factory=dict)  # controller FMU parameters

    def law(self):
        """torque(x, r) for these parameters, and the sample period."""
        model_keys = {"m", "l", "g", "I", "J", "k"}
        assumed = Model(**{k: v for k, v in self.parameters.items() if k in model_keys})
        tau_max = self.parameters.get("tau_max", 10.0)
        if self.controller == SYNERGETIC:
            gains = {**SYNERGETIC_DEFAULTS, **{k: v for k, v in self.parameters.items() if k in SYNERGETIC_DEFAULTS}}
            exact = bool(self.parameters.get("exact_tracking", False))
            law = lambda x, r: clamp(tau_synergetic(x, r, gains, assumed, exact), tau_max)  # noqa: E731
        else:
            gains = {**SLIDING_MODE_DEFAULTS, **{k: v for k, v in self.parameters.items() if k in SLIDING_MODE_DEFAULTS}}
            law = lambda x, r: clamp(tau_sliding_mode(x, r, gains, assumed), tau_max)  # noqa: E731
        return law, self.parameters.get("Ts", 0.0)


def simulate(case: Case, x0=PAPER_X0, plant=Model(), integrate=rk4_step, stop_time=None):
    """The loop with the co-simulation's semantics; returns (t, q1, tau)."""
    law, Ts = case.law()
    every = max(1, int(round(Ts / STEP)))  # communication steps per sample
    steps = int(round((case.stop_time if stop_time is None else stop_time) / STEP))
    x, tau = list(x0), 0.0
    q1, torque = np.empty(steps + 1), np.empty(steps + 1)
    for n in range(steps + 1):
        if n % every == 0:
            tau = law(x, reference_sample(case.reference, n * STEP))
        q1[n], torque[n] = x[0], tau
        if n < steps:
            x = integrate(x, tau, STEP, plant)
    return np.arange(steps + 1) * STEP, q1, torque


CASES = {
    "SMC regulation": Case(SLIDING_MODE, 5.0, REGULATION),
    "SMC tracking": Case(SLIDING_MODE, 10.0, PAPER_SINE),
    "SMC tracking, Ts=2ms Phi=2.08": Case(SLIDING_MODE, 5.0, PAPER_SINE, {"Ts": 0.002, "Phi": 2.08}),
    "synergetic A regulation": Case(SYNERGETIC, 5.0, REGULATION),
    "synergetic A tracking": Case(SYNERGETIC, 10.0, PAPER_SINE),
    "synergetic B tracking": Case(SYNERGETIC, 10.0, PAPER_SINE, {"exact_tracking": True}),
    # The law's model differs from the plant: checks that the controller's
    # model parameters enter the law as the formulas say.
    "synergetic A tracking, k_model=40": Case(SYNERGETIC, 10.0, PAPER_SINE, {"k": 40.0}),
    "SMC regulation, k_model=40": Case(SLIDING_MODE, 5.0, REGULATION, {"k": 40.0}),
}


@pytest.mark.parametrize("name", list(CASES))
def test_co_simulation_agrees_with_the_independent_model(name, figures):
    case = CASES[name]
    fmu = cached_run(case.controller, case.stop_time, x0=PAPER_X0, reference=case.reference, controller_parameters=case.parameters)
    t, q1, tau = simulate(case)
    assert np.allclose(fmu["time"], t, rtol=0, atol=1e-9)
    q1_difference = float(np.max(np.abs(fmu["q1"] - q1)))
    tau_difference = float(np.max(np.abs(fmu["tau"] - tau)))
    figures.record(f"independent model vs FMU, {name}: max |dq1|", q1_difference, 1e-4, "rad")
    print(f"{name}: max |tau difference| = {tau_difference:.2e} N.m")
    # Both are far from trivial: the loop moved, so agreement means something.
    assert np.ptp(q1) > 0.1
    assert q1_difference < 1e-4, f"{name}: q1 differs by up to {q1_difference:.3e} rad"


def test_independent_integrator_matches_dop853(figures):
    # The test's own RK4 loop against the same loop with scipy's DOP853 per
    # step (rtol 1e-12), over the sliding mode tracking transient, which
    # starts at the torque limit and crosses the boundary layer's kink.
    case = CASES["SMC tracking"]
    _, q1_rk4, _ = simulate(case, stop_time=2.0)
    _, q1_dop, _ = simulate(case, stop_time=2.0, integrate=dop853_step)
    difference = float(np.max(np.abs(q1_rk4 - q1_dop)))
    figures.record("independent RK4x10 vs DOP853 (2 s), max |dq1|", difference, 1e-9, "rad")
    assert difference < 1e-9
