"""The C++ tree keeps its layout (README "Layout"), read from the files alone.

The core's folders are layers, each including only the layers before it: core, kinematics,
geometry, collision, analysis, then planning and trajectory, peers that may not include each
other. ``cpp/src/detail`` holds private helpers any layer may use, ranked with core. Only
``cpp/bindings`` knows Python; private headers stay out of ``cpp/include``, which is all that is
installed; the CMake source list and the sources on disk are the same files; and no comment cites a
tracker's numbers (the code must read on its own).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CPP = ROOT / "cpp"
INCLUDE = CPP / "include"
PUBLIC = INCLUDE / "bezga"
SRC = CPP / "src"
BINDINGS = CPP / "bindings"

LAYERS = {
    "core": 0,
    "kinematics": 1,
    "geometry": 2,
    "collision": 3,
    "analysis": 4,
    "planning": 5,
    "trajectory": 5,
}
PRIVATE_HELPERS = "detail"  # cpp/src/detail: ranked with core
UMBRELLA = PUBLIC / "bezga.hpp"

INCLUDE_LINE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*([<"])([^>"]+)[>"]', re.M)
CXX_SUFFIXES = (".hpp", ".h", ".cpp", ".cc", ".c")


def core_files() -> list[Path]:
    """Every header and source of the core (bindings excluded), in a stable order."""
    files = [p for p in PUBLIC.rglob("*") if p.suffix in CXX_SUFFIXES]
    files += [p for p in SRC.rglob("*") if p.suffix in CXX_SUFFIXES]
    return sorted(files)


def includes(path: Path) -> list[tuple[str, str]]:
    """(delimiter, name) of each #include of a file."""
    return INCLUDE_LINE.findall(path.read_text(encoding="utf-8"))


def resolve(path: Path, delimiter: str, name: str) -> Path | None:
    """The file of the core an include names, or None for a header from outside the repository."""
    if name.startswith("bezga/"):
        return INCLUDE / name
    if delimiter == '"':
        for base in (path.parent, SRC):
            if (base / name).is_file():
                return base / name
        return path.parent / name  # names no file: reported by the caller
    return None


def layer_of(path: Path) -> str:
    """The layer folder a core file belongs to (cpp/include/bezga/<layer>/..., cpp/src/<layer>/...)."""
    top = path.relative_to(PUBLIC if path.is_relative_to(PUBLIC) else SRC).parts[0]
    return "core" if top == PRIVATE_HELPERS else top


def rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def test_every_core_file_sits_in_a_layer_folder():
    misplaced = [rel(p) for p in core_files() if p != UMBRELLA and layer_of(p) not in LAYERS]
    assert not misplaced, f"not in a layer folder ({', '.join(LAYERS)}, src/{PRIVATE_HELPERS}): {misplaced}"


def test_each_layer_includes_only_the_layers_before_it():
    wrong = []
    for path in core_files():
        layer = layer_of(path)
        if path == UMBRELLA or layer not in LAYERS:  # the umbrella; a misplaced file fails the test above
            continue
        for delimiter, name in includes(path):
            target = resolve(path, delimiter, name)
            if target is None:
                continue
            if not target.is_file():
                wrong.append(f"{rel(path)} includes {name}, which is no file of the core")
            elif target == UMBRELLA:
                wrong.append(f"{rel(path)} includes the umbrella header {name}")
            elif (to := layer_of(target)) not in LAYERS:
                wrong.append(f"{rel(path)} includes {name}, which is in no layer")
            elif to != layer and LAYERS[to] >= LAYERS[layer]:
                wrong.append(f"{rel(path)} ({layer}) includes {name} ({to})")
    assert not wrong, "\n".join(wrong)


