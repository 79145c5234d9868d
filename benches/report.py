"""Writes BENCHMARKS.md from what scripts/bench measured.

Inputs, in --dir (target/bench): step_counts.json (benches/step_counts.rs),
step_cost.json (benches/step_cost.rs), host_cost.json (study/host_cost.py),
c_host.json (benches/c_host/closed_loop_cost.c), if perf and valgrind were
available perf-loop.txt and c_host_instructions.json (benches/c_host/instructions.py),
and for the error-controlled plant's section (benches/error_control_report.py)
error_control.json (benches/error_control_cost.rs) and error_control_accuracy.json
(study/error_control.py). Every figure in BENCHMARKS.md
comes from these files or from the machine; the prose around them is in
BENCHMARKS.md.in (string.Template placeholders, one function per section here).
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import platform
import re
import string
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
        "cargo build --release -p flexjoint-dynamics --example direct_loop && "
        ".venv/bin/python benches/c_host/instructions.py target/bench/closed_loop_cost target/bench/c_host "
        "target/bench/c_host_instructions.json target/bench/c_host_unchecked --direct target/release/examples/direct_loop"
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


# ---------------------------------------------------------------------------
# The figures: one function per section of benches/BENCHMARKS.md.in, each
# returning the values of that section's placeholders. An optional paragraph
# is "" when its data is missing; render() then drops the blank lines it
# leaves.

TEMPLATE = Path(__file__).resolve().parent / "BENCHMARKS.md.in"
LAWS = [("synergetic", "SynergeticController"), ("sliding_mode", "SlidingModeController")]


class Data:
    """What scripts/bench wrote to --dir, and the views of it the sections share."""

    def __init__(self, directory: Path, seconds: int | None):
        def read(name: str) -> dict:
            return json.loads((directory / name).read_text())

        self.dir, self.seconds = directory, seconds
        self.counts, self.cost, self.host, self.c_host = (
            read(n) for n in ("step_counts.json", "step_cost.json", "host_cost.json", "c_host.json")
        )
        direct_path = directory / "direct_loop.json"  # crates/flexjoint-dynamics/examples/direct_loop.rs, timed
        self.direct_loop = json.loads(direct_path.read_text()) if direct_path.exists() else None
        instructions_path = directory / "c_host_instructions.json"
        self.instructions = json.loads(instructions_path.read_text()) if instructions_path.exists() else None
        self.perf = perf_categories(directory / "perf-loop.txt")
        batches_path = directory / "robustness_bench.json"  # study/robustness/bench.py, which scripts/bench runs
        self.batches = json.loads(batches_path.read_text()) if batches_path.exists() else None
        self.meta = self.cost["meta"]
        self.case = {c["name"]: c for c in self.cost["cases"]}
        self.med = {name: c["ns"]["median"] for name, c in self.case.items()}
        self.ratios = {r["name"]: r["summary"] for r in self.cost["ratios"]}
        self.h = self.meta["h"]
        self.default_max_step = self.meta["default_max_step"]
        self.n_sub = self.meta["substeps_at_default"]
        self.main_plant = next(
            r["case"] for r in self.cost["accuracy"]["rows"] if r["h"] == self.h and r["max_step"] == self.default_max_step
        )
        closed_loop = self.counts["closed_loop"]
        self.allocations = sum(r["run"]["allocations"] + r["run"]["reallocations"] for r in closed_loop)
        self.single_allocations = sum(
            r["counts"]["allocations"] + r["counts"]["reallocations"] for r in self.counts["single_fmu"]
        )
        self.messages = sum(r["run"]["log_messages"] for r in closed_loop)
        self.overhead = {key: self.med[f"capi.loop.{key}"] - self.med[f"direct.loop.{key}"] for key, _ in LAWS}


def commands() -> dict:
    return {f"cmd_{key}": f"`{text}`" for key, text in COMMANDS.items()}


def header_and_machine(d: Data) -> dict:
    took = ""
    if d.seconds is not None:
        minutes, seconds = divmod(d.seconds, 60)
        took = f" This run took {f'{minutes} min ' if minutes else ''}{seconds} s."
    m = machine()
    load = (
        f"{d.meta['loadavg_start'].split()[0]} at the start of `step_cost`, {d.meta['loadavg_end'].split()[0]} at its "
        f"end; {d.c_host['loadavg_start']:.2f} and {d.c_host['loadavg_end']:.2f} around the C host's run"
    )
    rows = [
        ["nproc", m["nproc"]],
        ["CPU (/proc/cpuinfo)", m["cpu"] + (f", {m['mhz']:.0f} MHz" if m["mhz"] else "")],
        ["rustc", m["rustc"]],
        ["kernel", m["kernel"]],
        ["Python, fmpy", f"{d.host['python']}, fmpy {d.host['fmpy']}"],
        ["commit", m["commit"]],
        ["date", m["date"]],
        ["1-min load average (2 cores shared with other work)", load],
    ]
    quick = "> **Quick run** (`scripts/bench --quick`): few samples; the figures are indicative only."
    return {"quick_note": quick if d.meta["quick"] else "", "took": took, "machine_table": table(["", ""], rows, "ll")}


def target_rows(d: Data) -> tuple[list[list[str]], bool]:
    """The targets' rows, and whether every 2x-direct-Rust target is met."""
    med, ratios, case, c_host = d.med, d.ratios, d.case, d.c_host
    rows, verdicts = [], []
    for key, fmu in LAWS:
        r = ratios[f"loop.{key}.capi_over_direct"]
        met = r["median"] <= 2.0
        excess = med[f"capi.loop.{key}"] - 2 * med[f"direct.loop.{key}"]
        missed = f"**missed** by {100 * (r['median'] / 2 - 1):.0f} % ({ns(excess)} per step too many)"
        rows.append([f"closed-loop step through the C API ≤ 2× direct Rust ({fmu})", ratio(r), "met" if met else missed])
        verdicts.append(met)
    for key, fmu in LAWS:
        s = case[f"capi.loop.{key}"]["ns"]
        met = s["median"] < 1000 and s["p90"] < 1000
        rows.append([f"closed-loop step through the C API < 1 µs ({fmu})", spread_ns(s),
                     f"met, {1000 / s['median']:.1f}× below" if met else "**missed**"])
    for r in d.cost["whole_runs"]:
        q = r["loop_capi_over_direct"]
        rows.append([f"the same, over the whole 10 s regulation run ({r['controller']})", ratio(q),
                     "met" if q["median"] <= 2 else f"**missed** by {100 * (q['median'] / 2 - 1):.0f} %"])
    orders = [("gauss_seidel", "Gauss-Seidel order"), ("project_order", "the project's order")]
    for key, fmu in LAWS:
        variants = c_host["controllers"][key]
        for order, label in orders:
            best = variants[order]["ratio_best"]
            excess = variants[order]["best_ns"] - C_HOST_TARGET * variants["plain_c"]["best_ns"]
            floor = variants.get("gauss_seidel_unchecked") if order == "gauss_seidel" else None
            missed = f"**missed** by {100 * (best / C_HOST_TARGET - 1):.0f} % ({ns(excess)} per step too many)"
            if floor:
                missed += f"; the same loop without any check: {floor['ratio_best']:.2f}×"
            rows.append([
                f"closed-loop step from a C host, {label}, ≤ {C_HOST_TARGET:g}× the same arithmetic in plain C -O3 ({fmu})",
                f"{best:.2f}× (best of {c_host['rounds']} rounds: {ns(variants[order]['best_ns'])} vs "
                f"{ns(variants['plain_c']['best_ns'])}; medians {variants[order]['ratio_median']:.2f}×)",
                "met" if best <= C_HOST_TARGET else missed,
            ])
    steps_counted = sum(r["steps"] for r in d.counts["closed_loop"])
    rows.append([
        "no heap allocation on the step path after initialization",
        f"{d.allocations:.0f} allocations in {steps_counted:,.0f} closed-loop steps "
        f"({len(d.counts['closed_loop'])} runs); {d.single_allocations:.0f} in the single-FMU loops",
        "met" if d.allocations == 0 and d.single_allocations == 0 else "**missed**",
    ])
    return rows, all(verdicts)


