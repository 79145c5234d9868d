"""The figures the paper reports in section 4.2, side by side with ours,
with the reason for each difference. "The proposed control law" of the
paper is the synergetic controller on the paper's manifold."""
from __future__ import annotations

import math

from study.output import markdown_table, number

PAPER_TITLE = ("\"Synthesis of sliding mode control for flexible-joint manipulators based on serial invariant "
               "manifolds\" (2022)")

PAPER_QUOTES = {
    "regulation": "The setting time of q1 to the error value 0.015 (rad) is 1.86 s and for the sliding "
                  "controller normally is 1.92 s.",
    "tracking": "the time response to follow the desired trajectory for the proposed control law takes only "
                "2.2 s while SMC takes up to 4.15 s. Besides, the large tracking error of the proposed control "
                "law is 0.019 (rad) and SMC is 0.14 (rad).",
}

PAPER_FIGURES = {
    "regulation_settling_time_s": {"synergetic": 1.86, "smc": 1.92},
    "tracking_time_to_follow_s": {"synergetic": 2.2, "smc": 4.15},
    "tracking_large_error_rad": {"synergetic": 0.019, "smc": 0.14},
}


def paper_manifold_lag(omega: float, gain: float) -> float:
    """Steady error amplitude of the paper's manifold for xd = sin(omega t):
    e1' = K e1 - xd' gives |E / Xd| = omega / sqrt(omega^2 + K^2)."""
    return omega / math.hypot(omega, gain)


def comparison_rows(metrics: dict, smc_settling_over_phi: tuple[float, float], lag: float) -> list[list[str]]:
    """Rows (quantity, controller, paper, ours, why) for every figure the
    paper reports. `smc_settling_over_phi` is the (min, max) regulation
    settling time of the SMC over the swept Phi at Ts = 1 ms."""
    reg, trk = metrics["regulation"], metrics["tracking"]
    paper = PAPER_FIGURES
    syn_reg, smc_reg = reg["synergetic_paper"], reg["smc"]
    syn_trk, exact_trk, smc_trk = trk["synergetic_paper"], trk["synergetic_exact"], trk["smc"]
    phi_spread = smc_settling_over_phi[1] - smc_settling_over_phi[0]
    return [
        ["Regulation: settling time of q1 into 0.015 rad", "Synergetic, paper manifold",
         f"{paper['regulation_settling_time_s']['synergetic']} s", f"{number(syn_reg['settling_time_s'])} s",
         "Our corrected law makes the loop exactly linear with poles -31, -3.33, -5, -5 (docs/DERIVATION.md §3.4) and "
         f"stays inside the torque limit here (peak {syn_reg['peak_abs_tau_Nm']:.2f} N.m), so this is the "
         "response the paper's own gains design; the paper's value does not follow from its stated design, and "
         "its printed law differs from it (s1 = x4 - dphi1/dt and the phi1 coefficient K T3/(k T3), "
         "docs/DERIVATION.md §6 items 3, 7), with no solver or sample period given to reproduce it."],
        ["Regulation: settling time of q1 into 0.015 rad", "SMC",
         f"{paper['regulation_settling_time_s']['smc']} s", f"{number(smc_reg['settling_time_s'])} s",
         "On sigma = 0 our corrected SMC gives (s + 3)^3 e1 = 0, which sets this time from this initial state: "
         f"the torque limit only cuts the first {1e3 * smc_reg['saturated_time_s']:.0f} ms of the reaching "
         f"phase and the boundary layer hardly matters (Phi = 1 to 10 moves it by {phi_spread:.3f} s at "
         "Ts = 1 ms, ts_sweep.md), so no boundary layer gives 1.92 s; the paper's printed SMC (40) differs from "
         "ours (opposite f2 sign, u on both sides, no factor J: docs/DERIVATION.md §6 items 2, 11)."],
        ["Tracking: time to reach and stay in the 0.015 rad band", "Synergetic, paper manifold",
         f"{paper['tracking_time_to_follow_s']['synergetic']} s", number(syn_trk["band_time_s"]),
         f"On the paper's manifold e1' = K e1 - xd', a steady lag of amplitude {lag:.4f} rad (measured "
         f"{syn_trk['steady_error_rad']:.4f} rad over the last 10 s), wider than the band, so the error never "
         "stays in it; the paper's 2.2 s must use another criterion, since its own error figure for this law "
         "(0.019 rad) lies outside the band too."],
        ["Tracking: time to reach and stay in the 0.015 rad band", "Synergetic, exact tracking",
         f"(not in the paper; {paper['tracking_time_to_follow_s']['synergetic']} s for its law)",
         f"{number(exact_trk['band_time_s'])} s",
         "Our variant B (docs/DERIVATION.md §3.5) removes the lag, so the error decays with the designed poles to "
         f"{exact_trk['steady_error_rad']:.1e} rad; the paper has no such law."],
        ["Tracking: time to reach and stay in the 0.015 rad band", "SMC",
         f"{paper['tracking_time_to_follow_s']['smc']} s", f"{number(smc_trk['band_time_s'])} s",
         "Our corrected SMC feeds xd'''' forward and gives (s + 3)^3 error dynamics on sigma = 0 after a "
         f"{1e3 * smc_trk['saturated_time_s']:.0f} ms saturated reaching phase; the paper's printed SMC uses "
         "wrong derivative orders of xd in e4 and (40) and the wrong f2 sign (docs/DERIVATION.md §6 items 2, 9, "
         "11), so the paper's 4.15 s is not for the law we simulate."],
        ["Tracking: \"large tracking error\" (undefined in the paper)", "Synergetic, paper manifold",
         f"{paper['tracking_large_error_rad']['synergetic']} rad",
         f"{syn_trk['largest_error_after_band_rad']:.4f} rad over the last 10 s (band never reached); "
         f"peak {syn_trk['peak_abs_error_rad']:.3f} rad",
         f"The paper's figure is {_percent_above(paper['tracking_large_error_rad']['synergetic'], syn_trk['steady_error_rad'])} "
         f"above our steady lag and far below our transient peak ({syn_trk['peak_abs_error_rad']:.3f} rad, "
         "set by starting at rest while xd moves at 0.5 rad/s), so it is most likely the paper's steady "
         "error, from a printed law that also omits the d(phi)/dt terms of a moving reference "
         "(docs/DERIVATION.md §6 item 4)."],
        ["Tracking: \"large tracking error\" (undefined in the paper)", "SMC",
         f"{paper['tracking_large_error_rad']['smc']} rad",
         f"{smc_trk['largest_error_after_band_rad']:.4f} rad after the band time; "
         f"peak {smc_trk['peak_abs_error_rad']:.3f} rad",
         f"The paper's figure matches our transient peak from rest ({smc_trk['peak_abs_error_rad']:.3f} rad), "
         "not the error after settling, which is below the band by definition and "
         f"{smc_trk['steady_error_rad']:.1e} rad in steady state; a 0.14 rad peak also suggests the paper "
         "started this case at rest, as we do, since from the x0 its text gives the initial error is 0.3 rad."],
    ]


