"""A design assistant: from what a control engineer knows about a plant to a complete, feasible design.

:func:`design_for` takes a :class:`PlantSpec` (sizes, operating ranges, what is known of the input gain ``G``, the
disturbance and noise levels, the goals) and returns a :class:`DesignReport`: the design in the schema of
:mod:`neurofuzzy.design_file`, its initial parameters, and every choice with the value and the reason, readable as
text. The steps, each in a function of its own below:

.. code-block:: text

    alpha_i      from the wanted error poles (or a bandwidth: p poles at -w_b), by expanding prod (s - lambda_k);
                 alpha_i1 multiplies the position error (24); warnings for a slow pole
    Q, rho, P    Q = Q_SCALE I, rho = 2 gamma* (a margin of 2 over the smallest feasible rho), P the
                 stabilising solution of (35)
    labels       over each input's operating range: evenly spaced TYPE I (b = 1) triangles, spread = spacing, so
                 the firing strengths sum to one (Fact 1); the outer labels are shoulders
    bounds M     theta_c: 1.5 sup |f| (+ the disturbance); omega: 1.5 max |G - I| over what is known of G
    gains R^-1   from the wanted adaptation time tau: a model error D at the acceleration level moves the
                 position by D / alpha_i1 and sigma by k_sigma = (b^T P)_1 / alpha_i1 per unit D, so a rule with
                 firing strength a learns at the rate R^-1 k_sigma |a|^2: R^-1 = 1 / (tau k_sigma <|a|^2>)
    delta        half the smallest eigenvalue (or singular value) of G that is known
    omega(0)     least squares against the nominal G0 (section 6.2); without a model, the constant credits
                 that put G^ at the geometric mean of the gain bounds
    theta_c(0)   least squares against -f0 of the nominal model; 0 without one
    d_0          >= 3 sigma_noise (noise alone rarely adapts), < |(b^T P)_1| eps (a position error eps adapts)
    residual     Theorem 1: |e_1| <= max(rho xi / sqrt(lambda_min Q), d_0 / |(b^T P)_1|)

The plant class is that of :mod:`neurofuzzy.plants`: ``y_i^(p) = f_i(x) + sum_j g_ij(x) u_j + v_i`` with the state
``x = (y_1, y_1', ..., y_1^(p-1), y_2, ...)``; the disturbance bound is on ``|v_i|``, in the units of ``y^(p)``.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, Optional, Union, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from neurofuzzy._core import (
    Controller,
    Design,
    GridRuleBase,
    Membership,
    Shape,
    companion,
    fit_credits,
    gamma_star,
    input_vector,
    solve_riccati,
)
from neurofuzzy import design_file
from neurofuzzy.errors import DesignError

__all__ = ["PlantSpec", "Choice", "DesignReport", "design_for", "load_spec"]

Array = NDArray[np.float64]

#: ``Q_i = Q_SCALE I`` of (35): the core's default (``Q_SCALE`` of ``nfcore::defaults``).
Q_SCALE = 10.0
#: ``rho = RHO_MARGIN gamma*``: feasible with a margin (larger rho: smaller P, wider residual set).
RHO_MARGIN = 2.0
#: The bounds are this much above the largest value the known ranges need.
BOUND_MARGIN = 1.5
#: A pole is "slow" when this many times slower than the fastest pole of its subsystem.
SLOW_POLE_RATIO = 10.0
#: The deadzone keeps noise out when it is this many noise standard deviations of sigma.
NOISE_SIGMAS = 3.0
#: The boundary layer eps* of (37): the core's default.
BOUNDARY_LAYER = 0.05
#: The consequent shape (the spread regressor's): the core's default, TYPE III with b = 2.
SHAPE_EXPONENT = 2.0
#: The outer labels' outer spread, in widths of the operating range: shoulders that keep the sum of the
#: firing strengths within 1e-3 of one up to a range's width outside it.
SHOULDER = 1000.0
#: The largest rule count the assistant designs for (the fits hold SAMPLES x rules values).
MAX_RULES = 20000
#: Sample points of the operating box for the fits and the estimates.
SAMPLES = 2000


@dataclass(frozen=True)
class PlantSpec:
    """What is known about a plant, and what is wanted of the loop.

    Parameters
    ----------
    subsystems : int
        The number of outputs (and inputs) ``n``.
    order : int
        The relative degree ``p`` of every output.
    ranges : array_like
        Shape ``(n, p, 2)``: ``ranges[i][k] = (lo, hi)``, the operating range of ``y_i^(k)``, ``k = 0..p-1``.
    accuracy : float or array_like
        The position error wanted, per output (a float for all), in the outputs' units.
    poles : array_like, optional
        The wanted error poles: ``(p,)`` for every output or ``(n, p)``; complex poles in conjugate pairs.
    bandwidth : float or array_like, optional
        Instead of ``poles``: ``p`` poles at ``-bandwidth`` (rad/s).
    alpha : array_like, optional
        Instead of ``poles``: a given ``alpha``, shape ``(n, p)`` (checked for slow poles).
    noise : float or array_like
        The standard deviation of the measurement of each state component: a float, ``(p,)`` or ``(n, p)``.
    disturbance : float
        A bound on ``|v_i|``, in the units of ``y^(p)``.
    gain_eigenvalues : (float, float), optional
        Bounds on the eigenvalues of a symmetric positive definite ``G``.
    gain_singular_values : (float, float), optional
        Bounds on the singular values of ``G`` (a ``G`` with positive diagonal, not known to be symmetric).
    nominal_gain : callable or array_like, optional
        A nominal ``G0(x)`` (``x -> (n, n)``) or a constant ``(n, n)`` matrix.
    nominal_drift : callable, optional
        A nominal ``f0(x)`` (``x -> (n,)``).
    nominal_model : object, optional
        An object with ``drift(x)`` and ``gain(x)`` (the plants of :mod:`neurofuzzy.plants` have them): sets
        ``nominal_drift`` and ``nominal_gain``.
    drift_bound : float, optional
        A bound on ``|f_i|`` over the ranges, when there is no nominal drift.
    reference_frequency : float, optional
        The reference's highest frequency, rad/s (a slower error pole gets a warning).
    dt : float
        The control period, s.
    adaptation_time : float
        The wanted time constant of the adaptation, s.
    inputs : sequence of int, optional
        The state indices the rule base reads (default all ``n p``).
    labels : int or sequence of int, optional
        Labels per input (default the most that keep ``rules <= max_rules``, at most 7).
    max_rules : int
        The largest rule count the default labels may reach.
    deadzone : float, optional
        A given ``d_0`` instead of the assistant's (checked: it is warned about when adaptation cannot start).
    trial_plant : Plant, optional
        A simulation model (typically the nominal model as a plant) on which the assistant measures which blocks
        adapt and from which initial credits, instead of taking the defaults.
    trial_reference : callable, optional
        ``t -> (n, p+1)``: the reference of the trial runs (required with ``trial_plant``).
    trial_time : float
        The length of each trial run, s; the tail RMS error of its last half decides.
    trial_x0 : array_like, optional
        The trial runs' initial state (default the reference's at 0).
    """

    subsystems: int
    order: int
    ranges: Any
    accuracy: Any
    poles: Any = None
    bandwidth: Any = None
    alpha: Any = None
    noise: Any = 0.0
    disturbance: float = 0.0
    gain_eigenvalues: Optional[tuple[float, float]] = None
    gain_singular_values: Optional[tuple[float, float]] = None
    nominal_gain: Any = None
    nominal_drift: Optional[Callable[[Array], ArrayLike]] = None
    nominal_model: Any = None
    drift_bound: Optional[float] = None
    reference_frequency: Optional[float] = None
    dt: float = 1e-3
    adaptation_time: float = 1.0
    inputs: Optional[Sequence[int]] = None
    labels: Any = None
    max_rules: int = 256
    deadzone: Optional[float] = None
    trial_plant: Any = None
    trial_reference: Optional[Callable[[float], Any]] = None
    trial_time: float = 10.0
    trial_x0: Any = None


@dataclass(frozen=True)
class Choice:
    """One value of the design and the reason for it.

    Parameters
    ----------
    name : str
        What was chosen (``"alpha"``, ``"deadzone d_0"``, ...).
    value : str
        The value, as text.
    reason : str
        Why, with the numbers behind it.
    """

    name: str
    value: str
    reason: str


@dataclass
class DesignReport:
    """A design, its initial parameters, and the reasons for every value.

    Attributes
    ----------
    data : dict
        The design as plain data in the schema of :mod:`neurofuzzy.design_file` (``design`` is the native
        object built from it).
    parameters : dict
        The initial ``theta_c``, ``theta_a`` and ``omega``.
    choices : list of Choice
        Every value with its reason, in the order they were made.
    warnings : list of str
        What the designer should look at.
    quantities : dict
        The numbers behind the choices (``gamma_star``, ``btp``, ``sigma_noise``, ``residual_position``,
        ``rules``, ``state_bytes_f32``, ...), per subsystem where they differ.
    """

    data: dict[str, Any]
    parameters: dict[str, Array]
    choices: list[Choice] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    quantities: dict[str, Any] = field(default_factory=dict)

    @property
    def design(self) -> Design:
        """The design as the native object (:class:`Design`), built from :attr:`data`."""
        return design_file.design_from_data(self.data)

    def controller(self) -> Controller:
        """A new controller of this design, at the initial parameters."""
        return design_file.build(self.data, self.parameters)

    def save(self, path: design_file.PathLike) -> None:
        """Writes the design with its initial parameters as a controller file (see :mod:`neurofuzzy.design_file`).

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.
        """
        design_file.save_controller(self.controller(), path)

    def text(self) -> str:
        """The report as text: every choice with its value and reason, then the warnings."""
        width = max(len(c.name) for c in self.choices)
        lines = ["neurofuzzy design report", "=" * 24, ""]
        for choice in self.choices:
            lines.append(f"{choice.name:<{width}}  {choice.value}")
            lines.append(f"{'':<{width}}    because {choice.reason}")
        lines.append("")
        if self.warnings:
            lines.append("warnings:")
            lines.extend(f"  - {w}" for w in self.warnings)
        else:
            lines.append("warnings: none")
        return "\n".join(lines) + "\n"

    def __str__(self) -> str:
        return self.text()


# --- Reading the spec ------------------------------------------------------------------------------------------


def _per_output(value: Any, n: int, name: str) -> Array:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim == 0:
        array = np.full(n, float(array))
    if array.shape != (n,):
        raise DesignError(f"`{name}` must be a float or shape ({n},), got shape {array.shape}")
    return array


def _per_state(value: Any, n: int, p: int, name: str) -> Array:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim == 0:
        array = np.full((n, p), float(array))
    elif array.shape == (p,):
        array = np.tile(array, (n, 1))
    if array.shape != (n, p):
        raise DesignError(f"`{name}` must be a float, shape ({p},) or ({n}, {p}), got shape {array.shape}")
    return array


def _finite(array: Array, name: str) -> Array:
    if not np.all(np.isfinite(array)):
        raise DesignError(f"`{name}` must be finite, got {array.tolist()}")
    return array


def _ranges(spec: PlantSpec) -> Array:
    n, p = spec.subsystems, spec.order
    ranges = _finite(np.asarray(spec.ranges, dtype=np.float64), "ranges")
    if ranges.shape != (n, p, 2):
        raise DesignError(f"`ranges` must have shape ({n}, {p}, 2) (lo, hi of y_i^(k)), got {ranges.shape}")
    if np.any(ranges[..., 1] <= ranges[..., 0]):
        raise DesignError("`ranges`: every range needs lo < hi")
    return ranges


def _gain_function(spec: PlantSpec) -> Optional[Callable[[Array], Array]]:
    gain = spec.nominal_gain
    if gain is None and spec.nominal_model is not None:
        gain = spec.nominal_model.gain
    if gain is None:
        return None
    n = spec.subsystems
    if callable(gain):
        function = gain

        def evaluate(x: Array) -> Array:
            return np.asarray(function(x), dtype=np.float64).reshape(n, n)

        return evaluate
    matrix = _finite(np.asarray(gain, dtype=np.float64), "nominal_gain")
    if matrix.shape != (n, n):
        raise DesignError(f"`nominal_gain` must be a callable or shape ({n}, {n}), got shape {matrix.shape}")
    return lambda x: matrix


def _drift_function(spec: PlantSpec) -> Optional[Callable[[Array], Array]]:
    drift = spec.nominal_drift
    if drift is None and spec.nominal_model is not None:
        drift = spec.nominal_model.drift
    if drift is None:
        return None
    n = spec.subsystems
    function = drift
    return lambda x: np.asarray(function(x), dtype=np.float64).reshape(n)


def _samples(ranges: Array) -> Array:
    """``SAMPLES`` points uniform in the operating box, in state order (fixed seed: the design is reproducible)."""
    lo, hi = ranges[..., 0].ravel(), ranges[..., 1].ravel()
    rng = np.random.default_rng(20260101)
    return lo + (hi - lo) * rng.random((SAMPLES, lo.size))


# --- The steps -------------------------------------------------------------------------------------------------


def _fmt(values: Any) -> str:
    array = np.asarray(values, dtype=np.float64)
    if array.ndim == 0:
        return f"{float(array):.4g}"
    return "(" + ", ".join(_fmt(v) for v in array) + ")"


def _poles_to_alpha(poles: Array) -> Array:
    """``alpha`` with ``s^p + alpha_p s^(p-1) + ... + alpha_1 = prod (s - pole)``, ``alpha[0]`` on the position."""
    coefficients = np.poly(poles)
    if np.max(np.abs(coefficients.imag)) > 1e-9 * np.max(np.abs(coefficients)):
        raise DesignError(f"`poles`: complex poles must come in conjugate pairs, got {poles.tolist()}")
    return cast(Array, np.real(coefficients[1:])[::-1].copy())


def _alpha(spec: PlantSpec, report: DesignReport) -> Array:
    n, p = spec.subsystems, spec.order
    given = [name for name in ("poles", "bandwidth", "alpha") if getattr(spec, name) is not None]
    if len(given) != 1:
        raise DesignError(f"give exactly one of `poles`, `bandwidth`, `alpha`; got {given or 'none'}")
    if spec.alpha is not None:
        alpha = _finite(np.asarray(spec.alpha, dtype=np.float64), "alpha")
        if alpha.shape == (p,):
            alpha = np.tile(alpha, (n, 1))
        if alpha.shape != (n, p) or np.any(alpha <= 0):
            raise DesignError(f"`alpha` must be positive, shape ({p},) or ({n}, {p}), got {alpha.tolist()}")
        reason = "given"
    elif spec.bandwidth is not None:
        bandwidth = _finite(_per_output(spec.bandwidth, n, "bandwidth"), "bandwidth")
        if np.any(bandwidth <= 0):
            raise DesignError(f"`bandwidth` must be > 0, got {bandwidth.tolist()}")
        alpha = np.array([_poles_to_alpha(np.full(p, -w)) for w in bandwidth])
        reason = f"{p} error poles at -bandwidth = {_fmt(-bandwidth)} rad/s: (s + w)^{p} expanded"
    else:
        poles = np.asarray(spec.poles, dtype=np.complex128)
        if poles.shape == (p,):
            poles = np.tile(poles, (n, 1))
        if poles.shape != (n, p) or not np.all(np.isfinite(poles)):
            raise DesignError(f"`poles` must be finite, shape ({p},) or ({n}, {p}), got {np.shape(spec.poles)}")
        if np.any(poles.real >= 0):
            raise DesignError(f"`poles` must have negative real parts, got {poles.tolist()}")
        alpha = np.array([_poles_to_alpha(row) for row in poles])
        reason = "the wanted poles: prod (s - pole) expanded"
    report.choices.append(Choice("alpha", _fmt(alpha), f"{reason}; alpha_i1 multiplies the position error (24)"))
    roots = []
    for i in range(n):
        eigenvalues = np.linalg.eigvals(companion(alpha[i]))
        roots.append(eigenvalues)
        speeds = np.sort(np.abs(eigenvalues.real))
        report.choices.append(Choice(f"error poles {i}", _fmt(np.sort_complex(eigenvalues).real),
                                     "the eigenvalues of the companion matrix of alpha_i"))
        if p > 1 and speeds[0] * SLOW_POLE_RATIO < speeds[-1]:
            report.warnings.append(
                f"subsystem {i}: the error pole at {-speeds[0]:.3g} is more than {SLOW_POLE_RATIO:g}x slower than "
                f"the fastest ({-speeds[-1]:.3g}): the position error decays with a {1 / speeds[0]:.3g} s time "
                "constant. Give poles (or a bandwidth) instead of alpha."
            )
        if spec.reference_frequency is not None and speeds[0] < spec.reference_frequency:
            report.warnings.append(
                f"subsystem {i}: the slowest error pole ({-speeds[0]:.3g}) is slower than the reference's "
                f"frequency ({spec.reference_frequency:g} rad/s): the error cannot follow the reference"
            )
        if speeds[-1] * spec.dt > 0.2:
            report.warnings.append(
                f"subsystem {i}: the fastest error pole ({-speeds[-1]:.3g}) is fast for the control period "
                f"dt = {spec.dt:g} s (|pole| dt = {speeds[-1] * spec.dt:.2g} > 0.2)"
            )
    report.quantities["poles"] = roots
    return alpha


def _riccati(alpha: Array, report: DesignReport) -> tuple[Array, float, Array]:
    n, p = alpha.shape
    q = Q_SCALE * np.eye(p)
    b = input_vector(p)
    gammas = np.array([gamma_star(companion(alpha[i]), b, q) for i in range(n)])
    rho = RHO_MARGIN * float(gammas.max())
    riccati = np.array([solve_riccati(companion(alpha[i]), b, q, rho) for i in range(n)])
    btp = riccati[:, -1, :]
    report.choices.append(Choice("Q", f"{Q_SCALE:g} I", "the core's default weight; sigma, P and the deadzone "
                                 "all scale with Q (rho follows gamma*), so only alpha shapes the trade-offs"))
    report.choices.append(Choice("gamma*", _fmt(gammas), "||Q^1/2 (sI - A)^-1 b||_inf: (35) has a real solution "
                                 "only for rho >= gamma*"))
    report.choices.append(Choice("rho", f"{rho:.4g}", f"{RHO_MARGIN:g} x the largest gamma*: feasible with margin"))
    report.choices.append(Choice("P", _fmt(riccati), "the stabilising solution of (35) (A + rho^-2 b b^T P "
                                 "Hurwitz)"))
    report.choices.append(Choice("b^T P", _fmt(btp), "sigma_i = b^T P_i e_i, the error the adaptation sees"))
    report.quantities.update(gamma_star=gammas, rho=rho, riccati=riccati, btp=btp)
    return riccati, rho, btp


def _label_counts(spec: PlantSpec, inputs: list[int]) -> list[int]:
    k = len(inputs)
    if spec.labels is not None:
        counts = [int(c) for c in np.broadcast_to(np.asarray(spec.labels), (k,))]
        if min(counts) < 2:
            raise DesignError(f"`labels` must be >= 2 per input, got {counts}")
        return counts
    count = 2
    while count < 7 and (count + 1) ** k <= spec.max_rules:
        count += 1
    return [count] * k


def _labels(lo: float, hi: float, count: int) -> list[Membership]:
    """Evenly spaced TYPE I (b = 1) triangles over ``[lo, hi]`` with shoulders: a partition of unity."""
    centres = np.linspace(lo, hi, count)
    spacing = (hi - lo) / (count - 1)
    shoulder = SHOULDER * (hi - lo)
    triangle = Shape.type_i(1.0)
    labels = []
    for j, centre in enumerate(centres):
        left = shoulder if j == 0 else spacing
        right = shoulder if j == count - 1 else spacing
        labels.append(Membership.lr(float(centre), left, right, triangle))
    return labels


def _rule_base(spec: PlantSpec, ranges: Array, report: DesignReport) -> GridRuleBase:
    n, p = spec.subsystems, spec.order
    inputs = list(range(n * p)) if spec.inputs is None else [int(k) for k in spec.inputs]
    if not inputs or min(inputs) < 0 or max(inputs) >= n * p or len(set(inputs)) != len(inputs):
        raise DesignError(f"`inputs` must be distinct state indices in [0, {n * p}), got {inputs}")
    counts = _label_counts(spec, inputs)
    if math.prod(counts) > MAX_RULES:
        raise DesignError(f"`labels`: {counts} make {math.prod(counts)} rules; at most {MAX_RULES} are allowed")
    flat = ranges.reshape(n * p, 2)
    base = GridRuleBase(inputs, [_labels(flat[k, 0], flat[k, 1], c) for k, c in zip(inputs, counts)])
    samples = _samples(ranges)
    sums = np.array([base.firing_strengths(x).sum() for x in samples[:200]])
    names = ", ".join(f"x{k} in [{flat[k, 0]:.4g}, {flat[k, 1]:.4g}]: {c}" for k, c in zip(inputs, counts))
    report.choices.append(Choice("labels", names, "evenly spaced TYPE I (b = 1) triangles, spread = spacing, "
                                 f"shoulders outside the range: the firing strengths sum to one (Fact 1; measured "
                                 f"max |sum - 1| = {np.max(np.abs(sums - 1)):.1e} over the box)"))
    rules = base.rules
    if spec.labels is None:
        reason = f"the most labels (<= 7 per input) with rules <= max_rules = {spec.max_rules}"
    else:
        reason = "the given label counts"
    report.choices.append(Choice("rules", f"{rules} per subsystem (one rule base shared)", reason))
    report.quantities["rules"] = rules
    report.quantities["partition_error"] = float(np.max(np.abs(sums - 1)))
    return base


def _gain_knowledge(spec: PlantSpec, samples: Array, report: DesignReport) -> dict[str, Any]:
    """What is known of G: its structure, the bounds the supervisor and omega's box use, the nominal values."""
    n = spec.subsystems
    gain = _gain_function(spec)
    nominal = None if gain is None else np.array([gain(x) for x in samples])
    symmetric_nominal = nominal is not None and bool(np.allclose(nominal, nominal.transpose(0, 2, 1), atol=1e-12))
    known: dict[str, Any] = {"nominal": nominal, "function": gain}
    if spec.gain_eigenvalues is not None:
        lo, hi = (float(v) for v in spec.gain_eigenvalues)
        if not 0 < lo <= hi or not math.isfinite(hi):
            raise DesignError(f"`gain_eigenvalues` must be 0 < lo <= hi, got {spec.gain_eigenvalues}")
        known.update(kind="spd", lo=lo, hi=hi, source="the given eigenvalue bounds")
    elif spec.gain_singular_values is not None:
        lo, hi = (float(v) for v in spec.gain_singular_values)
        if not 0 < lo <= hi or not math.isfinite(hi):
            raise DesignError(f"`gain_singular_values` must be 0 < lo <= hi, got {spec.gain_singular_values}")
        known.update(kind="general", lo=lo, hi=hi, source="the given singular-value bounds")
    elif nominal is not None:
        if symmetric_nominal:
            eigenvalues = np.linalg.eigvalsh(nominal)
            lo, hi = float(eigenvalues.min()), float(eigenvalues.max())
            kind = "spd" if lo > 0 else "none"
        else:
            singular = np.linalg.svd(nominal, compute_uv=False)
            lo, hi = float(singular.min()), float(singular.max())
            kind = "general" if np.all(np.diagonal(nominal, axis1=1, axis2=2) > 0) else "none"
        if kind == "none":
            raise DesignError(
                "the nominal G is neither symmetric positive definite nor of positive diagonal over the ranges: "
                "the supervisor needs one of them (for a negative gain, feed -u to the plant)"
            )
        known.update(kind=kind, lo=lo, hi=hi, source="the nominal G over the operating box (not a guarantee)")
        report.warnings.append(
            "the gain bounds come from the nominal model sampled over the ranges: give gain_eigenvalues or "
            "gain_singular_values for a guaranteed supervisor floor"
        )
    else:
        raise DesignError("nothing is known of G: give `gain_eigenvalues`, `gain_singular_values`, `nominal_gain` "
                          "or `nominal_model`")
    known["symmetric"] = n > 1 and known["kind"] == "spd" and (nominal is None or symmetric_nominal)
    if known["kind"] == "general" and nominal is not None:
        known["diagonal_lo"] = float(np.diagonal(nominal, axis1=1, axis2=2).min())
    return known


