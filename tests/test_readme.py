"""README.md stays true: every generated block equals what scripts/readme.py computes now, every Python example
runs and prints what the README shows, and the claims next to the numbers hold."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("readme", ROOT / "scripts" / "readme.py")
assert spec is not None and spec.loader is not None
readme = importlib.util.module_from_spec(spec)
sys.modules["readme"] = readme
spec.loader.exec_module(readme)

TEXT = readme.README.read_text()
EXAMPLES = list(readme.examples(TEXT))
STALE = "README.md is stale here: run `.venv/bin/python scripts/readme.py` and review the change"


def test_every_block_has_a_function_and_every_function_a_block() -> None:
    used = readme.used_blocks(TEXT)
    assert used, "README.md has no generated block"
    assert len(used) == len(set(used)), "a block name is used twice"
    assert set(used) == set(readme.BLOCKS)


@pytest.mark.parametrize("name", sorted(readme.BLOCKS))
def test_the_block_is_current(name: str) -> None:
    try:
        expected = readme.render_block(name)
    except readme.Unavailable as why:
        pytest.skip(f"{name}: {why}")
    assert readme.current_block(TEXT, name) == expected, f"block {name!r}: {STALE}"


@pytest.mark.parametrize("example", EXAMPLES, ids=[f"line{example.line}" for example in EXAMPLES])
def test_the_example_runs_and_prints_what_the_readme_shows(example: Any) -> None:
    printed = readme.run_example(example.code)
    if example.output is not None:
        assert printed == example.output, f"the output of the example at line {example.line}: {STALE}"


def test_examples_with_output_are_recognised() -> None:
    assert any(example.output is not None for example in EXAMPLES)
    text = "```python\nprint(1)\n```\n\nprints:\n\n```text\n1\n```\n\n```python\nx = 2\n```\n"
    found = list(readme.examples(text))
    assert [(e.code, e.output, e.line) for e in found] == [("print(1)\n", "1\n", 1), ("x = 2\n", None, 11)]


def test_a_stale_block_is_rewritten_and_others_are_left_alone() -> None:
    text = "a <!-- generated: robot-btp -->(9, 9)<!-- /generated --> b <!-- generated: nobody -->x<!-- /generated -->"
    readme.BLOCKS["nobody"] = lambda: (_ for _ in ()).throw(readme.Unavailable("no source here"))
    try:
        skipped: dict[str, str] = {}
        fresh = readme.regenerate(text, skipped)
    finally:
        del readme.BLOCKS["nobody"]
    assert fresh.startswith(f"a <!-- generated: robot-btp -->{readme.render_block('robot-btp')}<!-- /generated --> b")
    assert fresh.endswith("<!-- generated: nobody -->x<!-- /generated -->")
    assert skipped == {"nobody": "no source here"}


def test_the_large_deadzone_run_is_the_frozen_controller() -> None:
    # The README says so "to the digit": with d_0 = 0.5 the robot's error never leaves the deadzone.
    assert readme.tails("robot/d0=0.5") == readme.tails("robot/frozen")
    assert readme.tails("robot/d0=0.5", joint=1) == readme.tails("robot/frozen", joint=1)