def step_path(d: Data) -> str:
    """Log messages, locks and allocations on the step path."""
    sync = sync_primitives()
    if not sync:
        locks = ("the FMU's code holds no lock (a search for `Mutex`, `RwLock`, `Once*`, `Lazy*`, atomics, "
                 "`thread_local` and `static mut` finds none)")
    else:
        only_guids = all("guids" in hit.lower() for hit in sync)
        locks = ("the FMU's code has synchronization primitives at " + ", ".join(sync)
                 + (" (the once-per-process GUID table, which only `fmi2Instantiate` reads)" if only_guids
                    else " (check whether the step path takes them)"))
    return (f"Log messages on the step path: {d.messages:.0f} in those steps"
            + (", so nothing is formatted there" if d.messages == 0 else "") + f"; {locks}"
            + (", and with no allocation the allocator's locks are never taken." if d.allocations == 0 else "."))


def why_2x_missed(d: Data) -> str:
    med, ratios = d.med, d.ratios
    set1, set9 = med["capi.call.plant_set_tau"], med["capi.call.controller_set9"]
    get1, get4 = med["capi.call.plant_get1"], med["capi.call.plant_get4"]
    set_value, get_value = (set9 - set1) / 8, (get4 - get1) / 3
    values = {k: int(v) for k, v in d.meta["values_per_step"]["synergetic"].items()}
    per_value_total = values["set"] * set_value + values["get"] * get_value
    needed = max(d.overhead["synergetic"] - med["direct.loop.synergetic"], 0)
    shares = perf_shares(d.dir / "perf-loop.txt")
    out_of_line = [(name, shares[name]) for name in ("Instance::lookup", "Variable::check") if shares.get(name, 0) >= 1]
    profile = (
        " The profile shows the per-value helpers as functions of their own, called once per value and not "
        "inlined (they carry the formatting of their error messages): "
        + ", ".join(f"`{name}` {share:.1f} %" for name, share in out_of_line)
        + f" of the step, about {ns(sum(sh for _, sh in out_of_line) / 100 * med['capi.loop.synergetic'])}."
        if out_of_line else ""
    )
    clean = d.allocations == 0 and d.messages == 0 and not sync_primitives()
    return (
        f"**Why the 2× target is missed.** The arithmetic of a closed-loop step takes "
        f"{ns(med['direct.loop.synergetic'])} (synergetic) and the FMI layer adds {ns(d.overhead['synergetic'])} to it: "
        + ("not allocation, locking or formatting, but " if clean else "")
        + f"the bookkeeping of eight calls that move {values['set'] + values['get']} values. By the single-call "
        f"figures below, `fmi2SetReal` costs about {ns(set_value)} per value beyond {ns(set1 - set_value)} per call, "
        f"and `fmi2GetReal` {ns(get_value)} per value beyond {ns(get1 - get_value)} per call: {values['set']} values "
        f"set and {values['get']} read make about {ns(per_value_total)} of the overhead, the controller's 9 inputs "
        f"alone {ns(set9)}. Each value is looked up, type-checked, checked against the state machine and against "
        "its declared range, then stored."
        + profile
        + f" The plant's `fmi2DoStep` itself takes {ratios['plant.capi_over_direct']['median']:.2f}× the direct "
        f"RK4 step. To meet 2× the layer has to lose about {ns(needed)} per step, most of what the values cost."
    )


