"""The FlexibleJoint plant against eq. (6), integrated independently by scipy:

    x1' = x2
    x2' = -(m g l / I) sin x1 - (k / I)(x1 - x3) + tau_ext / I
    x3' = x4
    x4' =  (k / J)(x1 - x3) + tau / J

The reference is DOP853 at rtol 1e-12 / atol 1e-14, far more accurate than
the tolerances asserted here, so any error measured is the FMU's.
"""

import itertools

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import fmi2LastSuccessfulTime
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

STATES = ("q1", "dq1", "q2", "dq2")
# Table 1 of the paper, written out here independently of the FMU.
PAPER = dict(m=1.0, l=1.0, g=9.81, I=1.0, J=1.0, k=50.0)
X0 = dict(q1=0.3, dq1=0.5, q2=0.3, dq2=0.5)
# The same initial state as the FMU's parameters q1_0..dq2_0.
START = {f"{name}_0": value for name, value in X0.items()}


def reference(t_eval, x0, p=PAPER, tau=0.0, tau_ext=0.0):
    """Eq. (6) by scipy with constant torques; states at t_eval, shape (n, 4)."""
    m, l, g, I, J, k = (p[n] for n in ("m", "l", "g", "I", "J", "k"))

    def rhs(t, x):
        spring = k * (x[0] - x[2])
        return [x[1], (-m * g * l * np.sin(x[0]) - spring + tau_ext) / I, x[3], (spring + tau) / J]

    t_eval = np.asarray(t_eval, dtype=float)
    solution = solve_ivp(
        rhs, (t_eval[0], t_eval[-1]), [x0[n] for n in STATES], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t_eval
    )
    assert solution.success, solution.message
    return solution.y.T


def energy(x, p=PAPER):
    """E = I dq1^2/2 + J dq2^2/2 + k (q1 - q2)^2/2 + m g l (1 - cos q1)."""
    q1, dq1, q2, dq2 = np.asarray(x, dtype=float).T
    return (
        p["I"] * dq1**2 / 2
        + p["J"] * dq2**2 / 2
        + p["k"] * (q1 - q2) ** 2 / 2
        + p["m"] * p["g"] * p["l"] * (1 - np.cos(q1))
    )


def simulate(path, stop_time, **start_values):
    """fmpy.simulate_fmu in co-simulation at 1 ms; (time, states)."""
    result = fmpy.simulate_fmu(
        str(path),
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=stop_time,
        step_size=1e-3,
        output_interval=1e-3,
        start_values=start_values,
        output=list(STATES),
    )
    return result["time"], np.column_stack([result[n] for n in STATES])


def test_declared_defaults_are_the_papers(plant):
    declared = {n: float(plant.variable(n).start) for n in PAPER}
    assert declared == PAPER


# ---------------------------------------------------------------------------
# Free motion through fmpy.simulate_fmu


@pytest.fixture(scope="module")
def free_run(plant_path):
    """10 s of free motion from X0, no torque."""
    return simulate(plant_path, 10.0, **START)


def test_free_motion_matches_the_reference(free_run, figures):
    t, x = free_run
    # fmpy must have sampled every communication point of the 10 s.
    assert len(t) == 10001 and abs(t[-1] - 10.0) < 1e-9
    np.testing.assert_allclose(np.diff(t), 1e-3, rtol=1e-9)
    error = np.abs(x - reference(t, X0))
    figures.record("free motion: max |q1 - ref| over 10 s", error[:, 0].max(), 1e-7, "rad")
    figures.record("free motion: max |q2 - ref| over 10 s", error[:, 2].max(), unit="rad")
    figures.record("free motion: max |dq1 - ref| over 10 s", error[:, 1].max(), unit="rad/s")
    assert error[:, 0].max() < 1e-7
    assert error[:, 2].max() < 1e-7


def test_free_motion_conserves_energy(free_run, figures):
    t, x = free_run
    e = energy(x)
    drift = np.abs(e - e[0]).max() / e[0]
    figures.record("free motion: relative energy drift over 10 s", drift, 1e-9)
    assert drift < 1e-9
    # The motion is not trivial: energy is exchanged between the terms.
    assert np.ptp(x[:, 0]) > 0.1


