"""The module paths of bezga 0.1 that moved, kept importable for one release.

``import bezga.plots`` (or ``from bezga import plots``) still works and gives the module at its new
path, ``bezga.viz.plots``, with a DeprecationWarning that names it. A 0.1 module whose contents went to
several modules (``bezga.summary``, ``bezga.jobs``) imports as one module holding the public names of
all of them, under their 0.1 names. CHANGELOG.md lists the moves.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types
import warnings

MOVED: dict[str, str] = {
    "bezga.config": "bezga.io.config",
    "bezga.log": "bezga.io.log",
    "bezga.plots": "bezga.viz.plots",
    "bezga.animate": "bezga.viz.animate",
    "bezga.paper": "bezga.experiments.paper",
    "bezga.paper_results": "bezga.experiments.paper_results",
}
"""0.1 path -> the one module that holds it now."""

SPLIT: dict[str, tuple[str, ...]] = {
    "bezga.summary": (
        "bezga.experiments.summary",
        "bezga.experiments.paper_results",
        "bezga.commands.plan_summary",
        "bezga.report.tables",
        "bezga.report.text",
        "bezga.smoothness",
    ),
    "bezga.jobs": (
        "bezga.commands.plan",
        "bezga.commands.survey",
        "bezga.commands.runs",
        "bezga.commands.progress",
        "bezga.io.config:SEED_POINTS",
        "bezga.report.text:vector as format_vector",
    ),
}
"""0.1 path -> the modules (or ``module:name [as old name]``) whose public names it held."""


def _new_path(fullname: str) -> str:
    return MOVED.get(fullname) or ", ".join(sorted({part.split(":")[0] for part in SPLIT[fullname]}))


class _Alias(importlib.abc.Loader):
    def __init__(self, fullname: str) -> None:
        self.fullname = fullname
        self.own_spec: importlib.machinery.ModuleSpec | None = None

    def create_module(self, spec):
        if self.fullname in MOVED:
            module = importlib.import_module(MOVED[self.fullname])
            self.own_spec = module.__spec__
            return module
        return _gathered(self.fullname, SPLIT[self.fullname])

    def exec_module(self, module) -> None:
        # The import system has just given the module the old name's spec: the module at its new
        # path keeps its own, or its relative imports would resolve against the old package.
        if self.own_spec is not None:
            module.__spec__ = self.own_spec


def _gathered(fullname: str, parts: tuple[str, ...]) -> types.ModuleType:
    """One module holding the public names of ``parts``, the first part's winning a clash."""
    module = types.ModuleType(fullname, f"bezga 0.1's {fullname}, now {_new_path(fullname)}.")
    names: list[str] = []
    for part in reversed(parts):
        source, _, picked = part.partition(":")
        found = importlib.import_module(source)
        if picked:
            name, _, alias = picked.partition(" as ")
            setattr(module, alias or name, getattr(found, name))
            names.append(alias or name)
            continue
        public = getattr(found, "__all__", [n for n in vars(found) if not n.startswith("_")])
        for name in public:
            setattr(module, name, getattr(found, name))
        names += public
    module.__all__ = sorted(set(names))  # type: ignore[attr-defined]
    return module


class _MovedFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        if fullname not in MOVED and fullname not in SPLIT:
            return None
        warnings.warn(
            f"{fullname} moved to {_new_path(fullname)}; the old name goes in the next release",
            DeprecationWarning,
            stacklevel=3,
        )
        return importlib.util.spec_from_loader(fullname, _Alias(fullname))


def install() -> None:
    if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _MovedFinder())


def module_getattr(name: str):
    """``bezga.plots`` as an attribute (``import bezga; bezga.plots``) after the same warning."""
    if f"bezga.{name}" in MOVED or f"bezga.{name}" in SPLIT:
        return importlib.import_module(f"bezga.{name}")
    raise AttributeError(f"module 'bezga' has no attribute {name!r}")
