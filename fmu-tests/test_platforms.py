"""Every platform's binary, run for real: the win64 DLL under Wine, the
aarch64 Linux library under qemu-user, the linux64 library natively, each
loaded from the real .fmu by the same C host (platform_host.c) built by that
platform's C compiler. The closed loop of the paper's two cases with both
controllers must agree with the linux64 run bit for bit; the misuse probes
must answer alike; an FMU state serialized on one platform must restore on
any other. The FMI 3.0 FMUs' binaries (dist/fmi3/) run the same loop through
the fmi3 functions on every platform, bit for bit as the FMI 2.0 loop there,
and answer the FMI 3.0 probes alike. The linux64 library must need no glibc
newer than 2.17.

Needs what scripts/system-packages.txt installs (mingw-w64, wine64,
gcc-aarch64-linux-gnu, qemu-user-static) and the FMUs of
`scripts/build-fmus --all-platforms` (scripts/test builds them)."""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import DIST, FMI_C_HEADERS, ExtractedFMU, extracted
from study.cases import CASES, CONTROLLERS, scenario
from study.closed_loop import CONTROLLER_OUTPUTS, INITIAL_STATE, REFERENCE, STATE, run

HERE = Path(__file__).resolve().parent
HOST_SOURCE = HERE / "platform_host.c"
SHIM_SOURCE = HERE / "wine_bcryptprimitives.c"
# The cache folder of the scripts (scripts/build-platform-binaries), outside the work tree.
_CACHE_HOME = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.environ.get("HOME", "/tmp"), ".cache")
CACHE = Path(os.environ.get("FLEXJOINT_CACHE_DIR") or os.path.join(_CACHE_HOME, "flexjoint-fmu"))
ALL_PLATFORMS_HINT = "run scripts/build-fmus --all-platforms (scripts/test does)"
OLDEST_GLIBC = (2, 17)
STOP_TIME = 10.0  # s: the closed loop of every case runs this long at the cases' 1 ms step
# The plant's initial state: the variables that set it (one place to change).
INITIAL_STATE_VARIABLES = INITIAL_STATE
LOOP_CONTROLLERS = ("smc", "synergetic_paper")


# ---------------------------------------------------------------------------
# The platforms: where the binary is in the FMU, how the host is built and run


@dataclass(frozen=True)
class Platform:
    folder: str  # binaries/<folder>/ in the FMU
    fmi3_folder: str  # binaries/<fmi3_folder>/ in the FMI 3.0 FMU
    extension: str
    compiler: str
    compile_flags: tuple[str, ...]
    runner: tuple[str, ...]  # prefix of the host's command line

    def library(self, fmu: ExtractedFMU) -> Path:
        folder = self.fmi3_folder if fmu.model_description.fmiVersion.startswith("3.") else self.folder
        path = fmu.directory / "binaries" / folder / f"{fmu.model_identifier}.{self.extension}"
        if not path.is_file():
            pytest.fail(f"{fmu.path.name} has no {path.relative_to(fmu.directory)}: {ALL_PLATFORMS_HINT}", pytrace=False)
        return path

    def host_path(self, path: Path) -> str:
        """`path` as the host sees it: Wine maps the Unix root to drive Z:."""
        return "Z:" + str(path).replace("/", "\\") if self.folder == "win64" else str(path)


WINE = "/usr/lib/wine/wine64"  # Debian's wine64 package (the `wine` wrapper is optional)
PLATFORMS = {
    "linux64": Platform("linux64", "x86_64-linux", "so", "cc", ("-ldl",), ()),
    # Static: the host needs no mingw runtime DLL beside it.
    "win64": Platform("win64", "x86_64-windows", "dll", "x86_64-w64-mingw32-gcc", ("-static",), (WINE,)),
    "aarch64-linux": Platform(
        "aarch64-linux", "aarch64-linux", "so", "aarch64-linux-gnu-gcc", ("-ldl",),
        ("qemu-aarch64-static", "-L", "/usr/aarch64-linux-gnu"),
    ),
}
CROSS = ("win64", "aarch64-linux")


