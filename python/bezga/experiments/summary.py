"""The markdown that ``bezga paper`` and ``bezga plan`` write as ``summary.md``.

Pure formatting: the runs come in finished (bezga.experiments.paper_results' ``PaperRun``, or a RunConfig and its
results) and go out as text. The seed's own numbers are kept here, for the side-by-side tables.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..robot import CONFIGURATIONS
from ..survey import format_runs, runs

if TYPE_CHECKING:  # pragma: no cover
    from ..io.config import RunConfig
    from ..result import PlanResult
    from .paper_results import PaperRun

__all__ = [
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

SEED_ROBOTS = ("paper", "paper-limited")
"""The presets of the seed's arm: only their numbers are compared with the seed's."""

JUMP_RAD = 0.5
"""A step of a joint between neighbouring points (same configuration) above this is a jump, not motion."""


@dataclass(frozen=True)
class SeedRow:
    """One column of the seed's Table 4 or 5."""

    fitness: float
    generation: int
    control_points: tuple[tuple[float, float, float], ...]
    total: int
    obstacle: str = ""  # as printed in Table 5


SEED_TABLE4 = {
    2: SeedRow(832, 32, ((0.0611, -0.5386, 0.5517),), 1663),
    3: SeedRow(747.5, 73, ((0.3299, 0.3317, 0.4009), (0.5517, 0.5517, 0.5517)), 1494),
    4: SeedRow(695, 27, ((-0.2425, 0.2177, 0.2307), (0.2627, 0.5517, 0.5517), (0.5517, 0.5517, 0.5517)), 1389),
}
SEED_TABLE5 = {
    2: SeedRow(633.5, 2, ((0.0435, -0.2958, -0.0544),), 1266, "(0, 0.1, -0.3, -0.2, 0.5, 0.6)"),
    3: SeedRow(
        535.5, 25, ((-0.2650, 0.0424, 0.0436), (0.3937, 0.4334, 0.5517)), 1070, "(0.2, 0.3, 0.3, 0.4, 0.5, 0.6)"
    ),
    4: SeedRow(
        663.5,
        47,
        ((-0.2862, 0.0347, 0.0660), (0.3929, 0.4779, 0.5517), (0.5517, 0.5517, 0.5517)),
        1338,
        "(-0.1, 0, 0.3, 0.4, 0.4, 0.5)",
    ),
}
SEED_STRAIGHT_LINE = 847
"""Available configurations on the seed's straight line (section 4.1), out of 4 x 1000."""
# C1..C4 of the seed's Figure 4 and its points with none, shifted to 0-based point numbers: the seed's
# 1-based "(1-281)" is "(0-280)" here, as every point number bezga prints (POINTS_NOTE).
SEED_STRAIGHT_INTERVALS = ("(0-280), (308-679), (933-999)", "none", "(850-999)", "none")
SEED_STRAIGHT_NONE = "(281-307), (680-849)"
SEED_SMOOTHNESS_RAD = 0.0011  # Figure 15b: the largest |Δθ| (θ1, fourth order, obstacle)


POINTS_NOTE = "Point numbers are 0-based (a path's first point is point 0), as in the Python and C++ API."
"""Said once on every page or table that prints a point number (docs/outputs.md)."""


# -- status: what every output says about a result ----------------------------------------------


def status_text(result: PlanResult) -> str:
    """The result's status and its reason, as every output prints them: "infeasible: <reason>",
    "executable". Read from ``result.status`` and ``result.reason``, never worked out here."""
    reason = reason_text(result)
    return f"{result.status}: {reason}" if reason else result.status


def reason_text(result: PlanResult) -> str:
    """The result's reason without the status word some reasons start with ("executable: one IK branch ...")."""
    return result.reason.removeprefix(f"{result.status}: ")


def plural(count: int, one: str, many: str | None = None) -> str:
    """ "1 switch", "2 switches": ``many`` defaults to ``one`` + "s"."""
    return f"{count} {one if count == 1 else (many or one + 's')}"


def run_lines(label: str, result: PlanResult, trajectory=None, files=()) -> list[str]:
    """What ``bezga plan`` prints for one run: its status and reason, the path's numbers, the
    trajectory it wrote or why none, then each warning on its own line."""
    measures = [] if result.objective == "executable" else [f"fitness (7) {_num(result.best_fitness)}"]
    measures += [
        f"{result.total_available} available configurations",
        plural(result.switches, "switch", "switches"),
        f"{plural(result.gaps, 'point')} with none",
    ]
    if len(result.min_clearance):
        measures.append("min clearance " + ", ".join(f"{c:.3f}" for c in result.min_clearance) + " m")
    if trajectory is not None:
        written = f" written to {' and '.join(files)}" if files else ""
        outcome = f"trajectory {trajectory.duration:.3f} s{written}"
    else:
        outcome = f"no trajectory file (status {result.status}: only an executable path gets one)"
    head = f"{label}: {status_text(result)}{_interrupted(result)}"
    return [f"{head}; {', '.join(measures)}; {outcome}"] + [f"  warning: {w}" for w in result.warnings]


