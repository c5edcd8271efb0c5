"""The module paths of bezga 0.1 that moved to subpackages, kept importable for one release.

``import bezga.plots`` (or ``from bezga import plots``) still works and gives the module at its new
path, ``bezga.viz.plots``, with a DeprecationWarning that names it. CHANGELOG.md lists the moves.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

MOVED = {
    "bezga.config": "bezga.io.config",
    "bezga.log": "bezga.io.log",
    "bezga.plots": "bezga.viz.plots",
    "bezga.animate": "bezga.viz.animate",
    "bezga.paper": "bezga.experiments.paper",
    "bezga.paper_results": "bezga.experiments.paper_results",
    "bezga.summary": "bezga.experiments.summary",
    "bezga.jobs": "bezga.experiments.jobs",
}


class _Alias(importlib.abc.Loader):
    def __init__(self, target: str) -> None:
        self.target = target

    def create_module(self, spec):
        return importlib.import_module(self.target)

    def exec_module(self, module) -> None:
        pass


class _MovedFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        new = MOVED.get(fullname)
        if new is None:
            return None
        warnings.warn(
            f"{fullname} moved to {new}; the old name goes in the next release", DeprecationWarning, stacklevel=3
        )
        return importlib.util.spec_from_loader(fullname, _Alias(new))


def install() -> None:
    if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _MovedFinder())


def module_getattr(name: str):
    """``bezga.plots`` as an attribute (``import bezga; bezga.plots``) after the same warning."""
    if f"bezga.{name}" in MOVED:
        return importlib.import_module(f"bezga.{name}")
    raise AttributeError(f"module 'bezga' has no attribute {name!r}")
