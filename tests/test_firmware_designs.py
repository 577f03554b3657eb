"""The firmware's design files are written by Python: `Controller.save` of the paper's seed-0 controllers gives
them byte for byte, and the firmware (scripts/firmware) builds its controllers from them and runs them under QEMU."""

from __future__ import annotations

from pathlib import Path

import pytest

from neurofuzzy import paper

DESIGNS = Path(__file__).resolve().parents[1] / "firmware" / "designs"


@pytest.mark.parametrize("name", ["pendulum", "robot"])
def test_python_writes_the_firmwares_design_files(name: str, tmp_path: Path) -> None:
    controller = paper.pendulum_controller(0) if name == "pendulum" else paper.robot_controller(seed=0)
    written = tmp_path / f"{name}.toml"
    controller.save(written)
    assert written.read_text() == (DESIGNS / f"{name}.toml").read_text()
