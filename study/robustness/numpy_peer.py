"""The peer the native master is measured against: the same closed loop,
vectorized in NumPy over the run axis, without any FMU.

Issue 24 names "the same closed loop vectorized in NumPy" as the way to
beat for batches of runs. This is it: the plant of eq. (6), the synergetic
and sliding mode laws, the reference and RK4, with the FMUs' communication
step, sub-steps and exchange (`study.closed_loop.run` without delay: at
every communication point the controller sees the plant's state and the
reference at that point, its torque is held over the step), every run of a
batch one element of each array. Each operation is written in the order
and grouping of crates/flexjoint-dynamics, so that the only differences
from the FMUs are those of the sines and cosines (NumPy's vectorized
np.sin / np.cos against glibc's sin / sincos, which may differ in the
last bit): fmu-tests/test_numpy_peer.py measures the difference.

It covers what the throughput benchmark runs (study/robustness/bench.py):
the controllers without sampling (Ts = 0), a constant or sine reference,
per-run plant parameters and initial states, an optional disturbance
tau_ext; the FMUs' checks (a non-finite state ends the run with a
discard) are left out, and a non-finite run simply stays NaN.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from functools import lru_cache

from fmpy import read_model_description

from study.closed_loop import DIST, Scenario

PLANT = ("m", "l", "g", "I", "J", "k")
"""The plant's parameters, by their FMU names."""


@lru_cache(maxsize=None)
def _starts(fmu: str) -> dict:
    """Every start value of dist/<fmu>.fmu, by name (Booleans as bool)."""
    starts = {}
    for v in read_model_description(str(DIST / f"{fmu}.fmu")).modelVariables:
        if v.start is not None:
            starts[v.name] = v.start in ("true", "1", True) if v.type == "Boolean" else float(v.start)
    return starts


def _values(fmu: str, names) -> dict:
    return {name: _starts(fmu)[name] for name in names}


@dataclass
class Batch:
    """Runs that share a controller, a reference, a step and a stop time
    and differ in the plant's parameters and initial state: arrays of
    shape (runs,) (or scalars, for every run alike)."""

    controller: str  # "SynergeticController" or "SlidingModeController"
    stop_time: float
    step: float
    x0: np.ndarray  # (runs, 4): q1, dq1, q2, dq2 at t = 0
    plant: dict  # PLANT name -> array (runs,) or scalar
    controller_parameters: dict  # the controller's FMU parameter names -> scalar
    reference: dict  # the Reference FMU's parameters (shape 0 constant, 1 sine)
    max_step: float = 1e-3  # the plant's largest RK4 sub-step
    tau_ext: np.ndarray | None = None  # (steps + 1,) held over each step, as Scenario.disturbance()

    @property
    def runs(self) -> int:
        return len(self.x0)

    @property
    def steps(self) -> int:
        return int(round(self.stop_time / self.step))


def batch_of(scenarios: list[Scenario]) -> Batch:
    """The batch of `scenarios`, which must share all but the plant's
    parameters and initial state (what the robustness study varies)."""
    first = scenarios[0]
    for s in scenarios:
        if (s.controller, s.stop_time, s.step, s.reference, s.controller_parameters) != (
                first.controller, first.stop_time, first.step, first.reference, first.controller_parameters):
            raise ValueError("the scenarios of a batch differ in more than the plant and its initial state")
    plant_defaults = _values("FlexibleJoint", PLANT)
    plant = {name: np.array([s.plant_parameters.get(name, plant_defaults[name]) for s in scenarios], dtype=float)
             for name in PLANT}
    disturbance = first.disturbance()
    return Batch(first.controller, first.stop_time, first.step, np.array([s.x0 for s in scenarios], dtype=float),
                 plant, dict(first.controller_parameters), dict(first.reference),
                 max_step=first.plant_parameters.get("max_step", _starts("FlexibleJoint")["max_step"]), tau_ext=disturbance)


def _saturate(value, limit):
    """control::saturate: NaN passes through."""
    return np.where(value > limit, limit, np.where(value < -limit, -limit, value))


