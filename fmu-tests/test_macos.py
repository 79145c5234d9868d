"""The macOS binaries of every FMU (binaries/darwin64 and aarch64-darwin in
FMI 2.0, x86_64-darwin and aarch64-darwin in FMI 3.0), checked without a
Mac: no macOS exists here, so they are built and read, never run.

Each library is read by tools that know Mach-O independently of the build
(Zig links them, rustc compiles them, llvm-objcopy strips them, rcodesign
signs the arm64 one): macholib (PyPI, pure Python) for the header, the load
commands and the symbol table; the export trie, which is what dyld binds
against (a symbol table's "external" symbols include globals that are not
exported), read twice, by this file's own reader and by LLVM's
`llvm-objdump --macho --exports-trie` (Debian's llvm); and rcodesign
(crates.io's apple-codesign, scripts/install-rcodesign) for the code
signature. Checked: the CPU type, a dynamic library that exports the FMI
functions and nothing else (the same set as the linux64 library of the same
FMU), no local symbols left (stripped), undefined symbols only from
libSystem (the only library it loads), the minimum macOS version (10.12 on
x86-64, 11.0 on arm64: README, "Platforms"), and on arm64 a valid ad-hoc
signature, without which macOS refuses to load it."""
from __future__ import annotations

import hashlib
import struct
import subprocess
import zipfile
from pathlib import Path

import pytest
from macholib import mach_o
from macholib.MachO import MachO
from macholib.SymbolTable import SymbolTable

from conftest import DIST, MODELS, REPO_ROOT, built, fmu_file

LIBSYSTEM = "/usr/lib/libSystem.B.dylib"
LC_DYLD_INFO, LC_DYLD_INFO_ONLY, LC_DYLD_EXPORTS_TRIE = 0x22, 0x80000022, 0x80000033


def _has_macos_binaries() -> bool:
    plant = fmu_file(MODELS[0])
    if not plant.is_file():
        return True  # then the tests fail with the build hint, as every test of dist/ does
    with zipfile.ZipFile(plant) as archive:
        return any(name.startswith("binaries/darwin64/") for name in archive.namelist())


# The release build makes the macOS libraries unless FLEXJOINT_MACOS=0 leaves
# them out (scripts/build-platform-binaries).
pytestmark = pytest.mark.skipif(not _has_macos_binaries(), reason="dist/ has no macOS libraries: "
                                "it was built with FLEXJOINT_MACOS=0")
# The exported names that are not FMI functions, each for a reason the
# build cannot remove (docs/PLATFORMS.md, "Third round"). On every platform:
# the exporter's registry hook, a #[no_mangle] Rust function through which
# fmi-exporter finds the FMU crate's models at link time (Rust has no way to
# hide a #[no_mangle] symbol; a host never calls it). On Mach-O only: the
# dylib's own header and its __dso_handle, which Zig's linker exports, and
# the two availability checks (`@available`) that
# Rust's standard library defines as weak symbols for C code on Apple
# targets; -Zdefault-visibility=hidden hides every other Rust symbol.
NOT_FMI_EVERYWHERE = {"fmi_exporter_models"}
NOT_FMI_MACH_O = {"_mh_dylib_header", "__dso_handle", "__isOSVersionAtLeast", "__isPlatformVersionAtLeast"}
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


