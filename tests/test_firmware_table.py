"""`firmware/report.py`, which `./scripts/firmware` runs: a fresh measurement is compared with the recorded one
(`firmware/measured.json`) to the resolution of the instruction counts, and the README's firmware block with the
recorded numbers (tests/test_readme.py checks the block too, through scripts/readme.py)."""

from __future__ import annotations

import copy
import importlib.util
import json
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("firmware_report", ROOT / "firmware" / "report.py")
assert spec is not None and spec.loader is not None
report = importlib.util.module_from_spec(spec)
spec.loader.exec_module(report)
RECORDED = json.loads((ROOT / "firmware" / "measured.json").read_text(encoding="utf-8"))


def check(readme: pathlib.Path) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, str(ROOT / "firmware" / "report.py"), "check", "--json"]
    command += [str(ROOT / "firmware" / "measured.json"), "--readme", str(readme)]
    return subprocess.run(command, capture_output=True, text=True, check=False)


def test_the_readme_holds_the_recorded_numbers() -> None:
    result = check(ROOT / "README.md")
    assert result.returncode == 0, result.stdout + result.stderr


def test_a_drifted_number_in_the_readme_fails_the_check(tmp_path: pathlib.Path) -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    row = text.index("| flash", text.index(report.BEGIN))
    digit = next(i for i in range(row, len(text)) if text[i].isdigit())
    drifted = text[:digit] + str((int(text[digit]) + 1) % 10) + text[digit + 1 :]
    (tmp_path / "README.md").write_text(drifted, encoding="utf-8")
    result = check(tmp_path / "README.md")
    assert result.returncode == 1 and "differs from the measured numbers" in result.stdout


def test_instruction_counts_may_move_by_their_resolution_and_nothing_else() -> None:
    measured = copy.deepcopy(RECORDED)
    board = measured["boards"]["lm3s6965evb"]
    board["pendulum"]["instructions_max"] += report.RESOLUTION
    board["robot"]["instructions_min"] -= report.RESOLUTION
    assert report.drift(RECORDED, measured) == []
    board["pendulum"]["instructions_max"] += 1
    assert [line.split(":")[0] for line in report.drift(RECORDED, measured)] == [
        ".boards.lm3s6965evb.pendulum.instructions_max"
    ]
    measured = copy.deepcopy(RECORDED)
    measured["boards"]["mps2-an386"]["flash"] += 1
    assert len(report.drift(RECORDED, measured)) == 1
    # Which step is the longest is recorded, not checked: near-equal steps trade places within the resolution.
    measured = copy.deepcopy(RECORDED)
    measured["boards"]["mps2-an386"]["pendulum"]["longest_step"] += 1
    assert report.drift(RECORDED, measured) == []
