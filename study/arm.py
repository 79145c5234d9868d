"""The larger-system job (scripts/arm): the controller FMUs on plants that
MuJoCo integrates, written to results/arm/:

- single_link.md/.json, single_link_<case>_<controller>.csv,
  single_link.png: the paper's two cases on the MuJoCo link against our own
  FMU closed loop (study.closed_loop.run), and what MuJoCo's integrator and
  timestep contribute;
- the same link rigid in MuJoCo, its rotor and spring the
  FlexibleJointDrive FMU, against our FMU closed loop and against
  study.drive_coupling's Python rigid link, at 1 ms and 0.1 ms (a table of
  metrics.md);
- arm_<controller>.csv, arm.png: the two-link arm's point-to-point task
  under decentralized control, each joint's rotor and spring the
  FlexibleJointDrive FMU (arm_<controller>_tendon.csv: MuJoCo tendons); arm_snapshots.png (MuJoCo's offscreen
  renderer at a few instants) and arm.gif (an animation of one run);
- payload_sweep.md/.json, payload_sweep.png: where decentralized control
  breaks as the payload grows;
- metrics.md, metrics.json: all the tables.

Run it as `python -m study.arm` from the repository root (or through
scripts/arm, which builds the FMUs first). `--quick` runs a smaller sweep.
`--short-steps` also runs the drive-driven link at 0.1 ms communication steps
(its table in docs/LARGER_SYSTEMS.md; about 15 minutes more on a loaded
2-core machine, so not by default).
"""
from __future__ import annotations

import os
import sys
import time
from dataclasses import replace

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; before mujoco is imported

import numpy as np  # noqa: E402

from study.arm_figures import arm_figure, render_animation, render_snapshots, single_link_figure, sweep_figure  # noqa: E402
from study.cases import CASES, CONTROLLERS, scenario  # noqa: E402
from study import drive_coupling  # noqa: E402
from study.closed_loop import Scenario, run, start_value  # noqa: E402
from study.metrics import BAND, saturated_time, settling_time  # noqa: E402
from study.mujoco_loops import ARM_MOVES, ARM_STOP_TIME, run_arm, run_single_link, target  # noqa: E402
from study.mujoco_models import INTEGRATOR, TIMESTEP, ArmParameters, equivalent_single_links, plant_parameters  # noqa: E402
from study.output import RESULTS, markdown_table, number, write_csv, write_json  # noqa: E402

OUT = RESULTS / "arm"
# The FlexibleJoint FMU's sub-step for the reference solution: 100 RK4 steps
# per 1 ms communication step, converged far below the differences measured.
FINE_MAX_STEP = 1e-5
# (integrator, timestep) of MuJoCo measured against that reference.
INTEGRATION_CHOICES = [("RK4", 1e-4), ("RK4", 1e-3), ("implicitfast", 1e-4), ("implicitfast", 1e-3),
                       ("Euler", 1e-4), ("Euler", 1e-3)]
ARM_CONTROLLERS = ("smc", "synergetic_exact", "synergetic_paper")
SWEEP_CONTROLLERS = ("smc", "synergetic_exact")
PAYLOADS = (0.0, 0.05, 0.1, 0.2, 0.5, 1.0)
QUICK_PAYLOADS = (0.0, 0.2)
LIFTED_TAU_MAX = 1000.0  # "no torque limit" in the sweep's second half


def case_settling(case_name: str, series: dict) -> float | None:
    """Regulation: q1's settling into the band; tracking: the time from which
    q1 - xd stays in it."""
    signal = series["q1"] if case_name == "regulation" else series["q1"] - series["xd"]
    return settling_time(series["time"], signal)


