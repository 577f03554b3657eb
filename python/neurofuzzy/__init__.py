"""neurofuzzy: the stable adaptive neuro-fuzzy tracking controller of Tsai, Liu, Tseng and Lin.

The numerical work happens in a Rust core (``nfcore``); this package exposes it to Python.

- Membership functions: :class:`Shape` (TYPE I-IV of (14)), :class:`LrSet` (12)-(13) and :class:`Membership`
  (LR sets, Gaussians, sigmoids).
- Rule bases: :class:`GridRuleBase` with the product T-norm.
- Exceptions: :mod:`neurofuzzy.errors`, all subclasses of ``ValueError``.
"""

from __future__ import annotations

from neurofuzzy._core import GridRuleBase, LrSet, Membership, Shape, __version__
from neurofuzzy.errors import (
    ConvergenceError,
    DesignError,
    DimensionError,
    InfeasibleDesignError,
    NeuroFuzzyError,
    NoRuleFiredError,
    NonFiniteError,
    SingularError,
)

__all__ = [
    "__version__",
    "Shape",
    "LrSet",
    "Membership",
    "GridRuleBase",
    "NeuroFuzzyError",
    "DesignError",
    "InfeasibleDesignError",
    "DimensionError",
    "NonFiniteError",
    "SingularError",
    "ConvergenceError",
    "NoRuleFiredError",
]
