"""Sample-and-hold of the controllers (Ts > 0), checked against an
independent discrete-time model of the semantics docs/USING.md states:

    A sample at t_s = start + n Ts uses the inputs valid at t_s: inside a
    communication step, the inputs held over that step; at a communication
    point, the inputs the host sets at that point. The torque is then held
    until the next sample.

The host here sets inputs q1 = 0.01 cos(10 t) (and consistent velocities) at
every communication point of a grid of step h and reads the outputs, in the
two orders hosts use: Gauss-Seidel (set the inputs, then read: fmpy's
FMU2Slave masters, OMSimulator) and Jacobi (read, then set: fmpy's
simulate_fmu, libcosim). "The law" at given inputs is what a second, unsampled
(Ts = 0) instance of the same FMU answers to them, so the check is of the
sampling alone.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import fmu_file

CONTROLLERS = ("SynergeticController", "SlidingModeController")
TS = 0.010
# Wide enough that tau is never limited by these inputs (the sliding mode
# law with Gamma = 1040 would sit at the default 10 N.m), so that every
# sample shows as a change.
TAU_MAX = 1e4
DURATION = 2.0
INPUTS = ("q1", "dq1", "q2", "dq2", "xd", "dxd", "d2xd", "d3xd", "d4xd")


def inputs_at(t: float) -> list[float]:
    """The signal the host feeds: a small link oscillation, the motor
    following it, a resting reference."""
    q1, dq1 = 0.01 * math.cos(10 * t), -0.1 * math.sin(10 * t)
    return [q1, dq1, 0.9 * q1, 0.9 * dq1, 0.0, 0.0, 0.0, 0.0, 0.0]


def grid(h: float) -> np.ndarray:
    """Communication points k h, in integer steps so that they are exact."""
    return np.arange(int(round(DURATION / h)) + 1) * h


def instants_up_to(t: float) -> np.ndarray:
    return np.arange(int(math.floor(t / TS + 1e-9)) + 1) * TS


def sampled_inputs(t_s: float, points: np.ndarray) -> list[float]:
    """The inputs valid at the sample instant t_s for a host on `points`:
    those set at t_s if it is a communication point, else those set at the
    last communication point before it (held over the step)."""
    at_point = np.isclose(points, t_s, rtol=0, atol=1e-12)
    if at_point.any():
        return inputs_at(float(points[at_point][0]))
    return inputs_at(float(points[points < t_s].max()))


def expected_instant(t: float, inputs_already_set: bool) -> float:
    """The sample instant whose torque a read at the communication point t
    shows: the last instant at or before t, except that an instant at t
    itself is only sampled once its inputs are there (before that, the
    previous sample is still held; the first instant has none before it)."""
    instants = instants_up_to(t)
    if not inputs_already_set and len(instants) > 1 and math.isclose(instants[-1], t, abs_tol=1e-12):
        return float(instants[-2])
    return float(instants[-1])


class Law:
    """The controller's law at given inputs: an unsampled instance."""

    def __init__(self, make_slave, model: str):
        self.slave = make_slave(model).instantiate().initialize(Ts=0.0, tau_max=TAU_MAX)
        self.input_vrs = self.slave.refs(INPUTS)
        self.tau_vr = self.slave.refs(["tau"])

    def tau(self, inputs: list[float]) -> float:
        self.slave.fmu.setReal(self.input_vrs, inputs)
        return self.slave.fmu.getReal(self.tau_vr)[0]


def run_host(make_slave, model: str, h: float, order: str) -> tuple[np.ndarray, np.ndarray]:
    """The sampled controller on the grid of step h; tau at every point."""
    sampled = make_slave(model).instantiate()
    sampled.fmu.setupExperiment(startTime=0.0)
    sampled.fmu.enterInitializationMode()
    sampled.set(Ts=TS, tau_max=TAU_MAX)
    input_vrs, tau_vr = sampled.refs(INPUTS), sampled.refs(["tau"])
    sampled.fmu.setReal(input_vrs, inputs_at(0.0))
    sampled.fmu.exitInitializationMode()
    points = grid(h)
    taus = np.empty(len(points))
    for k, t in enumerate(points):
        if order == "gauss-seidel":
            sampled.fmu.setReal(input_vrs, inputs_at(t))
            taus[k] = sampled.fmu.getReal(tau_vr)[0]
        else:  # jacobi: read first, then set
            taus[k] = sampled.fmu.getReal(tau_vr)[0]
            sampled.fmu.setReal(input_vrs, inputs_at(t))
        if k < len(points) - 1:
            sampled.fmu.doStep(float(t), float(points[k + 1] - t))
    return points, taus


