"""Instructions per closed-loop step, counted by callgrind: a figure that the
machine's load cannot move, beside the timings of closed_loop_cost.c.

For each controller and each loop of closed_loop_cost.c (gauss_seidel_loop,
project_loop, plain_loop, plain_constants_loop, plain_law_first_loop,
gauss_seidel3_loop, and
gauss_seidel_loop on the unchecked binaries if their directory is given),
runs one round under
`valgrind --tool=callgrind --toggle-collect=<loop>`, so that only the
instructions executed inside that loop (the FMI calls and everything under
them, or the plain C arithmetic) are counted, and divides by the steps of
the round; and splits each count by the part of the code that executes it
(the host's loop, the FMI layer, the models, libm). With --direct, also the
same closed loop in the science crate's Rust without FMI
(crates/flexjoint-dynamics/examples/direct_loop.rs, its function
`direct_loop`), as the variant "direct_rust": what the science alone costs
beside plain C. Writes JSON.

Usage: instructions.py <closed_loop_cost binary> <fmu-dir> <out.json> [<unchecked-dir>] [--direct <direct_loop binary>]
"""
from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

LOOPS = {
    "gauss_seidel": "gauss_seidel_loop",
    "project_order": "project_loop",
    "plain_c": "plain_loop",
    "plain_c_constants": "plain_constants_loop",
    "plain_c_law_first": "plain_law_first_loop",
    "gauss_seidel_fmi3": "gauss_seidel3_loop",
}
# The unchecked binaries' Gauss-Seidel loop: gauss_seidel_loop run with their
# directory as the FMU directory.
UNCHECKED = ("gauss_seidel_unchecked", "gauss_seidel_loop")
CONTROLLERS = ("synergetic", "sliding_mode")


# Where the instructions of a loop go, by the function that executes them
# (its own instructions, not its callees'): the C host's loop, the FMI layer
# (the exported functions and the fmi-exporter crate), the models (the FMU
# crate's adapters and the science of flexjoint-dynamics, which the exported
# functions reach through virtual calls), and libm/libc.
PARTS = ("host loop", "FMI layer", "models", "libm and libc")


def part(object_name: str, function: str, binary: str) -> str:
    name = Path(object_name).name
    if Path(object_name).resolve() == Path(binary).resolve():
        return "host loop"
    if name.startswith(("libm.", "libm-", "libc.", "libc-", "ld-linux")):
        return "libm and libc"
    if function.startswith(("fmi2", "fmi3", "fmi_exporter::")):
        return "FMI layer"
    return "models"


def self_costs(callgrind_out: str, binary: str) -> dict[str, int]:
    """Instructions by part, from a callgrind output file: each cost line
    belongs to the function named by the last fn=, except the line after a
    calls= line, which is the inclusive cost of that call."""
    names: dict[str, str] = {}
    objects: dict[str, str] = {}
    current_object = current_function = ""
    skip_next = False
    totals = dict.fromkeys(PARTS, 0)
    for line in callgrind_out.splitlines():
        match = re.match(r"^(c?ob|c?fn)=\((\d+)\)(?: (.*))?$", line)
        if match:
            kind, key, text = match.groups()
            table = objects if kind.endswith("ob") else names
            if text:
                table[key] = text
            if kind == "ob":
                current_object = objects.get(key, "")
            elif kind == "fn":
                current_function = names.get(key, "")
            continue
        if line.startswith("calls="):
            skip_next = True
            continue
        if re.match(r"^([+-]?\d+|\*|0x[0-9a-f]+)(\s|$)", line):
            if skip_next:
                skip_next = False
                continue
            fields = line.split()
            if len(fields) >= 2:
                totals[part(current_object, current_function, binary)] += int(fields[-1])
    return totals


def count(binary: str, fmu_dir: str, controller: str, function: str) -> tuple[int, int, dict[str, int]]:
    """(instructions inside `function`, steps per round, instructions by
    part) for one round."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        run = subprocess.run(
            ["valgrind", "--tool=callgrind", f"--toggle-collect={function}", f"--callgrind-out-file={out}",
             binary, fmu_dir, "1", controller],
            capture_output=True, text=True, check=True,
        )
        steps = json.loads(run.stdout)["steps_per_round"]
        text = out.read_text()
        totals = re.search(r"^(?:summary|totals):\s*(\d+)", text, re.MULTILINE)
        if not totals:
            raise SystemExit(f"no instruction count in the callgrind output for {function}")
        parts = self_costs(text, binary)
        if sum(parts.values()) != int(totals.group(1)):
            raise SystemExit(f"the parts of {function} add up to {sum(parts.values())}, not {totals.group(1)}")
        return int(totals.group(1)), steps, parts


def count_direct(binary: str, controller: str) -> tuple[int, int, dict[str, int]]:
    """As `count`, for the direct_loop example (its own loop function is its
    "host loop": the science crate's code, inlined into it)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        run = subprocess.run(
            ["valgrind", "--tool=callgrind", "--toggle-collect=direct_loop::direct_loop*", f"--callgrind-out-file={out}",
             binary, controller],
            capture_output=True, text=True, check=True,
        )
        steps = json.loads(run.stdout)["steps"]
        text = out.read_text()
        totals = re.search(r"^(?:summary|totals):\s*(\d+)", text, re.MULTILINE)
        if not totals:
            raise SystemExit("no instruction count in the callgrind output for direct_loop")
        parts = self_costs(text, binary)
        return int(totals.group(1)), steps, parts


def main(binary: str, fmu_dir: str, output: Path, unchecked_dir: str | None, direct: str | None = None) -> None:
    if not shutil.which("valgrind"):
        raise SystemExit("valgrind is not installed")
    version = subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout.strip()
    result: dict = {"valgrind": version, "controllers": {}}
    for controller in CONTROLLERS:
        per_loop = {}
        runs = [(name, function, fmu_dir) for name, function in LOOPS.items()]
        if unchecked_dir:
            runs.append((*UNCHECKED, unchecked_dir))
        for name, function, directory in runs:
            instructions, steps, parts = count(binary, directory, controller, function)
            per_loop[name] = {
                "instructions": instructions,
                "steps": steps,
                "per_step": instructions / steps,
                "per_step_by_part": {p: n / steps for p, n in parts.items()},
            }
        if direct:
            instructions, steps, parts = count_direct(direct, controller)
            per_loop["direct_rust"] = {
                "instructions": instructions,
                "steps": steps,
                "per_step": instructions / steps,
                "per_step_by_part": {p: n / steps for p, n in parts.items()},
            }
        for name in per_loop:
            per_loop[name]["ratio"] = per_loop[name]["per_step"] / per_loop["plain_c"]["per_step"]
        result["controllers"][controller] = per_loop
    output.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    arguments = sys.argv[1:]
    direct_binary = None
    if "--direct" in arguments:
        at = arguments.index("--direct")
        direct_binary = arguments[at + 1]
        del arguments[at:at + 2]
    if len(arguments) not in (3, 4):
        raise SystemExit(__doc__)
    main(arguments[0], arguments[1], Path(arguments[2]), arguments[3] if len(arguments) == 4 else None, direct_binary)
