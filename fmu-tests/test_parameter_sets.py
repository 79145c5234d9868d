"""The parameter sets of the closed-loop SSPs (SSV files, tools/package-fmus/src/ssp.rs and
src/models/closed_loop.rs): each SSP binds its case's set and carries the
others its controller has; a host loads one by name and really applies it.

"exact tracking" (the synergetic controller with exact_tracking = true) on
the tracking case: fmpy (`study.hosts.simulate_ssp_as_shipped(path,
parameter_set=...)`), libcosim and ecos (the SSP bound to that set,
`study.hosts.with_parameter_set`; ecos selects it by name with
`init(parameter_set=...)`) each run it, and each gives the exact-tracking
result: a steady error of the order of 1e-5 rad where the shipped set (the
paper's manifold) leaves its 0.016 rad lag."""
from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest

import conftest  # noqa: F401  (puts the repository root, where `study` is, on sys.path)
from study import hosts

SET = "exact tracking"
RUNS = {"fmpy.ssp": hosts.run_fmpy_ssp, "libcosim": hosts.run_libcosim, "ecos": hosts.run_ecos}
STEADY_FROM = 10.0  # [s] the last 10 s of the 20 s tracking case


@pytest.fixture(scope="module")
def tracking_ssp() -> Path:
    return hosts.ssp_path("SynergeticController", "tracking")


def steady_error(run: hosts.Trajectory) -> float:
    """max |q1 - sin(0.5 t)| over the last 10 s (the case's reference)."""
    points, q1 = run.signals["q1"]
    t = points * run.step
    late = t >= STEADY_FROM
    return float(np.max(np.abs(q1[late] - np.sin(0.5 * t[late]))))


def test_the_ssp_carries_every_set_of_its_controller(tracking_ssp):
    files = hosts.parameter_set_files(tracking_ssp)
    assert set(files) == {"paper regulation", "paper tracking", "exact tracking"}
    assert set(files[SET]) == {"plant", "controller", "reference"}
    assert hosts.read_ssp(tracking_ssp).parameter_set == "paper tracking"
    sliding = hosts.parameter_set_files(hosts.ssp_path("SlidingModeController", "tracking"))
    assert set(sliding) == {"paper regulation", "paper tracking"}, "exact tracking is the synergetic law's"


def test_binding_another_set_changes_only_the_bindings(tracking_ssp, tmp_path):
    bound = hosts.with_parameter_set(tracking_ssp, SET, tmp_path / tracking_ssp.name)
    case = hosts.read_ssp(bound)
    assert case.parameter_set == SET
    values = {(p.component, p.name): p.value for p in case.parameters}
    assert values[("controller", "exact_tracking")] == 1.0
    shipped = {(p.component, p.name): p.value for p in hosts.read_ssp(tracking_ssp).parameters}
    assert {k: v for k, v in values.items() if k != ("controller", "exact_tracking")} == {
        k: v for k, v in shipped.items() if k != ("controller", "exact_tracking")}
    with pytest.raises(KeyError, match="no parameter set 'fast'"):
        hosts.with_parameter_set(tracking_ssp, "fast", tmp_path / "other.ssp")


def test_fmpy_loads_a_set_by_name(tracking_ssp, tmp_path):
    by_name = hosts.simulate_ssp_as_shipped(tracking_ssp, parameter_set=SET, stop_time=1.0)
    bound = hosts.simulate_ssp_as_shipped(hosts.with_parameter_set(tracking_ssp, SET, tmp_path / "bound.ssp"), stop_time=1.0)
    shipped = hosts.simulate_ssp_as_shipped(tracking_ssp, stop_time=1.0)
    assert np.array_equal(by_name["plant.q1"], bound["plant.q1"])
    assert not np.array_equal(by_name["controller.psi3"], shipped["controller.psi3"])


@pytest.mark.parametrize("host", RUNS)
def test_each_host_applies_the_set_it_is_given(host, tracking_ssp, tmp_path):
    run = RUNS[host]
    shipped = steady_error(run(tracking_ssp))
    exact = steady_error(run(hosts.with_parameter_set(tracking_ssp, SET, tmp_path / tracking_ssp.name)))
    print(f"{host}: steady error {shipped:.3g} rad with the shipped set, {exact:.3g} rad with {SET!r}")
    assert shipped > 0.015, "the paper manifold lags a moving reference by 0.016 rad"
    assert exact < 1e-3, f"{host} did not apply {SET!r}: steady error {exact:.3g} rad"


def with_gain(path: Path, file: str, name: str, value: float, destination: Path) -> Path:
    """A copy of the SSP whose SSV file `file` gives `name` the value `value`."""
    with zipfile.ZipFile(path) as source, zipfile.ZipFile(destination, "w") as target:
        for item in source.infolist():
            content = source.read(item)
            if item.filename == file:
                before = f'<ssv:Parameter name="{name}"><ssv:Real value="'.encode()
                start = content.index(before) + len(before)
                content = content[:start] + repr(value).encode() + content[content.index(b'"', start):]
            target.writestr(item, content)
    return destination


@pytest.mark.parametrize("host", RUNS)
def test_each_host_reads_the_bound_gain_set_from_its_file(host, tmp_path):
    """The bound controller set holds the FMU's defaults, so a host that
    ignored it would go unnoticed: a slower outer manifold (K = -10 instead
    of -31) in that file must change the regulation run."""
    path = hosts.ssp_path("SynergeticController", "regulation")
    (bound,) = [f for component, f in hosts.parameter_set_files(path)["paper regulation"].items() if component == "controller"]
    slower = with_gain(path, bound, "K", -10.0, tmp_path / path.name)
    assert {(p.component, p.name): p.value for p in hosts.read_ssp(slower).parameters}[("controller", "K")] == -10.0
    run = RUNS[host]
    shipped, changed = run(path).samples("q1"), run(slower).samples("q1")
    common = sorted(shipped.keys() & changed.keys())
    difference = max(abs(shipped[n] - changed[n]) for n in common)
    print(f"{host}: K = -10 moves q1 by up to {difference:.3g} rad")
    assert difference > 1e-3, f"{host} ignored the gain set's file: q1 moved by {difference:.3g} rad only"
