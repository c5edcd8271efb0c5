"""The stub python/bezga/_core.pyi names what bezga._core exports, no more and no less, and ships
with py.typed beside the package."""

from __future__ import annotations

import ast
from pathlib import Path

import bezga
from bezga import _core


def _stub() -> ast.Module:
    return ast.parse((Path(bezga.__file__).parent / "_core.pyi").read_text(encoding="utf-8"))


def _public(names) -> set[str]:
    return {n for n in names if not n.startswith("_")}


def _stub_names(body: list[ast.stmt]) -> set[str]:
    names: set[str] = set()
    for node in body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names |= {t.id for t in node.targets if isinstance(t, ast.Name)}
    return names


def test_the_stub_names_what_core_exports_and_nothing_else():
    tree = _stub()
    assert _public(_stub_names(tree.body)) == _public(dir(_core))
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            have = _public(dir(getattr(_core, node.name)))
            assert _public(_stub_names(node.body)) == have, node.name


def test_the_stub_and_py_typed_ship_in_the_package():
    folder = Path(bezga.__file__).parent
    assert (folder / "py.typed").is_file() and (folder / "_core.pyi").is_file()


def test_a_name_left_out_of_the_stub_is_caught():
    tree = _stub()
    kept = [n for n in tree.body if not (isinstance(n, ast.ClassDef) and n.name == "PlanResult")]
    assert _public(dir(_core)) - _public(_stub_names(kept)) == {"PlanResult"}
