"""Who made the FMUs, which version, under which terms and when, as a host
reads it (fmpy), and reproducible packaging: packaging one commit twice, at
different wall-clock times, gives the same bytes."""

import filecmp
import os
import subprocess
import time
import tomllib
from datetime import datetime, timezone
from pathlib import Path

import pytest
from fmpy import read_model_description

from conftest import MODELS, REPO_ROOT, built, fmu_file

PACKAGER = REPO_ROOT / "target" / "release" / "package-fmus"
LIBRARY = REPO_ROOT / "target" / "release" / "libflexjoint_fmu.so"


def cargo_package() -> dict:
    return tomllib.loads((REPO_ROOT / "Cargo.toml").read_text())["package"]


def expected_generation_time() -> str:
    """SOURCE_DATE_EPOCH if set, else the committer time of HEAD, in UTC."""
    seconds = os.environ.get("SOURCE_DATE_EPOCH")
    if seconds is None:
        seconds = subprocess.run(["git", "log", "-1", "--format=%ct", "HEAD"], cwd=REPO_ROOT, check=True,
                                 capture_output=True, text=True).stdout
    return datetime.fromtimestamp(int(seconds), timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_reads_version_author_copyright_license_and_date(model):
    description = read_model_description(str(built(fmu_file(model))))
    package = cargo_package()
    license_text = (REPO_ROOT / "LICENSE").read_text()
    assert license_text.startswith("MIT License\n") and package["license"] == "MIT"
    copyright_line = next(line for line in license_text.splitlines() if line.startswith("Copyright"))
    assert description.version == package["version"]
    assert description.author == ":".join(package["authors"])
    assert description.copyright == copyright_line
    assert description.license == "MIT"
    assert description.generationTool == f"flexjoint-fmu {package['version']}"
    assert description.generationDateAndTime == expected_generation_time(), (
        "dist/ was packaged at another commit or SOURCE_DATE_EPOCH: run scripts/build-fmus")


def test_fmpy_info_shows_the_generation_date():
    # What `fmpy info` prints to a user; it said "Generation Date None".
    fmpy = Path(os.environ.get("VIRTUAL_ENV", REPO_ROOT / ".venv")) / "bin" / "fmpy"
    output = subprocess.run([str(fmpy), "info", str(built(fmu_file("FlexibleJoint")))], check=True,
                            capture_output=True, text=True).stdout
    line = next(line for line in output.splitlines() if "Generation Date" in line)
    assert line.split()[-1] == expected_generation_time(), line


def package_into(folder: Path, environment: dict) -> list[Path]:
    subprocess.run([str(built(PACKAGER)), str(folder), f"linux64={built(LIBRARY)}"], check=True, capture_output=True,
                   env=environment)
    return sorted(p.relative_to(folder) for p in folder.rglob("*") if p.is_file())


@pytest.mark.parametrize("source_date_epoch", [None, "1798000000"])
def test_packaging_twice_gives_identical_bytes(tmp_path, source_date_epoch):
    """Every output of the packager (.fmu, .ssp, header) twice, 2.1 s apart so
    that any timestamp taken from the clock (zip counts in 2 s steps) would
    differ; with the commit's time and with SOURCE_DATE_EPOCH."""
    environment = {k: v for k, v in os.environ.items() if k != "SOURCE_DATE_EPOCH"}
    if source_date_epoch is not None:
        environment["SOURCE_DATE_EPOCH"] = source_date_epoch
    first = package_into(tmp_path / "first", environment)
    time.sleep(2.1)
    second = package_into(tmp_path / "second", environment)
    assert first == second and len(first) >= len(MODELS) + 1, (first, second)
    differing = [str(p) for p in first if not filecmp.cmp(tmp_path / "first" / p, tmp_path / "second" / p,
                                                          shallow=False)]
    assert not differing, f"differ between two packagings: {differing}"
    if source_date_epoch is not None:
        description = read_model_description(str(tmp_path / "first" / "FlexibleJoint.fmu"))
        assert description.generationDateAndTime == "2026-12-23T04:26:40Z"
