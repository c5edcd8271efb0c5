"""The module paths of bezga 0.1 still import for one release, with a DeprecationWarning naming the
new path, and hold the names they held (bezga._moved)."""

from __future__ import annotations

import importlib
import sys

import pytest

from bezga import _moved

SUMMARY_01 = [
    "JUMP_RAD",
    "POINTS_NOTE",
    "SEED_ROBOTS",
    "SEED_STRAIGHT_LINE",
    "SEED_TABLE4",
    "SEED_TABLE5",
    "SeedRow",
    "Smoothness",
    "paper_summary",
    "plan_summary",
    "plural",
    "reason_text",
    "run_lines",
    "smoothness",
    "status_section",
    "status_text",
]
JOBS_01 = [
    "SEED_POINTS",
    "PlanRun",
    "RunProgress",
    "check_plan",
    "plan_logged",
    "run_plan",
    "run_survey",
    "trajectory_for",
    "write_log_for",
    "format_vector",
    "now_text",
]


@pytest.fixture
def fresh(monkeypatch):
    """Import an old path as if for the first time."""

    def load(name: str):
        monkeypatch.delitem(sys.modules, name, raising=False)
        with pytest.warns(DeprecationWarning, match=f"{name} moved to"):
            return importlib.import_module(name)

    return load


@pytest.mark.parametrize("old", sorted(_moved.MOVED))
def test_a_moved_module_is_the_new_one(old, fresh):
    new = importlib.import_module(_moved.MOVED[old])
    assert fresh(old) is new
    assert new.__spec__.name == new.__name__ == _moved.MOVED[old]  # its relative imports still resolve


@pytest.mark.parametrize(("old", "names"), [("bezga.summary", SUMMARY_01), ("bezga.jobs", JOBS_01)])
def test_a_split_module_holds_its_01_names(old, names, fresh):
    module = fresh(old)
    missing = [name for name in names if not hasattr(module, name)]
    assert not missing


def test_the_split_names_are_the_new_objects(fresh):
    from bezga.commands.plan import run_plan
    from bezga.report.text import status_text, vector
    from bezga.smoothness import smoothness

    summary, jobs = fresh("bezga.summary"), fresh("bezga.jobs")
    assert summary.smoothness is smoothness and summary.status_text is status_text
    assert jobs.run_plan is run_plan and jobs.format_vector is vector


def test_an_old_name_as_an_attribute_of_bezga(monkeypatch):
    import bezga

    monkeypatch.delitem(sys.modules, "bezga.summary", raising=False)
    monkeypatch.delattr(bezga, "summary", raising=False)  # set by an earlier import
    with pytest.warns(DeprecationWarning, match="bezga.summary moved to"):
        assert bezga.summary.plural(2, "switch", "switches") == "2 switches"