def single_link_comparison() -> dict:
    """Every case and controller on the MuJoCo link (committed integrator)
    against the FMU closed loop at its default and at a converged sub-step;
    then MuJoCo's integration choices on one run."""
    plant = plant_parameters()
    rows, series_of = [], {}
    for case_name, case in CASES.items():
        for key in CONTROLLERS:
            mj = run_single_link(plant, case, key)
            fmu = run(scenario(case, CONTROLLERS[key]))
            fine = run(_fine(scenario(case, CONTROLLERS[key])))
            write_csv(OUT / f"single_link_{case_name}_{key}.csv", mj)
            series_of[(case_name, key)] = (mj, fmu)
            rows.append({
                "case": case_name, "controller": key,
                "max_abs_dq1_vs_fmu_rad": float(np.max(np.abs(mj["q1"] - fmu["q1"]))),
                "max_abs_dq1_vs_converged_rad": float(np.max(np.abs(mj["q1"] - fine["q1"]))),
                "fmu_max_abs_dq1_vs_converged_rad": float(np.max(np.abs(fmu["q1"] - fine["q1"]))),
                "settling_mujoco_s": case_settling(case_name, mj),
                "settling_fmu_s": case_settling(case_name, fmu),
                "max_abs_dtau_vs_fmu_Nm": float(np.max(np.abs(mj["tau"] - fmu["tau"]))),
            })
    integration = []
    for case_name in ["regulation"]:
        case, key = CASES[case_name], "smc"
        fine = run(_fine(scenario(case, CONTROLLERS[key])))
        for integrator, timestep in INTEGRATION_CHOICES:
            started = time.perf_counter()
            mj = run_single_link(plant, case, key, timestep=timestep, integrator=integrator)
            integration.append({
                "case": case_name, "controller": key, "integrator": integrator, "timestep_s": timestep,
                "max_abs_dq1_vs_converged_rad": float(np.max(np.abs(mj["q1"] - fine["q1"]))),
                "settling_s": case_settling(case_name, mj), "wall_s": time.perf_counter() - started,
            })
    single_link_figure(series_of, OUT / "single_link.png")
    return {"runs": rows, "integration": integration}


# The drive-driven link: the controllers of study/drive_coupling.py's table,
# at its communication steps (0.1 ms, with --short-steps: MuJoCo's timestep
# 0.1 ms too).
DRIVE_CONTROLLERS = ("synergetic_paper", "smc")
DRIVE_STEPS = (1e-3, 1e-4)


def drive_link_comparison(steps=DRIVE_STEPS) -> list[dict]:
    """Every case and DRIVE_CONTROLLERS on the rigid MuJoCo link driven by the
    FlexibleJointDrive FMU, at each communication step, against the
    FlexibleJoint loop and against the drive + Python rigid link loop
    (study.drive_coupling.run), both at the same step."""
    plant = plant_parameters()
    rows = []
    for case_name, case in CASES.items():
        for key in DRIVE_CONTROLLERS:
            for step in steps:
                at = replace(scenario(case, CONTROLLERS[key]), step=step)
                started = time.perf_counter()
                mj = run_single_link(plant, case, key, rotor="drive", step=step)
                wall = time.perf_counter() - started
                fmu, python = run(at), drive_coupling.run(at)
                rows.append({
                    "case": case_name, "controller": key, "step_s": step,
                    "max_abs_dq1_vs_fmu_rad": float(np.max(np.abs(mj["q1"] - fmu["q1"]))),
                    "max_abs_dq2_vs_fmu_rad": float(np.max(np.abs(mj["q2"] - fmu["q2"]))),
                    "max_abs_dtau_vs_fmu_Nm": float(np.max(np.abs(mj["tau"] - fmu["tau"]))),
                    "max_abs_dq1_vs_python_link_rad": float(np.max(np.abs(mj["q1"] - python["q1"]))),
                    "settling_mujoco_drive_s": case_settling(case_name, mj),
                    "settling_fmu_s": case_settling(case_name, fmu), "wall_s": wall,
                })
    return rows


def _fine(s):
    s.plant_parameters = {**s.plant_parameters, "max_step": FINE_MAX_STEP}
    return s


def joint_metrics(series: dict, tau_max: float, move) -> dict:
    """Settling of e = q1 - xd into the band, peak |e| during and after the
    move, peak |tau|, time at the limit."""
    time_, error = series["time"], series["q1"] - series["xd"]
    after = time_ >= move.start_time + move.duration
    return {
        "settling_s": settling_time(time_, error),
        "peak_abs_error_rad": float(np.max(np.abs(error))),
        "rms_error_rad": float(np.sqrt(np.mean(error**2))),
        "final_abs_error_rad": float(abs(error[-1])),
        "peak_abs_error_after_move_rad": float(np.max(np.abs(error[after]))),
        "peak_abs_tau_Nm": float(np.max(np.abs(series["tau"]))),
        "saturated_time_s": saturated_time(time_, series["tau_cmd"], tau_max),
    }


