"""The Reference FMU against the closed-form trajectories computed here.

The point-to-point move is checked against the smooth step built and
differentiated with numpy.polynomial, not against the FMU's own Horner
scheme; the sine against its textbook derivatives.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi2 import fmi2Error
from numpy.polynomial import Polynomial

from conftest import names_as_word

OUTPUTS = ["xd", "dxd", "d2xd", "d3xd", "d4xd"]
STEP = 1e-3

# 126 tau^5 - 420 tau^6 + 540 tau^7 - 315 tau^8 + 70 tau^9.
SMOOTH_STEP = Polynomial([0, 0, 0, 0, 0, 126, -420, 540, -315, 70])

CONSTANT = {"shape": 0, "value": 0.7}
SINE = {"shape": 1, "amplitude": 0.8, "omega": 2.3, "phase": 0.4, "offset": -0.3}
MOVE = {"shape": 2, "start": 0.2, "end": -1.1, "start_time": 0.5, "duration": 2.0}


def expected(parameters: dict, t: np.ndarray) -> np.ndarray:
    """xd and its first four derivatives, one row per output."""
    t = np.asarray(t, dtype=float)
    shape = parameters["shape"]
    if shape == 0:
        return np.vstack([np.full_like(t, parameters["value"])] + [np.zeros_like(t)] * 4)
    if shape == 1:
        a, w, p, o = (parameters[k] for k in ("amplitude", "omega", "phase", "offset"))
        angle = w * t + p
        return np.vstack([
            o + a * np.sin(angle),
            a * w * np.cos(angle),
            -a * w**2 * np.sin(angle),
            -a * w**3 * np.cos(angle),
            a * w**4 * np.sin(angle),
        ])
    start, end, t0, duration = (parameters[k] for k in ("start", "end", "start_time", "duration"))
    tau = (t - t0) / duration
    # d^n/dt^n of start + (end - start) s((t - t0)/D) = (end - start) s^(n)(tau) / D^n
    # inside the move; the holds outside it.
    held = [np.where(tau >= 1, end, start).astype(float)] + [np.zeros_like(t)] * 4
    moving = [start + (end - start) * SMOOTH_STEP(tau)] + [
        (end - start) * SMOOTH_STEP.deriv(n)(tau) / duration**n for n in range(1, 5)
    ]
    inside = (tau > 0) & (tau < 1)
    return np.vstack([np.where(inside, m, h) for m, h in zip(moving, held)])


def start_reference(make_slave, extract_fmu, parameters: dict):
    slave = make_slave(extract_fmu("Reference")).instantiate()
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.fmu.setInteger(slave.refs(["shape"]), [parameters["shape"]])
    reals = {k: v for k, v in parameters.items() if k != "shape"}
    if reals:
        slave.set(**reals)
    slave.fmu.exitInitializationMode()
    return slave


def sample(slave, times) -> np.ndarray:
    """The five outputs at each of the (increasing) communication points in
    `times`, which start at 0; steps are their differences."""
    rows = []
    for n, t in enumerate(times):
        if n:
            slave.step(t - times[n - 1])
        rows.append(slave.get(*OUTPUTS))
    return np.array(rows).T


CASES_ID = {0: "constant", 1: "sine", 2: "point-to-point"}
CASES = [pytest.param(CONSTANT, id="constant"), pytest.param(SINE, id="sine"), pytest.param(MOVE, id="point-to-point")]


@pytest.mark.parametrize("parameters", CASES)
def test_outputs_equal_the_closed_form(parameters, make_slave, extract_fmu, figures):
    t = np.arange(0, 3501) * STEP  # 0 .. 3.5 s covers the whole move with holds on both sides
    got = sample(start_reference(make_slave, extract_fmu, parameters), t)
    want = expected(parameters, t)
    worst = 0.0
    for order, name in enumerate(OUTPUTS):
        scale = max(1.0, float(np.max(np.abs(want[order]))))
        error = float(np.max(np.abs(got[order] - want[order]))) / scale
        worst = max(worst, error)
        assert error < 1e-12, f"{name}: off the closed form by {error:.2e} (relative to {scale:.3g})"
    figures.record(f"Reference {CASES_ID[parameters['shape']]}: max rel dev from closed form", worst, 1e-12)


@pytest.mark.parametrize("parameters", [pytest.param(SINE, id="sine"), pytest.param(MOVE, id="point-to-point")])
def test_each_derivative_is_the_rate_of_the_output_below(parameters, make_slave, extract_fmu, figures):
    t = np.arange(0, 3501) * STEP
    got = sample(start_reference(make_slave, extract_fmu, parameters), t)
    centre = slice(1, -1)
    usable = np.ones(len(t) - 2, dtype=bool)
    if parameters["shape"] == 2:
        # The fifth derivative jumps at the ends of the move, so a central
        # difference of d3xd whose stencil straddles an end is off by
        # (jump of d5) h / 4; those two stencils are left out.
        for end in (MOVE["start_time"], MOVE["start_time"] + MOVE["duration"]):
            usable &= np.abs(t[centre] - end) > 0.5 * STEP
    worst = 0.0
    for order in range(4):
        difference = (got[order][2:] - got[order][:-2]) / (2 * STEP)
        derivative = got[order + 1][centre]
        scale = float(np.max(np.abs(derivative)))
        error = float(np.max(np.abs(difference - derivative)[usable])) / scale
        worst = max(worst, error)
        assert error < 1e-4, f"{OUTPUTS[order + 1]} is not the rate of {OUTPUTS[order]}: {error:.2e} relative"
    figures.record(f"Reference {CASES_ID[parameters['shape']]}: finite-difference rel mismatch", worst, 1e-4)


def test_point_to_point_is_continuous_at_both_ends(make_slave, extract_fmu, figures):
    # Sample just before, at and just after each end (variable communication
    # steps). Each output may change across an end only by what its next
    # derivative allows: |jump| <= 2 delta max|x^(n+1)|.
    delta = 1e-6
    t0, t1 = MOVE["start_time"], MOVE["start_time"] + MOVE["duration"]
    times = [0.0, t0 - delta, t0, t0 + delta, t1 - delta, t1, t1 + delta, t1 + 1.0]
    got = sample(start_reference(make_slave, extract_fmu, MOVE), times)
    travel, duration = MOVE["end"] - MOVE["start"], MOVE["duration"]
    grid = np.linspace(0, 1, 10001)
    next_bound = [abs(travel) * np.max(np.abs(SMOOTH_STEP.deriv(n + 1)(grid))) / duration ** (n + 1) for n in range(5)]
    worst = 0.0
    for first in (1, 4):  # indices of t0 - delta and t1 - delta
        for order, name in enumerate(OUTPUTS):
            before, at, after = got[order][first : first + 3]
            jump = max(abs(at - before), abs(after - at))
            worst = max(worst, jump)
            assert jump <= delta * next_bound[order] * 1.01 + 1e-15, (
                f"{name} jumps by {jump:.3e} at t = {times[first + 1]}, allowed {delta * next_bound[order]:.3e}"
            )
    # The holds: exactly start before the move, exactly end after it, with
    # all derivatives zero.
    assert list(got[:, 0]) == [MOVE["start"], 0, 0, 0, 0]
    assert list(got[:, -1]) == [MOVE["end"], 0, 0, 0, 0]
    figures.record("Reference point-to-point: largest change across an end in 1e-6 s", worst, None)


def test_bad_parameters_are_refused_with_a_message(make_slave, extract_fmu):
    slave = make_slave(extract_fmu("Reference")).instantiate()
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    shape_ref = slave.refs(["shape"])
    records = slave.refused(lambda: slave.fmu.setInteger(shape_ref, [3]))
    assert names_as_word(records.expect("3", status=fmi2Error).message, "shape")
    records = slave.refused(lambda: slave.set(duration=0.0))
    assert names_as_word(records.expect("0", status=fmi2Error).message, "duration")
    records = slave.refused(lambda: slave.set(amplitude=math.inf))
    assert names_as_word(records.expect(status=fmi2Error).message, "amplitude")
    # Nothing was applied; the instance is still usable: a valid move.
    assert slave.fmu.getInteger(shape_ref) == [1]
    assert slave.get1("duration") == 2.0
    slave.fmu.setInteger(shape_ref, [2])
    slave.set(duration=1.0)
    slave.fmu.exitInitializationMode()
    slave.step(0.5)
    assert slave.get1("xd") == pytest.approx(0.5, abs=1e-15)  # half way: s(1/2) = 1/2
    # After initialization: duration is tunable but still range-checked,
    # shape is fixed.
    records = slave.refused(lambda: slave.set(duration=-1.0))
    assert names_as_word(records.expect(status=fmi2Error).message, "duration")
    records = slave.refused(lambda: slave.fmu.setInteger(shape_ref, [0]))
    assert names_as_word(records.expect(status=fmi2Error).message, "shape")
    assert slave.get1("duration") == 1.0 and slave.fmu.getInteger(shape_ref) == [2]