def _bounds(spec: PlantSpec, samples: Array, known: Mapping[str, Any], report: DesignReport) -> dict[str, Any]:
    drift = _drift_function(spec)
    nominal_drift = None if drift is None else np.array([drift(x) for x in samples])
    if nominal_drift is not None:
        sup_f = float(np.abs(nominal_drift).max())
        source = "sup |f0| of the nominal model over the operating box"
    elif spec.drift_bound is not None:
        sup_f = float(spec.drift_bound)
        if not sup_f > 0 or not math.isfinite(sup_f):
            raise DesignError(f"`drift_bound` must be > 0 and finite, got {spec.drift_bound}")
        source = "the given drift bound"
    else:
        raise DesignError("give `nominal_drift`, `nominal_model` or `drift_bound`: the box on theta_c needs sup |f|")
    disturbance = float(spec.disturbance)
    if not disturbance >= 0 or not math.isfinite(disturbance):
        raise DesignError(f"`disturbance` must be >= 0 and finite, got {spec.disturbance}")
    centres = BOUND_MARGIN * (sup_f + disturbance)
    report.choices.append(Choice("bound theta_c", f"{centres:.4g}", f"{BOUND_MARGIN:g} x (sup |f| = {sup_f:.4g}, "
                                 f"{source}, + the disturbance bound {disturbance:g}): with summing-to-one "
                                 "labels, theta_c^j is f^ at rule j's node"))
    extent = max(abs(known["lo"] - 1.0), abs(known["hi"] - 1.0))
    nominal = known["nominal"]
    if nominal is not None:
        n = spec.subsystems
        off = nominal[:, ~np.eye(n, dtype=bool)]
        extent = max(extent, float(np.abs(off).max()) if off.size else 0.0)
    credits = BOUND_MARGIN * max(extent, 1.0 / BOUND_MARGIN)
    report.choices.append(Choice("bound omega", f"{credits:.4g}", f"G^ = I + omega . a must reach every G "
                                 f"between {known['lo']:.4g} and {known['hi']:.4g} ({known['source']}): "
                                 f"{BOUND_MARGIN:g} x max |G - I| = {extent:.4g} (at least 1)"))
    report.choices.append(Choice("bound theta_a", f"{centres:.4g}", "as theta_c (the spreads are not adapted)"))
    report.choices.append(Choice("boundary layer", f"{BOUNDARY_LAYER:g}", "the core's default eps* of (37)"))
    report.quantities.update(sup_drift=sup_f)
    return {"centres": centres, "spreads": centres, "credits": credits, "boundary_layer": BOUNDARY_LAYER,
            "nominal_drift": nominal_drift}