# The naive choice of the equivalent links' configuration, measured beside
# the default (the moves' end): the arm hanging straight down.
REST = (0.0, 0.0)


def steady_error_under_a_constant_torque(plant, torque: float = -1.0) -> dict:
    """Why the equivalent links' configuration matters: our own FMU loop
    (FlexibleJoint and a controller both with joint 1's equivalent link) held
    at joint 1's target while a constant torque the model does not know acts
    on the link (FlexibleJoint's tau_ext); the error q1 - xd at the end of 10 s,
    per controller (neither law has integral action)."""
    model = equivalent_single_links(ArmParameters(), plant, target(ARM_MOVES))[0]
    parameters = {"m": model.m, "l": model.l, "I": model.I}
    goal = ARM_MOVES[0].end
    errors = {}
    for key in SWEEP_CONTROLLERS:
        controller = CONTROLLERS[key]
        series = run(Scenario(controller=controller.fmu, stop_time=10.0, x0=(goal, 0.0, goal, 0.0),
                              reference={"shape": 0, "value": goal},
                              controller_parameters={**controller.parameters, **parameters},
                              plant_parameters=parameters, tau_ext=lambda t: np.full_like(t, torque)))
        errors[key] = float(series["q1"][-1] - goal)
    return {"torque_Nm": torque, "final_error_rad": errors}


# The rotors of the arm's runs (the table, the pictures): one
# FlexibleJointDrive FMU instance per joint; the tendon arm is run beside it;
# the payload sweep's 24 runs use tendons (1.5 times faster, and what the
# sweep measures is the arm's coupling, which they carry without the drive's
# first-order exchange error). docs/LARGER_SYSTEMS.md, "Drive FMUs or MuJoCo
# tendons", says why.
ARM_ROTORS = "drive"
COMPARED_ROTORS = "tendon"
SWEEP_ROTORS = "tendon"


def arm_runs(plant) -> tuple[dict, dict]:
    """The arm's task for every controller with the equivalent links at the
    moves' end (keyed by controller), for two at q* = REST (keyed
    "<controller>@rest"), all with ARM_ROTORS, and for every controller with
    COMPARED_ROTORS (keyed "<controller>+tendon"); each run's CSV."""
    arm = ArmParameters()
    metrics, runs = {}, {}
    variants = ([(key, None, ARM_ROTORS) for key in ARM_CONTROLLERS]
                + [(key, REST, ARM_ROTORS) for key in SWEEP_CONTROLLERS]
                + [(key, None, COMPARED_ROTORS) for key in ARM_CONTROLLERS])
    for key, q_star, rotors in variants:
        name = key + ("" if q_star is None else "@rest") + ("" if rotors == ARM_ROTORS else f"+{rotors}")
        joints, result, model = run_arm(arm, plant, key, q_star=q_star, rotors=rotors)
        tau_max = start_value(CONTROLLERS[key].fmu, "tau_max")
        runs[name] = (joints, result, model)
        metrics[name] = [joint_metrics(s, tau_max, move) for s, move in zip(joints, ARM_MOVES)]
        combined = {"time": joints[0]["time"]}
        for i, s in enumerate(joints, start=1):
            combined.update({f"joint{i}_{name}": v for name, v in s.items() if name != "time"})
        write_csv(OUT / f"arm_{name.replace('@', '_at_').replace('+', '_')}.csv", combined)
    return metrics, runs


def rotor_differences(runs: dict) -> dict:
    """Per controller, joint: the largest |q1 difference| between the arm's
    run with ARM_ROTORS and with COMPARED_ROTORS [rad]."""
    return {key: [float(np.max(np.abs(a["q1"] - b["q1"])))
                  for a, b in zip(runs[key][0], runs[f"{key}+{COMPARED_ROTORS}"][0])]
            for key in ARM_CONTROLLERS}