def targets(d: Data) -> dict:
    rows, all_met = target_rows(d)
    return {"targets_table": table(["target", "measured", "verdict"], rows, "lrl"), "step_path": step_path(d),
            "why_2x_missed": "" if all_met else why_2x_missed(d)}


def cost_per_step(d: Data) -> dict:
    case, ratios = d.case, d.ratios
    rows = [["plant `fmi2DoStep`, h = 1 ms, default max_step", spread_ns(case[d.main_plant]["ns"]),
             spread_ns(case["direct.plant.step"]["ns"]), ratio(ratios["plant.capi_over_direct"])]]
    for key, fmu in LAWS:
        rows.append([f"{fmu}: `fmi2SetReal` of 9 inputs + `fmi2GetReal` of tau",
                     spread_ns(case[f"capi.{key}.set9_get_tau"]["ns"]), spread_ns(case[f"direct.{key}.law"]["ns"]),
                     ratio(ratios[f"{key}.capi_over_direct"])])
    rows.append(["Reference (sine): `fmi2DoStep` + `fmi2GetReal` of its 5 outputs",
                 spread_ns(case["capi.reference.step_get5"]["ns"]), spread_ns(case["direct.reference.sample"]["ns"]),
                 ratio(ratios["reference.capi_over_direct"])])
    for key, fmu in LAWS:
        rows.append([f"**closed-loop step**, {fmu} (tracking case)", spread_ns(case[f"capi.loop.{key}"]["ns"]),
                     spread_ns(case[f"direct.loop.{key}"]["ns"]), ratio(ratios[f"loop.{key}.capi_over_direct"])])
    return {"cost_table": table(["what", "through the C API", "direct Rust", "C API / direct"], rows)}


def overhead(d: Data) -> dict:
    case, med = d.case, d.med
    rows = [
        ["FlexibleJoint `fmi2GetReal` of q1", spread_ns(case["capi.call.plant_get1"]["ns"])],
        ["FlexibleJoint `fmi2GetReal` of q1..dq2", spread_ns(case["capi.call.plant_get4"]["ns"])],
        ["FlexibleJoint `fmi2SetReal` of tau", spread_ns(case["capi.call.plant_set_tau"]["ns"])],
        ["SynergeticController `fmi2SetReal` of its 9 inputs", spread_ns(case["capi.call.controller_set9"]["ns"])],
        ["plant `fmi2DoStep` less the direct RK4 step", ns(med[d.main_plant] - med["direct.plant.step"])],
        ["synergetic set 9 + get tau less the law", ns(med["capi.synergetic.set9_get_tau"] - med["direct.synergetic.law"])],
        ["reference step + get 5 less `Trajectory::sample`",
         ns(med["capi.reference.step_get5"] - med["direct.reference.sample"])],
        ["**closed-loop step less the direct step** (synergetic)", f"**{ns(d.overhead['synergetic'])}**"],
    ]
    if d.perf:
        loop_ns = med["capi.loop.synergetic"]
        profile_rows = []
        for name, share, items in d.perf:
            top = ", ".join(f"`{short(symbol)}` {p:.1f} %" for p, symbol in items[:4] if p >= 0.1)
            profile_rows.append([name, f"{share:.1f} %", ns(share / 100 * loop_ns), top])
        profile = ("Profile of the closed-loop step through the C API (synergetic, tracking), by `perf record` at "
                   "~5 kHz over 10,000 rounds; the ns column spreads the median step cost over the shares:\n\n"
                   + table(["part", "share", "≈ per step", "largest symbols"], profile_rows, "lrrl"))
    else:
        profile = "(perf was not available on this machine: no profile.)"
    return {"overhead_table": table(["single calls, through the C API", "cost"], rows), "profile": profile}


