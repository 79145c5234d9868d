"""FMU state of the built FMUs (fmi2Get/Set/Free/Serialize/DeSerializeFMUstate):
a restored state continues bit-identically, in the same instance, in a fresh
one and in another process; foreign, damaged or forged bytes are refused
with fmi2Error and a message, and leave the instance as if never tried.

Run as a script, this file is the other process of the cross-process test:
    python test_fmu_state.py save MODEL BYTES_FILE      (runs to 5 s, writes the serialized state)
    python test_fmu_state.py continue MODEL BYTES_FILE OUT_FILE
"""

from __future__ import annotations

import math
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

from conftest import MODELS, OUTPUTS, HostedSlave

H = 1e-3
SAVE_AT = 5000  # steps of H: t = 5 s
END_AT = 10000  # t = 10 s
X0 = dict(q1_0=0.3, dq1_0=0.5, q2_0=0.3, dq2_0=0.5)  # the plant's initial state
TS = 5e-3  # sample period of the sampled controllers

# What drives each model's inputs (a function of time, so that a held sample
# and a freshly computed one differ); the outputs compared are conftest's OUTPUTS.
PARAMETERS = {
    "FlexibleJoint": X0,
    "SynergeticController": dict(Ts=TS),
    "SlidingModeController": dict(Ts=TS),
    "Reference": dict(omega=2.0, amplitude=0.7),
    "FlexibleJointDrive": dict(q2_0=0.3, dq2_0=0.5, d=0.2),
}


def inputs(model: str, t: float) -> dict[str, float]:
    if model == "FlexibleJoint":
        return dict(tau=2.0 * math.sin(3.0 * t), tau_ext=0.1 * math.cos(t))
    if model == "Reference":
        return {}
    s, c = math.sin(t), math.cos(t)
    if model == "FlexibleJointDrive":
        return dict(tau=2.0 * math.sin(3.0 * t), q1=0.3 * s, dq1=0.3 * c)
    return dict(q1=0.3 * s, dq1=0.3 * c, q2=0.31 * s, dq2=0.31 * c, xd=0.5 * s, dxd=0.5 * c, d2xd=-0.5 * s,
                d3xd=-0.5 * c, d4xd=0.5 * s)


def run(slave: HostedSlave, first: int, last: int) -> np.ndarray:
    """Steps k = first .. last-1 at t = k H, setting the inputs at t; returns
    the outputs after each step, shape (last - first, outputs)."""
    names = OUTPUTS[slave.model]
    out = []
    for k in range(first, last):
        t = k * H
        values = inputs(slave.model, t)
        if values:
            slave.set(**values)
        slave.fmu.doStep(t, H)
        out.append(slave.get(*names))
    return np.array(out)


def started(make_slave, model: str) -> HostedSlave:
    slave = make_slave(model).instantiate()
    slave.initialize(**PARAMETERS[model])
    return slave


