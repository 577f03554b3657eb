"""Grid rule bases through the binding: firing strengths against an independent numpy derivation, errors."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from neurofuzzy import DesignError, DimensionError, GridRuleBase, LrSet, Membership, NonFiniteError, Shape


def reference_strengths(state: np.ndarray, inputs: list[int], degrees: list[list[object]]) -> np.ndarray:
    """Rule j = l_1 + L_1 (l_2 + L_2 (...)): the product of its labels' degrees, first input fastest (5), (A4)."""
    per_input = [np.array([label(state[i]) for label in labels]) for i, labels in zip(inputs, degrees)]
    strengths = np.ones(1)
    for values in per_input:
        # np.outer(values, strengths) puts the earlier inputs on the fast (last) axis after ravel.
        strengths = np.outer(values, strengths).ravel()
    return strengths


def triangle(c: float, a: float) -> tuple[Membership, object]:
    return Membership.lr(c, a, a, Shape.type_i(1.0)), lambda s: max(0.0, 1.0 - abs(s - c) / a)


def cauchy(c: float, a: float) -> tuple[Membership, object]:
    return Membership.lr(c, a, a, Shape.type_iii(2.0)), lambda s: 1.0 / (1.0 + ((s - c) / a) ** 2)


def robot_labels() -> list[tuple[Membership, object]]:
    """NB, NS, PS, PB of the robot example (section 7)."""
    return [
        (Membership.sigmoid_falling(-1.0, 5.0), lambda s: 1.0 / (1.0 + math.exp(5.0 * (s + 1.0)))),
        (Membership.gaussian(-0.6, 1.0), lambda s: math.exp(-((s + 0.6) ** 2))),
        (Membership.gaussian(0.6, 1.0), lambda s: math.exp(-((s - 0.6) ** 2))),
        (Membership.sigmoid_rising(1.0, 5.0), lambda s: 1.0 / (1.0 + math.exp(-5.0 * (s - 1.0)))),
    ]


def build(inputs: list[int], labelled: list[list[tuple[Membership, object]]]) -> tuple[GridRuleBase, list]:
    base = GridRuleBase(inputs, [[m for m, _ in labels] for labels in labelled])
    return base, [[f for _, f in labels] for labels in labelled]


CASES = {
    "pendulum 5x5": ([0, 1], [[cauchy(k * math.pi / 12, math.pi / 12) for k in range(-2, 3)]] * 2),
    "robot 4^4": ([0, 1, 2, 3], [robot_labels()] * 4),
    "mixed 3x2x4, permuted inputs": (
        [2, 0, 4],
        [
            [triangle(-1.0, 1.0), triangle(0.0, 1.0), triangle(1.0, 1.0)],
            [cauchy(-0.5, 0.7), cauchy(0.5, 0.7)],
            robot_labels(),
        ],
    ),
}


@pytest.mark.parametrize("case", CASES)
def test_firing_strengths_equal_the_numpy_product(case: str, rng: np.random.Generator) -> None:
    inputs, labelled = CASES[case]
    base, degrees = build(inputs, labelled)
    assert base.rules == math.prod(len(labels) for labels in labelled) == len(base)
    n = max(inputs) + 1
    states = rng.uniform(-1.5, 1.5, size=(20, n))
    for state in states:
        got = base.firing_strengths(state)
        assert got.shape == (base.rules,) and got.dtype == np.float64
        np.testing.assert_allclose(got, reference_strengths(state, inputs, degrees), rtol=1e-13, atol=1e-15)
    batch = base.firing_strengths(states)
    assert batch.shape == (len(states), base.rules)
    np.testing.assert_array_equal(batch, np.stack([base.firing_strengths(s) for s in states]))


def test_rule_index_and_labels_are_inverse() -> None:
    inputs, labelled = CASES["mixed 3x2x4, permuted inputs"]
    base, _ = build(inputs, labelled)
    assert base.inputs == 3
    assert base.input_indices == [2, 0, 4]
    assert base.label_counts == [3, 2, 4]
    assert base.min_state_len == 5
    counts = base.label_counts
    # First input fastest: itertools.product varies its last factor fastest, so iterate reversed.
    for rule, labels in enumerate(itertools.product(*(range(c) for c in reversed(counts)))):
        expected = tuple(reversed(labels))
        assert base.rule_labels(rule) == expected
        assert base.rule_index(expected) == rule
    assert base.labels(1) == [m for m, _ in labelled[1]]


