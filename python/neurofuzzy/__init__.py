"""neurofuzzy: the stable adaptive neuro-fuzzy tracking controller of Tsai, Liu, Tseng and Lin.

The numerical work happens in a Rust core (``nfcore``); this package exposes it to Python.

- Membership functions: :class:`Shape` (TYPE I-IV of (14)), :class:`LrSet` (12)-(13) and :class:`Membership`
  (LR sets, Gaussians, sigmoids).
- Rule bases: :class:`GridRuleBase` with the product T-norm.
- The standalone fuzzy system with rule credit assignment: :class:`FuzzySystem`.
- The Riccati design (35): :func:`companion`, :func:`input_vector`, :func:`gamma_star`, :func:`solve_riccati`.
- The adaptive controller: a :class:`Design` (validated once, immutable; its defaults in
  :mod:`neurofuzzy.defaults`), the learned :class:`Parameters`, the :class:`Controller` built from them (its
  steps return :class:`StepResult`) and the least-squares initial credits :func:`fit_credits`.
- The paper's plants: :class:`InvertedPendulum` (57) and :class:`TwoLinkRobot` (58)-(60).
- Closed loops: :func:`simulate` (a :class:`SimulationResult`), the :class:`Plant` protocol and :func:`rk4_step`
  for plants written in Python, :class:`Reference` trajectories (:class:`Sinusoid`, :class:`Sinusoids`).
- The paper's two experiments: :mod:`neurofuzzy.paper`; figures: :mod:`neurofuzzy.plot` (imports matplotlib).
- Designing for a plant of one's own: :func:`design_for` turns a :class:`PlantSpec` into a design with a
  :class:`DesignReport` (:mod:`neurofuzzy.design_assistant`); design files in TOML: :func:`save_design`,
  :func:`load_design`, :func:`save_controller`, :func:`load_controller`, ``Design.save``/``Design.load`` and
  ``Controller.save``/``Controller.load`` (:mod:`neurofuzzy.design_file`).
- Exceptions: :mod:`neurofuzzy.errors`, all subclasses of ``ValueError``.
"""

from __future__ import annotations

from neurofuzzy import defaults
from neurofuzzy._core import (
    Controller,
    Design,
    FuzzySystem,
    GridRuleBase,
    InvertedPendulum,
    LrSet,
    Membership,
    Parameters,
    Shape,
    StepResult,
    TwoLinkRobot,
    __version__,
    companion,
    fit_credits,
    gamma_star,
    input_vector,
    solve_riccati,
)
from neurofuzzy.plants import Plant, rk4_step
from neurofuzzy.design_assistant import DesignReport, PlantSpec, design_for
from neurofuzzy.design_file import load_controller, load_design, save_controller, save_design
from neurofuzzy.reference import Reference, Sinusoid, Sinusoids
from neurofuzzy.simulate import CaseResult, Faults, SimulationResult, run_case, simulate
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
    "FuzzySystem",
    "companion",
    "input_vector",
    "gamma_star",
    "solve_riccati",
    "Design",
    "Parameters",
    "Controller",
    "StepResult",
    "defaults",
    "fit_credits",
    "InvertedPendulum",
    "TwoLinkRobot",
    "NeuroFuzzyError",
    "DesignError",
    "InfeasibleDesignError",
    "DimensionError",
    "NonFiniteError",
    "SingularError",
    "ConvergenceError",
    "NoRuleFiredError",
    "Plant",
    "rk4_step",
    "Reference",
    "Sinusoid",
    "Sinusoids",
    "simulate",
    "SimulationResult",
    "Faults",
    "run_case",
    "CaseResult",
    "PlantSpec",
    "DesignReport",
    "design_for",
    "save_design",
    "load_design",
    "save_controller",
    "load_controller",
]