# ---------------------------------------------------------------------------
# Elastic mode frequency


def measured_angular_frequency(t, y):
    """Angular frequency of an oscillation from its zero crossings: roots of
    a cubic spline through the samples, then a straight-line fit of the
    crossing times against their index (the slope is a half period)."""
    crossings = CubicSpline(t, y).roots(extrapolate=False)
    assert len(crossings) >= 10, f"only {len(crossings)} zero crossings"
    index = np.arange(len(crossings))
    half_period, _ = np.polyfit(index, crossings, 1)
    return np.pi / half_period, len(crossings)


@pytest.mark.parametrize(
    "parameters",
    [dict(k=50.0, I=1.0, J=1.0), dict(k=20.0, I=0.5, J=2.0), dict(k=120.0, I=1.5, J=0.4)],
    ids=["defaults", "k20-I0.5-J2", "k120-I1.5-J0.4"],
)
def test_elastic_mode_frequency(plant_path, figures, parameters):
    # Without gravity the motion is linear: q1 - q2 oscillates at
    # sqrt(k (1/I + 1/J)) while the centre of momentum drifts uniformly.
    t, x = simulate(plant_path, 10.0, g=0.0, q1_0=0.01, dq1_0=0.0, q2_0=0.0, dq2_0=0.0, **parameters)
    expected = np.sqrt(parameters["k"] * (1 / parameters["I"] + 1 / parameters["J"]))
    measured, n = measured_angular_frequency(t, x[:, 0] - x[:, 2])
    relative = abs(measured - expected) / expected
    print(f"{parameters}: measured {measured:.12f} rad/s over {n} crossings, expected {expected:.12f}")
    figures.record(f"elastic mode frequency rel. error ({'k={k:g} I={I:g} J={J:g}'.format(**parameters)})", relative, 1e-4)
    assert relative < 1e-4


def test_frequency_measurement_detects_a_detuned_plant(plant_path):
    # Negative control: a 1 % stiffer spring is 0.5 % faster, which the
    # measurement must resolve far beyond the 1e-4 tolerance.
    t, x = simulate(plant_path, 10.0, g=0.0, q1_0=0.01, k=50.5)
    measured, _ = measured_angular_frequency(t, x[:, 0] - x[:, 2])
    assert abs(measured - 10.0) / 10.0 > 4e-3


# ---------------------------------------------------------------------------
# Driving the slave directly: variable steps, held torques


def run_slave(slave, steps, **values):
    """Initializes with X0 and `values`, then steps through `steps`,
    recording the host's times, the states and lastSuccessfulTime."""
    start_time = values.pop("start_time", 0.0)
    slave.instantiate().initialize(start_time=start_time, **START, **values)
    times, states, last_successful = [slave.time], [slave.get(*STATES)], []
    for h in steps:
        slave.step(h)
        times.append(slave.time)
        states.append(slave.get(*STATES))
        last_successful.append(slave.fmu.getRealStatus(fmi2LastSuccessfulTime))
    slave.fmu.terminate()
    return np.array(times), np.array(states), np.array(last_successful)


STEP_SIZES = [1e-3, 2.5e-3, 0.7e-3, 0.01]


@pytest.mark.parametrize("start_time", [0.0, 3.25])
def test_variable_steps_with_constant_torques(plant, make_slave, figures, start_time):
    tau, tau_ext = 0.7, -0.3
    steps = list(itertools.islice(itertools.cycle(STEP_SIZES), 1400))  # about 5 s
    t, x, last_successful = run_slave(make_slave(plant), steps, tau=tau, tau_ext=tau_ext, start_time=start_time)
    # Time lands exactly where the host says, step after step.
    np.testing.assert_array_equal(last_successful, t[1:])
    error = np.abs(x - reference(t, X0, tau=tau, tau_ext=tau_ext))
    label = f"variable steps, tau={tau} tau_ext={tau_ext}, t0={start_time}"
    figures.record(f"{label}: max |q1 - ref|", error[:, 0].max(), 1e-7, "rad")
    print(f"{label}: max error per state {error.max(axis=0)}")
    assert error[:, 0].max() < 1e-7 and error[:, 2].max() < 1e-7
    # The torques act: the motor has moved away from the free motion.
    free = reference(t, X0)
    assert np.abs(x[:, 2] - free[:, 2]).max() > 0.01


