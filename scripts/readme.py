"""Keeps the numbers in README.md true: regenerates its generated blocks and the printed output of its examples.

.. code-block:: text

    .venv/bin/python scripts/readme.py            rewrite README.md's generated blocks and example outputs
    .venv/bin/python scripts/readme.py --check    report what is stale and exit 1 (tests/test_readme.py checks
                                                  the same, block by block)

**Generated blocks.** Any text of the README between two markers, on one line or on several:

.. code-block:: text

    <!-- generated: NAME -->...<!-- /generated -->

is the output of the function registered here under NAME. To add one, write the markers around the number or the
table in README.md and a function below, decorated with ``@block("NAME")``, that returns the text (a table for a
block on its own lines, a short string for one inside a sentence). Compute the number there, from the package or
the code, or read it from a file that a script writes (for example a measurement of ``./scripts/firmware``);
when that source is missing on this machine, raise ``Unavailable("what is missing and which script writes it")``
and the check skips the block with that reason. Each block must be registered and each registered block used.

**Example outputs.** A ``python`` code block followed by a paragraph ending in "prints:" and a ``text`` code block:
the text block is what the example writes to standard output when run with ``.venv/bin/python`` from the
repository's root. Every ``python`` code block of the README is run by the check; print rounded numbers, so that
the output does not depend on the last bit of the platform's arithmetic.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import functools
import io
import os
import re
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

MARKER = re.compile(r"<!-- generated: (?P<name>\w[\w.-]*) -->(?P<body>.*?)<!-- /generated -->", re.S)
FENCE = re.compile(r"^```(?P<lang>\w*)\n(?P<body>.*?)^```\n", re.S | re.M)

BLOCKS: dict[str, Callable[[], str]] = {}


class Unavailable(Exception):
    """A block's source is missing on this machine (the message says what, and how to make it)."""


def block(name: str) -> Callable[[Callable[[], str]], Callable[[], str]]:
    """Registers the function that renders the generated block ``name``."""

    def register(function: Callable[[], str]) -> Callable[[], str]:
        assert name not in BLOCKS, f"block {name!r} registered twice"
        BLOCKS[name] = function
        return function

    return register


# --- The reproduction of section 7 (the "Reproducing the paper" section) ----------------------------------------

SEEDS = (0, 1, 2, 3, 4)


@functools.lru_cache(maxsize=None)
def reproduction() -> dict[str, Any]:
    """The summary of ``python -m neurofuzzy reproduce all --seed 0 1 2 3 4``, computed afresh (no figures)."""
    from neurofuzzy import paper
    from neurofuzzy.__main__ import reproduce

    with tempfile.TemporaryDirectory() as out, contextlib.redirect_stdout(io.StringIO()):
        return reproduce("all", Path(out), SEEDS, paper.DURATION, progress=False, figures=False)


def tails(run: str, joint: int = 0) -> list[float]:
    """The RMS errors over the last 5 s of ``run`` (e.g. ``pendulum/adaptive``) for each seed, rad."""
    summary = reproduction()
    return [summary[f"{run}/seed{seed}"]["rms_error_last_5s"][joint] for seed in SEEDS]


def span(values: list[float], digits: int = 2) -> str:
    """``lo-hi`` of ``values``, rounded."""
    return f"{min(values):.{digits}f}-{max(values):.{digits}f}"


@block("reproduction-table")
def reproduction_table() -> str:
    rows = [
        ("pendulum, adaptive (d_0 = 0.005)", tails("pendulum/adaptive"), 4),
        ("pendulum, adaptation frozen", tails("pendulum/frozen"), 2),
        ("robot joint 1, d_0 = 0.01", tails("robot/d0=0.01"), 4),
        ("robot joint 1, d_0 = 0.5", tails("robot/d0=0.5"), 4),
        ("robot joint 1, adaptation frozen", tails("robot/frozen"), 4),
        ("robot joint 2, d_0 = 0.01", tails("robot/d0=0.01", joint=1), 4),
    ]
    lines = ["| run | " + " | ".join(f"seed {seed}" for seed in SEEDS) + " |", "|---" * (len(SEEDS) + 1) + "|"]
    lines += [f"| {name} | " + " | ".join(f"{v:.{digits}f}" for v in values) + " |" for name, values, digits in rows]
    return "\n".join(lines)


@block("pendulum-adaptive-span")
def pendulum_adaptive_span() -> str:
    return span(tails("pendulum/adaptive"))


@block("robot-small-deadzone-span")
def robot_small_deadzone_span() -> str:
    return span(tails("robot/d0=0.01"))


@block("robot-large-deadzone-span")
def robot_large_deadzone_span() -> str:
    return span(tails("robot/d0=0.5"))


