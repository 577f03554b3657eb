"""Membership functions through the binding: values against numpy re-derivations, scalars and arrays, errors."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from neurofuzzy import DesignError, LrSet, Membership, NonFiniteError, Shape

TOL = 1e-14

SHAPES = {
    "I": (Shape.type_i(1.5), lambda x: np.maximum(0.0, 1.0 - np.abs(x) ** 1.5)),
    "II": (Shape.type_ii(2.0), lambda x: np.exp(-(np.abs(x) ** 2.0))),
    "III": (Shape.type_iii(2.0), lambda x: 1.0 / (1.0 + np.abs(x) ** 2.0)),
    "IV": (Shape.type_iv(2.0, -3.0, 0.0), lambda x: np.where(np.abs(x) < 1, 2 * np.abs(x) ** 3 - 3 * x**2 + 1, 0.0)),
}


@pytest.mark.parametrize("name", SHAPES)
def test_shapes_match_equation_14(name: str, rng: np.random.Generator) -> None:
    shape, reference = SHAPES[name]
    x = rng.uniform(-2.0, 2.0, size=(4, 5))
    out = shape.eval(x)
    assert isinstance(out, np.ndarray) and out.shape == x.shape and out.dtype == np.float64
    np.testing.assert_allclose(out, reference(x), rtol=0, atol=TOL)
    scalar = shape.eval(float(x[0, 0]))
    assert isinstance(scalar, float)
    assert abs(scalar - float(reference(x[0, 0]))) < TOL


def test_inverse_and_spread_regressor_of_type_iii() -> None:
    shape = Shape.type_iii(2.0)
    level = np.linspace(0.01, 1.0, 50)
    np.testing.assert_allclose(shape.inverse(level), np.sqrt(1.0 / level - 1.0), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(shape.spread_regressor(level), np.sqrt(level * (1.0 - level)), rtol=0, atol=TOL)
    assert shape.spread_regressor(0.0) == 0.0


def test_lr_set_uses_its_own_spread_on_each_side(rng: np.random.Generator) -> None:
    centre, left, right = 0.3, 2.0, 0.5
    s = rng.uniform(-5.0, 5.0, size=200)
    z = np.where(s <= centre, (centre - s) / left, (s - centre) / right)
    expected = 1.0 / (1.0 + z**2)
    lr = LrSet(centre, left, right, Shape.type_iii(2.0))
    np.testing.assert_allclose(lr.degree(s), expected, rtol=0, atol=TOL)
    np.testing.assert_allclose(Membership.from_lr_set(lr).degree(s), expected, rtol=0, atol=TOL)
    np.testing.assert_allclose(Membership.lr(centre, left, right, Shape.type_iii(2.0)).degree(s), expected, atol=TOL)
    assert (lr.centre, lr.left, lr.right, lr.shape) == (centre, left, right, Shape.type_iii(2.0))


def test_gaussian_and_sigmoids_match_section_7(rng: np.random.Generator) -> None:
    s = rng.uniform(-3.0, 3.0, size=100)
    np.testing.assert_allclose(Membership.gaussian(0.6, 1.0).degree(s), np.exp(-((s - 0.6) ** 2)), atol=TOL)
    np.testing.assert_allclose(
        Membership.sigmoid_falling(-1.0, 5.0).degree(s), 1.0 / (1.0 + np.exp(5.0 * (s + 1.0))), atol=TOL
    )
    np.testing.assert_allclose(
        Membership.sigmoid_rising(1.0, 5.0).degree(s), 1.0 / (1.0 + np.exp(-5.0 * (s - 1.0))), atol=TOL
    )


def test_degree_accepts_lists_ints_numpy_scalars_and_0d_arrays() -> None:
    m = Membership.gaussian(0.0, 1.0)
    assert m.degree(0) == 1.0
    assert isinstance(m.degree(np.float64(1.0)), float)
    assert m.degree(np.float32(1.0)) == pytest.approx(math.exp(-1.0), abs=1e-7)
    listed = m.degree([0.0, 1.0])
    assert isinstance(listed, np.ndarray)
    np.testing.assert_allclose(listed, [1.0, math.exp(-1.0)], atol=TOL)
    zero_d = m.degree(np.array(1.0))
    assert isinstance(zero_d, np.ndarray) and zero_d.shape == ()
    ints = m.degree(np.arange(3))
    np.testing.assert_allclose(ints, np.exp(-(np.arange(3.0) ** 2)), atol=TOL)


def test_degree_rejects_non_numbers() -> None:
    with pytest.raises(TypeError, match="`s` must be a float or an array of floats, got str"):
        Membership.gaussian(0.0, 1.0).degree("0.5")
    with pytest.raises(TypeError, match="`s` must be a float or an array of floats, got bool"):
        Membership.gaussian(0.0, 1.0).degree(True)


NON_FINITE = [math.nan, math.inf, -math.inf, [0.5, math.nan], np.array([[0.1], [math.inf]])]


@pytest.mark.parametrize("value", NON_FINITE, ids=["nan", "inf", "-inf", "list", "array"])
def test_non_finite_input_is_an_error_naming_the_argument(value: object) -> None:
    """NaN would otherwise pass through (and ``inverse(nan)`` read as 0): each call names its argument."""
    with pytest.raises(NonFiniteError, match="`s` must be finite"):
        Membership.gaussian(0.0, 1.0).degree(value)  # type: ignore[call-overload]
    with pytest.raises(NonFiniteError, match="`s` must be finite"):
        LrSet.symmetric(0.0, 1.0, Shape.type_iii(2.0)).degree(value)  # type: ignore[call-overload]
    with pytest.raises(NonFiniteError, match="`x` must be finite"):
        Shape.type_ii(2.0).eval(value)  # type: ignore[call-overload]
    for method in (Shape.type_iii(2.0).inverse, Shape.type_i(1.0).spread_regressor):
        with pytest.raises(NonFiniteError, match="`level` must be finite"):
            method(value)  # type: ignore[operator]


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Shape.type_iii("2"), "`b` must be a real number \\(float or int\\), got str"),
        (lambda: Shape.type_i(True), "`b` must be a real number \\(float or int\\), got bool"),
        (lambda: Shape.type_iv(2.0, None, 0.0), "`a2` must be a real number \\(float or int\\), got NoneType"),
        (lambda: LrSet(0.0, 1.0, 1.0, "type_iii"), "`shape` must be a Shape, got str"),
        (lambda: LrSet.symmetric(0.0, [1.0], Shape.type_i(1.0)), "`spread` must be a real number"),
        (lambda: Membership.gaussian(0.0, np.float64(1.0) > 0), "`width` must be a real number \\(float or int\\), got bool"),
        (lambda: Membership.sigmoid_rising("c", 1.0), "`centre` must be a real number"),
        (lambda: Membership.from_lr_set(Shape.type_i(1.0)), "`set` must be a LrSet, got Shape"),
    ],
)
def test_wrong_types_name_their_argument(make: Any, match: str) -> None:
    with pytest.raises(TypeError, match=match):
        make()


def test_values_are_equal_by_parameters() -> None:
    assert Shape.type_iii(2.0) == Shape.type_iii(2.0)
    assert Shape.type_iii(2.0) != Shape.type_ii(2.0)
    assert LrSet.symmetric(0.0, 1.0, Shape.type_i(1.0)) == LrSet(0.0, 1.0, 1.0, Shape.type_i(1.0))
    assert repr(Membership.gaussian(0.5, 2.0)) == "Membership.gaussian(0.5, 2.0)"
    assert eval(repr(LrSet(1.0, 2.0, 0.5, Shape.type_iv(2.0, -3.0, 0.0)))) == LrSet(
        1.0, 2.0, 0.5, Shape.type_iv(2.0, -3.0, 0.0)
    )


@pytest.mark.parametrize(
    ("build", "error", "argument"),
    [
        (lambda: Shape.type_i(0.0), DesignError, "shape b"),
        (lambda: Shape.type_iii(-1.0), DesignError, "shape b"),
        (lambda: Shape.type_ii(math.nan), NonFiniteError, "shape b"),
        (lambda: Shape.type_iv(0.0, 1.0, 0.0), DesignError, "TYPE IV"),
        (lambda: Shape.type_iv(math.inf, 0.0, 0.0), NonFiniteError, "shape a3"),
        (lambda: LrSet(0.0, 0.0, 1.0, Shape.type_iii(2.0)), DesignError, "left spread a_L"),
        (lambda: LrSet(0.0, 1.0, -1.0, Shape.type_iii(2.0)), DesignError, "right spread a_R"),
        (lambda: LrSet(math.nan, 1.0, 1.0, Shape.type_iii(2.0)), NonFiniteError, "centre"),
        (lambda: LrSet.symmetric(0.0, 0.0, Shape.type_iii(2.0)), DesignError, "left spread a_L"),
        (lambda: Membership.lr(0.0, -1.0, 1.0, Shape.type_iii(2.0)), DesignError, "left spread a_L"),
        (lambda: Membership.gaussian(0.0, -1.0), DesignError, "width"),
        (lambda: Membership.gaussian(math.inf, 1.0), NonFiniteError, "centre"),
        (lambda: Membership.sigmoid_falling(0.0, 0.0), DesignError, "slope"),
        (lambda: Membership.sigmoid_rising(0.0, math.inf), NonFiniteError, "slope"),
    ],
)
def test_bad_parameters_raise_their_exception_naming_the_argument(
    build: object, error: type[Exception], argument: str
) -> None:
    assert callable(build)
    with pytest.raises(error, match=argument):
        build()
