"""FLL and FIS exports, evaluated by a third-party engine (the fuzzylite command-line tool) against the package."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import neurofuzzy as nf
from neurofuzzy.export import ExportError, SugenoSystem, fuzzy_system_sugeno, label_names, label_term

def clear_of_the_engines_threshold(system: nf.FuzzySystem, candidates: np.ndarray) -> np.ndarray:
    """The states at which every rule's weighted firing strength is 0 or well above 1e-6.

    fuzzylite leaves out a rule whose activation is at most its machine epsilon, 1e-6 (an engine setting that
    its command-line tool does not expose); the package does not. Where no rule is that weak, the two must agree.
    """
    inputs = system.rule_base.inputs
    weighted = [system.firing_strengths(s[:inputs]) * system.stage_two_credits for s in candidates]
    kept = [s[:inputs] for s, a in zip(candidates, weighted) if np.all((a == 0.0) | (a > 1e-5)) and np.any(a > 0.0)]
    assert len(kept) >= 20, f"only {len(kept)} usable states"
    return np.array(kept)


def random_labels(rng: np.random.Generator, count: int) -> list[nf.Membership]:
    """``count`` labels of every kind that has an exact term, spread over [-1, 1]."""
    centres = np.sort(rng.uniform(-1.0, 1.0, count))
    labels = []
    for k, c in enumerate(centres):
        spread = rng.uniform(0.6, 1.5)
        kind = k % 6
        if kind == 0:
            labels.append(nf.Membership.lr(c, spread, spread, nf.Shape.type_iii(rng.uniform(0.5, 4.0))))
        elif kind == 1:
            labels.append(nf.Membership.gaussian(c, spread))
        elif kind == 2:
            labels.append(nf.Membership.lr(c, spread, rng.uniform(0.6, 1.5), nf.Shape.type_ii(2.0)))
        elif kind == 3:
            labels.append(nf.Membership.sigmoid_rising(c, rng.uniform(1.0, 4.0)))
        elif kind == 4:
            labels.append(nf.Membership.lr(c, spread, spread, nf.Shape.type_ii(2.0)))
        else:
            labels.append(nf.Membership.sigmoid_falling(c, rng.uniform(1.0, 4.0)))
    return labels


def random_system(seed: int) -> nf.FuzzySystem:
    rng = np.random.default_rng(seed)
    counts = [int(c) for c in rng.integers(2, 5, size=rng.integers(1, 4))]
    base = nf.GridRuleBase(list(range(len(counts))), [random_labels(rng, c) for c in counts])
    m = base.rules
    spreads = rng.uniform(0.5, 2.0, m)
    return nf.FuzzySystem(
        base,
        rng.uniform(-5.0, 5.0, m),
        spreads,
        spreads,
        nf.Shape.type_iii(2.0),
        stage_one_credits=rng.uniform(0.5, 2.0, m),
        stage_two_credits=rng.uniform(0.1, 3.0, m),
    )


@pytest.mark.parametrize("fmt", ["fll", "fis"])
@pytest.mark.parametrize("seed", range(6))
def test_a_third_party_engine_evaluates_the_export_equal_to_the_centre_average(
    fmt: str, seed: int, fuzzylite: Any
) -> None:
    system = random_system(seed)
    sugeno = fuzzy_system_sugeno(system)
    states = clear_of_the_engines_threshold(system, np.random.default_rng(100 + seed).uniform(-1.0, 1.0, (200, 3)))
    expected = np.array([system.centre_average(s) for s in states])
    text = sugeno.to_fll() if fmt == "fll" else sugeno.to_fis()
    got = fuzzylite(text, fmt, states)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)


def test_triangles_export_exactly_where_a_rule_fires(fuzzylite: Any) -> None:
    tri = nf.Shape.type_i(1.0)
    labels = [nf.Membership.lr(c, 0.6, 0.4, tri) for c in (-0.5, 0.0, 0.5)]
    base = nf.GridRuleBase([0, 1], [labels, labels])
    system = nf.FuzzySystem(base, np.linspace(-4.0, 4.0, 9), np.ones(9), np.ones(9), tri,
                            stage_two_credits=np.linspace(0.5, 1.5, 9))
    states = clear_of_the_engines_threshold(system, np.random.default_rng(7).uniform(-0.5, 0.5, (60, 2)))
    expected = np.array([system.centre_average(s) for s in states])
    sugeno = fuzzy_system_sugeno(system)
    np.testing.assert_allclose(sugeno.evaluate(states), expected, rtol=1e-12, atol=1e-12)
    for fmt in ("fll", "fis"):
        text = sugeno.to_fll() if fmt == "fll" else sugeno.to_fis()
        np.testing.assert_allclose(fuzzylite(text, fmt, states), expected, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_the_numpy_evaluation_of_the_terms_equals_the_package(seed: int) -> None:
    system = random_system(seed)
    states = np.random.default_rng(seed).uniform(-1.5, 1.5, (50, system.rule_base.inputs))
    expected = np.array([system.centre_average(s) for s in states])
    np.testing.assert_allclose(fuzzy_system_sugeno(system).evaluate(states), expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    ("label", "shape_name"),
    [
        (nf.Membership.lr(0.0, 0.5, 0.5, nf.Shape.type_i(2.0)), "type_i"),
        (nf.Membership.lr(0.0, 0.5, 0.5, nf.Shape.type_ii(1.0)), "type_ii"),
        (nf.Membership.lr(0.0, 0.5, 0.7, nf.Shape.type_iii(2.0)), "type_iii"),
        (nf.Membership.lr(0.0, 0.5, 0.5, nf.Shape.type_iv(2.0, -3.0, 0.0)), "type_iv"),
    ],
)
def test_shapes_without_a_built_in_term_are_refused_by_name(label: nf.Membership, shape_name: str) -> None:
    with pytest.raises(ExportError, match=rf"label 'NB'.*{shape_name}"):
        label_term(label, "NB")


def test_a_skewed_consequent_is_refused_naming_the_rule() -> None:
    base = nf.GridRuleBase([0], [[nf.Membership.gaussian(-1.0, 1.0), nf.Membership.gaussian(1.0, 1.0)]])
    system = nf.FuzzySystem(base, [0.0, 1.0], [1.0, 2.0], [1.0, 1.0], nf.Shape.type_iii(2.0))
    with pytest.raises(ExportError, match="rule 1 skews its consequent"):
        fuzzy_system_sugeno(system)


def test_labels_are_named_from_negative_to_positive() -> None:
    labels = [nf.Membership.gaussian(c, 0.3) for c in (0.5, -0.5, 0.0)]
    base = nf.GridRuleBase([0], [labels])
    system = nf.FuzzySystem(base, [1.0, 2.0, 3.0], np.ones(3), np.ones(3), nf.Shape.type_iii(2.0))
    names = [name for name, _ in fuzzy_system_sugeno(system).inputs[0].terms]
    assert names == ["P", "N", "ZE"]
    assert label_names(9) == [f"L{k}" for k in range(9)]


def test_numbers_round_trip_through_the_text() -> None:
    value = 0.1 + 0.2
    base = nf.GridRuleBase([0], [[nf.Membership.gaussian(value, 1.0 / 3.0)]])
    system = nf.FuzzySystem(base, [value], [1.0], [1.0], nf.Shape.type_iii(2.0))
    text = fuzzy_system_sugeno(system).to_fll()
    assert "Constant 0.30000000000000004" in text
    assert isinstance(fuzzy_system_sugeno(system), SugenoSystem)
