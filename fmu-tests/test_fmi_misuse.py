"""The plant FMU under misuse: wrong call orders, bad arguments, bad values.

The policy under test (crates/fmi-exporter/src/engine/instance.rs): a call refused with fmi2Error
because of the call order or a bad argument has no effect at all and logs
why (naming the function, and the state or the variable); the instance stays
usable. A step whose integration fails returns fmi2Discard, keeps the state
of the last communication point and enters StepFailed.
"""

import math
from ctypes import addressof, byref, create_string_buffer

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    fmi2CoSimulation,
    fmi2Discard,
    fmi2DoStepStatus,
    fmi2Error,
    fmi2Integer,
    fmi2LastSuccessfulTime,
    fmi2ModelExchange,
    fmi2OK,
    fmi2Real,
    fmi2Terminated,
    fmi2True,
    fmi2ValueReference,
)

STATES = ("q1", "dq1", "q2", "dq2")
# The initial state, as the plant's parameters q1_0..dq2_0.
X0 = dict(q1_0=0.3, dq1_0=0.5, q2_0=0.3, dq2_0=0.5)
H = 1e-3
ERROR_CATEGORY = "logStatusError"


def steps(slave, n, h=H):
    """n steps of h; the states after each, shape (n, 4)."""
    out = []
    for _ in range(n):
        slave.step(h)
        out.append(slave.get(*STATES))
    return np.array(out)


@pytest.fixture
def clean_run(plant, make_slave):
    """States of an undisturbed run: initialized with X0 and `values`,
    stepped n times by h."""

    def run(n, h=H, **values):
        slave = make_slave(plant).instantiate().initialize(**{**X0, **values})
        return steps(slave, n, h)

    return run


@pytest.fixture
def ready(plant, make_slave):
    """A plant instance past initialization (state step complete), at X0."""
    return make_slave(plant).instantiate().initialize(**X0)


# ---------------------------------------------------------------------------
# Illegal call orders


def _instantiated(s):
    pass


def _in_initialization(s):
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()


def _initialized(s):
    s.initialize(**X0)


def _terminated(s):
    s.initialize(**X0)
    s.step(H)
    s.fmu.terminate()


def _finish_and_step(s):
    """Recovery: whatever state the refusal left, complete the run normally."""
    s.fmu.exitInitializationMode()
    s.step(H)


ORDER_CASES = {
    # name: (bring into state, offending call, function, state, recovery)
    "doStep before initialization": (
        _instantiated,
        lambda s: s.fmu.doStep(0.0, H),
        "fmi2DoStep",
        "instantiated",
        lambda s: (s.initialize(**X0), s.step(H)),
    ),
    "getReal in instantiated": (
        _instantiated,
        lambda s: s.fmu.getReal([s.vr["q1"]]),
        "fmi2GetReal",
        "instantiated",
        lambda s: (s.initialize(**X0), s.step(H)),
    ),
    "exitInitializationMode before entering": (
        _instantiated,
        lambda s: s.fmu.exitInitializationMode(),
        "fmi2ExitInitializationMode",
        "instantiated",
        lambda s: (s.initialize(**X0), s.step(H)),
    ),
    "setupExperiment in initialization mode": (
        _in_initialization,
        lambda s: s.fmu.setupExperiment(startTime=0.0),
        "fmi2SetupExperiment",
        "initialization mode",
        _finish_and_step,
    ),
    "enterInitializationMode twice": (
        _in_initialization,
        lambda s: s.fmu.enterInitializationMode(),
        "fmi2EnterInitializationMode",
        "initialization mode",
        _finish_and_step,
    ),
    "doStep in initialization mode": (
        _in_initialization,
        lambda s: s.fmu.doStep(0.0, H),
        "fmi2DoStep",
        "initialization mode",
        _finish_and_step,
    ),
    "exitInitializationMode twice": (
        _initialized,
        lambda s: s.fmu.exitInitializationMode(),
        "fmi2ExitInitializationMode",
        "step complete",
        lambda s: s.step(H),
    ),
    "setupExperiment after initialization": (
        _initialized,
        lambda s: s.fmu.setupExperiment(startTime=5.0),
        "fmi2SetupExperiment",
        "step complete",
        lambda s: s.step(H),
    ),
    "terminate twice": (
        _terminated,
        lambda s: s.fmu.terminate(),
        "fmi2Terminate",
        "terminated",
        lambda s: (s.get("q1"), s.fmu.reset(), s.initialize(**X0), s.step(H)),
    ),
    "doStep after terminate": (
        _terminated,
        lambda s: s.fmu.doStep(s.time, H),
        "fmi2DoStep",
        "terminated",
        lambda s: (s.get("q1"), s.fmu.reset(), s.initialize(**X0), s.step(H)),
    ),
    "setReal after terminate": (
        _terminated,
        lambda s: s.set(tau=1.0),
        "fmi2SetReal",
        "terminated",
        lambda s: (s.fmu.reset(), s.initialize(**X0), s.step(H)),
    ),
}