def test_variable_steps_with_torques_changed_between_steps(plant, make_slave, figures):
    # Zero-order hold: torques set at a communication point hold until the
    # next; the reference integrates each segment with that segment's torques,
    # chaining from its own state, so the error measured is the global one.
    slave = make_slave(plant).instantiate().initialize(**START)
    rng = np.random.default_rng(7)
    x_ref = dict(X0)
    worst = 0.0
    for segment in range(400):
        tau, tau_ext = rng.uniform(-2, 2, size=2)
        slave.set(tau=tau, tau_ext=tau_ext)
        h = STEP_SIZES[segment % len(STEP_SIZES)] * (1 + segment % 3)
        t0 = slave.time
        slave.step(h)
        assert slave.fmu.getRealStatus(fmi2LastSuccessfulTime) == slave.time == t0 + h
        x_ref = dict(zip(STATES, reference([t0, t0 + h], x_ref, tau=tau, tau_ext=tau_ext)[-1]))
        x = slave.get(*STATES)
        worst = max(worst, abs(x[0] - x_ref["q1"]), abs(x[2] - x_ref["q2"]))
    print(f"{400} segments, {slave.time:.3f} s")
    figures.record("torques changed every step (ZOH), variable h: max |q - ref|", worst, 1e-7, "rad")
    assert worst < 1e-7


def test_max_step_controls_the_error(plant, make_slave, figures):
    # At a 50 ms communication step the internal RK4 sub-step is what sets
    # the accuracy: max_step 1e-3 (50 sub-steps) vs 1e-2 (5 sub-steps).
    steps = [0.05] * 100
    errors = {}
    for max_step in (1e-3, 1e-2):
        t, x, _ = run_slave(make_slave(plant), steps, max_step=max_step, tau=0.7, tau_ext=-0.3)
        errors[max_step] = np.abs(x - reference(t, X0, tau=0.7, tau_ext=-0.3))[:, 0].max()
        figures.record(f"h = 50 ms, max_step = {max_step:g}: max |q1 - ref|", errors[max_step], unit="rad")
    ratio = errors[1e-2] / errors[1e-3]
    figures.record("error ratio max_step 1e-2 / 1e-3 (RK4 order 4 predicts ~1e4)", ratio)
    assert errors[1e-3] < 1e-7
    # Fourth order: ten times smaller sub-steps, about 1e4 times smaller error.
    assert ratio > 1e3


@pytest.mark.parametrize("tau, tau_ext", [(0.5, 0.0), (-1.2, 0.4)])
def test_energy_balance_with_torque(plant_path, figures, tau, tau_ext):
    # dE/dt = tau dq2 + tau_ext dq1, so with constant torques
    # E(t) - E(0) = tau (q2(t) - q2(0)) + tau_ext (q1(t) - q1(0)) exactly.
    t, x = simulate(plant_path, 10.0, tau=tau, tau_ext=tau_ext, **START)
    gained = energy(x) - energy(x[0])
    work = tau * (x[:, 2] - x[0, 2]) + tau_ext * (x[:, 0] - x[0, 0])
    scale = energy(x).max()
    mismatch = np.abs(gained - work).max() / scale
    # The same balance as a quadrature of the power (trapezoid, O(h^2)).
    power = tau * x[:, 3] + tau_ext * x[:, 1]
    quadrature = np.concatenate([[0.0], np.cumsum((power[1:] + power[:-1]) / 2 * np.diff(t))])
    quadrature_mismatch = np.abs(gained - quadrature).max() / scale
    figures.record(f"energy balance tau={tau} tau_ext={tau_ext}: max |dE - W| / max E", mismatch, 1e-9)
    figures.record(f"energy balance tau={tau} tau_ext={tau_ext}: vs trapezoid of the power", quadrature_mismatch, 1e-5)
    assert np.abs(work).max() > 0.1 * scale, "the torque did too little work to test anything"
    assert mismatch < 1e-9
    assert quadrature_mismatch < 1e-5
