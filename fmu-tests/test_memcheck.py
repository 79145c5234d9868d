"""The bounded memory check: scripts/memcheck (300 FMU life cycles of
examples/lifecycle_cycles.rs under valgrind memcheck) reports no leak and no
invalid access. The full 10,000 cycles: scripts/memcheck 10000."""

import re
import shutil
import subprocess

import pytest

from conftest import REPO_ROOT

CYCLES = 300


def test_life_cycles_under_valgrind_leak_nothing_and_access_nothing_invalid():
    if shutil.which("valgrind") is None:
        pytest.skip("valgrind is not installed (scripts/install-system-packages installs it); scripts/memcheck needs it")
    run = subprocess.run(
        [str(REPO_ROOT / "scripts" / "memcheck"), str(CYCLES)],
        cwd=REPO_ROOT, capture_output=True, text=True, timeout=600,
    )
    report = run.stdout + run.stderr
    assert run.returncode == 0, f"memcheck failed (exit {run.returncode}):\n{report[-4000:]}"
    assert f"{CYCLES} life cycles" in report
    assert re.search(r"ERROR SUMMARY: 0 errors from 0 contexts", report), report[-2000:]
    for kind in ("definitely lost", "indirectly lost"):
        assert re.search(rf"{kind}: 0 bytes in 0 blocks", report), report[-2000:]
    summary = [line.split("== ", 1)[-1] for line in report.splitlines() if "lost:" in line or "ERROR SUMMARY" in line]
    print(f"valgrind memcheck, {CYCLES} cycles: " + "; ".join(summary))