@pytest.mark.parametrize("case", list(ORDER_CASES))
def test_illegal_call_order_is_refused_and_harmless(plant, make_slave, case):
    prepare, offend, function, state, recover = ORDER_CASES[case]
    slave = make_slave(plant).instantiate()
    prepare(slave)
    logged = slave.refused(offend, slave, status=fmi2Error)
    record = logged.expect(function, f"not allowed in state {state}", status=fmi2Error, category=ERROR_CATEGORY)
    print(f"{case}: [{record.category}] {record.message}")
    # The refusal changed nothing: the normal sequence still works from here
    # and ends after one step at t = H from the start values.
    recover(slave)
    assert slave.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(H, abs=1e-15)
    assert slave.get1("q1") != X0["q1_0"]  # it moved


def test_a_state_output_is_never_settable_and_the_refusal_names_its_parameter(plant, make_slave):
    # q1..dq2 are computed (initial="calculated"); their initial values are
    # the fixed parameters q1_0..dq2_0, and the refusal says so.
    slave = make_slave(plant).instantiate()
    phases = [
        ("instantiated", lambda: slave.fmu.setupExperiment(startTime=0.0)),
        ("initialization mode", lambda: slave.fmu.enterInitializationMode()),
        ("step complete", lambda: slave.fmu.exitInitializationMode()),
    ]
    for state, enter in phases:
        enter()
        for name in STATES:
            logged = slave.refused(lambda: slave.set(**{name: 1.0}))
            record = logged.expect(
                "fmi2SetReal", f"{name} is computed by the model and cannot be set",
                f"its initial value is the parameter {name}_0", status=fmi2Error, category=ERROR_CATEGORY,
            )
        print(f"{state}: [{record.category}] {record.message}")
    assert slave.get(*STATES) == [0.0] * 4, "a refused value was stored"


def test_the_initial_state_parameters_give_the_state(plant, make_slave, clean_run):
    slave = make_slave(plant).instantiate()
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.set(q1_0=0.25, dq2_0=-1.5)
    # Readable in initialization mode already, as a host may read the
    # initial outputs there; and the later value of a parameter counts.
    assert slave.get(*STATES) == [0.25, 0.0, 0.0, -1.5]
    slave.set(q1_0=0.3, dq1_0=0.5, q2_0=0.3, dq2_0=0.5)
    assert slave.get(*STATES) == [0.3, 0.5, 0.3, 0.5]
    slave.fmu.exitInitializationMode()
    assert slave.get(*STATES) == [0.3, 0.5, 0.3, 0.5]
    # Fixed parameters: refused once initialization is over, the run unchanged.
    logged = slave.refused(lambda: slave.set(q1_0=1.0))
    logged.expect("fmi2SetReal", "q1_0 can only be set before initialization ends", status=fmi2Error)
    np.testing.assert_array_equal(steps(slave, 20), clean_run(20))


# ---------------------------------------------------------------------------
# Unknown value references, type mismatches


def test_unknown_value_reference_in_get_real(ready):
    unknown = 9999
    assert unknown not in ready.vr.values()
    ready.refused(ready.fmu.getReal, [unknown]).expect("fmi2GetReal", "value reference 9999", status=fmi2Error)
    ready.step(H)  # still usable


