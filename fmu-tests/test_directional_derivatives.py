"""fmi2GetDirectionalDerivative of every FMU, through fmpy, against central
differences of the FMU's own outputs and state derivatives.

At 1000 random points per FMU (parameters, inputs, states and gains drawn at
random) the analytic directional derivative along a random direction of all
knowns is compared with (F(p + h v) - F(p - h v)) / (2 h), where F reads the
unknowns from the same FMU moved to p +- h v: inputs and tunable gains are
set, the plant's state is moved through its start parameters q1_0 ... dq2_0
(fmi2Reset and a new initialization). The tests know the FMUs' variable names
and which gains the controllers differentiate (K, T1..T3; alpha1..3, Gamma,
Phi), nothing of the laws. The error is relative to the derivative, with a
floor of 1e-3 |value| where the derivative is far smaller than the value:
there a difference quotient with h = 1e-5 measures its own rounding,
eps |value| / h ~ 2e-11 |value|.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy.fmi2 import FMU2Model, fmi2Error

from conftest import HostedSlave, extracted

H = 1e-5
TOLERANCE = 1e-6
POINTS = 1000

PLANT_KNOWNS = ("q1", "dq1", "q2", "dq2", "tau", "tau_ext")
PLANT_UNKNOWNS = ("q1", "dq1", "q2", "dq2", "der(q1)", "der(dq1)", "der(q2)", "der(dq2)")
PLANT_STATE_START = {"q1": "q1_0", "dq1": "dq1_0", "q2": "q2_0", "dq2": "dq2_0"}
CONTROLLER_INPUTS = ("q1", "dq1", "q2", "dq2", "xd", "dxd", "d2xd", "d3xd", "d4xd")
GAINS = {"SynergeticController": ("K", "T1", "T2", "T3"),
         "SlidingModeController": ("alpha1", "alpha2", "alpha3", "Gamma", "Phi")}
CONTROLLER_OUTPUTS = {"SynergeticController": ("tau", "tau_cmd", "psi3", "psi2", "s1"),
                      "SlidingModeController": ("tau", "tau_cmd", "sigma")}


def relative_error(analytic: np.ndarray, numeric: np.ndarray, value: np.ndarray) -> np.ndarray:
    floor = np.maximum(np.maximum(np.abs(analytic), 1e-3 * np.abs(value)), 1e-9)
    return np.abs(analytic - numeric) / floor


def derivative(slave: HostedSlave, unknowns, knowns, seed) -> np.ndarray:
    return np.array(slave.fmu.getDirectionalDerivative(slave.refs(unknowns), slave.refs(knowns), list(seed)))


def plant_model(rng: np.random.Generator) -> dict[str, float]:
    return dict(m=rng.uniform(0.5, 2.0), l=rng.uniform(0.3, 1.5), g=rng.uniform(5.0, 12.0),
                I=rng.uniform(0.3, 2.0), J=rng.uniform(0.3, 2.0), k=rng.uniform(10.0, 100.0))


# ---------------------------------------------------------------------------
# The plant


def plant_at(slave: HostedSlave, parameters: dict[str, float], point: np.ndarray) -> np.ndarray:
    """The plant's unknowns with its state and torques at `point` (PLANT_KNOWNS order)."""
    slave.fmu.reset()
    starts = {PLANT_STATE_START[name]: value for name, value in zip(PLANT_KNOWNS[:4], point[:4])}
    slave.initialize(**parameters, **starts)
    slave.set(tau=point[4], tau_ext=point[5])
    return np.array(slave.get(*PLANT_UNKNOWNS))


def test_plant_jacobian_matches_central_differences(make_slave, figures):
    rng = np.random.default_rng(11)
    slave = make_slave("FlexibleJoint").instantiate()
    worst = 0.0
    for _ in range(POINTS):
        parameters = plant_model(rng)
        point = np.concatenate([rng.uniform(-2, 2, 4), rng.uniform(-10, 10, 1), rng.uniform(-1, 1, 1)])
        seed = rng.uniform(-1, 1, len(PLANT_KNOWNS))
        ahead, behind = plant_at(slave, parameters, point + H * seed), plant_at(slave, parameters, point - H * seed)
        value = plant_at(slave, parameters, point)
        analytic = derivative(slave, PLANT_UNKNOWNS, PLANT_KNOWNS, seed)
        error = relative_error(analytic, (ahead - behind) / (2 * H), value)
        worst = max(worst, float(error.max()))
        assert error.max() < TOLERANCE, (parameters, point, seed, analytic, (ahead - behind) / (2 * H))
    figures.record("FlexibleJoint: directional derivative vs central differences, max rel. error", worst, TOLERANCE)


