"""Writing and reading the files in results/: CSV time series, JSON and
markdown tables."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from study.closed_loop import REPO

RESULTS = REPO / "results"


def write_csv(path: Path, series: dict) -> None:
    """One column per series, in the dict's order, at full float precision
    so that reading the file back gives the same numbers."""
    np.savetxt(path, np.column_stack(list(series.values())), delimiter=",",
               header=",".join(series), comments="", fmt="%.17g")


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """The series of a file written by `write_csv`, keyed by column name."""
    with open(path) as file:
        names = file.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(names)}


def write_json(path: Path, content) -> None:
    path.write_text(json.dumps(content, indent=2) + "\n")


def number(value: float | None, digits: int = 3, never: str = "never") -> str:
    """`value` with `digits` decimals, or `never` for None (a metric that
    was not reached)."""
    return never if value is None else f"{value:.{digits}f}"


def markdown_table(headers: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"
