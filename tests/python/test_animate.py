"""bezga animate: a video of a logged trajectory (frame count, refusals), through the CLI too."""

from __future__ import annotations

import pytest
from PIL import Image

import bezga
from bezga.cli import main
from bezga.io.log import write_log
from bezga.viz.animate import animate_log, frame_count

ROBOT = bezga.Robot.preset("paper-limited")
SCENARIO = bezga.Scenario(
    start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4), obstacles=(bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6)),)
)
GA = bezga.GAConfig(population=30, generations=25, seed=1, objective="executable")


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("logs")
    result = bezga.Planner(ROBOT, SCENARIO, GA).plan(3)
    trajectory = result.trajectory(ROBOT, scenario=SCENARIO, rate=100)
    with_arm = write_log(folder / "arm.mcap", result, robot=ROBOT, scenario=SCENARIO, ga=GA, trajectory=trajectory)
    without = write_log(folder / "plain.mcap", result, robot=ROBOT, scenario=SCENARIO, ga=GA)
    return with_arm, without, trajectory


def test_frame_count_rule():
    assert frame_count(1.0, 10) == 11
    assert frame_count(1.01, 10) == 12
    assert frame_count(0.0, 10) == 2


def test_gif_has_the_expected_frames(logs, tmp_path):
    log, _, trajectory = logs
    path, frames = animate_log(log, tmp_path / "arm.gif", fps=4)
    assert frames == frame_count(trajectory.duration, 4)
    with Image.open(path) as image:
        assert image.n_frames == frames
        assert image.size[0] > 300 and image.size[1] > 300


def test_cli_animate(logs, tmp_path, capsys):
    log, plain, _ = logs
    out = tmp_path / "cli.gif"
    assert main(["animate", str(log), "--out", str(out), "--fps", "3"]) == 0
    assert out.is_file() and f"wrote {out}" in capsys.readouterr().out
    assert main(["animate", str(plain), "--out", str(tmp_path / "none.gif")]) == 2
    assert "holds no trajectory" in capsys.readouterr().err
    assert main(["animate", str(log), "--out", str(tmp_path / "arm.avi")]) == 2
    assert ".gif or an .mp4" in capsys.readouterr().err
    assert main(["animate", str(log), "--out", str(tmp_path / "x.gif"), "--fps", "0"]) == 2
    assert "--fps" in capsys.readouterr().err


def test_mp4_without_ffmpeg_is_refused_clearly(logs, tmp_path, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    with pytest.raises(ValueError, match="needs ffmpeg"):
        animate_log(logs[0], tmp_path / "arm.mp4")
    assert not (tmp_path / "arm.mp4").exists()


def test_the_tick_labels_of_the_arm_view_do_not_run_together(logs, tmp_path, monkeypatch):
    from bezga.viz import animate

    views = []
    sparse = animate._sparse_ticks
    monkeypatch.setattr(animate, "_sparse_ticks", lambda ax: (views.append(ax), sparse(ax)))
    animate_log(logs[0], tmp_path / "arm.gif", fps=2)
    ax = views[0]
    renderer = ax.figure.canvas.get_renderer()
    ax.figure.draw(renderer)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        low, high = sorted(axis.get_view_interval())
        labels = [
            t
            for loc, t in zip(axis.get_majorticklocs(), axis.get_majorticklabels())
            if low <= loc <= high and t.get_text()
        ]  # the ticks drawn
        assert 2 <= len(labels) <= 5, [t.get_text() for t in labels]
        boxes = [t.get_window_extent(renderer) for t in labels]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1 :]:
                assert not a.overlaps(b), f"{axis.axis_name} tick labels overlap: {[t.get_text() for t in labels]}"


def test_a_video_of_an_unsafe_trajectory_says_so(logs, tmp_path, monkeypatch):
    from bezga.io.log import read_log_bundle
    from bezga.viz import animate

    log, _, trajectory = logs
    unsafe = trajectory.marked("not-found", "closest approach 0.012 m to box 0, δ 0.05 m")
    assert unsafe.unsafe
    marked = write_log(
        tmp_path / "unsafe.mcap", read_log_bundle(log).result, robot=ROBOT, scenario=SCENARIO, ga=GA, trajectory=unsafe
    )
    notes = []
    sparse = animate._sparse_ticks
    monkeypatch.setattr(animate, "_sparse_ticks", lambda ax: (notes.append(ax.figure), sparse(ax)))
    animate_log(marked, tmp_path / "unsafe.gif", fps=2)
    animate_log(log, tmp_path / "safe.gif", fps=2)
    unsafe_text, safe_text = (" ".join(t.get_text() for t in fig.texts).replace("\n", " ") for fig in notes)
    assert "UNSAFE" in unsafe_text and "not found (closest approach 0.012 m" in unsafe_text
    assert "UNSAFE" not in safe_text