def _supervisor(known: Mapping[str, Any], report: DesignReport) -> dict[str, Any]:
    if known["kind"] == "spd":
        delta = 0.5 * known["lo"]
        report.choices.append(Choice("supervisor", f"spd, delta = {delta:.4g}", "G is symmetric positive definite "
                                     f"({known['source']}): the floor is half its smallest eigenvalue "
                                     f"{known['lo']:.4g}"))
        return {"kind": "spd", "delta": delta}
    delta_singular = 0.5 * known["lo"]
    delta_diagonal = max(delta_singular, 0.5 * known.get("diagonal_lo", known["lo"]))
    report.choices.append(Choice("supervisor", f"general, delta_diagonal = {delta_diagonal:.4g}, delta_singular = "
                                 f"{delta_singular:.4g}", f"G has a positive diagonal ({known['source']}): half "
                                 "its smallest singular value (and diagonal entry)"))
    return {"kind": "general", "delta_diagonal": delta_diagonal, "delta_singular": delta_singular}


def _sigma_gain(alpha: Array, btp: Array, frequency: float) -> float:
    """``|b^T P (jw I - A)^-1 b|``: how much sigma moves per unit of a model error at the frequency ``w``."""
    p = alpha.size
    a = companion(alpha)
    response = np.linalg.solve(1j * frequency * np.eye(p) - a, input_vector(p).astype(np.complex128))
    return float(abs(btp @ response))