def payload_sweep(plant, payloads) -> list[dict]:
    entries = []
    for tau_max_label, extra in (("FMU default", {}), ("lifted", {"tau_max": LIFTED_TAU_MAX})):
        for key in SWEEP_CONTROLLERS:
            tau_max = extra.get("tau_max", start_value(CONTROLLERS[key].fmu, "tau_max"))
            for payload in payloads:
                entry = {"controller": key, "tau_max_Nm": tau_max, "tau_max_label": tau_max_label, "payload_kg": payload}
                try:
                    joints, _, _ = run_arm(ArmParameters(payload=payload), plant, key, controller_parameters=extra,
                                           rotors=SWEEP_ROTORS)
                    entry["outcome"] = "completed"
                    entry["joints"] = [joint_metrics(s, tau_max, m) for s, m in zip(joints, ARM_MOVES)]
                except Exception as error:  # a run that fails is a finding, not a crash of the job
                    entry["outcome"] = f"failed: {error}"
                    entry["joints"] = None
                entry["settled"] = entry["joints"] is not None and all(
                    j["settling_s"] is not None for j in entry["joints"])
                entries.append(entry)
    return entries


def single_link_markdown(comparison: dict) -> str:
    rows = [[r["case"], CONTROLLERS[r["controller"]].label, f"{r['max_abs_dq1_vs_fmu_rad']:.2e}",
             f"{r['max_abs_dq1_vs_converged_rad']:.2e}", f"{r['fmu_max_abs_dq1_vs_converged_rad']:.2e}",
             number(r["settling_mujoco_s"]), number(r["settling_fmu_s"]), f"{r['max_abs_dtau_vs_fmu_Nm']:.2e}"]
            for r in comparison["runs"]]
    table = markdown_table(["Case", "Controller", "max abs(q1 MuJoCo - q1 FMU) [rad]",
                            "max abs(q1 MuJoCo - q1 converged) [rad]", "max abs(q1 FMU - q1 converged) [rad]",
                            "Settling MuJoCo [s]", "Settling FMU [s]", "max abs(tau MuJoCo - tau FMU) [N.m]"], rows)
    rows = [[r["case"], r["integrator"], f"{1e3 * r['timestep_s']:g}", f"{r['max_abs_dq1_vs_converged_rad']:.2e}",
             number(r["settling_s"]), f"{r['wall_s']:.2f}"] for r in comparison["integration"]]
    integration = markdown_table(["Case (SMC)", "MuJoCo integrator", "timestep [ms]",
                                  "max abs(q1 - q1 converged) [rad]", "Settling [s]", "Wall time [s]"], rows)
    return "\n".join([
        "## The single link in MuJoCo against the FMU closed loop",
        "",
        "Both loops: Reference and controller FMUs through fmpy at 1 ms, the torque held over each step. "
        f"MuJoCo: models/mujoco/flexible_joint_link.xml ({INTEGRATOR} at {1e3 * TIMESTEP:g} ms). FMU: FlexibleJoint at its default "
        "(one RK4 step of 1 ms per communication step). Converged: FlexibleJoint with max_step = "
        f"{FINE_MAX_STEP:g} s. Settling: band {BAND} rad (tracking: the error q1 - xd).",
        "",
        table,
        "### MuJoCo's integrator and timestep",
        "",
        "The SMC run of the regulation case on the MuJoCo link with other integration choices, against the converged "
        "FMU loop (wall time of the whole coupled run, on a loaded shared machine: indicative only).",
        "",
        integration,
    ])


def drive_link_markdown(rows: list[dict]) -> str:
    table = markdown_table(
        ["Case", "Controller", "Step [ms]", "max abs(q1 - q1 FMU) [rad]", "max abs(q2 - q2 FMU) [rad]",
         "max abs(tau - tau FMU) [N.m]", "max abs(q1 - q1 Python link) [rad]", "Settling MuJoCo + drive [s]",
         "Settling FMU [s]", "Wall time [s]"],
        [[r["case"], CONTROLLERS[r["controller"]].label, f"{1e3 * r['step_s']:g}", f"{r['max_abs_dq1_vs_fmu_rad']:.3e}",
          f"{r['max_abs_dq2_vs_fmu_rad']:.3e}", f"{r['max_abs_dtau_vs_fmu_Nm']:.3e}",
          f"{r['max_abs_dq1_vs_python_link_rad']:.1e}", number(r["settling_mujoco_drive_s"]),
          number(r["settling_fmu_s"]), f"{r['wall_s']:.1f}"] for r in rows])
    return "\n".join([
        "## The link rigid in MuJoCo, driven by the FlexibleJointDrive FMU",
        "",
        "models/mujoco/flexible_joint_link.xml without its rotor, tendon and motor (`single_link_mjcf(external_rotor="
        "True)`, RK4 at the communication step or 1 ms); the drive FMU's tau_spring on the link joint (qfrc_applied), "
        "its q1, dq1 from the link joint, its tau from the controller. Against the FlexibleJoint loop and the drive + "
        "Python rigid link loop (study/drive_coupling.py), both at the same communication step.",
        "",
        table,
    ])


