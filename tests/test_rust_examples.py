"""The Rust examples of nfcore against the Python binding: the README's controller, built with the defaults in
Rust (the builder) and in Python (``neurofuzzy.Design``), gives the same closed loop on the README's plant."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
from functools import lru_cache
from pathlib import Path
from typing import Optional

import numpy as np
import pytest
from numpy.typing import NDArray

import neurofuzzy as nf

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
EXAMPLE = ROOT / "crates" / "nfcore" / "examples" / "readme_plant.rs"

#: (initial credit omega_ii, spreads adapted) of each run: the defaults first, then the alternatives the docs
#: compare them with (the last one is what the Python binding used before the defaults moved to nfcore).
VARIANTS = [(0.0, False), (0.0, True), (1.0, False), (1.0, True)]

# The loop of the example: 30 s at 1 ms from y(0) = 0.2, y_d = 0.5 sin t, RMS error over the last 5 s.
DT, STEPS, WINDOW = 1e-3, 30_000, 5.0


def python_rms(initial_credit: float, adapt_spreads: bool) -> float:
    """The README's controller and plant in Python, run by the loop of ``simulate`` (control step, then RK4 with
    ``u`` held). Every setting the README leaves out takes Python's default (``neurofuzzy.defaults``, read from
    nfcore); a variant overrides only the initial credits and the spreads' adaptation."""
    labels = [nf.Membership.lr(c, 0.4, 0.4, nf.Shape.type_iii(2.0)) for c in np.linspace(-0.8, 0.8, 5)]
    defaults = (initial_credit, adapt_spreads) == VARIANTS[0]
    design = nf.Design(
        nf.GridRuleBase([0, 1], [labels, labels]),
        alpha=[[4.0, 4.0]],
        q=1.0,
        rho=0.5,
        gain_centres=20.0,
        gain_spreads=5.0,
        gain_credits=0.5,
        bound_centres=15.0,
        bound_spreads=6.0,
        bound_credits=2.0,
        deadzone=0.001,
        adapt_spreads=None if defaults else adapt_spreads,  # None: the default
    )
    parameters = nf.Parameters.initial(design)
    if not defaults:
        parameters = parameters.replace(omega=np.full((1, 1, 25), initial_credit))
    controller = nf.Controller(design, parameters)

    def derivative(x: NDArray[np.float64], u: float) -> NDArray[np.float64]:
        return np.array([x[1], -3.0 * np.sin(x[0]) - 0.5 * x[1] + (1.5 + 0.5 * np.cos(x[0])) * u])

    x = np.array([0.2, 0.0])
    t_end, squares, count = STEPS * DT, 0.0, 0
    for k in range(STEPS):
        t = k * DT
        s, c = math.sin(t), math.cos(t)
        u = float(controller.step(x, [[0.5 * s, 0.5 * c, -(0.5 * s)]], DT).u[0])
        if t >= t_end - WINDOW:
            squares += (x[0] - 0.5 * s) ** 2
            count += 1
        half = 0.5 * DT
        k1 = derivative(x, u)
        k2 = derivative(x + half * k1, u)
        k3 = derivative(x + half * k2, u)
        k4 = derivative(x + DT * k3, u)
        x = x + (DT / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
    return math.sqrt(squares / count)


def example_args(initial_credit: float, adapt_spreads: bool) -> list[str]:
    """The example's arguments for a variant (none for the defaults)."""
    args = [] if initial_credit == 0.0 else ["--initial-credit", f"{initial_credit:g}"]
    return args + (["--adapt-spreads"] if adapt_spreads else [])


@lru_cache(maxsize=None)
def rust_rms(initial_credit: float, adapt_spreads: bool) -> float:
    """The number `cargo run -p nfcore --example readme_plant` prints for a variant."""
    cargo: Optional[str] = shutil.which("cargo")
    if cargo is None:
        pytest.skip("cargo is not installed")
    command = [cargo, "run", "-q", "-p", "nfcore", "--example", "readme_plant", "--"]
    run = subprocess.run(
        command + example_args(initial_credit, adapt_spreads),
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, "CARGO_TERM_COLOR": "never"},
        check=False,
    )
    assert run.returncode == 0, run.stderr
    match = re.fullmatch(r"rms_error_last_5s (\S+)\n", run.stdout)
    assert match is not None, run.stdout
    return float(match.group(1))