def test_plant_states_are_knowns_but_its_parameters_and_derivatives_are_not(make_slave):
    slave = make_slave("FlexibleJoint").instantiate().initialize()
    # The outputs are the states: no feedthrough from the torques.
    assert derivative(slave, ("q1", "dq2"), ("tau", "tau_ext"), (1.0, 1.0)).tolist() == [0.0, 0.0]
    for known in ("k", "der(q1)", "max_step"):
        records = slave.refused(slave.fmu.getDirectionalDerivative, slave.refs(["der(dq1)"]), slave.refs([known]),
                                [1.0])
        records.expect("fmi2GetDirectionalDerivative", known, "is not an input, a continuous state", status=fmi2Error)


def test_plant_as_model_exchange_jacobian_matches_its_derivatives(figures):
    """The plant instantiated for Model Exchange, in continuous-time mode:
    the states set by fmi2SetContinuousStates, the derivatives read by
    fmi2GetDerivatives; d der(x) along a random direction in the states and
    torques against central differences of those, at 1000 random points."""
    fmu = extracted("FlexibleJoint")
    model = FMU2Model(guid=fmu.guid, unzipDirectory=str(fmu.directory), modelIdentifier="FlexibleJoint",
                      instanceName="me-plant")
    vr = fmu.value_references
    states = [d.variable.derivative.name for d in fmu.model_description.derivatives]
    derivatives = [d.variable.name for d in fmu.model_description.derivatives]
    assert states == list(PLANT_KNOWNS[:4])
    rng = np.random.default_rng(16)
    model.instantiate()
    worst = 0.0
    try:
        model.setupExperiment(startTime=0.0)
        model.enterInitializationMode()
        model.exitInitializationMode()
        model.newDiscreteStates()
        model.enterContinuousTimeMode()
        knowns = [vr[n] for n in states + ["tau", "tau_ext"]]
        unknowns = [vr[n] for n in derivatives]

        def rates(point: np.ndarray) -> np.ndarray:
            model.setContinuousStates((ctypes.c_double * 4)(*point[:4]), 4)
            model.setReal([vr["tau"], vr["tau_ext"]], [float(point[4]), float(point[5])])
            dx = (ctypes.c_double * 4)()
            model.getDerivatives(dx, 4)
            return np.array(dx[:])

        for _ in range(POINTS):
            # Parameters are tunable in event mode only.
            model.enterEventMode()
            parameters = plant_model(rng)
            model.setReal([vr[n] for n in parameters], list(parameters.values()))
            model.newDiscreteStates()
            model.enterContinuousTimeMode()
            point = np.concatenate([rng.uniform(-2, 2, 4), rng.uniform(-10, 10, 1), rng.uniform(-1, 1, 1)])
            seed = rng.uniform(-1, 1, 6)
            numeric = (rates(point + H * seed) - rates(point - H * seed)) / (2 * H)
            value = rates(point)
            analytic = np.array(model.getDirectionalDerivative(unknowns, knowns, list(seed)))
            error = relative_error(analytic, numeric, value)
            worst = max(worst, float(error.max()))
            assert error.max() < TOLERANCE, (parameters, point, seed, analytic, numeric)
    finally:
        model.terminate()
        model.freeInstance()
    figures.record("FlexibleJoint as ME: directional derivative vs central differences, max rel. error", worst,
                   TOLERANCE)


# ---------------------------------------------------------------------------
# The controllers