def test_unknown_value_reference_in_set_real(ready, clean_run):
    ready.refused(ready.fmu.setReal, [9999], [1.0]).expect("fmi2SetReal", "value reference 9999", status=fmi2Error)
    np.testing.assert_array_equal(steps(ready, 10), clean_run(10))


def test_refused_get_writes_nothing(ready):
    # One bad reference among good ones: all are checked before any is written.
    vr = (fmi2ValueReference * 2)(ready.vr["q1"], 9999)
    out = (fmi2Real * 2)(-123.0, -456.0)
    with pytest.raises(FMICallException) as info:
        ready.fmu.fmi2GetReal(ready.fmu.component, vr, 2, out)
    assert info.value.status == fmi2Error
    assert list(out) == [-123.0, -456.0]


def test_refused_set_stores_nothing(ready, clean_run):
    # A good input with a bad reference: the whole call has no effect.
    ready.refused(ready.fmu.setReal, [ready.vr["tau"], 9999], [5.0, 1.0]).expect("9999")
    assert ready.get1("tau") == 0.0
    np.testing.assert_array_equal(steps(ready, 10), clean_run(10))


@pytest.mark.parametrize(
    "call, function",
    [
        (lambda s, vr: s.fmu.getInteger([vr]), "fmi2GetInteger"),
        (lambda s, vr: s.fmu.getBoolean([vr]), "fmi2GetBoolean"),
        (lambda s, vr: s.fmu.setInteger([vr], [1]), "fmi2SetInteger"),
        (lambda s, vr: s.fmu.setBoolean([vr], [fmi2True]), "fmi2SetBoolean"),
    ],
    ids=["getInteger", "getBoolean", "setInteger", "setBoolean"],
)
def test_type_mismatch_is_refused(ready, call, function):
    vr = ready.vr["tau"]  # a Real input
    ready.refused(call, ready, vr).expect(function, "tau", "Real", status=fmi2Error)
    assert ready.get1("tau") == 0.0
    ready.step(H)


def test_string_access_is_refused(ready):
    ready.refused(ready.fmu.getString, [ready.vr["q1"]]).expect("fmi2GetString", status=fmi2Error)
    ready.refused(ready.fmu.setString, [ready.vr["q1"]], ["x"]).expect("fmi2SetString", status=fmi2Error)
    ready.step(H)


def test_null_arrays_are_refused(ready):
    out = (fmi2Real * 1)()
    with pytest.raises(FMICallException) as info:
        ready.fmu.fmi2GetReal(ready.fmu.component, None, 1, out)
    assert info.value.status == fmi2Error
    ready.messages().expect("fmi2GetReal", "NULL")
    vr = (fmi2ValueReference * 1)(ready.vr["tau"])
    with pytest.raises(FMICallException) as info:
        ready.fmu.fmi2SetReal(ready.fmu.component, vr, 1, None)
    assert info.value.status == fmi2Error
    ready.step(H)


def test_foreign_instance_pointers_are_refused(ready):
    # NULL and a pointer to memory that is not an instance: fmi2Error, no crash.
    not_an_instance = create_string_buffer(4096)  # zeros: no instance marker
    for component in (None, addressof(not_an_instance)):
        with pytest.raises(FMICallException) as info:
            ready.fmu.fmi2DoStep(component, 0.0, H, fmi2True)
        assert info.value.status == fmi2Error
    ready.step(H)  # the real instance is unaffected


# ---------------------------------------------------------------------------
# Bad parameter values

BAD_PARAMETERS = [("k", -1.0, "> 0"), ("I", 0.0, "> 0"), ("J", -3.0, "> 0"), ("m", -1.0, ">= 0")]