# -- smoothness (section 4.4, docs/paper.md reading 11) -----------------------------------------------


@dataclass(frozen=True)
class Smoothness:
    """Joint steps between neighbouring points on the same configuration of a path's route."""

    max_step: np.ndarray  # (6,) rad; NaN when no two neighbouring points share a configuration
    jumps: np.ndarray  # (6,) int: steps above JUMP_RAD
    max_motion: np.ndarray  # (6,) rad: the largest step that is not a jump

    @property
    def paper_test(self) -> float:
        """The seed's check: the largest step of θ1..θ3."""
        return _nanmax(self.max_step[:3])

    @property
    def paper_test_motion(self) -> float:
        """The seed's check with the jumps left out."""
        return _nanmax(self.max_motion[:3])


def smoothness(result: PlanResult) -> Smoothness:
    """Largest |Δθ_j| and jump counts along ``result``'s route; steps across a switch or a gap are left out."""
    q = np.asarray(result.joint_angles, dtype=np.float64)
    if len(q) < 2:
        return Smoothness(np.full(6, np.nan), np.zeros(6, dtype=int), np.full(6, np.nan))
    steps = np.abs(np.diff(q, axis=0))
    configuration = np.asarray(result.route_configuration)
    same = (configuration[1:] == configuration[:-1]) & (configuration[1:] >= 0)
    steps = np.where(same[:, None] & np.isfinite(steps), steps, -np.inf)
    best = steps.max(axis=0)
    motion = np.where(steps <= JUMP_RAD, steps, -np.inf).max(axis=0)
    return Smoothness(
        np.where(np.isfinite(best), best, np.nan),
        (steps > JUMP_RAD).sum(axis=0),
        np.where(np.isfinite(motion), motion, np.nan),
    )


# -- bezga paper ----------------------------------------------------------------------------------


