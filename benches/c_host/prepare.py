"""Extracts the built FMUs for the C benchmark host (closed_loop_cost.c):
dist/<Model>.fmu into <out>/<Model>/, with <Model>/interface.txt holding the
GUID and every variable's value reference, read from the FMU's own
modelDescription.xml (the C host parses no XML), and the instantiation
token of the FMI 3.0 FMU dist/fmi3/<Model>.fmu, whose x86_64-linux binary
is the same file (checked here), for the host's FMI 3.0 loop. With --binary <library>,
each model's binaries/linux64/<Model>.so is replaced by that library (the
unchecked floor of scripts/bench, which is never packaged).

Usage: prepare.py <out> [--binary <library>]"""
import os
import shutil
import sys
import zipfile
from pathlib import Path

from fmpy import extract, read_model_description

REPO = Path(__file__).resolve().parents[2]
# The FMUs scripts/bench built: this machine's, in FLEXJOINT_DIST (dist/native).
DIST = REPO / os.environ.get("FLEXJOINT_DIST", "dist")
MODELS = ("FlexibleJoint", "SynergeticController", "SlidingModeController", "Reference")


def main(out: Path, binary: Path | None) -> None:
    for model in MODELS:
        fmu = DIST / f"{model}.fmu"
        target = out / model
        extract(str(fmu), unzipdir=str(target))
        description = read_model_description(str(fmu))
        fmi3 = DIST / "fmi3" / f"{model}.fmu"
        if not fmi3.is_file():
            raise SystemExit(f"no {fmi3}: scripts/build-fmus builds it")
        fmi3_description = read_model_description(str(fmi3))
        with zipfile.ZipFile(fmu) as a, zipfile.ZipFile(fmi3) as b:
            same = a.read(f"binaries/linux64/{model}.so") == b.read(f"binaries/x86_64-linux/{model}.so")
        if not same:
            raise SystemExit(f"{fmi3} does not hold the binary of {fmu}")
        fmi3_vrs = {v.name: v.valueReference for v in fmi3_description.modelVariables}
        lines = [f"guid {description.guid}", f"token {fmi3_description.instantiationToken}"]
        for v in description.modelVariables:
            if fmi3_vrs.get(v.name) != v.valueReference:
                raise SystemExit(f"{model}: {v.name} has another value reference in {fmi3}")
            lines.append(f"vr {v.name} {v.valueReference}")
        (target / "interface.txt").write_text("\n".join(lines) + "\n")
        if binary:
            shutil.copyfile(binary, target / "binaries" / "linux64" / f"{model}.so")


if __name__ == "__main__":
    arguments = sys.argv[1:]
    if len(arguments) == 1:
        main(Path(arguments[0]), None)
    elif len(arguments) == 3 and arguments[1] == "--binary":
        main(Path(arguments[0]), Path(arguments[2]))
    else:
        raise SystemExit(__doc__)