def wine_environment(prefix: Path) -> dict[str, str]:
    env = dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all")
    # No Mono or Gecko install prompts (nothing may be downloaded); the shim
    # beside the host takes bcryptprimitives.dll.
    env["WINEDLLOVERRIDES"] = "mscoree=;mshtml=;bcryptprimitives=n"
    env.pop("DISPLAY", None)
    return env


@pytest.fixture(scope="session")
def hosts(tmp_path_factory) -> dict[str, "Host"]:
    """The C host built for each platform (and Wine's prefix made once)."""
    root = tmp_path_factory.mktemp("platform-hosts")
    built = {}
    for name, platform in PLATFORMS.items():
        missing = [tool for tool in (platform.compiler, *platform.runner[:1]) if shutil.which(tool) is None]
        if missing:
            pytest.fail(f"no {', '.join(missing)}: scripts/install-system-packages installs it", pytrace=False)
        compiler = shutil.which(platform.compiler)
        folder = root / name
        folder.mkdir()
        exe = folder / ("platform_host.exe" if name == "win64" else "platform_host")
        subprocess.run([compiler, "-std=c11", "-O2", "-Wall", "-Werror", f"-I{FMI_C_HEADERS}", str(HOST_SOURCE),
                        "-o", str(exe), *platform.compile_flags], check=True)
        env = None
        if name == "win64":
            subprocess.run([compiler, "-shared", "-O2", "-Wall", "-Werror", str(SHIM_SOURCE),
                            "-o", str(folder / "bcryptprimitives.dll"), "-ladvapi32"], check=True)
            # A Wine prefix of its own, not the user's ~/.wine: made on first use
            # (about 10 s and 700 MB), then kept in the cache for later runs.
            env = wine_environment(CACHE / "wine-prefix")
        built[name] = Host(platform, exe, env)
    return built


@dataclass
class Host:
    platform: Platform
    exe: Path
    env: dict | None

    def run(self, command: str, spec: "Spec", tmp_path: Path) -> list[str]:
        spec_path = tmp_path / f"spec-{command}-{self.platform.folder}.txt"
        spec_path.write_text(spec.text(self.platform))
        args = [*self.platform.runner, str(self.exe), command, self.platform.host_path(spec_path)]
        done = subprocess.run(args, capture_output=True, text=True, env=self.env, timeout=600)
        if done.returncode != 0 and not done.stdout and not done.stderr and self.platform.runner:
            # platform_host.c writes to stderr on every failure, so a silent
            # exit means the emulator never started it (seen once under Wine
            # on a loaded machine): one more try, said aloud.
            print(f"{self.platform.folder} host {command}: silent exit {done.returncode} from the emulator, run again")
            done = subprocess.run(args, capture_output=True, text=True, env=self.env, timeout=600)
        assert done.returncode == 0, (
            f"{self.platform.folder} host {command} exited {done.returncode}:\n{done.stderr[-3000:]}"
        )
        return done.stdout.splitlines()


# ---------------------------------------------------------------------------
# What the host is told: libraries, GUIDs, value references from the
# modelDescription.xml, values as the hex of their IEEE 754 bits


def hex_bits(x: float) -> str:
    return f"{struct.unpack('<Q', struct.pack('<d', float(x)))[0]:016x}"


def from_hex_bits(word: str) -> float:
    return struct.unpack("<d", struct.pack("<Q", int(word, 16)))[0]


# The host's word for a variable's type (platform_host.c reads its first letter).
HOST_KINDS = {"Real": "real", "Float64": "real", "Integer": "integer", "Int32": "integer", "Boolean": "boolean"}


