"""The README's two commands on a fresh machine: scripts/test and
scripts/main-job call scripts/install-system-packages before anything needs
a system package, and that script installs exactly the missing packages of
scripts/system-packages.txt as root, or names them and stops at once.

The scripts run for real; only the system around them is replaced, by
executables earlier on PATH: dpkg-query (which packages are installed), id
(root or not), apt-get (records what it was asked), and cargo and python3
(record that they were reached)."""

import os
import re
import subprocess
import time
from pathlib import Path

import pytest

from conftest import REPO_ROOT

PACKAGE_LIST = REPO_ROOT / "scripts" / "system-packages.txt"  # the main job's
TEST_PACKAGE_LIST = REPO_ROOT / "scripts" / "system-packages-test.txt"  # what scripts/test adds
INSTALLER = REPO_ROOT / "scripts" / "install-system-packages"


def listed_packages(path: Path = PACKAGE_LIST) -> list[str]:
    packages = []
    for line in path.read_text().splitlines():
        name = line.split("#", 1)[0].strip()
        if name:
            packages.append(name)
    return packages


@pytest.mark.parametrize("path", [PACKAGE_LIST, TEST_PACKAGE_LIST], ids=lambda p: p.name)
def test_the_list_is_one_debian_package_per_line_each_with_why(path):
    # The format other branches append to: a Debian package name followed by
    # a '# why' comment.
    for line in path.read_text().splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        assert re.fullmatch(r"[a-z0-9][a-z0-9+.-]+\s*#.*\S.*", line.strip()), f"not 'package  # why': {line!r}"
    packages = listed_packages(path)
    assert len(packages) == len(set(packages)), "a package is listed twice"


def test_the_main_job_lists_only_what_it_uses():
    main, test = listed_packages(PACKAGE_LIST), listed_packages(TEST_PACKAGE_LIST)
    assert set(main) == {"gcc", "libc6-dev", "git", "ca-certificates", "python3-venv"}, main
    for needed in ("valgrind", "libtbb12", "libclang-dev", "chromium", "binutils"):
        assert needed in test and needed not in main, needed


def test_the_main_job_goes_on_without_the_test_commands_packages(tmp_path):
    """Not root, every package of the main job's list there and none of the
    test command's: the main job does not stop for them (it reaches cargo,
    here a fake that fails)."""
    environment, log = fake_system(tmp_path / "bin", set(listed_packages()), uid=1000)
    result, _ = run(REPO_ROOT / "scripts" / "main-job", environment)
    assert result.returncode != 0 and "missing Debian packages" not in result.stderr, result.stderr
    assert calls(log) and calls(log)[0].startswith("cargo build --release"), calls(log)


def fake_system(folder: Path, installed: set[str], uid: int) -> tuple[dict, Path]:
    """A PATH whose dpkg-query knows only `installed`, whose id -u is `uid`,
    and whose apt-get, cargo and python3 append their arguments to a log."""
    folder.mkdir()
    log = folder / "calls.log"
    (folder / "installed.txt").write_text("".join(f"{p}\n" for p in installed))
    scripts = {
        "dpkg-query": f"""#!/bin/sh
# dpkg-query -W -f='${{Status}}' <package>
for last; do :; done
if grep -qx "$last" "{folder}/installed.txt"; then printf 'install ok installed'; exit 0; fi
echo "dpkg-query: no packages found matching $last" >&2; exit 1
""",
        "id": f"#!/bin/sh\necho {uid}\n",
        "apt-get": f'#!/bin/sh\necho "apt-get $*" >> "{log}"\n',
        "cargo": f'#!/bin/sh\necho "cargo $*" >> "{log}"\nexit 1\n',
        "python3": f'#!/bin/sh\necho "python3 $*" >> "{log}"\nexit 1\n',
    }
    for name, text in scripts.items():
        path = folder / name
        path.write_text(text)
        path.chmod(0o755)
    environment = dict(os.environ, PATH=f"{folder}:{os.environ['PATH']}")
    return environment, log


def run(script: Path, environment: dict) -> tuple[subprocess.CompletedProcess, float]:
    started = time.monotonic()
    result = subprocess.run([str(script)], cwd=REPO_ROOT, env=environment, capture_output=True, text=True,
                            timeout=60)
    return result, time.monotonic() - started


def calls(log: Path) -> list[str]:
    return log.read_text().splitlines() if log.exists() else []


@pytest.mark.parametrize("command", ["scripts/test", "scripts/main-job", "scripts/arm"])
def test_without_root_the_commands_name_the_missing_packages_and_stop_at_once(tmp_path, command):
    packages = listed_packages()
    missing = [packages[0], packages[-1]]
    environment, log = fake_system(tmp_path / "bin", set(packages) - set(missing), uid=1000)
    result, seconds = run(REPO_ROOT / command, environment)
    assert result.returncode != 0, result.stdout + result.stderr
    assert all(p in result.stderr for p in missing), result.stderr
    assert "apt-get install -y --no-install-recommends" in result.stderr, result.stderr
    assert calls(log) == [], f"{command} went on before the packages were there: {calls(log)}"
    assert seconds < 10, f"{command} took {seconds:.1f} s to stop"
    print(f"{command}, not root, 2 packages missing: exit {result.returncode} after {seconds:.2f} s")


def test_as_root_the_installer_installs_exactly_the_missing_packages(tmp_path):
    packages = listed_packages()
    missing = packages[1:3]
    environment, log = fake_system(tmp_path / "bin", set(packages) - set(missing), uid=0)
    result, _ = run(INSTALLER, environment)
    assert result.returncode == 0, result.stderr
    recorded = calls(log)
    assert len(recorded) == 2 and recorded[0].endswith(" update"), recorded
    assert recorded[1].split(" install ", 1)[1].split() == ["-y", "--no-install-recommends", *missing], recorded


def test_with_everything_installed_the_installer_does_nothing(tmp_path):
    environment, log = fake_system(tmp_path / "bin", set(listed_packages()), uid=1000)
    result, _ = run(INSTALLER, environment)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert calls(log) == []


def test_ci_only_runs_the_readme_test_command():
    commands = [line.strip() for line in (REPO_ROOT / ".ci" / "run").read_text().splitlines()
                if line.strip() and not line.lstrip().startswith("#")]
    assert commands == ["set -euo pipefail", 'cd "$(dirname "$0")/.."', "scripts/test"], commands
    readme = (REPO_ROOT / "README.md").read_text()
    assert readme.startswith("# flexjoint-fmu\n\n```sh\nscripts/main-job") and "\nscripts/test " in readme
