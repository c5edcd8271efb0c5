"""The ``summary.md`` that ``bezga paper`` writes: sections 4.1-4.4 and the executable-path comparison,
bezga's numbers beside the seed paper's (bezga.experiments.paper_results). The runs come in finished."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ..report.tables import (
    box_text,
    clearance_text,
    executable_cells,
    ga_text,
    limits_text,
    points_text,
    result_row,
    smoothness_table,
    smoothness_text,
    status_section,
)
from ..report.text import (
    POINTS_NOTE,
    SINGULAR_NOTE,
    STATUS_NOTE,
    interrupted,
    link,
    number,
    vector,
    yes,
)
from ..robot import CONFIGURATIONS
from ..smoothness import JUMP_RAD
from ..survey import format_runs, runs
from .paper_results import (
    SEED_SMOOTHNESS_RAD,
    SEED_STRAIGHT_INTERVALS,
    SEED_STRAIGHT_LINE,
    SEED_STRAIGHT_NONE,
    SEED_TABLE4,
    SEED_TABLE5,
)

if TYPE_CHECKING:  # pragma: no cover
    from ..result import PlanResult
    from .paper_results import PaperRun

__all__ = ["paper_summary"]


def paper_summary(run: PaperRun) -> str:
    """summary.md for ``bezga paper``: sections 4.1-4.4 beside the seed's numbers."""
    presets = run.presets
    n = run.points
    out: list[str] = ["# bezga and the seed paper, sections 4.1-4.4", ""]
    out += [_run_line(run), ""]
    out += [
        "Robots: " + "; ".join(f"`{p.preset}`: {limits_text(p.robot)}" for p in presets) + ". "
        "`paper` is the seed's Table 2 with its stated limits (inclusive); `paper-limited` is the same arm "
        "with the limits of a KUKA KR 15-class arm (docs/paper.md reading 4).",
        "",
    ]
    out += [
        "The seed's numbers come from the authors' own tool (docs/paper.md reading 4). bezga's are not expected "
        "to match them, and these tables put them side by side rather than tuning towards them."
        + (
            f" **This is a `--quick` run** ({ga_text(run.ga)}, {n} points): a smoke test of the pipeline, "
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
    out += [f"## 4.1 The straight line A{vector(run.start, 1)} → B{vector(run.goal, 1)}", ""]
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
    out.append("| fitness (7) | – | " + " | ".join(number(p.straight.best_fitness) for p in presets) + " |")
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
        out.append(result_row("1 (straight line)", f"bezga `{p.preset}`", p.straight, status=True))
    for order in run.orders:
        seed = SEED_TABLE4.get(order)
        if seed:
            out.append(
                f"| {order} | seed | – | {number(seed.fitness)} | {seed.generation} | {points_text(seed.control_points)} "
                f"| {seed.total} | – | – | – | – |"
            )
        for p in presets:
            out.append(result_row(str(order), f"bezga `{p.preset}`", p.free[order], status=True))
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
                f"| {order} | seed | {seed.obstacle} | – | {number(seed.fitness)} | {seed.generation} | "
                f"{points_text(seed.control_points)} | {seed.total} | – | – | – | – |"
            )
        for p in presets:
            case = p.obstacle[order]
            b, a = case.before, case.after
            out.append(
                f"| {order} | bezga `{p.preset}` | {box_text(case.box)} | {a.status} | "
                f"{number(a.best_fitness)}{interrupted(a)} | "
                f"{a.best_generation} | {points_text(a.control_points[1:-1])} | {a.total_available} | {a.switches} | "
                f"{clearance_text(b)} → {clearance_text(a)} | {b.points_near_obstacles} → {a.points_near_obstacles} | "
                f"{yes(a.feasible)} |"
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
    out += _smoothness_table_with_seed(labelled)
    out += ["", smoothness_text(labelled, n, seed_step=SEED_SMOOTHNESS_RAD), ""]

    out += _executable_section(run)

    # files
    out += ["## Files", ""]
    root = Path(run.out)
    for p in presets:
        out.append(f"- `{p.preset}`: figures " + ", ".join(link(f, root) for f in p.figures))
        out.append(
            "  - logs (`bezga show LOG.mcap`, `bezga plot LOG.mcap --out DIR`): "
            + ", ".join(link(f, root) for f in p.logs)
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


def _smoothness_table_with_seed(labelled) -> list[str]:
    """The smoothness table with the seed's one figure (Figure 15b) as its first row."""
    header, rule, *rows = smoothness_table(labelled)
    seed = (
        f"| order 4 + box | seed | – | {SEED_SMOOTHNESS_RAD:g} (largest of θ1..θ3) | – | – | not checked "
        f"| not checked | not checked | – | – | {SEED_SMOOTHNESS_RAD:g} |"
    )
    return [header, rule, seed, *rows]


def _executable_section(run: PaperRun) -> list[str]:
    """Beyond the seed: can the arm follow each path in one continuous joint motion?"""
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


def _executable_row(label: str, preset: str, objective: str, report, fitness: float, result: PlanResult) -> str:
    return (
        "| "
        + " | ".join(
            [label, f"`{preset}`", objective + interrupted(result), *executable_cells(report, fitness, result)]
        )
        + " |"
    )


def _run_line(run: PaperRun) -> str:
    ga = run.ga
    used = next((r.threads for preset in run.presets for r in preset.free.values()), ga.threads)  # what the GA ran on
    threads = f"{used} threads" + (" (the default: OMP_NUM_THREADS, else one per core)" if ga.threads == 0 else "")
    return (
        f"bezga {run.version}, {run.date}. GA: {ga_text(ga)}, crossover {ga.crossover:g}, mutation "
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
                f"{number(2 * n)} = 4n / 2, so the GA has nothing to improve and its control points are simply "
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


def _count_of(count: int, total: int, noun: str) -> str:
    """ "1 of the 6 paths is", "2 of the 6 paths are"."""
    return f"{count} of the {total} {noun}{'' if total == 1 else 's'} {'is' if count == 1 else 'are'}"