class Spec:
    """What the host is told; with fmi3, of the FMI 3.0 FMUs (dist/fmi3/),
    for the host's loop3 and probes3."""

    def __init__(self, fmi3: bool = False):
        self.fmi3 = fmi3
        self.fmus: dict[str, ExtractedFMU] = {}
        self.lines: list[str] = []

    def fmu(self, role: str, model: str) -> ExtractedFMU:
        self.fmus[role] = extracted(DIST / "fmi3" / f"{model}.fmu" if self.fmi3 else model)
        return self.fmus[role]

    def add(self, *words) -> None:
        self.lines.append(" ".join(str(w) for w in words))

    def vrs(self, key: str, fmu: ExtractedFMU, names) -> None:
        self.add(key, len(names), *(fmu.value_references[n] for n in names))

    def set(self, role: str, values: dict) -> None:
        fmu = self.fmus[role]
        for name, value in values.items():
            kind = HOST_KINDS[fmu.variable(name).type]
            word = hex_bits(value) if kind == "real" else int(value)
            self.add("set", role, kind, fmu.value_references[name], word)

    def initial_state(self, x0) -> None:
        """The plant's initial state, set through INITIAL_STATE_VARIABLES."""
        plant = self.fmus["plant"]
        for name, value in zip(INITIAL_STATE_VARIABLES, x0, strict=True):
            self.add("initial", plant.value_references[name], hex_bits(value))

    def text(self, platform: Platform) -> str:
        head = []
        for role, fmu in self.fmus.items():
            head.append(f"library {role} {platform.host_path(platform.library(fmu))}")
            head.append(f"guid {role} {fmu.guid}")
        return "\n".join(head + self.lines) + "\n"


def loop_spec(case_name: str, controller_key: str, fmi3: bool = False) -> tuple[Spec, list[str]]:
    """The closed loop of a paper's case, 10 s at the case's step; returns
    the spec and the names of the columns the host prints."""
    the_scenario = scenario(CASES[case_name], CONTROLLERS[controller_key])
    controller = CONTROLLERS[controller_key].fmu
    outputs = CONTROLLER_OUTPUTS[controller]
    spec = Spec(fmi3)
    reference, ctrl, plant = spec.fmu("reference", "Reference"), spec.fmu("controller", controller), spec.fmu(
        "plant", "FlexibleJoint")
    spec.set("reference", the_scenario.reference)
    spec.set("controller", the_scenario.controller_parameters)
    spec.initial_state(the_scenario.x0)
    spec.vrs("plant_outputs", plant, STATE)
    spec.vrs("reference_outputs", reference, REFERENCE)
    spec.vrs("controller_inputs", ctrl, STATE + REFERENCE)
    spec.vrs("controller_outputs", ctrl, outputs)
    spec.add("plant_input", plant.value_references["tau"])
    spec.add("steps", int(round(STOP_TIME / the_scenario.step)))
    spec.add("step_size", hex_bits(the_scenario.step))
    return spec, ["time", *STATE, *REFERENCE, *outputs]


def rows(lines: list[str], tag: str) -> np.ndarray:
    return np.array([[from_hex_bits(w) for w in line.split()[1:]] for line in lines if line.startswith(tag + " ")])


# ---------------------------------------------------------------------------
# The closed loop on every platform

_LOOP_RUNS: dict[tuple[str, str, str, bool], np.ndarray] = {}


def loop_run(hosts, platform: str, case: str, controller: str, tmp_path: Path, fmi3: bool = False) -> np.ndarray:
    key = (platform, case, controller, fmi3)
    if key not in _LOOP_RUNS:
        spec, _ = loop_spec(case, controller, fmi3)
        _LOOP_RUNS[key] = rows(hosts[platform].run("loop3" if fmi3 else "loop", spec, tmp_path), "row")
    return _LOOP_RUNS[key]


LOOPS = [(case, controller) for case in sorted(CASES) for controller in LOOP_CONTROLLERS]


