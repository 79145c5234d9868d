"""The NumPy peer of the benchmark (study/robustness/numpy_peer.py: the
closed loop vectorized over the run axis, without FMUs) against the FMUs'
closed loop (study.closed_loop.ClosedLoop): the same series on the paper's
cases and on a batch of the robustness study's runs, to within what the
sines and cosines allow (NumPy's np.sin / np.cos against glibc's, which may
differ in the last bit; everything else is the same arithmetic in the same
order, so the series are bit for bit equal wherever the sines are)."""
from __future__ import annotations

import numpy as np

from study.cases import CASES, CONTROLLERS, scenario
from study.closed_loop import ClosedLoop
from study.robustness import numpy_peer
from study.robustness.design import RunSpec, lhs_deviations
from study.robustness.runner import scenario_of

# Measured on x86-64 with glibc and NumPy 2: 0, every series bit for bit
# equal. A NumPy with other vectorized sines (SVML on AVX-512) may differ by
# an ulp of sin per evaluation, carried through 10,000 steps of a
# contracting loop: of the order of 1e-15 rad, far below this bound.
TOLERANCE = 1e-11


def largest_differences(expected: dict, got: dict, runs: int) -> dict[str, float]:
    worst = {}
    for name, values in expected.items():
        column = got[name] if got[name].ndim == 1 else got[name][:, runs]
        worst[name] = float(np.max(np.abs(column - values)))
    return worst


def test_the_paper_cases_match_the_fmus_closed_loop():
    for key, controller in CONTROLLERS.items():
        with ClosedLoop(controller.fmu) as loop:
            for name, case in CASES.items():
                s = scenario(case, controller)
                expected = loop.run(s)
                assert expected.completed
                got = numpy_peer.run_batch(numpy_peer.batch_of([s]))
                worst = largest_differences(expected.series, got, 0)
                print(f"{key} {name}: max |q1 difference| {worst['q1']:.2e} rad, of any series "
                      f"{max(worst.values()):.2e}")
                assert max(worst.values()) <= TOLERANCE * max(1.0, float(np.max(np.abs(expected.series["tau_cmd"])))), \
                    (key, name, worst)
                assert worst["q1"] <= TOLERANCE, (key, name, worst)


def test_a_batch_of_the_studys_runs_matches_run_by_run():
    """Eight regulation runs with the plant off the controller's model by up
    to 30 % (the study's Latin hypercube), stepped as one batch."""
    for key in ("synergetic_paper", "smc"):
        specs = [RunSpec(f"peer/{i}", "lhs", key, "regulation", "none", 0.0, i, tuple(float(v) for v in row))
                 for i, row in enumerate(lhs_deviations(8, seed=3))]
        scenarios = [scenario_of(spec) for spec in specs]
        got = numpy_peer.run_batch(numpy_peer.batch_of(scenarios))
        with ClosedLoop(CONTROLLERS[key].fmu) as loop:
            for i, s in enumerate(scenarios):
                expected = loop.run(s)
                assert expected.completed
                worst = largest_differences(expected.series, got, i)
                assert worst["q1"] <= TOLERANCE, (key, i, worst)
