"""Sweep of the controllers' sample period Ts on the regulation case, with
the SMC's boundary-layer width Phi as a second axis.

docs/DERIVATION.md §5: inside the layer the sampled SMC obeys
sigma[n+1] ~ (1 - Gamma Ts / Phi) sigma[n], so it is chatter-free only if
Gamma Ts / Phi < 2, i.e. Phi > Gamma Ts / 2.
"""
from __future__ import annotations

from study.cases import CASES, COMMUNICATION_STEP, CONTROLLERS, scenario
from study.native_master import run_series
from study.metrics import (CHATTER_THRESHOLD, chatter_amplitude, chatter_rate, is_chattering, peak_abs,
                           settling_time, total_variation)
from study.output import markdown_table, number

SAMPLE_PERIODS = (1e-3, 2e-3, 5e-3, 10e-3)  # [s]
BOUNDARY_LAYERS = (0.1, 1.0, 5.2, 10.0)  # [rad/s3]
# The synergetic law is still clean at 10 ms; these find where it degrades.
SYNERGETIC_EXTRA_PERIODS = (20e-3, 30e-3, 50e-3)  # [s]
# A run is degraded if it chatters, never settles, or settles this much
# later than the same controller at the shortest sample period.
SETTLING_SLOWDOWN = 1.05

CHATTER_DEFINITION = (
    "chatter rate = total variation of the applied torque per second over the last half "
    "of the run (5-10 s), sum |tau[n+1] - tau[n]| / 5 s [N.m/s], at the 1 ms communication "
    f"points; a run chatters if it exceeds {CHATTER_THRESHOLD:g} N.m/s. "
    "Peak-to-peak = max tau - min tau over the same half."
)


def run_sweep(gamma: float) -> list[dict]:
    """One entry per run: the synergetic law (paper manifold) at every
    sample period, then the SMC at every (Phi, Ts) of the grid."""
    case = CASES["regulation"]
    entries = []
    for ts in SAMPLE_PERIODS + SYNERGETIC_EXTRA_PERIODS:
        series = run_series(scenario(case, CONTROLLERS["synergetic_paper"], Ts=ts))
        entries.append(_entry("synergetic_paper", None, ts, series, gamma))
    for phi in BOUNDARY_LAYERS:
        for ts in SAMPLE_PERIODS:
            series = run_series(scenario(case, CONTROLLERS["smc"], Ts=ts, Phi=phi))
            entries.append(_entry("smc", phi, ts, series, gamma))
    return entries


def _entry(controller: str, phi: float | None, ts: float, series: dict, gamma: float) -> dict:
    time, tau = series["time"], series["tau"]
    entry = {
        "controller": controller,
        "Phi": phi,
        "Ts_s": ts,
        "settling_time_s": settling_time(time, series["q1"]),
        "peak_abs_tau_Nm": peak_abs(tau),
        "torque_total_variation_Nm": total_variation(tau),
        "chatter_rate_Nm_per_s": chatter_rate(time, tau),
        "chatter_peak_to_peak_Nm": chatter_amplitude(time, tau),
        "chattering": is_chattering(time, tau),
    }
    if phi is not None:
        ratio = gamma * ts / phi
        entry["gamma_Ts_over_Phi"] = ratio
        # Marginal at ratio = 2 (|1 - ratio| = 1: sigma does not decay).
        entry["predicted_chatter_free"] = ratio < 2.0 - 1e-9
    return entry


def lines(entries: list[dict]) -> dict[tuple, list[dict]]:
    """The entries grouped by (controller, Phi), each group by rising Ts."""
    grouped: dict[tuple, list[dict]] = {}
    for entry in entries:
        grouped.setdefault((entry["controller"], entry["Phi"]), []).append(entry)
    return {key: sorted(group, key=lambda e: e["Ts_s"]) for key, group in grouped.items()}


def _degradation(entry: dict, reference_settling: float | None) -> str | None:
    """Why `entry` is degraded compared with the same controller at the
    shortest Ts, or None if it is not."""
    if entry["chattering"]:
        return (f"chatters: {entry['chatter_rate_Nm_per_s']:.3g} N.m/s, "
                f"{entry['chatter_peak_to_peak_Nm']:.1f} N.m peak-to-peak")
    if entry["settling_time_s"] is None:
        return "q1 never settles in the band"
    if reference_settling is not None and entry["settling_time_s"] > SETTLING_SLOWDOWN * reference_settling:
        return f"settling slows to {entry['settling_time_s']:.3f} s"
    return None


def degradation_onsets(entries: list[dict]) -> list[dict]:
    """Per (controller, Phi): the shortest swept Ts at which the run is
    degraded (None if none is), the reason, and the longest clean Ts."""
    onsets = []
    for (controller, phi), line in lines(entries).items():
        reference_settling = line[0]["settling_time_s"]
        onset = next(((e, why) for e in line if (why := _degradation(e, reference_settling))), None)
        clean = [e for e in line if onset is None or e["Ts_s"] < onset[0]["Ts_s"]]
        onsets.append({
            "controller": controller,
            "Phi": phi,
            "degrades_from_Ts_s": onset[0]["Ts_s"] if onset else None,
            "reason": onset[1] if onset else None,
            "longest_clean_Ts_s": clean[-1]["Ts_s"] if clean else None,
            # How much rougher the torque already is at the longest clean Ts.
            "torque_total_variation_Nm": {"shortest_Ts": line[0]["torque_total_variation_Nm"],
                                          "longest_clean_Ts": clean[-1]["torque_total_variation_Nm"] if clean else None},
        })
    return onsets


