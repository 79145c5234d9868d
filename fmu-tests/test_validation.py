"""Static checks of every built FMU: fmpy's validator, the archive layout,
the documentation and the units. Runs once per FMU found in dist/."""

import html
import re
import zipfile
from html.parser import HTMLParser
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

ELF_MAGIC = b"\x7fELF"
PE_MAGIC = b"MZ"
# The binaries every FMU of dist/ carries (scripts/build-fmus --all-platforms;
# docs/PLATFORMS.md): folder, extension, magic number of the file.
SHIPPED_BINARIES = [("linux64", "so", ELF_MAGIC), ("win64", "dll", PE_MAGIC), ("aarch64-linux", "so", ELF_MAGIC)]


def test_dist_holds_the_plant(dist_fmus, plant_path):
    # Both fixtures fail with "run scripts/build-fmus" when nothing is built.
    print("FMUs in dist/:", ", ".join(p.name for p in dist_fmus))
    assert plant_path in dist_fmus


def test_fmpy_validation_reports_no_problem(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], f"{fmu_path.name}: " + "\n".join(problems)


# ---------------------------------------------------------------------------
# Archive layout (FMI 2.0 section 2.3)


def layout_problems(archive: zipfile.ZipFile, identifier: str) -> list[str]:
    """What is wrong with the layout of an FMU archive."""
    names = archive.namelist()
    problems = []
    for name in names:
        if "\\" in name:
            problems.append(f"backslash in {name!r}")
        if name.startswith(("./", "/")):
            problems.append(f"{name!r} has a ./ or / prefix")
        if ".." in name.split("/"):
            problems.append(f"{name!r} climbs out of the archive")
    if "modelDescription.xml" not in names:
        problems.append("no modelDescription.xml at the root")
    # Case matters on Linux: the file name must be the identifier exactly.
    for folder, extension, magic in SHIPPED_BINARIES:
        binary = f"binaries/{folder}/{identifier}.{extension}"
        if binary not in names:
            problems.append(f"no {binary}")
        elif archive.read(binary)[: len(magic)] != magic:
            problems.append(f"{binary} is not a {extension} file")
    if "documentation/index.html" not in names:
        problems.append("no documentation/index.html")
    if archive.testzip() is not None:
        problems.append("corrupt entry")
    return problems


def test_zip_layout(fmu_path):
    identifier = read_model_description(str(fmu_path)).coSimulation.modelIdentifier
    with zipfile.ZipFile(fmu_path) as archive:
        problems = layout_problems(archive, identifier)
    assert problems == [], f"{fmu_path.name}: {problems}"


@pytest.mark.parametrize(
    "damage, rename, expected",
    [
        ("dot-slash prefix", lambda n: "./" + n, "prefix"),
        ("backslashes", lambda n: n.replace("/", "\\"), "backslash"),
        ("no documentation", lambda n: None if n.startswith("documentation/") else n, "documentation"),
        ("binary misnamed", lambda n: n.replace(".so", ".SO"), "binaries/linux64"),
        ("no win64", lambda n: None if n.startswith("binaries/win64/") else n, "binaries/win64"),
        ("aarch64 in a 2.0-only folder", lambda n: n.replace("aarch64-linux", "linuxarm64"), "binaries/aarch64-linux"),
        ("description in a folder", lambda n: "fmu/" + n if n == "modelDescription.xml" else n, "modelDescription"),
    ],
    ids=["dot-slash", "backslashes", "no-documentation", "binary-misnamed", "no-win64", "aarch64-misplaced",
         "description-in-folder"],
)
def test_layout_check_detects_damage(plant_path, tmp_path, damage, rename, expected):
    # Negative control: the checker must see each kind of damage in a copy of
    # the plant FMU whose entries were renamed.
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(plant_path) as old, zipfile.ZipFile(broken, "w") as new:
        for info in old.infolist():
            name = rename(info.filename)
            if name is not None:
                new.writestr(name, old.read(info.filename))
    with zipfile.ZipFile(broken) as archive:
        problems = layout_problems(archive, "FlexibleJoint")
    assert any(expected in p for p in problems), f"{damage} not detected: {problems}"


# ---------------------------------------------------------------------------
# Documentation


class _TextAndCode(HTMLParser):
    """Collects the visible text of an HTML page and the text of its <code>."""

    def __init__(self):
        super().__init__()
        self.text: list[str] = []
        self.code: list[str] = []
        self._in_code = 0

    def handle_starttag(self, tag, attrs):
        self._in_code += tag == "code"

    def handle_endtag(self, tag):
        self._in_code -= tag == "code"

    def handle_data(self, data):
        self.text.append(data)
        if self._in_code:
            self.code.append(data.strip())


def _documentation(fmu_path: Path) -> str:
    with zipfile.ZipFile(fmu_path) as archive:
        return archive.read("documentation/index.html").decode("utf-8")


