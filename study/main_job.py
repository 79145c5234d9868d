"""The project's main job: co-simulate the paper's two cases for the three
controllers through the FMUs (the master of study/closed_loop.py, natively
where crates/batch-master is built: study/native_master.py; 1 ms communication step),
sweep the controller sample period, and write results/:

- <case>_<controller>.csv: the time series of each run;
- regulation.png, tracking.png: in the layout of the paper's Figures 2, 3;
- metrics.md, metrics.json: metrics computed from the CSV files, with the
  paper's figures side by side;
- ts_sweep.md, ts_sweep.json, ts_sweep.png: the sample-period sweep;
- poles.md, poles.json: the closed loop's poles from the FMUs' directional
  derivatives against the designed ones (study/poles.py).

Run it as `python -m study.main_job` from the repository root (or through
scripts/main-job, which builds the FMUs first).
"""
from __future__ import annotations

import time

from study.cases import CASES, COMMUNICATION_STEP, CONTROLLERS, scenario
from study.closed_loop import start_value
from study.native_master import NativeClosedLoop, loop_class, run_series
from study.figures import regulation_figure, sweep_figure, tracking_figure
from study.metrics import BAND, regulation_metrics, tracking_metrics
from study.output import RESULTS, markdown_table, number, read_csv, write_csv, write_json
from study.poles import pole_analysis, poles_markdown
from study.paper_comparison import PAPER_FIGURES, PAPER_QUOTES, comparison_markdown, paper_manifold_lag
from study.sweep import (CHATTER_DEFINITION, SAMPLE_PERIODS, degradation_onsets, line_name, run_sweep,
                         sweep_markdown)

DEFINITIONS = [
    f"**Settling time**: the last time |q1| >= {BAND} rad (regulation) or |q1 - xd| >= {BAND} rad "
    "(tracking: the time from which the error stays in the band); \"never\" if the signal still leaves the "
    "band in the second half of the run.",
    "**Overshoot**: the largest excursion of q1 past 0 on the side opposite to q1(0) = 0.3 rad, in rad and "
    "in % of 0.3 rad.",
    "**Initial rise**: how far q1 first moves beyond q1(0) away from 0 (dq1(0) = 0.5 rad/s points away).",
    "**tau(0)**, **peak abs(tau)**: the applied (limited) torque at t = 0 and its largest magnitude.",
    "**Torque total variation**: sum over the run of |tau[n+1] - tau[n]| at the 1 ms communication points.",
    "**At limit**: the time the commanded torque tau_cmd exceeds the 10 N.m limit.",
    "**Largest abs(e) after the band time**: max |q1 - xd| from the band time on; over the last 10 s if the "
    "error never stays in the band. **Steady error**: max |q1 - xd| over the last 10 s. "
    "**Peak abs(e)**: over the whole run.",
]


def simulate_cases() -> dict[str, dict[str, dict]]:
    """Runs every case with every controller, writes one CSV per run, and
    returns the series read back from those CSV files."""
    series = {}
    for case_name, case in CASES.items():
        series[case_name] = {}
        for key, controller in CONTROLLERS.items():
            path = RESULTS / f"{case_name}_{key}.csv"
            write_csv(path, run_series(scenario(case, controller)))
            series[case_name][key] = read_csv(path)
    return series


def case_metrics(series: dict) -> dict:
    metric_sets = {"regulation": regulation_metrics, "tracking": tracking_metrics}
    return {
        case_name: {
            key: metric_sets[case_name](runs, start_value(CONTROLLERS[key].fmu, "tau_max"))
            for key, runs in by_controller.items()
        }
        for case_name, by_controller in series.items()
    }


def regulation_table(metrics: dict) -> str:
    rows = [[CONTROLLERS[key].label, number(m["settling_time_s"]), f"{m['overshoot_rad']:.2g}",
             f"{m['overshoot_percent']:.2g}", f"{m['initial_rise_rad']:.4f}", f"{m['initial_torque_Nm']:.2f}",
             f"{m['peak_abs_tau_Nm']:.2f}", f"{m['torque_total_variation_Nm']:.2f}",
             f"{1e3 * m['saturated_time_s']:.0f}"]
            for key, m in metrics["regulation"].items()]
    return markdown_table(["Controller", "Settling [s]", "Overshoot [rad]", "Overshoot [% of 0.3]",
                           "Initial rise [rad]", "tau(0) [N.m]", "Peak abs(tau) [N.m]",
                           "Torque total variation [N.m]", "At limit [ms]"], rows)


def tracking_table(metrics: dict) -> str:
    rows = [[CONTROLLERS[key].label, number(m["band_time_s"]),
             f"{m['largest_error_after_band_rad']:.4f}" + (" (last 10 s)" if m["band_time_s"] is None else ""),
             f"{m['peak_abs_error_rad']:.4f}", f"{m['steady_error_rad']:.3g}", f"{m['initial_torque_Nm']:.2f}",
             f"{m['peak_abs_tau_Nm']:.2f}", f"{m['torque_total_variation_Nm']:.2f}",
             f"{1e3 * m['saturated_time_s']:.0f}"]
            for key, m in metrics["tracking"].items()]
    return markdown_table(["Controller", f"Time to stay in {BAND} rad band [s]", "Largest abs(e) after it [rad]",
                           "Peak abs(e) [rad]", "Steady error, last 10 s [rad]", "tau(0) [N.m]",
                           "Peak abs(tau) [N.m]", "Torque total variation [N.m]", "At limit [ms]"], rows)