VARIANT_NAMES = {
    "gauss_seidel": "Gauss-Seidel",
    "project_order": "project's order",
    "plain_c": "plain C -O3",
    "plain_c_constants": "plain C -O3, parameters as constants",
    "plain_c_law_first": "plain C -O3, law first",
    "gauss_seidel_fmi3": "Gauss-Seidel, through FMI 3.0",
    "gauss_seidel_unchecked": "Gauss-Seidel, no checks",
    "direct_rust": "direct Rust, no FMI",
}


def c_host_table(d: Data) -> str:
    rows = []
    for key, fmu in LAWS:
        for variant, v in d.c_host["controllers"][key].items():
            counted = d.instructions["controllers"][key][variant] if d.instructions else None
            rows.append([fmu, VARIANT_NAMES[variant], ns(v["best_ns"]), ns(v["median_ns"]), f"{v['ratio_best']:.2f}×",
                         f"{v['ratio_median']:.2f}×", f"{counted['per_step']:,.0f}" if counted else "–",
                         f"{counted['ratio']:.2f}×" if counted else "–"])
    return table(["controller", "variant", "best", "median", "best / plain C", "median / plain C",
                  "instructions per step", "/ plain C"], rows)


def instruction_parts(d: Data) -> str:
    """Where the counted instructions go, and why 1.5x is missed."""
    if not (d.instructions and "per_step_by_part" in d.instructions["controllers"]["synergetic"]["gauss_seidel"]):
        return ""
    parts = list(d.instructions["controllers"]["synergetic"]["gauss_seidel"]["per_step_by_part"])
    rows = []
    for key, fmu in LAWS:
        for variant in ("gauss_seidel", "gauss_seidel_unchecked", "direct_rust", "plain_c"):
            if variant in d.instructions["controllers"][key]:
                by_part = d.instructions["controllers"][key][variant]["per_step_by_part"]
                rows.append([fmu, VARIANT_NAMES[variant]] + [f"{by_part[p]:,.0f}" for p in parts])
    return (
        "Where those instructions go, by the function that executes them (its own instructions, not its callees'): "
        "the C host's loop (for plain C, the whole arithmetic but libm), the FMI layer (the exported `fmi2*` "
        "functions and the `fmi-exporter` crate: checks, state machine, copying values, keeping and scanning what a "
        "step computes), the models (the FMU crate's adapters and the science of `flexjoint-dynamics`, which the "
        "exported functions reach through the model's virtual calls), and libm (the sines and cosines, the same "
        "calls as plain C's):\n\n" + table(["controller", "variant"] + parts, rows) + "\n\n"
        + why_missed(d.c_host, d.instructions, LAWS)
        + science_alone(d)
    )