@pytest.mark.parametrize("case, controller", LOOPS, ids=[f"{c}-{k}" for c, k in LOOPS])
def test_the_c_host_on_linux64_reproduces_the_fmpy_master(hosts, tmp_path, case, controller):
    # The C host is a faithful master: natively it gives what study.closed_loop
    # (fmpy) gives, bit for bit, so the cross-platform comparisons below
    # compare the FMU binaries, not two different masters.
    c_host = loop_run(hosts, "linux64", case, controller, tmp_path)
    the_scenario = scenario(CASES[case], CONTROLLERS[controller])
    the_scenario.stop_time = STOP_TIME
    fmpy_run = run(the_scenario)
    _, columns = loop_spec(case, controller)
    expected = np.column_stack([fmpy_run[name] for name in columns])
    assert c_host.shape == (int(round(STOP_TIME / the_scenario.step)) + 1, len(columns))
    assert np.array_equal(c_host, expected), f"largest difference {np.max(np.abs(c_host - expected)):.3e}"


# Where a platform's maths library rounds differently from glibc's, its run
# may differ in the last bits; why, per platform (docs/PLATFORMS.md).
LIBM_DIFFERS = {
    "win64": "the DLL's sin and sincos come from mingw-w64's runtime (libmingwex, partly forwarded to "
             "msvcrt.dll), which rounds a few arguments differently from glibc's",
}
ANGLE_TOLERANCE = 1e-12  # rad: q1, q2 and the reference xd
RELATIVE_TOLERANCE = 1e-12  # any other value, relative to the largest magnitude of its column (at least 1)


@pytest.mark.parametrize("platform", CROSS)
@pytest.mark.parametrize("case, controller", LOOPS, ids=[f"{c}-{k}" for c, k in LOOPS])
def test_closed_loop_agrees_with_linux64(hosts, tmp_path, figures, platform, case, controller):
    native = loop_run(hosts, "linux64", case, controller, tmp_path)
    other = loop_run(hosts, platform, case, controller, tmp_path)
    _, columns = loop_spec(case, controller)
    assert other.shape == native.shape
    difference = np.abs(other - native)
    differing_bits = int(np.count_nonzero(other.view(np.uint64) != native.view(np.uint64)))
    figures.record(f"{platform} {case} {controller}: max |q1 - linux64 q1|", difference[:, 1].max(), unit="rad")
    figures.record(f"{platform} {case} {controller}: largest difference, any value", difference.max())
    figures.record(f"{platform} {case} {controller}: values not bit-identical", differing_bits)
    if platform not in LIBM_DIFFERS:
        assert differing_bits == 0, f"{platform} differs from linux64 in {differing_bits} values"
        return
    for name in ("q1", "q2", "xd"):
        worst = difference[:, columns.index(name)].max()
        assert worst <= ANGLE_TOLERANCE, f"{name} differs by {worst:.3e} rad ({LIBM_DIFFERS[platform]})"
    scale = np.maximum(1.0, np.abs(native).max(axis=0))
    worst_column = int(np.argmax((difference / scale).max(axis=0)))
    assert (difference / scale).max() <= RELATIVE_TOLERANCE, (
        f"{columns[worst_column]} differs by {difference[:, worst_column].max():.3e} ({LIBM_DIFFERS[platform]})"
    )


@pytest.mark.parametrize("platform", PLATFORMS)
@pytest.mark.parametrize("case, controller", LOOPS, ids=[f"{c}-{k}" for c, k in LOOPS])
def test_fmi3_binary_runs_the_loop_as_fmi2_does_on_its_platform(hosts, tmp_path, platform, case, controller):
    # The FMI 3.0 FMU's binary for this platform, driven through fmi3GetFloat64,
    # fmi3SetFloat64 and fmi3DoStep, gives the FMI 2.0 loop's every value bit
    # for bit: one instance code under both standards, on every platform.
    fmi2 = loop_run(hosts, platform, case, controller, tmp_path)
    fmi3 = loop_run(hosts, platform, case, controller, tmp_path, fmi3=True)
    assert fmi3.shape == fmi2.shape
    assert np.array_equal(fmi3.view(np.uint64), fmi2.view(np.uint64)), (
        f"{int(np.count_nonzero(fmi3.view(np.uint64) != fmi2.view(np.uint64)))} values differ")