def controller_point(rng: np.random.Generator, model: str) -> dict[str, float]:
    """Random model parameters, gains and inputs (a stable SMC polynomial)."""
    values = plant_model(rng)  # the model the law inverts: the same names as the plant's
    if model == "SynergeticController":
        values.update(K=rng.uniform(-40, -1), T1=rng.uniform(0.05, 1), T2=rng.uniform(0.05, 1), T3=rng.uniform(0.05, 1))
    else:
        values.update(alpha1=rng.uniform(1, 50), alpha2=rng.uniform(20, 50), alpha3=rng.uniform(5, 15),
                      Gamma=rng.uniform(100, 2000), Phi=1.0)
    values.update({name: rng.uniform(-2, 2) for name in CONTROLLER_INPUTS[:4]})
    values.update({name: rng.uniform(-1, 1) for name in CONTROLLER_INPUTS[4:]})
    return values


def controller_outputs(slave: HostedSlave, values: dict[str, float], knowns, point: np.ndarray, outputs) -> np.ndarray:
    slave.set(**{**values, **dict(zip(knowns, point))})
    return np.array(slave.get(*outputs))


def check_controller(slave: HostedSlave, model: str, values: dict[str, float], seed_scale: np.ndarray,
                     rng: np.random.Generator) -> float:
    knowns = CONTROLLER_INPUTS + GAINS[model]
    outputs = CONTROLLER_OUTPUTS[model]
    point = np.array([values[name] for name in knowns])
    seed = rng.uniform(-1, 1, len(knowns)) * seed_scale
    ahead = controller_outputs(slave, values, knowns, point + H * seed, outputs)
    behind = controller_outputs(slave, values, knowns, point - H * seed, outputs)
    value = controller_outputs(slave, values, knowns, point, outputs)
    analytic = derivative(slave, outputs, knowns, seed)
    error = relative_error(analytic, (ahead - behind) / (2 * H), value)
    assert error.max() < TOLERANCE, (values, seed, analytic, (ahead - behind) / (2 * H))
    return float(error.max())


@pytest.mark.parametrize("model", ["SynergeticController", "SlidingModeController"])
def test_controller_derivatives_match_central_differences(make_slave, figures, model):
    """1000 random points, no torque limit in reach; the SMC's half inside its
    boundary layer (Phi from the FMU's own sigma), half outside, 10 % or
    more from its edge, with the step shrunk so no difference crosses it."""
    rng = np.random.default_rng(12 if model == "SynergeticController" else 13)
    slave = make_slave(model).instantiate().initialize(tau_max=1e12)
    worst = 0.0
    for i in range(POINTS):
        values = controller_point(rng, model)
        knowns = CONTROLLER_INPUTS + GAINS[model]
        scale = np.array([1.0] * len(CONTROLLER_INPUTS) + [0.5 * abs(values[g]) for g in GAINS[model]])
        if model == "SlidingModeController":
            slave.set(**values)
            sigma = abs(slave.get1("sigma"))
            values["Phi"] = sigma * rng.uniform(1.1, 10) if i % 2 == 0 else sigma / rng.uniform(1.1, 10)
            scale[knowns.index("Phi")] = 0.5 * values["Phi"]
            slave.set(**values)
            dsigma = abs(derivative(slave, ("sigma",), knowns, scale)[0]) + 1e-300
            scale *= min(1.0, 0.05 * sigma / dsigma)
        worst = max(worst, check_controller(slave, model, values, scale, rng))
    figures.record(f"{model}: directional derivative vs central differences, max rel. error", worst, TOLERANCE)