def science_alone(d: Data) -> str:
    """The closed loop in the science crate's Rust without FMI, beside plain
    C: what the arithmetic of flexjoint-dynamics costs by itself."""
    counted = {key: d.instructions["controllers"][key] for key, _ in LAWS}
    if not all("direct_rust" in v for v in counted.values()):
        return ""

    def each(text) -> str:
        return " and ".join(text(key) for key, _ in LAWS)

    own = {key: v["direct_rust"]["per_step_by_part"] for key, v in counted.items()}
    plain = {key: v["plain_c"]["per_step_by_part"] for key, v in counted.items()}
    text = (
        "\n\n**The science alone.** The same closed loop in the Rust of `flexjoint-dynamics` without FMI "
        "(`crates/flexjoint-dynamics/examples/direct_loop.rs`: the crate's `Trajectory::sample`, the law's `compute` "
        "and `Rk4::step` in one loop, as plain C has them, the parameters run-time values) executes "
        + each(lambda k: f"{counted[k]['direct_rust']['per_step']:,.0f}")
        + " instructions per step (synergetic and sliding mode), "
        + each(lambda k: f"{counted[k]['direct_rust']['ratio']:.2f}×")
        + " plain C's: its own code "
        + each(lambda k: f"{own[k]['host loop']:,.0f}")
        + " against plain C's "
        + each(lambda k: f"{plain[k]['host loop']:,.0f}")
        + " (the same arithmetic and the same spills around the libm calls; what is more is LLVM's packing of pairs "
        "of values into vector registers, which GCC's plain C does without, and the compares and branches of RK4's "
        "finiteness check, its sub-step loop and the law's and the trajectory's variants), libm "
        + each(lambda k: f"{own[k]['libm and libc']:,.0f}")
        + " against "
        + each(lambda k: f"{plain[k]['libm and libc']:,.0f}")
        + " (the same sines; the reference's `sin_cos` is glibc's `sincos`, where plain C's compiler calls `sin` "
        "and `cos`)"
    )
    if d.direct_loop:
        timed = {key: d.c_host["controllers"][key]["plain_c"] for key, _ in LAWS}
        same = all(d.direct_loop[k]["final_q1"] == timed[k]["final_q1"] for k, _ in LAWS)
        text += (
            f". Timed in a process of its own after the C host's (best of {d.direct_loop['synergetic']['rounds']} "
            f"rounds of {d.direct_loop['synergetic']['steps']:,} steps): "
            + each(lambda k: f"{ns(d.direct_loop[k]['best_ns'])} ({d.direct_loop[k]['best_ns'] / timed[k]['best_ns']:.2f}×)")
            + " the C host's plain C best above, a ratio between two runs that this shared machine's speed moves "
            "between them (the instruction counts are the figures that compare), "
            + ("with the same final q1 to the last bit" if same else "**with another final q1 than plain C's**")
        )
    models = counted["synergetic"]["gauss_seidel"]["per_step_by_part"]["models"]
    return text + (
        ". So the science is not where the FMUs' step loses most: the models' "
        f"{models:,.0f} instructions (synergetic) against the science's {own['synergetic']['host loop']:,.0f} are the "
        "adapters between the value store and the laws (reading the inputs and parameters by index, writing every "
        "output, the plant's choice of solver, the sampled controller's wrapper) and the split of one loop into "
        "separate calls, which spill every live value around each call (docs/STEP_COST.md: by function and by "
        "instruction class, and the next steps)."
    )


def fmi3(d: Data) -> str:
    if not all("gauss_seidel_fmi3" in d.c_host["controllers"][key] for key, _ in LAWS):
        return ""
    timed = {key: d.c_host["controllers"][key] for key, _ in LAWS}

    def figures(key: str) -> str:
        v = timed[key]
        extra = v["gauss_seidel_fmi3"]["best_ns"] - v["gauss_seidel"]["best_ns"]
        text = f"{ns(v['gauss_seidel_fmi3']['best_ns'])} ({v['gauss_seidel_fmi3']['ratio_best']:.2f}×, {extra:+.0f} ns"
        if d.instructions and "gauss_seidel_fmi3" in d.instructions["controllers"][key]:
            counted = d.instructions["controllers"][key]
            text += f", {counted['gauss_seidel_fmi3']['per_step'] - counted['gauss_seidel']['per_step']:+,.0f} instructions"
        return text + ")"

    same = all(v["gauss_seidel_fmi3"]["final_q1"] == v["gauss_seidel"]["final_q1"] for v in timed.values())
    return ("Through FMI 3.0 the Gauss-Seidel step takes " + " and ".join(figures(key) for key, _ in LAWS)
            + " against FMI 2.0's (synergetic and sliding mode), "
            + ("with the same final q1" if same else "**with another final q1**")
            + ": the fmi3 functions check what FMI 3.0 adds (`nValues`, the outputs of `fmi3DoStep`, the variable "
            "`time`) and take the FMI 2.0 getters' and setters' common case directly, `fmi3DoStep` through `fmi2DoStep`.")


def c_host(d: Data) -> dict:
    c, syn = d.c_host, d.c_host["controllers"]["synergetic"]
    instructions_note = (
        "Instructions per step: callgrind (" + d.instructions["valgrind"] + ") counts every instruction executed "
        "inside one variant's loop function (the FMI calls and all below them, libm included) over one round, "
        "divided by its steps: a figure the machine's load cannot move. The times run at a higher rate of "
        "instructions for the FMI layer's bookkeeping than for the arithmetic (which waits on `sin` and "
        "divisions), so the time ratio is below the instruction ratio." if d.instructions else ""
    )
    counts = " Instruction counts: " + reproduce("c_host_instructions")[len("Reproduce: "):] if d.instructions else ""
    return {
        "c_host_steps": f"{c['steps_per_round']:,}",
        "c_host_rounds": str(c["rounds"]),
        "c_host_table": c_host_table(d),
        "instructions_note": instructions_note,
        "instruction_parts": instruction_parts(d),
        "fmi3": fmi3(d),
        "project_q1_difference": sci(abs(syn["project_order"]["final_q1"] - syn["plain_c"]["final_q1"])),
        "first_instantiate": f"{c['first_instantiate_us']:.0f}",
        "second_instantiate": f"{c['second_instantiate_us']:.1f}",
        "c_host_reproduce": reproduce("c_host") + counts,
    }