def uleb128(data: bytes, at: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        byte = data[at]
        at += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, at


def export_trie(data: bytes) -> bytes:
    """The export trie of a 64-bit Mach-O file, found from its load commands
    (LC_DYLD_INFO's export part, or LC_DYLD_EXPORTS_TRIE with chained fixups)."""
    magic, _, _, _, ncmds, _, _, _ = struct.unpack_from("<8I", data, 0)
    assert magic == 0xFEEDFACF, hex(magic)
    at = 32
    for _ in range(ncmds):
        command, size = struct.unpack_from("<2I", data, at)
        if command in (LC_DYLD_INFO, LC_DYLD_INFO_ONLY):
            offset, length = struct.unpack_from("<2I", data, at + 40)
            return data[offset:offset + length]
        if command == LC_DYLD_EXPORTS_TRIE:
            offset, length = struct.unpack_from("<2I", data, at + 8)
            return data[offset:offset + length]
        at += size
    raise AssertionError("no export trie")


def trie_exports(trie: bytes) -> set[str]:
    """Every name with export information in the trie (mach-o/loader.h: each
    node is its terminal information, then edges labelled by name parts)."""
    names: set[str] = set()
    pending = [(0, b"")]
    while pending:
        node, prefix = pending.pop()
        terminal_size, at = uleb128(trie, node)
        if terminal_size:
            names.add(prefix.decode())
        at += terminal_size
        children, at = trie[at], at + 1
        for _ in range(children):
            end = trie.index(b"\0", at)
            label = trie[at:end]
            child, at = uleb128(trie, end + 1)
            pending.append((child, prefix + label))
    return names


def code_signature_valid(data: bytes) -> tuple[bool, str]:
    """Checks an ad-hoc code signature as macOS's kernel does for ad-hoc code:
    the CodeDirectory's hash of every page of the file up to its code limit
    (mach-o/codesign.h: a big-endian SuperBlob at LC_CODE_SIGNATURE's offset).
    (rcodesign's `verify` reports every ad-hoc signature as a problem, "no
    cryptographic signature present", and warns that it is unreliable.)"""
    magic, _, _, _, ncmds, _, _, _ = struct.unpack_from("<8I", data, 0)
    at = 32
    for _ in range(ncmds):
        command, size, offset, length = struct.unpack_from("<4I", data, at)
        if command == mach_o.LC_CODE_SIGNATURE:
            break
        at += size
    else:
        return False, "no LC_CODE_SIGNATURE"
    blob = data[offset:offset + length]
    superblob_magic, _, count = struct.unpack_from(">3I", blob, 0)
    if superblob_magic != 0xFADE0CC0:
        return False, f"superblob magic {superblob_magic:#x}"
    for index in range(count):
        slot_type, slot_offset = struct.unpack_from(">2I", blob, 12 + 8 * index)
        if slot_type != 0:  # CSSLOT_CODEDIRECTORY
            continue
        cd = blob[slot_offset:]
        cd_magic, _, _, _, hash_offset, _, _, code_slots, code_limit, hash_size, hash_type, _, page_log2 = \
            struct.unpack_from(">9I4B", cd, 0)
        if cd_magic != 0xFADE0C02 or hash_type != 2 or hash_size != 32:  # SHA-256 CodeDirectory
            return False, f"CodeDirectory magic {cd_magic:#x}, hash type {hash_type}"
        page = 1 << page_log2
        if code_limit != offset or code_slots != -(-code_limit // page):
            return False, f"code limit {code_limit} / {code_slots} slots for a signature at {offset}"
        for slot in range(code_slots):
            stored = cd[hash_offset + 32 * slot:hash_offset + 32 * (slot + 1)]
            actual = hashlib.sha256(data[slot * page:min((slot + 1) * page, code_limit)]).digest()
            if stored != actual:
                return False, f"page {slot} does not match its hash"
        return True, f"{code_slots} pages of {page} bytes hashed (SHA-256)"
    return False, "no CodeDirectory"


def llvm_exports(path: Path) -> set[str]:
    """The exports as LLVM's own Mach-O reader lists them."""
    listing = subprocess.run(["llvm-objdump", "--macho", "--exports-trie", str(path)],
                             capture_output=True, text=True, check=True)
    # "<address>  <name> [flags]", e.g. "[per-thread]" for a thread-local
    return {line.split()[1] for line in listing.stdout.splitlines() if line.startswith("0x")}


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

    def local_symbol_count(self) -> int:
        return sum(body.nlocalsym for command, body, _ in self.commands if command.cmd == mach_o.LC_DYSYMTAB)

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

    # The FMI functions and nothing else but the few names listed above:
    # what the linux64 library exports, read from the export trie (dyld's
    # list) by two readers that must agree.
    trie = trie_exports(export_trie(path.read_bytes()))
    assert trie == llvm_exports(path), "this file's trie reader and llvm-objdump disagree"
    exported = {name.removeprefix("_") for name in trie}
    linux64 = elf_exports(read_binary(fmu, "linux64", tmp_path))
    assert {n for n in linux64 if not n.startswith(("fmi2", "fmi3"))} == NOT_FMI_EVERYWHERE, sorted(linux64)[:10]
    expected = linux64 | NOT_FMI_MACH_O
    assert exported == expected, f"extra {sorted(exported - expected)[:10]}, missing {sorted(expected - exported)[:10]}"
    assert library.local_symbol_count() == 0, "local symbols left: the library was not stripped"

    # Undefined symbols only from libSystem, the one library it loads.
    dylibs = library.loaded_dylibs()
    assert dylibs == [LIBSYSTEM], dylibs
    undefined = library.symbols.undefsyms
    assert undefined, "no undefined symbol: not a library that calls libSystem"
    for symbol, name in undefined:
        ordinal = (symbol.n_desc >> 8) & 0xFF  # two-level namespace: the library it comes from
        assert ordinal == 1, f"{name!r} from library ordinal {ordinal}, not libSystem"

    assert library.minimum_macos() == oldest, library.minimum_macos()

    if folder == "aarch64-darwin" or library.has_signature():
        assert library.has_signature(), "the arm64 library is not signed: macOS would refuse it"
        valid, why = code_signature_valid(path.read_bytes())
        assert valid, why
        # A second reader of the signature: rcodesign parses it as an ad-hoc one.
        info = subprocess.run([rcodesign, "print-signature-info", str(path)], capture_output=True, text=True)
        assert info.returncode == 0 and "adhoc" in info.stdout.lower(), info.stdout + info.stderr

    # The FMI 3.0 FMU holds the same file in FMI 3.0's folder.
    fmi3 = built(DIST / "fmi3" / f"{model}.fmu")
    assert read_binary(fmi3, fmi3_folder, tmp_path / "fmi3").read_bytes() == path.read_bytes()
    print(f"{model} {folder}: {path.stat().st_size} bytes, {len(exported)} exports, {len(undefined)} undefined "
          f"from libSystem, macOS {'.'.join(map(str, oldest))}+, signed: {library.has_signature()}")


def test_a_changed_byte_breaks_the_signature(tmp_path):
    """Negative control: the signature check does hash the code."""
    path = read_binary(built(fmu_file(MODELS[0])), "aarch64-darwin", tmp_path)
    data = bytearray(path.read_bytes())
    assert code_signature_valid(bytes(data))[0]
    data[0x4000] ^= 0xFF  # in the fifth page: code the signature hashes
    assert not code_signature_valid(bytes(data))[0]