class Reference:
    """control::reference::Trajectory::sample for shapes 0 and 1."""

    def __init__(self, parameters: dict):
        p = {**_values("Reference", ("shape", "value", "amplitude", "omega", "phase", "offset")), **parameters}
        self.shape = int(p["shape"])
        if self.shape not in (0, 1):
            raise ValueError(f"reference shape {self.shape}: the NumPy peer has the constant (0) and sine (1) only")
        self.p = p

    def sample(self, t: float):
        p = self.p
        if self.shape == 0:
            return p["value"], 0.0, 0.0, 0.0, 0.0
        a, omega = p["amplitude"], p["omega"]
        angle = omega * t + p["phase"]
        sin, cos = np.sin(angle), np.cos(angle)  # scalars: t is the same in every run
        omega2 = omega * omega
        return (p["offset"] + a * sin, a * omega * cos, -a * omega2 * sin, -a * omega2 * omega * cos,
                a * omega2 * omega2 * sin)


def _tracking(model, x1, x2, x3, x4, r):
    """control::tracking::TrackingErrors::new."""
    gravity, spring = model["gravity"], model["spring"]
    sin, cos = np.sin(x1), np.cos(x1)
    f1 = -gravity * sin - spring * (x1 - x3)
    df1 = -(gravity * cos + spring) * x2 + spring * x4
    xd, dxd, d2xd, d3xd, _ = r
    return sin, cos, f1, x1 - xd, x2 - dxd, f1 - d2xd, df1 - d3xd


class Synergetic:
    """control::synergetic::SynergeticController::manifolds and compute."""

    outputs = ("tau", "tau_cmd", "psi3", "psi2", "s1")

    def __init__(self, p: dict):
        self.model = _model(p)
        self.k, self.t1, self.t2, self.t3 = p["K"], p["T1"], p["T2"], p["T3"]
        self.exact, self.tau_max = bool(p["exact_tracking"]), p["tau_max"]

    def __call__(self, x1, x2, x3, x4, r):
        m, gain, t1, t2, t3 = self.model, self.k, self.t1, self.t2, self.t3
        sin, cos, f1, e1, e2, e3, e4 = _tracking(m, x1, x2, x3, x4, r)
        c0 = gain / t3
        c1 = gain - 1.0 / t3
        if self.exact:
            psi3, w, dw, ddw = e2 - gain * e1, r[2], r[3], r[4]
        else:
            psi3, w, dw, ddw = x2 - gain * e1, -r[1] / t3, -r[2] / t3, -r[3] / t3
        v = c0 * e1 + c1 * e2 + w
        spring, gravity_over_spring = m["spring"], m["gravity"] / m["spring"]
        phi2 = x1 + gravity_over_spring * sin + v / spring
        psi2 = x3 - phi2
        dphi2 = x2 * (1.0 + gravity_over_spring * cos) + (c0 * e2 + c1 * e3 + dw) / spring
        ddphi2 = (f1 * (1.0 + gravity_over_spring * cos) - gravity_over_spring * x2 * x2 * sin
                  + (c0 * e3 + c1 * e4 + ddw) / spring)
        phi1 = dphi2 - psi2 / t2
        s1 = x4 - phi1
        dphi1 = ddphi2 - (x4 - dphi2) / t2
        tau_cmd = -m["k"] * (x1 - x3) + m["J"] * (dphi1 - s1 / t1)
        return _saturate(tau_cmd, self.tau_max), tau_cmd, psi3, psi2, s1


class SlidingMode:
    """control::sliding_mode::SlidingModeController::compute."""

    outputs = ("tau", "tau_cmd", "sigma")

    def __init__(self, p: dict):
        self.model = _model(p)
        self.a1, self.a2, self.a3 = p["alpha1"], p["alpha2"], p["alpha3"]
        self.gamma, self.phi, self.tau_max = p["Gamma"], p["Phi"], p["tau_max"]
        m = self.model
        self.spring_over_motor = m["k"] / m["J"]
        self.torque_gain = m["spring"] / m["J"]

    def __call__(self, x1, x2, x3, x4, r):
        m, a1, a2, a3 = self.model, self.a1, self.a2, self.a3
        sin, cos, f1, e1, e2, e3, e4 = _tracking(m, x1, x2, x3, x4, r)
        gravity, spring = m["gravity"], m["spring"]
        spring_acceleration = self.spring_over_motor * (x1 - x3)
        f1_rate_without_torque = gravity * x2 * x2 * sin - (gravity * cos + spring) * f1 + spring * spring_acceleration
        sigma = a1 * e1 + a2 * e2 + a3 * e3 + e4
        drift = a1 * e2 + a2 * e3 + a3 * e4 + f1_rate_without_torque - r[4]
        reaching = -self.gamma * _saturate(sigma / self.phi, 1.0)
        tau_cmd = (reaching - drift) / self.torque_gain
        return _saturate(tau_cmd, self.tau_max), tau_cmd, sigma