def test_lr_sets_are_accepted_as_labels() -> None:
    lr = LrSet.symmetric(0.0, 1.0, Shape.type_iii(2.0))
    base = GridRuleBase([0], [[lr, Membership.gaussian(1.0, 1.0)]])
    assert base.labels(0)[0] == Membership.from_lr_set(lr)


PENDULUM = GridRuleBase([0, 1], [[Membership.gaussian(c, 1.0) for c in (-1.0, 0.0, 1.0)]] * 2)


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda: PENDULUM.firing_strengths([0.1]), DimensionError, r"`state` has shape \(1,\), needs shape .*n >= 2"),
        (
            lambda: PENDULUM.firing_strengths(np.zeros((2, 3, 2))),
            DimensionError,
            r"`state` has shape \(2, 3, 2\), needs shape \(n,\) or \(N, n\)",
        ),
        (lambda: PENDULUM.firing_strengths(np.zeros((4, 1))), DimensionError, r"`state` has shape \(4, 1\)"),
        (lambda: PENDULUM.firing_strengths(5.0), DimensionError, r"`state` has shape \(\)"),
        (lambda: PENDULUM.firing_strengths([0.0, math.nan]), NonFiniteError, "`state` must be finite"),
        (lambda: PENDULUM.firing_strengths("x"), TypeError, "`state` must be a float or an array"),
        (lambda: PENDULUM.rule_labels(9), IndexError, r"`rule` = 9 is out of range: needs 0 <= rule < 9"),
        (lambda: PENDULUM.rule_labels(-1), IndexError, "`rule` = -1"),
        (lambda: PENDULUM.rule_index([0]), DimensionError, r"`labels` has shape \(1,\), needs shape \(2,\)"),
        (lambda: PENDULUM.rule_index([0, 3]), IndexError, r"`labels\[1\]` = 3 is out of range"),
        (lambda: PENDULUM.labels(2), IndexError, "`k` = 2"),
        (lambda: GridRuleBase([0, 1], [[Membership.gaussian(0.0, 1.0)]]), DimensionError, "labels"),
        (lambda: GridRuleBase([], []), DesignError, "number of inputs"),
        (lambda: GridRuleBase([0], [[]]), DesignError, "number of labels"),
        (lambda: GridRuleBase([-1], [[Membership.gaussian(0.0, 1.0)]]), DesignError, r"`inputs\[0\]` = -1"),
        (lambda: GridRuleBase([0], [["NB"]]), TypeError, r"`labels\[0\]\[0\]` must be a Membership or an LrSet, got str"),
        (lambda: GridRuleBase("01", [[Membership.gaussian(0.0, 1.0)]]), TypeError, "`inputs` must be a list of int"),
        (lambda: GridRuleBase([True], [[Membership.gaussian(0.0, 1.0)]]), TypeError, r"`inputs\[0\]` must be an int, got bool"),
        (
            lambda: GridRuleBase(list(range(40)), [[Membership.gaussian(0.0, 1.0)] * 2] * 40),
            DesignError,
            r"number of rules .* allowed range \[1, 1048576\]",
        ),
        (lambda: PENDULUM.rule_labels(True), TypeError, "`rule` must be an int, got bool"),
        (lambda: PENDULUM.labels(2**70), IndexError, "`k`"),
        (lambda: PENDULUM.rule_index([0, 1.0]), TypeError, r"`labels\[1\]` must be an int, got float"),
    ],
)
def test_bad_input_raises_its_exception_naming_the_argument(
    call: object, error: type[Exception], message: str
) -> None:
    assert callable(call)
    with pytest.raises(error, match=message):
        call()


def test_plain_data_round_trips() -> None:
    data = PENDULUM.to_dict()
    assert data["inputs"] == PENDULUM.input_indices and len(data["labels"]) == PENDULUM.inputs
    again = GridRuleBase.from_dict(data)
    assert again.to_dict() == data and again.firing_strengths([0.1, -0.2]).tolist() == PENDULUM.firing_strengths([0.1, -0.2]).tolist()
    with pytest.raises(DesignError, match="`rule_base.extra` is not a key"):
        GridRuleBase.from_dict({**data, "extra": 1})
    with pytest.raises(DesignError, match="`rule_base.labels\\[0\\]\\[0\\].kind`"):
        GridRuleBase.from_dict({**data, "labels": [[{"kind": "triangle"}]] * 2})
