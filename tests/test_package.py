"""The package imports, re-exports the native module and its stubs match the compiled module."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import neurofuzzy
from neurofuzzy import _core, errors

HERE = Path(__file__).parent
PACKAGE = Path(neurofuzzy.__file__).parent
BENCHES = HERE.parent / "benches" / "python"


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


def test_the_python_benchmark_type_checks() -> None:
    pytest.importorskip("mypy")
    files = sorted(str(path) for path in BENCHES.glob("*.py"))
    assert files
    result = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", *files],
        capture_output=True,
        text=True,
        check=False,
        cwd=BENCHES,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def module_imports(path: Path) -> set[str]:
    """The neurofuzzy modules that ``path`` imports when it is imported: module-level imports only, without the
    ``if TYPE_CHECKING:`` blocks (imports inside functions run later, when called)."""
    found: set[str] = set()

    def visit(statements: list[ast.stmt]) -> None:
        for node in statements:
            if isinstance(node, ast.If):
                test = ast.unparse(node.test)
                if test not in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
                    visit(node.body)
                visit(node.orelse)
            elif isinstance(node, ast.Try):
                visit(node.body)
            elif isinstance(node, ast.Import):
                found.update(alias.name for alias in node.names if alias.name.startswith("neurofuzzy"))
            elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("neurofuzzy"):
                found.add(node.module)
                found.update(f"{node.module}.{alias.name}" for alias in node.names)

    visit(ast.parse(path.read_text()).body)
    return found


def test_the_modules_import_without_a_cycle() -> None:
    modules = {f"neurofuzzy.{path.stem}": path for path in PACKAGE.glob("*.py") if path.stem != "__init__"}
    # `from neurofuzzy import x` names a module only when x is one; the package itself imports the others.
    graph = {name: {m for m in module_imports(path) if m in modules and m != name} for name, path in modules.items()}
    assert "neurofuzzy.simulate" not in graph["neurofuzzy.plot"]

    def cycle_from(start: str, path: tuple[str, ...]) -> tuple[str, ...]:
        for following in graph[start]:
            if following in path:
                return (*path, following)
            found = cycle_from(following, (*path, following))
            if found:
                return found
        return ()

    for name in graph:
        assert not cycle_from(name, (name,)), f"import cycle {cycle_from(name, (name,))}"


def run_without(modules: list[str], code: str) -> subprocess.CompletedProcess[str]:
    """Runs ``code`` in a fresh interpreter in which importing any of ``modules`` fails."""
    block = "import sys\n" + "".join(f"sys.modules[{m!r}] = None\n" for m in modules)
    return subprocess.run([sys.executable, "-c", block + code], capture_output=True, text=True, check=False, cwd=HERE)


def test_matplotlib_and_tqdm_are_optional() -> None:
    # The package, a closed loop with a progress bar asked for, and the demo run without the plot extra.
    code = (
        "import neurofuzzy\n"
        "from neurofuzzy import paper\n"
        "r = paper.run_pendulum(t_end=0.01, progress=True)\n"
        "print(len(r))\n"
        "from neurofuzzy.__main__ import main\n"
        "main([])\n"
    )
    result = run_without(["matplotlib", "tqdm"], code)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("10\n") and "centre-average output" in result.stdout
    # The figures say which extra they need.
    result = run_without(["matplotlib"], "import neurofuzzy.plot")
    assert result.returncode != 0 and "pip install 'neurofuzzy[plot]'" in result.stderr


def test_reproduce_without_matplotlib_names_the_extra(tmp_path: Path) -> None:
    code = f"from neurofuzzy.__main__ import main\nraise SystemExit(main(['reproduce', 'pendulum', '--out', {str(tmp_path)!r}]))"
    result = run_without(["matplotlib"], code)
    assert result.returncode == 2
    assert "neurofuzzy[plot]" in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "summary.json").exists()


def test_main_prints_an_inference() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "neurofuzzy"], capture_output=True, text=True, check=True, cwd=HERE
    )
    assert "centre-average output" in result.stdout
    assert "rule base: GridRuleBase(inputs=[0, 1], label_counts=[5, 5], rules=25)" in result.stdout