def _mean_square_strength(base: GridRuleBase, samples: Array) -> float:
    return float(np.mean([np.sum(base.firing_strengths(x) ** 2) for x in samples[:200]]))


def _gains(spec: PlantSpec, alpha: Array, btp: Array, base: GridRuleBase, samples: Array,
           known: Mapping[str, Any], sup_f: float, ranges: Array, report: DesignReport) -> dict[str, Any]:
    n = spec.subsystems
    tau = float(spec.adaptation_time)
    if not tau > 0 or not math.isfinite(tau):
        raise DesignError(f"`adaptation_time` must be > 0 and finite, got {spec.adaptation_time}")
    slowest = float(np.min(np.abs(np.concatenate(report.quantities["poles"]).real)))
    frequency = spec.reference_frequency if spec.reference_frequency is not None else slowest / SLOW_POLE_RATIO
    k_sigma = np.array([_sigma_gain(alpha[i], btp[i], frequency) for i in range(n)])
    strength = _mean_square_strength(base, samples)
    centres = 1.0 / (tau * k_sigma * strength)
    report.choices.append(Choice("gain theta_c (R^-1)", _fmt(centres), f"adaptation time tau = {tau:g} s: a model "
                                 f"error D at the reference's frequency w = {frequency:.3g} rad/s moves sigma by "
                                 f"k_sigma = |b^T P (jw I - A)^-1 b| = {_fmt(k_sigma)} per unit D, and <|a|^2> = "
                                 f"{strength:.3g} over the box, so R^-1 = 1 / (tau k_sigma <|a|^2>)"))
    # The credits' regressor is a u_j: the same rate for an input of typical size u_typ.
    g_mid = math.sqrt(known["lo"] * known["hi"])
    span = np.abs(ranges[:, 0, :]).max(axis=1)
    u_typ = (sup_f + float(alpha[:, 0].max() * span.max())) / g_mid
    credits = np.outer(centres, np.ones(n)) / u_typ**2
    if known["symmetric"]:
        credits = np.full((n, n), float(credits.min()))
    report.choices.append(Choice("gain omega (R^-1)", _fmt(credits), f"as theta_c for the regressor a u_j, with a "
                                 f"typical |u| = (sup |f| + alpha_1 |y|max) / sqrt(g_lo g_hi) = {u_typ:.3g}"))
    if tau * slowest < 2.0:
        report.warnings.append(
            f"the adaptation time {tau:g} s is not well separated from the slowest error pole: the estimate of "
            "the gains assumes the adaptation is slower than the error dynamics"
        )
    return {"centres": centres.tolist(), "spreads": centres.tolist(), "credits": credits.tolist()}


