"""Clearance and self-collision certified between the samples (cpp/include/bezga/analysis/between_samples.hpp)
as bezga.analyse_path and a result's status report it, on the IRB 2400 with its own meshes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from irb2400_meshes import irb2400

import bezga

BOX = bezga.Box((0.9, -0.3, 0.0), (1.3, 0.3, 0.4))
DOWN = (0.0, math.pi / 2, 0.0)


@pytest.fixture(scope="module")
def meshed_srdf():
    return irb2400(srdf=True)


def straight(points: int) -> np.ndarray:
    return np.linspace((0.9, 0.2, 1.1), (0.9, -0.2, 1.1), points)


def test_a_dense_path_is_certified_between_its_samples_and_the_summary_says_so(meshed_srdf):
    path = straight(50)
    report = bezga.analyse_path(meshed_srdf, path, rpy=DOWN, obstacles=[BOX], clearance_per_point=False)
    assert report.executable
    assert report.between_checked
    assert report.between_segments == 49
    assert report.between_clearance_index == -1 and report.between_clearance_failure == "none"
    assert report.between_self_index == -1 and report.between_self_failure == "none"
    assert report.safe_distance <= report.between_clearance_bound <= report.arm_clearance
    assert 0 < report.between_self_distance_bound < math.inf
    assert report.between_threshold == report.safe_distance
    assert "certified between samples (clearance >= " in report.summary()
    off = bezga.analyse_path(
        meshed_srdf, path, rpy=DOWN, obstacles=[BOX], clearance_per_point=False, certify_between_samples=False
    )
    assert not off.between_checked
    assert off.arm_clearance == report.arm_clearance
    assert "certified" not in off.summary()


def test_the_status_of_a_certified_path_is_unchanged(meshed_srdf):
    scenario = bezga.Scenario(start=(0.9, 0.2, 1.1), goal=(0.9, -0.2, 1.1), rpy=DOWN, points=50, obstacles=[BOX])
    result = bezga.Planner(meshed_srdf, scenario, bezga.GAConfig()).straight_line()
    assert result.status == "executable", result.reason
    assert "between samples" not in result.reason


def test_a_safe_distance_the_segments_cannot_be_certified_above_is_said(meshed_srdf):
    # The samples' own clearance is the ceiling: asked for more, every segment's ends already fail,
    # which is the samples' check to say, not the certificate's.
    path = straight(50)
    report = bezga.analyse_path(meshed_srdf, path, rpy=DOWN, obstacles=[BOX], clearance_per_point=False)
    above = bezga.analyse_path(
        meshed_srdf, path, rpy=DOWN, obstacles=[BOX], clearance_per_point=False, safe_distance=report.arm_clearance + 10
    )
    assert above.between_checked
    assert above.between_clearance_index == -1
    assert math.isinf(above.between_clearance_bound)


def test_bad_input_names_the_field(meshed_srdf):
    with pytest.raises(TypeError, match="certify_between_samples"):
        bezga.analyse_path(meshed_srdf, straight(5), rpy=DOWN, certify_between_samples=1)


# The tool point of an arm without a tool mesh, 20 cm below the flange (the tool pointing down),
# crosses a plate 2 mm thick in the middle of the straight path, between samples 24 and 25 (4.1 mm
# either side of it): every sample is clear of the plate by 3 mm, and no link comes near it.
TCP = np.eye(4)
TCP[2, 3] = 0.2
PLATE = bezga.Box((0.87, -0.001, 1.07), (0.93, 0.001, 1.13))
PLATE_ASIDE = bezga.Box((0.87, -0.001, 1.15), (0.93, 0.001, 1.2))  # above the tool point, below the flange


@pytest.fixture(scope="module")
def tooled(meshed_srdf):
    return meshed_srdf.with_tool(TCP)


def plate_scenario(plate) -> bezga.Scenario:
    return bezga.Scenario(
        start=(0.9, 0.2, 1.1), goal=(0.9, -0.2, 1.1), rpy=DOWN, points=50, obstacles=[BOX, plate], safe_distance=0.002
    )


def test_a_tool_point_clipping_a_thin_box_between_samples_is_not_executable(tooled):
    result = bezga.Planner(tooled, plate_scenario(PLATE), bezga.GAConfig()).straight_line()
    assert result.tool_clearance > 0.002  # at every sample the tool point is clear of the plate
    assert result.clearance > 0.002  # and so is every link
    assert result.status == "not-found"
    assert "between points 24 and 25 the tool comes within 0.000 m of box 1, safe distance 0.002 m" in result.reason
    report = bezga.analyse_path(tooled, straight(50), rpy=DOWN, obstacles=[BOX, PLATE], safe_distance=0.002)
    assert report.between_clearance_failure == "violated"
    assert (report.between_clearance_index, report.between_clearance_part, report.between_clearance_box) == (24, 6, 1)
    assert report.between_clearance_found < 0.002
    assert "the tool within" in report.summary()


def test_a_tool_point_clear_of_the_plate_between_samples_stays_executable_with_the_same_answer(tooled):
    scenario = plate_scenario(PLATE_ASIDE)
    result = bezga.Planner(tooled, scenario, bezga.GAConfig()).straight_line()
    assert result.status == "executable", result.reason
    report = bezga.analyse_path(tooled, straight(50), rpy=DOWN, obstacles=[BOX, PLATE_ASIDE], safe_distance=0.002)
    samples_only = bezga.analyse_path(
        tooled, straight(50), rpy=DOWN, obstacles=[BOX, PLATE_ASIDE], safe_distance=0.002, certify_between_samples=False
    )
    assert report.executable and samples_only.executable
    assert report.arm_clearance == samples_only.arm_clearance
    # The certified bound holds the tool point too: at most its clearance at the samples.
    assert 0.002 <= report.between_clearance_bound <= result.tool_clearance
