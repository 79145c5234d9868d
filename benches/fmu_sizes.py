"""Prints the size of every FMU in the folders given (default dist/ and
dist/fmi3/), split by what takes the room: each platform's library (its
compressed size in the archive, and in brackets its size unpacked), the
reference results (extra/org.fmi-standard.fmi-ls-ref/), and the rest (model
description, documentation). Sizes are bytes as `zipfile` reads them from the
archive; the table is Markdown (docs/PLATFORMS.md has the measured one).

    .venv/bin/python benches/fmu_sizes.py [folder...]
"""
from __future__ import annotations

import sys
import zipfile
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
REFERENCE_RESULTS = "extra/org.fmi-standard.fmi-ls-ref/"


def kb(size: int) -> str:
    return f"{size / 1000:.0f} kB"


def parts(fmu: Path) -> tuple[dict[str, tuple[int, int]], int, int]:
    """Per platform folder (compressed, unpacked); reference results; rest."""
    platforms: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    references = rest = 0
    with zipfile.ZipFile(fmu) as archive:
        for info in archive.infolist():
            if info.filename.startswith("binaries/") and not info.is_dir():
                folder = info.filename.split("/")[1]
                platforms[folder][0] += info.compress_size
                platforms[folder][1] += info.file_size
            elif info.filename.startswith(REFERENCE_RESULTS):
                references += info.compress_size
            else:
                rest += info.compress_size
    return {k: (v[0], v[1]) for k, v in platforms.items()}, references, rest


def table(folders: list[Path]) -> str:
    fmus = [fmu for folder in folders for fmu in sorted(folder.glob("*.fmu"))]
    folder_names = sorted({p for fmu in fmus for p in parts(fmu)[0]})
    lines = ["| FMU | file | " + " | ".join(f"`{p}`" for p in folder_names) + " | reference results | rest |",
             "|---|---|" + "---|" * len(folder_names) + "---|---|"]
    for fmu in fmus:
        platforms, references, rest = parts(fmu)
        cells = [f"{kb(platforms[p][0])} ({kb(platforms[p][1])})" if p in platforms else "-" for p in folder_names]
        name = fmu.relative_to(REPO) if fmu.is_relative_to(REPO) else fmu
        lines.append(f"| `{name}` | **{kb(fmu.stat().st_size)}** | " + " | ".join(cells)
                     + f" | {kb(references)} | {kb(rest)} |")
    return "\n".join(lines)


if __name__ == "__main__":
    given = [Path(a).resolve() for a in sys.argv[1:]] or [REPO / "dist", REPO / "dist" / "fmi3"]
    print(table(given))