def _deadzone(spec: PlantSpec, btp: Array, rho: float, ranges: Array, xi: Array,
              report: DesignReport) -> float:
    n, p = spec.subsystems, spec.order
    accuracy = _finite(_per_output(spec.accuracy, n, "accuracy"), "accuracy")
    if np.any(accuracy <= 0):
        raise DesignError(f"`accuracy` must be > 0, got {accuracy.tolist()}")
    noise = _finite(_per_state(spec.noise, n, p, "noise"), "noise")
    if np.any(noise < 0):
        raise DesignError(f"`noise` must be >= 0, got {noise.tolist()}")
    sigma_noise = float(np.sqrt(np.sum((btp * noise) ** 2)))
    floor = NOISE_SIGMAS * sigma_noise
    reach = float(np.min(np.abs(btp[:, 0]) * accuracy))
    if spec.deadzone is not None:
        d0 = float(spec.deadzone)
        if not d0 >= 0 or not math.isfinite(d0):
            raise DesignError(f"`deadzone` must be >= 0 and finite, got {spec.deadzone}")
        reason = "given"
    elif floor < reach:
        d0 = max(floor, 0.5 * reach)
        reason = (f"between {NOISE_SIGMAS:g} sigma_noise = {floor:.3g} (noise alone rarely adapts) and "
                  f"|(b^T P)_1| eps = {reach:.3g} (a position error of the accuracy goal eps adapts): "
                  "max(3 sigma_noise, half the latter)")
    else:
        d0 = floor
        smallest = floor / float(np.min(np.abs(btp[:, 0])))
        reason = f"{NOISE_SIGMAS:g} sigma_noise, so noise alone rarely adapts"
        report.warnings.append(
            f"the accuracy goal {_fmt(accuracy)} cannot be met with this noise: 3 sigma_noise = {floor:.3g} >= "
            f"|(b^T P)_1| eps = {reach:.3g}; the smallest reachable position error is about {smallest:.3g}. "
            "Reduce the noise of the derivatives (it enters through b^T P) or relax the goal."
        )
    report.choices.append(Choice("deadzone d_0", f"{d0:.4g}", reason))
    admitted = d0 / np.abs(btp[:, 0])
    span = ranges[:, 0, 1] - ranges[:, 0, 0]
    if np.any(admitted >= span):
        report.warnings.append(
            f"adaptation can never start: with d_0 = {d0:g}, a position error as large as the whole operating "
            f"range ({_fmt(span)}) gives |sigma| = {_fmt(np.abs(btp[:, 0]) * span)} <= d_0; the controller stays "
            "at its initial parameters. Choose d_0 below |(b^T P)_1| eps."
        )
    attenuation = rho * xi / math.sqrt(Q_SCALE)
    residual = np.maximum(attenuation, admitted)
    report.choices.append(Choice("Theorem 1 residual set", f"|e_1| <= {_fmt(residual)} (output units)",
                                 f"e converges to {{e^T Q e <= rho^2 xi^2}} (|e_1| <= rho xi / sqrt(q) = "
                                 f"{_fmt(attenuation)}, xi = {_fmt(xi)}: disturbance + fuzzy approximation error) "
                                 f"united with the deadzone {{|sigma| <= d_0}} (|e_1| <= d_0 / |(b^T P)_1| = "
                                 f"{_fmt(admitted)})"))
    if np.any(residual > accuracy):
        report.warnings.append(
            f"Theorem 1 guarantees only |e_1| <= {_fmt(residual)}, wider than the accuracy goal {_fmt(accuracy)}: "
            f"the guarantee assumes the worst lumped error xi = {_fmt(xi)} throughout; a better model of f or more "
            "labels (a smaller fuzzy approximation error) or a smaller disturbance bound narrows it. The loop "
            "usually does better than the guarantee: measure it."
        )
    report.quantities.update(sigma_noise=sigma_noise, deadzone=d0, residual_position=residual,
                             deadzone_position=admitted, accuracy=accuracy)
    return d0