# ---------------------------------------------------------------------------
# Misuse probes: NULL callbacks, no logger, wrong GUID, NaN input, NULL array


def probe_spec(fmi3: bool = False) -> Spec:
    spec = Spec(fmi3)
    plant = spec.fmu("plant", "FlexibleJoint")
    spec.add("nan_input", plant.value_references["tau"])
    spec.add("step_size", hex_bits(1e-3))
    return spec


def probes(hosts, platform: str, tmp_path: Path, fmi3: bool = False) -> dict[str, tuple[str, str]]:
    result = {}
    for line in hosts[platform].run("probes3" if fmi3 else "probes", probe_spec(fmi3), tmp_path):
        head, _, message = line.partition(" | ")
        _, name, outcome = head.split()
        result[name] = (outcome, message)
    return result


def test_misuse_probes_on_linux64(hosts, tmp_path):
    answered = probes(hosts, "linux64", tmp_path)
    assert answered["null-callbacks"][0] == "NULL"
    assert answered["null-logger"][0] == "NULL"
    assert answered["wrong-guid"][0] == "NULL"
    assert "GUID" in answered["wrong-guid"][1], answered["wrong-guid"]
    assert answered["nan-input"][0] == "fmi2Error"
    assert "tau" in answered["nan-input"][1] and "NaN" in answered["nan-input"][1], answered["nan-input"]
    assert answered["nan-input-kept-value"][0] == "unchanged"
    assert answered["null-value-array"][0] == "fmi2Error"
    assert answered["step-after-refusals"][0] == "fmi2OK"


@pytest.mark.parametrize("platform", CROSS)
def test_misuse_probes_answer_as_on_linux64(hosts, tmp_path, platform):
    # Same outcomes and the same messages, word for word.
    assert probes(hosts, platform, tmp_path) == probes(hosts, "linux64", tmp_path)


def test_fmi3_misuse_probes_on_linux64(hosts, tmp_path):
    answered = probes(hosts, "linux64", tmp_path, fmi3=True)
    assert answered["wrong-token"][0] == "NULL"
    assert "instantiation token" in answered["wrong-token"][1], answered["wrong-token"]
    # No logger, no way to report anything: refused (docs/MISUSE_MATRIX_FMI3.md).
    assert answered["null-logger"][0] == "NULL"
    assert answered["nan-input"][0] == "fmi3Error"
    message = answered["nan-input"][1]
    assert "fmi3SetFloat64" in message and "tau" in message and "NaN" in message, answered["nan-input"]
    assert answered["nan-input-kept-value"][0] == "unchanged"
    assert answered["null-value-array"][0] == "fmi3Error"
    assert answered["step-after-refusals"][0] == "fmi3OK"


@pytest.mark.parametrize("platform", CROSS)
def test_fmi3_misuse_probes_answer_as_on_linux64(hosts, tmp_path, platform):
    assert probes(hosts, platform, tmp_path, fmi3=True) == probes(hosts, "linux64", tmp_path, fmi3=True)


# ---------------------------------------------------------------------------
# FMU state: serialized on one platform, restored on another

STATE_STEPS = 2000  # save at t = 2 s, compare at 4 s


def state_spec(serialized: bytes | None = None) -> Spec:
    spec = Spec()
    plant = spec.fmu("plant", "FlexibleJoint")
    spec.set("plant", {"tau": 1.5, "tau_ext": -0.25})
    spec.initial_state((0.3, 0.5, 0.3, 0.5))
    spec.vrs("plant_outputs", plant, STATE)
    spec.add("steps", STATE_STEPS)
    spec.add("step_size", hex_bits(1e-3))
    if serialized is not None:
        spec.add("state", serialized.hex())
    return spec


_SAVED: dict[str, tuple[bytes, np.ndarray]] = {}


