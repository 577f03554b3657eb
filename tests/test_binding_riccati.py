"""The Riccati bindings against scipy: the stabilising solution of (35) and the infeasible paper design."""

from __future__ import annotations

import numpy as np
import pytest

import neurofuzzy as nf

linalg = pytest.importorskip("scipy.linalg")


def residual(a: np.ndarray, b: np.ndarray, q: np.ndarray, rho: float, p: np.ndarray) -> float:
    """The relative residual of (35), ``|A^T P + P A + P b b^T P / rho^2 + Q|_F / |Q|_F``."""
    bb = np.outer(b, b)
    r = a.T @ p + p @ a + p @ bb @ p / rho**2 + q
    return float(np.linalg.norm(r) / np.linalg.norm(q))


def random_design(rng: np.random.Generator, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A companion matrix with real stable poles, ``b = (0, ..., 1)`` and a random SPD weight."""
    poles = -rng.uniform(0.5, 5.0, size=order)
    coefficients = np.poly(poles)  # s^p + c_1 s^(p-1) + ... + c_p
    alpha = coefficients[1:][::-1]  # alpha[0] multiplies the position error
    a = nf.companion(alpha)
    m = rng.normal(size=(order, order))
    q = m @ m.T + order * np.eye(order)
    return a, nf.input_vector(order), q


def test_companion_has_the_characteristic_polynomial() -> None:
    alpha = np.array([6.0, 11.0, 6.0])
    a = nf.companion(alpha)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(a).real), [-3.0, -2.0, -1.0], rtol=1e-12)
    assert a.shape == (3, 3) and a[2].tolist() == [-6.0, -11.0, -6.0]


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_solve_riccati_matches_scipy_on_feasible_designs(rng: np.random.Generator, order: int) -> None:
    compared = 0
    for _ in range(10):
        a, b, q = random_design(rng, order)
        gamma = nf.gamma_star(a, b, q)
        rho = gamma * rng.uniform(1.1, 5.0)
        p = nf.solve_riccati(a, b, q, rho)
        # Ours always: the residual at rounding level, P = P^T > 0 and the closed loop Hurwitz.
        assert residual(a, b, q, rho, p) < 1e-10
        assert np.array_equal(p, p.T)
        assert np.linalg.eigvalsh(p).min() > 0
        assert np.linalg.eigvals(a + np.outer(b, b) @ p / rho**2).real.max() < 0
        # scipy's only where scipy itself solved (35).
        reference = linalg.solve_continuous_are(a, b[:, None], q, np.array([[-(rho**2)]]))
        if residual(a, b, q, rho, reference) > 1e-10:
            continue
        compared += 1
        assert np.linalg.norm(p - reference) <= 1e-8 * np.linalg.norm(reference)
    assert compared >= 5, "scipy solved too few of the designs to compare against"


def test_pendulum_design_of_the_paper_is_infeasible() -> None:
    a = nf.companion([10.0, 100.0])
    b = nf.input_vector(2)
    q = 10.0 * np.eye(2)
    assert nf.gamma_star(a, b, q) == pytest.approx(0.3162, abs=1e-4)
    with pytest.raises(nf.InfeasibleDesignError) as info:
        nf.solve_riccati(a, b, q, 0.02)
    assert info.value.gamma_star == pytest.approx(0.316, abs=1e-3)
    assert info.value.rho == 0.02
    # And rho = 0.5 gives the P of docs/design.md section 4.
    np.testing.assert_allclose(nf.solve_riccati(a, b, q, 0.5), [[56.78, 0.5635], [0.5635, 0.0557]], rtol=1e-3)


def test_riccati_arguments_are_checked() -> None:
    a = nf.companion([10.0, 100.0])
    with pytest.raises(nf.DimensionError, match="`b` has shape \\(3,\\)"):
        nf.solve_riccati(a, [0.0, 0.0, 1.0], np.eye(2), 0.5)
    with pytest.raises(nf.DimensionError, match="`A`"):
        nf.gamma_star(np.zeros((2, 3)), [0.0, 1.0], np.eye(2))
    with pytest.raises(nf.DesignError):
        nf.solve_riccati(a, [0.0, 1.0], np.eye(2), -1.0)
    with pytest.raises(nf.DesignError, match="`A` must be Hurwitz"):
        nf.gamma_star(np.eye(2), [0.0, 1.0], np.eye(2))  # not Hurwitz
    with pytest.raises(nf.NonFiniteError, match="`Q`"):
        nf.solve_riccati(a, [0.0, 1.0], np.eye(2) * np.nan, 0.5)
    with pytest.raises(TypeError, match="`rho` must be a real number \\(float or int\\), got bool"):
        nf.solve_riccati(a, [0.0, 1.0], np.eye(2), True)
    with pytest.raises(nf.NonFiniteError):
        nf.companion([np.nan, 1.0])
    with pytest.raises(nf.DesignError, match="`order` = 0 must be an int in \\[1, 64\\]"):
        nf.input_vector(0)


@pytest.mark.parametrize("order", [2**40, 2**62, 2**70])
def test_sizes_are_checked_before_allocating(order: int) -> None:
    with pytest.raises(nf.DesignError, match=f"`order` = {order} must be an int in \\[1, 64\\]"):
        nf.input_vector(order)
    with pytest.raises(TypeError, match="`order` must be an int, got float"):
        nf.input_vector(2.0)
    with pytest.raises(nf.DimensionError, match="`alpha` has shape \\(100000,\\), needs shape \\(p,\\) with 1 <= p <= 64"):
        nf.companion(np.ones(10**5))
    with pytest.raises(nf.DimensionError, match="`A` has shape \\(65, 65\\)"):
        nf.gamma_star(np.eye(65), np.ones(65), np.eye(65))