def _least_squares(regressors: Array, targets: Array) -> tuple[Array, float]:
    solution, *_ = np.linalg.lstsq(regressors, targets, rcond=None)
    residual = regressors @ solution - targets
    return cast(Array, solution), float(np.abs(residual).max())


def _initial(spec: PlantSpec, base: GridRuleBase, samples: Array, bounds: Mapping[str, Any],
             known: Mapping[str, Any], probe: Controller, report: DesignReport) -> tuple[dict[str, Array], Array]:
    """The initial parameters, and the fuzzy approximation error of f (per subsystem) for Theorem 1."""
    n, m = spec.subsystems, base.rules
    strengths = np.array([base.firing_strengths(x) for x in samples])
    theta_c = np.zeros((n, m))
    approximation = np.zeros(n)
    nominal_drift = bounds["nominal_drift"]
    if nominal_drift is not None:
        for i in range(n):
            theta_c[i], approximation[i] = _least_squares(strengths, -nominal_drift[:, i])
        theta_c = np.clip(theta_c, -bounds["centres"], bounds["centres"])
        report.choices.append(Choice("theta_c(0)", f"least squares: f^ = -f0 at {len(samples)} points of the box",
                                     f"the nominal drift is known; max fit error {_fmt(approximation)}"))
    else:
        approximation[:] = float(spec.drift_bound or 0.0) / max(2, min(base.label_counts))
        report.choices.append(Choice("theta_c(0)", "0", "no nominal drift: f^ starts at 0 and is learned; the "
                                     "fuzzy approximation error is estimated as sup |f| / (labels per input)"))
    nominal = known["nominal"]
    if nominal is not None:
        fit = fit_credits(probe.design, samples, nominal, method="minimum_norm")
        omega = np.asarray(fit["omega"], dtype=np.float64)
        report.choices.append(Choice("omega(0)", f"least squares against the nominal G0 at {len(samples)} points",
                                     f"section 6.2; rms residual {fit['rms_residual']:.3g}, max "
                                     f"{fit['max_residual']:.3g}, {fit['clipped']} credits clipped to the bound"))
    else:
        g_mid = math.sqrt(known["lo"] * known["hi"])
        omega = np.zeros((n, n, m))
        for i in range(n):
            omega[i, i] = g_mid - 1.0
        report.choices.append(Choice("omega(0)", f"omega_ii = {g_mid - 1.0:.4g}, off-diagonal 0", "no nominal G: "
                                     "the labels sum to one, so this puts G^ at sqrt(g_lo g_hi) I, the geometric "
                                     f"mean of the bounds (off by at most sqrt(hi/lo) = "
                                     f"{math.sqrt(known['hi'] / known['lo']):.3g} x)"))
    return {"theta_c": theta_c, "theta_a": np.zeros((n, m)), "omega": omega}, approximation


