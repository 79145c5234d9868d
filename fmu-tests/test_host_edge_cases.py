"""What real hosts do that the FMI standard allows or that careless hosts do,
on the built FMUs in fmpy: resource locations that are NULL or escaped URIs,
NULL memory callbacks, no logger, '%' in names and messages, time counted
in integer nanoseconds, getters one value reference at a time, fmi2Reset
and a new run with other parameters, fmi2Terminate and fmi2FreeInstance
without a step."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from ctypes import byref

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CoSimulation, fmi2False

from conftest import MODELS, OUTPUTS, REPO_ROOT, ExtractedFMU, HostedSlave, recording_callbacks

X0 = dict(q1_0=0.3, dq1_0=0.5, q2_0=0.3, dq2_0=0.5)  # the plant's initial state


def drive(slave: HostedSlave, steps: int, h: float = 1e-3) -> np.ndarray:
    """`steps` steps with inputs that depend on time; outputs after each."""
    out = []
    for k in range(steps):
        t = slave.time
        if slave.model == "FlexibleJoint":
            slave.set(tau=math.sin(2 * t), tau_ext=0.05)
        elif slave.model == "FlexibleJointDrive":
            slave.set(tau=math.sin(2 * t), q1=0.2 * math.sin(t), dq1=0.2 * math.cos(t))
        elif slave.model != "Reference":
            slave.set(q1=0.2 * math.sin(t), dq1=0.2 * math.cos(t), xd=0.4 * math.sin(t), dxd=0.4 * math.cos(t))
        slave.step(h)
        out.append(slave.get(*OUTPUTS[slave.model]))
    return np.array(out)


def raw_instantiate(slave: HostedSlave, resource_location: bytes | None, callbacks=None, name: bytes = b"raw"):
    """fmi2Instantiate called directly, with any resource location."""
    files = slave.extracted
    functions = slave.callbacks if callbacks is None else callbacks
    c = slave.fmu.fmi2Instantiate(name, fmi2CoSimulation, files.guid.encode(), resource_location,
                                  byref(functions), fmi2False, fmi2False)
    return c


# ---------------------------------------------------------------------------
# Resource locations


@pytest.mark.parametrize("location", [None, b"file:///tmp/my%20fmus/Flexible%20Joint%25/resources",
                                      b"file://localhost/C:/Program%20Files/fmu/resources/", b"not a uri at all"])
def test_any_resource_location_is_accepted_and_not_used(make_slave, location):
    reference = make_slave("FlexibleJoint").instantiate().initialize(**X0)
    expected = drive(reference, 200)
    reference.free()

    slave = make_slave("FlexibleJoint")
    c = raw_instantiate(slave, location)
    assert c, slave.log
    slave.fmu.component = c
    slave.initialize(**X0)
    assert np.array_equal(drive(slave, 200), expected)
    slave.free()


def test_fmpy_extracted_into_a_folder_with_spaces_passes_an_escaped_uri(plant, make_slave, tmp_path):
    folder = tmp_path / "my fmus" / "Flexible Joint %"
    fmpy.extract(str(plant.path), unzipdir=str(folder))
    uri = (folder / "resources").as_uri()
    assert "%20" in uri and "%25" in uri  # what fmpy passes as fmuResourceLocation

    # fmpy's FMU2Slave.instantiate passes (unzipDirectory / "resources").as_uri().
    slave = make_slave(ExtractedFMU(plant.path, folder, plant.model_description), "spaces")
    assert slave.fmu.unzipDirectory == str(folder)
    slave.instantiate()
    slave.initialize()
    for k in range(100):
        slave.fmu.doStep(k * 1e-3, 1e-3)
    assert slave.log == []
    slave.fmu.terminate()
    slave.free()


# ---------------------------------------------------------------------------
# Callbacks


@pytest.mark.parametrize("model", MODELS)
def test_null_memory_callbacks_are_accepted(make_slave, model):
    """canNotUseMemoryManagementFunctions="true": the FMUs never call them."""
    normal = make_slave(model).instantiate().initialize(**(X0 if model == "FlexibleJoint" else {}))
    without = make_slave(model, memory_callbacks=False).instantiate()
    without.initialize(**(X0 if model == "FlexibleJoint" else {}))
    assert not without.callbacks.allocateMemory and not without.callbacks.freeMemory
    assert np.array_equal(drive(normal, 300), drive(without, 300))
    state = without.fmu.getFMUstate()
    without.fmu.deSerializeFMUstate(without.fmu.serializeFMUstate(state), state)
    without.fmu.freeFMUstate(state)


def test_no_logger_or_no_callbacks_refuse_instantiation_without_crashing(make_slave):
    slave = make_slave("FlexibleJoint")
    nothing = fmi2CallbackFunctions()  # every callback NULL
    assert not raw_instantiate(slave, None, callbacks=nothing)
    no_logger, _ = recording_callbacks()
    no_logger.logger = type(no_logger.logger)()  # NULL
    assert not no_logger.logger and no_logger.allocateMemory and no_logger.freeMemory
    assert not raw_instantiate(slave, None, callbacks=no_logger)
    files = slave.extracted
    assert not slave.fmu.fmi2Instantiate(b"raw", fmi2CoSimulation, files.guid.encode(), None, None, fmi2False, fmi2False)
    # The process is alive and the library still instantiates.
    c = raw_instantiate(slave, None)
    assert c
    slave.fmu.fmi2FreeInstance(c)
    slave.free()  # no component of fmpy's: unloads the library only


_PROXY_CHILD = r"""
import json, sys
from ctypes import byref
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy
sys.path.insert(0, sys.argv[1])
from conftest import extracted
files = extracted("FlexibleJoint")
records = []
def on_message(environment, name, status, category, message):
    records.append([name.decode(), status, category.decode(), message.decode()])