def identical(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.tobytes() == b.tobytes()


# ---------------------------------------------------------------------------
# Continuations


@pytest.mark.parametrize("model", MODELS)
def test_restored_state_continues_bit_identically(make_slave, model):
    """Run to 5 s, save, run to 10 s, restore, run to 10 s again."""
    slave = started(make_slave, model)
    run(slave, 0, SAVE_AT)
    at_save = slave.get(*OUTPUTS[model])
    state = slave.fmu.getFMUstate()
    first = run(slave, SAVE_AT, END_AT)
    slave.fmu.setFMUstate(state)
    assert slave.get(*OUTPUTS[model]) == at_save
    second = run(slave, SAVE_AT, END_AT)
    slave.fmu.freeFMUstate(state)
    assert identical(first, second)
    assert np.all(np.isfinite(first)) and np.ptp(first[:, 0]) > 0  # a real, moving run


@pytest.mark.parametrize("model", MODELS)
def test_deserialized_state_continues_identically_in_a_fresh_instance(make_slave, model):
    slave = started(make_slave, model)
    run(slave, 0, SAVE_AT)
    state = slave.fmu.getFMUstate()
    serialized = slave.fmu.serializeFMUstate(state)
    slave.fmu.freeFMUstate(state)
    original = run(slave, SAVE_AT, END_AT)

    fresh = make_slave(model, "fresh").instantiate()  # only instantiated: no setup, no initialization
    restored = fresh.fmu.deSerializeFMUstate(serialized)
    fresh.fmu.setFMUstate(restored)
    fresh.fmu.freeFMUstate(restored)
    assert identical(run(fresh, SAVE_AT, END_AT), original)


@pytest.mark.parametrize("model", ["SynergeticController", "SlidingModeController"])
def test_held_sample_survives_save_and_restore(make_slave, model):
    """Saved between two samples (t = 5.002 s, samples at 5.000 and 5.005 s):
    the restored instance still holds the sample of 5.000 s, although its
    inputs now say otherwise, and takes the next one at 5.005 s."""
    between = SAVE_AT + 2
    slave = started(make_slave, model)
    run(slave, 0, between)
    held = slave.get("tau_cmd")
    serialized = slave.fmu.serializeFMUstate(state := slave.fmu.getFMUstate())
    slave.fmu.freeFMUstate(state)
    original = run(slave, between, between + 1000)

    fresh = make_slave(model, "fresh").instantiate()
    fresh.fmu.setFMUstate(restored := fresh.fmu.deSerializeFMUstate(serialized))
    fresh.fmu.freeFMUstate(restored)
    fresh.set(**inputs(model, between * H))  # new inputs between samples change nothing
    assert fresh.get("tau_cmd") == held
    continued = run(fresh, between, between + 1000)
    assert identical(continued, original)
    # The output was held between samples: row i is read at step index
    # between + 1 + i, and it changes only when that time is a sample
    # instant (computed from the inputs of the step before) or one step
    # after it (the same sample recomputed from the inputs set at the
    # instant: a sample may be re-evaluated until time moves on).
    per_sample = round(TS / H)
    read_at = between + 1 + np.flatnonzero(np.diff(original[:, 1])) + 1
    assert len(read_at) > 100 and set(read_at % per_sample) <= {0, 1}, read_at


def test_reference_time_is_part_of_the_state(make_slave):
    slave = started(make_slave, "Reference")
    run(slave, 0, SAVE_AT)
    serialized = slave.fmu.serializeFMUstate(state := slave.fmu.getFMUstate())
    slave.fmu.freeFMUstate(state)
    fresh = make_slave("Reference", "fresh").instantiate()
    fresh.fmu.setFMUstate(restored := fresh.fmu.deSerializeFMUstate(serialized))
    fresh.fmu.freeFMUstate(restored)
    # xd = amplitude sin(omega t) at t = 5 s, and the instance steps on from 5 s.
    assert fresh.get("xd")[0] == pytest.approx(0.7 * math.sin(2.0 * 5.0), abs=1e-12)
    assert fresh.get("xd") == slave.get("xd")
    fresh.refused(fresh.fmu.doStep, 0.0, H)  # its time is 5 s, not 0
    fresh.fmu.doStep(SAVE_AT * H, H)


# ---------------------------------------------------------------------------
# The error-controlled plant: the integrator's memory is part of the state


def held_in_blocks(t: float) -> dict[str, float]:
    """A torque held for 8 steps at a time: internal steps cross the points
    inside a block (a look-ahead past the point is part of the state) and
    restart where it changes."""
    return dict(tau=2.0 * math.sin(3.0 * H * 8 * math.floor(t / (8 * H) + 1e-9)), tau_ext=0.0)


def run_plant(slave: HostedSlave, first: int, last: int, torque) -> np.ndarray:
    out = []
    for k in range(first, last):
        slave.set(**torque(k * H))
        slave.fmu.doStep(k * H, H)
        out.append(slave.get(*OUTPUTS["FlexibleJoint"]))
    return np.array(out)


@pytest.mark.parametrize("torque", [held_in_blocks, lambda t: inputs("FlexibleJoint", t)], ids=["held", "changing"])
def test_error_controlled_plant_state_restores_the_same_future(make_slave, torque):
    save_at = SAVE_AT + 3  # inside a block of held torque
    slave = make_slave("FlexibleJoint").instantiate()
    slave.initialize(tolerance=1e-9, **X0, k=400.0)
    run_plant(slave, 0, save_at, torque)
    state = slave.fmu.getFMUstate()
    serialized = slave.fmu.serializeFMUstate(state)
    first = run_plant(slave, save_at, END_AT, torque)
    slave.fmu.setFMUstate(state)
    slave.fmu.freeFMUstate(state)
    assert identical(run_plant(slave, save_at, END_AT, torque), first)
    # A fresh instance given no tolerance takes the tolerance and the
    # integrator's memory from the bytes.
    fresh = make_slave("FlexibleJoint", "fresh").instantiate()
    fresh.initialize(**X0)
    fresh.fmu.setFMUstate(restored := fresh.fmu.deSerializeFMUstate(serialized))
    fresh.fmu.freeFMUstate(restored)
    assert identical(run_plant(fresh, save_at, END_AT, torque), first)
    # The tolerance is used: the fixed-step plant's future differs.
    fixed = make_slave("FlexibleJoint", "fixed").instantiate()
    fixed.initialize(**X0, k=400.0)
    assert not identical(run_plant(fixed, 0, END_AT, torque)[save_at:], first)


def test_reset_forgets_the_tolerance(make_slave):
    slave = make_slave("FlexibleJoint").instantiate()
    slave.initialize(tolerance=1e-6, **X0)
    run_plant(slave, 0, 100, held_in_blocks)
    slave.fmu.reset()
    slave.initialize(**X0)
    never = make_slave("FlexibleJoint", "never").instantiate()
    never.initialize(**X0)
    assert identical(run_plant(slave, 0, 1000, held_in_blocks), run_plant(never, 0, 1000, held_in_blocks))


# ---------------------------------------------------------------------------
# In another process

SCRIPT = Path(__file__).resolve()


def _child(*args: str) -> None:
    subprocess.run([sys.executable, str(SCRIPT), *args], check=True, timeout=120, cwd=SCRIPT.parent)


@pytest.mark.parametrize("model", ["FlexibleJoint", "SynergeticController"])
def test_serialized_state_continues_identically_in_another_process(make_slave, model, tmp_path):
    saved, out = tmp_path / "state.bin", tmp_path / "continued.npy"
    _child("save", model, str(saved))  # process 1: runs to 5 s, writes the bytes
    _child("continue", model, str(saved), str(out))  # process 2: restores them, runs to 10 s
    slave = started(make_slave, model)  # and this process, uninterrupted
    run(slave, 0, SAVE_AT)
    state = slave.fmu.getFMUstate()
    assert bytes(slave.fmu.serializeFMUstate(state)) == saved.read_bytes()  # process 1 saved what this one has
    slave.fmu.freeFMUstate(state)
    here = run(slave, SAVE_AT, END_AT)
    assert identical(np.load(out), here)


def _main(argv: list[str]) -> None:
    role, model, path = argv[:3]
    slave = HostedSlave(model).instantiate()
    try:
        if role == "save":
            slave.initialize(**PARAMETERS[model])
            run(slave, 0, SAVE_AT)
            state = slave.fmu.getFMUstate()
            Path(path).write_bytes(bytes(slave.fmu.serializeFMUstate(state)))
            slave.fmu.freeFMUstate(state)
        elif role == "continue":
            state = slave.fmu.deSerializeFMUstate(Path(path).read_bytes())
            slave.fmu.setFMUstate(state)
            slave.fmu.freeFMUstate(state)
            np.save(argv[3], run(slave, SAVE_AT, END_AT))
        else:
            raise SystemExit(f"unknown role {role}")
    finally:
        slave.free()


# ---------------------------------------------------------------------------
# Refused bytes


CHECKSUM_LEN = 4


def reseal(body: bytes) -> bytes:
    """`body` (everything but the checksum) with its CRC-32 (zlib's, IEEE)
    appended, as crates/fmi-exporter/src/engine/snapshot.rs documents the format."""
    return body + struct.pack("<I", zlib.crc32(body))


def varint(data: bytes, at: int) -> tuple[int, int]:
    """A postcard (LEB128) unsigned varint at `at`: (value, offset after it)."""
    value = shift = 0
    while True:
        byte = data[at]
        at += 1
        value |= (byte & 0x7F) << shift
        if not byte & 0x80:
            return value, at
        shift += 7


def fields(data: bytes) -> dict[str, slice]:
    """Where the documented fields are: magic 8, version u16, then the
    postcard body: model name and GUID each a varint length + text, then the
    instance state byte."""
    at = 10
    spans = {"magic": slice(0, 8), "version": slice(8, 10)}
    for name in ("model", "guid"):
        n, at = varint(data, at)
        spans[name] = slice(at, at + n)
        at += n
    spans["state"] = slice(at, at + 1)
    return spans


def with_field(data: bytes, name: str, value: bytes) -> bytes:
    span = fields(data)[name]
    assert span.stop - span.start == len(value)
    body = data[: span.start] + value + data[span.stop : -CHECKSUM_LEN]
    return reseal(body)


@pytest.fixture
def twins(make_slave):
    """Two plant instances run identically to 5 s; the test misuses the first,
    the second never sees it."""
    pair = [started(make_slave, "FlexibleJoint") for _ in range(2)]
    for slave in pair:
        run(slave, 0, SAVE_AT)
    return pair


def bad_bytes(genuine: bytes, other_model: bytes) -> dict[str, tuple[bytes, str]]:
    guid = genuine[fields(genuine)["guid"]]
    other_guid = guid[:1] + (b"0" if guid[1:2] != b"0" else b"1") + guid[2:]  # same length, another interface
    middle = len(genuine) // 2
    return {
        "another model": (other_model, "belongs to model Reference, not to FlexibleJoint"),
        "another interface version": (with_field(genuine, "guid", other_guid), "another interface version"),
        "another format version": (with_field(genuine, "version", struct.pack("<H", 3)), "format version 3 is not supported"),
        "truncated by one byte": (genuine[:-1], "checksum"),
        "truncated to half": (genuine[:middle], "checksum"),
        "truncated to 12 bytes": (genuine[:12], "truncated"),
        "empty": (b"", "wrong magic"),
        "not an FMU state": (b"GIF89a" + bytes(200), "wrong magic"),
        "corrupted (one byte flipped)": (
            genuine[:middle] + bytes([genuine[middle] ^ 0x40]) + genuine[middle + 1 :],
            "corrupted",
        ),
        "forged state 'step in progress'": (with_field(genuine, "state", bytes([3])), "no FMU state can be saved"),
    }


def test_foreign_damaged_and_forged_bytes_are_refused_and_change_nothing(make_slave, twins):
    victim, twin = twins
    state = victim.fmu.getFMUstate()
    genuine = bytes(victim.fmu.serializeFMUstate(state))
    reference = started(make_slave, "Reference")
    run(reference, 0, 10)
    other_model = bytes(reference.fmu.serializeFMUstate(ref_state := reference.fmu.getFMUstate()))
    reference.fmu.freeFMUstate(ref_state)

    cases = bad_bytes(genuine, other_model)
    for what, (data, reason) in cases.items():
        # Into a new FMU state, and into the existing one (which must survive).
        logged = victim.refused(victim.fmu.deSerializeFMUstate, data) + victim.refused(
            victim.fmu.deSerializeFMUstate, data, state
        )
        errors = [r for r in logged if r.category == "logStatusError"]
        assert len(errors) == 2, f"{what}: {logged}"
        for record in errors:
            assert record.status == 3 and record.message.startswith("fmi2DeSerializeFMUstate: "), what
            assert reason in record.message, f"{what}: {record.message!r} does not say {reason!r}"
        assert victim.get(*OUTPUTS["FlexibleJoint"]) == twin.get(*OUTPUTS["FlexibleJoint"]), what
    print(f"{len(cases)} kinds of bad bytes refused, each into a new and into an existing FMU state")

    # The existing state still holds what it held, and the instance continues
    # exactly like its twin, which never saw a bad byte.
    assert bytes(victim.fmu.serializeFMUstate(state)) == genuine
    victim_run, twin_run = run(victim, SAVE_AT, SAVE_AT + 1000), run(twin, SAVE_AT, SAVE_AT + 1000)
    assert identical(victim_run, twin_run)
    victim.fmu.setFMUstate(state)
    victim.fmu.freeFMUstate(state)
    assert identical(run(victim, SAVE_AT, SAVE_AT + 1000), twin_run)


def test_the_test_patches_fields_where_the_format_says(twins):
    """The patched GUID is refused for the GUID, not for the checksum: the
    test found the field; and re-sealing genuine bytes changes nothing."""
    victim, _ = twins
    state = victim.fmu.getFMUstate()
    genuine = bytes(victim.fmu.serializeFMUstate(state))
    victim.fmu.freeFMUstate(state)
    spans = fields(genuine)
    assert genuine[spans["magic"]] == b"FMIXSTAT"
    assert genuine[spans["model"]] == b"FlexibleJoint"
    assert genuine[spans["guid"]].decode() == victim.extracted.guid
    assert reseal(genuine[:-CHECKSUM_LEN]) == genuine
    restored = victim.fmu.deSerializeFMUstate(reseal(genuine[:-CHECKSUM_LEN]))
    victim.fmu.freeFMUstate(restored)


if __name__ == "__main__":
    _main(sys.argv[1:])