def _arm_label(key: str) -> str:
    controller = key.split("@")[0].split("+")[0]
    rotors = key.split("+")[1] if "+" in key else ARM_ROTORS
    return (CONTROLLERS[controller].label + (", q* = rest (0, 0)" if "@" in key else "")
            + (", drive FMUs" if rotors == "drive" else ", MuJoCo tendons"))


def arm_markdown(metrics: dict, arm: ArmParameters, models, differences: dict) -> str:
    rows = []
    for key, joints in metrics.items():
        for i, m in enumerate(joints, start=1):
            label = _arm_label(key)
            rows.append([label, str(i), number(m["settling_s"]), f"{m['peak_abs_error_rad']:.4f}",
                         f"{m['rms_error_rad']:.4f}", f"{m['peak_abs_error_after_move_rad']:.4f}",
                         f"{m['final_abs_error_rad']:.1e}", f"{m['peak_abs_tau_Nm']:.2f}",
                         f"{1e3 * m['saturated_time_s']:.0f}"])
    table = markdown_table(["Controller", "Joint", "Settling of e [s]", "Peak abs(e) [rad]", "RMS e [rad]",
                            "Peak abs(e) after the move [rad]", "Final abs(e) [rad]", "Peak abs(tau) [N.m]",
                            "At limit [ms]"], rows)
    model_rows = [[str(i), f"{m.m:.3f}", f"{m.l:.4f}", f"{m.I:.4f}", f"{m.m * m.g * m.l:.3f}", f"{m.J:g}", f"{m.k:g}"]
                  for i, m in enumerate(models, start=1)]
    moves = ", ".join(f"joint {i}: {m.start:g} -> {m.end:g} rad from {m.start_time:g} s over {m.duration:g} s"
                      for i, m in enumerate(ARM_MOVES, start=1))
    return "\n".join([
        "## The two-link arm under decentralized control",
        "",
        f"Arm (models/mujoco/two_link_arm.xml): a1 = {arm.a1:g} m, a2 = {arm.a2:g} m, point masses m1 = {arm.m1:g} kg "
        f"(link 1's end, with joint 2's motor), m2 = {arm.m2:g} kg (link 2's tip), payload {arm.payload:g} kg; each "
        f"joint FlexibleJoint's J and k, its rotor and spring {'a FlexibleJointDrive FMU instance' if ARM_ROTORS == 'drive' else 'a MuJoCo tendon'} "
        f"(beside it: the same arm with {'MuJoCo tendons' if COMPARED_ROTORS == 'tendon' else 'drive FMUs'}). Task: point-to-point moves of the Reference "
        f"FMU (shape 2), {moves}; {ARM_STOP_TIME:g} s. Each joint's controller gets its equivalent single link at "
        "q* = the moves' end (study/mujoco_models.py, `equivalent_single_links`: inertia and gravity torque "
        "equal to the arm's there):",
        "",
        markdown_table(["Joint", "m [kg]", "l [m]", "I [kg.m2]", "m g l [N.m]", "J [kg.m2]", "k [N.m/rad]"],
                       model_rows),
        f"e = q1 - xd of each joint (link angle relative to the previous link); settling: the time from which "
        f"abs(e) < {BAND} rad to the end; at limit: time with abs(tau_cmd) > tau_max = 10 N.m.",
        "",
        table,
        f"Largest abs(q1 {ARM_ROTORS} - q1 {COMPARED_ROTORS}) per joint (joint 1 / joint 2): "
        + "; ".join(f"{CONTROLLERS[key].label}: {d[0]:.2e} / {d[1]:.2e} rad" for key, d in differences.items()) + ".",
        "",
    ])


def disturbance_markdown(steady: dict) -> str:
    errors = ", ".join(f"{CONTROLLERS[key].label}: {error:+.3f} rad" for key, error in steady["final_error_rad"].items())
    return (f"Steady error on joint 1's equivalent single link (FMU closed loop, no coupling) under a constant "
            f"{steady['torque_Nm']:g} N.m on the link that the model does not know, at the target after 10 s: "
            f"{errors}.\n")


