"""The defaults of a design, read from the Rust core (``nfcore::defaults``), where they are defined once.

A :class:`~neurofuzzy.Design` argument left at ``None`` takes the value here.

Attributes
----------
Q_SCALE : float
    The Riccati weight ``Q_i = Q_SCALE * I`` of (35).
RHO : float
    The attenuation level ``rho`` of (35).
BOUNDARY_LAYER : float
    The boundary layer ``eps*`` of the projection (37).
DELTA : float
    The eigenvalue floor of the ``"spd"`` supervisor, and the default diagonal floor of ``"general"``.
SHAPE_EXPONENT : float
    The exponent ``b`` of the default consequent shape, TYPE III.
INITIAL_CREDIT : float
    The initial credits ``omega_ii`` of :meth:`~neurofuzzy.Parameters.initial` (off the diagonal 0).
ADAPT_SPREADS : bool
    Whether ``theta_a`` adapts.

Examples
--------
>>> from neurofuzzy import defaults
>>> defaults.RHO, defaults.ADAPT_SPREADS
(0.5, False)
"""

from __future__ import annotations

from neurofuzzy._core import _DEFAULTS

__all__ = ["Q_SCALE", "RHO", "BOUNDARY_LAYER", "DELTA", "SHAPE_EXPONENT", "INITIAL_CREDIT", "ADAPT_SPREADS"]

Q_SCALE: float = float(_DEFAULTS["Q_SCALE"])
RHO: float = float(_DEFAULTS["RHO"])
BOUNDARY_LAYER: float = float(_DEFAULTS["BOUNDARY_LAYER"])
DELTA: float = float(_DEFAULTS["DELTA"])
SHAPE_EXPONENT: float = float(_DEFAULTS["SHAPE_EXPONENT"])
INITIAL_CREDIT: float = float(_DEFAULTS["INITIAL_CREDIT"])
ADAPT_SPREADS: bool = bool(_DEFAULTS["ADAPT_SPREADS"])
