"""The study's results on disk: one Parquet file per task, written whole
(to a temporary name, then renamed) by the one client, so a part is either
there, complete, or not there; a rerun skips the tasks whose part exists.

<out>/design.json   the design's seed, size and digest (a rerun must match)
<out>/parts/<task id>.parquet
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from study.robustness.design import Task


class DesignMismatch(RuntimeError):
    pass


def prepare(out: Path, manifest: dict) -> None:
    """Makes <out>/parts; refuses a folder that holds another design's parts."""
    (out / "parts").mkdir(parents=True, exist_ok=True)
    path = out / "design.json"
    if path.exists():
        found = json.loads(path.read_text())
        if found.get("digest") != manifest["digest"]:
            raise DesignMismatch(
                f"{out} holds the parts of another design (seed {found.get('seed')}, size {found.get('size')}); "
                "pass --fresh to start over or another --out"
            )
    else:
        path.write_text(json.dumps(manifest, indent=2) + "\n")


def part_path(out: Path, task: Task) -> Path:
    return out / "parts" / f"{task.task_id}.parquet"


def is_done(out: Path, task: Task) -> bool:
    path = part_path(out, task)
    if not path.exists():
        return False
    try:
        return pq.read_metadata(path).num_rows == len(task.runs)
    except Exception:  # a damaged part is rerun
        return False


def write_part(out: Path, task: Task, columns: dict[str, list]) -> None:
    table = pa.Table.from_pydict(columns)
    if table.num_rows != len(task.runs) or table.column("run_id").to_pylist() != [r.run_id for r in task.runs]:
        raise RuntimeError(f"task {task.task_id} returned other runs than its own")
    path = part_path(out, task)
    temporary = path.with_suffix(f".tmp-{os.getpid()}")
    pq.write_table(table, temporary)
    os.replace(temporary, path)


def read_all(out: Path, tasks: list[Task]) -> pa.Table:
    """Every task's part, in the design's order."""
    return pa.concat_tables([pq.read_table(part_path(out, t)) for t in tasks])