def _adapted_blocks(spec: PlantSpec, design: dict[str, Any], parameters: dict[str, Array],
                    report: DesignReport) -> None:
    """Which blocks adapt and from which credits: measured on the trial plant when there is one."""
    if spec.trial_plant is None:
        report.choices.append(Choice("adapted blocks", "theta_c and omega; theta_a fixed at 0",
                                     "measured: on the README's example plant adapting the spreads from omega_ii = "
                                     "1 ends about 7x worse than omega from 0 with fixed spreads (tests/"
                                     "test_design_assistant.py re-measures it); give trial_plant to measure on "
                                     "this plant's model"))
        return
    if spec.trial_reference is None:
        raise DesignError("`trial_reference` is required with `trial_plant`")
    from neurofuzzy.simulate import simulate

    n, m = parameters["omega"].shape[0], parameters["omega"].shape[2]
    credits = {"as above": parameters["omega"], "0 (G^ = I)": np.zeros((n, n, m))}
    results: dict[tuple[bool, str], float] = {}
    for spreads in (False, True):
        for name, omega in credits.items():
            trial = {**design, "adapt_spreads": spreads}
            controller = design_file.build(trial, {**parameters, "omega": omega})
            try:
                run = simulate(spec.trial_plant, controller, spec.trial_reference, spec.trial_time, spec.dt,
                               x0=spec.trial_x0, progress=False)
                tail = run.e[run.t >= 0.5 * spec.trial_time]
                error = float(np.sqrt(np.mean(tail**2))) if np.all(np.isfinite(run.x)) else math.inf
            except ValueError:
                error = math.inf
            results[(spreads, name)] = error
    spreads, name = min(results, key=lambda key: (results[key], key[0], key[1] != "as above"))
    design["adapt_spreads"] = spreads
    parameters["omega"] = credits[name]
    table = "; ".join(f"{'adapted' if a else 'fixed'} spreads, omega(0) {c}: {e:.3g}"
                      for (a, c), e in results.items())
    report.choices.append(Choice("adapted blocks", f"theta_c, omega{' and theta_a' if spreads else ''}; omega(0) "
                                 f"{name}", f"measured on the trial plant, RMS error over the last half of "
                                 f"{spec.trial_time:g} s: {table}"))
    report.quantities["trial"] = results


def _cost(n: int, p: int, base: GridRuleBase, report: DesignReport) -> None:
    m = base.rules
    parameters = n * (n + 2) * m
    buffers = 2 * n * m  # firing strengths and spread regressors
    values = parameters + buffers + n * p * (p + 1)
    labels = sum(base.label_counts)
    # Per step: label degrees (~6 flops each), the tensor product (m), and per subsystem f^ (4m), the row of G^
    # (2nm), the spread regressors (3m) and the update of n + 2 blocks (2m each), plus the n x n solve.
    flops = n * (6 * labels + m + 4 * m + 2 * n * m + 3 * m + 2 * (n + 2) * m) + 2 * n**3 + 10 * n * p
    report.choices.append(Choice("cost", f"{m} rules, {parameters} learned parameters, controller state "
                                 f"{4 * values} bytes in f32 / {8 * values} in f64, about {flops} flops per step",
                                 f"theta_c, theta_a (n m each) and omega (n^2 m) plus the strengths and spread "
                                 f"regressors (2 n m) and P (n p^2); flops counted block by block"))
    report.quantities.update(parameters=parameters, state_bytes_f32=4 * values, state_bytes_f64=8 * values,
                             flops=flops)


