"""The native module's docstrings: their examples run, and every argument of every public callable is documented."""

from __future__ import annotations

import doctest
import inspect
import re
from collections.abc import Iterator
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
