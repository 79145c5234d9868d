"""Writes BENCHMARKS.md from what scripts/bench measured.

Inputs, in --dir (target/bench): step_counts.json (benches/step_counts.rs),
step_cost.json (benches/step_cost.rs), host_cost.json (study/host_cost.py),
c_host.json (benches/c_host/closed_loop_cost.c), if perf and valgrind were
available perf-loop.txt and c_host_instructions.json (benches/c_host/instructions.py),
and for the error-controlled plant's section (benches/error_control_report.py)
error_control.json (benches/error_control_cost.rs) and error_control_accuracy.json
(study/error_control.py). Every figure in BENCHMARKS.md
comes from these files or from the machine; the prose around them is here.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import platform
import re
import subprocess
from pathlib import Path

import error_control_report  # benches/, beside this script

REPO = Path(__file__).resolve().parent.parent
# fmu-tests/test_flexible_joint.py: max |q1 - reference| < 1e-7 rad over 10 s
# of free motion at h = 1 ms.
TOLERANCE_Q1 = 1e-7


# ---------------------------------------------------------------------------
# Formatting


def ns(x: float) -> str:
    if x < 10:
        return f"{x:.1f} ns"
    if x < 1000:
        return f"{x:.0f} ns"
    return f"{x / 1000:.2f} µs"


def spread_ns(s: dict) -> str:
    return f"{ns(s['median'])} ({ns(s['p10'])} – {ns(s['p90'])})"


def ratio(s: dict) -> str:
    return f"{s['median']:.2f}× ({s['p10']:.2f} – {s['p90']:.2f})"


def spread(s: dict, unit: str, digits: int = 2) -> str:
    return f"{s['median']:.{digits}f} {unit} ({s['p10']:.{digits}f} – {s['p90']:.{digits}f})"


def sci(x: float) -> str:
    if x == 0:
        return "0"
    exponent = math.floor(math.log10(abs(x)))
    return f"{x / 10**exponent:.1f}e{exponent}"


def ms_text(seconds: float) -> str:
    return f"{seconds * 1e3:g} ms"


def table(header: list[str], rows: list[list[str]], align: str | None = None) -> str:
    align = align or "l" + "r" * (len(header) - 1)
    rule = ["---:" if a == "r" else "---" for a in align]
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(rule) + " |"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def command(*args: str) -> str:
    try:
        return subprocess.run(args, cwd=REPO, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def machine() -> dict:
    model = "unknown"
    mhz = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name") and model == "unknown":
                model = line.split(":", 1)[1].strip()
            if line.startswith("cpu MHz") and mhz is None:
                mhz = float(line.split(":", 1)[1])
    except OSError:
        pass
    commit = command("git", "rev-parse", "--short", "HEAD")
    # The files this run itself rewrites do not make the commit dirty.
    dirty = command(
        "git", "status", "--porcelain", "--untracked-files=no", "--", ".", ":!BENCHMARKS.md", ":!docs/robustness/benchmark.md"
    )
    return {
        "nproc": command("nproc"),
        "cpu": model,
        "mhz": mhz,
        "rustc": command("rustc", "-V"),
        "kernel": platform.release(),
        "commit": commit + (" with uncommitted changes" if dirty not in ("", "unknown") else ""),
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
    }


# ---------------------------------------------------------------------------


SYNC = re.compile(r"\b(Mutex|RwLock|Condvar|Barrier|Once|OnceLock|OnceCell|LazyLock|LazyCell|thread_local|Atomic\w+)\b|static\s+mut\b")


def sync_primitives() -> list[str]:
    """file:line of every lock, once-cell, atomic or mutable static in the
    code the FMU binary is built from (src/ and the crates it links; the
    dev-only host crates/fmi2-host is not part of it)."""
    hits = []
    roots = [REPO / "src", REPO / "crates" / "fmi-exporter" / "src", REPO / "crates" / "flexjoint-dynamics" / "src",
             REPO / "crates" / "number-text" / "src"]
    for path in sorted(p for root in roots for p in root.rglob("*.rs")):
        for number, line in enumerate(path.read_text().splitlines(), 1):
            code = line.split("//", 1)[0]
            if SYNC.search(code):
                hits.append(f"`{path.relative_to(REPO)}:{number}` (`{code.strip()}`)")
    return hits


def short(symbol: str) -> str:
    """`a::b::Type::method` -> `Type::method`; `<a::X as a::Trait>::m` -> `X::m`."""
    symbol = re.sub(r"<([\w:]+?) as [\w:]+>", lambda m: m.group(1).split("::")[-1], symbol)
    return "::".join(symbol.split("::")[-2:])


def perf_shares(path: Path) -> dict[str, float]:
    """Share (%) of each short symbol name in the profile."""
    shares: dict[str, float] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            m = re.match(r"\s*([\d.]+)%\s+(\S+)\s+\[.\]\s+(.+?)\s*$", line)
            if m:
                shares[short(m.group(3))] = shares.get(short(m.group(3)), 0.0) + float(m.group(1))
    return shares


def perf_categories(path: Path) -> list[tuple[str, float, list[tuple[float, str]]]] | None:
    if not path.exists():
        return None
    rows = []
    for line in path.read_text().splitlines():
        m = re.match(r"\s*([\d.]+)%\s+(\S+)\s+\[.\]\s+(.+?)\s*$", line)
        if m:
            rows.append((float(m.group(1)), m.group(2), m.group(3)))
    if not rows:
        return None

    def category(dso: str, symbol: str) -> str:
        if dso.startswith("libm") or "::physics::" in symbol or "::control::" in symbol or symbol == "ceil":
            return "arithmetic: libm, `physics`, `control`"
        if symbol.startswith("fmi2") or "::fmi2::" in symbol:
            return "FMI layer: `fmi2::api`, `fmi2::instance`, `fmi2::variables`"
        if "::models::" in symbol:
            return "model adapters: `models::*` (values to laws and back)"
        if dso.startswith("step_cost"):
            return "the master (this benchmark's loop)"
        return "other (kernel, timer)"

    groups: dict[str, list[tuple[float, str]]] = {}
    for percent, dso, symbol in rows:
        groups.setdefault(category(dso, symbol), []).append((percent, symbol))
    return sorted(((name, sum(p for p, _ in items), items) for name, items in groups.items()), key=lambda g: -g[1])


# The command that reproduces each section's figures (after scripts/build-fmus
# and scripts/setup-python; scripts/bench runs them all).
C_HOST_BUILD = (
    ".venv/bin/python benches/c_host/prepare.py target/bench/c_host && "
    "cargo build --release --lib --features unchecked-floor --target-dir target/bench-floor && "
    ".venv/bin/python benches/c_host/prepare.py target/bench/c_host_unchecked "
    "--binary target/bench-floor/release/libflexjoint_fmu.so && "
    "cc -O3 -Idist/native/include -o target/bench/closed_loop_cost benches/c_host/closed_loop_cost.c -ldl -lm"
)
# Issue 15: the closed loop from a C host within this factor of plain C.
C_HOST_TARGET = 1.5
COMMANDS = {
    "step_cost": "cargo bench --bench step_cost -- --json target/bench/step_cost.json",
    "step_counts": "cargo bench --bench step_counts -- --json target/bench/step_counts.json",
    "c_host": (
        f"{C_HOST_BUILD} && target/bench/closed_loop_cost target/bench/c_host 101 "
        "--unchecked target/bench/c_host_unchecked"
    ),
    "c_host_instructions": (
        ".venv/bin/python benches/c_host/instructions.py target/bench/closed_loop_cost target/bench/c_host "
        "target/bench/c_host_instructions.json target/bench/c_host_unchecked"
    ),
    "perf": (
        "perf record -F 4999 -o target/bench/perf-loop.data <the step_cost executable, from cargo bench --bench "
        "step_cost --no-run> --only capi.loop.synergetic --rounds 10000"
    ),
    "host_cost": ".venv/bin/python study/host_cost.py --rust target/bench/step_cost.json --json target/bench/host_cost.json",
}


def why_missed(c_host: dict, instructions: dict, laws: list[tuple[str, str]]) -> str:
    """The paragraph on why the C host's target is missed, from the checked,
    unchecked and plain-C variants."""
    timed = {key: c_host["controllers"][key] for key, _ in laws}
    counted = {key: instructions["controllers"][key] for key, _ in laws}
    syn_parts = counted["synergetic"]["gauss_seidel"]["per_step_by_part"]
    syn_plain = counted["synergetic"]["plain_c"]["per_step_by_part"]
    models = (
        f"the models' instructions, {syn_parts['models'] / syn_plain['host loop']:.1f} times plain C's own for the "
        "synergetic loop: reading and writing the value store, the five outputs the law gives, the sub-step and "
        "finiteness checks of RK4"
    )
    if not all("gauss_seidel_unchecked" in timed[key] for key in timed):
        return (
            f"**Why {C_HOST_TARGET:g}× is missed.** The FMUs' step does plain C's arithmetic ({models}) and "
            f"beside it the FMI layer's {syn_parts['FMI layer']:,.0f} instructions of eight calls (synergetic, "
            "Gauss-Seidel). (This run had no unchecked floor to split the two.)"
        )

    def each(text) -> str:
        return " and ".join(text(key, timed[key]) for key, _ in laws)

    floor_parts = counted["synergetic"]["gauss_seidel_unchecked"]["per_step_by_part"]
    allowed = {key: C_HOST_TARGET * v["plain_c"]["best_ns"] for key, v in timed.items()}
    below_floor = [fmu for key, fmu in laws if timed[key]["gauss_seidel_unchecked"]["best_ns"] > allowed[key]]
    same_q1 = all(v["gauss_seidel_unchecked"]["final_q1"] == v["gauss_seidel"]["final_q1"] for v in timed.values())
    verdict = (
        f"for the {' and the '.join(below_floor)} the target lies below what the FMUs cost with no check at all"
        if below_floor
        else "with no check at all the FMUs would meet it"
    )
    return (
        f"**Why {C_HOST_TARGET:g}× is missed.** Without any check (*Gauss-Seidel, no checks*) the same FMUs take "
        + each(lambda k, v: f"{ns(v['gauss_seidel_unchecked']['best_ns'])} ({v['gauss_seidel_unchecked']['ratio_best']:.2f}×)")
        + " per step (synergetic and sliding mode), "
        + ("with the same final q1 as the checked binaries" if same_q1 else "**with another final q1 than the checked binaries**")
        + ": the checks cost "
        + each(lambda k, v: ns(v["gauss_seidel"]["best_ns"] - v["gauss_seidel_unchecked"]["best_ns"]))
        + f" per step, {syn_parts['FMI layer'] - floor_parts['FMI layer']:,.0f} of the FMI layer's "
        f"{syn_parts['FMI layer']:,.0f} instructions (synergetic). {C_HOST_TARGET:g}× plain C allows "
        + each(lambda k, v: ns(allowed[k]))
        + f": {verdict}. What the floor costs above plain C comes from the models' arithmetic ({models}), from "
        f"the {floor_parts['FMI layer']:,.0f} instructions that eight calls take even unchecked (copying values, "
        "the models' virtual calls), and from the split itself: plain C overlaps the law with the plant's sines, "
        "and with its RK4 step made to wait for the law (*plain C, law first*) it takes "
        + each(lambda k, v: f"{ns(v['plain_c_law_first']['best_ns'])} ({v['plain_c_law_first']['ratio_best']:.2f}×)")
        + ", while in the FMUs the law and the plant's step are separate calls hundreds of instructions apart. "
        f"So {C_HOST_TARGET:g}× needs faster arithmetic in the models, not cheaper checks alone."
    )


def reproduce(*keys: str) -> str:
    return "Reproduce: " + "; ".join(f"`{COMMANDS[k]}`" for k in keys) + "."


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--dir", type=Path, required=True)
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--seconds", type=int, help="how long scripts/bench took")
    args = parser.parse_args()

    counts = json.loads((args.dir / "step_counts.json").read_text())
    cost = json.loads((args.dir / "step_cost.json").read_text())
    host = json.loads((args.dir / "host_cost.json").read_text())
    c_host = json.loads((args.dir / "c_host.json").read_text())
    instructions_path = args.dir / "c_host_instructions.json"
    instructions = json.loads(instructions_path.read_text()) if instructions_path.exists() else None
    perf = perf_categories(args.dir / "perf-loop.txt")
    m = machine()
    meta = cost["meta"]
    case = {c["name"]: c for c in cost["cases"]}
    med = {name: c["ns"]["median"] for name, c in case.items()}
    ratios = {r["name"]: r["summary"] for r in cost["ratios"]}
    laws = [("synergetic", "SynergeticController"), ("sliding_mode", "SlidingModeController")]
    h = meta["h"]
    default_max_step = meta["default_max_step"]
    n_sub = meta["substeps_at_default"]
    main_plant = next(r["case"] for r in cost["accuracy"]["rows"] if r["h"] == h and r["max_step"] == default_max_step)

    out: list[str] = []
    say = out.append

    say("# Benchmarks: the cost of a communication step")
    say("")
    say(
        "Generated by `scripts/bench` from what it measured; do not edit by hand (the prose lives in "
        "`benches/report.py`). Figures are medians with the 10th – 90th percentile of the samples in "
        "parentheses; ratios are computed per round (see *Method*) and summarized the same way."
    )
    if meta["quick"]:
        say("")
        say("> **Quick run** (`scripts/bench --quick`): few samples; the figures are indicative only.")
    say("")
    say("## Command")
    say("")
    say("```sh")
    say("scripts/bench          # builds, runs everything below, rewrites BENCHMARKS.md")
    say("```")
    say("")
    took = ""
    if args.seconds is not None:
        minutes, seconds = divmod(args.seconds, 60)
        took = f" This run took {f'{minutes} min ' if minutes else ''}{seconds} s."
    say(
        "It runs `scripts/build-fmus`, `benches/step_counts.rs` (allocations, log messages, sines and cosines "
        "per step), `benches/step_cost.rs` (time per step through the C API, direct Rust, the "
        "10 s run, accuracy per cost), `perf` on the closed-loop step if perf is installed, the C host "
        "`benches/c_host/closed_loop_cost.c` (the closed loop in the call orders real hosts use, beside the "
        "same arithmetic in plain C) and, if valgrind is installed, its instruction counts "
        "(`benches/c_host/instructions.py`), `study/host_cost.py` (the fmpy host) and `benches/report.py` "
        f"(this file). Raw figures: `target/bench/*.json`.{took} Each section below names the command that "
        "reproduces its figures. No test asserts a time; `scripts/test` runs none of this."
    )
    say("")
    say("## Machine")
    say("")
    load = (
        f"{meta['loadavg_start'].split()[0]} at the start of `step_cost`, {meta['loadavg_end'].split()[0]} at its end; "
        f"{c_host['loadavg_start']:.2f} and {c_host['loadavg_end']:.2f} around the C host's run"
    )
    say(
        table(
            ["", ""],
            [
                ["nproc", m["nproc"]],
                ["CPU (/proc/cpuinfo)", m["cpu"] + (f", {m['mhz']:.0f} MHz" if m["mhz"] else "")],
                ["rustc", m["rustc"]],
                ["kernel", m["kernel"]],
                ["Python, fmpy", f"{host['python']}, fmpy {host['fmpy']}"],
                ["commit", m["commit"]],
                ["date", m["date"]],
                ["1-min load average (2 cores shared with other work)", load],
            ],
            "ll",
        )
    )
    say("")

    # -- Targets -----------------------------------------------------------
    say("## Targets")
    say("")
    rows = []
    verdicts = []
    for key, fmu in laws:
        r = ratios[f"loop.{key}.capi_over_direct"]
        met = r["median"] <= 2.0
        excess = med[f"capi.loop.{key}"] - 2 * med[f"direct.loop.{key}"]
        rows.append(
            [
                f"closed-loop step through the C API ≤ 2× direct Rust ({fmu})",
                ratio(r),
                "met" if met else f"**missed** by {100 * (r['median'] / 2 - 1):.0f} % ({ns(excess)} per step too many)",
            ]
        )
        verdicts.append(met)
    for key, fmu in laws:
        s = case[f"capi.loop.{key}"]["ns"]
        met = s["median"] < 1000 and s["p90"] < 1000
        rows.append(
            [
                f"closed-loop step through the C API < 1 µs ({fmu})",
                spread_ns(s),
                f"met, {1000 / s['median']:.1f}× below" if met else "**missed**",
            ]
        )
    for r in cost["whole_runs"]:
        q = r["loop_capi_over_direct"]
        rows.append(
            [
                f"the same, over the whole 10 s regulation run ({r['controller']})",
                ratio(q),
                "met" if q["median"] <= 2 else f"**missed** by {100 * (q['median'] / 2 - 1):.0f} %",
            ]
        )
    orders = [("gauss_seidel", "Gauss-Seidel order"), ("project_order", "the project's order")]
    for key, fmu in laws:
        variants = c_host["controllers"][key]
        for order, label in orders:
            best = variants[order]["ratio_best"]
            excess = variants[order]["best_ns"] - C_HOST_TARGET * variants["plain_c"]["best_ns"]
            floor = variants.get("gauss_seidel_unchecked") if order == "gauss_seidel" else None
            missed = f"**missed** by {100 * (best / C_HOST_TARGET - 1):.0f} % ({ns(excess)} per step too many)"
            if floor:
                missed += f"; the same loop without any check: {floor['ratio_best']:.2f}×"
            rows.append(
                [
                    f"closed-loop step from a C host, {label}, ≤ {C_HOST_TARGET:g}× the same arithmetic in plain C -O3 ({fmu})",
                    f"{best:.2f}× (best of {c_host['rounds']} rounds: {ns(variants[order]['best_ns'])} vs "
                    f"{ns(variants['plain_c']['best_ns'])}; medians {variants[order]['ratio_median']:.2f}×)",
                    "met" if best <= C_HOST_TARGET else missed,
                ]
            )
    allocations = sum(r["run"]["allocations"] + r["run"]["reallocations"] for r in counts["closed_loop"])
    steps_counted = sum(r["steps"] for r in counts["closed_loop"])
    single_allocations = sum(r["counts"]["allocations"] + r["counts"]["reallocations"] for r in counts["single_fmu"])
    messages = sum(r["run"]["log_messages"] for r in counts["closed_loop"])
    rows.append(
        [
            "no heap allocation on the step path after initialization",
            f"{allocations:.0f} allocations in {steps_counted:,.0f} closed-loop steps "
            f"({len(counts['closed_loop'])} runs); {single_allocations:.0f} in the single-FMU loops",
            "met" if allocations == 0 and single_allocations == 0 else "**missed**",
        ]
    )
    say(table(["target", "measured", "verdict"], rows, "lrl"))
    say("")
    say(reproduce("step_cost", "c_host", "step_counts") + " The C host's rows: see the section on it below.")
    say("")
    overhead = {key: med[f"capi.loop.{key}"] - med[f"direct.loop.{key}"] for key, _ in laws}
    sync = sync_primitives()
    locks = (
        "the FMU's code holds no lock (a search for `Mutex`, `RwLock`, `Once*`, `Lazy*`, atomics, `thread_local` and "
        "`static mut` finds none)"
        if not sync
        else "the FMU's code has synchronization primitives at " + ", ".join(sync)
        + (
            " (the once-per-process GUID table, which only `fmi2Instantiate` reads)"
            if all("guids" in hit.lower() for hit in sync)
            else " (check whether the step path takes them)"
        )
    )
    say(
        f"Log messages on the step path: {messages:.0f} in those steps"
        + (", so nothing is formatted there" if messages == 0 else "")
        + f"; {locks}"
        + (", and with no allocation the allocator's locks are never taken." if allocations == 0 else ".")
    )
    if not all(verdicts):
        set1, set9 = med["capi.call.plant_set_tau"], med["capi.call.controller_set9"]
        get1, get4 = med["capi.call.plant_get1"], med["capi.call.plant_get4"]
        set_value, get_value = (set9 - set1) / 8, (get4 - get1) / 3
        values = {k: int(v) for k, v in meta["values_per_step"]["synergetic"].items()}
        per_value_total = values["set"] * set_value + values["get"] * get_value
        needed = max(overhead["synergetic"] - med["direct.loop.synergetic"], 0)
        shares = perf_shares(args.dir / "perf-loop.txt")
        out_of_line = [(name, shares[name]) for name in ("Instance::lookup", "Variable::check") if shares.get(name, 0) >= 1]
        profile = (
            " The profile shows the per-value helpers as functions of their own, called once per value and not "
            "inlined (they carry the formatting of their error messages): "
            + ", ".join(f"`{name}` {share:.1f} %" for name, share in out_of_line)
            + f" of the step, about {ns(sum(sh for _, sh in out_of_line) / 100 * med['capi.loop.synergetic'])}."
            if out_of_line
            else ""
        )
        say("")
        say(
            f"**Why the 2× target is missed.** The arithmetic of a closed-loop step takes "
            f"{ns(med['direct.loop.synergetic'])} (synergetic) and the FMI layer adds "
            f"{ns(overhead['synergetic'])} to it: "
            + ("not allocation, locking or formatting, but " if allocations == 0 and messages == 0 and not sync else "")
            + f"the bookkeeping of eight calls that move {values['set'] + values['get']} values. By the single-call figures below, "
            f"`fmi2SetReal` costs about {ns(set_value)} per value beyond {ns(set1 - set_value)} per call, and "
            f"`fmi2GetReal` {ns(get_value)} per value beyond {ns(get1 - get_value)} per call: "
            f"{values['set']} values set and {values['get']} read make about {ns(per_value_total)} of the "
            f"overhead, the controller's 9 inputs alone {ns(set9)}. Each value is looked up, type-checked, "
            "checked against the state machine and against its declared range, then stored."
            + profile
            + f" The plant's `fmi2DoStep` itself takes {ratios['plant.capi_over_direct']['median']:.2f}× the direct "
            "RK4 step. To meet 2× "
            f"the layer has to lose about {ns(needed)} per step, most of what the values cost."
        )
    say("")

    # -- Per-step costs -------------------------------------------------------
    say("## Cost per step")
    say("")
    say(reproduce("step_cost"))
    say("")
    rows = [
        [
            "plant `fmi2DoStep`, h = 1 ms, default max_step",
            spread_ns(case[main_plant]["ns"]),
            spread_ns(case["direct.plant.step"]["ns"]),
            ratio(ratios["plant.capi_over_direct"]),
        ]
    ]
    for key, fmu in laws:
        rows.append(
            [
                f"{fmu}: `fmi2SetReal` of 9 inputs + `fmi2GetReal` of tau",
                spread_ns(case[f"capi.{key}.set9_get_tau"]["ns"]),
                spread_ns(case[f"direct.{key}.law"]["ns"]),
                ratio(ratios[f"{key}.capi_over_direct"]),
            ]
        )
    rows.append(
        [
            "Reference (sine): `fmi2DoStep` + `fmi2GetReal` of its 5 outputs",
            spread_ns(case["capi.reference.step_get5"]["ns"]),
            spread_ns(case["direct.reference.sample"]["ns"]),
            ratio(ratios["reference.capi_over_direct"]),
        ]
    )
    for key, fmu in laws:
        rows.append(
            [
                f"**closed-loop step**, {fmu} (tracking case)",
                spread_ns(case[f"capi.loop.{key}"]["ns"]),
                spread_ns(case[f"direct.loop.{key}"]["ns"]),
                ratio(ratios[f"loop.{key}.capi_over_direct"]),
            ]
        )
    say(table(["what", "through the C API", "direct Rust", "C API / direct"], rows))
    say("")
    say(
        "*Through the C API*: the built `libflexjoint_fmu.so`, dlopened, its functions resolved by name and "
        "called through C function pointers, each status checked, as a host does. *Direct Rust*: the same "
        "computation with `flexjoint_fmu::physics` and `flexjoint_fmu::control` called directly "
        "(`Rk4::step`, `SynergeticController::compute`, `Trajectory::sample`), nothing in between. The "
        "closed-loop step makes the calls of `study/closed_loop.py` in its order: `fmi2GetReal` of the "
        "plant's 4 states and of the reference's 5 outputs, `fmi2SetReal` of the controller's 9 inputs, "
        "`fmi2GetReal` of the controller's outputs (5 for the synergetic, 3 for the sliding mode), "
        "`fmi2SetReal` of the plant's tau, `fmi2DoStep` of the three. It runs the tracking case (q1 follows "
        "sin 0.5 t), whose state stays of order one, so that sin and cos cost what they generally cost."
    )
    say("")

    # -- Overhead breakdown -------------------------------------------------
    say("## Where the C API's overhead goes")
    say("")
    say(reproduce("step_cost", "perf"))
    say("")
    rows = [
        ["FlexibleJoint `fmi2GetReal` of q1", spread_ns(case["capi.call.plant_get1"]["ns"])],
        ["FlexibleJoint `fmi2GetReal` of q1..dq2", spread_ns(case["capi.call.plant_get4"]["ns"])],
        ["FlexibleJoint `fmi2SetReal` of tau", spread_ns(case["capi.call.plant_set_tau"]["ns"])],
        ["SynergeticController `fmi2SetReal` of its 9 inputs", spread_ns(case["capi.call.controller_set9"]["ns"])],
        ["plant `fmi2DoStep` less the direct RK4 step", ns(med[main_plant] - med["direct.plant.step"])],
        [
            "synergetic set 9 + get tau less the law",
            ns(med["capi.synergetic.set9_get_tau"] - med["direct.synergetic.law"]),
        ],
        ["reference step + get 5 less `Trajectory::sample`", ns(med["capi.reference.step_get5"] - med["direct.reference.sample"])],
        ["**closed-loop step less the direct step** (synergetic)", f"**{ns(overhead['synergetic'])}**"],
    ]
    say(table(["single calls, through the C API", "cost"], rows))
    say("")
    if perf:
        loop_ns = med["capi.loop.synergetic"]
        say(
            "Profile of the closed-loop step through the C API (synergetic, tracking), by `perf record` at "
            "~5 kHz over 10,000 rounds; the ns column spreads the median step cost over the shares:"
        )
        say("")
        rows = []
        for name, share, items in perf:
            top = ", ".join(f"`{short(symbol)}` {p:.1f} %" for p, symbol in items[:4] if p >= 0.1)
            rows.append([name, f"{share:.1f} %", ns(share / 100 * loop_ns), top])
        say(table(["part", "share", "≈ per step", "largest symbols"], rows, "lrrl"))
        say("")
    else:
        say("(perf was not available on this machine: no profile.)")
        say("")

    # -- C host ---------------------------------------------------------------
    say("## The closed loop from a C host, beside the same arithmetic in plain C")
    say("")
    say(
        "`benches/c_host/closed_loop_cost.c`, one C source compiled at -O3: it dlopens the four binaries "
        "extracted from the built `.fmu` files (`benches/c_host/prepare.py` also reads each GUID and value "
        "reference from the FMU's own `modelDescription.xml`), checks every status, and runs the tracking "
        "case (the FMUs' defaults, h = 1 ms) in two call orders: *Gauss-Seidel* (reference `fmi2DoStep` and "
        "get; plant get; controller set 9 inputs, `fmi2DoStep`, get tau; plant set tau, `fmi2DoStep`: the "
        "order of fmpy's and OMSimulator's masters and most hand-written ones) and *the project's order* "
        "(`study/closed_loop.py`: every get and set at t, then every `fmi2DoStep`). Beside them, in the same "
        "binary, *plain C*: the reference sine, the law and one RK4 step of the plant written in C for this "
        "benchmark from `docs/DERIVATION.md`, with the parameters (plant, gains, reference) read at run time "
        "as the FMUs read theirs; the ratios are to it. The same C with the parameters as compile-time "
        "constants is shown for reference: the compiler folds them (a division by I = 1 vanishes, K / T3 is "
        "worked out at compile time), less arithmetic than any parameterised code does. Two more variants "
        "show where the time goes. *Plain C, law first*: plain C with the RK4 step made to wait for the law "
        "(x1 += 0 × tau, which changes no value); in one short loop the CPU otherwise works on the law and "
        "on the plant's sines at once, since those sines do not depend on the torque. *Gauss-Seidel, no "
        "checks*: the Gauss-Seidel loop on the same FMUs' binary built with the feature `unchecked-floor` "
        "(`crates/fmi-exporter/src/fmi2/instance/unchecked_floor.rs`), whose `fmi2GetReal`, `fmi2SetReal` and "
        "`fmi2DoStep` copy values and call the model with no check at all (no instance, state, value "
        "reference, range, finiteness or time check, no unwinding guard): the floor of an FMU step, a "
        "measuring instrument that no `.fmu` carries (the packager refuses to build with the feature). "
        "*Gauss-Seidel, through FMI 3.0*: the same loop through `fmi3InstantiateCoSimulation`, "
        "`fmi3GetFloat64`, `fmi3SetFloat64` and `fmi3DoStep` of the same binaries, which the FMI 3.0 FMUs "
        "carry too (`prepare.py` checks that the files are the same), with the FMI 3.0 FMUs' tokens. "
        f"Each round runs {c_host['steps_per_round']:,} steps of every variant in turn (fresh instances each "
        f"round, instantiation not timed); best and median over {c_host['rounds']} rounds, whose spread shows "
        "how much the shared machine's load hit them (the best round is the least disturbed)."
    )
    say("")
    rows = []
    names = {
        "gauss_seidel": "Gauss-Seidel",
        "project_order": "project's order",
        "plain_c": "plain C -O3",
        "plain_c_constants": "plain C -O3, parameters as constants",
        "plain_c_law_first": "plain C -O3, law first",
        "gauss_seidel_fmi3": "Gauss-Seidel, through FMI 3.0",
        "gauss_seidel_unchecked": "Gauss-Seidel, no checks",
    }
    for key, fmu in laws:
        for variant, v in c_host["controllers"][key].items():
            counted = instructions["controllers"][key][variant] if instructions else None
            rows.append(
                [
                    fmu,
                    names[variant],
                    ns(v["best_ns"]),
                    ns(v["median_ns"]),
                    f"{v['ratio_best']:.2f}×",
                    f"{v['ratio_median']:.2f}×",
                    f"{counted['per_step']:,.0f}" if counted else "–",
                    f"{counted['ratio']:.2f}×" if counted else "–",
                ]
            )
    say(
        table(
            ["controller", "variant", "best", "median", "best / plain C", "median / plain C", "instructions per step", "/ plain C"],
            rows,
        )
    )
    say("")
    if instructions:
        say(
            "Instructions per step: callgrind (" + instructions["valgrind"] + ") counts every instruction executed "
            "inside one variant's loop function (the FMI calls and all below them, libm included) over one round, "
            "divided by its steps: a figure the machine's load cannot move. The times run at a higher rate of "
            "instructions for the FMI layer's bookkeeping than for the arithmetic (which waits on `sin` and "
            "divisions), so the time ratio is below the instruction ratio."
        )
        say("")
    if instructions and "per_step_by_part" in instructions["controllers"]["synergetic"]["gauss_seidel"]:
        parts = list(instructions["controllers"]["synergetic"]["gauss_seidel"]["per_step_by_part"])
        rows = []
        for key, fmu in laws:
            for variant in ("gauss_seidel", "gauss_seidel_unchecked", "plain_c"):
                if variant not in instructions["controllers"][key]:
                    continue
                by_part = instructions["controllers"][key][variant]["per_step_by_part"]
                rows.append([fmu, names[variant]] + [f"{by_part[p]:,.0f}" for p in parts])
        say(
            "Where those instructions go, by the function that executes them (its own instructions, not its "
            "callees'): the C host's loop (for plain C, the whole arithmetic but libm), the FMI layer (the "
            "exported `fmi2*` functions and the `fmi-exporter` crate: checks, state machine, copying values, "
            "keeping and scanning what a step computes), the models (the FMU crate's adapters and the science "
            "of `flexjoint-dynamics`, which the exported functions reach through the model's virtual calls), and "
            "libm (the sines and cosines, the same calls as plain C's):"
        )
        say("")
        say(table(["controller", "variant"] + parts, rows))
        say("")
        say(why_missed(c_host, instructions, laws))
        say("")
    if all("gauss_seidel_fmi3" in c_host["controllers"][key] for key, _ in laws):
        timed = {key: c_host["controllers"][key] for key, _ in laws}

        def fmi3_figures(key: str) -> str:
            v = timed[key]
            extra = v["gauss_seidel_fmi3"]["best_ns"] - v["gauss_seidel"]["best_ns"]
            text = f"{ns(v['gauss_seidel_fmi3']['best_ns'])} ({v['gauss_seidel_fmi3']['ratio_best']:.2f}×, {extra:+.0f} ns"
            if instructions and "gauss_seidel_fmi3" in instructions["controllers"][key]:
                counted = instructions["controllers"][key]
                more = counted["gauss_seidel_fmi3"]["per_step"] - counted["gauss_seidel"]["per_step"]
                text += f", {more:+,.0f} instructions"
            return text + ")"

        say(
            "Through FMI 3.0 the Gauss-Seidel step takes "
            + " and ".join(fmi3_figures(key) for key, _ in laws)
            + " against FMI 2.0's (synergetic and sliding mode), "
            + (
                "with the same final q1"
                if all(v["gauss_seidel_fmi3"]["final_q1"] == v["gauss_seidel"]["final_q1"] for v in timed.values())
                else "**with another final q1**"
            )
            + ": the fmi3 functions check "
            "what FMI 3.0 adds (`nValues`, the outputs of `fmi3DoStep`, the variable `time`) and take the FMI 2.0 "
            "getters' and setters' common case directly, `fmi3DoStep` through `fmi2DoStep`."
        )
        say("")
    syn = c_host["controllers"]["synergetic"]
    say(
        f"The final q1 of the project's order equals plain C's to {sci(abs(syn['project_order']['final_q1'] - syn['plain_c']['final_q1']))} "
        "rad (the same arithmetic in the same order; the last bits differ only by the compilers' choices); "
        "Gauss-Seidel ends elsewhere by design, since its controller already sees the reference at the end of "
        "the step."
    )
    say("")
    say(
        f"First `fmi2Instantiate` in the process (the plant, first in the registry; timed once at the start of "
        f"the run): {c_host['first_instantiate_us']:.0f} µs; the second: {c_host['second_instantiate_us']:.1f} µs. "
        "The first pays for the GUIDs of the models up to the one asked for (each a SHA-256 of its declaration, "
        "a few microseconds: see *Per run* below) and for touching the library's code and data for the first "
        "time; later ones find the GUIDs worked out."
    )
    say("")
    say(reproduce("c_host") + (" Instruction counts: " + reproduce("c_host_instructions")[len("Reproduce: "):] if instructions else ""))
    say("")

    # -- Arithmetic limit ---------------------------------------------------
    say("## The arithmetic limit")
    say("")
    say(reproduce("step_cost", "step_counts"))
    say("")
    say(
        "What a step must compute, counted in two ways that agree: from the code (the plant's right-hand "
        "side `FlexibleJointParams::derivative` has one `sin`; RK4 evaluates it 4 times per sub-step, "
        "n = ceil(h / max_step) sub-steps; both laws evaluate `sin_cos(x1)` once in `TrackingErrors::new`; "
        "the sine reference one `sin_cos`, the constant none), and by `benches/step_counts.rs`, which "
        "defines `sin`, `cos` and `sincos` in its own binary (the static linker binds the crate's libm "
        "calls to them; they count and forward to libm) and drives the crate's exported FMI functions, "
        "and which counts the evaluations of the dynamics on the direct path by wrapping the right-hand "
        "side given to `Rk4::step`."
    )
    say("")
    rows = []
    for r in counts["closed_loop"]:
        sines_expected = 4 * n_sub + 1 + (1 if r["case"] == "tracking" else 0)
        cos_expected = 1 + (1 if r["case"] == "tracking" else 0)
        got = (r["run"]["sines"] / r["steps"], r["run"]["cosines"] / r["steps"])
        agree = round(got[0], 2) == sines_expected and round(got[1], 2) == cos_expected
        rows.append(
            [
                f"closed-loop step, {r['controller']}, {r['case']}",
                f"{r['direct_dynamics_evaluations_per_step']:g}",
                f"{got[0]:.2f}",
                f"{got[1]:.2f}",
                f"{4 * n_sub:g} / {sines_expected:g} / {cos_expected:g}",
                "yes" if agree else "**no**",
            ]
        )
    for r in counts["single_fmu"]:
        c = r["counts"]
        if r["fmu"] == "FlexibleJoint":
            if r["max_step"] != default_max_step and r["h"] != h:
                continue
            expected = 4 * r["substeps"]
            rows.append(
                [
                    f"plant step, h = {ms_text(r['h'])}, max_step = {ms_text(r['max_step'])}",
                    f"{r['direct_dynamics_evaluations']:g}",
                    f"{c['sines_per_op']:.2f}",
                    f"{c['cosines_per_op']:.2f}",
                    f"{expected:g} / {expected:g} / 0",
                    "yes" if round(c["sines_per_op"], 2) == expected and c["cosines"] == 0 else "**no**",
                ]
            )
        else:
            label = (
                f"{r['fmu']}: set 9 inputs + get tau" if r["fmu"].endswith("Controller") else f"{r['fmu']} (sine): step + get 5 outputs"
            )
            rows.append(
                [
                    label,
                    "0",
                    f"{c['sines_per_op']:.2f}",
                    f"{c['cosines_per_op']:.2f}",
                    "0 / 1 / 1",
                    "yes" if round(c["sines_per_op"], 2) == 1 and round(c["cosines_per_op"], 2) == 1 else "**no**",
                ]
            )
    say(
        table(
            ["per operation", "dynamics evaluations (direct)", "sin (FMI path)", "cos (FMI path)", "from the code: eval / sin / cos", "agree"],
            rows,
            "lrrrrl",
        )
    )
    say("")
    unit_rows = [
        ["one evaluation of the dynamics (includes its `sin`)", spread_ns(case["arith.derivative"]["ns"])],
        ["one `sin`", spread_ns(case["arith.sin"]["ns"])],
        ["one `sin_cos`", spread_ns(case["arith.sin_cos"]["ns"])],
    ]
    limit = sum(k * med[name] for k, name in meta["arithmetic_limit"])
    terms = " + ".join(f"{k:g} × {name.split('.')[-1]}" for k, name in meta["arithmetic_limit"])
    unit_rows.append([f"**arithmetic limit of a closed-loop step** (tracking): {terms}", f"**{ns(limit)}**"])
    say(table(["unit (as a dependent chain, like RK4's stages)", "cost"], unit_rows))
    say("")
    rows = []
    for key, fmu in laws:
        rows.append(
            [
                fmu,
                ratio(ratios[f"loop.{key}.direct_over_arithmetic"]),
                ratio(ratios[f"loop.{key}.capi_over_arithmetic"]),
            ]
        )
    rows.append(["plant step alone", ratio(ratios["plant.direct_over_arithmetic"]), "–"])
    say(table(["closed-loop step", "direct Rust / limit", "C API / limit"], rows))
    say("")
    plain = c_host["controllers"]["synergetic"]["plain_c"]
    say(
        "The direct Rust computation takes about the serial sum of these units (below 1: the CPU overlaps the "
        "law, the reference and the RK4 stages, which the serial sum does not). The sum is no floor of the "
        "arithmetic itself: the same arithmetic written in plain C and compiled at -O3 (the C host above, "
        f"another harness and run) takes {ns(plain['median_ns'])} median per synergetic step against direct "
        f"Rust's {ns(med['direct.loop.synergetic'])} here, and the C host compares the FMUs with that."
    )
    say("")

    # -- Allocations ----------------------------------------------------------
    say("## Heap allocations and log messages")
    say("")
    say(reproduce("step_counts"))
    say("")
    say(
        "Counted by a counting `#[global_allocator]` in `benches/step_counts.rs`, which links the crate's "
        "rlib and calls its exported functions (`fmi_exporter::fmi2::api::fmi2DoStep`, ...) through the "
        "same function-pointer table as the timing benchmark: the very code of the `.so`, allocating "
        "through the counter (a dlopened `.so` would use its own allocator). Counting starts right after "
        "`fmi2ExitInitializationMode`, with no warm-up."
    )
    say("")
    rows = []
    for r in counts["closed_loop"]:
        rows.append(
            [
                f"{r['controller']}, {r['case']}",
                f"{r['steps']:.0f}",
                f"{r['run']['allocations'] + r['run']['reallocations']:.0f}",
                f"{r['run']['bytes']:.0f}",
                f"{r['run']['log_messages']:.0f}",
                f"{r['setup']['allocations'] + r['setup']['reallocations']:.0f} ({r['setup']['bytes'] / 1024:.0f} KiB)",
            ]
        )
    say(table(["closed loop", "steps", "allocations", "bytes", "log messages", "setup: allocations"], rows))
    say("")
    controls = {c["name"]: c["counts"] for c in counts["controls"]}
    refused = controls["refused fmi2DoStep (logs an error)"]
    inst = controls["fmi2Instantiate + fmi2FreeInstance"]
    say(
        f"The counters are live: a refused `fmi2DoStep` (wrong communication point) makes "
        f"{refused['allocations']:.0f} allocations and 1 log message (its formatted reason), and one "
        f"`fmi2Instantiate` + `fmi2FreeInstance` of the plant {inst['allocations'] + inst['reallocations']:.0f} "
        "(the instance, its name and tables; the GUIDs are worked out once per process, before counting "
        "starts). The single-FMU loops (every plant setting, each "
        f"controller's set + get, the reference's step + get) make {single_allocations:.0f}."
    )
    say("")

    # -- Whole run ------------------------------------------------------------
    say("## The whole 10 s regulation case")
    say("")
    say(reproduce("step_cost"))
    say("")
    rows = []
    for r in cost["whole_runs"]:
        rows.append(
            [
                r["controller"],
                spread(r["loop_ms"], "ms", 3),
                spread(r["direct_loop_ms"], "ms", 3),
                ratio(r["loop_capi_over_direct"]),
                spread(r["setup_us"], "µs", 0),
                "identical" if r["max_final_state_difference"] == 0 else sci(r["max_final_state_difference"]),
            ]
        )
    say(
        table(
            ["controller", "10,000 steps through the C API", "direct Rust", "ratio", "setup of the 3 FMUs", "final state, C API vs direct"],
            rows,
        )
    )
    say("")
    say(
        f"The case of `study/cases.py`: from (0.3, 0.5, 0.3, 0.5) to the origin with a constant reference, "
        f"10,000 steps of 1 ms, {cost['whole_runs'][0]['runs']:.0f} runs each, the calls of "
        "`study/closed_loop.py`. Its arithmetic is lighter than the tracking case's (no reference sine, and the "
        "state decays to 1e-15 where glibc's sin is quick), so the fixed cost of the calls weighs more in the "
        "ratio. *Setup* is instantiation to the end of initialization of the three FMUs."
    )
    say("")
    rows = []
    for r in cost["per_run"]:
        rows.append(
            [r["model"], f"{r['registry_position']:.0f}", spread(r["instantiate_us"], "µs", 1), spread(r["guid_us"], "µs", 1)]
        )
    say(table(["model", "position in `registry()`", "`fmi2Instantiate` (GUIDs known)", "`fmi2::xml::guid` of it"], rows))
    say("")
    guids = sum(r["guid_us"]["median"] for r in cost["per_run"])
    setup_share = cost["whole_runs"][0]["setup_us"]["median"] / (cost["whole_runs"][0]["loop_ms"]["median"] * 1e3)
    say(
        "Per run, not per step: `fmi2Instantiate` finds the model by its GUID, a SHA-256 of the model's "
        "declaration (`fmi2/guid.rs`); the GUID of each registered model is worked out the first time an "
        "instantiation needs it and kept for the life of the process, so only the first instantiations pay "
        f"it: all four together cost {ns(guids * 1000)} (the last column). The setup of a 10 s run costs "
        f"{100 * setup_share:.0f} % of its loop."
    )
    say("")

    # -- Host cost ------------------------------------------------------------
    say("## Host cost: the same loop under fmpy")
    say("")
    say(reproduce("host_cost"))
    say("")
    rows = []
    for r in host["results"]:
        rows.append(
            [
                r["controller"],
                spread({k: v * 1e3 for k, v in r["loop_s"].items() if k != "n"}, "ms", 1),
                f"{r['fmu_share_s'] * 1e3:.2f} ms ({100 * r['fmu_fraction']:.1f} %)",
                f"{r['host_share_s'] * 1e3:.1f} ms ({100 * r['host_fraction']:.1f} %)",
                f"{r['host_us_per_call']:.2f} µs",
                f"{r['fmi_calls']:,}",
            ]
        )
    say(table(["controller", "fmpy loop, 10,000 steps", "our FMUs", "the host", "host per FMI call", "FMI calls"], rows))
    say("")
    say(
        f"`study/host_cost.py` runs `study.closed_loop.run` (fmpy {host['fmpy']} `FMU2Slave`) on the 10 s "
        f"regulation case, {host['repeats']} adjacent pairs of a 10 s and a 0 s run per controller; the loop "
        "is their difference (extraction, instantiation and teardown cancel). It first counts the calls "
        "fmpy makes in the loop and checks that they are exactly the calls `step_cost` timed; our FMUs' "
        "share is `step_cost`'s C-API time for those 10,000 steps, the host's share the rest (fmpy's "
        "Python wrappers and ctypes, and `closed_loop.py`'s own logging of every step). The FMUs' cost is "
        "what the issue asked of them: small enough that the host's dominates."
    )
    say("")

    # -- Accuracy per cost ----------------------------------------------------
    say("## Accuracy per cost: the plant's solver setting")
    say("")
    say(reproduce("step_cost"))
    say("")
    acc = cost["accuracy"]
    rows = []
    by_h: dict[float, list[dict]] = {}
    for r in acc["rows"]:
        by_h.setdefault(r["h"], []).append(r)
        s = case[r["case"]]["ns"]
        rows.append(
            [
                ms_text(r["h"]),
                ms_text(r["max_step"]) + (" (default)" if r["max_step"] == default_max_step else ""),
                f"{r['substeps']:.0f}",
                spread_ns(s),
                f"{s['median'] / r['h'] / 1000:.0f} µs",
                sci(r["max_error_q1"]),
                sci(r["max_error_state"]),
                "yes" if r["max_error_q1"] < TOLERANCE_Q1 else "no",
            ]
        )
    say(
        table(
            ["h", "max_step", "sub-steps", "`fmi2DoStep` cost", "per simulated second", "max error q1 (rad)", "max error, any state", f"q1 error < {sci(TOLERANCE_Q1)} rad"],
            rows,
        )
    )
    say("")
    say(
        f"Error: 10 s of free motion from (0.3, 0.5, 0.3, 0.5) through the C API, the largest deviation at "
        f"any communication point from RK4 at a {acc['reference_dt'] * 1e6:g} µs step, whose own error "
        f"(bounded by comparing it with RK4 at {acc['check_dt'] * 1e6:g} µs: err ≈ difference / 15) is below "
        f"{sci(acc['reference_error_bound_state'])}. Inputs are held over a step, so the error depends on "
        f"the sub-step alone (rows with equal sub-steps agree whatever h) and falls as its fourth power. "
        f"The tolerance column is the plant test's (`fmu-tests/test_flexible_joint.py`: {sci(TOLERANCE_Q1)} rad "
        "on q1 over 10 s)."
    )
    say("")
    default_row = next(r for r in acc["rows"] if r["h"] == h and r["max_step"] == default_max_step)
    half_row = next((r for r in acc["rows"] if r["h"] == h and r["max_step"] == default_max_step / 2), None)
    verdict = []
    for step, rs in sorted(by_h.items()):
        default = next((r for r in rs if r["max_step"] == default_max_step), None)
        passing = [r for r in rs if r["max_error_q1"] < TOLERANCE_Q1]
        cheapest = min(passing, key=lambda r: med[r["case"]]) if passing else None
        if default is None or cheapest is None:
            continue
        if default["substeps"] == min(r["substeps"] for r in rs):
            verdict.append(
                f"at h = {ms_text(step)} the default is already the cheapest setting (one sub-step; no larger "
                f"max_step is cheaper) and its q1 error, {sci(default['max_error_q1'])} rad, is "
                f"{TOLERANCE_Q1 / default['max_error_q1']:.0f}× inside the tolerance"
            )
        else:
            verdict.append(
                f"at h = {ms_text(step)} the default takes {default['substeps']:.0f} sub-steps "
                f"({ns(med[default['case']])} per step, error {sci(default['max_error_q1'])} rad); the cheapest "
                f"setting inside the tolerance is max_step = {ms_text(cheapest['max_step'])} "
                f"({ns(med[cheapest['case']])}, error {sci(cheapest['max_error_q1'])} rad), "
                f"{med[default['case']] / med[cheapest['case']]:.1f}× cheaper"
            )
    say(
        f"**The default max_step = {ms_text(default_max_step)} is supported**: "
        + "; ".join(verdict)
        + f". The default holds the error at {sci(default_row['max_error_q1'])} rad whatever step a host "
        f"takes, for about {med[main_plant] / default_max_step / 1000:.0f} µs of plant per simulated second; a "
        "host with a large step that can live with the test's tolerance may raise max_step (a tunable "
        "parameter) and save the factor above."
        + (
            f" Halving the default would buy nothing the tests or the controllers can see: the error falls "
            f"{default_row['max_error_q1'] / half_row['max_error_q1']:.0f}× to {sci(half_row['max_error_q1'])} rad "
            f"and the cost per step rises {med[half_row['case']] / med[default_row['case']]:.1f}×."
            if half_row
            else ""
        )
    )
    say("")

    # -- Method ---------------------------------------------------------------
    # Its own section (and module), so that it merges with changes to the rest.
    out.extend(error_control_report.section(args.dir))

    say("## Method and choices")
    say("")
    say(
        "- **Harness: hand-written, not criterion.** When the harness was chosen, a clean build of criterion "
        "0.8 on this machine compiled 54 crates in about 100 s, a third of the 5-minute budget before "
        "measuring anything. More to "
        "the point, the targets are ratios that must be measured *in one run so that noise cancels*: "
        "criterion measures one benchmark after another, so a noisy neighbour during one of them skews a "
        "ratio, and its statistics are per benchmark. `benches/step_cost.rs` calibrates "
        f"each benchmark to a batch of about {meta['batch_target_ns'] / 1000:.0f} µs, then runs "
        f"{meta['rounds']:.0f} rounds (after {meta['warmup_rounds']:.0f} unrecorded ones), each one batch of "
        "every benchmark starting at a rotating position; the two sides of a ratio are sampled within "
        f"milliseconds of each other, and the ratio is taken per round. The whole timing took "
        f"{meta['total_seconds']:.0f} s."
    )
    say(
        "- **The logger.** `fmi2CallbackLogger` is variadic. Stable Rust can call variadic C functions but "
        "not define one (`c_variadic` is unstable), and handing the FMU a non-variadic Rust function "
        "transmuted to the variadic type is undefined behaviour in Rust's terms, even though the x86_64 SysV "
        "ABI passes the named arguments identically and such a callee would work in practice. The sound "
        "option is a real C function: `crates/fmi2-host/src/logger.c`, compiled by the `cc` crate in the "
        "build script of the workspace's dev-only FMI host (`crates/fmi2-host`, which the tests and the "
        "memory-check example use too). It formats the message, hands it to the instance's log (and, "
        "for the benchmarks, to stderr) and counts, which is how the log-message counts above are taken."
    )
    say(
        "- **GUIDs** come from the crate: `fmi_exporter::fmi2::xml::guid(spec)` for each "
        "`flexjoint_fmu::registry()` entry, computed once by the benchmark before any measurement; value "
        "references are looked up by name in the crate's declarations, as a host reads them from the XML. "
        "A NULL from `fmi2Instantiate` (a library older than the crate) stops the benchmark."
    )
    say(
        "- **Two binaries.** `step_cost` times and instruments nothing; `step_counts` counts and times "
        "nothing, so neither the counting allocator nor the counting `sin` touches a timed figure."
    )
    say(
        "- **What noise remains.** The machine is shared (load average above); single samples are hit by "
        "other processes and timer interrupts, which the p90 shows and the median ignores. Rerun "
        "`scripts/bench` to see the run-to-run spread; the ratios move less than the absolute figures."
    )
    say("")

    text = "\n".join(out)
    args.output.write_text(text)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