def test_the_umbrella_header_includes_every_public_header_but_test_hooks():
    public = {p.relative_to(INCLUDE).as_posix() for p in PUBLIC.rglob("*.hpp")} - {"bezga/bezga.hpp"}
    umbrella = {name for _, name in includes(UMBRELLA)}
    assert umbrella <= public, f"the umbrella names no such header: {sorted(umbrella - public)}"
    # A header left out holds only test hooks (namespace bezga::detail, e.g. kinematics/kernel_items.hpp).
    for name in sorted(public - umbrella):
        text = (INCLUDE / name).read_text(encoding="utf-8")
        namespaces = set(re.findall(r"^namespace\s+([\w:]+)", text, flags=re.M))
        assert namespaces == {"bezga::detail"}, f"{name} is public but not in bezga/bezga.hpp"


def test_only_the_bindings_know_python():
    knowing = []
    for path in sorted(CPP.rglob("*")):
        if path.is_relative_to(BINDINGS) or path.suffix not in CXX_SUFFIXES:
            continue
        for _, name in includes(path):
            if name.startswith("pybind11") or name == "Python.h":
                knowing.append(f"{rel(path)} includes {name}")
    assert not knowing, "\n".join(knowing)
    assert "pybind11" not in (CPP / "CMakeLists.txt").read_text(encoding="utf-8")


def test_private_headers_stay_out_of_the_installed_tree():
    assert not [rel(p) for p in INCLUDE.rglob(PRIVATE_HELPERS) if p.is_dir()]
    public_reaching_private = [
        f"{rel(path)} includes {name}"
        for path in core_files()
        if path.is_relative_to(INCLUDE)
        for delimiter, name in includes(path)
        if (target := resolve(path, delimiter, name)) is not None and target.is_relative_to(SRC)
    ]
    assert not public_reaching_private, "\n".join(public_reaching_private)
    cmake = (CPP / "CMakeLists.txt").read_text(encoding="utf-8")
    assert re.findall(r"install\(DIRECTORY\s+(\S+)", cmake) == ["include/bezga"]


def listed_sources(cmake: Path) -> set[Path]:
    """The .cpp files a CMakeLists.txt names under src/, each ${v} of a foreach over _variants expanded."""
    text = cmake.read_text(encoding="utf-8")
    variants = re.search(r"set\(_variants\s+([^)]*)\)", text)
    listed = set()
    for name in re.findall(r"\bsrc/[\w/${}.]+\.cpp", text):
        if "${v}" in name:
            assert variants, f"{name} is expanded over _variants, which {rel(cmake)} does not set"
            listed |= {CPP / name.replace("${v}", v) for v in variants.group(1).split()}
        else:
            listed.add(CPP / name)
    return listed


def test_the_source_list_is_the_sources_on_disk():
    listed = listed_sources(CPP / "CMakeLists.txt")
    on_disk = set(SRC.rglob("*.cpp"))
    assert not sorted(rel(p) for p in on_disk - listed), "sources missing from cpp/CMakeLists.txt"
    assert not sorted(rel(p) for p in listed - on_disk), "cpp/CMakeLists.txt lists files that do not exist"


def test_the_bindings_list_is_their_sources_on_disk():
    text = (BINDINGS / "CMakeLists.txt").read_text(encoding="utf-8")
    listed = set(re.findall(r"\b(\w+\.cpp)\b", text))
    assert listed == {p.name for p in BINDINGS.glob("*.cpp")}


# "issue N", "issues N, M", "(#N)" with N a number: a tracker's. Hex colours and #include are not.
TRACKER_NUMBER = re.compile(r"\bissues?\s+#?\d+|(?:^|[\s(\[,;])#\d{1,5}\b(?![\w-])", re.I | re.M)
CITING_PLACES = ("cpp", "python", "tests", "bench", "fuzz")
CITING_SUFFIXES = (".py", ".pyi", ".hpp", ".h", ".cpp", ".cc", ".c", ".cmake", ".txt")


def test_no_comment_cites_a_tracker_number():
    citing = []
    for place in CITING_PLACES:
        for path in sorted((ROOT / place).rglob("*")):
            if path.suffix not in CITING_SUFFIXES or "__pycache__" in path.parts:
                continue
            for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
                if TRACKER_NUMBER.search(line):
                    citing.append(f"{rel(path)}:{number}: {line.strip()}")
    assert not citing, "\n".join(citing)
