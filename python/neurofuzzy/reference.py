"""Desired trajectories: what the controller tracks.

A reference is any callable ``reference(t)`` returning the ``(n, p + 1)`` array whose row ``i`` is
``(y_id, y_id', ..., y_id^(p))``: the desired output with the derivatives that the error ``e_i`` and the
consequent ``y_id^(p) - alpha_i . e_i`` of (24) need. The two references of section 7 are sums of sinusoids, whose
derivatives of every order are exact:

.. code-block:: text

    y(t)     = a sin wt + b cos wt
    y^(k)(t) = w^k (a sin^(k) wt + b cos^(k) wt),   sin' = cos, cos' = -sin

The paper's two references are defined once, in the Rust plants (``InvertedPendulum.reference``,
``TwoLinkRobot.reference``, which the native loop of :func:`~neurofuzzy.simulate.simulate` evaluates);
:func:`pendulum_reference` and :func:`robot_reference` build the same sums here from their terms
(``reference_terms()``). :class:`Sinusoids` is for references of one's own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from neurofuzzy._core import InvertedPendulum, TwoLinkRobot

__all__ = ["Reference", "Sinusoid", "Sinusoids", "pendulum_reference", "robot_reference"]


@runtime_checkable
class Reference(Protocol):
    """A desired trajectory: ``reference(t)`` is the ``(n, p + 1)`` array of ``y_id^(k)(t)``, ``k = 0..p``."""

    def __call__(self, t: float) -> NDArray[np.float64]:
        """The desired outputs and their first ``p`` derivatives at time ``t``."""
        ...


@dataclass(frozen=True)
class Sinusoid:
    """One sinusoid ``sine * sin(frequency t) + cosine * cos(frequency t)``.

    Parameters
    ----------
    sine : float
        Amplitude ``a`` of ``sin wt``.
    cosine : float
        Amplitude ``b`` of ``cos wt``.
    frequency : float
        Angular frequency ``w`` in rad/s.
    """

    sine: float
    cosine: float
    frequency: float

    def derivative(self, order: int, t: float) -> float:
        """The ``order``-th time derivative at ``t`` (``order = 0`` is the signal itself).

        Parameters
        ----------
        order : int
            The order of the derivative, ``>= 0``.
        t : float
            Time in s.
        """
        if order < 0:
            raise ValueError(f"order must be >= 0, got {order}")
        s, c = math.sin(self.frequency * t), math.cos(self.frequency * t)
        a, b = self.sine, self.cosine
        # The derivatives of (sin, cos) cycle with period 4: (sin, cos) -> (cos, -sin) -> (-sin, -cos) -> ...
        value = (a * s + b * c, a * c - b * s, -(a * s + b * c), b * s - a * c)[order % 4]
        return value * self.frequency**order


class Sinusoids:
    """A reference whose output ``i`` is the sum of the sinusoids ``terms[i]``, with ``order`` derivatives.

    Parameters
    ----------
    terms : sequence of sequences of Sinusoid
        ``terms[i]`` are the sinusoids summed into output ``i`` (an empty sequence is the zero signal).
    order : int
        The relative degree ``p``: a sample holds ``y_id`` and its first ``p`` derivatives.

    Examples
    --------
    >>> ref = Sinusoids([[Sinusoid(1.0, 0.0, 2.0)]], order=2)   # sin 2t
    >>> ref(0.0).tolist()
    [[0.0, 2.0, 0.0]]
    """

    def __init__(self, terms: Sequence[Sequence[Sinusoid]], order: int = 2) -> None:
        if order < 1:
            raise ValueError(f"order must be >= 1, got {order}")
        if not terms:
            raise ValueError("terms must name at least one output")
        self.terms: tuple[tuple[Sinusoid, ...], ...] = tuple(tuple(output) for output in terms)
        self.order = order

    @property
    def n(self) -> int:
        """The number of outputs."""
        return len(self.terms)

    def __call__(self, t: float) -> NDArray[np.float64]:
        """The ``(n, order + 1)`` sample at ``t``.

        Parameters
        ----------
        t : float
            Time in s.
        """
        sample = np.empty((len(self.terms), self.order + 1))
        for i, output in enumerate(self.terms):
            for k in range(self.order + 1):
                sample[i, k] = sum(term.derivative(k, t) for term in output)
        return sample

    def __repr__(self) -> str:
        return f"Sinusoids({[list(output) for output in self.terms]!r}, order={self.order})"


def _terms(terms: list[list[tuple[float, float, float]]]) -> Sinusoids:
    return Sinusoids([[Sinusoid(*term) for term in output] for output in terms], order=2)


def pendulum_reference() -> Sinusoids:
    """The pendulum's reference of section 7.1, with two derivatives, from the Rust plant's terms."""
    return _terms(InvertedPendulum().reference_terms())


def robot_reference() -> Sinusoids:
    """The robot's reference (60), with two derivatives, from the Rust plant's terms."""
    return _terms(TwoLinkRobot().reference_terms())
