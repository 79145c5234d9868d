"""Metrics of one closed-loop run, computed from its sampled time series.

Every function takes plain arrays sampled at the communication points
(`time` strictly increasing, the other arrays of the same length), so the
numbers can be recomputed from the CSV files in `results/` alone. Torque is
piecewise constant: the value at sample n is held until sample n + 1.
"""
from __future__ import annotations

import numpy as np

BAND = 0.015
"""Half-width of the error band the paper uses for settling [rad]."""

CHATTER_THRESHOLD = 1.0
"""`chatter_rate` above which a run is called chattering [N.m/s]. Runs
here are either below 1e-4 N.m/s (smooth) or above 100 N.m/s (chattering),
so any threshold between those gives the same verdicts."""


def settling_time(time, signal, band: float = BAND, hold: float | None = None) -> float | None:
    """The time from which |signal| < band until the end of the run.

    It is the time of the last sample with |signal| >= band (time[0] if
    there is none). A run can only show that the signal stays in the band
    if it stays there for a while: if the last sample outside the band is
    later than time[-1] - hold, the result is None ("never"). `hold`
    defaults to half of the run's duration.
    """
    time, signal = np.asarray(time), np.asarray(signal)
    if hold is None:
        hold = (time[-1] - time[0]) / 2
    outside = np.nonzero(np.abs(signal) >= band)[0]
    if outside.size == 0:
        return float(time[0])
    last_outside = float(time[outside[-1]])
    return None if last_outside > time[-1] - hold else last_outside


def overshoot(signal) -> float:
    """Largest excursion of a regulated signal past 0 on the side opposite
    to its initial value signal[0]: max(0, max(-sign(signal[0]) * signal)).
    0 when the signal never crosses 0."""
    signal = np.asarray(signal)
    return float(max(0.0, np.max(-np.sign(signal[0]) * signal)))


def initial_rise(signal) -> float:
    """How far a regulated signal first moves away from 0 beyond its
    initial value: max(0, max(sign(signal[0]) * (signal - signal[0]))).
    Non-zero when the initial velocity points away from the target (the
    paper's "overshoot at the beginning")."""
    signal = np.asarray(signal)
    return float(max(0.0, np.max(np.sign(signal[0]) * (signal - signal[0]))))


def peak_abs(signal) -> float:
    """max |signal|."""
    return float(np.max(np.abs(signal)))


def total_variation(signal) -> float:
    """sum over n of |signal[n+1] - signal[n]|: for a torque held between
    samples, the total distance its value travels."""
    return float(np.sum(np.abs(np.diff(signal))))


def largest_error_after(time, error, start: float | None, window: float = 10.0) -> float:
    """max |error| over time >= start; if start is None (the error never
    settled), over the last `window` seconds of the run instead."""
    time, error = np.asarray(time), np.asarray(error)
    if start is None:
        start = time[-1] - window
    return float(np.max(np.abs(error[time >= start])))


def saturated_time(time, tau_cmd, tau_max: float) -> float:
    """Total time during which the commanded torque exceeds the limit,
    |tau_cmd| > tau_max, counting each sample for the step it is held."""
    time, tau_cmd = np.asarray(time), np.asarray(tau_cmd)
    held_for = np.diff(time)
    return float(np.sum(held_for[np.abs(tau_cmd[:-1]) > tau_max]))


def _last_half(time, signal):
    time, signal = np.asarray(time), np.asarray(signal)
    in_last_half = time >= (time[0] + time[-1]) / 2
    return time[in_last_half], signal[in_last_half]


def chatter_rate(time, tau) -> float:
    """Chatter indicator: the torque's total variation per second over the
    last half of the run, sum |tau[n+1] - tau[n]| / duration [N.m/s].
    A converged smooth law gives ~0; a torque switching between +-10 N.m
    every sample period Ts gives 20 N.m / Ts."""
    time, tau = _last_half(time, tau)
    return total_variation(tau) / float(time[-1] - time[0])


def chatter_amplitude(time, tau) -> float:
    """Peak-to-peak torque over the last half of the run, max - min [N.m]."""
    _, tau = _last_half(time, tau)
    return float(np.max(tau) - np.min(tau))


def is_chattering(time, tau, threshold: float = CHATTER_THRESHOLD) -> bool:
    """Whether `chatter_rate` exceeds `threshold`."""
    return chatter_rate(time, tau) > threshold


def regulation_metrics(series: dict, tau_max: float) -> dict:
    """The metrics of a regulation run (reference 0), from its series
    `time`, `q1`, `tau`, `tau_cmd`: settling of q1 into the band, overshoot
    past 0 (also in % of |q1(0)|), initial rise, initial and peak torque,
    torque total variation and time at the torque limit."""
    time, q1, tau = series["time"], series["q1"], series["tau"]
    excursion = overshoot(q1)
    return {
        "settling_time_s": settling_time(time, q1),
        "overshoot_rad": excursion,
        "overshoot_percent": 100.0 * excursion / abs(q1[0]),
        "initial_rise_rad": initial_rise(q1),
        "initial_torque_Nm": float(tau[0]),
        "peak_abs_tau_Nm": peak_abs(tau),
        "torque_total_variation_Nm": total_variation(tau),
        "saturated_time_s": saturated_time(time, series["tau_cmd"], tau_max),
    }


def tracking_metrics(series: dict, tau_max: float, window: float = 10.0) -> dict:
    """The metrics of a tracking run, from its series `time`, `q1`, `xd`,
    `tau`, `tau_cmd`, with the error e = q1 - xd: the time from which e
    stays in the band (None = never, see `settling_time`), the largest |e|
    after it (over the last `window` s if never), the peak |e| of the whole
    run, the steady error (max |e| over the last `window` s), and the same
    torque metrics as `regulation_metrics`."""
    time, tau = series["time"], series["tau"]
    error = series["q1"] - series["xd"]
    band_time = settling_time(time, error)
    return {
        "band_time_s": band_time,
        "largest_error_after_band_rad": largest_error_after(time, error, band_time, window),
        "peak_abs_error_rad": peak_abs(error),
        "steady_error_rad": largest_error_after(time, error, None, window),
        "initial_torque_Nm": float(tau[0]),
        "peak_abs_tau_Nm": peak_abs(tau),
        "torque_total_variation_Nm": total_variation(tau),
        "saturated_time_s": saturated_time(time, series["tau_cmd"], tau_max),
    }