@pytest.mark.parametrize("name, value, valid", BAD_PARAMETERS, ids=[f"{n}={v:g}" for n, v, _ in BAD_PARAMETERS])
def test_bad_parameter_in_initialization_mode(plant, make_slave, clean_run, name, value, valid):
    # Policy (Instance::set): each variable's own range is checked when it is
    # set, in every state, so the value is refused at once, not only when
    # initialization mode is left.
    slave = make_slave(plant).instantiate()
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.set(**X0)
    default = slave.get1(name)
    logged = slave.refused(lambda: slave.set(**{name: value}))
    record = logged.expect("fmi2SetReal", f"{name} = {value:g}", valid, status=fmi2Error, category=ERROR_CATEGORY)
    print(record.message)
    assert slave.get1(name) == default
    slave.fmu.exitInitializationMode()
    np.testing.assert_array_equal(steps(slave, 20), clean_run(20))


@pytest.mark.parametrize("name, value, valid", BAD_PARAMETERS, ids=[f"{n}={v:g}" for n, v, _ in BAD_PARAMETERS])
def test_bad_tunable_parameter_after_initialization(ready, clean_run, name, value, valid):
    first = steps(ready, 10)
    default = ready.get1(name)
    logged = ready.refused(lambda: ready.set(**{name: value}))
    logged.expect("fmi2SetReal", f"{name} = {value:g}", valid, status=fmi2Error, category=ERROR_CATEGORY)
    assert ready.get1(name) == default, "the old value was not kept"
    # Stepping continues exactly as if the call had never been made.
    np.testing.assert_array_equal(np.vstack([first, steps(ready, 20)]), clean_run(30))


def test_valid_tunable_change_after_initialization_takes_effect(ready, clean_run):
    # Positive control: the refusals above are not a refusal of all tuning.
    first = steps(ready, 10)
    ready.set(k=20.0)
    assert ready.get1("k") == 20.0
    rest = steps(ready, 20)
    untouched = clean_run(30)
    np.testing.assert_array_equal(first, untouched[:10])
    assert np.abs(rest - untouched[10:]).max() > 1e-6


def test_partly_bad_parameter_set_changes_nothing(ready, clean_run):
    ready.refused(ready.fmu.setReal, [ready.vr["k"], ready.vr["I"]], [20.0, -1.0]).expect("I = -1", "> 0")
    assert ready.get("k", "I") == [50.0, 1.0]
    np.testing.assert_array_equal(steps(ready, 10), clean_run(10))


def test_max_step_out_of_range_is_refused(ready):
    for bad in (0.0, -1e-3, 2.0, math.nan):
        ready.refused(lambda: ready.set(max_step=bad)).expect("fmi2SetReal", "max_step", status=fmi2Error)
    assert ready.get1("max_step") == 1e-3


# ---------------------------------------------------------------------------
# Non-finite inputs


@pytest.mark.parametrize("bad, text", [(math.nan, "NaN"), (math.inf, "INF"), (-math.inf, "-INF")])
def test_non_finite_input_is_refused(ready, clean_run, bad, text):
    ready.set(tau=0.4)
    first = steps(ready, 5)
    logged = ready.refused(lambda: ready.set(tau=bad))
    logged.expect("fmi2SetReal", f"tau = {text}", status=fmi2Error, category=ERROR_CATEGORY)
    assert ready.get1("tau") == 0.4, "the stored input changed"
    # The next steps use the last accepted input, as in a run without it.
    np.testing.assert_array_equal(np.vstack([first, steps(ready, 15)]), clean_run(20, tau=0.4))


def test_non_finite_step_result_is_discarded(ready):
    steps(ready, 5)
    before, t_before = ready.get(*STATES), ready.time
    ready.set(tau=1.7e308)  # finite, hence accepted; the step overflows
    ready.clear_log()
    logged = ready.refused(ready.step, H, status=fmi2Discard)
    record = logged.expect("fmi2DoStep", "non-finite", status=fmi2Discard, category="logStatusDiscard")
    print(record.message)
    assert ready.time == t_before
    # The state is the last good one, and so is the time.
    assert ready.get(*STATES) == before
    assert ready.fmu.getRealStatus(fmi2LastSuccessfulTime) == t_before
    # StepFailed: stepping and setting are refused, terminate is allowed.
    ready.refused(ready.step, H).expect("fmi2DoStep", "not allowed in state step failed")
    ready.refused(lambda: ready.set(tau=0.0)).expect("fmi2SetReal", "step failed")
    ready.fmu.terminate()
    assert ready.get(*STATES) == before


