"""The two controller FMUs in closed loop with the plant, against the theory
of docs/DERIVATION.md §3-§4, plus their parameter and input checks.

Closed loops run through `study.closed_loop.run` (Reference -> controller
-> FlexibleJoint, 1 ms communication step, torque computed at each
communication point and held over the step). Expected values come from the
theory (analytic solutions of the designed linear error dynamics, the
steady-state formula) never from recorded trajectories.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi2 import fmi2Error
from scipy.optimize import minimize_scalar

from conftest import names_as_word
from controller_helpers import (
    NO_LIMIT,
    PAPER_SINE,
    PAPER_X0,
    PLANT,
    REGULATION,
    SLIDING_MODE,
    SYNERGETIC,
    cached_run,
    cascade_matrix,
    chatter_indicators,
    companion,
    decay_window,
    harmonic_fit,
    link_acceleration,
    linear_solution,
    log_slope,
    settling_time,
    torque_at_samples,
    tracking_error,
)

STEP = 1e-3
K_GAIN = -31.0  # the synergetic default K
OMEGA = PAPER_SINE["omega"]
STATE = ["q1", "dq1", "q2", "dq2"]
REFERENCE = ["xd", "dxd", "d2xd", "d3xd", "d4xd"]


# ---------------------------------------------------------------------------
# Synergetic controller: the designed cascade


@pytest.mark.parametrize(
    "T1, T2, T3",
    [
        pytest.param(0.2, 0.2, 0.3, id="paper-T1=T2-Jordan"),
        pytest.param(0.1, 0.2, 0.3, id="distinct"),
    ],
)
def test_synergetic_manifolds_follow_the_linear_cascade(T1, T2, T3, figures):
    # Without the torque limit the closed loop in (s1, psi2, psi3) is linear
    # and triangular (docs/DERIVATION.md §3.4); its exact solution from the
    # measured initial values is expm(A t) z0 (exact also for the Jordan
    # block that T1 = T2 gives).
    gains = {"T1": T1, "T2": T2, "T3": T3, "tau_max": NO_LIMIT}
    r = cached_run(SYNERGETIC, 3.0, x0=PAPER_X0, reference=REGULATION, controller_parameters=gains)
    t = r["time"]
    assert np.array_equal(r["tau"], r["tau_cmd"]), "the torque limit must be inactive in this experiment"
    z = np.vstack([r["s1"], r["psi2"], r["psi3"]])
    b = PLANT["k"] / PLANT["I"]
    predicted = linear_solution(cascade_matrix(T1, T2, T3, b), z[:, 0], t)
    if T1 == T2:
        # The Jordan block in closed form: psi2 = (psi2(0) + s1(0) t) exp(-t/T2).
        jordan = (z[1, 0] + z[0, 0] * t) * np.exp(-t / T2)
        assert np.allclose(predicted[1], jordan, rtol=1e-12, atol=1e-14)

    # The torque is held over each 1 ms step, which perturbs the cascade by
    # O(h) through the slower modes (psi3 ~ exp(-t/T3), e1): relative to a
    # faster signal this perturbation grows, so each signal is compared
    # while it is above 5 % of its peak, where the hold error is < 1 %.
    label = f"T=({T1},{T2},{T3})"
    for i, name in enumerate(["s1", "psi2", "psi3"]):
        w = slice(0, decay_window(predicted[i], 0.05).stop)
        deviation = np.max(np.abs(z[i, w] - predicted[i, w]) / np.abs(predicted[i, w]))
        figures.record(f"synergetic {label} {name} vs cascade, max rel dev", deviation, 0.02)
        assert deviation < 0.02, f"{name} leaves the analytic cascade solution by {deviation:.2%}"

    # s1 alone: s1 = s1(0) exp(-t/T1), so log|s1| has slope -1/T1.
    w = decay_window(r["s1"], 0.05)
    slope = log_slope(t[w], r["s1"][w])
    relative = abs(slope * T1 + 1.0)
    print(f"{label}: log slope of |s1| over [{t[w][0]:.3f}, {t[w][-1]:.3f}] s = {slope:.4f}/s (theory {-1 / T1:.4f})")
    figures.record(f"synergetic {label} s1 log-slope rel err", relative, 0.02)
    assert relative < 0.02, f"s1 decays at {slope:.4f}/s, expected {-1 / T1:.4f}/s"


@pytest.mark.parametrize("controller", [SYNERGETIC, SLIDING_MODE])
def test_regulation_enters_and_stays_in_band(controller, figures):
    # Default 10 N.m limit, the paper's initial state, 10 s.
    band, stop = 0.015, 10.0
    r = cached_run(controller, stop, x0=PAPER_X0, reference=REGULATION)
    settle = settling_time(r["time"], r["q1"], band)
    figures.record(f"{controller} regulation settling time |q1|<{band}", settle, None, "s")
    assert np.max(np.abs(r["tau"])) <= 10.0 + 1e-12, "torque limit violated"
    assert settle < stop - 2.0, f"|q1| is not inside {band} rad for the last 2 s (settles at {settle} s)"
    assert abs(r["q1"][-1]) < 1e-3, f"q1 = {r['q1'][-1]} at {stop} s: regulation does not converge"


# ---------------------------------------------------------------------------
# Tracking sin(0.5 t)


def test_paper_manifold_tracking_lags_with_the_predicted_error(figures, extract_fmu):
    # Variant A: e1' = K e1 - xd' (docs/DERIVATION.md §3.5), so for xd = sin(w t)
    # the steady state is e1 = Re{E exp(j w t)}, E = -w / (j w - K), of
    # amplitude w / sqrt(w^2 + K^2) = 0.01613 rad with the default K.
    assert float(extract_fmu(SYNERGETIC).variable("K").start) == K_GAIN
    r = cached_run(SYNERGETIC, 20.0, x0=PAPER_X0, reference=PAPER_SINE, controller_parameters={"exact_tracking": False})
    t, e = r["time"], tracking_error(r)
    last = t >= 10.0
    measured, residual = harmonic_fit(t[last], e[last], OMEGA)
    theory = -OMEGA / (1j * OMEGA - K_GAIN)
    amplitude_theory = OMEGA / math.hypot(OMEGA, K_GAIN)
    assert abs(abs(theory) - amplitude_theory) < 1e-15
    amplitude_peak = np.max(np.abs(e[last]))
    relative = abs(abs(measured) - amplitude_theory) / amplitude_theory
    phase_error = abs(np.angle(measured / theory))
    print(
        f"paper manifold: steady error amplitude {abs(measured):.6f} rad (fit), {amplitude_peak:.6f} rad (peak), "
        f"theory {amplitude_theory:.6f}; phase off by {phase_error:.2e} rad; fit residual {residual:.1e}"
    )
    figures.record("synergetic A tracking error amplitude", abs(measured), None, "rad")
    figures.record("synergetic A amplitude rel err vs w/sqrt(w2+K2)", relative, 0.02)
    assert relative < 0.02
    assert abs(amplitude_peak - amplitude_theory) / amplitude_theory < 0.02
    # The error is the predicted lag, not some other 0.016 rad wave: its
    # phase (atan(w/|K|) = 0.016 rad from -cos) is right to 5 mrad.
    assert phase_error < 5e-3, f"phase of the error off by {phase_error} rad"
    # It never settles in the paper's 0.015 rad band.
    assert amplitude_peak > 0.015


def test_exact_tracking_removes_the_lag(figures):
    r = cached_run(SYNERGETIC, 20.0, x0=PAPER_X0, reference=PAPER_SINE, controller_parameters={"exact_tracking": True})
    e = tracking_error(r)[r["time"] >= 10.0]
    worst = float(np.max(np.abs(e)))
    figures.record("synergetic B max tracking error, last 10 s", worst, 1e-3, "rad")
    assert worst < 1e-3


def test_sliding_mode_error_on_the_surface_obeys_the_designed_cubic(figures):
    # A clean experiment: plant at rest, xd = 0.1 constant, no torque limit.
    # sigma(0) = alpha1 (0 - 0.1); the reaching phase ends within a few ms
    # (Gamma = 1040). From then on sigma ~ 0, so e1''' + alpha3 e1'' +
    # alpha2 e1' + alpha1 e1 = 0, i.e. (s + 3)^3 with the defaults. Its exact
    # solution from e1, e1', e1'' measured at that instant must match.
    alpha = (27.0, 27.0, 9.0)
    r = cached_run(
        SLIDING_MODE, 5.0, x0=(0.0, 0.0, 0.0, 0.0), reference={"shape": 0, "value": 0.1},
        controller_parameters={"tau_max": NO_LIMIT},
    )
    t, sigma = r["time"], r["sigma"]
    assert np.isclose(sigma[0], -alpha[0] * 0.1, rtol=1e-12), f"sigma(0) = {sigma[0]}"
    on_surface = np.abs(sigma) < 1e-3 * abs(sigma[0])
    n0 = int(np.argmax(on_surface))
    assert on_surface[n0] and np.all(on_surface[n0:]), "sigma does not reach and stay at ~0"
    e1 = tracking_error(r)
    e2 = r["dq1"] - r["dxd"]
    e3 = link_acceleration(r["q1"], r["q2"]) - r["d2xd"]  # e1'' from the plant equations
    window = slice(n0, None)
    tau = t[window] - t[n0]
    predicted = linear_solution(companion(*alpha), [e1[n0], e2[n0], e3[n0]], tau)[0]
    deviation = np.max(np.abs(e1[window] - predicted)) / np.max(np.abs(e1[window]))
    print(f"reaching phase over at t = {t[n0] * 1e3:.0f} ms, sigma then {sigma[n0]:.2e}")
    figures.record("SMC e1 vs (s+3)^3 solution, max dev / max|e1|", deviation, 0.01)
    assert deviation < 0.01

    # The same from the other side: fit e1 = (c0 + c1 tau + c2 tau^2) exp(lam tau)
    # with lam free (for each lam the c's are a linear least-squares fit);
    # the triple root is -3.
    def misfit(lam):
        basis = np.column_stack([tau**p * np.exp(lam * tau) for p in range(3)])
        coefficients, *_ = np.linalg.lstsq(basis, e1[window], rcond=None)
        return float(np.sum((basis @ coefficients - e1[window]) ** 2))

    lam = minimize_scalar(misfit, bounds=(-20.0, -0.1), method="bounded", options={"xatol": 1e-8}).x
    print(f"fitted triple decay rate {lam:.5f}/s")
    figures.record("SMC fitted triple decay rate rel err vs -3", abs(lam + 3.0) / 3.0, 0.02)
    assert abs(lam + 3.0) / 3.0 < 0.02, f"fitted decay rate {lam}"


# ---------------------------------------------------------------------------
# Sampled sliding mode control: Phi against Gamma Ts / 2

GAMMA = 1040.0

# (Ts, Phi): on each side of Phi* = Gamma Ts / 2 (1.04 at 2 ms, 2.6 at 5 ms),
# one pair far from it and one close to it.
SAMPLED_CASES = [
    (0.002, 0.5, True),
    (0.002, 0.9, True),
    (0.002, 1.2, False),
    (0.002, 2.08, False),
    (0.005, 1.0, True),
    (0.005, 2.3, True),
    (0.005, 2.9, False),
    (0.005, 5.2, False),
]


@pytest.mark.parametrize(
    "Ts, Phi, chatters",
    [
        pytest.param(Ts, Phi, c, id=f"Ts={Ts * 1e3:.0f}ms-Phi={Phi}-{'chatters' if c else 'clean'}")
        for Ts, Phi, c in SAMPLED_CASES
    ],
)
def test_sampled_sliding_mode_chatters_only_below_half_gamma_ts(Ts, Phi, chatters, figures):
    assert chatters == (Phi < GAMMA * Ts / 2), "test table inconsistent with the theory"
    # Tracking keeps the torque well away from zero, so a clean loop's
    # torque increments are not round-off noise.
    r = cached_run(
        SLIDING_MODE, 4.0, step=STEP, x0=PAPER_X0, reference=PAPER_SINE,
        controller_parameters={"Ts": Ts, "Phi": Phi},
    )
    t, tau = torque_at_samples(r, Ts, STEP)
    second_half = t >= 2.0
    reversals, rms_increment = chatter_indicators(t[second_half], tau[second_half])
    label = f"SMC Ts={Ts * 1e3:.0f}ms Phi={Phi} (Gamma Ts/Phi={GAMMA * Ts / Phi:.2f})"
    figures.record(f"{label} dtau reversals", reversals, None, "1/s")
    figures.record(f"{label} RMS dtau", rms_increment, None, "N.m")
    # Thresholds: a smooth torque reverses its increment only at its extrema;
    # with the sliding poles at -3 (real) and a 0.08 Hz reference that is at
    # most a few per second. Inside an unstable layer sigma[n+1] ~ (1 -
    # Gamma Ts/Phi) sigma[n] alternates sign, reversing the increment at
    # nearly every sample (1/Ts per second). 10 % of the sample rate (50/s at
    # 2 ms, 20/s at 5 ms) separates the two; an increment RMS above 1 % of
    # the 10 N.m limit (0.1 N.m) says the reversals are not round-off.
    reversal_threshold = 0.1 / Ts
    is_chattering = reversals > reversal_threshold and rms_increment > 0.1
    is_clean = reversals < reversal_threshold and rms_increment < 0.1
    assert is_chattering or is_clean, f"ambiguous: {reversals:.0f} reversals/s, RMS dtau {rms_increment:.3g} N.m"
    assert is_chattering == chatters, (
        f"{label}: {reversals:.0f} reversals/s (threshold {reversal_threshold:.0f}), RMS dtau {rms_increment:.3g} N.m; "
        f"expected {'chatter' if chatters else 'no chatter'}"
    )


# ---------------------------------------------------------------------------
# Sample-and-hold semantics


@pytest.mark.parametrize("controller", [SYNERGETIC, SLIDING_MODE])
def test_sampled_controller_holds_its_outputs_between_samples(controller, extract_fmu, make_slave):
    # Ts = 5 ms on a 1 ms communication grid. A second, continuous (Ts = 0)
    # instance of the same controller is fed the same inputs: at a sample
    # instant the held value must equal what the law gives there, and
    # between instants nothing may change although the inputs do. (The SMC
    # with Phi = 1 chatters at Ts = 5 ms; the hold semantics are the same.)
    Ts, period = 0.005, 5
    outputs = ["tau", "tau_cmd", "s1", "psi2", "psi3"] if controller == SYNERGETIC else ["tau", "tau_cmd", "sigma"]
    plant = make_slave(extract_fmu("FlexibleJoint")).instantiate()
    reference = make_slave(extract_fmu("Reference")).instantiate()
    sampled = make_slave(extract_fmu(controller)).instantiate()
    shadow = make_slave(extract_fmu(controller)).instantiate()
    plant.initialize(**{f"{name}_0": value for name, value in zip(STATE, PAPER_X0)})
    reference.initialize()  # default: sin(0.5 t)
    sampled.initialize(Ts=Ts)
    shadow.initialize(Ts=0.0)
    held, continuous = [], []
    for n in range(1001):
        inputs = dict(zip(STATE + REFERENCE, plant.get(*STATE) + reference.get(*REFERENCE)))
        sampled.set(**inputs)
        shadow.set(**inputs)
        held.append(sampled.get(*outputs))
        continuous.append(shadow.get(*outputs))
        plant.set(tau=held[-1][0])
        for slave in (plant, reference, sampled, shadow):
            slave.step(STEP)
    held, continuous = np.array(held), np.array(continuous)
    n = np.arange(len(held))
    at_sample = n % period == 0
    # At sample instants: the law evaluated with the inputs present then.
    np.testing.assert_allclose(held[at_sample], continuous[at_sample], rtol=1e-13, atol=1e-13)
    # Between them: exactly the value of the last sample.
    last_sample = (n // period) * period
    np.testing.assert_array_equal(held, held[last_sample])
    # And the law really is re-sampled: the unlimited torque changes at
    # (almost) every instant of this transient, so the hold is not a frozen
    # output. (The applied tau may repeat itself at the +-10 N.m limit.)
    changed = np.nonzero(np.any(np.diff(held, axis=0) != 0, axis=1))[0] + 1
    assert np.all(changed % period == 0), f"outputs changed between samples at n = {changed[changed % period != 0][:5]}"
    command_changed = np.count_nonzero(np.diff(held[at_sample, 1]) != 0)
    assert command_changed >= 0.95 * (np.count_nonzero(at_sample) - 1), f"tau_cmd changed at only {command_changed} samples"
    print(f"{controller}: tau_cmd changed at {command_changed} of {np.count_nonzero(at_sample) - 1} sample instants, never between")


# ---------------------------------------------------------------------------
# Model mismatch


@pytest.mark.parametrize("controller", [SYNERGETIC, SLIDING_MODE])
def test_model_mismatch_changes_the_loop_but_regulation_converges(controller, figures):
    # The law believes k = 40 N.m/rad; the plant has 50. x = 0 is still an
    # equilibrium of the loop, and it still attracts, more slowly.
    matched = cached_run(controller, 10.0, x0=PAPER_X0, reference=REGULATION)
    mismatched = cached_run(controller, 10.0, x0=PAPER_X0, reference=REGULATION, controller_parameters={"k": 40.0})
    t, q1 = mismatched["time"], mismatched["q1"]
    difference = float(np.max(np.abs(q1 - matched["q1"])))
    early, late = np.abs(q1[(t >= 4) & (t < 6)]).max(), np.abs(q1[t >= 8]).max()
    settle = settling_time(t, q1, 0.015)
    figures.record(f"{controller} k_model=40: max |q1 - q1(matched)|", difference, None, "rad")
    figures.record(f"{controller} k_model=40: max |q1| over [8,10] s", late, None, "rad")
    figures.record(f"{controller} k_model=40: settling time |q1|<0.015", settle, None, "s")
    assert difference > 1e-2, "the controller's k has no visible effect"
    assert late < 0.015 and late < 0.5 * early, f"no convergence: max|q1| {early:.3g} on [4,6] s, {late:.3g} on [8,10] s"


# ---------------------------------------------------------------------------
# Parameter checks


def _start(make_slave, extract_fmu, controller):
    slave = make_slave(extract_fmu(controller)).instantiate()
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    return slave


def _default(slave, name) -> float:
    return float(slave.extracted.variable(name).start)


def _works(slave):
    """After initialization: a torque comes out of a plausible input and a
    step succeeds."""
    slave.set(q1=0.1)
    tau = slave.get1("tau")
    assert math.isfinite(tau) and tau != 0.0
    slave.step(STEP)


BAD_PARAMETERS = [
    (SYNERGETIC, "K", 0.0),
    (SYNERGETIC, "K", 5.0),
    (SYNERGETIC, "T1", 0.0),
    (SYNERGETIC, "T2", -1.0),
    (SYNERGETIC, "T3", 0.0),
    (SYNERGETIC, "tau_max", 0.0),
    (SYNERGETIC, "Ts", -0.001),
    (SYNERGETIC, "k", 0.0),
    (SYNERGETIC, "I", 0.0),
    (SLIDING_MODE, "alpha3", 0.0),
    (SLIDING_MODE, "Gamma", 0.0),
    (SLIDING_MODE, "Phi", 0.0),
    (SLIDING_MODE, "tau_max", 0.0),
    (SLIDING_MODE, "Ts", -0.001),
]


@pytest.mark.parametrize(
    "controller, name, value",
    [pytest.param(c, n, v, id=f"{c}-{n}={v}") for c, n, v in BAD_PARAMETERS],
)
def test_out_of_range_parameter_is_refused_and_named(controller, name, value, extract_fmu, make_slave):
    slave = _start(make_slave, extract_fmu, controller)
    default = _default(slave, name)
    # Per-variable ranges are checked when the value is set.
    records = slave.refused(lambda: slave.set(**{name: value}))
    record = records.expect(status=fmi2Error)
    assert names_as_word(record.message, name), f"message does not name {name}: {record.message}"
    assert slave.get1(name) == default, "a refused setReal changed the value"
    # Still usable: initialization with the untouched (good) value works.
    slave.fmu.exitInitializationMode()
    _works(slave)
    # After initialization the same value is refused again (Ts: because it
    # is fixed; the others by range) and the old value stays.
    records = slave.refused(lambda: slave.set(**{name: value}))
    assert any(names_as_word(r.message, name) for r in records), records
    assert slave.get1(name) == default
    _works(slave)


def test_non_hurwitz_sliding_polynomial_is_refused_at_initialization(extract_fmu, make_slave):
    # alpha = (100, 1, 1) passes every per-variable range (all > 0) but
    # s^3 + s^2 + s + 100 is not Hurwitz (alpha3 alpha2 = 1 < alpha1).
    slave = _start(make_slave, extract_fmu, SLIDING_MODE)
    slave.set(alpha1=100.0, alpha2=1.0, alpha3=1.0)
    records = slave.refused(slave.fmu.exitInitializationMode)
    record = records.expect("Hurwitz", status=fmi2Error)
    assert names_as_word(record.message, "alpha1"), record.message
    # Still in initialization mode: fix it and leave.
    slave.set(alpha1=27.0, alpha2=27.0, alpha3=9.0)
    slave.fmu.exitInitializationMode()
    _works(slave)
    tau_before = slave.get1("tau")
    # The same cross-parameter check on a later change, which then has no
    # effect at all.
    records = slave.refused(lambda: slave.set(alpha1=100.0, alpha2=1.0, alpha3=1.0))
    records.expect("Hurwitz", status=fmi2Error)
    assert slave.get("alpha1", "alpha2", "alpha3") == [27.0, 27.0, 9.0]
    assert slave.get1("tau") == tau_before


# ---------------------------------------------------------------------------
# Non-finite inputs


@pytest.mark.parametrize("controller", [SYNERGETIC, SLIDING_MODE])
def test_nan_input_is_refused_and_the_torque_keeps_the_last_good_inputs(controller, extract_fmu, make_slave):
    good = dict(zip(STATE, PAPER_X0), xd=0.2, dxd=0.1)
    # Instance a reads its torque before the bad call, instance b only after.
    a, b = (make_slave(extract_fmu(controller)).instantiate() for _ in range(2))
    for slave in (a, b):
        slave.initialize()
        slave.set(**good)
    tau_good = a.get1("tau")
    assert math.isfinite(tau_good) and tau_good != 0.0
    for slave in (a, b):
        records = slave.refused(lambda: slave.set(q1=float("nan")))
        record = records.expect(status=fmi2Error)
        assert names_as_word(record.message, "q1"), record.message
        assert slave.get1("tau") == tau_good, "tau is not the one of the last good inputs"
        assert slave.get1("q1") == good["q1"]
    # A refused call is refused as a whole: the finite value in it is not
    # applied either.
    a.refused(lambda: a.set(xd=0.5, dq1=float("nan")))
    assert a.get("xd", "dq1") == [good["xd"], good["dq1"]]
    assert a.get1("tau") == tau_good
    _works(a)