def design_for(spec: PlantSpec) -> DesignReport:
    """A complete, feasible design for ``spec``, with the reason for every value.

    Parameters
    ----------
    spec : PlantSpec
        What is known about the plant and what is wanted.

    Returns
    -------
    DesignReport
        ``report.data`` (the design in the file schema), ``report.design`` (the native design),
        ``report.parameters``, ``report.controller()`` and the text.

    Raises
    ------
    DesignError
        If the spec is incomplete or inconsistent (the message names the field and what is allowed).

    Examples
    --------
    >>> import neurofuzzy as nf
    >>> spec = nf.PlantSpec(subsystems=1, order=2, ranges=[[[-1, 1], [-2, 2]]], accuracy=0.01, bandwidth=5.0,
    ...                     gain_eigenvalues=(1.0, 2.0), drift_bound=5.0)
    >>> report = nf.design_for(spec)
    >>> report.data["alpha"]
    [[25.0, 10.0]]
    >>> report.quantities["rules"]
    49
    """
    n, p = int(spec.subsystems), int(spec.order)
    if n < 1 or p < 1:
        raise DesignError(f"`subsystems` and `order` must be >= 1, got {n} and {p}")
    if not 0 < spec.dt < math.inf:
        raise DesignError(f"`dt` must be > 0 and finite, got {spec.dt}")
    if not 1 <= spec.max_rules <= MAX_RULES:
        raise DesignError(f"`max_rules` must be in [1, {MAX_RULES}], got {spec.max_rules}")
    ranges = _ranges(spec)
    report = DesignReport(data={}, parameters={})
    alpha = _alpha(spec, report)
    riccati, rho, btp = _riccati(alpha, report)
    base = _rule_base(spec, ranges, report)
    samples = _samples(ranges)
    known = _gain_knowledge(spec, samples, report)
    bounds = _bounds(spec, samples, known, report)
    supervisor = _supervisor(known, report)
    gains = _gains(spec, alpha, btp, base, samples, known, report.quantities["sup_drift"], ranges, report)
    shape = {"kind": "type_iii", "b": SHAPE_EXPONENT}
    design: dict[str, Any] = {
        "subsystems": n,
        "order": p,
        "shape": shape,
        "alpha": alpha.tolist(),
        "riccati": riccati.tolist(),
        "deadzone": 0.0,
        "projection": "componentwise",
        "symmetric": bool(known["symmetric"]),
        "adapt_spreads": False,
        "gains": gains,
        "bounds": {key: bounds[key] for key in ("centres", "spreads", "credits", "boundary_layer")},
        "supervisor": supervisor,
        "rule_base": [design_file.rule_base_data(base)],
    }
    report.choices.append(Choice("projection", "componentwise", "keeps every parameter in its box (the radial "
                                 "projection of (36)-(37) does not keep a box)"))
    if known["symmetric"]:
        report.choices.append(Choice("symmetric", "true", "G is symmetric: omega_ij = omega_ji kept exactly (39)"))
    probe = design_file.build(design)
    parameters, approximation = _initial(spec, base, samples, bounds, known, probe, report)
    xi = float(spec.disturbance) + approximation
    report.quantities["approximation"] = approximation
    design["deadzone"] = _deadzone(spec, btp, rho, ranges, xi, report)
    _adapted_blocks(spec, design, parameters, report)
    _cost(n, p, base, report)
    report.data = design
    report.parameters = parameters
    report.controller()  # validates the whole design and the parameters once more
    return report


# --- Spec files ------------------------------------------------------------------------------------------------


def _resolve(path: str) -> Any:
    """``"package.module:attribute"``: the attribute, called if it is a function or class (a model factory)."""
    module, _, attribute = path.partition(":")
    if not module or not attribute:
        raise DesignError(f"`nominal_model` must be \"package.module:attribute\", got {path!r}")
    value = getattr(importlib.import_module(module), attribute)
    return value() if callable(value) else value


def load_spec(path: design_file.PathLike) -> PlantSpec:
    """A :class:`PlantSpec` from a TOML file whose keys are the fields of :class:`PlantSpec`.

    ``nominal_model`` is an import path ``"package.module:attribute"`` (called when it is a function or a
    class); ``nominal_gain`` may be a constant matrix. Callables cannot be written in TOML otherwise, so the
    trial runs (``trial_plant``, ``trial_reference``, ``trial_x0``) are for specs made in Python.

    Parameters
    ----------
    path : str or os.PathLike
        The spec file.

    Returns
    -------
    PlantSpec

    Raises
    ------
    DesignError
        If a key is unknown or the file is not TOML.
    """
    with open(path, encoding="utf-8") as file:
        text = file.read()
    try:
        document = design_file._toml_loads(text)
    except ValueError as error:
        raise DesignError(f"{path}: not a valid TOML file: {error}") from error
    known = {f.name for f in fields(PlantSpec)} - {"nominal_drift", "trial_plant", "trial_reference", "trial_x0"}
    unknown = sorted(set(document) - known)
    if unknown:
        raise DesignError(f"`{unknown[0]}`: unknown key in the spec; allowed: {sorted(known)}")
    for key in ("subsystems", "order", "ranges", "accuracy"):
        if key not in document:
            raise DesignError(f"`{key}`: missing in the spec")
    if isinstance(document.get("nominal_model"), str):
        document["nominal_model"] = _resolve(document["nominal_model"])
    for key in ("gain_eigenvalues", "gain_singular_values"):
        if key in document:
            document[key] = tuple(document[key])
    return PlantSpec(**cast(dict[str, Any], document))




def run_command(spec_path: design_file.PathLike, out: Optional[design_file.PathLike] = None) -> int:
    """``python -m neurofuzzy design SPEC.toml [--out DESIGN.toml]``: prints the report, writes the design.

    Parameters
    ----------
    spec_path : str or os.PathLike
        The spec file (see :func:`load_spec`).
    out : str or os.PathLike, optional
        Where to write the design with its initial parameters (a controller file of
        :mod:`neurofuzzy.design_file`, loaded by ``Controller.load``).

    Returns
    -------
    int
        The exit status.
    """
    report = design_for(load_spec(spec_path))
    print(report.text(), end="")
    if out is not None:
        report.save(out)
        print(f"wrote {out}")
    return 0