def count_rows(d: Data) -> list[list[str]]:
    """Dynamics evaluations, sines and cosines per operation, against the code."""
    rows = []
    for r in d.counts["closed_loop"]:
        sines_expected = 4 * d.n_sub + 1 + (1 if r["case"] == "tracking" else 0)
        cos_expected = 1 + (1 if r["case"] == "tracking" else 0)
        got = (r["run"]["sines"] / r["steps"], r["run"]["cosines"] / r["steps"])
        agree = round(got[0], 2) == sines_expected and round(got[1], 2) == cos_expected
        rows.append([f"closed-loop step, {r['controller']}, {r['case']}", f"{r['direct_dynamics_evaluations_per_step']:g}",
                     f"{got[0]:.2f}", f"{got[1]:.2f}", f"{4 * d.n_sub:g} / {sines_expected:g} / {cos_expected:g}",
                     "yes" if agree else "**no**"])
    for r in d.counts["single_fmu"]:
        c = r["counts"]
        if r["fmu"] == "FlexibleJoint":
            if r["max_step"] != d.default_max_step and r["h"] != d.h:
                continue
            expected = 4 * r["substeps"]
            rows.append([f"plant step, h = {ms_text(r['h'])}, max_step = {ms_text(r['max_step'])}",
                         f"{r['direct_dynamics_evaluations']:g}", f"{c['sines_per_op']:.2f}", f"{c['cosines_per_op']:.2f}",
                         f"{expected:g} / {expected:g} / 0",
                         "yes" if round(c["sines_per_op"], 2) == expected and c["cosines"] == 0 else "**no**"])
        else:
            label = (f"{r['fmu']}: set 9 inputs + get tau" if r["fmu"].endswith("Controller")
                     else f"{r['fmu']} (sine): step + get 5 outputs")
            rows.append([label, "0", f"{c['sines_per_op']:.2f}", f"{c['cosines_per_op']:.2f}", "0 / 1 / 1",
                         "yes" if round(c["sines_per_op"], 2) == 1 and round(c["cosines_per_op"], 2) == 1 else "**no**"])
    return rows


def arithmetic_limit(d: Data) -> dict:
    case, med, ratios = d.case, d.med, d.ratios
    unit_rows = [
        ["one evaluation of the dynamics (includes its `sin`)", spread_ns(case["arith.derivative"]["ns"])],
        ["one `sin`", spread_ns(case["arith.sin"]["ns"])],
        ["one `sin_cos`", spread_ns(case["arith.sin_cos"]["ns"])],
    ]
    limit = sum(k * med[name] for k, name in d.meta["arithmetic_limit"])
    terms = " + ".join(f"{k:g} × {name.split('.')[-1]}" for k, name in d.meta["arithmetic_limit"])
    unit_rows.append([f"**arithmetic limit of a closed-loop step** (tracking): {terms}", f"**{ns(limit)}**"])
    limit_rows = [[fmu, ratio(ratios[f"loop.{key}.direct_over_arithmetic"]), ratio(ratios[f"loop.{key}.capi_over_arithmetic"])]
                  for key, fmu in LAWS]
    limit_rows.append(["plant step alone", ratio(ratios["plant.direct_over_arithmetic"]), "–"])
    return {
        "counts_table": table(["per operation", "dynamics evaluations (direct)", "sin (FMI path)", "cos (FMI path)",
                               "from the code: eval / sin / cos", "agree"], count_rows(d), "lrrrrl"),
        "units_table": table(["unit (as a dependent chain, like RK4's stages)", "cost"], unit_rows),
        "limit_table": table(["closed-loop step", "direct Rust / limit", "C API / limit"], limit_rows),
        "plain_c_median": ns(d.c_host["controllers"]["synergetic"]["plain_c"]["median_ns"]),
        "direct_synergetic": ns(med["direct.loop.synergetic"]),
    }


def allocations(d: Data) -> dict:
    rows = [[f"{r['controller']}, {r['case']}", f"{r['steps']:.0f}",
             f"{r['run']['allocations'] + r['run']['reallocations']:.0f}", f"{r['run']['bytes']:.0f}",
             f"{r['run']['log_messages']:.0f}",
             f"{r['setup']['allocations'] + r['setup']['reallocations']:.0f} ({r['setup']['bytes'] / 1024:.0f} KiB)"]
            for r in d.counts["closed_loop"]]
    controls = {c["name"]: c["counts"] for c in d.counts["controls"]}
    refused = controls["refused fmi2DoStep (logs an error)"]
    inst = controls["fmi2Instantiate + fmi2FreeInstance"]
    return {
        "allocations_table": table(["closed loop", "steps", "allocations", "bytes", "log messages", "setup: allocations"],
                                   rows),
        "refused_allocations": f"{refused['allocations']:.0f}",
        "instance_allocations": f"{inst['allocations'] + inst['reallocations']:.0f}",
        "single_allocations": f"{d.single_allocations:.0f}",
    }