@block("robot-btp")
def robot_btp() -> str:
    """b^T P of the robot's design (the last row of P), to two digits."""
    from neurofuzzy import paper

    riccati = paper.robot_controller().design.riccati
    return "({:.2f}, {:.2f})".format(*riccati[0][-1])


# --- The firmware (the "Firmware" section): what ./scripts/firmware measured under QEMU -------------------------


@block("firmware-table")
def firmware_table() -> str:
    """The firmware's table and sentences, rendered by ``firmware/report.py`` from ``firmware/measured.json``."""
    import importlib.util
    import json

    spec = importlib.util.spec_from_file_location("firmware_report", ROOT / "firmware" / "report.py")
    assert spec is not None and spec.loader is not None
    report = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report)
    measured = json.loads((ROOT / "firmware" / "measured.json").read_text(encoding="utf-8"))
    return str(report.render(measured))


# --- Rendering and checking -------------------------------------------------------------------------------------


def render_block(name: str) -> str:
    """The text of block ``name`` as it stands between its markers (a multi-line block on lines of its own)."""
    text = BLOCKS[name]().strip("\n")
    return f"\n{text}\n" if "\n" in text else text


def used_blocks(text: str) -> list[str]:
    """The names of the generated blocks in ``text``, in order."""
    return [match.group("name") for match in MARKER.finditer(text)]


def current_block(text: str, name: str) -> str:
    """The text between the markers of block ``name`` in ``text``."""
    for match in MARKER.finditer(text):
        if match.group("name") == name:
            return match.group("body")
    raise KeyError(name)


@dataclass
class Example:
    """A ``python`` code block of the README, with the printed output the README shows for it (if any)."""

    line: int
    code: str
    output: Optional[str]
    output_span: Optional[tuple[int, int]]


def examples(text: str) -> Iterator[Example]:
    """Every ``python`` block of ``text``; its output is the next fence if that is ``text`` after "prints:"."""
    fences = list(FENCE.finditer(text))
    for k, fence in enumerate(fences):
        if fence.group("lang") != "python":
            continue
        output: Optional[str] = None
        where: Optional[tuple[int, int]] = None
        if k + 1 < len(fences):
            following = fences[k + 1]
            between = text[fence.end() : following.start()].strip()
            if following.group("lang") == "text" and between.endswith("prints:"):
                output, where = following.group("body"), following.span("body")
        yield Example(text.count("\n", 0, fence.start()) + 1, fence.group("body"), output, where)


def run_example(code: str) -> str:
    """The standard output of ``code`` run by this interpreter from the repository's root (raises on failure)."""
    environment = {**os.environ, "MPLBACKEND": "Agg"}
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=environment, capture_output=True, text=True, check=False
    )
    if result.returncode != 0:
        raise RuntimeError(f"the example failed:\n{code}\n{result.stderr}")
    return result.stdout


def regenerate(text: str, skipped: dict[str, str]) -> str:
    """``text`` with every available block and every example output brought up to date."""

    def replace(match: re.Match[str]) -> str:
        name = match.group("name")
        try:
            body = render_block(name)
        except Unavailable as why:
            skipped[name] = str(why)
            return match.group(0)
        return f"<!-- generated: {name} -->{body}<!-- /generated -->"

    text = MARKER.sub(replace, text)
    for example in reversed(list(examples(text))):
        printed = run_example(example.code)
        if example.output_span is not None:
            start, end = example.output_span
            text = text[:start] + printed + text[end:]
    return text


def main(argv: Optional[list[str]] = None) -> int:
    """The command line; returns the exit status."""
    parser = argparse.ArgumentParser(prog="scripts/readme.py", description=__doc__.splitlines()[0] if __doc__ else "")
    parser.add_argument("--check", action="store_true", help="only report what is stale; exit 1 if anything is")
    args = parser.parse_args(argv)
    text = README.read_text()
    unknown = sorted(set(used_blocks(text)) - set(BLOCKS))
    unused = sorted(set(BLOCKS) - set(used_blocks(text)))
    if unknown or unused:
        print(f"error: blocks in README.md without a function: {unknown}; functions without a block: {unused}")
        return 1
    skipped: dict[str, str] = {}
    fresh = regenerate(text, skipped)
    for name, why in skipped.items():
        print(f"skipped {name}: {why}")
    if fresh == text:
        print("README.md is up to date")
        return 0
    if args.check:
        sys.stdout.writelines(difflib.unified_diff(text.splitlines(True), fresh.splitlines(True), "README.md", "fresh"))
        print("README.md is stale: run .venv/bin/python scripts/readme.py")
        return 1
    README.write_text(fresh)
    print("README.md updated")
    return 0


if __name__ == "__main__":
    sys.exit(main())