callbacks = fmi2CallbackFunctions()
callbacks.logger = fmi2CallbackLoggerTYPE(on_message)
addLoggerProxy(byref(callbacks))  # fmpy's C proxy: formats with the real variadic arguments
fmu = FMU2Slave(guid=files.guid, unzipDirectory=str(files.directory), modelIdentifier="FlexibleJoint",
                instanceName="%s%n%d%%")
fmu.instantiate(callbacks=callbacks)
try:
    fmu.setReal([9999], [1.0])
except FMICallException:
    pass
from ctypes import c_char_p
names = (c_char_p * 1)(b"log%s%n%x%%")
try:
    fmu.fmi2SetDebugLogging(fmu.component, 1, 1, names)
except FMICallException:
    pass
fmu.freeInstance()
print(json.dumps(records))
"""


def test_percent_signs_in_names_and_messages_arrive_intact_through_a_real_variadic_logger(tmp_path):
    """fmpy's native logger proxy formats (format, ...) with vsnprintf, as a C
    host does: the FMU must pass '%s' and the message, so that '%' in the
    instance name or in a message is never read as a conversion (a '%n'
    would write to memory). Run in a child process: the proxy keeps one
    callback per process."""
    script = tmp_path / "child.py"
    script.write_text(_PROXY_CHILD)
    run = subprocess.run([sys.executable, str(script), str(REPO_ROOT / "fmu-tests")], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    records = json.loads(run.stdout.strip().splitlines()[-1])
    assert len(records) == 2, records
    for name, status, category, _ in records:
        assert name == "%s%n%d%%" and status == 3 and category == "logStatusError"
    assert records[0][3].startswith("fmi2SetReal: value reference 9999 does not exist")
    assert 'unknown log category "log%s%n%x%%"' in records[1][3]


# ---------------------------------------------------------------------------
# Time in integer nanoseconds


def test_time_counted_in_integer_nanoseconds_over_10000_steps(make_slave):
    """A host that keeps time as integer nanoseconds passes t = n * 1e-9,
    which differs from the FMU's own sum t + h by rounding; every step is
    accepted, the plant gives bit for bit the run of a host counting in
    floating point, and a controller sampling every 5 ms takes its 2000
    samples in 10 s."""
    float_host = make_slave("FlexibleJoint").instantiate().initialize(**X0)
    ns_host = make_slave("FlexibleJoint").instantiate().initialize(**X0)
    controller = make_slave("SynergeticController").instantiate().initialize(Ts=0.005)
    h_ns = 1_000_000
    t_ns = 0
    held = []
    float_out, ns_out = [], []
    for k in range(10_000):
        float_host.set(tau=0.5)
        float_host.step(1e-3)
        float_out.append(float_host.get("q1", "dq1", "q2", "dq2"))
        ns_host.set(tau=0.5)
        ns_host.fmu.doStep(t_ns * 1e-9, h_ns * 1e-9)
        ns_out.append(ns_host.get("q1", "dq1", "q2", "dq2"))
        controller.set(q1=0.1 * math.sin(t_ns * 1e-9))
        controller.fmu.doStep(t_ns * 1e-9, h_ns * 1e-9)
        held.append(controller.get("tau_cmd")[0])
        t_ns += h_ns
    assert np.array_equal(np.array(float_out), np.array(ns_out))
    changes = np.count_nonzero(np.diff(held))
    # A sample every 5 ms: it changes the output when taken, and once more
    # when recomputed from the input set at that instant.
    assert 1990 <= changes <= 4000, changes
    assert ns_host.fmu.getRealStatus(2) == pytest.approx(10.0, abs=1e-9)  # fmi2LastSuccessfulTime


def test_irregular_nanosecond_steps_are_accepted(make_slave):
    slave = make_slave("FlexibleJoint").instantiate().initialize(**X0)
    t_ns = 0
    for k in range(10_000):
        h_ns = 333_333 + (k % 7) * 1_001
        slave.fmu.doStep(t_ns * 1e-9, h_ns * 1e-9)
        t_ns += h_ns
    assert all(math.isfinite(v) for v in slave.get("q1", "dq1", "q2", "dq2"))


# ---------------------------------------------------------------------------
# Getters one value reference at a time


@pytest.mark.parametrize("model", MODELS)
def test_getters_one_value_reference_at_a_time_equal_one_call_for_all(make_slave, model):
    slave = make_slave(model).instantiate().initialize(**(X0 if model == "FlexibleJoint" else {}))
    drive(slave, 50)
    if model != "FlexibleJoint" and model != "Reference":
        slave.set(q1=0.25)  # outputs now stale: the first single read refreshes them once
    variables = slave.extracted.model_description.modelVariables
    for kind, getter in (("Real", slave.fmu.getReal), ("Integer", slave.fmu.getInteger), ("Boolean", slave.fmu.getBoolean)):
        refs = [v.valueReference for v in variables if v.type == kind]
        if not refs:
            continue
        one_by_one = [getter([r])[0] for r in refs]
        assert one_by_one == getter(refs), kind
        assert one_by_one == [getter([r])[0] for r in reversed(refs)][::-1], kind


# ---------------------------------------------------------------------------
# Reset and a new run; terminate without a step

OTHER_PARAMETERS = {
    "FlexibleJoint": dict(q1_0=-0.2, dq1_0=0.1, k=80.0, m=1.3, max_step=5e-4),
    "SynergeticController": dict(K=-20.0, T1=0.1, Ts=0.002, tau_max=4.0),
    "SlidingModeController": dict(alpha1=8.0, alpha2=12.0, alpha3=6.0, Gamma=500.0, Ts=0.002),
    "Reference": dict(omega=3.0, amplitude=0.2, phase=0.4),
    "FlexibleJointDrive": dict(q2_0=-0.2, dq2_0=0.1, k=80.0, d=0.3, max_step=5e-4),
}


@pytest.mark.parametrize("model", MODELS)
def test_reset_then_a_run_with_other_parameters_equals_a_fresh_instance(make_slave, model):
    used = make_slave(model).instantiate().initialize(**(X0 if model == "FlexibleJoint" else {}))
    drive(used, 500)
    used.fmu.terminate()
    used.fmu.reset()
    used.initialize(**OTHER_PARAMETERS[model])
    fresh = make_slave(model).instantiate().initialize(**OTHER_PARAMETERS[model])
    assert np.array_equal(drive(used, 1000), drive(fresh, 1000))


@pytest.mark.parametrize("model", MODELS)
def test_terminate_and_free_without_a_step(make_slave, model):
    slave = make_slave(model).instantiate()
    slave.initialize()
    slave.fmu.terminate()
    values = slave.get(*OUTPUTS[model])  # still readable after terminate
    assert all(math.isfinite(v) for v in values)
    slave.free()
    # Without even an initialization.
    bare = make_slave(model).instantiate()
    bare.free()
