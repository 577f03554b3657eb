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
        assert 0.0 <= entry["deadzone_fraction"] <= 1.0
        assert entry["frozen"] == name.split("/")[1].startswith("frozen")
        assert entry["t_end"] == pytest.approx(0.6)
    assert "fig12_robot.png" in capsys.readouterr().out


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
