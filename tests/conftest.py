"""Shared fixtures: random generators with fixed seeds, and the fuzzylite engine."""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    """A generator with a fixed seed, so every run sees the same draws."""
    return np.random.default_rng(20240601)


FuzzyliteEngine = Callable[[str, str, np.ndarray], np.ndarray]


@pytest.fixture
def fuzzylite(tmp_path: Path) -> FuzzyliteEngine:
    """Evaluates an engine written as FLL or FIS with fuzzylite's command-line tool (a third-party engine).

    The returned function takes the engine's text, its format (``"fll"`` or ``"fis"``) and the input vectors, one
    per row, and returns the output at each. Without the tool the test is skipped, except under CI where it fails.
    """
    tool = shutil.which("fuzzylite")
    if tool is None:
        if os.environ.get("CI"):
            pytest.fail("the fuzzylite command-line tool is required in CI (Debian package fuzzylite)")
        pytest.skip("the fuzzylite command-line tool is not installed (apt-get install fuzzylite)")

    def evaluate(text: str, fmt: str, states: np.ndarray) -> np.ndarray:
        engine = tmp_path / f"engine.{fmt}"
        engine.write_text(text)
        inputs = tmp_path / "inputs.fld"
        inputs.write_text("\n".join(" ".join(repr(float(v)) for v in row) for row in states) + "\n")
        out = tmp_path / "outputs.fld"
        subprocess.run(
            [tool, "-i", str(engine), "-if", fmt, "-o", str(out), "-of", "fld", "-d", str(inputs),
             "-decimals", "17", "-dheader", "false", "-dinputs", "false"],
            check=True,
            capture_output=True,
        )
        return np.array([float(line) for line in out.read_text().split()])

    return evaluate
