"""Docstrings of the bindings added after the membership and rule-base classes: examples run, every argument of
every public callable is documented (the checks of test_docs.py, for these names)."""

from __future__ import annotations

import doctest
import inspect
import re
from collections.abc import Iterator
from typing import Any

import pytest

import neurofuzzy
from neurofuzzy import _core

CLASSES: list[Any] = [
    _core.FuzzySystem,
    _core.Design,
    _core.Parameters,
    _core.Controller,
    _core.StepResult,
    _core.InvertedPendulum,
    _core.TwoLinkRobot,
]
FUNCTIONS: list[Any] = [_core.companion, _core.input_vector, _core.gamma_star, _core.solve_riccati, _core.fit_credits]


def callables() -> Iterator[tuple[str, Any, str]]:
    for cls in CLASSES:
        if cls is not _core.StepResult:  # no constructor
            yield cls.__name__, cls, cls.__doc__ or ""
        for name, member in vars(cls).items():
            if not name.startswith("_") and callable(member):
                function = getattr(cls, name)
                yield f"{cls.__name__}.{name}", function, function.__doc__ or ""
    for function in FUNCTIONS:
        yield function.__name__, function, function.__doc__ or ""


def documented_parameters(doc: str) -> set[str]:
    match = re.search(r"Parameters\n-+\n(.*?)(?:\n\n[A-Z][a-z]+\n-+\n|\Z)", doc, re.S)
    if match is None:
        return set()
    names: set[str] = set()
    for line in match.group(1).splitlines():
        if line and not line.startswith(" ") and " : " in line:
            names.update(name.strip() for name in line.split(" : ")[0].split(","))
    return names


@pytest.mark.parametrize("obj", CLASSES + FUNCTIONS, ids=lambda obj: obj.__name__)
def test_docstring_examples_run(obj: Any) -> None:
    parser = doctest.DocTestParser()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    test = parser.get_doctest(obj.__doc__ or "", {"neurofuzzy": neurofuzzy}, obj.__name__, None, 0)
    assert test.examples, f"{obj.__name__} has no example"
    assert runner.run(test).failed == 0


CALLABLES = list(callables())


@pytest.mark.parametrize(("name", "function", "doc"), CALLABLES, ids=[name for name, _, _ in CALLABLES])
def test_every_argument_is_documented(name: str, function: Any, doc: str) -> None:
    assert doc.strip(), f"{name} has no docstring"
    parameters = [p for p in inspect.signature(function).parameters if p not in ("self", "cls", "$self", "$cls")]
    missing = set(parameters) - documented_parameters(doc)
    assert not missing, f"{name}: undocumented arguments {sorted(missing)}"


def test_new_names_are_re_exported() -> None:
    for obj in CLASSES + FUNCTIONS:
        assert getattr(neurofuzzy, obj.__name__) is obj
        assert obj.__name__ in neurofuzzy.__all__