@pytest.mark.parametrize("model", ["SynergeticController", "SlidingModeController"])
def test_torque_derivative_at_the_limit(make_slave, model):
    """Clamped (tau_max below |tau_cmd|): d tau = 0, as the differences say.
    Free (above): d tau = d tau_cmd. At the corner (tau_max = |tau_cmd|
    exactly) the torque passes through and so does its derivative."""
    rng = np.random.default_rng(14)
    slave = make_slave(model).instantiate().initialize(tau_max=1e12)
    knowns = CONTROLLER_INPUTS
    counts = {"clamped": 0, "free": 0}
    for _ in range(POINTS):
        values = controller_point(rng, model)
        if model == "SlidingModeController":
            values.update({name: rng.uniform(-0.05, 0.05) for name in CONTROLLER_INPUTS})
            values["Phi"] = 1e3  # inside the layer: tau is smooth in the inputs
        values["tau_max"] = 1e12
        slave.set(**values)
        tau_cmd = slave.get1("tau_cmd")
        seed = rng.uniform(-1, 1, len(knowns))
        dtau_cmd = derivative(slave, ("tau_cmd",), knowns, seed)[0]
        h = H * min(1.0, 0.05 * abs(tau_cmd) / (abs(dtau_cmd) + 1e-300))
        factor = rng.uniform(0.2, 0.9) if rng.uniform() < 0.5 else rng.uniform(1.1, 5.0)
        slave.set(tau_max=factor * abs(tau_cmd))
        point = np.array([values[name] for name in knowns])
        tau = lambda p: controller_outputs(slave, {}, knowns, p, ("tau",))[0]  # noqa: E731
        numeric = (tau(point + h * seed) - tau(point - h * seed)) / (2 * h)
        slave.set(**dict(zip(knowns, point)))
        analytic = derivative(slave, ("tau",), knowns, seed)[0]
        if factor < 1:
            counts["clamped"] += 1
            assert analytic == 0.0 and numeric == 0.0, (analytic, numeric)
        else:
            counts["free"] += 1
            assert relative_error(np.array([analytic]), np.array([numeric]), np.array([tau_cmd]))[0] < TOLERANCE
        slave.set(tau_max=abs(tau_cmd))
        assert slave.get1("tau") == tau_cmd
        assert derivative(slave, ("tau",), knowns, seed)[0] == dtau_cmd, "the corner passes through"
    assert min(counts.values()) > 400, counts


@pytest.mark.parametrize("model", ["SynergeticController", "SlidingModeController"])
def test_a_sampled_controller_holds_its_derivative_between_samples(make_slave, model):
    """Ts > 0: at a sample instant the law's derivative (setting an input
    there takes the sample again); between samples 0, as perturbing an input
    shows: the output is the held sample."""
    slave = make_slave(model).instantiate().initialize(Ts=0.01)
    values = {"q1": 0.01, "dq1": -0.02, "q2": 0.015, "dq2": 0.01}
    slave.set(**values)
    seed = [1.0, 0.0, 0.0, 0.0]
    at_sample = derivative(slave, ("tau_cmd",), ("q1", "dq1", "q2", "dq2"), seed)[0]
    assert at_sample != 0.0
    slave.step(0.001)  # t = 1 ms: between the samples at 0 and 10 ms
    before = slave.get1("tau_cmd")
    slave.set(q1=values["q1"] + 1e-3)
    assert slave.get1("tau_cmd") == before, "the held sample"
    assert derivative(slave, ("tau_cmd",), ("q1", "dq1", "q2", "dq2"), seed)[0] == 0.0
    for _ in range(9):
        slave.step(0.001)
    slave.set(q1=values["q1"])  # t = 10 ms: a sample instant
    assert derivative(slave, ("tau_cmd",), ("q1", "dq1", "q2", "dq2"), seed)[0] == pytest.approx(at_sample, rel=1e-9)


@pytest.mark.parametrize("model", ["SynergeticController", "SlidingModeController"])
def test_a_sampled_controller_as_model_exchange_holds_between_events(model):
    """In Model Exchange a sample is taken only at an event: before the first
    one the outputs follow the inputs (the law's derivative); after it, in
    continuous-time mode, they are held and the derivative is 0."""
    fmu = extracted(model)
    vr = fmu.value_references
    me = FMU2Model(guid=fmu.guid, unzipDirectory=str(fmu.directory), modelIdentifier=model, instanceName="me")
    state = [vr[n] for n in ("q1", "dq1", "q2", "dq2")]
    me.instantiate()
    try:
        me.setupExperiment(startTime=0.0)
        me.enterInitializationMode()
        me.setReal([vr["Ts"]], [0.01])
        me.setReal(state, [0.01, -0.02, 0.015, 0.01])
        before = me.getDirectionalDerivative([vr["tau_cmd"]], state, [1.0, 0.0, 0.0, 0.0])[0]
        assert before != 0.0
        me.exitInitializationMode()
        me.newDiscreteStates()  # the sample at t0
        me.enterContinuousTimeMode()
        held = me.getReal([vr["tau_cmd"]])[0]
        me.setReal([vr["q1"]], [0.02])
        assert me.getReal([vr["tau_cmd"]])[0] == held
        assert me.getDirectionalDerivative([vr["tau_cmd"]], state, [1.0, 0.0, 0.0, 0.0]) == [0.0]
    finally:
        me.terminate()
        me.freeInstance()