def _model(p: dict) -> dict:
    """The controller's plant model and the coefficients of
    FlexibleJointParams::gravity_coefficient and spring_coefficient."""
    m = {name: p[name] for name in PLANT}
    m["gravity"] = m["m"] * m["g"] * m["l"] / m["I"]
    m["spring"] = m["k"] / m["I"]
    return m


LAWS = {"SynergeticController": Synergetic, "SlidingModeController": SlidingMode}
CONTROLLER_PARAMETERS = {
    "SynergeticController": (*PLANT, "K", "T1", "T2", "T3", "exact_tracking", "tau_max"),
    "SlidingModeController": (*PLANT, "alpha1", "alpha2", "alpha3", "Gamma", "Phi", "tau_max"),
}


def substeps(h: float, max_step: float) -> int:
    """physics::integrator::Rk4::substeps."""
    if h <= max_step:
        return 1
    ratio = (h / max_step) * (1.0 - 1e-12)
    return 1 if ratio <= 1.0 else int(np.ceil(ratio))


def run_batch(batch: Batch) -> dict[str, np.ndarray]:
    """Every run of `batch`, stepped together: the series of `run` (time,
    the state, the reference, the controller's outputs), each of shape
    (steps + 1, runs) (the reference and time: (steps + 1,))."""
    fmu = batch.controller
    parameters = {**_values(fmu, CONTROLLER_PARAMETERS[fmu]), **batch.controller_parameters}
    if parameters.get("Ts", 0.0) != 0.0:
        raise ValueError("the NumPy peer has the unsampled controllers only (Ts = 0)")
    law = LAWS[fmu](parameters)
    reference = Reference(batch.reference)
    runs, steps, h = batch.runs, batch.steps, batch.step
    p = {name: np.broadcast_to(np.asarray(v, dtype=float), (runs,)) for name, v in batch.plant.items()}
    mgl, k, link, motor = p["m"] * p["g"] * p["l"], p["k"], p["I"], p["J"]
    n_sub = substeps(h, batch.max_step)
    dt = h if n_sub == 1 else h / n_sub
    half, sixth = 0.5 * dt, dt / 6.0

    def derivative(x1, x2, x3, x4, tau, tau_ext):
        """physics::plant::FlexibleJointParams::derivative."""
        spring_torque = k * (x1 - x3)
        gravity_torque = mgl * np.sin(x1)
        return x2, (-gravity_torque - spring_torque + tau_ext) / link, x4, (spring_torque + tau) / motor

    x = [batch.x0[:, i].copy() for i in range(4)]
    state_log = np.empty((4, steps + 1, runs))
    output_log = np.empty((len(law.outputs), steps + 1, runs))
    reference_log = np.empty((5, steps + 1))
    disturbance = np.zeros(steps + 1) if batch.tau_ext is None else batch.tau_ext
    t = 0.0
    for n in range(steps + 1):
        r = reference.sample(t)
        u = law(*x, r)
        for i in range(4):
            state_log[i, n] = x[i]
        for i, value in enumerate(u):
            output_log[i, n] = value
        reference_log[:, n] = r
        if n == steps:
            break
        tau, tau_ext = u[0], disturbance[n]
        y = x
        for _ in range(n_sub):  # physics::integrator::Rk4::step and rk4_substep
            k1 = derivative(*y, tau, tau_ext)
            k2 = derivative(*(y[i] + half * k1[i] for i in range(4)), tau, tau_ext)
            k3 = derivative(*(y[i] + half * k2[i] for i in range(4)), tau, tau_ext)
            k4 = derivative(*(y[i] + dt * k3[i] for i in range(4)), tau, tau_ext)
            y = [y[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(4)]
        x = y
        # The Reference FMU's time after fmi2DoStep(t_n, h): t_n + h, where
        # the master's t_n is n h (not a sum of steps).
        t = n * h + h
    series = {"time": np.arange(steps + 1) * h}
    series.update(zip(("q1", "dq1", "q2", "dq2"), state_log))
    series.update(zip(("xd", "dxd", "d2xd", "d3xd", "d4xd"), reference_log))
    series.update(zip(law.outputs, output_log))
    return series
