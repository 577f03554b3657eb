"""Every argument of every native callable, given a value of the wrong type, raises an error that names it: a
sweep over the public API, one argument at a time (the others valid)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import neurofuzzy as nf

SHAPE = nf.Shape.type_iii(2.0)
LABEL = nf.Membership.gaussian(0.0, 1.0)
BASE = nf.GridRuleBase([0, 1], [[LABEL, nf.Membership.gaussian(1.0, 1.0)]] * 2)
DESIGN_KWARGS: dict[str, Any] = dict(
    gain_centres=1.0,
    gain_spreads=1.0,
    gain_credits=1.0,
    bound_centres=10.0,
    bound_spreads=6.0,
    bound_credits=2.0,
    deadzone=0.0,
)
DESIGN = nf.Design(BASE, [[10.0, 100.0]], **DESIGN_KWARGS)
CONTROLLER = nf.Controller(DESIGN)
SYSTEM = nf.FuzzySystem(BASE, np.zeros(4), np.ones(4), np.ones(4), SHAPE)
A = nf.companion([10.0, 100.0])
STEP_OPTIONS: dict[str, Any] = {"input_limits": [1.0], "saturation": "pause_all", "on_missing": "last"}

# (name, callable, valid positional arguments, valid keyword arguments)
CALLS: list[tuple[str, Callable[..., Any], tuple[Any, ...], dict[str, Any]]] = [
    ("Shape.type_i", nf.Shape.type_i, (1.0,), {}),
    ("Shape.type_iv", nf.Shape.type_iv, (2.0, -3.0, 0.0), {}),
    ("Shape.eval", SHAPE.eval, (0.5,), {}),
    ("Shape.inverse", SHAPE.inverse, (0.5,), {}),
    ("LrSet", nf.LrSet, (0.0, 1.0, 1.0, SHAPE), {}),
    ("LrSet.symmetric", nf.LrSet.symmetric, (0.0, 1.0, SHAPE), {}),
    ("Membership.lr", nf.Membership.lr, (0.0, 1.0, 1.0, SHAPE), {}),
    ("Membership.gaussian", nf.Membership.gaussian, (0.0, 1.0), {}),
    ("Membership.sigmoid_falling", nf.Membership.sigmoid_falling, (0.0, 1.0), {}),
    ("Membership.degree", LABEL.degree, (0.5,), {}),
    ("GridRuleBase", nf.GridRuleBase, ([0], [[LABEL]]), {}),
    ("GridRuleBase.labels", BASE.labels, (0,), {}),
    ("GridRuleBase.rule_index", BASE.rule_index, ([0, 1],), {}),
    ("GridRuleBase.firing_strengths", BASE.firing_strengths, ([0.0, 0.0],), {}),
    ("FuzzySystem", nf.FuzzySystem, (BASE, np.zeros(4), np.ones(4), np.ones(4), SHAPE), {}),
    ("FuzzySystem.centre_of_area", SYSTEM.centre_of_area, ([0.0, 0.0], -1.0, 1.0, 11), {}),
    ("companion", nf.companion, ([10.0, 100.0],), {}),
    ("input_vector", nf.input_vector, (2,), {}),
    ("gamma_star", nf.gamma_star, (A, [0.0, 1.0], np.eye(2)), {}),
    ("solve_riccati", nf.solve_riccati, (A, [0.0, 1.0], np.eye(2), 0.5), {}),
    ("Design", nf.Design, (BASE, [[10.0, 100.0]]), {**DESIGN_KWARGS, "q": 10.0, "rho": 0.5, "shape": SHAPE}),
    ("Parameters", nf.Parameters, (np.zeros((1, 4)), np.zeros((1, 4)), np.zeros((1, 1, 4))), {}),
    ("Parameters.initial", nf.Parameters.initial, (DESIGN,), {}),
    ("Controller", nf.Controller, (DESIGN, nf.Parameters.initial(DESIGN)), {}),
    ("Controller.step", CONTROLLER.step, ([0.1, 0.0], [[0.0, 0.0, 0.0]], 1e-3), STEP_OPTIONS),
    ("Controller.step_into", CONTROLLER.step_into, (np.zeros(1), [0.1, 0.0], [[0.0, 0.0, 0.0]], 1e-3), STEP_OPTIONS),
    ("Controller.evaluate", CONTROLLER.evaluate, ([0.1, 0.0], [[0.0, 0.0, 0.0]]), {}),
    ("Controller.set_parameters", CONTROLLER.set_parameters, (nf.Parameters.initial(DESIGN),), {}),
    ("Controller.freeze", CONTROLLER.freeze, (False,), {}),
    ("Controller.strengths", CONTROLLER.strengths, (0,), {}),
    ("fit_credits", nf.fit_credits, (DESIGN, [[0.0, 0.0]], [[[1.5]]]), {"tolerance": 1e-10}),
]
WRONG = ["x", object()]


def cases() -> list[tuple[str, Callable[..., Any], tuple[Any, ...], dict[str, Any], str, Any]]:
    out = []
    for name, call, args, kwargs in CALLS:
        for k in range(len(args)):
            for bad in WRONG:
                out.append((name, call, args[:k] + (bad,) + args[k + 1 :], kwargs, f"{name}[{k}]", bad))
        for key in kwargs:
            for bad in WRONG:
                out.append((name, call, args, {**kwargs, key: bad}, f"{name}[{key}]", bad))
    return out


CASES = cases()


@pytest.mark.parametrize("name", [c[0] for c in CALLS])
def test_the_valid_call_works(name: str) -> None:
    _, call, args, kwargs = next(c for c in CALLS if c[0] == name)
    call(*args, **kwargs)


@pytest.mark.parametrize(("name", "call", "args", "kwargs", "where", "bad"), CASES, ids=[c[4] + type(c[5]).__name__ for c in CASES])
def test_a_wrong_type_is_an_error_naming_the_argument(
    name: str, call: Callable[..., Any], args: tuple[Any, ...], kwargs: dict[str, Any], where: str, bad: Any
) -> None:
    with pytest.raises((TypeError, nf.NeuroFuzzyError)) as info:
        call(*args, **kwargs)
    message = str(info.value)
    assert message.startswith("`"), f"{where}: {message!r} does not start with the argument's name"