def test_controller_refuses_knowns_it_does_not_differentiate(make_slave):
    slave = make_slave("SynergeticController").instantiate().initialize()
    for known in ("tau_max", "k", "tau"):
        records = slave.refused(slave.fmu.getDirectionalDerivative, slave.refs(["tau"]), slave.refs([known]), [1.0])
        records.expect("fmi2GetDirectionalDerivative", known, status=fmi2Error)
    records = slave.refused(slave.fmu.getDirectionalDerivative, slave.refs(["tau"]), slave.refs(["q1"]),
                            [float("nan")])
    records.expect("dvKnown[0] = NaN", status=fmi2Error)


# ---------------------------------------------------------------------------
# The reference


def test_reference_outputs_depend_on_time_only(make_slave):
    """No inputs, no states: the only call is the one without knowns, and all
    its derivatives are 0 at any time; a parameter is refused as a known."""
    rng = np.random.default_rng(15)
    slave = make_slave("Reference").instantiate().initialize()
    outputs = ("xd", "dxd", "d2xd", "d3xd", "d4xd")
    for _ in range(POINTS // 10):
        slave.step(rng.uniform(1e-3, 0.1))
        assert derivative(slave, outputs, (), ()).tolist() == [0.0] * 5
    records = slave.refused(slave.fmu.getDirectionalDerivative, slave.refs(["xd"]), slave.refs(["amplitude"]), [1.0])
    records.expect("amplitude", "knowns: none", status=fmi2Error)


def test_every_fmu_declares_directional_derivatives(extract_fmu):
    for model in ("FlexibleJoint", "SynergeticController", "SlidingModeController", "Reference"):
        assert extract_fmu(model).model_description.coSimulation.providesDirectionalDerivative, model


# ---------------------------------------------------------------------------
# The drive

DRIVE_KNOWNS = ("q2", "dq2", "tau", "q1", "dq1")
DRIVE_UNKNOWNS = ("q2", "dq2", "tau_spring", "der(q2)", "der(dq2)")


def drive_at(slave: HostedSlave, parameters: dict[str, float], point: np.ndarray) -> np.ndarray:
    """The drive's unknowns with its state and inputs at `point` (DRIVE_KNOWNS order)."""
    slave.fmu.reset()
    slave.initialize(**parameters, q2_0=point[0], dq2_0=point[1])
    slave.set(tau=point[2], q1=point[3], dq1=point[4])
    return np.array(slave.get(*DRIVE_UNKNOWNS))


def test_drive_jacobian_matches_central_differences(make_slave, figures):
    # The drive is affine in its states and inputs: tau_spring's direct
    # dependence on q1, dq1 (and none on tau) is what a host's loop solver reads.
    rng = np.random.default_rng(12)
    slave = make_slave("FlexibleJointDrive").instantiate()
    worst = 0.0
    for _ in range(POINTS):
        parameters = dict(J=rng.uniform(0.3, 2.0), k=rng.uniform(10.0, 100.0), d=rng.uniform(0.0, 2.0))
        point = np.concatenate([rng.uniform(-2, 2, 2), rng.uniform(-10, 10, 1), rng.uniform(-2, 2, 2)])
        seed = rng.uniform(-1, 1, len(DRIVE_KNOWNS))
        ahead, behind = drive_at(slave, parameters, point + H * seed), drive_at(slave, parameters, point - H * seed)
        value = drive_at(slave, parameters, point)
        analytic = derivative(slave, DRIVE_UNKNOWNS, DRIVE_KNOWNS, seed)
        error = relative_error(analytic, (ahead - behind) / (2 * H), value)
        worst = max(worst, float(error.max()))
        assert error.max() < TOLERANCE, (parameters, point, seed, analytic, (ahead - behind) / (2 * H))
    figures.record("FlexibleJointDrive: directional derivative vs central differences, max rel. error", worst,
                   TOLERANCE)
    assert derivative(slave, ("tau_spring",), ("tau",), (1.0,)).tolist() == [0.0]