def test_reset_after_a_discarded_step(ready, clean_run):
    ready.set(tau=1.7e308)
    ready.refused(ready.step, H, status=fmi2Discard)
    ready.fmu.reset()
    ready.initialize(**X0)
    np.testing.assert_array_equal(steps(ready, 10), clean_run(10))


# ---------------------------------------------------------------------------
# doStep arguments


@pytest.mark.parametrize("h", [0.0, -1e-3, math.nan, math.inf], ids=["zero", "negative", "nan", "inf"])
def test_bad_step_size_is_refused(ready, clean_run, h):
    first = steps(ready, 5)
    t = ready.time
    logged = ready.refused(ready.fmu.doStep, t, h)
    logged.expect("fmi2DoStep", "communicationStepSize", status=fmi2Error)
    assert ready.get(*STATES) == list(first[-1])
    assert ready.fmu.getRealStatus(fmi2LastSuccessfulTime) == t
    np.testing.assert_array_equal(np.vstack([first, steps(ready, 5)]), clean_run(10))


@pytest.mark.parametrize("offset", [1e-3, -1e-3, 1e-6, math.nan])
def test_wrong_communication_point_is_refused(ready, clean_run, offset):
    first = steps(ready, 5)
    t = ready.time
    logged = ready.refused(ready.fmu.doStep, t + offset, H)
    logged.expect("fmi2DoStep", "currentCommunicationPoint", "is not the instance's time", status=fmi2Error)
    assert ready.get(*STATES) == list(first[-1])
    assert ready.fmu.getRealStatus(fmi2LastSuccessfulTime) == t
    np.testing.assert_array_equal(np.vstack([first, steps(ready, 5)]), clean_run(10))


def test_non_finite_start_time_is_refused(plant, make_slave, clean_run):
    slave = make_slave(plant).instantiate()
    slave.refused(slave.fmu.setupExperiment, None, math.nan).expect("fmi2SetupExperiment", "startTime", status=fmi2Error)
    slave.initialize(**X0)  # still instantiated: the normal sequence works
    np.testing.assert_array_equal(steps(slave, 5), clean_run(5))


def test_stepping_past_a_defined_stop_time_is_refused(plant, make_slave):
    # FMI 2.0 section 2.1.6, fmi2SetupExperiment: "If stopTimeDefined =
    # fmi2True, then stopTime is the defined final value of the independent
    # variable and if the environment tries to compute past stopTime the FMU
    # has to return fmi2Status = fmi2Error."
    slave = make_slave(plant).instantiate()
    slave.fmu.setupExperiment(startTime=0.0, stopTime=0.01)
    slave.fmu.enterInitializationMode()
    slave.set(**X0)
    slave.fmu.exitInitializationMode()
    # Up to the stop time is allowed, including float rounding of the last
    # point (ten steps of 1 ms sum to 0.010000000000000002).
    final = steps(slave, 10)[-1]
    logged = slave.refused(slave.fmu.doStep, slave.time, H)
    logged.expect("fmi2DoStep", status=fmi2Error)
    assert slave.get(*STATES) == list(final)


def test_stepping_past_an_undefined_stop_time_is_allowed(plant, make_slave):
    # Positive control: with stopTimeDefined = fmi2False the value is meaningless.
    slave = make_slave(plant).instantiate()
    slave.fmu.fmi2SetupExperiment(slave.fmu.component, 0, 0.0, 0.0, 0, 0.01)
    slave.fmu.enterInitializationMode()
    slave.fmu.exitInitializationMode()
    steps(slave, 20)