def unmentioned_variables(page: str, names: list[str]) -> list[str]:
    parser = _TextAndCode()
    parser.feed(page)
    text = html.unescape(" ".join(parser.text))
    missing = []
    for name in names:
        # As a whole word: single-letter names like "k" or "I" must not be
        # found inside other words. The generated table also puts each name
        # in its own <code> cell.
        as_word = re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", text)
        if not as_word or name not in parser.code:
            missing.append(name)
    return missing


def test_documentation_mentions_every_variable(fmu_path):
    names = [v.name for v in read_model_description(str(fmu_path)).modelVariables]
    missing = unmentioned_variables(_documentation(fmu_path), names)
    assert not missing, f"{fmu_path.name}: documentation does not mention {missing}"


def test_documentation_check_detects_a_missing_variable(plant_path):
    # Negative control: the same page does not mention an invented name, nor
    # a real one once its table row is removed.
    page = _documentation(plant_path)
    assert unmentioned_variables(page, ["no_such_variable"]) == ["no_such_variable"]
    without_row = re.sub(r"<tr><td><code>max_step</code>.*?</tr>", "", page)
    assert "max_step" in unmentioned_variables(without_row, ["max_step"])


def test_documentation_belongs_to_this_build(fmu_path):
    # The page states the GUID: a page from another build would differ.
    md = read_model_description(str(fmu_path))
    assert md.guid in _documentation(fmu_path), f"{fmu_path.name}: documentation does not state GUID {md.guid}"


def listed_platforms(page: str) -> set[str]:
    """The binary folders the documentation lists (its "Platforms" section)."""
    return set(re.findall(r"<li><code>binaries/([^/<]+)/</code>", page))


def test_documentation_lists_the_platforms_of_its_binaries(fmu_path):
    with zipfile.ZipFile(fmu_path) as archive:
        folders = {n.split("/")[1] for n in archive.namelist() if n.startswith("binaries/") and not n.endswith("/")}
    page = _documentation(fmu_path)
    assert listed_platforms(page) == folders, f"{fmu_path.name}: the page lists {listed_platforms(page)}, has {folders}"
    assert folders >= {folder for folder, _, _ in SHIPPED_BINARIES}
    # What each folder holds, read from the binary's header by the packager.
    assert "<code>binaries/win64/</code>: PE x86-64" in page
    assert "<code>binaries/aarch64-linux/</code>: ELF aarch64" in page


# ---------------------------------------------------------------------------
# Units


def _unit_of(variable):
    if variable.unit:
        return variable.unit
    return variable.declaredType.unit if variable.declaredType is not None else None


def test_every_unit_used_is_defined(fmu_path):
    md = read_model_description(str(fmu_path))
    units = {u.name: u for u in md.unitDefinitions}
    for v in md.modelVariables:
        unit = _unit_of(v)
        if unit is None:
            continue
        assert unit in units, f"{v.name}: unit {unit!r} not in UnitDefinitions {sorted(units)}"
        if v.displayUnit:
            offered = [d.name for d in units[unit].displayUnits]
            assert v.displayUnit in offered, f"{v.name}: displayUnit {v.displayUnit!r} not defined for {unit}"


def test_every_real_of_the_plant_has_a_defined_unit(plant_path):
    md = read_model_description(str(plant_path))
    units = {u.name for u in md.unitDefinitions}
    reals = [v for v in md.modelVariables if v.type == "Real"]
    assert reals, "the plant declares no Real variable"
    without = [v.name for v in reals if _unit_of(v) not in units]
    assert not without, f"Real variables without a defined unit: {without}"
    print("plant units:", {v.name: _unit_of(v) for v in reals})


# ---------------------------------------------------------------------------
# Freshness


def test_packaged_description_matches_the_committed_copy(fmu_path, repo_root):
    # modelDescription/<Model>.xml is the committed reference (cargo test
    # compares it with the generator); a difference here means dist/ is stale.
    # The committed copy leaves out generationDateAndTime, the one attribute
    # that depends on the commit (docs/USING.md, "The FMUs"); the packaged one has it.
    committed = repo_root / "modelDescription" / f"{fmu_path.stem}.xml"
    if not committed.exists():
        pytest.skip(f"no committed {committed.relative_to(repo_root)}")
    with zipfile.ZipFile(fmu_path) as archive:
        packaged = archive.read("modelDescription.xml").decode("utf-8")
    stamps = re.findall(r' generationDateAndTime="[^"]*"', packaged)
    assert len(stamps) == 1, f"{fmu_path.name}: {len(stamps)} generationDateAndTime attributes"
    assert packaged.replace(stamps[0], "", 1) == committed.read_text(encoding="utf-8"), (
        f"{fmu_path.name} differs from {committed.relative_to(repo_root)}: run scripts/build-fmus"
    )
