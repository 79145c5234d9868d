"""What the FMUs tell a host: nothing non-finite with fmi2OK, numbers written
compactly, a discard that says how to go on, and a call trace (logCalls)
with each call's arguments and the status it really returned."""

import re

import pytest
from fmpy.fmi2 import fmi2Discard, fmi2Error, fmi2OK

CONTROLLER_INPUTS = ("q1", "dq1", "q2", "dq2", "xd", "dxd", "d2xd", "d3xd", "d4xd")
# The longest number text a message may carry: 17 significant digits, a
# sign, a point and an exponent.
LONGEST_NUMBER = 24


def numbers_in(message: str) -> list[str]:
    return re.findall(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?", message)


def assert_compact(message: str) -> None:
    longest = max(numbers_in(message), key=len, default="")
    assert len(longest) <= LONGEST_NUMBER, f"a {len(longest)}-character number in: {message[:200]}..."


@pytest.mark.parametrize("model", ["SynergeticController", "SlidingModeController"])
def test_absurd_inputs_give_no_non_finite_output(make_slave, model):
    slave = make_slave(model).instantiate().initialize()
    slave.set(**{name: 1e308 for name in CONTROLLER_INPUTS})
    for outputs in (["tau"], ["tau", "tau_cmd"], ["tau_cmd"]):
        record = slave.refused(slave.fmu.getReal, slave.refs(outputs)).expect("fmi2GetReal", status=fmi2Error)
        assert "q1 = 1e308" in record.message and "cannot be computed" in record.message, record.message
    record = slave.refused(slave.fmu.doStep, 0.0, 1e-3, status=fmi2Discard).expect("discarded", status=fmi2Discard)
    assert "q1 = 1e308" in record.message, record.message
    print(record.message)


@pytest.mark.parametrize("model", ["SynergeticController", "SlidingModeController"])
def test_one_absurd_input_is_named_first(make_slave, model):
    slave = make_slave(model).instantiate().initialize()
    slave.set(dq2=-1e308)
    record = slave.refused(slave.fmu.getReal, slave.refs(["tau"])).expect("fmi2GetReal")
    assert "from the inputs dq2 = -1e308," in record.message, record.message
    slave.set(dq2=0.0)
    assert all(abs(v) < 1e3 for v in slave.get("tau", "tau_cmd")), "sensible inputs make it readable again"


def test_every_output_of_every_fmu_is_finite_on_a_normal_run(make_slave):
    """The check does not refuse ordinary values (guards the guard)."""
    for model in ("FlexibleJoint", "SynergeticController", "SlidingModeController", "Reference"):
        slave = make_slave(model).instantiate().initialize()
        outputs = [v.name for v in slave.extracted.model_description.modelVariables if v.causality == "output"]
        for _ in range(100):
            slave.step(1e-3)
            assert all(abs(v) < 1e6 for v in slave.get(*outputs)), model


@pytest.mark.parametrize(
    "setup, step",
    [({"max_step": 1e-300}, 1e-3), ({}, 1e300)],
    ids=["max_step=1e-300", "h=1e300"],
)
def test_a_discard_is_short_and_says_how_to_go_on(make_slave, setup, step):
    plant = make_slave("FlexibleJoint").instantiate().initialize(**setup)
    record = plant.refused(plant.fmu.doStep, 0.0, step, status=fmi2Discard).expect("discarded", status=fmi2Discard)
    assert_compact(record.message)
    assert len(record.message) < 400, record.message
    assert "fmi2SetFMUstate" in record.message and "fmi2Reset" in record.message, record.message
    print(record.message)


def test_refusals_write_numbers_compactly(make_slave):
    plant = make_slave("FlexibleJoint").instantiate().initialize()
    for name, value in [("max_step", 1e300), ("k", -1e-300), ("I", -5e-310)]:
        record = plant.refused(plant.fmu.setReal, plant.refs([name]), [value]).expect(name)
        assert_compact(record.message)
    record = plant.refused(plant.fmu.doStep, 1e300, 1e-3).expect("currentCommunicationPoint")
    assert "1e300" in record.message, record.message


def test_the_call_trace_shows_arguments_and_the_status_returned(make_slave):
    plant = make_slave("FlexibleJoint").instantiate(logging_on=True).initialize()
    k = plant.vr["k"]
    plant.clear_log()
    plant.refused(plant.fmu.setReal, [k], [-1.0])
    trace = plant.messages("logCalls").expect("fmi2SetReal")
    assert f"vr = [{k}]" in trace.message and "value = [-1]" in trace.message, trace.message
    assert trace.status == fmi2Error and trace.message.endswith("-> fmi2Error"), trace

    plant.clear_log()
    plant.fmu.doStep(0.0, 0.25e-3)
    trace = plant.messages("logCalls").expect("fmi2DoStep")
    assert "currentCommunicationPoint = 0," in trace.message and "communicationStepSize = 0.00025" in trace.message
    assert trace.status == fmi2OK and trace.message.endswith("-> fmi2OK"), trace

    plant.clear_log()
    q1 = plant.vr["q1"]
    (value,) = plant.fmu.getReal([q1])
    trace = plant.messages("logCalls").expect("fmi2GetReal")
    assert f"vr = [{q1}]" in trace.message and "returned (value = [" in trace.message, trace
    assert trace.message.endswith("-> fmi2OK"), trace


def test_instantiation_is_traced_when_logging_is_on(make_slave):
    plant = make_slave("FlexibleJoint").instantiate(logging_on=True)
    plant.messages("logCalls").expect("fmi2Instantiate", "fmuGUID", "FlexibleJoint")
