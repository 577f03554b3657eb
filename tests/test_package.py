"""The package imports, re-exports the native module and its stubs match the compiled module."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import neurofuzzy
from neurofuzzy import _core, errors

HERE = Path(__file__).parent


def test_public_names_are_re_exported() -> None:
    for name in ("Shape", "LrSet", "Membership", "GridRuleBase"):
        assert getattr(neurofuzzy, name) is getattr(_core, name)
    for name in errors.__all__:
        assert getattr(neurofuzzy, name) is getattr(errors, name)
    assert set(neurofuzzy.__all__) >= {"Shape", "LrSet", "Membership", "GridRuleBase", *errors.__all__}


def test_version_comes_from_cargo() -> None:
    from importlib.metadata import version

    assert neurofuzzy.__version__ == version("neurofuzzy")


def test_every_exception_is_a_value_error() -> None:
    for name in errors.__all__:
        cls = getattr(errors, name)
        assert issubclass(cls, errors.NeuroFuzzyError)
        assert issubclass(cls, ValueError)
    assert issubclass(errors.InfeasibleDesignError, errors.DesignError)


def test_infeasible_design_error_carries_gamma_star_and_rho() -> None:
    import pickle

    err = errors.InfeasibleDesignError("rho = 0.02 is infeasible", 0.3162, 0.02)
    again = pickle.loads(pickle.dumps(err))
    assert (again.gamma_star, again.rho, str(again)) == (0.3162, 0.02, "rho = 0.02 is infeasible")


def test_stubs_match_the_compiled_module() -> None:
    pytest.importorskip("mypy")
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy.stubtest",
            "neurofuzzy._core",
            "--allowlist",
            str(HERE / "stubtest-allowlist.txt"),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_python_sources_type_check() -> None:
    pytest.importorskip("mypy")
    result = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", "-p", "neurofuzzy"],
        capture_output=True,
        text=True,
        check=False,
        cwd=HERE,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_main_prints_an_inference() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "neurofuzzy"], capture_output=True, text=True, check=True, cwd=HERE
    )
    assert "centre-average output" in result.stdout
    assert "rule base: GridRuleBase(inputs=[0, 1], label_counts=[5, 5], rules=25)" in result.stdout