def paper_summary(run: PaperRun) -> str:
    """summary.md for ``bezga paper``: sections 4.1-4.4 beside the seed's numbers."""
    presets = run.presets
    n = run.points
    out: list[str] = ["# bezga and the seed paper, sections 4.1-4.4", ""]
    out += [_run_line(run), ""]
    out += [
        "Robots: " + "; ".join(f"`{p.preset}`: {_limits_text(p.robot)}" for p in presets) + ". "
        "`paper` is the seed's Table 2 with its stated limits (inclusive); `paper-limited` is the same arm "
        "with the limits of a KUKA KR 15-class arm (docs/paper.md reading 4).",
        "",
    ]
    out += [
        "The seed's numbers come from the authors' own tool (docs/paper.md reading 4). bezga's are not expected "
        "to match them, and these tables put them side by side rather than tuning towards them."
        + (
            f" **This is a `--quick` run** ({_ga_text(run.ga)}, {n} points): a smoke test of the pipeline, "
            f"not a reproduction; counts scale with the number of points and the GA is too small to converge."
            if run.quick
            else ""
        ),
        "",
    ]
    out += [
        POINTS_NOTE + " The seed numbers its points from 1; its intervals are shifted here to match.",
        "",
        STATUS_NOTE + " Every table gives each path's status (`PlanResult.status`, the same rules for the "
        "seed's objective and the executable one); the reasons and warnings are listed under "
        "*Beyond the seed*.",
        "",
    ]

    # 4.1
    out += [f"## 4.1 The straight line A{_vec(run.start, 1)} → B{_vec(run.goal, 1)}", ""]
    out += [
        "| | seed | " + " | ".join(f"bezga `{p.preset}`" for p in presets) + " |",
        "|---|---|" + "---|" * len(presets),
    ]
    out.append(
        f"| available configurations (of 4n) | {SEED_STRAIGHT_LINE} (of 4000) | "
        + " | ".join(f"{p.survey.total} (of {4 * len(p.survey.points)})" for p in presets)
        + " |"
    )
    out.append(
        f"| points with none | 197: {SEED_STRAIGHT_NONE} | "
        + " | ".join(
            f"{len(p.survey.unavailable)}: {format_runs(runs(~p.survey.available.any(axis=1)))}" for p in presets
        )
        + " |"
    )
    for k, name in enumerate(CONFIGURATIONS):
        out.append(
            f"| C{k + 1} {name} | {SEED_STRAIGHT_INTERVALS[k]} | "
            + " | ".join(format_runs(p.survey.intervals[k]) for p in presets)
            + " |"
        )
    out.append("| fitness (7) | – | " + " | ".join(_num(p.straight.best_fitness) for p in presets) + " |")
    out.append("| status | – | " + " | ".join(p.straight.status for p in presets) + " |")
    out.append("")
    out += [_straight_text(presets, n), ""]

    # 4.2
    out += ["## 4.2 Table 4: orders 2, 3 and 4, no obstacle", ""]
    out += [
        "| order | source | status | max fitness | best generation | control points P1… | total available | "
        "route | switches | gap points | feasible |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    out.append(f"| 1 (straight line) | seed | – | – | – | – | {SEED_STRAIGHT_LINE} | – | – | 197 | no |")
    for p in presets:
        out.append(_result_row("1 (straight line)", f"bezga `{p.preset}`", p.straight, status=True))
    for order in run.orders:
        seed = SEED_TABLE4.get(order)
        if seed:
            out.append(
                f"| {order} | seed | – | {_num(seed.fitness)} | {seed.generation} | {_points(seed.control_points)} "
                f"| {seed.total} | – | – | – | – |"
            )
        for p in presets:
            out.append(_result_row(str(order), f"bezga `{p.preset}`", p.free[order], status=True))
    out.append("")
    out += [_table4_text(run), ""]

    # 4.3
    out += ["## 4.3 Table 5: obstacle avoidance", ""]
    out += [
        f"One box per order, safe distance δ = {run.safe_distance:g} m, reduction factor λ = {run.reduction:g}. "
        "*Before* is the order's no-obstacle path of section 4.2 scored against the box; *after* is the GA's "
        "new path. The seed prints the order-2 box as (0, 0.1, -0.3, -0.2, 0.5, 0.6), x min above x max; "
        "bezga puts the corners in order, x from -0.2 to 0 (docs/paper.md reading 7).",
        "",
    ]
    out += [
        "| order | source | obstacle (m) | status | max fitness | best generation | control points P'1… | total available "
        "| switches | min clearance (m) before → after | points within δ before → after | feasible |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for order in run.orders:
        seed = SEED_TABLE5.get(order)
        if seed:
            out.append(
                f"| {order} | seed | {seed.obstacle} | – | {_num(seed.fitness)} | {seed.generation} | "
                f"{_points(seed.control_points)} | {seed.total} | – | – | – | – |"
            )
        for p in presets:
            case = p.obstacle[order]
            b, a = case.before, case.after
            out.append(
                f"| {order} | bezga `{p.preset}` | {_box(case.box)} | {a.status} | "
                f"{_num(a.best_fitness)}{_interrupted(a)} | "
                f"{a.best_generation} | {_points(a.control_points[1:-1])} | {a.total_available} | {a.switches} | "
                f"{_clearance(b)} → {_clearance(a)} | {b.points_near_obstacles} → {a.points_near_obstacles} | "
                f"{_yes(a.feasible)} |"
            )
    out.append("")
    out += [_table5_text(run), ""]

    # 4.4
    out += ["## 4.4 Smoothness: all six joints", ""]
    out += [
        f"Largest |Δθ_j| (rad) between neighbouring points on the same configuration of each path's route "
        f"(steps across a configuration switch or a gap are left out; the route's switches are in the tables "
        f"above). A *jump* is a step above {JUMP_RAD:g} rad: not motion but a flip, typically θ4/θ6 by 2π "
        f"across ±π or near a wrist singularity (docs/paper.md reading 11). The seed checks θ1..θ3 only and "
        f"reports a largest step of {SEED_SMOOTHNESS_RAD:g} rad (θ1, fourth order, obstacle; Figure 15b).",
        "",
    ]
    labelled: list[tuple[str, str, PlanResult]] = []
    for p in presets:
        labelled.append(("straight line", p.preset, p.straight))
        labelled += [(f"order {o}", p.preset, p.free[o]) for o in run.orders]
        labelled += [(f"order {o} + box", p.preset, p.obstacle[o].after) for o in run.orders]
    out += _smoothness_table(labelled, seed_row=True)
    out += ["", _smoothness_text(labelled, n), ""]

    out += _executable_section(run)

    # files
    out += ["## Files", ""]
    root = Path(run.out)
    for p in presets:
        out.append(f"- `{p.preset}`: figures " + ", ".join(_link(f, root) for f in p.figures))
        out.append(
            "  - logs (`bezga show LOG.mcap`, `bezga plot LOG.mcap --out DIR`): "
            + ", ".join(_link(f, root) for f in p.logs)
        )
    out.append("")
    out += [
        "## Notes on the seed's numbers",
        "",
        "- The seed's Figure 4 intervals add up to 870 configurations (281 + 372 + 67 for C1, 150 for C3), "
        "not the 847 of its text.",
        "- With n = 2 (one configuration throughout), fitness (7) is total / 2: Table 4 fits this to within "
        "0.5 (1663 / 2 = 831.5 against 832, 1494 / 2 = 747 against 747.5, 1389 / 2 = 694.5 against 695).",
        "- Table 5 prints the fourth order's P'2 as (0.3929, 0.4779, 0.5517); the text says (-0.3929, …). "
        "The table's value is used above.",
        "",
    ]
    return "\n".join(out)


def _executable_section(run: PaperRun) -> list[str]:
    """Beyond the seed: can the arm follow each path in one continuous joint motion (issue 5)?"""
    presets = [p for p in run.presets if p.executable]
    if not presets:
        return []
    step = presets[0].executable[0].seed_report.max_joint_step
    out = [
        "## Beyond the seed: paths the arm can execute",
        "",
        "The seed's fitness counts configurations point by point; a controller needs one IK branch that "
        "covers the path from A to B with every joint continuous (docs/paper.md readings 11, 12). Each path is "
        "judged by the same analysis (`bezga.analyse_path`): for each of the eight branches, the longest "
        f"stretch on which the branch is valid and no joint moves more than {step:.4f} rad between neighbouring "
        "points (0.02 rad at 1000 points; ±2π alternatives where the limits allow); *executable* = one branch "
        "covers every point. Along that stretch: the singularity margins (wrist |sin θ5|; elbow and shoulder in "
        "metres from the stretched/folded arm and the base axis) and the whole-arm clearance (links as capsules "
        "of the robot's `link_radii`, FCL). Each case of 4.2 and 4.3 was planned again with "
        '`objective = "executable"` (lexicographic: coverage, then whole-arm clearance ≥ δ, then the '
        "shortest joint-space path), same GA settings and seed. The status column is each result's own "
        "(`PlanResult.status`, the same rules for both objectives); the other columns are the analysis' "
        "numbers behind it, and the reasons and warnings follow the table.",
        "",
        "| path | robot | objective | status | branch | coverage | largest step (rad) | joint length (rad) "
        "| path length (m) | wrist margin | elbow margin (m) | shoulder margin (m) | arm clearance (m) | fitness (7) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for p in presets:
        if p.straight_report is not None:
            out.append(
                _executable_row("straight line", p.preset, "–", p.straight_report, p.straight.best_fitness, p.straight)
            )
        for c in p.executable:
            out.append(_executable_row(c.label, p.preset, "seed", c.seed_report, c.seed.best_fitness, c.seed))
            out.append(
                _executable_row(
                    c.label, p.preset, "executable", c.executable_report, c.executable_seed_fitness, c.executable
                )
            )
    out.append("")
    for p in presets:
        rows = [("straight line", p.straight)] if p.straight_report is not None else []
        rows += [
            (f"{c.label}, {objective} objective", result)
            for c in p.executable
            for objective, result in (("seed", c.seed), ("executable", c.executable))
        ]
        out += status_section(rows, preset=p.preset, level="###", explain=p is presets[0]) + [""]
    sentences = []
    for p in presets:
        cases = len(p.executable)
        seed_ok = sum(c.seed.status == "executable" for c in p.executable)
        exe_ok = sum(c.executable.status == "executable" for c in p.executable)
        proved = [c.label for c in p.executable if c.executable.status == "infeasible"]
        sentences.append(
            f"under `{p.preset}`, {_count_of(seed_ok, cases, 'seed-objective path')} executable and "
            f"{_count_of(exe_ok, cases, 'executable-objective path')} executable"
            + (f" ({', '.join(proved)}: proved infeasible)" if proved else "")
        )
    text = (
        f"Of the {len(presets[0].executable)} cases, executable meaning what the status says (one branch from A "
        f"to B, within the precision, the links and the tool at least δ = {run.safe_distance:g} m "
        "from the box, any piece left out named in the warnings, the wrist margin above its minimum): "
        + "; ".join(sentences)
        + ". The executable objective gives up some of the seed's "
        "fitness (7) for one continuous branch and a shorter joint motion; the margins are reported, not "
        "optimised. Figures 16a/b show all six joint angles along each path's best branch, 17a/b the paths."
    )
    # Link 1 is the column from the base and the shoulder offset: a box reaching into it is beyond any tool path.
    column = sorted(
        {
            c.order
            for p in presets
            for c in p.executable
            if c.box is not None
            and all(r.arm_clearance_link == 0 and r.arm_clearance < 0 for r in (c.seed_report, c.executable_report))
        }
    )
    if column:
        text += (
            " For the box of order " + " and ".join(map(str, column)) + ", the link nearest the box is link 1 "
            "(the column from the base and the shoulder offset), inside it, on the paths of both objectives: "
            "the box reaches into the arm's base, which the seed's tool-point test cannot see "
            "(docs/paper.md reading 12)."
        )
    if any(
        r.crosses_wrist_singularity for p in presets for c in p.executable for r in (c.seed_report, c.executable_report)
    ):
        text += " " + SINGULAR_NOTE
    out += [text, ""]
    return out


SINGULAR_NOTE = (
    "A wrist margin marked (singular) is below 0.0005 (|sin θ5|): the path crosses a wrist "
    "singularity, where θ4 and θ6 are not determined and a controller may have to spin the wrist; "
    "such a path is continuous in the analysis but not safe to execute as planned."
)


def _executable_row(label: str, preset: str, objective: str, report, fitness: float, result: PlanResult) -> str:
    return (
        "| "
        + " | ".join(
            [label, f"`{preset}`", objective + _interrupted(result), *_executable_cells(report, fitness, result)]
        )
        + " |"
    )


def _executable_cells(r, fitness: float, result: PlanResult) -> list[str]:
    """status (the result's), branch, coverage, largest step, joint length, path length, three margins, arm
    clearance, fitness: the analysis' numbers, never its own verdict, beside the result's status."""
    clearance = "–" if math.isinf(r.arm_clearance) else f"{r.arm_clearance:.3f}"
    status = result.status
    if r.best_branch < 0:
        return [status, "none", "0", "–", "–", f"{r.cartesian_length:.3f}", "–", "–", "–", "–", _num(fitness)]
    stretch = "" if r.executable else f" (points {r.stretch[0]}-{r.stretch[1]})"
    if not r.executable and r.coverage == 1:  # covered, but the joint interpolation leaves the path
        stretch = f" (off between samples: {r.position_deviation * 1000:.2f} mm, {math.degrees(r.orientation_deviation):.2f}°)"
    return [
        status,
        r.best_branch_name,
        f"{r.coverage:.3f}{stretch}",
        f"{r.largest_step:.4f}",
        f"{r.joint_length:.3f}",
        f"{r.cartesian_length:.3f}",
        f"{r.wrist_margin:.3f}" + (" (singular)" if r.crosses_wrist_singularity else ""),
        f"{r.elbow_margin:.3f}",
        f"{r.shoulder_margin:.3f}",
        clearance,
        _num(fitness),
    ]


def _run_line(run: PaperRun) -> str:
    ga = run.ga
    used = next((r.threads for preset in run.presets for r in preset.free.values()), ga.threads)  # what the GA ran on
    threads = f"{used} threads" + (" (the default: OMP_NUM_THREADS, else one per core)" if ga.threads == 0 else "")
    return (
        f"bezga {run.version}, {run.date}. GA: {_ga_text(ga)}, crossover {ga.crossover:g}, mutation "
        f"{ga.mutation:g} ({ga.mutation_operator}), tournament {ga.tournament}, elite {ga.elite}, gene bounds "
        f"±{ga.bounds:g} m, seed {ga.seed}, {threads}. "
        f"{run.points} points per path, R = I. Wall time {run.wall_time:.1f} s."
    )


def _straight_text(presets, n: int) -> str:
    parts = []
    for p in presets:
        s = p.survey
        full = s.total == 4 * len(s.points)
        parts.append(
            f"under `{p.preset}` the line has {s.total} of {4 * len(s.points)} configurations"
            + (" (every configuration at every point)" if full else "")
            + (f" and {len(s.unavailable)} points with none" if len(s.unavailable) else ", no point without one")
        )
    same = all(p.survey.total == SEED_STRAIGHT_LINE for p in presets)
    head = "The counts match the seed's." if same else "The counts differ from the seed's 847:"
    return (
        f"{head} {'; '.join(parts)}. The seed's gaps (red in its Figure 3) cannot come from its stated "
        f"limits −π < θ_i < π: with those, and a closed-form IK whose angles are wrapped into (−π, π], the whole "
        f"line is inside the workspace with every configuration within the limits, as bezga's `paper` shows. "
        f"They come from the authors' own tool and limits it does not publish (docs/paper.md reading 4). "
        f"`paper-limited` stands in for such limits; it is not the authors' robot, so its intervals are not "
        f"the seed's either. A straight line that *does* leave the limits on a stretch is "
        f"`examples/infeasible-line.toml`."
    )


def _table4_text(run: PaperRun) -> str:
    parts = []
    for p in run.presets:
        n = len(p.straight.path)
        totals = " / ".join(str(p.free[o].total_available) for o in run.orders)
        ceiling = all(p.free[o].total_available == 4 * n for o in run.orders) and p.straight.total_available == 4 * n
        text = (
            f"under `{p.preset}` the straight line has {p.straight.total_available} and the GA's curves "
            f"{totals} (of {4 * n})"
        )
        if ceiling:
            text += (
                f": every configuration at every point already on the straight line, fitness at its ceiling "
                f"{_num(2 * n)} = 4n / 2, so the GA has nothing to improve and its control points are simply "
                f"the first that scored the ceiling"
            )
        else:
            better = [o for o in run.orders if p.free[o].total_available > p.straight.total_available]
            text += (
                f"; the GA raises the count over the straight line for order{'s' if len(better) != 1 else ''} "
                f"{', '.join(map(str, better))}"
                if better
                else "; the GA does not beat the straight line here"
            )
            infeasible = [o for o in run.orders if not p.free[o].feasible]
            if infeasible:
                text += f" (order {', '.join(map(str, infeasible))} still has points with no configuration)"
        parts.append(text)
    seed_totals = " / ".join(str(SEED_TABLE4[o].total) for o in run.orders if o in SEED_TABLE4)
    return (
        f"The numbers differ from the seed's ({seed_totals}, straight line {SEED_STRAIGHT_LINE}): "
        + "; ".join(parts)
        + ". The seed's counts come from its own tool and limits (docs/paper.md reading 4); "
        "what carries over is the shape of the result — a curve can hold more configurations than the "
        "straight line where the limits bite — not the numbers. Best generations are 1-based (the initial "
        "population is generation 1)."
    )


def _table5_text(run: PaperRun) -> str:
    parts = []
    for p in run.presets:
        cleared = [o for o in run.orders if p.obstacle[o].after.points_near_obstacles == 0]
        entered = [o for o in run.orders if p.obstacle[o].before.points_near_obstacles > 0]
        parts.append(
            f"`{p.preset}`: the no-obstacle path comes within δ of the box for order"
            f"{'s' if len(entered) != 1 else ''} {', '.join(map(str, entered)) or 'none'}, and the GA's new "
            f"path keeps every point at least δ away for order{'s' if len(cleared) != 1 else ''} "
            f"{', '.join(map(str, cleared)) or 'none'}"
        )
    return (
        "The numbers differ from the seed's, for the reasons of section 4.2; fitness now subtracts the points "
        "within δ of the box (λ = −1), so it can fall below total / 2. Under " + "; under ".join(parts) + ". "
        "Only the tool point is checked against the box, not the links (docs/paper.md reading 12)."
    )


def _smoothness_text(labelled, n: int, *, seed_robot: bool = True) -> str:
    """The largest steps in words; compared with the seed's only for the seed's robot (``seed_robot``)."""
    measured = [(label, preset, smoothness(r)) for label, preset, r in labelled]
    text = ""
    for attr, what in (
        ("paper_test", "bezga's largest θ1..θ3 step is"),
        ("paper_test_motion", "Leaving the jumps out, it is"),
    ):
        test = [(label, preset, getattr(s, attr)) for label, preset, s in measured]
        test = [t for t in test if not math.isnan(t[2])]
        if test:
            label, preset, worst = max(test, key=lambda t: t[2])
            seed = f", against the seed's {SEED_SMOOTHNESS_RAD:g} rad" if seed_robot else ""
            text += f"{what} {worst:.4f} rad ({label}, `{preset}`){seed}. "
    if n != 1000 and seed_robot:
        text += f"(With {n} points instead of 1000 every step is about {1000 / n:.0f} times larger.) "
    wrist = _grouped([(label, preset) for label, preset, s in measured if s.jumps[3] or s.jumps[5]])
    arm = _grouped([(label, preset) for label, preset, s in measured if s.jumps[:3].any() or s.jumps[4]])
    if wrist:
        text += (
            f"θ4 or θ6 jump on {wrist}: those paths can pass the seed's θ1..θ3 test and still need the wrist "
            f"to flip between two neighbouring points."
        )
    else:
        text += "No path has a θ4 or θ6 jump."
    if arm:
        text += f" θ1, θ2, θ3 or θ5 jump on {arm}."
    return text


def _count_of(count: int, total: int, noun: str) -> str:
    """ "1 of the 6 paths is", "2 of the 6 paths are"."""
    return f"{count} of the {total} {noun}{'' if total == 1 else 's'} {'is' if count == 1 else 'are'}"


def _grouped(items) -> str:
    """'`paper`: order 2, order 3; `paper-limited`: straight line' (in order of first appearance)."""
    groups: dict[str, list[str]] = {}
    for label, preset in items:
        groups.setdefault(preset, []).append(label)
    return "; ".join(f"`{preset}`: {', '.join(labels)}" for preset, labels in groups.items())


# -- bezga plan -----------------------------------------------------------------------------------


def plan_summary(
    config: RunConfig,
    straight: PlanResult,
    results: dict[int, PlanResult],
    *,
    figures=(),
    logs=(),
    out=None,
    version: str = "",
    date: str = "",
    wall_time: float | None = None,
) -> str:
    """summary.md for ``bezga plan``: each path's status, reason and warnings; one row per order, the
    straight line first; the executable-path analysis and the smoothness table."""
    s, ga = config.scenario, config.ga
    out_dir = Path(out) if out is not None else None
    labelled_results = [("straight line", straight)] + [(f"order {o}", r) for o, r in results.items()]
    orientation = f"rpy {_vec(s.rpy)} rad" + (
        f" at A, goal_rpy {_vec(s.goal_rpy)} rad at B" if s.goal_rpy is not None else ""
    )
    lines = [f"# bezga plan: {config.source or 'run'}", ""]
    lines.append(
        f"bezga {version}, {date}. Robot `{config.robot.name}`: {_limits_text(config.robot)}. "
        f"A{_vec(s.start)} → B{_vec(s.goal)} m, {orientation}, {s.points} points"
        f"{' (arc-length spacing)' if s.arc_length else ''}. GA: {_ga_text(ga)}, seed {ga.seed}."
        + (f" Wall time {wall_time:.1f} s." if wall_time is not None else "")
    )
    if s.obstacles:
        lines.append("")
        lines.append(
            f"Obstacles (safe distance {s.safe_distance:g} m, reduction {s.reduction:g}): "
            + ", ".join(_box(b) for b in s.obstacles)
            + "."
        )
    lines += ["", POINTS_NOTE, ""]
    lines += status_section(labelled_results)
    score = (
        "max fitness (7)"
        if ga.objective == "paper"
        else "objective score (`executable`; the status says what it means)"
    )
    lines += [
        "",
        f"| order | status | {score} | best generation | control points P1… | total available | route | "
        "switches | gap points | feasible" + (" | min clearance (m) | points within δ" if s.obstacles else "") + " |",
        "|---|---|---|---|---|---|---|---|---|---|" + ("---|---|" if s.obstacles else ""),
    ]
    for label, r in [("1 (straight line)", straight)] + [(str(o), r) for o, r in results.items()]:
        row = _result_row(label, None, r, status=True)
        if s.obstacles:
            row += f" {_clearance(r)} | {r.points_near_obstacles} |"
        lines.append(row)
    lines += [
        "",
        f"## What the analysis measured (objective `{ga.objective}`)",
        "",
        "`bezga.analyse_path` of each path (docs/executable.md): the best IK branch from A to B, its "
        "coverage and joint steps, the singularity margins and the whole-arm clearance along it. The "
        "status column is the result's own (above); these are the numbers behind it.",
        "",
        "| path | status | branch | coverage | largest step (rad) | joint length (rad) | path length (m) "
        f"| wrist margin | elbow margin (m) | shoulder margin (m) | arm clearance (m) | {score} |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    singular = False
    for label, r in labelled_results:
        report = r.analyse(config.robot, None if r.scenario is not None else s)  # the scenario it was planned for
        singular |= report.crosses_wrist_singularity
        cells = [label + _interrupted(r), *_executable_cells(report, r.best_fitness, r)]
        lines.append("| " + " | ".join(cells) + " |")
    if singular:
        lines += ["", SINGULAR_NOTE]
    lines += ["", "## Smoothness", ""]
    labelled = [(label, config.robot.name, r) for label, r in labelled_results]
    lines += _smoothness_table(labelled, seed_row=False)
    lines += ["", _smoothness_text(labelled, s.points, seed_robot=config.robot.name in SEED_ROBOTS), ""]
    if figures or logs:
        lines += ["## Files", ""]
        if figures:
            lines.append("- figures: " + ", ".join(_link(f, out_dir) for f in figures))
        if logs:
            lines.append("- logs: " + ", ".join(_link(f, out_dir) for f in logs))
        lines.append("")
    return "\n".join(lines)


STATUS_NOTE = (
    "*executable*: a controller may run the path as planned; *infeasible*: proved impossible (the "
    "reason says why); *not-found*: no executable path was found (the reason says what the best one "
    "lacks). Only an executable path gets a trajectory."
)


def status_section(
    labelled_results, preset: str | None = None, *, level: str = "##", explain: bool = True
) -> list[str]:
    """ "## Status": each path's status and reason, then its warnings, as the result gives them. Only a
    path whose status is executable may be run by a controller; only it gets a trajectory."""
    where = f" (`{preset}`)" if preset else ""
    lines = [f"{level} Status{where}", ""] + ([STATUS_NOTE, ""] if explain else [])
    for label, r in labelled_results:
        lines.append(f"- {label}: **{r.status}**" + (f": {reason_text(r)}" if r.reason else "") + _interrupted(r))
        lines += [f"  - warning: {w}" for w in r.warnings]
    return lines


# -- pieces ---------------------------------------------------------------------------------------


def _result_row(order: str, source: str | None, r: PlanResult, *, status: bool = False) -> str:
    cells = [order] + ([source] if source is not None else []) + ([r.status] if status else [])
    cells += [
        _num(r.best_fitness) + _interrupted(r),
        str(r.best_generation) if r.order > 1 else "–",
        _points(np.asarray(r.control_points).reshape(-1, 3)[1:-1]) if r.order > 1 else "–",
        str(r.total_available),
        _route(r),
        str(r.switches),
        str(r.gaps),
        _yes(r.feasible),
    ]
    return "| " + " | ".join(cells) + " |"


def _smoothness_table(labelled, *, seed_row: bool) -> list[str]:
    rows = [
        "| path | robot | status | " + " | ".join(f"max abs Δθ{j}" for j in range(1, 7)) + " | θ4 jumps | θ6 jumps | "
        "seed's test (θ1..θ3) |",
        "|---|---|---|" + "---|" * 9,
    ]
    if seed_row:
        rows.append(
            f"| order 4 + box | seed | – | {SEED_SMOOTHNESS_RAD:g} (largest of θ1..θ3) | – | – | not checked "
            f"| not checked | not checked | – | – | {SEED_SMOOTHNESS_RAD:g} |"
        )
    for label, preset, r in labelled:
        s = smoothness(r)
        rows.append(
            f"| {label} | `{preset}` | {r.status} | "
            + " | ".join(_rad(x) for x in s.max_step)
            + f" | {s.jumps[3]} | {s.jumps[5]} | {_rad(s.paper_test)} |"
        )
    return rows


def _route(r: PlanResult, limit: int = 4) -> str:
    """The route's runs, 0-based: 'C2 (0-437), none (438-570), C2 (571-999)'."""
    configuration = np.asarray(r.route_configuration).reshape(-1)
    if configuration.size == 0:
        return "–"
    edges = np.flatnonzero(np.diff(configuration)) + 1
    starts = np.concatenate(([0], edges))
    ends = np.concatenate((edges, [configuration.size])) - 1
    parts = [
        f"{'none' if configuration[a] < 0 else f'C{configuration[a] + 1}'} ({a}-{b})"
        for a, b in zip(starts[:limit], ends[:limit])
    ]
    if len(starts) > limit:
        parts.append(f"… {len(starts) - limit} more")
    return ", ".join(parts)


def _limits_text(robot) -> str:
    pairs = [(math.degrees(lo), math.degrees(hi)) for lo, hi in zip(robot.lower, robot.upper)]
    return "limits " + ", ".join(f"J{j} [{lo:.4g}, {hi:.4g}]°" for j, (lo, hi) in enumerate(pairs, start=1))


def _ga_text(ga) -> str:
    return f"population {ga.population}, {ga.generations} generations" + (
        f" (early stop after {ga.early_stop} without improvement)" if ga.early_stop else ""
    )


def _points(points) -> str:
    points = list(points)
    if not points:
        return "–"
    return "; ".join(f"P{j} {_vec(p, 4)}" for j, p in enumerate(points, start=1))


def _vec(v, digits: int | None = None) -> str:
    return "(" + ", ".join(f"{x:.{digits}f}" if digits else f"{x:g}" for x in v) + ")"


def _box(box) -> str:
    return f"{_vec(box.min)}–{_vec(box.max)}"


def _clearance(r: PlanResult) -> str:
    c = np.asarray(r.min_clearance, dtype=float)
    return ", ".join(f"{x:.3f}" + (" (enters)" if x <= 0 else "") for x in c) if c.size else "–"


def _num(x) -> str:
    x = float(x)
    return str(int(x)) if x.is_integer() else f"{x:g}"


def _rad(x) -> str:
    return "–" if x is None or math.isnan(x) else f"{x:.4f}"


def _yes(b) -> str:
    return "yes" if b else "no"


def _interrupted(r: PlanResult) -> str:
    return " (interrupted)" if r.interrupted else ""


def _nanmax(values) -> float:
    v = np.asarray(values, dtype=float)
    v = v[~np.isnan(v)]
    return float(v.max()) if v.size else math.nan


def _link(path, root: Path | None) -> str:
    path = Path(path)
    try:
        rel = path.relative_to(root) if root is not None else path
    except ValueError:
        rel = path
    return f"[{path.name}]({rel.as_posix()})"
