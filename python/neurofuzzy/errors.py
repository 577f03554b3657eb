"""The exceptions of neurofuzzy.

Every exception subclasses :class:`NeuroFuzzyError`, which subclasses :class:`ValueError`, so code that already
catches ``ValueError`` keeps working. The native core raises the specific class for each kind of failure, with a
message that names the offending argument (in backquotes) and says the value or shape it needs. An
argument of the wrong type (a string or a bool where a number is wanted, a list where a :class:`~neurofuzzy.Design`
is) raises ``TypeError`` with the same kind of message. On any error the object called is left unchanged.
"""

from __future__ import annotations

__all__ = [
    "NeuroFuzzyError",
    "DesignError",
    "InfeasibleDesignError",
    "DimensionError",
    "NonFiniteError",
    "SingularError",
    "ConvergenceError",
    "NoRuleFiredError",
]


class NeuroFuzzyError(ValueError):
    """Base class of every neurofuzzy exception."""


class DesignError(NeuroFuzzyError):
    """A design parameter is out of its allowed range, contradicts another one, or is missing."""


class InfeasibleDesignError(DesignError):
    """The attenuation level ``rho`` of the Riccati design (35) is below the smallest feasible one.

    A real stabilising solution exists only for ``rho > gamma_star``, the H-infinity norm of
    ``Q^1/2 (sI - A)^-1 b``.

    Parameters
    ----------
    message : str
        The explanation, stating the smallest feasible ``rho``.
    gamma_star : float
        The smallest feasible attenuation level (the infimum).
    rho : float
        The attenuation level that was asked for.

    Attributes
    ----------
    gamma_star : float
        The smallest feasible attenuation level (the infimum).
    rho : float
        The attenuation level that was asked for.
    """

    gamma_star: float
    rho: float

    def __init__(self, message: str, gamma_star: float, rho: float) -> None:
        super().__init__(message)
        self.gamma_star = float(gamma_star)
        self.rho = float(rho)

    def __reduce__(self) -> tuple[type[InfeasibleDesignError], tuple[str, float, float]]:
        return (type(self), (str(self), self.gamma_star, self.rho))


class DimensionError(NeuroFuzzyError):
    """An argument has the wrong length or shape; the message gives the shape it had and the one it needs."""


class NonFiniteError(NeuroFuzzyError):
    """An argument that must be finite holds NaN or infinity."""


class SingularError(NeuroFuzzyError):
    """A matrix that must be inverted is (numerically) singular."""


class ConvergenceError(NeuroFuzzyError):
    """An iterative algorithm did not reach its tolerance."""


class NoRuleFiredError(NeuroFuzzyError):
    """No rule fires for the input (every firing strength is zero), so no output is defined."""
