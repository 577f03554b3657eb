"""Docstrings: the native module's examples run, and every argument of every public callable is documented, in the
native module and in the pure-Python modules."""

from __future__ import annotations

import dataclasses
import doctest
import importlib
import inspect
import pkgutil
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import neurofuzzy
from neurofuzzy import _core

CLASSES = [_core.Shape, _core.LrSet, _core.Membership, _core.GridRuleBase]


def callables() -> Iterator[tuple[str, Any, str]]:
    """(name, callable, docstring holding its parameters) for every public constructor and method."""
    for cls in CLASSES:
        yield cls.__name__, cls, cls.__doc__ or ""
        for name, member in vars(cls).items():
            if not name.startswith("_") and callable(member):
                function = getattr(cls, name)
                yield f"{cls.__name__}.{name}", function, function.__doc__ or ""


def documented_parameters(doc: str) -> set[str]:
    """The names in a numpydoc ``Parameters`` section (``a, b : float`` documents both)."""
    match = re.search(r"Parameters\n-+\n(.*?)(?:\n\n[A-Z][a-z]+\n-+\n|\Z)", doc, re.S)
    if match is None:
        return set()
    names: set[str] = set()
    for line in match.group(1).splitlines():
        if line and not line.startswith(" ") and " : " in line:
            names.update(name.strip() for name in line.split(" : ")[0].split(","))
    return names


@pytest.mark.parametrize("cls", CLASSES, ids=lambda cls: cls.__name__)
def test_docstring_examples_run(cls: type) -> None:
    parser = doctest.DocTestParser()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    test = parser.get_doctest(cls.__doc__ or "", {"neurofuzzy": neurofuzzy}, cls.__name__, None, 0)
    assert test.examples, f"{cls.__name__} has no example"
    result = runner.run(test)
    assert result.failed == 0


CALLABLES = list(callables())


@pytest.mark.parametrize(("name", "function", "doc"), CALLABLES, ids=[name for name, _, _ in CALLABLES])
def test_every_argument_is_documented(name: str, function: Any, doc: str) -> None:
    assert doc.strip(), f"{name} has no docstring"
    parameters = [p for p in inspect.signature(function).parameters if p not in ("self", "cls", "$self", "$cls")]
    missing = set(parameters) - documented_parameters(doc)
    assert not missing, f"{name}: undocumented arguments {sorted(missing)}"


# --- The pure-Python modules -------------------------------------------------------------------------------------
# Every public module-level function and class, and every public method and property of those classes, has a
# docstring; every argument appears in its numpydoc ``Parameters`` section (a class's constructor arguments in the
# class docstring, under ``Parameters`` or, for a dataclass, ``Attributes``) with a description below it.

PURE_MODULES = sorted(
    f"neurofuzzy.{info.name}"
    for info in pkgutil.iter_modules(neurofuzzy.__path__)
    if not info.name.startswith("_") or info.name == "__main__"
)


def described_parameters(doc: str, sections: tuple[str, ...] = ("Parameters",)) -> set[str]:
    """The names in the given numpydoc sections that have a description line below them."""
    names: set[str] = set()
    doc = inspect.cleandoc(doc)
    for section in sections:
        match = re.search(rf"(?m)^{section}\n-+\n(.*?)(?=\n\n[A-Z][A-Za-z ]+\n-+\n|\Z)", doc, re.S)
        if match is None:
            continue
        lines = match.group(1).splitlines()
        for k, line in enumerate(lines):
            if line and not line.startswith(" "):
                described = k + 1 < len(lines) and lines[k + 1].startswith(" ") and lines[k + 1].strip()
                if described:
                    names.update(name.strip().lstrip("*") for name in line.split(" : ")[0].split(","))
    return names


def field_comments(cls: type) -> set[str]:
    """The fields of a dataclass documented by a ``#:`` comment on the line above them."""
    lines = inspect.getsource(cls).splitlines()
    names = set()
    for above, line in zip(lines, lines[1:]):
        match = re.match(r"\s+(\w+)\s*:", line)
        if match and above.strip().startswith("#:"):
            names.add(match.group(1))
    return names


def pure_callables() -> Iterator[tuple[str, Any, str, tuple[str, ...]]]:
    """(name, callable or None, docstring, sections holding its arguments) of every public pure-Python object."""
    for module_name in PURE_MODULES:
        module = importlib.import_module(module_name)
        yield module_name, None, module.__doc__ or "", ()
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != module_name:
                continue
            if inspect.isfunction(obj):
                yield f"{module_name}.{name}", obj, obj.__doc__ or "", ("Parameters",)
            elif inspect.isclass(obj):
                protocol = getattr(obj, "_is_protocol", False)
                plain = issubclass(obj, BaseException) or protocol
                yield f"{module_name}.{name}", None if plain else obj, obj.__doc__ or "", ("Parameters", "Attributes")
                for member_name, member in vars(obj).items():
                    if member_name.startswith("_"):
                        continue
                    if isinstance(member, property):
                        yield f"{module_name}.{name}.{member_name}", None, member.__doc__ or "", ()
                    elif isinstance(member, (staticmethod, classmethod)) or inspect.isfunction(member):
                        function = getattr(obj, member_name)
                        yield f"{module_name}.{name}.{member_name}", function, function.__doc__ or "", ("Parameters",)


PURE = list(pure_callables())


def test_every_pure_python_module_is_checked() -> None:
    assert {"neurofuzzy.simulate", "neurofuzzy.plot", "neurofuzzy.paper", "neurofuzzy.__main__"} <= set(PURE_MODULES)


@pytest.mark.parametrize(("name", "function", "doc", "sections"), PURE, ids=[entry[0] for entry in PURE])
def test_every_pure_python_argument_is_described(
    name: str, function: Any, doc: str, sections: tuple[str, ...]
) -> None:
    assert doc.strip(), f"{name} has no docstring"
    if function is None:
        return
    try:
        signature = inspect.signature(function)
    except (TypeError, ValueError):
        return
    parameters = [
        p.name
        for p in signature.parameters.values()
        if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
    ]
    described = described_parameters(doc, sections)
    if inspect.isclass(function) and dataclasses.is_dataclass(function):
        described |= field_comments(function)
    missing = set(parameters) - described
    assert not missing, f"{name}: arguments without a description {sorted(missing)}"


def test_the_equation_index_points_at_the_files_that_implement_them() -> None:
    """docs/design.md's "Where each equation lives": each file exists and names the first equation of its row."""
    root = Path(__file__).resolve().parents[1]
    text = (root / "docs" / "design.md").read_text()
    index = text.split("## Where each equation lives", 1)[1]
    rows = [line for line in index.splitlines() if line.startswith("| ") and "`crates/" in line]
    assert len(rows) >= 10
    for row in rows:
        equations, _, files = (cell.strip() for cell in row.strip("|").split("|"))
        first = re.match(r"\([\dA]+\)|§[\d.]+", equations)
        assert first, row
        paths = re.findall(r"`(crates/[^`]+)`", files)
        assert paths, row
        for path in paths:
            assert (root / path).is_file(), path
        assert first.group(0) in (root / paths[0]).read_text(), (first.group(0), paths[0])
