"""Extracts the built FMUs for the C benchmark host (closed_loop_cost.c):
dist/<Model>.fmu into <out>/<Model>/, with <Model>/interface.txt holding the
GUID and every variable's value reference, read from the FMU's own
modelDescription.xml (the C host parses no XML)."""
import sys
from pathlib import Path

from fmpy import extract, read_model_description

REPO = Path(__file__).resolve().parents[2]
MODELS = ("FlexibleJoint", "SynergeticController", "SlidingModeController", "Reference")


def main(out: Path) -> None:
    for model in MODELS:
        fmu = REPO / "dist" / f"{model}.fmu"
        target = out / model
        extract(str(fmu), unzipdir=str(target))
        description = read_model_description(str(fmu))
        lines = [f"guid {description.guid}"]
        lines += [f"vr {v.name} {v.valueReference}" for v in description.modelVariables]
        (target / "interface.txt").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
