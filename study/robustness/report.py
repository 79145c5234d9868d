"""The study's report: results/robustness.md (key numbers, Sobol' indices,
findings) and the figures results/robustness_*.png, from the table of runs.

Everything here is computed from the runs' rows (the Parquet parts): rerun
`python -m study.robustness` on a finished folder to rebuild the report
without running anything.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from study.cases import CASES, CONTROLLERS  # noqa: E402
from study.metrics import BAND  # noqa: E402
from study.output import markdown_table  # noqa: E402
from study.robustness.design import DISTURBANCES, MISMATCHED, SAMPLE_PERIODS, SPREAD, sobol_problem  # noqa: E402
from study.robustness.runner import STATE_BOUND  # noqa: E402

SIDE = 0.10  # "low" / "high" side of a deviation: delta < -SIDE or > +SIDE
BINS = np.linspace(-SPREAD, SPREAD, 7)
COLOURS = {"none": "tab:blue", "step": "tab:orange", "sine": "tab:green"}
# I and l look alike in most fonts.
NAMES = {"k": "k (stiffness)", "I": "I (link inertia)", "J": "J (motor inertia)", "m": "m (link mass)",
         "l": "l (link length)"}


def _ms(ts: float) -> str:
    return f"{1e3 * ts:g} ms"


def _pct(x: float) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.0f} %"


def _g(x: float, digits: int = 3) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def label(controller: str) -> str:
    return CONTROLLERS[controller].label


# ---------------------------------------------------------------------------
# Tables


def key_numbers(lhs: pd.DataFrame) -> pd.DataFrame:
    """One row per controller, case, disturbance and Ts over the Monte Carlo
    samples (the nominal point excluded)."""
    mc = lhs[lhs["sample"] >= 0]
    rows = []
    for (controller, case, disturbance, ts), g in mc.groupby(["controller", "case", "disturbance", "Ts_s"], sort=False):
        settled = g[g["settled"]]
        rows.append({
            "controller": controller, "case": case, "disturbance": disturbance, "Ts_s": ts, "runs": len(g),
            "p_settled": g["settled"].mean(), "p_stable": g["stable"].mean(),
            "failed_runs": int((g["outcome"] != "completed").sum()),
            "settling_median_s": settled["settling_time_s"].median(),
            "settling_p90_s": settled["settling_time_s"].quantile(0.9) if len(settled) else math.nan,
            "steady_error_median_rad": g["steady_error_rad"].median(),
            "steady_error_p95_rad": g["steady_error_rad"].quantile(0.95),
            "peak_tau_median_Nm": g["peak_abs_tau_Nm"].median(),
            "at_limit_median_s": g["saturated_time_s"].median(),
            "tv_median_Nm": g["torque_total_variation_Nm"].median(),
        })
    return pd.DataFrame(rows)


def key_numbers_markdown(numbers: pd.DataFrame) -> str:
    rows = [[label(r.controller), r.case, r.disturbance, _ms(r.Ts_s), str(r.runs), _pct(r.p_settled),
             _pct(r.p_stable), str(r.failed_runs), f"{_g(r.settling_median_s)} / {_g(r.settling_p90_s)}",
             f"{_g(r.steady_error_median_rad, 2)} / {_g(r.steady_error_p95_rad, 2)}", _g(r.peak_tau_median_Nm),
             _g(r.at_limit_median_s), _g(r.tv_median_Nm)]
            for r in numbers.itertuples()]
    return markdown_table(["controller", "case", "tau_ext", "Ts", "runs", "settled", "stable", "failed",
                           "settling median / p90 [s]", "steady error median / p95 [rad]", "peak abs(tau) [N.m]",
                           "at limit [s]", "torque TV [N.m]"], rows)


def nominal_markdown(lhs: pd.DataFrame) -> str:
    nominal = lhs[(lhs["sample"] < 0) & (lhs["disturbance"] == "none") & (lhs["Ts_s"] == 0.0)]
    rows = [[label(r.controller), r.case, "yes" if r.settled else "no", _g(r.settling_time_s, 4),
             _g(r.steady_error_rad, 3), _g(r.peak_abs_tau_Nm, 4), _g(r.torque_total_variation_Nm, 4),
             _g(r.saturated_time_s, 3)] for r in nominal.itertuples()]
    return markdown_table(["controller", "case", "settled", "settling [s]", "steady error [rad]",
                           "peak abs(tau) [N.m]", "torque TV [N.m]", "at limit [s]"], rows)


SOBOL_OUTPUTS = {"settling_time_s": "settling time", "steady_error_rad": "steady error"}
MOST_CENSORED = 0.5  # above this fraction of unsettled runs, a settling time has no Sobol' indices


def sobol_indices(sobol: pd.DataFrame) -> list[dict]:
    """SALib's first- and total-order indices per controller, case and output.
    An unsettled run's settling time counts as the run's duration (censored);
    an output that is constant, or not finite in some run, has no indices."""
    from SALib.analyze import sobol as sobol_analysis

    problem = sobol_problem()
    entries = []
    for (controller, case), g in sobol.groupby(["controller", "case"], sort=False):
        g = g.sort_values("sample")
        for output, name in SOBOL_OUTPUTS.items():
            y = g[output].to_numpy(dtype=float)
            note = None
            if output == "settling_time_s":
                unsettled = np.isnan(y) & (g["outcome"] == "completed").to_numpy()
                y = np.where(unsettled, CASES[case].stop_time, y)
                if unsettled.any():
                    note = f"{unsettled.mean():.0%} never settle (counted as {CASES[case].stop_time:g} s)"
            entry = {"controller": controller, "case": case, "output": output, "runs": len(y), "note": note}
            if output == "settling_time_s" and unsettled.mean() > MOST_CENSORED:
                # Mostly the censoring value: the indices would say which
                # parameter lets the rare run settle, not what sets a time.
                entry.update(S1=None, ST=None, note=f"{unsettled.mean():.0%} never settle: no indices")
            elif not np.all(np.isfinite(y)) or np.ptp(y) == 0:
                entry.update(S1=None, ST=None, note="constant or not finite: no indices" if note is None else note)
            else:
                result = sobol_analysis.analyze(problem, y, calc_second_order=False, seed=1)
                entry.update(S1=result["S1"].tolist(), S1_conf=result["S1_conf"].tolist(),
                             ST=result["ST"].tolist(), ST_conf=result["ST_conf"].tolist())
            entries.append(entry)
    return entries


def sobol_markdown(entries: list[dict]) -> str:
    rows = []
    for e in entries:
        if e["ST"] is None:
            cells = ["-"] * len(MISMATCHED)
        else:
            cells = [f"{s1:.2f} / {st:.2f}" for s1, st in zip(e["S1"], e["ST"])]
        rows.append([label(e["controller"]), e["case"], SOBOL_OUTPUTS[e["output"]], str(e["runs"]), *cells,
                     e["note"] or ""])
    return markdown_table(["controller", "case", "output", "runs", *[f"{p}: S1 / ST" for p in MISMATCHED], "note"],
                          rows)


# ---------------------------------------------------------------------------
# Findings: sentences whose numbers come from the tables


def side_success(lhs: pd.DataFrame, controller: str, case: str, parameter: str) -> tuple[float, float]:
    g = lhs[(lhs["controller"] == controller) & (lhs["case"] == case) & (lhs["disturbance"] == "none")
            & (lhs["Ts_s"] == 0.0) & (lhs["sample"] >= 0)]
    column = g[f"delta_{parameter}"]
    return g[column < -SIDE]["settled"].mean(), g[column > SIDE]["settled"].mean()


FEW_SOBOL = 64  # below this base N, the estimates are noise (SALib's confidence intervals say so too)


def findings(lhs: pd.DataFrame, numbers: pd.DataFrame, sobol: list[dict], sobol_base: int = FEW_SOBOL) -> list[str]:
    def number(controller, case, disturbance, ts, column):
        row = numbers[(numbers.controller == controller) & (numbers.case == case)
                      & (numbers.disturbance == disturbance) & (numbers.Ts_s == ts)]
        return float(row[column].iloc[0]) if len(row) else math.nan

    out = []
    for controller in CONTROLLERS:
        regulation = number(controller, "regulation", "none", 0.0, "p_settled")
        tracking = number(controller, "tracking", "none", 0.0, "p_settled")
        sentence = (f"**{label(controller)}**: with the plant off its model by up to ±{SPREAD:.0%} in every parameter, "
                    f"it settles into the {BAND} rad band in {_pct(regulation)} of the regulation runs and "
                    f"{_pct(tracking)} of the tracking runs (no disturbance, Ts = 0)")
        overall = {"regulation": regulation, "tracking": tracking}
        for case in CASES:
            worst = None
            for parameter in MISMATCHED:
                low, high = side_success(lhs, controller, case, parameter)
                for side, p in (("below -", low), ("above +", high)):
                    if not math.isnan(p) and (worst is None or p < worst[0]):
                        worst = (p, parameter, side)
            if worst is not None and worst[0] < overall.get(case, 1.0) - 0.05:  # a drop, not noise
                p, parameter, side = worst
                sentence += (f"; in {case} it breaks first with the plant's {NAMES[parameter]} {side}{SIDE:.0%} "
                             f"of the model, where {_pct(p)} settle")
        out.append(sentence + ".")
    for controller in CONTROLLERS:
        parts = []
        for disturbance, d in DISTURBANCES.items():
            if d is None:
                continue
            p = number(controller, "regulation", disturbance, 0.0, "p_settled")
            e = number(controller, "regulation", disturbance, 0.0, "steady_error_median_rad")
            parts.append(f"{d.describe()}: {_pct(p)} settle, median steady error {_g(e, 2)} rad")
        out.append(f"Disturbance on the link, {label(controller)} (regulation, Ts = 0): " + "; ".join(parts) + ".")
    sampled = [ts for ts in SAMPLE_PERIODS if ts > 0]
    for ts in sampled:
        parts = []
        for controller in CONTROLLERS:
            p0 = number(controller, "regulation", "none", 0.0, "p_settled")
            p = number(controller, "regulation", "none", ts, "p_settled")
            limit = number(controller, "regulation", "none", ts, "at_limit_median_s")
            parts.append(f"{label(controller)} {_pct(p0)} -> {_pct(p)} (median time at the torque limit {_g(limit)} s)")
        out.append(f"Sampling the controller at Ts = {_ms(ts)} (regulation, no disturbance), runs that settle: "
                   + "; ".join(parts) + ".")
    for controller in CONTROLLERS:
        p = number(controller, "tracking", "none", 0.0, "p_settled")
        e = number(controller, "tracking", "none", 0.0, "steady_error_median_rad")
        e95 = number(controller, "tracking", "none", 0.0, "steady_error_p95_rad")
        out.append(f"Tracking sin(0.5 t) with a mismatched plant, {label(controller)}: {_pct(p)} of the runs stay in "
                   f"the band; steady error median {_g(e, 2)} rad, p95 {_g(e95, 2)} rad (no disturbance, Ts = 0). "
                   "Neither law has integral action, and a wrong m l leaves part of the gravity torque m g l sin q1 "
                   "uncompensated, which is large when |q1| swings to 1 rad and vanishes at the regulation target "
                   "q1 = 0.")
    wanted = {("regulation", "settling_time_s"), ("regulation", "steady_error_rad"), ("tracking", "steady_error_rad")}
    if sobol and sobol_base < FEW_SOBOL:
        out.append(f"Sobol': base N = {sobol_base} is far too few for meaningful indices (this is a smoke test of "
                   f"the pipeline; the full study has N = 128): none are summarised here.")
        sobol = []
    for e in sobol:
        if e["ST"] is None or (e["case"], e["output"]) not in wanted:
            continue
        order = np.argsort(e["ST"])[::-1]
        ranked = ", ".join(f"{MISMATCHED[i]} {e['ST'][i]:.2f}" for i in order if e["ST"][i] >= 0.05)
        small = [MISMATCHED[i] for i in order if e["ST"][i] < 0.05]
        out.append(f"Sobol', {label(e['controller'])}, {e['case']} {SOBOL_OUTPUTS[e['output']]}: total indices "
                   f"{ranked}" + (f"; {', '.join(small)} below 0.05" if small else "")
                   + f" (first-order sum {sum(e['S1']):.2f}: the parameters act together; m and l enter the plant "
                   "only as the product m l).")
    unstable = int((~lhs["stable"]).sum())
    failed = int((lhs["outcome"] != "completed").sum())
    out.append(f"Stability: {unstable} of {len(lhs)} Monte Carlo runs left the bound |state| <= {STATE_BOUND:g} "
               f"or did not complete; {failed} ended with an FMI status other than fmi2OK (a discard) or an error.")
    return out


# ---------------------------------------------------------------------------
# Figures


def _binned(g: pd.DataFrame, column: str):
    centres = (BINS[:-1] + BINS[1:]) / 2
    which = np.clip(np.digitize(g[column], BINS) - 1, 0, len(centres) - 1)
    p = np.array([g["settled"][which == i].mean() if np.any(which == i) else np.nan for i in range(len(centres))])
    return centres, p


def success_figure(lhs: pd.DataFrame, ts: float, path: Path) -> None:
    mc = lhs[(lhs["sample"] >= 0) & (lhs["Ts_s"] == ts)]
    fig, axes = plt.subplots(len(MISMATCHED), len(CONTROLLERS), figsize=(12, 11), sharex=True, sharey=True)
    for j, controller in enumerate(CONTROLLERS):
        for i, parameter in enumerate(MISMATCHED):
            ax = axes[i, j]
            for case, style in zip(CASES, ("-", "--")):
                for disturbance in DISTURBANCES:
                    g = mc[(mc.controller == controller) & (mc.case == case) & (mc.disturbance == disturbance)]
                    if len(g):
                        x, p = _binned(g, f"delta_{parameter}")
                        ax.plot(100 * x, p, style, marker="o", ms=3, color=COLOURS[disturbance],
                                label=f"{case}, tau_ext {disturbance}")
            ax.set_ylim(-0.05, 1.05)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(label(controller), fontsize=10)
            if j == 0:
                ax.set_ylabel(f"P(settled)\nvs {NAMES[parameter]}")
            if i == len(MISMATCHED) - 1:
                ax.set_xlabel("plant parameter off the model [%]")
    axes[0, 0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"Probability of settling into the {BAND} rad band against each mismatch (Ts = {_ms(ts)}; "
                 f"bins of {100 * (BINS[1] - BINS[0]):.0f} %, other parameters random)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def settling_figure(lhs: pd.DataFrame, path: Path) -> None:
    mc = lhs[(lhs["sample"] >= 0) & (lhs["Ts_s"] == 0.0) & (lhs["case"] == "regulation")]
    stop = CASES["regulation"].stop_time
    fig, axes = plt.subplots(len(MISMATCHED), len(CONTROLLERS), figsize=(12, 11), sharex=True, sharey=True)
    for j, controller in enumerate(CONTROLLERS):
        for i, parameter in enumerate(MISMATCHED):
            ax = axes[i, j]
            for disturbance in DISTURBANCES:
                g = mc[(mc.controller == controller) & (mc.disturbance == disturbance)]
                x = 100 * g[f"delta_{parameter}"]
                settled = g["settled"].to_numpy()
                ax.scatter(x[settled], g["settling_time_s"][settled], s=4, alpha=0.5, color=COLOURS[disturbance],
                           label=f"tau_ext {disturbance}")
                ax.scatter(x[~settled], np.full((~settled).sum(), stop * 1.02), s=8, marker="x",
                           color=COLOURS[disturbance], alpha=0.5)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(label(controller), fontsize=10)
            if j == 0:
                ax.set_ylabel(f"settling [s]\nvs {NAMES[parameter]}")
            if i == len(MISMATCHED) - 1:
                ax.set_xlabel("plant parameter off the model [%]")
    axes[0, 0].legend(fontsize=7, loc="upper left", markerscale=3)
    fig.suptitle(f"Settling time of the regulation case against each mismatch (Ts = 0; x at {stop:g} s: never settles)",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def sobol_figure(entries: list[dict], path: Path) -> None:
    panels = [(case, output) for case in CASES for output in SOBOL_OUTPUTS]
    fig, axes = plt.subplots(1, len(panels), figsize=(15, 3.8), sharey=True)
    width = 0.8 / len(CONTROLLERS)
    x = np.arange(len(MISMATCHED))
    for ax, (case, output) in zip(axes, panels):
        drawn = 0
        for k, controller in enumerate(CONTROLLERS):
            e = next((e for e in entries if e["controller"] == controller and e["case"] == case
                      and e["output"] == output), None)
            if e is None or e["ST"] is None:
                continue
            drawn += 1
            offset = x - 0.4 + (k + 0.5) * width
            ax.bar(offset, e["ST"], width, yerr=np.minimum(e["ST_conf"], 1.0), color=f"C{k}", alpha=0.45, capsize=2,
                   label=f"{label(controller)}: total")
            ax.bar(offset, e["S1"], width * 0.5, color=f"C{k}", label="first order")
        ax.set_xticks(x, [NAMES[p].replace(" (", "\n(") for p in MISMATCHED], fontsize=7)
        ax.set_ylim(-0.1, 1.2)  # estimates outside [0, 1] are sampling noise
        ax.set_title(f"{case}: {SOBOL_OUTPUTS[output]}", fontsize=10)
        if not drawn:
            ax.text(0.5, 0.5, f"no indices: more than {MOST_CENSORED:.0%} of the runs\nnever settle (see the table)",
                    transform=ax.transAxes, ha="center", fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("Sobol' index")
    axes[0].legend(fontsize=6)
    fig.suptitle("Sobol' indices of the plant-model mismatch (no disturbance, Ts = 0): wide bars total, narrow first order",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------


def throughput(table: pd.DataFrame) -> dict:
    """Runs per second per core from the workers' own per-run wall times."""
    out = {}
    for case, g in table[table["outcome"] == "completed"].groupby("case"):
        out[case] = {"runs": len(g), "mean_wall_s": float(g["wall_s"].mean()),
                     "runs_per_s_per_core": float(1.0 / g["wall_s"].mean())}
    return out