@pytest.mark.parametrize("order", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("h_ms", [1, 3, 4, 10, 25])
@pytest.mark.parametrize("model", CONTROLLERS)
def test_sampled_torque_follows_the_discrete_time_model(make_slave, model, h_ms, order):
    h = h_ms * 1e-3
    law = Law(make_slave, model)
    points, taus = run_host(make_slave, model, h, order)
    expected = np.empty(len(points))
    instant_of_point = np.empty(len(points))
    for k, t in enumerate(points):
        # At t = 0 the inputs were set in initialization mode in both orders.
        t_s = expected_instant(float(t), inputs_already_set=(order == "gauss-seidel" or k == 0))
        instant_of_point[k] = t_s
        expected[k] = law.tau(sampled_inputs(t_s, points))
    error = np.abs(taus - expected)
    worst = int(np.argmax(error))
    assert error.max() <= 1e-12, (
        f"{model} h = {h_ms} ms, {order}: at t = {points[worst]:.3f} tau = {taus[worst]!r}, "
        f"the law at the inputs sampled at {instant_of_point[worst]:.3f} is {expected[worst]!r}"
    )
    # tau changes only where the instant it shows changes: at most once per
    # period, at the first point that can show the new sample.
    changes = np.flatnonzero(np.diff(taus) != 0) + 1
    assert len(changes) >= 0.4 * DURATION / max(TS, h), f"{model}: tau hardly changes: the test sees nothing"
    for k in changes:
        assert instant_of_point[k] != instant_of_point[k - 1], (
            f"{model} h = {h_ms} ms, {order}: tau changed at t = {points[k]:.3f} between two samples"
        )
    periods = np.floor(points[changes] / TS + 1e-9)
    if h <= TS:
        assert len(np.unique(periods)) == len(periods), f"{model}: tau changed twice in one period"
    print(f"{model} h={h_ms}ms {order}: max |tau - law(sampled inputs)| = {error.max():.1e}, {len(changes)} changes")


@pytest.mark.parametrize("model", CONTROLLERS)
def test_simulate_fmu_sees_one_change_per_period(model):
    """fmpy's simulate_fmu (logging off, no tolerance, only parameters set, an input
    signal) records the outputs after each step, before it sets the next
    inputs: tau must change once per period, one point after the instant."""
    t = np.arange(0, 0.5 + 1e-9, 1e-3)
    signal = np.zeros(len(t), dtype=[("time", float)] + [(name, float) for name in INPUTS])
    signal["time"] = t
    for k, tk in enumerate(t):
        for name, value in zip(INPUTS, inputs_at(float(tk))):
            signal[name][k] = value
    result = simulate_fmu(
        str(fmu_file(model)),
        stop_time=0.5,
        output_interval=1e-3,
        start_values={"Ts": TS, "tau_max": TAU_MAX},
        input=signal,
        output=["tau"],
    )
    changes = result["time"][1:][np.diff(result["tau"]) != 0]
    periods = np.floor(changes / TS + 1e-9)
    assert len(changes) >= 40, f"{model}: {changes}"
    assert len(np.unique(periods)) == len(periods), f"{model}: tau changes twice in a period at {changes}"
    # fmpy reads at t_s before it sets the inputs of t_s, so the sample shows
    # from the next point on.
    np.testing.assert_allclose(changes, (periods * TS) + 1e-3, atol=1e-9)


@pytest.mark.parametrize("model", CONTROLLERS)
def test_sampled_state_is_restored_exactly(make_slave, model):
    """An FMU state taken between sample instants (inputs already set at an
    instant, or not yet) restores the same future."""
    h = 1e-3
    first = make_slave(model).instantiate().initialize(Ts=TS, tau_max=TAU_MAX)
    input_vrs, tau_vr = first.refs(INPUTS), first.refs(["tau"])
    for k in range(10):
        first.fmu.setReal(input_vrs, inputs_at(k * h))
        first.fmu.doStep(k * h, h)
    # At t = 0.010, an instant, before its inputs are set.
    saved = first.fmu.getFMUstate()

    def future():
        out = []
        for k in range(10, 40):
            out.append(first.fmu.getReal(tau_vr)[0])
            first.fmu.setReal(input_vrs, inputs_at(k * h))
            out.append(first.fmu.getReal(tau_vr)[0])
            first.fmu.doStep(k * h, h)
        return out

    once = future()
    first.fmu.setFMUstate(saved)
    assert future() == once
    first.fmu.freeFMUstate(saved)


@pytest.mark.parametrize("model", CONTROLLERS)
def test_log_samples_names_each_instant_once_with_its_inputs(make_slave, model):
    """The controllers' own log category logSamples (declared in the model
    description beside the exporter's) reports each sample: taken for good
    once per instant, from the inputs held over the step that holds it."""
    declared = [c.name for c in make_slave(model).extracted.model_description.logCategories]
    assert "logSamples" in declared and declared[:4] == [
        "logStatusError", "logStatusWarning", "logStatusDiscard", "logCalls"]
    h = 4e-3
    slave = make_slave(model).instantiate().initialize(Ts=TS)
    slave.fmu.setDebugLogging(True, ["logSamples"])
    input_vrs = slave.refs(INPUTS)
    points = grid(h)[:51]  # to t = 0.2 s
    for k, t in enumerate(points[:-1]):
        slave.fmu.setReal(input_vrs, inputs_at(float(t)))
        slave.fmu.getReal(slave.refs(["tau"]))
        slave.fmu.doStep(float(t), h)
    final = [r.message for r in slave.messages("logSamples") if "taken for good" in r.message]
    instants = [float(m.split("sample at t = ")[1].split(" ")[0]) for m in final]
    expected = list(instants_up_to(float(points[-1]) - 1e-9))
    np.testing.assert_allclose(instants, expected, atol=1e-12)
    # 0.01 lies inside the step from 0.008; 0.02 is a communication point.
    assert any("sample at t = 0.01 taken for good from the inputs held over the step from t = 0.008" in m
               for m in final), final[:3]
    assert any(r.message.startswith("sample at t = 0.02 from the inputs set at this point")
               for r in slave.messages("logSamples")), "the provisional sample at a communication point"
    # Off by the host's default call; the plant declares no such category.
    slave.fmu.setDebugLogging(False, [])
    slave.clear_log()
    slave.fmu.setReal(input_vrs, inputs_at(0.2))
    slave.fmu.doStep(float(points[-1]), h)
    assert not slave.messages("logSamples")
    plant = make_slave("FlexibleJoint").instantiate()
    plant.refused(plant.fmu.setDebugLogging, True, ["logSamples"]).expect("unknown log category", "logSamples")