def whole_runs(d: Data) -> dict:
    runs = d.cost["whole_runs"]
    rows = [[r["controller"], spread(r["loop_ms"], "ms", 3), spread(r["direct_loop_ms"], "ms", 3),
             ratio(r["loop_capi_over_direct"]), spread(r["setup_us"], "µs", 0),
             "identical" if r["max_final_state_difference"] == 0 else sci(r["max_final_state_difference"])]
            for r in runs]
    per_run = [[r["model"], f"{r['registry_position']:.0f}", spread(r["instantiate_us"], "µs", 1),
                spread(r["guid_us"], "µs", 1)] for r in d.cost["per_run"]]
    guids = sum(r["guid_us"]["median"] for r in d.cost["per_run"])
    setup_share = runs[0]["setup_us"]["median"] / (runs[0]["loop_ms"]["median"] * 1e3)
    return {
        "whole_runs_table": table(["controller", "10,000 steps through the C API", "direct Rust", "ratio",
                                   "setup of the 3 FMUs", "final state, C API vs direct"], rows),
        "whole_runs": f"{runs[0]['runs']:.0f}",
        "per_run_table": table(["model", "position in `registry()`", "`fmi2Instantiate` (GUIDs known)",
                                "`fmi2::xml::guid` of it"], per_run),
        "guids": ns(guids * 1000),
        "setup_share": f"{100 * setup_share:.0f}",
    }


def host_cost(d: Data) -> dict:
    rows = [[r["controller"], spread({k: v * 1e3 for k, v in r["loop_s"].items() if k != "n"}, "ms", 1),
             f"{r['fmu_share_s'] * 1e3:.2f} ms ({100 * r['fmu_fraction']:.1f} %)",
             f"{r['host_share_s'] * 1e3:.1f} ms ({100 * r['host_fraction']:.1f} %)", f"{r['host_us_per_call']:.2f} µs",
             f"{r['fmi_calls']:,}"] for r in d.host["results"]]
    return {
        "host_table": table(["controller", "fmpy loop, 10,000 steps", "our FMUs", "the host", "host per FMI call",
                             "FMI calls"], rows),
        "fmpy": d.host["fmpy"],
        "host_repeats": str(d.host["repeats"]),
    }


def max_step_verdict(d: Data, by_h: dict[float, list[dict]]) -> str:
    """Whether the default max_step is the right one, per communication step."""
    med, default_max_step, acc = d.med, d.default_max_step, d.cost["accuracy"]
    default_row = next(r for r in acc["rows"] if r["h"] == d.h and r["max_step"] == default_max_step)
    half_row = next((r for r in acc["rows"] if r["h"] == d.h and r["max_step"] == default_max_step / 2), None)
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
                f"{TOLERANCE_Q1 / default['max_error_q1']:.0f}× inside the tolerance")
        else:
            verdict.append(
                f"at h = {ms_text(step)} the default takes {default['substeps']:.0f} sub-steps "
                f"({ns(med[default['case']])} per step, error {sci(default['max_error_q1'])} rad); the cheapest "
                f"setting inside the tolerance is max_step = {ms_text(cheapest['max_step'])} "
                f"({ns(med[cheapest['case']])}, error {sci(cheapest['max_error_q1'])} rad), "
                f"{med[default['case']] / med[cheapest['case']]:.1f}× cheaper")
    halving = (
        f" Halving the default would buy nothing the tests or the controllers can see: the error falls "
        f"{default_row['max_error_q1'] / half_row['max_error_q1']:.0f}× to {sci(half_row['max_error_q1'])} rad "
        f"and the cost per step rises {med[half_row['case']] / med[default_row['case']]:.1f}×." if half_row else ""
    )
    return (f"**The default max_step = {ms_text(default_max_step)} is supported**: " + "; ".join(verdict)
            + f". The default holds the error at {sci(default_row['max_error_q1'])} rad whatever step a host "
            f"takes, for about {med[d.main_plant] / default_max_step / 1000:.0f} µs of plant per simulated second; a "
            "host with a large step that can live with the test's tolerance may raise max_step (a tunable "
            "parameter) and save the factor above." + halving)


