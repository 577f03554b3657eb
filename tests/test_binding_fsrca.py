"""The FuzzySystem binding: centre average against numpy, LMOM locations, the numerical defuzzifiers, pickling."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import neurofuzzy as nf


def system(rng: np.random.Generator) -> tuple[nf.FuzzySystem, dict[str, np.ndarray]]:
    shape = nf.Shape.type_iii(2.0)
    labels = [nf.LrSet(c, 0.8, 1.1, shape) for c in (-1.0, 0.0, 1.0)]
    base = nf.GridRuleBase([0, 1], [labels, labels])
    values = {
        "centres": rng.normal(size=9),
        "left": rng.uniform(0.5, 2.0, size=9),
        "right": rng.uniform(0.5, 2.0, size=9),
        "beta": rng.uniform(0.5, 2.0, size=9),
        "omega": rng.uniform(0.1, 2.0, size=9),
    }
    fs = nf.FuzzySystem(base, values["centres"], values["left"], values["right"], shape, values["beta"], values["omega"])
    return fs, values


def test_centre_average_equals_numpy(rng: np.random.Generator) -> None:
    fs, v = system(rng)
    for _ in range(10):
        state = rng.uniform(-1.5, 1.5, size=2)
        a = fs.firing_strengths(state)
        # (16) with TYPE III b = 2: L^-1(A) = sqrt(1/A - 1); (10) centre average weighted by omega.
        locations = v["centres"] - v["beta"] * (v["left"] - v["right"]) / 2 * np.sqrt(1 / a - 1)
        np.testing.assert_allclose(fs.lmom_locations(state), locations, rtol=1e-12, atol=1e-12)
        expected = np.sum(v["omega"] * a * locations) / np.sum(v["omega"] * a)
        assert fs.centre_average(state) == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_numerical_defuzzifiers_and_properties(rng: np.random.Generator) -> None:
    fs, v = system(rng)
    state = np.array([0.2, -0.4])
    coarse = fs.centre_of_area(state, -20.0, 20.0, 2001)
    fine = fs.centre_of_area(state, -20.0, 20.0, 20001)
    assert abs(coarse - fine) < 1e-3
    assert -20.0 <= fs.max_criterion(state, -20.0, 20.0, 4001) <= 20.0
    assert fs.rules == 9 and np.array_equal(fs.centres, v["centres"]) and fs.shape == nf.Shape.type_iii(2.0)
    again = pickle.loads(pickle.dumps(fs))
    assert again.centre_average(state) == fs.centre_average(state)
    assert np.array_equal(again.stage_two_credits, v["omega"])


def test_fuzzy_system_arguments_are_checked(rng: np.random.Generator) -> None:
    fs, v = system(rng)
    base = fs.rule_base
    shape = nf.Shape.type_iii(2.0)
    with pytest.raises(nf.DimensionError, match="`centres` has shape \\(8,\\), needs shape \\(9,\\)"):
        nf.FuzzySystem(base, v["centres"][:8], v["left"], v["right"], shape)
    with pytest.raises(nf.DesignError):
        nf.FuzzySystem(base, v["centres"], -v["left"], v["right"], shape)
    with pytest.raises(nf.DesignError):
        nf.FuzzySystem(base, v["centres"], v["left"], v["right"], shape, stage_two_credits=-v["omega"])
    with pytest.raises(nf.DimensionError, match="`state`"):
        fs.centre_average([0.0])
    with pytest.raises(nf.NonFiniteError):
        fs.centre_average([np.nan, 0.0])
    with pytest.raises(nf.DesignError):
        fs.centre_of_area([0.0, 0.0], 1.0, -1.0, 10)
    # A grid too large to finish in seconds is refused before any work (2**24 points, 2**28 points x rules).
    with pytest.raises(nf.DesignError, match="`points` = 1099511627776 must be an int in \\[2, 16777216\\]"):
        fs.centre_of_area([0.0, 0.0], -1.0, 1.0, 2**40)
    with pytest.raises(TypeError, match="`points` must be an int, got bool"):
        fs.max_criterion([0.0, 0.0], -1.0, 1.0, True)
    with pytest.raises(TypeError, match="`lo` must be a real number"):
        fs.max_criterion([0.0, 0.0], "-1", 1.0, 10)
    with pytest.raises(TypeError, match="`shape` must be a Shape, got str"):
        nf.FuzzySystem(base, v["centres"], v["left"], v["right"], "type_iii")  # type: ignore[arg-type]