def sweep_markdown(entries: list[dict]) -> str:
    rows = []
    for e in entries:
        if e["joints"] is None:
            rows.append([CONTROLLERS[e["controller"]].label, f"{e['tau_max_Nm']:g}", f"{e['payload_kg']:g}",
                         e["outcome"][:80], "", "", "", "", ""])
            continue
        j1, j2 = e["joints"]
        rows.append([CONTROLLERS[e["controller"]].label, f"{e['tau_max_Nm']:g}", f"{e['payload_kg']:g}",
                     "settles" if e["settled"] else "does not settle",
                     f"{number(j1['settling_s'])} / {number(j2['settling_s'])}",
                     f"{j1['peak_abs_error_rad']:.3f} / {j2['peak_abs_error_rad']:.3f}",
                     f"{j1['final_abs_error_rad']:.1e} / {j2['final_abs_error_rad']:.1e}",
                     f"{j1['peak_abs_tau_Nm']:.1f} / {j2['peak_abs_tau_Nm']:.1f}",
                     f"{1e3 * j1['saturated_time_s']:.0f} / {1e3 * j2['saturated_time_s']:.0f}"])
    return "\n".join([
        "## Payload sweep: where decentralized control breaks",
        "",
        f"The arm's task ({'drive FMUs' if SWEEP_ROTORS == 'drive' else 'MuJoCo tendons'}) with a payload at link 2's tip; each controller is given the equivalent single links "
        "of the arm with that payload (the coupling between the joints is what it does not know). First with "
        f"the FMUs' torque limit, then with it lifted to {LIFTED_TAU_MAX:g} N.m to separate the torque limit from "
        "the coupling. Joint 1 / joint 2.",
        "",
        markdown_table(["Controller", "tau_max [N.m]", "Payload [kg]", "Outcome", "Settling [s]", "Peak abs(e) [rad]",
                        "Final abs(e) [rad]", "Peak abs(tau) [N.m]", "At limit [ms]"], rows),
    ])


def main(argv: list[str]) -> None:
    started = time.perf_counter()
    quick = "--quick" in argv
    OUT.mkdir(parents=True, exist_ok=True)
    plant = plant_parameters()
    comparison = single_link_comparison()
    drive_link = drive_link_comparison(DRIVE_STEPS if "--short-steps" in argv else DRIVE_STEPS[:1])
    arm_metrics, runs = arm_runs(plant)
    differences = rotor_differences(runs)
    arm = ArmParameters()
    models = equivalent_single_links(arm, plant, target(ARM_MOVES))
    sweep = payload_sweep(plant, QUICK_PAYLOADS if quick else PAYLOADS)
    steady = steady_error_under_a_constant_torque(plant)

    _, result, model = runs["synergetic_exact"]
    arm_figure({key: runs[key][0] for key in ARM_CONTROLLERS}, {key: CONTROLLERS[key].label for key in ARM_CONTROLLERS},
               OUT / "arm.png")
    render_snapshots(model, result, [0.0, 1.0, 1.75, 2.5, 4.0], OUT / "arm_snapshots.png")
    render_animation(model, result, OUT / "arm.gif")
    sweep_figure(sweep, OUT / "payload_sweep.png")

    text = "\n".join(["# The controller FMUs on MuJoCo plants", "",
                      "Written by scripts/arm (study/arm.py); how it was measured: docs/LARGER_SYSTEMS.md.", "",
                      single_link_markdown(comparison), drive_link_markdown(drive_link),
                      arm_markdown(arm_metrics, arm, models, differences),
                      disturbance_markdown(steady), sweep_markdown(sweep)])
    (OUT / "metrics.md").write_text(text)
    write_json(OUT / "metrics.json", {"single_link": comparison, "drive_link": drive_link, "arm": arm_metrics,
                                      "arm_rotors": ARM_ROTORS, "arm_rotor_differences_rad": differences,
                                      "arm_models": [vars(m) for m in models], "payload_sweep": sweep,
                                      "steady_error_under_a_constant_torque": steady})
    print(text)
    print(f"\nWrote {OUT}/ (CSV, PNG, arm.gif, metrics.md/.json)")
    print(f"study.arm wall time: {time.perf_counter() - started:.1f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
