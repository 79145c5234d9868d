"""PNG figures of the closed-loop runs, in the layout of the paper's
Figures 2 (regulation) and 3 (tracking), and of the sample-period sweep."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from study.metrics import BAND, CHATTER_THRESHOLD, settling_time  # noqa: E402
from study.sweep import line_name, lines  # noqa: E402

STYLES = {
    "smc": {"color": "tab:red", "linestyle": "-", "linewidth": 1.6},
    "synergetic_paper": {"color": "tab:blue", "linestyle": "-", "linewidth": 1.6},
    "synergetic_exact": {"color": "tab:green", "linestyle": "--", "linewidth": 1.6},
}


def _band(axis, label: str | None = None) -> None:
    axis.axhspan(-BAND, BAND, color="0.85", label=label)


def _time_plot_grid(rows: int, height: float):
    """A figure with one time plot per row in a wide left column (shared
    time axis) and a narrow right column for zooms and the legend."""
    fig = plt.figure(figsize=(12, height), constrained_layout=True)
    grid = fig.add_gridspec(rows, 2, width_ratios=[3, 1])
    main = [fig.add_subplot(grid[0, 0])]
    main += [fig.add_subplot(grid[row, 0], sharex=main[0]) for row in range(1, rows)]
    side = [fig.add_subplot(grid[row, 1]) for row in range(rows)]
    for axis in main + side:
        axis.grid(alpha=0.3)
    for axis in main[:-1]:
        axis.tick_params(labelbottom=False)
    main[-1].set_xlabel("time t [s]")
    return fig, main, side


def _plot(axis, runs: dict, labels: dict, quantity, until: float | None = None, time_unit: float = 1.0) -> None:
    """Plots `quantity(series)` against time for every run, up to `until`."""
    for key, series in runs.items():
        shown = slice(None) if until is None else series["time"] <= until
        axis.plot(time_unit * series["time"][shown], quantity(series)[shown], label=labels[key], **STYLES[key])


def _legend_panel(axis, source_axis) -> None:
    axis.axis("off")
    axis.legend(*source_axis.get_legend_handles_labels(), loc="center", fontsize=10)


def _torque_zoom(axis, runs: dict, labels: dict, until: float) -> None:
    """The first milliseconds, where the saturated reaching phase lasts."""
    _plot(axis, runs, labels, lambda s: s["tau"], until=until, time_unit=1e3)
    axis.set(xlabel="time t [ms]", ylabel="torque tau [N.m]", title=f"(zoom) torque, first {1e3 * until:.0f} ms")


def regulation_figure(runs: dict, labels: dict, path: Path) -> None:
    fig, (q1_axis, q2_axis, tau_axis), (legend_axis, band_axis, tau_zoom) = _time_plot_grid(3, 10)
    _band(q1_axis, f"band abs(q1) < {BAND} rad")
    _plot(q1_axis, runs, labels, lambda s: s["q1"])
    q1_axis.set(ylabel="link angle q1 [rad]", title="(a) response of link q1")
    _plot(q2_axis, runs, labels, lambda s: s["q2"])
    q2_axis.set(ylabel="motor angle q2 [rad]", title="(b) response of motor q2")
    _plot(tau_axis, runs, labels, lambda s: s["tau"])
    tau_axis.set(ylabel="torque tau [N.m]", title="(c) motor torque (limit 10 N.m)")
    _legend_panel(legend_axis, q1_axis)

    _band(band_axis)
    _plot(band_axis, runs, labels, lambda s: s["q1"], until=3.0)
    for key, series in runs.items():
        settled_at = settling_time(series["time"], series["q1"])
        if settled_at is not None:
            band_axis.axvline(settled_at, color=STYLES[key]["color"], linestyle=":")
    band_axis.set(xlim=(1.0, 3.0), ylim=(-0.01, 0.06), xlabel="time t [s]", ylabel="q1 [rad]",
                  title="(zoom) q1 entering the band;\ndotted: settling times")
    _torque_zoom(tau_zoom, runs, labels, until=0.1)
    fig.suptitle("Case 1: regulation from x0 = [0.3, 0.5, 0.3, 0.5] to the origin "
                 "(for a constant reference both synergetic variants are the same law)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def tracking_figure(runs: dict, labels: dict, path: Path) -> None:
    fig, main, side = _time_plot_grid(4, 13)
    q1_axis, error_axis, q2_axis, tau_axis = main
    legend_axis, error_zoom, unused, tau_zoom = side
    reference = next(iter(runs.values()))
    q1_axis.plot(reference["time"], reference["xd"], color="black", linestyle=":", linewidth=2,
                 label="reference xd = sin(0.5 t)")
    _plot(q1_axis, runs, labels, lambda s: s["q1"])
    q1_axis.set(ylabel="link angle q1 [rad]", title="(a) response of link q1")
    _band(error_axis, f"band abs(e) < {BAND} rad")
    _plot(error_axis, runs, labels, lambda s: s["q1"] - s["xd"])
    error_axis.set(ylabel="error e = q1 - xd [rad]", title="(b) tracking error of link q1")
    _plot(q2_axis, runs, labels, lambda s: s["q2"])
    q2_axis.set(ylabel="motor angle q2 [rad]", title="(c) response of motor q2")
    _plot(tau_axis, runs, labels, lambda s: s["tau"])
    tau_axis.set(ylabel="torque tau [N.m]", title="(d) motor torque (limit 10 N.m)")

    legend_axis.axis("off")
    handles, names = q1_axis.get_legend_handles_labels()
    band_handles, band_names = error_axis.get_legend_handles_labels()
    legend_axis.legend(handles + band_handles[:1], names + band_names[:1], loc="center", fontsize=10)
    _band(error_zoom)
    _plot(error_zoom, runs, labels, lambda s: s["q1"] - s["xd"])
    error_zoom.set(xlim=(10.0, 20.0), ylim=(-0.025, 0.025), xlabel="time t [s]", ylabel="e [rad]",
                   title="(zoom) last 10 s: the paper\nmanifold's 0.016 rad lag")
    unused.axis("off")
    _torque_zoom(tau_zoom, runs, labels, until=0.2)
    fig.suptitle("Case 2: q1 tracking xd = sin(0.5 t) from rest")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def sweep_figure(entries: list[dict], gamma: float, stop_time: float, path: Path) -> None:
    fig, (rate_axis, plane_axis, settling_axis) = plt.subplots(1, 3, figsize=(17, 6.5), constrained_layout=True)
    sweep_lines = lines(entries)
    smc_colours = iter(plt.cm.viridis(np.linspace(0.0, 0.85, len(sweep_lines) - 1)))
    # Chattering SMC lines coincide (see the 20 N.m / Ts line): shrinking
    # markers keep the earlier ones visible underneath.
    marker_sizes = iter(np.linspace(11, 5, len(sweep_lines) - 1))
    for (controller, phi), line in sweep_lines.items():
        style = ({"color": "black", "marker": "s", "linestyle": "--", "markersize": 7} if phi is None
                 else {"color": next(smc_colours), "marker": "o", "markersize": next(marker_sizes)})
        ts_ms = [1e3 * e["Ts_s"] for e in line]
        rate_axis.plot(ts_ms, [e["chatter_rate_Nm_per_s"] for e in line], label=line_name(controller, phi), **style)
        settled = [(t, e["settling_time_s"]) for t, e in zip(ts_ms, line) if e["settling_time_s"] is not None]
        settling_axis.plot(*zip(*settled), **style)
        never = [t for t, e in zip(ts_ms, line) if e["settling_time_s"] is None]
        settling_axis.plot(never, [stop_time] * len(never), linestyle="none", marker="X", markersize=12,
                           color=style["color"])
    ts_range = np.geomspace(0.8e-3, 60e-3, 50)
    rate_axis.plot(1e3 * ts_range, 20.0 / ts_range, color="0.6", linewidth=4, alpha=0.4, zorder=0,
                   label="+-10 N.m switching every Ts: 20 N.m / Ts")
    rate_axis.axhline(CHATTER_THRESHOLD, color="0.4", linestyle=":", label="chatter threshold")
    rate_axis.set(xscale="log", yscale="log", xlabel="controller sample period Ts [ms]",
                  ylabel="chatter rate: sum abs(d tau) / s over 5-10 s [N.m/s]",
                  title="(a) chatter indicator vs Ts")

    smc = [e for e in entries if e["Phi"] is not None]
    for chattering, marker, colour, label in ((False, "o", "tab:green", "measured clean"),
                                              (True, "X", "tab:red", "measured chattering")):
        group = [e for e in smc if e["chattering"] == chattering]
        plane_axis.scatter([1e3 * e["Ts_s"] for e in group], [e["Phi"] for e in group], marker=marker, s=90,
                           color=colour, label=label, zorder=3)
    smc_ts = np.geomspace(0.8e-3, 12e-3, 50)
    plane_axis.plot(1e3 * smc_ts, gamma * smc_ts / 2, color="black", label="Phi = Gamma Ts / 2")
    plane_axis.fill_between(1e3 * smc_ts, 0.05, gamma * smc_ts / 2, color="tab:red", alpha=0.1,
                            label="predicted to chatter")
    plane_axis.set(xscale="log", yscale="log", ylim=(0.05, 100), xlabel="controller sample period Ts [ms]",
                   ylabel="SMC boundary-layer width Phi",
                   title=f"(b) SMC: chatter-free iff Phi > Gamma Ts / 2 (Gamma = {gamma:g})")
    plane_axis.legend(fontsize=9, loc="upper left", ncol=2)

    settling_axis.axhline(stop_time, color="0.6", linestyle=":")
    settling_axis.text(1.0, stop_time, "X = never settles (run end)", va="bottom", fontsize=9)
    settling_axis.set(xscale="log", ylim=(0, stop_time + 1), xlabel="controller sample period Ts [ms]",
                      ylabel="settling time of q1 into 0.015 rad [s]", title="(c) settling time vs Ts")
    for axis in (rate_axis, plane_axis, settling_axis):
        axis.grid(alpha=0.3, which="both")
    fig.legend(*rate_axis.get_legend_handles_labels(), loc="outside lower center", ncol=4, fontsize=10)
    fig.suptitle("Regulation case: controller sampled every Ts and held (communication step 1 ms)")
    fig.savefig(path, dpi=110)
    plt.close(fig)
