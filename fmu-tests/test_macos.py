"""The macOS binaries of every FMU (binaries/darwin64 and aarch64-darwin in
FMI 2.0, x86_64-darwin and aarch64-darwin in FMI 3.0), checked without a
Mac: no macOS exists here, so they are built and read, never run.

Each library is read by tools that know Mach-O independently of the build
(Zig links them, rustc compiles them): macholib (PyPI, pure Python) for the
header, the load commands and the symbol table, and rcodesign (crates.io's
apple-codesign, scripts/install-rcodesign) for the code signature. Checked:
the CPU type, a dynamic library that exports the FMI functions and nothing
else (the same set as the linux64 library of the same FMU), undefined
symbols only from libSystem (the only library it loads), the minimum macOS
version (10.12 on x86-64, 11.0 on arm64: README, "Platforms"), and on arm64
a valid ad-hoc signature, without which macOS refuses to load it."""
from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import pytest
from macholib import mach_o
from macholib.MachO import MachO
from macholib.SymbolTable import SymbolTable

from conftest import DIST, MODELS, REPO_ROOT, built, fmu_file

LIBSYSTEM = "/usr/lib/libSystem.B.dylib"


def _has_macos_binaries() -> bool:
    plant = fmu_file(MODELS[0])
    if not plant.is_file():
        return True  # then the tests fail with the build hint, as every test of dist/ does
    with zipfile.ZipFile(plant) as archive:
        return any(name.startswith("binaries/darwin64/") for name in archive.namelist())


# The release build makes the macOS libraries only with FLEXJOINT_MACOS=1 until
# they are on by default (scripts/build-platform-binaries, issue 23).
pytestmark = pytest.mark.skipif(not _has_macos_binaries(), reason="dist/ has no macOS libraries: "
                                "FLEXJOINT_MACOS=1 scripts/build-fmus --all-platforms builds them")
# folder (FMI 2.0), folder (FMI 3.0), CPU type, oldest macOS
MACOS = [
    ("darwin64", "x86_64-darwin", 0x01000007, (10, 12, 0)),
    ("aarch64-darwin", "aarch64-darwin", 0x0100000C, (11, 0, 0)),
]


def read_binary(fmu: Path, folder: str, tmp_path: Path) -> Path:
    identifier = fmu.stem
    suffix = "dylib" if "darwin" in folder else "so"
    with zipfile.ZipFile(fmu) as archive:
        name = f"binaries/{folder}/{identifier}.{suffix}"
        assert name in archive.namelist(), f"{fmu.name} has no {name}"
        path = tmp_path / folder / f"{identifier}.{suffix}"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(archive.read(name))
    return path


def elf_exports(library: Path) -> set[str]:
    """The functions the linux64 library exports (binutils' nm)."""
    listing = subprocess.run(["nm", "-D", "--defined-only", str(library)], capture_output=True, text=True, check=True)
    return {fields[-1] for fields in (line.split() for line in listing.stdout.splitlines()) if len(fields) >= 3}


def version(encoded: int) -> tuple[int, int, int]:
    """A Mach-O version, xxxx.yy.zz in nibbles."""
    return encoded >> 16, (encoded >> 8) & 0xFF, encoded & 0xFF


class MachOLibrary:
    def __init__(self, path: Path):
        self.path = path
        machine = MachO(str(path))
        assert len(machine.headers) == 1, "one architecture per file (no universal binary)"
        self.header = machine.headers[0]
        self.commands = self.header.commands
        self.symbols = SymbolTable(machine, self.header)

    def loaded_dylibs(self) -> list[str]:
        return [data.rstrip(b"\0").decode() for command, _, data in self.commands
                if command.cmd in (mach_o.LC_LOAD_DYLIB, mach_o.LC_LOAD_WEAK_DYLIB, mach_o.LC_REEXPORT_DYLIB)]

    def minimum_macos(self) -> tuple[int, int, int]:
        for command, body, _ in self.commands:
            if command.cmd == mach_o.LC_BUILD_VERSION:
                assert body.platform == 1, f"platform {body.platform} is not macOS"  # PLATFORM_MACOS
                return version(body.minos)
            if command.cmd == mach_o.LC_VERSION_MIN_MACOSX:
                return version(body.version)
        raise AssertionError("no minimum macOS version")

    def has_signature(self) -> bool:
        return any(command.cmd == mach_o.LC_CODE_SIGNATURE for command, _, _ in self.commands)