def accuracy(d: Data) -> dict:
    acc = d.cost["accuracy"]
    rows, by_h = [], {}
    for r in acc["rows"]:
        by_h.setdefault(r["h"], []).append(r)
        s = d.case[r["case"]]["ns"]
        rows.append([ms_text(r["h"]), ms_text(r["max_step"]) + (" (default)" if r["max_step"] == d.default_max_step else ""),
                     f"{r['substeps']:.0f}", spread_ns(s), f"{s['median'] / r['h'] / 1000:.0f} µs",
                     sci(r["max_error_q1"]), sci(r["max_error_state"]),
                     "yes" if r["max_error_q1"] < TOLERANCE_Q1 else "no"])
    header = ["h", "max_step", "sub-steps", "`fmi2DoStep` cost", "per simulated second", "max error q1 (rad)",
              "max error, any state", f"q1 error < {sci(TOLERANCE_Q1)} rad"]
    return {
        "accuracy_table": table(header, rows),
        "reference_dt": f"{acc['reference_dt'] * 1e6:g}",
        "check_dt": f"{acc['check_dt'] * 1e6:g}",
        "reference_error_bound": sci(acc["reference_error_bound_state"]),
        "tolerance_q1": sci(TOLERANCE_Q1),
        "max_step_verdict": max_step_verdict(d, by_h),
    }


def batches(d: Data) -> dict:
    """Whole closed-loop runs per minute against issue 24's goals, from the
    robustness bench's JSON (its own report: docs/robustness/benchmark.md)."""
    b = d.batches
    if b is None or "goals" not in b:
        return {"batches_section": "Not measured in this run (`study/robustness/bench.py` wrote no "
                                   "`robustness_bench.json` with its goals)."}
    peer = {r["controller"]: r for r in b.get("numpy_peer") or []}
    rows = [[r["controller"], f"{60 / r['native_study_run_s']:,.0f}", f"{60 / r['native_study_run_cpu_s']:,.0f}",
             f"{60 / r['native_floor_cpu_s']:,.0f}", f"{60 / r['closed_loop_run_cpu_s']:,.0f}",
             f"{peer[r['controller']]['runs_per_min_cpu']:,.0f}" if r["controller"] in peer else "-"]
            for r in b["masters"]]
    goal_runs, goal_full_s = b["goals"]["runs_per_min_per_core"], b["goals"]["full_study_s"]  # the bench's own
    worst = min(60 / r["native_study_run_s"] for r in b["masters"])
    full = b.get("full_study")
    one_worker = next(r for r in b["dask_native"] if r["workers"] == 1)

    def verdict(met: bool) -> str:
        return "met" if met else "**missed**"

    lines = [
        table(["controller", "native master, study run [runs/min]", "the same, CPU time", "FMU-only floor, CPU time",
               "Python master, CPU time", "NumPy peer, CPU time"], rows),
        "",
        f"- Goal of at least {goal_runs:,} ten-second regulation runs per minute per core: "
        f"{verdict(worst >= goal_runs)} ({worst:,.0f} and more in one process; "
        f"{one_worker['runs_per_min']:,.0f} on a Dask LocalCluster of one worker, Dask's cost per task included).",
    ]
    if full:
        lines.append(f"- Goal of the full study ({full['runs']:,} runs) in under {goal_full_s / 60:.0f} minutes on "
                     f"2 cores: {verdict(full['elapsed_s'] < goal_full_s)} ({full['elapsed_s']:.0f} s on "
                     f"{full['workers']} workers).")
    before, after = b["machine"]["load_average_before"][0], b["machine"]["load_average_after"][0]
    lines.append(f"\nLoad average {before:.1f} before and {after:.1f} after. Reproduce: "
                 "`scripts/robustness --bench`; the whole report, with the NumPy peer's batch size and "
                 "where a run's time goes: [docs/robustness/benchmark.md](docs/robustness/benchmark.md).")
    return {"batches_section": "\n".join(lines)}


def method(d: Data) -> dict:
    meta = d.meta
    return {"batch_us": f"{meta['batch_target_ns'] / 1000:.0f}", "rounds": f"{meta['rounds']:.0f}",
            "warmup_rounds": f"{meta['warmup_rounds']:.0f}", "timing_seconds": f"{meta['total_seconds']:.0f}"}


SECTIONS = (header_and_machine, targets, cost_per_step, overhead, c_host, arithmetic_limit, allocations, whole_runs,
            host_cost, accuracy, batches, method)


def render(fields: dict[str, str]) -> str:
    """The template with `fields` in place; an empty optional paragraph
    leaves no run of blank lines behind."""
    text = string.Template(TEMPLATE.read_text()).substitute(fields)
    return re.sub(r"\n{3,}", "\n\n", text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--dir", type=Path, required=True)
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--seconds", type=int, help="how long scripts/bench took")
    args = parser.parse_args()
    data = Data(args.dir, args.seconds)
    fields = commands()
    for section in SECTIONS:
        fields.update(section(data))
    # Its own module, so that it merges with changes to the rest.
    fields["error_control"] = "\n".join(error_control_report.section(args.dir))
    args.output.write_text(render(fields))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