def saved(hosts, platform: str, tmp_path: Path) -> tuple[bytes, np.ndarray]:
    """The serialized state at 2 s on `platform`, and its outputs at 4 s."""
    if platform not in _SAVED:
        lines = hosts[platform].run("save", state_spec(), tmp_path)
        (state_line,) = [line for line in lines if line.startswith("state ")]
        _SAVED[platform] = (bytes.fromhex(state_line.split()[1]), rows(lines, "outputs")[0])
    return _SAVED[platform]


@pytest.mark.parametrize("platform", CROSS)
def test_serialized_state_is_the_same_bytes_on_every_platform(hosts, tmp_path, platform):
    # The format is platform-independent: the same state serializes to the
    # same bytes on little-endian x86-64 Linux, Windows and aarch64.
    native, _ = saved(hosts, "linux64", tmp_path)
    other, _ = saved(hosts, platform, tmp_path)
    assert len(native) > 0
    assert other == native


PAIRS = [(a, b) for a in PLATFORMS for b in PLATFORMS if a != b]


@pytest.mark.parametrize("saved_on, restored_on", PAIRS, ids=[f"{a}-to-{b}" for a, b in PAIRS])
def test_state_serialized_on_one_platform_restores_on_another(hosts, tmp_path, saved_on, restored_on):
    serialized, continued_there = saved(hosts, saved_on, tmp_path)
    lines = hosts[restored_on].run("restore", state_spec(serialized), tmp_path)
    continued_here = rows(lines, "outputs")[0]
    # Restored elsewhere, the run goes on exactly as it did where it was saved.
    assert np.array_equal(continued_here.view(np.uint64), continued_there.view(np.uint64)), (
        continued_here, continued_there)


# ---------------------------------------------------------------------------
# linux64: the oldest glibc it needs


def glibc_versions_needed(library: Path) -> set[tuple[int, ...]]:
    """The GLIBC_x.y symbol versions a shared library needs (objdump -T)."""
    table = subprocess.run(["objdump", "-T", str(library)], capture_output=True, text=True, check=True).stdout
    return {tuple(int(p) for p in v.split(".")) for v in re.findall(r"\bGLIBC_([0-9.]+)\b", table)}


@pytest.mark.parametrize("platform", ["linux64", "aarch64-linux"])
def test_linux_libraries_need_at_most_glibc_2_17(figures, platform):
    needed = set()
    for fmu in sorted(DIST.glob("*.fmu")):
        needed |= glibc_versions_needed(PLATFORMS[platform].library(extracted(fmu)))
    assert needed, "objdump found no GLIBC symbol version at all"
    newest = max(needed)
    figures.record(f"{platform}: newest GLIBC symbol version needed", float(".".join(map(str, newest[:2]))))
    assert newest <= OLDEST_GLIBC, f"needs GLIBC {'.'.join(map(str, newest))}, more than 2.17"


def test_glibc_check_sees_a_newer_glibc(repo_root):
    # Negative control: the native build of this machine (Debian 12, glibc
    # 2.36) needs symbols newer than 2.17, and the check must see them.
    native = repo_root / "target" / "release" / "libflexjoint_fmu.so"
    if not native.is_file():
        pytest.fail(f"{native} does not exist: scripts/build-fmus builds it", pytrace=False)
    assert max(glibc_versions_needed(native)) > OLDEST_GLIBC


# ---------------------------------------------------------------------------
# dist/aarch64/: the same FMUs with the aarch64 library in linux64/


def test_aarch64_set_holds_the_aarch64_library_in_linux64():
    fmus = sorted((DIST / "aarch64").glob("*.fmu"))
    assert [p.name for p in fmus] == [p.name for p in sorted(DIST.glob("*.fmu"))], ALL_PLATFORMS_HINT
    for path in fmus:
        assert validate_fmu(str(path)) == [], path.name
        in_set = extracted(path)
        main = extracted(DIST / path.name)
        assert in_set.guid == main.guid
        linux64 = in_set.directory / "binaries" / "linux64" / f"{in_set.model_identifier}.so"
        assert linux64.read_bytes() == PLATFORMS["aarch64-linux"].library(main).read_bytes(), path