@pytest.fixture(scope="session")
def rcodesign() -> str:
    result = subprocess.run([str(REPO_ROOT / "scripts" / "install-rcodesign")], capture_output=True, text=True)
    if result.returncode != 0:
        pytest.fail(f"scripts/install-rcodesign failed:\n{result.stderr}", pytrace=False)
    return result.stdout.strip()


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("folder, fmi3_folder, cpu_type, oldest", MACOS, ids=[m[0] for m in MACOS])
def test_the_macos_library(model, folder, fmi3_folder, cpu_type, oldest, tmp_path, rcodesign):
    fmu = built(fmu_file(model))
    path = read_binary(fmu, folder, tmp_path)
    library = MachOLibrary(path)
    assert library.header.header.cputype == cpu_type, hex(library.header.header.cputype)
    assert library.header.header.filetype == mach_o.MH_DYLIB

    # The FMI functions and nothing else: what the linux64 library exports.
    exported = {name.decode().removeprefix("_") for _, name in library.symbols.extdefsyms}
    expected = elf_exports(read_binary(fmu, "linux64", tmp_path))
    assert exported == expected, f"extra {sorted(exported - expected)[:10]}, missing {sorted(expected - exported)[:10]}"
    assert exported and all(name.startswith(("fmi2", "fmi3")) for name in exported), sorted(exported)[:10]

    # Undefined symbols only from libSystem, the one library it loads.
    dylibs = library.loaded_dylibs()
    assert dylibs == [LIBSYSTEM], dylibs
    undefined = library.symbols.undefsyms
    assert undefined, "no undefined symbol: not a library that calls libSystem"
    for symbol, name in undefined:
        ordinal = (symbol.n_desc >> 8) & 0xFF  # two-level namespace: the library it comes from
        assert ordinal == 1, f"{name!r} from library ordinal {ordinal}, not libSystem"

    assert library.minimum_macos() == oldest, library.minimum_macos()

    signature = subprocess.run([rcodesign, "verify", str(path)], capture_output=True, text=True)
    if folder == "aarch64-darwin":
        assert library.has_signature(), "the arm64 library is not signed: macOS would refuse it"
        assert signature.returncode == 0, signature.stdout + signature.stderr
    elif library.has_signature():
        assert signature.returncode == 0, signature.stdout + signature.stderr

    # The FMI 3.0 FMU holds the same file in FMI 3.0's folder.
    fmi3 = built(DIST / "fmi3" / f"{model}.fmu")
    assert read_binary(fmi3, fmi3_folder, tmp_path / "fmi3").read_bytes() == path.read_bytes()
    print(f"{model} {folder}: {path.stat().st_size} bytes, {len(exported)} exports, {len(undefined)} undefined "
          f"from libSystem, macOS {'.'.join(map(str, oldest))}+, signed: {library.has_signature()}")


def test_a_changed_byte_breaks_the_signature(tmp_path, rcodesign):
    """Negative control: rcodesign's verify does read the signature."""
    path = read_binary(built(fmu_file(MODELS[0])), "aarch64-darwin", tmp_path)
    data = bytearray(path.read_bytes())
    data[0x4000] ^= 0xFF  # in the first page past the header: code the signature hashes
    path.write_bytes(bytes(data))
    assert subprocess.run([rcodesign, "verify", str(path)], capture_output=True).returncode != 0