def rust_section() -> str:
    """The README's "Use from Rust" section."""
    text = README.read_text(encoding="utf-8")
    return text.split("## Use from Rust", 1)[1].split("\n## ", 1)[0]


@pytest.mark.parametrize("variant", [VARIANTS[0], VARIANTS[3]], ids=["defaults", "credits_1_spreads_adapted"])
def test_rust_example_equals_python(variant: tuple[float, bool]) -> None:
    assert abs(rust_rms(*variant) - python_rms(*variant)) < 1e-9


def test_defaults_track_best_and_the_docs_quote_the_runs() -> None:
    rms = {variant: rust_rms(*variant) for variant in VARIANTS}
    # Starting the credits at 0 and keeping the spreads fixed (nfcore::defaults) is the best of the four, and
    # each change alone is worse.
    assert min(rms, key=rms.__getitem__) == VARIANTS[0]
    assert rms[VARIANTS[0]] < 0.01 < rms[VARIANTS[1]] < rms[VARIANTS[2]] < rms[VARIANTS[3]]
    quoted = {
        ROOT / "docs" / "paper-notes.md": "{:.4f}",
        ROOT / "crates" / "nfcore" / "src" / "lib.rs": "{:.4f}",
    }
    for path, form in quoted.items():
        text = path.read_text(encoding="utf-8")
        for variant, value in rms.items():
            number = form.format(value)
            assert number in text, f"{path.name} does not quote {number} for {variant}"
    # The README shows the example's output for the defaults and for the old Python defaults.
    section = rust_section()
    for variant in (VARIANTS[0], VARIANTS[3]):
        args = example_args(*variant)
        command = " ".join(["cargo run -q -p nfcore --example readme_plant", *(["--", *args] if args else [])])
        printed = re.search(re.escape(command) + r"\n# rms_error_last_5s (\S+)", section)
        assert printed is not None, f"the README does not show the output of `{command}`"
        assert abs(float(printed.group(1)) - rms[variant]) < 1e-9


def test_readme_rust_code_is_the_example() -> None:
    """Every code line of the README's Rust block (but its imports) is a line of the example, in order."""
    block = re.search(r"```rust\n(.*?)```", rust_section(), re.S)
    assert block is not None
    example = [line.strip() for line in EXAMPLE.read_text(encoding="utf-8").splitlines()]
    position = 0
    for line in block.group(1).splitlines():
        line = line.strip()
        if not line or line.startswith(("//", "use ")):
            continue
        assert line in example[position:], f"README line not in the example (in order): {line}"
        position = example.index(line, position) + 1


def test_the_docs_quote_the_defaults_module() -> None:
    """The defaults the README's Rust section and the crate docs list are the values of nfcore's defaults.rs."""
    source = (ROOT / "crates" / "nfcore" / "src" / "defaults.rs").read_text(encoding="utf-8")
    values = dict(re.findall(r"pub const (\w+): \w+ = ([^;]+);", source))
    number = {name: f"{float(value):g}" for name, value in values.items() if name != "ADAPT_SPREADS"}
    fragments = [
        f"Q = {number['Q_SCALE']} I",
        f"ρ = {number['RHO']}",
        f"ε* = {number['BOUNDARY_LAYER']}",
        f"δ = {number['DELTA']}",
        f"b = {number['SHAPE_EXPONENT']}",
        f"ω_ii = {number['INITIAL_CREDIT']}",
        "not adapted" if values["ADAPT_SPREADS"] == "false" else "spreads adapted",
    ]
    crate_docs = (ROOT / "crates" / "nfcore" / "src" / "lib.rs").read_text(encoding="utf-8")
    for text, where in ((rust_section(), "README.md"), (crate_docs, "nfcore's lib.rs")):
        for fragment in fragments:
            assert fragment in text, f"{where} does not say {fragment!r}"
