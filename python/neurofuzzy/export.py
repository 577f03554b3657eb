"""Learned fuzzy systems as zero-order Sugeno systems, in fuzzylite's FLL and MATLAB's FIS formats.

Every system this package evaluates with fixed consequent locations is a zero-order Takagi-Sugeno system over its
grid rule base: rule ``j`` fires with the product T-norm (A4) of its labels, ``A^j = prod_k mu_k(x_k)``, and
recommends a constant ``z_j`` with a weight ``w_j``:

- :class:`~neurofuzzy.FuzzySystem`'s centre average (10): ``u = sum_j w_j A^j z_j / sum_j w_j A^j`` with
  ``w_j = omega^j`` (stage II credits) and ``z_j = c^j``; exact when no rule skews its consequent
  (``beta^j a_LR^j = 0``), since the LMOM location (16) then does not depend on ``A^j``;
- a controller's ``f_i = theta_c_i . a_i`` (25) and the learned part ``omega_ij . a_i`` of ``G_ij`` (27), (30),
  as weighted sums ``sum_j A^j z_j`` (no normalisation; ``G_ij`` adds ``delta_ij`` to it); exact while the
  spreads are fixed at ``theta_a = 0``, since the spread regressor ``s = A L^-1(A)`` is not a Sugeno term.

The membership functions map to built-in terms of both formats exactly where the shape allows:

================================  =====================================  ==========================
label                             fuzzylite term                         MATLAB FIS
================================  =====================================  ==========================
LR TYPE I, ``b = 1``              ``Triangle(c - a_L, c, c + a_R)``      ``trimf``
LR TYPE II, ``b = 2``             ``Gaussian(c, a/sqrt 2)``, or          ``gaussmf``, or
                                  ``GaussianProduct`` if ``a_L != a_R``  ``gauss2mf``
LR TYPE III, ``a_L = a_R = a``    ``Bell(c, a, b/2)``                    ``gbellmf``
Gaussian ``exp(-((s-c)/w)^2)``    ``Gaussian(c, w/sqrt 2)``              ``gaussmf``
sigmoids                          ``Sigmoid(c, +-k)``                    ``sigmf``
================================  =====================================  ==========================

TYPE I with ``b != 1``, TYPE II with ``b != 2``, TYPE III with unequal spreads and TYPE IV have no built-in term
in either format: exporting them raises :class:`ExportError` naming the label and its shape. Numbers are
written in shortest round-trip form, so an importer that parses them as doubles evaluates the same system.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from neurofuzzy.errors import NeuroFuzzyError

if TYPE_CHECKING:
    from neurofuzzy._core import Controller, FuzzySystem, GridRuleBase, Membership

__all__ = [
    "ExportError",
    "Term",
    "SugenoSystem",
    "label_term",
    "fuzzy_system_sugeno",
    "controller_sugeno",
]


class ExportError(NeuroFuzzyError):
    """A fuzzy system that the target format cannot express exactly (the message names the part)."""


@dataclass(frozen=True)
class Term:
    """One membership function as a built-in term of fuzzylite and MATLAB.

    Attributes
    ----------
    kind : str
        ``"triangle"`` (a, b, c), ``"gaussian"`` (mean, sd), ``"gaussian_product"`` (mean_a, sd_a, mean_b,
        sd_b), ``"bell"`` (centre, width, slope) or ``"sigmoid"`` (inflection, slope), with fuzzylite's
        definitions of the parameters.
    parameters : tuple of float
        The parameters in fuzzylite's order.
    """

    kind: str
    parameters: tuple[float, ...]

    @property
    def centre(self) -> float:
        """Where the term is centred (a triangle's apex, a sigmoid's inflection), for ordering labels."""
        return self.parameters[1] if self.kind == "triangle" else self.parameters[0]

    def degree(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """The membership degree at ``x``, by fuzzylite's definition of the term.

        Parameters
        ----------
        x : numpy.ndarray
            Input values.

        Returns
        -------
        numpy.ndarray
            The degrees, the shape of ``x``.
        """
        p = self.parameters
        if self.kind == "triangle":
            a, b, c = p
            rising = np.where(x < b, (x - a) / (b - a), 1.0)
            falling = np.where(x > b, (c - x) / (c - b), 1.0)
            return np.where((x < a) | (x > c), 0.0, np.minimum(rising, falling))
        if self.kind == "gaussian":
            mean, sd = p
            return np.exp(-((x - mean) ** 2) / (2.0 * sd * sd))
        if self.kind == "gaussian_product":
            mean_a, sd_a, mean_b, sd_b = p
            left = np.where(x < mean_a, np.exp(-((x - mean_a) ** 2) / (2.0 * sd_a * sd_a)), 1.0)
            right = np.where(x > mean_b, np.exp(-((x - mean_b) ** 2) / (2.0 * sd_b * sd_b)), 1.0)
            return left * right
        if self.kind == "bell":
            centre, width, slope = p
            return 1.0 / (1.0 + np.abs((x - centre) / width) ** (2.0 * slope))
        inflection, slope = p
        return 1.0 / (1.0 + np.exp(-slope * (x - inflection)))

    def fll(self, name: str) -> str:
        """The term as an FLL ``term:`` line.

        Parameters
        ----------
        name : str
            The term's name.

        Returns
        -------
        str
            E.g. ``"term: NB Bell -0.5 0.26 1.0"``.
        """
        fll_kind = {
            "triangle": "Triangle",
            "gaussian": "Gaussian",
            "gaussian_product": "GaussianProduct",
            "bell": "Bell",
            "sigmoid": "Sigmoid",
        }[self.kind]
        return f"term: {name} {fll_kind} {' '.join(_number(v) for v in self.parameters)}"

    def fis(self, name: str) -> str:
        """The term as a FIS membership function, ``'name':'type',[params]`` in MATLAB's parameter order.

        Parameters
        ----------
        name : str
            The term's name.

        Returns
        -------
        str
            E.g. ``"'NB':'gbellmf',[0.26 1.0 -0.5]"``.
        """
        kind, order = {
            "triangle": ("trimf", (0, 1, 2)),
            "gaussian": ("gaussmf", (1, 0)),
            "gaussian_product": ("gauss2mf", (1, 0, 3, 2)),
            "bell": ("gbellmf", (1, 2, 0)),
            "sigmoid": ("sigmf", (1, 0)),
        }[self.kind]
        params = [self.parameters[k] for k in order]
        return f"'{name}':'{kind}',[{' '.join(_number(v) for v in params)}]"


def _number(value: float) -> str:
    """Shortest round-trip decimal form of a finite float."""
    if not math.isfinite(value):
        raise ExportError(f"cannot export the non-finite value {value!r}")
    return repr(float(value))


def label_term(label: Membership, name: str = "label") -> Term:
    """The built-in term equal to a membership function, or :class:`ExportError` naming why there is none.

    Parameters
    ----------
    label : Membership or LrSet
        The membership function.
    name : str
        The label's name, for the error message.

    Returns
    -------
    Term
        The equivalent term (see the module's table).

    Raises
    ------
    ExportError
        For TYPE I with ``b != 1``, TYPE II with ``b != 2``, TYPE III with ``a_L != a_R`` and TYPE IV.

    Examples
    --------
    >>> import neurofuzzy as nf
    >>> label_term(nf.Membership.lr(0.5, 0.2, 0.2, nf.Shape.type_iii(2.0)))
    Term(kind='bell', parameters=(0.5, 0.2, 1.0))
    """
    reduced: Any = label.__reduce__()
    constructor, args = reduced
    kind = getattr(constructor, "__name__", "")
    if kind == "from_lr_set" or kind == "LrSet":
        lr: Any = args[0] if kind == "from_lr_set" else label
        centre, left, right, shape = float(lr.centre), float(lr.left), float(lr.right), lr.shape
        shape_kind, shape_args = shape.__reduce__()
        shape_name = getattr(shape_kind, "__name__", "")
        if shape_name == "type_i" and shape_args[0] == 1.0:
            return Term("triangle", (centre - left, centre, centre + right))
        if shape_name == "type_ii" and shape_args[0] == 2.0:
            if left == right:
                return Term("gaussian", (centre, left / math.sqrt(2.0)))
            return Term("gaussian_product", (centre, left / math.sqrt(2.0), centre, right / math.sqrt(2.0)))
        if shape_name == "type_iii" and left == right:
            return Term("bell", (centre, left, shape_args[0] / 2.0))
        raise ExportError(
            f"label {name!r} ({shape!r} with a_L = {left!r}, a_R = {right!r}) has no built-in term in fuzzylite "
            "or MATLAB: exact terms exist for TYPE I with b = 1 (triangle), TYPE II with b = 2 (Gaussian) and "
            "TYPE III with a_L = a_R (generalised bell)"
        )
    if kind == "gaussian":
        centre, width = args
        return Term("gaussian", (centre, width / math.sqrt(2.0)))
    if kind == "sigmoid_rising":
        centre, slope = args
        return Term("sigmoid", (centre, slope))
    if kind == "sigmoid_falling":
        centre, slope = args
        return Term("sigmoid", (centre, -slope))
    raise ExportError(f"label {name!r}: unknown membership function {label!r}")


def label_names(count: int) -> list[str]:
    """Linguistic names for ``count`` labels ordered from negative to positive.

    Parameters
    ----------
    count : int
        The number of labels of an input.

    Returns
    -------
    list of str
        ``NB NS ZE PS PB`` style names for 2 to 7 labels, ``L0, L1, ...`` beyond.

    Examples
    --------
    >>> label_names(5)
    ['NB', 'NS', 'ZE', 'PS', 'PB']
    >>> label_names(4)
    ['NB', 'NS', 'PS', 'PB']
    """
    names = {
        1: ["ZE"],
        2: ["N", "P"],
        3: ["N", "ZE", "P"],
        4: ["NB", "NS", "PS", "PB"],
        5: ["NB", "NS", "ZE", "PS", "PB"],
        6: ["NB", "NM", "NS", "PS", "PM", "PB"],
        7: ["NB", "NM", "NS", "ZE", "PS", "PM", "PB"],
    }
    return names.get(count, [f"L{k}" for k in range(count)])


@dataclass(frozen=True)
class Input:
    """An input variable of a Sugeno system.

    Attributes
    ----------
    name : str
        The variable's name.
    terms : tuple of (str, Term)
        Its labels, named.
    range : tuple of float
        The range written into the file (informative: values outside it are not clamped).
    """

    name: str
    terms: tuple[tuple[str, Term], ...]
    range: tuple[float, float]


@dataclass(frozen=True)
class SugenoSystem:
    """A zero-order Takagi-Sugeno system over a grid rule base, ready to be written as FLL or FIS.

    Attributes
    ----------
    name : str
        The engine's name.
    inputs : tuple of Input
        The antecedent variables, in the rule base's input order.
    output : str
        The output variable's name.
    rules : tuple of (tuple of int, float, float)
        For every rule: its label index on each input, its constant ``z_j`` and its weight ``w_j``.
    normalised : bool
        ``True`` for the weighted average ``sum w A z / sum w A`` (fuzzylite ``WeightedAverage``, FIS
        ``wtaver``), ``False`` for the weighted sum ``sum w A z`` (``WeightedSum``, ``wtsum``).
    description : str
        What the output means (written as a comment).
    """

    name: str
    inputs: tuple[Input, ...]
    output: str
    rules: tuple[tuple[tuple[int, ...], float, float], ...]
    normalised: bool
    description: str = ""

    def evaluate(self, values: ArrayLike) -> NDArray[np.float64]:
        """The system's output at each row of ``values``, computed with numpy from the terms' definitions.

        Parameters
        ----------
        values : array_like
            Shape ``(k, len(inputs))``: one input vector per row.

        Returns
        -------
        numpy.ndarray
            Shape ``(k,)``.
        """
        x = np.atleast_2d(np.asarray(values, dtype=np.float64))
        degrees = [
            np.stack([term.degree(x[:, k]) for _, term in variable.terms], axis=1)
            for k, variable in enumerate(self.inputs)
        ]
        numerator = np.zeros(x.shape[0])
        denominator = np.zeros(x.shape[0])
        for labels, constant, weight in self.rules:
            strength = np.ones(x.shape[0])
            for k, label in enumerate(labels):
                strength = strength * degrees[k][:, label]
            numerator += weight * strength * constant
            denominator += weight * strength
        return numerator / denominator if self.normalised else numerator

    def to_fll(self) -> str:
        """The system in fuzzylite's FuzzyLite Language.

        Returns
        -------
        str
            An FLL engine with one rule block (``AlgebraicProduct`` conjunction, weighted rules).
        """
        lines = [f"# {line}" for line in self.description.splitlines()]
        lines.append(f"Engine: {self.name}")
        for variable in self.inputs:
            lines += [
                f"InputVariable: {variable.name}",
                "  enabled: true",
                f"  range: {_number(variable.range[0])} {_number(variable.range[1])}",
                "  lock-range: false",
            ]
            lines += [f"  {term.fll(name)}" for name, term in variable.terms]
        low, high = self._output_range()
        lines += [
            f"OutputVariable: {self.output}",
            "  enabled: true",
            f"  range: {_number(low)} {_number(high)}",
            "  lock-range: false",
            "  aggregation: none",
            f"  defuzzifier: {'WeightedAverage' if self.normalised else 'WeightedSum'} TakagiSugeno",
            "  default: nan",
            "  lock-previous: false",
        ]
        lines += [f"  term: z{j} Constant {_number(z)}" for j, (_, z, _) in enumerate(self.rules)]
        lines += [
            "RuleBlock: rules",
            "  enabled: true",
            "  conjunction: AlgebraicProduct",
            "  disjunction: none",
            "  implication: none",
            "  activation: General",
        ]
        for j, (labels, _, weight) in enumerate(self.rules):
            antecedent = " and ".join(
                f"{variable.name} is {variable.terms[label][0]}" for variable, label in zip(self.inputs, labels)
            )
            suffix = "" if weight == 1.0 else f" with {_number(weight)}"
            lines.append(f"  rule: if {antecedent} then {self.output} is z{j}{suffix}")
        return "\n".join(lines) + "\n"

    def to_fis(self) -> str:
        """The system in MATLAB's FIS text format (``readfis``), type ``sugeno``.

        Returns
        -------
        str
            A FIS file with ``prod`` as AND method and ``wtaver`` or ``wtsum`` defuzzification.
        """
        lines = [f"% {line}" for line in self.description.splitlines()]
        lines += [
            "[System]",
            f"Name='{self.name}'",
            "Type='sugeno'",
            "Version=2.0",
            f"NumInputs={len(self.inputs)}",
            "NumOutputs=1",
            f"NumRules={len(self.rules)}",
            "AndMethod='prod'",
            "OrMethod='probor'",
            "ImpMethod='prod'",
            "AggMethod='sum'",
            f"DefuzzMethod='{'wtaver' if self.normalised else 'wtsum'}'",
            "",
        ]
        for k, variable in enumerate(self.inputs, start=1):
            lines += [
                f"[Input{k}]",
                f"Name='{variable.name}'",
                f"Range=[{_number(variable.range[0])} {_number(variable.range[1])}]",
                f"NumMFs={len(variable.terms)}",
            ]
            lines += [f"MF{t}={term.fis(name)}" for t, (name, term) in enumerate(variable.terms, start=1)]
            lines.append("")
        low, high = self._output_range()
        lines += [
            "[Output1]",
            f"Name='{self.output}'",
            f"Range=[{_number(low)} {_number(high)}]",
            f"NumMFs={len(self.rules)}",
        ]
        lines += [f"MF{j}='z{j - 1}':'constant',[{_number(z)}]" for j, (_, z, _) in enumerate(self.rules, start=1)]
        lines += ["", "[Rules]"]
        for j, (labels, _, weight) in enumerate(self.rules, start=1):
            antecedent = " ".join(str(label + 1) for label in labels)
            lines.append(f"{antecedent}, {j} ({_number(weight)}) : 1")
        return "\n".join(lines) + "\n"

    def _output_range(self) -> tuple[float, float]:
        constants = [z for _, z, _ in self.rules]
        low, high = min(constants), max(constants)
        return (low, high) if low < high else (low - 1.0, high + 1.0)


def _inputs(base: GridRuleBase, names: Sequence[str] | None, ranges: Mapping[int, tuple[float, float]]) -> tuple[Input, ...]:
    indices = base.input_indices
    if names is not None and len(names) != len(indices):
        raise ExportError(f"`names` has {len(names)} entries; the rule base has {len(indices)} inputs")
    variables = []
    for k, index in enumerate(indices):
        labels = base.labels(k)
        terms = [label_term(label, f"input {k}, label {t}") for t, label in enumerate(labels)]
        label_order = sorted(range(len(labels)), key=lambda t: terms[t].centre)
        linguistic = label_names(len(labels))
        named = [""] * len(labels)
        for rank, t in enumerate(label_order):
            named[t] = linguistic[rank]
        centres = [term.centre for term in terms]
        low, high = ranges.get(index, (min(centres), max(centres)))
        if not low < high:
            low, high = low - 1.0, high + 1.0
        name = names[k] if names is not None else f"x{index}"
        variables.append(Input(name, tuple(zip(named, terms)), (low, high)))
    return tuple(variables)


def fuzzy_system_sugeno(
    system: FuzzySystem, *, name: str = "fuzzy_system", names: Sequence[str] | None = None
) -> SugenoSystem:
    """A :class:`~neurofuzzy.FuzzySystem`'s centre-average output (10) as a Sugeno system.

    Parameters
    ----------
    system : FuzzySystem
        The fuzzy system with rule credit assignment.
    name : str
        The engine's name.
    names : sequence of str, optional
        Names of the rule base's inputs (default ``x<state index>``).

    Returns
    -------
    SugenoSystem
        Weighted average with ``z_j = c^j`` and ``w_j = omega^j``.

    Raises
    ------
    ExportError
        If a rule skews its consequent (``beta^j (a_L^j - a_R^j) != 0``: its LMOM location (16) depends on its
        firing strength), or a label has no built-in term.
    """
    skew = system.stage_one_credits * (system.left_spreads - system.right_spreads) / 2.0
    skewed = np.flatnonzero(skew != 0.0)
    if skewed.size:
        raise ExportError(
            f"rule {int(skewed[0])} skews its consequent (beta (a_L - a_R)/2 = {float(skew[skewed[0]])!r}): its LMOM "
            "location (16) depends on its firing strength, which a zero-order Sugeno system cannot express"
        )
    base = system.rule_base
    rules = tuple(
        (tuple(base.rule_labels(j)), float(c), float(w))
        for j, (c, w) in enumerate(zip(system.centres, system.stage_two_credits))
    )
    return SugenoSystem(
        name,
        _inputs(base, names, {}),
        "u",
        rules,
        normalised=True,
        description="Centre-average defuzzification (10) of an FS-RCA fuzzy system; rule weights are the stage II credits.",
    )


def _rule_base(controller: Controller, i: int) -> GridRuleBase:
    bases = controller.design.rule_bases
    return bases[0] if len(bases) == 1 else bases[i]


def controller_sugeno(
    controller: Controller, i: int, *, names: Sequence[str] | None = None
) -> dict[str, SugenoSystem]:
    """The learned fuzzy systems of subsystem ``i``: ``f_i`` and the learned part of each ``G_ij``.

    Parameters
    ----------
    controller : Controller
        The controller, with its current parameters.
    i : int
        The subsystem, ``0 <= i < subsystems``.
    names : sequence of str, optional
        Names of the rule base's inputs (default ``x<state index>``).

    Returns
    -------
    dict of str to SugenoSystem
        ``"f_hat"``: ``theta_c_i . a_i`` (25); ``"g_hat_<i><j>"``: ``omega_ij . a_i`` (27), (30), to which
        ``G_ij`` adds ``delta_ij``. All weighted sums with unit weights.

    Raises
    ------
    ExportError
        If ``i`` is out of range, ``theta_a_i`` is not zero (the spread term of (25) is not a Sugeno term) or a
        label has no built-in term.
    """
    subsystems = controller.design.subsystems
    if not 0 <= i < subsystems:
        raise ExportError(f"`i` = {i} must be a subsystem index in [0, {subsystems})")
    parameters = controller.parameters
    theta_a = np.asarray(parameters.theta_a)[i]
    if np.any(theta_a != 0.0):
        raise ExportError(
            f"subsystem {i} has adapted spreads (theta_a != 0): f_{i} includes theta_a . s with s = A L^-1(A), "
            "which is not a zero-order Sugeno term; freeze the spreads (adapt_spreads=False) to export it"
        )
    base = _rule_base(controller, i)
    inputs = _inputs(base, names, {})
    labels = [tuple(base.rule_labels(j)) for j in range(base.rules)]

    def system(name: str, constants: NDArray[np.float64], description: str) -> SugenoSystem:
        return SugenoSystem(
            name,
            inputs,
            name,
            tuple((lab, float(z), 1.0) for lab, z in zip(labels, constants)),
            normalised=False,
            description=description,
        )

    out = {"f_hat": system(f"f_hat_{i}", np.asarray(parameters.theta_c)[i], f"f_{i}(x) = theta_c_{i} . a_{i}(x), (25).")}
    omega = np.asarray(parameters.omega)
    for j in range(subsystems):
        out[f"g_hat_{i}{j}"] = system(
            f"g_hat_{i}{j}",
            omega[i, j],
            f"G_{i}{j}(x) - delta_{i}{j} = omega_{i}{j} . a_{i}(x), (27), (30).",
        )
    return out
