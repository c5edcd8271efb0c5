#!/usr/bin/env python3
"""Re-judge the comparison's paths with the check between samples.

    PYTHONPATH=bench/compare .venv/bin/python bench/compare/between_samples.py     # ~2 min

For the straight line and bezga with each objective (compare_planners.py's settings: order 3,
population 100, 100 generations, bounds 1 m, the query's seed, 1000 points), how many paths one
branch covers, how many of those fail the check, the largest deviations, and which verdicts
differ from bench/results/compare-planners-paper-limited.csv.
"""

from __future__ import annotations

import csv
import math

import numpy as np
from compare_planners import DEFAULT_CSV
from queries import load

import bezga


def main() -> None:
    header, queries = load()
    robot = bezga.Robot.preset("paper-limited")
    rows = {int(r["index"]): r for r in csv.DictReader(DEFAULT_CSV.open())}
    for method, objective in (("line", None), ("paper", "paper"), ("exec", "executable")):
        covered = failing = 0
        position = orientation = 0.0
        differ = []
        for q in queries:
            if objective is None:
                points = np.linspace(q.start, q.goal, 1000)
            else:
                scenario = bezga.Scenario(
                    q.start,
                    q.goal,
                    rpy=header["rpy"],
                    points=1000,
                    obstacles=q.boxes,
                    safe_distance=header["safe_distance"],
                )
                config = bezga.GAConfig(
                    objective=objective, population=100, generations=100, bounds=1.0, seed=q.seed, threads=1
                )
                points = bezga.Planner(robot, scenario, config).plan(order=3).path
            r = bezga.analyse_path(
                robot, points, rpy=header["rpy"], obstacles=q.boxes, safe_distance=header["safe_distance"]
            )
            if r.coverage == 1:
                covered += 1
                failing += not r.within_precision
                position, orientation = max(position, r.position_deviation), max(orientation, r.orientation_deviation)
            if (rows[q.index][f"{method}_executable"] == "True") != r.executable:
                differ.append(q.index)
        print(
            f"{method}: {covered} covered by one branch, {failing} of them fail the check; largest deviation "
            f"{position * 1e6:.2f} µm, {math.degrees(orientation):.2g}°; verdicts differing from the CSV: {differ}"
        )


if __name__ == "__main__":
    main()