def test_communication_points_rounded_to_nanoseconds_are_accepted(ready, clean_run, figures):
    # A host that keeps time in integer nanoseconds passes rounded points;
    # h = 1/3 ms is not a whole number of nanoseconds, so every point is off.
    h = 1e-3 / 3
    fmu_time = ready.time  # what the FMU holds: previous point + h
    deviation = 0.0
    states = []
    for _ in range(300):
        point = round(fmu_time * 1e9) / 1e9
        deviation = max(deviation, abs(point - fmu_time))
        ready.fmu.doStep(point, h)
        fmu_time = point + h
        states.append(ready.get(*STATES))
    figures.record("nanosecond-rounded communication points: max offset accepted", deviation, 1e-9, "s")
    assert deviation > 1e-11, "the points were not actually off: the test proves nothing"
    assert ready.fmu.getRealStatus(fmi2LastSuccessfulTime) == fmu_time
    np.testing.assert_allclose(np.array(states), clean_run(300, h=h), rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------
# Several instances, reset


def test_two_instances_are_independent(plant, make_slave, clean_run):
    stiff = make_slave(plant, instance_name="stiff").instantiate().initialize(**X0, k=50.0)
    soft = make_slave(plant, instance_name="soft").instantiate().initialize(**X0, k=20.0)
    a, b = [], []
    for _ in range(50):  # interleaved
        stiff.step(H)
        soft.step(H)
        a.append(stiff.get(*STATES))
        b.append(soft.get(*STATES))
    np.testing.assert_array_equal(np.array(a), clean_run(50, k=50.0))
    np.testing.assert_array_equal(np.array(b), clean_run(50, k=20.0))
    assert np.abs(np.array(a) - np.array(b)).max() > 1e-6
    # Each instance reports to its own logger, under its own name.
    soft.refused(soft.fmu.getReal, [9999])
    assert soft.messages(ERROR_CATEGORY) and not stiff.messages(ERROR_CATEGORY)
    assert {r.instance_name for r in soft.log} == {"soft"}


def test_reset_then_new_parameters_equals_a_fresh_instance(ready, clean_run):
    ready.set(k=20.0, tau=0.3)
    steps(ready, 30)
    ready.fmu.terminate()
    ready.fmu.reset()
    # Start values are back (k = 50, tau = 0); set others and run again.
    ready.initialize(**X0, k=35.0, J=0.8)
    assert ready.get("k", "tau", "J") == [35.0, 0.0, 0.8]
    np.testing.assert_array_equal(steps(ready, 40), clean_run(40, k=35.0, J=0.8))


def test_reset_restores_the_start_values(ready, clean_run):
    ready.set(k=20.0, tau=0.3)
    steps(ready, 10)
    ready.fmu.reset()
    ready.initialize(**X0)
    np.testing.assert_array_equal(steps(ready, 20), clean_run(20))


# ---------------------------------------------------------------------------
# fmi2SetDebugLogging and the logger


def test_unknown_log_category_is_refused(ready):
    logged = ready.refused(ready.fmu.setDebugLogging, True, ["logCalls", "noSuchCategory"])
    record = logged.expect("fmi2SetDebugLogging", "noSuchCategory", status=fmi2Error)
    print(record.message)
    # Refused as a whole: logCalls was not switched on either.
    ready.step(H)
    assert not ready.messages("logCalls")


def test_every_declared_category_is_accepted(ready, plant):
    declared = [c.name for c in plant.model_description.logCategories]
    assert {"logStatusError", "logCalls"} <= set(declared)
    for name in declared:
        ready.fmu.setDebugLogging(True, [name])


def test_error_messages_can_be_switched_off(ready):
    ready.fmu.setDebugLogging(False, ["logStatusError"])
    logged = ready.refused(ready.fmu.getReal, [9999], status=fmi2Error)  # status unchanged
    assert logged == [], f"logged although switched off: {logged}"
    ready.fmu.setDebugLogging(True, ["logStatusError"])
    ready.refused(ready.fmu.getReal, [9999]).expect("9999")


def test_a_hosts_default_logging_off_still_explains_refusals(ready):
    # fmi2SetDebugLogging(c, fmi2False, 0, NULL) is what hosts call by
    # default: it silences the call trace, not the reasons for refusals.
    ready.fmu.setDebugLogging(True, [])
    ready.fmu.setDebugLogging(False, [])
    ready.clear_log()
    ready.step(H)
    assert not ready.messages("logCalls")
    ready.refused(ready.fmu.setReal, [ready.vr["k"]], [-1.0]).expect("fmi2SetReal", "k = -1", status=fmi2Error)


def test_call_trace_can_be_switched_on(ready):
    ready.step(H)
    assert not ready.messages("logCalls"), "calls traced without being asked"
    ready.fmu.setDebugLogging(True, ["logCalls"])
    ready.step(H)
    ready.messages("logCalls").expect("fmi2DoStep", "step complete", status=fmi2OK)
    ready.fmu.setDebugLogging(False, ["logCalls"])
    ready.clear_log()
    ready.step(H)
    assert not ready.messages("logCalls")


def test_logging_on_at_instantiation_traces_calls(plant, make_slave):
    slave = make_slave(plant).instantiate(logging_on=True).initialize(**X0)
    traced = slave.messages("logCalls")
    for function in ("fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2SetReal", "fmi2ExitInitializationMode"):
        traced.expect(function)


PERCENT_NAME = "fj%s%n%d%x%%%p"
PERCENT_CATEGORY = "cat%s%n%s%n"
PERCENT_GUID = "{00000000-%s%n-%d%n-0000-000000000000}"

# Run in a child process: if the FMU passed a message as the format string,
# "%n" would make the host's vsnprintf write through a garbage pointer, and a
# crash must fail this test, not end the whole session.
PERCENT_CHILD = r"""
import json, sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
import conftest
fmu_path, directory, name, category = sys.argv[2:6]
fmu = conftest.ExtractedFMU(Path(fmu_path), Path(directory), conftest.read_model_description(fmu_path))
slave = conftest.HostedSlave(fmu, instance_name=name)
slave.instantiate()
slave.refused(slave.fmu.doStep, 0.0, 1e-3)
slave.refused(slave.fmu.setDebugLogging, True, [category])
slave.initialize(q1_0=0.3)
slave.step(1e-3)
slave.refused(slave.fmu.getReal, [9999])
stranger = conftest.HostedSlave(fmu, instance_name="stranger", guid=sys.argv[6])
try:
    stranger.instantiate()
except Exception:
    pass
print(json.dumps([r._asdict() for r in slave.log + stranger.log]))
slave.free()
stranger.free()
"""


def test_percent_signs_in_messages_arrive_intact(plant):
    # The FMU passes every message through a "%s" format: conversions in the
    # instance name or in the text must be neither expanded nor fatal.
    import json
    import subprocess
    import sys
    from pathlib import Path

    child = subprocess.run(
        [sys.executable, "-c", PERCENT_CHILD, str(Path(__file__).parent), str(plant.path), str(plant.directory),
         PERCENT_NAME, PERCENT_CATEGORY, PERCENT_GUID],
        capture_output=True, text=True, timeout=60,
    )
    assert child.returncode == 0, f"the host process died (return code {child.returncode}):\n{child.stderr[-3000:]}"
    records = [r for r in json.loads(child.stdout.strip().splitlines()[-1]) if r["category"] == ERROR_CATEGORY]
    assert len(records) == 4, records
    assert {r["instance_name"] for r in records[:3]} == {PERCENT_NAME}
    assert "fmi2DoStep" in records[0]["message"]
    assert f'"{PERCENT_CATEGORY}"' in records[1]["message"], records[1]["message"]
    assert "9999" in records[2]["message"]  # still logging after the '%' messages
    assert f"GUID {PERCENT_GUID} " in records[3]["message"], records[3]["message"]


# ---------------------------------------------------------------------------
# fmi2Instantiate refusals


def test_wrong_guid_is_refused(plant, make_slave):
    wrong = "{00000000-0000-0000-0000-000000000000}"
    slave = make_slave(plant, guid=wrong)
    with pytest.raises(Exception, match="Failed to instantiate"):
        slave.instantiate()
    assert slave.fmu.component is None
    record = slave.messages().expect("fmi2Instantiate", wrong, status=fmi2Error)
    print(record.message)


def _raw_instantiate(slave, fmu_type=fmi2CoSimulation, name=b"raw", callbacks=True):
    uri = slave.extracted.directory.joinpath("resources").as_uri().encode()
    return slave.fmu.fmi2Instantiate(
        name, fmu_type, slave.extracted.guid.encode(), uri, byref(slave.callbacks) if callbacks else None, 0, 0
    )


def test_an_unknown_fmu_type_is_refused(plant, make_slave):
    slave = make_slave(plant)
    assert _raw_instantiate(slave, fmu_type=7) is None
    slave.messages().expect("fmi2Instantiate", "fmuType 7", status=fmi2Error)


def test_model_exchange_is_instantiated(plant, make_slave):
    # Both interfaces are in the .fmu; Model Exchange is tested in test_model_exchange.py.
    slave = make_slave(plant)
    component = _raw_instantiate(slave, fmu_type=fmi2ModelExchange)
    assert component is not None
    slave.fmu.fmi2FreeInstance(component)


def test_empty_instance_name_is_refused(plant, make_slave):
    slave = make_slave(plant)
    assert _raw_instantiate(slave, name=b"") is None
    slave.messages().expect("fmi2Instantiate", "instanceName", status=fmi2Error)


def test_missing_callbacks_are_refused(plant, make_slave):
    slave = make_slave(plant)
    assert _raw_instantiate(slave, callbacks=False) is None


def test_raw_instantiate_positive_control(plant, make_slave):
    # The raw calls above fail for the reason given, not because of the call.
    slave = make_slave(plant)
    component = _raw_instantiate(slave)
    assert component is not None
    slave.fmu.fmi2FreeInstance(component)


# ---------------------------------------------------------------------------
# Capabilities: FMU state is provided (tested in test_fmu_state.py); the
# others are declared false and their functions refused.


def test_capabilities_are_declared_honestly(plant):
    cs = plant.model_description.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.providesDirectionalDerivative and not cs.canInterpolateInputs
    assert cs.maxOutputDerivativeOrder == 0


def _raw(slave, name):
    """The raw ctypes call of each unsupported function, with valid arguments."""
    c = slave.fmu.component
    vr = (fmi2ValueReference * 1)(slave.vr["q1"])
    known = (fmi2ValueReference * 1)(slave.vr["tau"])
    order = (fmi2Integer * 1)(1)
    value = (fmi2Real * 1)(0.0)
    calls = {
        "fmi2SetRealInputDerivatives": lambda: slave.fmu.fmi2SetRealInputDerivatives(c, known, 1, order, value),
        "fmi2GetRealOutputDerivatives": lambda: slave.fmu.fmi2GetRealOutputDerivatives(c, vr, 1, order, value),
    }
    return calls[name]


UNSUPPORTED = [
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
]


@pytest.mark.parametrize("function", UNSUPPORTED)
def test_unsupported_function_is_refused(ready, clean_run, function):
    first = steps(ready, 3)
    ready.refused(_raw(ready, function)).expect(function, "not provided", status=fmi2Error, category=ERROR_CATEGORY)
    np.testing.assert_array_equal(np.vstack([first, steps(ready, 3)]), clean_run(6))


def test_cancel_step_and_status_queries(ready):
    ready.step(H)
    # Steps are synchronous: nothing to cancel, no pending status.
    ready.refused(ready.fmu.cancelStep).expect("fmi2CancelStep", status=fmi2Error)
    ready.refused(ready.fmu.getStatus, fmi2DoStepStatus, status=fmi2Discard).expect("fmi2GetStatus")
    assert ready.fmu.getBooleanStatus(fmi2Terminated) is False
    assert ready.fmu.getRealStatus(fmi2LastSuccessfulTime) == ready.time
    ready.refused(ready.fmu.getRealStatus, 99, status=fmi2Discard).expect("fmi2GetRealStatus", "99")
    ready.step(H)


def test_status_query_before_initialization_is_refused(plant, make_slave):
    slave = make_slave(plant).instantiate()
    slave.refused(slave.fmu.getRealStatus, fmi2LastSuccessfulTime).expect("fmi2GetRealStatus", "instantiated")