def _percent_above(value: float, reference: float) -> str:
    return f"{100 * (value / reference - 1):.0f}%"


def qualitative_claims(metrics: dict) -> list[list[str]]:
    """Rows (claim, measured, verdict) for the paper's qualitative claims."""
    reg, trk = metrics["regulation"], metrics["tracking"]
    syn, smc = reg["synergetic_paper"], reg["smc"]
    largest_overshoot = max(m["overshoot_rad"] for m in reg.values())
    opposite_start = syn["initial_torque_Nm"] * smc["initial_torque_Nm"] < 0
    opposite_start_tracking = trk["synergetic_paper"]["initial_torque_Nm"] * trk["smc"]["initial_torque_Nm"] < 0
    return [
        ["Regulation: \"bring the system's state to the origin of coordinates without overshooting\"",
         f"largest overshoot past 0: {largest_overshoot:.1e} rad", _verdict(largest_overshoot < 1e-6)],
        ["Regulation: \"the initial moment of the proposed control law has the opposite direction to the "
         "moment that generates the normal SMC law\"",
         f"tau(0) = {syn['initial_torque_Nm']:.2f} N.m (synergetic) vs {smc['initial_torque_Nm']:.2f} N.m (SMC)",
         _verdict(opposite_start)],
        ["Regulation: \"the overshoot at the beginning of q1 ... of the proposed control law is smaller\"",
         f"initial rise of q1 beyond q1(0): {syn['initial_rise_rad']:.4f} rad vs {smc['initial_rise_rad']:.4f} rad",
         _verdict(syn["initial_rise_rad"] < smc["initial_rise_rad"])],
        ["Regulation: \"the moment generated by the proposed control law has no switching phenomenon and the "
         "torque is smoother\"",
         f"torque total variation {syn['torque_total_variation_Nm']:.2f} vs {smc['torque_total_variation_Nm']:.2f} "
         f"N.m; SMC at the limit for the first {1e3 * smc['saturated_time_s']:.0f} ms (the paper: \"switching "
         "phenomenon occurs at time 0.01s\")",
         _verdict(syn["torque_total_variation_Nm"] < smc["torque_total_variation_Nm"])],
        ["Tracking: \"at the beginning time, the moment direction of the proposed control law is opposite to "
         "that of the SMC\"",
         f"tau(0) = {trk['synergetic_paper']['initial_torque_Nm']:.2f} vs {trk['smc']['initial_torque_Nm']:.2f} "
         "N.m from rest (both saturated; the paper's text starts this case at x0 = [0.3, 0.5, 0.3, 0.5])",
         _verdict(opposite_start_tracking) + " from rest"],
    ]


def _verdict(holds: bool) -> str:
    return "holds" if holds else "does not hold"


def comparison_markdown(metrics: dict, smc_settling_over_phi: tuple[float, float], lag: float) -> str:
    return "\n".join([
        "## Compared with the paper (section 4.2)",
        "",
        f"The paper: {PAPER_TITLE}. Our laws are the corrected ones derived in docs/DERIVATION.md (in the "
        "repository), whose §6 lists each difference from the paper's printed equations.",
        "",
        f"> Case 1: \"{PAPER_QUOTES['regulation']}\"",
        ">",
        f"> Case 2: \"{PAPER_QUOTES['tracking']}\"",
        "",
        "\"The proposed control law\" is the synergetic controller on the paper's manifold. The paper defines "
        "neither \"time response to follow\" nor \"large tracking error\"; we compare them with the time to "
        "reach and stay in the 0.015 rad band and with both the error after that time and the peak error.",
        "",
        markdown_table(["Quantity", "Controller", "Paper", "Measured", "Why they differ"],
                       comparison_rows(metrics, smc_settling_over_phi, lag)),
        "## The paper's qualitative claims, checked",
        "",
        markdown_table(["Claim", "Measured", "Verdict"], qualitative_claims(metrics)),
    ])