def metrics_markdown(metrics: dict, comparison: str) -> str:
    return "\n".join([
        "# Closed-loop metrics",
        "",
        "FMUs FlexibleJoint, Reference and each controller co-simulated by the master of study/closed_loop.py "
        f"({'native, crates/batch-master' if loop_class() is NativeClosedLoop else 'through fmpy'}; the same "
        f"series bit for bit), communication step {1e3 * COMMUNICATION_STEP:g} ms, controllers at their "
        "defaults: torque limit 10 N.m, Ts = 0 (the law is evaluated at every communication point and held over "
        "the step, the same as Ts = 1 ms), SMC boundary layer Phi = 1. Computed from the CSV files "
        "results/<case>_<controller>.csv by study/metrics.py.",
        "",
        "- Case 1, regulation: x0 = [0.3, 0.5, 0.3, 0.5] to the origin (Reference shape 0, value 0), 10 s.",
        "- Case 2, tracking: q1 follows xd = sin(0.5 t) (Reference shape 1) from rest, x0 = 0, 20 s. "
        "(The paper's text gives x0 = [0.3, 0.5, 0.3, 0.5] for this case too.)",
        "",
        *[f"- {d}" for d in DEFINITIONS],
        "",
        "## Case 1: regulation",
        "",
        regulation_table(metrics),
        "## Case 2: tracking",
        "",
        tracking_table(metrics),
        comparison,
    ])


def main() -> None:
    started = time.perf_counter()
    RESULTS.mkdir(exist_ok=True)
    series = simulate_cases()
    metrics = case_metrics(series)

    gamma = start_value("SlidingModeController", "Gamma")
    sweep = run_sweep(gamma)
    shortest_ts_smc = [e["settling_time_s"] for e in sweep
                       if e["controller"] == "smc" and e["Ts_s"] == SAMPLE_PERIODS[0] and not e["chattering"]]
    omega = CASES["tracking"].reference["omega"]
    lag = paper_manifold_lag(omega, start_value("SynergeticController", "K"))
    comparison = comparison_markdown(metrics, (min(shortest_ts_smc), max(shortest_ts_smc)), lag)

    (RESULTS / "metrics.md").write_text(metrics_markdown(metrics, comparison))
    write_json(RESULTS / "metrics.json", {
        "setup": {"communication_step_s": COMMUNICATION_STEP, "band_rad": BAND,
                  "cases": {name: {"stop_time_s": c.stop_time, "x0": list(c.x0), "reference": c.reference}
                            for name, c in CASES.items()},
                  "controllers": {key: {"fmu": c.fmu, "parameters": c.parameters, "label": c.label}
                                  for key, c in CONTROLLERS.items()}},
        "regulation": metrics["regulation"],
        "tracking": metrics["tracking"],
        "paper": {"figures": PAPER_FIGURES, "quotes": PAPER_QUOTES},
        "paper_manifold_lag_rad": lag,
    })
    onsets = degradation_onsets(sweep)
    (RESULTS / "ts_sweep.md").write_text(sweep_markdown(sweep, gamma))
    write_json(RESULTS / "ts_sweep.json", {"gamma": gamma, "chatter_indicator": CHATTER_DEFINITION,
                                           "runs": sweep, "degradation": onsets})

    poles = pole_analysis()
    (RESULTS / "poles.md").write_text(poles_markdown(poles))
    write_json(RESULTS / "poles.json", poles)

    labels = {key: c.label for key, c in CONTROLLERS.items()}
    regulation_figure(series["regulation"], labels, RESULTS / "regulation.png")
    tracking_figure(series["tracking"], labels, RESULTS / "tracking.png")
    sweep_figure(sweep, gamma, CASES["regulation"].stop_time, RESULTS / "ts_sweep.png")

    print("Case 1: regulation\n" + regulation_table(metrics))
    print("Case 2: tracking\n" + tracking_table(metrics))
    print("Ts sweep (regulation): where each controller starts to degrade")
    for onset in onsets:
        name = line_name(onset["controller"], onset["Phi"])
        where = ("no degradation in the sweep" if onset["degrades_from_Ts_s"] is None
                 else f"from Ts = {1e3 * onset['degrades_from_Ts_s']:g} ms ({onset['reason']})")
        print(f"  {name}: {where}")
    print("Closed-loop poles from the FMUs' directional derivatives (worst relative error of the "
          "characteristic polynomial against the design):")
    for row in poles:
        print(f"  {row['label']}: {row['max_relative_coefficient_error']:.1e}")
    print(f"\nWrote {RESULTS}/ (CSV, PNG, metrics.md/.json, ts_sweep.md/.json, poles.md/.json)")
    print(f"study.main_job wall time: {time.perf_counter() - started:.1f} s")


if __name__ == "__main__":
    main()
