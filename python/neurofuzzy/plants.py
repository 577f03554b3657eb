"""Plants of the class (1): n subsystems of relative degree p, affine in the input.

.. code-block:: text

    y_i^(p) = f_i(x) + sum_j g_ij(x) u_j + v_i(x, t),     i = 1..n                       (1), (3)
    x = (y_1, y_1', ..., y_1^(p-1), y_2, ...)              n*p state entries, n inputs

Anything with ``states``, ``subsystems``, ``order`` and ``derivative(t, x, u)`` is a :class:`Plant`;
:func:`simulate <neurofuzzy.simulate.simulate>` integrates it by :func:`rk4_step`. A plant may bring its own
``step(t, x, u, dt)`` (one integration step with ``u`` held); the two plants of section 7, implemented in Rust,
do, and are re-exported here: :class:`InvertedPendulum` (57) and :class:`TwoLinkRobot` (58)-(59). They check
their arguments (finite states within ``1e6``, inputs within ``1e9``, parameters in physical ranges) so that every
result is finite, and :func:`simulate <neurofuzzy.simulate.simulate>` runs them in a native loop.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, cast, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from neurofuzzy._core import InvertedPendulum, TwoLinkRobot

__all__ = ["Plant", "InvertedPendulum", "TwoLinkRobot", "rk4_step", "stepper", "Stepper"]

#: ``(t, x, u, dt) -> x(t + dt)``: one integration step with ``u`` held.
Stepper = Callable[[float, NDArray[np.float64], NDArray[np.float64], float], Any]


@runtime_checkable
class Plant(Protocol):
    """A plant of the class (1): ``x' = F(t, x, u)`` with ``states = subsystems * order``."""

    @property
    def states(self) -> int:
        """The number of state entries ``n * p``."""
        ...

    @property
    def subsystems(self) -> int:
        """The number of subsystems ``n``: inputs and outputs."""
        ...

    @property
    def order(self) -> int:
        """The order ``p`` (relative degree) of every subsystem."""
        ...

    def derivative(self, t: float, x: NDArray[np.float64], u: NDArray[np.float64]) -> ArrayLike:
        """The state derivative ``F(t, x, u)``, shape ``(states,)``.

        Parameters
        ----------
        t : float
            Time, s.
        x : ndarray, shape (states,)
            The state.
        u : ndarray, shape (subsystems,)
            The control held over the step.
        """
        ...


def _rk4(plant: Any, t: float, x: NDArray[np.float64], u: NDArray[np.float64], dt: float) -> NDArray[np.float64]:
    """The classic fourth-order Runge-Kutta step with ``u`` held (zero-order hold).

    .. code-block:: text

        k1 = F(t, x, u)                    k3 = F(t + h/2, x + h/2 k2, u)
        k2 = F(t + h/2, x + h/2 k1, u)     k4 = F(t + h, x + h k3, u)
        x(t + h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
    """
    derivative = plant.derivative
    half = 0.5 * dt
    k1 = np.asarray(derivative(t, x, u), dtype=np.float64)
    k2 = np.asarray(derivative(t + half, x + half * k1, u), dtype=np.float64)
    k3 = np.asarray(derivative(t + half, x + half * k2, u), dtype=np.float64)
    k4 = np.asarray(derivative(t + dt, x + dt * k3, u), dtype=np.float64)
    result: NDArray[np.float64] = x + (dt / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
    return result


def rk4_step(plant: Plant, t: float, x: ArrayLike, u: ArrayLike, dt: float) -> NDArray[np.float64]:
    """The state one period ``dt`` after ``t``, with the input ``u`` held over the period.

    Uses the plant's own ``step`` if it has one (the Rust plants integrate by the same RK4 in Rust), otherwise
    the classic RK4 step on ``plant.derivative``.

    Parameters
    ----------
    plant : Plant
        The plant.
    t : float
        Time at the start of the step, s.
    x : array_like, shape (states,)
        The state at ``t``.
    u : array_like, shape (subsystems,)
        The input held over the step.
    dt : float
        The step, s (``> 0``).

    Examples
    --------
    >>> class Integrator:  # y'' = u
    ...     states, subsystems, order = 2, 1, 2
    ...     def derivative(self, t, x, u):
    ...         return [x[1], u[0]]
    >>> rk4_step(Integrator(), 0.0, [0.0, 0.0], [2.0], 0.5).tolist()   # y = t^2, y' = 2t: exact for RK4
    [0.25, 1.0]
    """
    state = stepper(plant)(t, np.asarray(x, dtype=np.float64), np.asarray(u, dtype=np.float64), dt)
    return np.asarray(state, dtype=np.float64)


def stepper(plant: Plant) -> Stepper:
    """The function ``(t, x, u, dt) -> x(t + dt)`` that :func:`rk4_step` uses for ``plant``, looked up once.

    Parameters
    ----------
    plant : Plant
        The plant.
    """
    own = getattr(plant, "step", None)
    if callable(own):
        return cast(Stepper, own)

    def step(t: float, x: NDArray[np.float64], u: NDArray[np.float64], dt: float) -> NDArray[np.float64]:
        return _rk4(plant, t, x, u, dt)

    return step