def line_name(controller: str, phi: float | None) -> str:
    """How tables and legends name the sweep line (controller, Phi)."""
    return "Synergetic (paper manifold)" if phi is None else f"SMC, Phi = {phi:g}"


def _ms(seconds: float) -> str:
    return f"{1e3 * seconds:g}"


def sweep_markdown(entries: list[dict], gamma: float) -> str:
    rows = []
    for (controller, phi), line in lines(entries).items():
        for e in line:
            predicted = "-" if phi is None else ("yes" if e["predicted_chatter_free"] else "no")
            rows.append([
                line_name(controller, phi),
                _ms(e["Ts_s"]),
                "-" if phi is None else f"{e['gamma_Ts_over_Phi']:.3g}",
                predicted,
                "**yes**" if e["chattering"] else "no",
                f"{e['chatter_rate_Nm_per_s']:.3g}",
                f"{e['chatter_peak_to_peak_Nm']:.3g}",
                number(e["settling_time_s"]),
                f"{e['peak_abs_tau_Nm']:.2f}",
                f"{e['torque_total_variation_Nm']:.4g}",
            ])
    table = markdown_table(
        ["Controller", "Ts [ms]", "Gamma Ts / Phi", "Predicted chatter-free (Phi > Gamma Ts/2)",
         "Chatters (measured)", "Chatter rate [N.m/s]", "Peak-to-peak, last half [N.m]",
         "Settling [s]", "Peak abs(tau) [N.m]", "Torque total variation [N.m]"],
        rows,
    )
    smc = [e for e in entries if e["Phi"] is not None]
    agreeing = sum(e["predicted_chatter_free"] != e["chattering"] for e in smc)
    onset_lines = []
    for onset in degradation_onsets(entries):
        name = line_name(onset["controller"], onset["Phi"])
        if onset["longest_clean_Ts_s"] is None:
            onset_lines.append(f"- **{name}**: degraded already at Ts = {_ms(onset['degrades_from_Ts_s'])} ms "
                               f"({onset['reason']}).")
            continue
        variation = onset["torque_total_variation_Nm"]
        roughening = ("" if onset["longest_clean_Ts_s"] == SAMPLE_PERIODS[0] else
                      f"; torque total variation {variation['shortest_Ts']:.4g} N.m at 1 ms, "
                      f"{variation['longest_clean_Ts']:.4g} N.m at {_ms(onset['longest_clean_Ts_s'])} ms")
        if onset["degrades_from_Ts_s"] is None:
            onset_lines.append(f"- **{name}**: no degradation up to Ts = {_ms(onset['longest_clean_Ts_s'])} ms "
                               f"(the longest swept){roughening}.")
        else:
            onset_lines.append(f"- **{name}**: clean up to Ts = {_ms(onset['longest_clean_Ts_s'])} ms{roughening}; "
                               f"degraded from Ts = {_ms(onset['degrades_from_Ts_s'])} ms ({onset['reason']}).")
    return "\n".join([
        "# Controller sample-period sweep (regulation case)",
        "",
        f"Regulation case (x0 = [0.3, 0.5, 0.3, 0.5] to the origin, 10 s), communication step "
        f"{_ms(COMMUNICATION_STEP)} ms, torque limit 10 N.m. The controller FMU samples its inputs every Ts "
        "(fixed parameter `Ts`) and holds its torque in between. SMC: Gamma = "
        f"{gamma:g}, Phi = boundary-layer width. The synergetic law uses the paper's manifold (for a constant "
        "reference it is identical to exact tracking); it is also run at "
        f"{', '.join(_ms(t) for t in SYNERGETIC_EXTRA_PERIODS)} ms to find where it degrades.",
        "",
        f"- **Chatter indicator**: {CHATTER_DEFINITION}",
        "- **Settling**: last time |q1| >= 0.015 rad; \"never\" if q1 still leaves the band in the last 5 s.",
        f"- **Degraded**: chatters, never settles, or settles more than {100 * (SETTLING_SLOWDOWN - 1):.0f}% "
        "later than the same controller at Ts = 1 ms.",
        "",
        table,
        "## Where each controller starts to degrade (as measured)",
        "",
        *onset_lines,
        "",
        "## Check of docs/DERIVATION.md §5: chatter-free iff Phi > Gamma Ts / 2",
        "",
        f"The prediction matches the measured verdict in {agreeing} of {len(smc)} SMC runs.",
        *[f"At Phi = Gamma Ts / 2 exactly (Phi = {e['Phi']:g}, Ts = {_ms(e['Ts_s'])} ms) the sampled layer is "
          "marginal (sigma[n+1] = -sigma[n]); measured, the SMC "
          f"{'chatters' if e['chattering'] else 'does not chatter'} there."
          for e in smc if abs(e["gamma_Ts_over_Phi"] - 2.0) < 1e-9],
        "",
    ])