def write_report(table: pd.DataFrame, manifest: dict, directory: Path) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    lhs, sobol = table[table["design"] == "lhs"], table[table["design"] == "sobol"]
    numbers = key_numbers(lhs)
    entries = sobol_indices(sobol) if len(sobol) else []
    figures = {f"robustness_success_Ts{1e3 * ts:g}ms.png": ts for ts in SAMPLE_PERIODS}
    for name, ts in figures.items():
        success_figure(lhs, ts, directory / name)
    settling_figure(lhs, directory / "robustness_settling.png")
    if entries:
        sobol_figure(entries, directory / "robustness_sobol.png")
    speed = throughput(table)
    size = manifest["size"]
    lines = [
        "# Robustness of the controllers: Monte Carlo and Sobol' sensitivity",
        "",
        f"Study '{manifest['name']}', seed {manifest['seed']}: {manifest['runs']} closed-loop co-simulations of the "
        "FMUs (Reference -> controller -> FlexibleJoint, fmpy FMU2Slave through study/closed_loop.ClosedLoop, 1 ms "
        f"communication step), on Dask. Monte Carlo: {size['lhs_samples']} Latin-hypercube samples of the plant's "
        f"k, I, J, m, l, each within ±{SPREAD:.0%} of the controller's model, plus the nominal point, for every "
        f"controller, case, disturbance (none; {DISTURBANCES['step'].describe()}; {DISTURBANCES['sine'].describe()}) "
        f"and Ts in {{{', '.join(_ms(t) for t in SAMPLE_PERIODS)}}}. Sensitivity: SALib's Sobol' design, base N = "
        f"{size['sobol_base']} ({size['sobol_base'] * (len(MISMATCHED) + 2)} runs per controller and case, no "
        "disturbance, Ts = 0). Written by `python -m study.robustness` (scripts/robustness) from the Parquet parts.",
        "",
        f"Settled: the error e = q1 - xd stays in |e| < {BAND} rad over the second half of the run at least "
        "(study/metrics.settling_time); steady error: max |e| over the second half; at limit: time the commanded "
        f"torque exceeds the limit; stable: the run completed and every state stayed within {STATE_BOUND:g} (rad, "
        "rad/s); failed: the run ended with a discard or an error.",
        "",
        "## Findings",
        "",
        *[f"- {f}" for f in findings(lhs, numbers, entries, size["sobol_base"])],
        "",
        "## The nominal point (no mismatch, no disturbance, Ts = 0): the main job's metrics",
        "",
        nominal_markdown(lhs),
        "## Key numbers (Monte Carlo samples; nominal point excluded)",
        "",
        key_numbers_markdown(numbers),
        "## Sobol' indices (first order S1 / total ST)",
        "",
        sobol_markdown(entries) if entries else "(no Sobol' runs in this study)\n",
        "## Figures",
        "",
        *[f"![success Ts = {_ms(ts)}]({name})" for name, ts in figures.items()],
        "",
        "![settling](robustness_settling.png)",
        "",
        "![sobol](robustness_sobol.png)" if entries else "",
        "",
        "## Throughput of the runs (from each run's wall time inside its worker)",
        "",
        markdown_table(["case", "runs", "mean wall time per run [s]", "runs/s per core"],
                       [[case, str(s["runs"]), f"{s['mean_wall_s']:.4f}", f"{s['runs_per_s_per_core']:.1f}"]
                        for case, s in speed.items()]),
    ]
    path = directory / "robustness.md"
    path.write_text("\n".join(lines))
    print(f"wrote {path} and its figures")
    print("\n".join(f"- {f}" for f in findings(lhs, numbers, entries, size["sobol_base"])))
    return path
