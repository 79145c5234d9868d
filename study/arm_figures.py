"""Pictures of the MuJoCo runs (study/arm.py): time plots with matplotlib,
and images of the arm from MuJoCo's offscreen renderer (headless: MUJOCO_GL
= egl or osmesa, Mesa's software rasterizer, no display, no GPU)."""
from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # headless, unless the user chose (osmesa); before mujoco is imported

import matplotlib  # noqa: E402

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402

from study.figures import STYLES  # noqa: E402
from study.metrics import BAND  # noqa: E402

WIDTH, HEIGHT = 480, 360


def single_link_figure(series_of: dict, path: Path) -> None:
    """q1 on the MuJoCo link and in the FMU loop, and their difference, for
    every case and controller."""
    cases = sorted({case for case, _ in series_of})
    fig, axes = plt.subplots(2, len(cases), figsize=(12, 7), constrained_layout=True, squeeze=False)
    for column, case in enumerate(cases):
        top, bottom = axes[0, column], axes[1, column]
        for (case_name, key), (mj, fmu) in series_of.items():
            if case_name != case:
                continue
            style = STYLES[key]
            top.plot(fmu["time"], fmu["q1"], color=style["color"], linewidth=2.5, alpha=0.35)
            top.plot(mj["time"], mj["q1"], color=style["color"], linestyle=style["linestyle"], linewidth=1,
                     label=f"{key}: MuJoCo (thin) / FMU (wide)")
            bottom.plot(mj["time"], mj["q1"] - fmu["q1"], color=style["color"], linestyle=style["linestyle"],
                        label=key)
        top.set(title=f"{case}: link angle q1", ylabel="q1 [rad]")
        bottom.set(title="q1 MuJoCo - q1 FMU", xlabel="time t [s]", ylabel="difference [rad]")
        for axis in (top, bottom):
            axis.grid(alpha=0.3)
            axis.legend(fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def arm_figure(runs: dict, labels: dict, path: Path) -> None:
    """Per joint: angle and reference, error, torque, for every controller."""
    fig, axes = plt.subplots(3, 2, figsize=(13, 10), sharex=True, constrained_layout=True)
    for key, joints in runs.items():
        style = STYLES[key]
        for column, series in enumerate(joints):
            t = series["time"]
            axes[0, column].plot(t, series["q1"], label=labels[key], **style)
            axes[1, column].plot(t, series["q1"] - series["xd"], label=labels[key], **style)
            axes[2, column].plot(t, series["tau"], label=labels[key], **style)
    for column in range(2):
        joint = column + 1
        axes[0, column].plot(runs[next(iter(runs))][column]["time"], runs[next(iter(runs))][column]["xd"],
                             color="black", linestyle=":", label="reference xd")
        axes[0, column].set(title=f"joint {joint}: link angle", ylabel=f"q{joint} link [rad]")
        axes[1, column].axhspan(-BAND, BAND, color="0.85")
        axes[1, column].set(title=f"joint {joint}: error q - xd (band {BAND} rad)", ylabel="error [rad]")
        axes[2, column].set(title=f"joint {joint}: motor torque", ylabel="tau [N.m]", xlabel="time t [s]")
        for row in range(3):
            axes[row, column].grid(alpha=0.3)
        axes[0, column].legend(fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def sweep_figure(entries: list[dict], path: Path) -> None:
    """Joint 1's and joint 2's final error and peak torque against payload."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
    for limit, linestyle in (("FMU default", "-"), ("lifted", "--")):
        for key in sorted({e["controller"] for e in entries}):
            chosen = [e for e in entries if e["controller"] == key and e["tau_max_label"] == limit and e["joints"]]
            payload = [e["payload_kg"] for e in chosen]
            for joint, marker in ((0, "o"), (1, "s")):
                label = f"{key}, joint {joint + 1}, tau_max {limit}"
                axes[0].semilogy(payload, [max(e["joints"][joint]["final_abs_error_rad"], 1e-9) for e in chosen],
                                 marker=marker, linestyle=linestyle, color=STYLES[key]["color"], label=label)
                axes[1].semilogy(payload, [e["joints"][joint]["peak_abs_tau_Nm"] for e in chosen], marker=marker,
                             linestyle=linestyle, color=STYLES[key]["color"], label=label)
    axes[0].axhline(BAND, color="black", linestyle=":", label=f"band {BAND} rad")
    axes[0].set(xlabel="payload [kg]", ylabel="final abs(q - xd) [rad]", title="error at the end of the run")
    axes[1].set(xlabel="payload [kg]", ylabel="peak abs(tau) [N.m]", title="peak motor torque")
    for axis in axes:
        axis.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def render_frames(model: mujoco.MjModel, qpos: np.ndarray, camera: str = "side", width: int = WIDTH,
                  height: int = HEIGHT) -> list[np.ndarray]:
    """RGB images (height x width x 3, uint8) of the model at each row of
    qpos, from MuJoCo's offscreen renderer."""
    data = mujoco.MjData(model)
    frames = []
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        for row in qpos:
            data.qpos[:] = row
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=camera)
            frames.append(renderer.render().copy())
    return frames


def _rows_at(result, times) -> np.ndarray:
    time = result.series["time"]
    return result.qpos[[int(np.argmin(np.abs(time - t))) for t in times]]


def render_snapshots(model, result, times, path: Path) -> None:
    """One image of the arm at each of `times`, side by side, labelled."""
    frames = render_frames(model, _rows_at(result, times))
    fig, axes = plt.subplots(1, len(frames), figsize=(3.2 * len(frames), 2.8), constrained_layout=True)
    for axis, frame, t in zip(axes, frames, times):
        axis.imshow(frame)
        axis.set_title(f"t = {t:g} s")
        axis.axis("off")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def render_animation(model, result, path: Path, fps: int = 25, width: int = 320, height: int = 240) -> None:
    """A GIF of the whole run at `fps` frames per second (Pillow)."""
    time = result.series["time"]
    times = np.arange(time[0], time[-1] + 1e-9, 1.0 / fps)
    frames = render_frames(model, _rows_at(result, times), width=width, height=height)
    images = [Image.fromarray(frame) for frame in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
