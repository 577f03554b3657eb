"""``python -m neurofuzzy reproduce``: figures and a summary with every key, for every run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import pytest

from neurofuzzy.__main__ import main
from neurofuzzy.simulate import SUMMARY_KEYS

FIGURES = {
    "pendulum": ["fig10_pendulum.png", "pendulum_norms.png", "pendulum_deadzone.png"],
    "robot": ["fig12_robot.png", "robot_joint2.png", "robot_norms.png", "robot_deadzone.png"],
}
PNG = b"\x89PNG\r\n\x1a\n"


def test_reproduce_all_writes_the_figures_and_the_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Short runs: the figures and the summary's form, not the numbers (tests/test_paper.py checks those).
    args = ["reproduce", "all", "--out", str(tmp_path), "--duration", "0.6", "--seed", "0", "1", "--no-progress"]
    assert main(args) == 0
    for name in FIGURES["pendulum"] + FIGURES["robot"]:
        assert (tmp_path / name).read_bytes()[:8] == PNG, name
    summary = json.loads((tmp_path / "summary.json").read_text())
    expected = {
        f"{plant}/{run}/seed{seed}"
        for seed in (0, 1)
        for plant, runs in (("pendulum", ("adaptive", "frozen")), ("robot", ("d0=0.01", "d0=0.5", "frozen")))
        for run in runs
    }
    assert set(summary) == expected
    for name, entry in summary.items():
        assert set(SUMMARY_KEYS) <= set(entry), name
        outputs = 1 if entry["plant"] == "pendulum" else 2
        for key in ("rms_error", "max_error", "rms_error_last_5s", "peak_u"):
            assert len(entry[key]) == outputs and all(v >= 0 for v in entry[key]), (name, key)
        assert entry["frozen"] == name.split("/")[1].startswith("frozen")
        # A frozen run has no deadzone of its own to be in (adaptation never runs): none is reported.
        if entry["frozen"]:
            assert entry["deadzone_fraction"] is None
        else:
            assert 0.0 <= entry["deadzone_fraction"] <= 1.0
        assert entry["t_end"] == pytest.approx(0.6)
        # Runs shorter than the 5 s tail: the "last 5 s" statistics cover the whole run, and say so.
        assert entry["tail_s"] == pytest.approx(0.6)
        assert entry["rms_error_last_5s"] == pytest.approx(entry["rms_error"])
    printed = capsys.readouterr().out
    assert "fig12_robot.png" in printed
    assert "not longer than the 5 s tail" in printed and "RMS (whole run)" in printed
    assert "RMS last 5 s" not in printed


def test_the_module_runs_one_experiment(tmp_path: Path) -> None:
    args = ["reproduce", "pendulum", "--out", str(tmp_path), "--duration", "0.2", "--no-progress"]
    subprocess.run([sys.executable, "-m", "neurofuzzy", *args], check=True, capture_output=True, text=True)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary) == {"pendulum/adaptive/seed0", "pendulum/frozen/seed0"}
    assert not (tmp_path / "fig12_robot.png").exists()


def test_bad_arguments_exit_with_usage(tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["reproduce", "cartpole", "--out", str(tmp_path)])
    assert caught.value.code == 2
    with pytest.raises(SystemExit):
        main(["reproduce", "pendulum", "--out", str(tmp_path), "--duration", "-1"])


def test_a_run_longer_than_the_tail_reports_the_last_5_s(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["reproduce", "pendulum", "--out", str(tmp_path), "--duration", "5.5", "--no-progress"]
    assert main(args) == 0
    entry = json.loads((tmp_path / "summary.json").read_text())["pendulum/adaptive/seed0"]
    assert entry["tail_s"] == 5.0
    assert entry["rms_error_last_5s"] != pytest.approx(entry["rms_error"])
    printed = capsys.readouterr().out
    assert "RMS last 5 s" in printed and "whole run" not in printed


def test_help_describes_every_command_and_argument(capsys: pytest.CaptureFixture[str]) -> None:
    for command in ([], ["inference"], ["reproduce"], ["bench"]):
        with pytest.raises(SystemExit) as caught:
            main([*command, "--help"])
        assert caught.value.code == 0
    text = capsys.readouterr().out
    assert "(default: inference)" in text and "centre-average output (10)" in text
    # The experiment argument says what each choice runs.
    assert "pendulum: Fig. 10" in text and "robot: Fig. 12" in text and "all: both" in text
    # --quick says what it does: every measurement, briefly, and that its times are not for comparison.
    assert "few short batches" in " ".join(text.split()) and "too few to compare" in " ".join(text.split())


def test_legends_never_cover_data() -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from neurofuzzy import paper, plot

    adaptive = paper.run_pendulum(t_end=0.3, progress=False)
    frozen = paper.run_pendulum(t_end=0.3, frozen=True, progress=False)
    robot = {"$d_0$ = 0.01": paper.run_robot(t_end=0.3, progress=False)}
    robot["adaptation frozen"] = paper.run_robot(t_end=0.3, frozen=True, progress=False)
    figures = {
        "figure_10": plot.figure_10(adaptive, frozen),
        "figure_12": plot.figure_12(robot),
        "parameter_norms": plot.parameter_norms(robot),
        "deadzone_activity": plot.deadzone_activity(robot, frozen=["adaptation frozen"]),
        "simulation": plot.simulation(robot["$d_0$ = 0.01"]),
    }
    for name, (fig, _) in figures.items():
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        renderer = canvas.get_renderer()
        panels = [ax.get_window_extent(renderer) for ax in fig.axes]
        legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
        assert legends, name
        # Tick labels and axis labels of every panel (a twin axis has its ticks outside its panel).
        texts = [
            text.get_window_extent(renderer)
            for ax in fig.axes
            for text in [*ax.get_yticklabels(), *ax.get_xticklabels(), ax.yaxis.label, ax.xaxis.label]
            if text.get_visible() and text.get_text()
        ]
        for legend in legends:
            box = legend.get_window_extent(renderer)
            assert not any(box.overlaps(panel) for panel in panels), name
            assert not any(box.overlaps(text) for text in texts), name
            # ... and inside the figure, not cut off.
            assert box.x1 <= fig.bbox.x1 + 0.5 and box.y0 >= fig.bbox.y0 - 0.5, name
    # A frozen run has no deadzone curve, only its supervisor count.
    deadzone_panel, supervisor_panel = figures["deadzone_activity"][1][:, 0]
    assert [t.get_text() for t in deadzone_panel.get_legend().get_texts()] == ["$d_0$ = 0.01"]
    assert len(supervisor_panel.get_legend().get_texts()) == 2
