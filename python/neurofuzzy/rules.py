"""The learned rules of a controller, readable: one record per rule with its labels, consequent and credits.

For subsystem ``i`` rule ``j`` reads

.. code-block:: text

    IF x_k1 is NB AND x_k2 is ZE ... THEN  u_i ~ c~_i^j  with  theta_c_i^j, theta_a_i^j, omega_i1^j .. omega_in^j

where the labels are the rule's antecedents on the rule base's inputs (named from the most negative to the most
positive centre: ``NB NS ZE PS PB`` and the like, ``L0 L1 ...`` beyond seven), ``c~`` is the LMOM location (23)
of the last step, and the firing strength ``A^j`` is the rule's at the last step (or evaluation).
"""

from __future__ import annotations

import csv
import importlib
import io
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Union

import numpy as np

from neurofuzzy.export import label_names

if TYPE_CHECKING:
    from neurofuzzy._core import Controller, GridRuleBase

__all__ = ["RuleTable", "rule_table"]

Value = Union[int, float, str]


def _centre(label: Any) -> float:
    constructor, args = label.__reduce__()
    if getattr(constructor, "__name__", "") == "from_lr_set":
        return float(args[0].centre)
    if hasattr(label, "centre"):
        return float(label.centre)
    return float(args[0])


def antecedent_names(base: GridRuleBase) -> list[list[str]]:
    """The linguistic name of every label of every input of a rule base.

    Parameters
    ----------
    base : GridRuleBase
        The rule base.

    Returns
    -------
    list of list of str
        ``names[k][l]`` names label ``l`` of input ``k``, by the rank of its centre.
    """
    names = []
    for k in range(base.inputs):
        centres = [_centre(label) for label in base.labels(k)]
        ranked = sorted(range(len(centres)), key=lambda t: centres[t])
        linguistic = label_names(len(centres))
        named = [""] * len(centres)
        for rank, t in enumerate(ranked):
            named[t] = linguistic[rank]
        names.append(named)
    return names


@dataclass(frozen=True)
class RuleTable:
    """The rules of one subsystem as records.

    Attributes
    ----------
    subsystem : int
        The subsystem ``i``.
    columns : tuple of str
        The record keys, in order.
    records : tuple of dict
        One per rule, in rule order.
    """

    subsystem: int
    columns: tuple[str, ...]
    records: tuple[dict[str, Value], ...]

    def __len__(self) -> int:
        return len(self.records)

    def __iter__(self) -> Iterator[dict[str, Value]]:
        return iter(self.records)

    def __getitem__(self, rule: int) -> dict[str, Value]:
        return self.records[rule]

    def to_pandas(self) -> Any:
        """The table as a ``pandas.DataFrame`` indexed by rule.

        Returns
        -------
        pandas.DataFrame
            One row per rule.

        Raises
        ------
        ImportError
            If pandas is not installed.
        """
        try:
            pd = importlib.import_module("pandas")
        except ImportError as error:  # pragma: no cover - depends on the environment
            raise ImportError("RuleTable.to_pandas needs pandas: pip install pandas") from error
        return pd.DataFrame.from_records(list(self.records), columns=list(self.columns)).set_index("rule")

    def to_csv(self) -> str:
        """The table as CSV text with a header row (floats in shortest round-trip form).

        Returns
        -------
        str
            The CSV text.
        """
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(self.columns)
        for record in self.records:
            writer.writerow([repr(v) if isinstance(v, float) else v for v in (record[c] for c in self.columns)])
        return out.getvalue()

    def to_markdown(self, digits: int = 4) -> str:
        """The table as a Markdown table.

        Parameters
        ----------
        digits : int
            Significant digits of the numbers.

        Returns
        -------
        str
            The Markdown text.
        """

        def cell(value: Value) -> str:
            return f"{value:.{digits}g}" if isinstance(value, float) else str(value)

        lines = ["| " + " | ".join(self.columns) + " |", "|" + "---|" * len(self.columns)]
        lines += ["| " + " | ".join(cell(r[c]) for c in self.columns) + " |" for r in self.records]
        return "\n".join(lines) + "\n"


def _rule_base(controller: Controller, i: int) -> GridRuleBase:
    bases = controller.design.rule_bases
    return bases[0] if len(bases) == 1 else bases[i]


def rule_table(controller: Controller, i: int) -> RuleTable:
    """Every rule of subsystem ``i`` with its antecedent labels, consequent location, credits and strength.

    Parameters
    ----------
    controller : Controller
        The controller.
    i : int
        The subsystem, ``0 <= i < subsystems``.

    Returns
    -------
    RuleTable
        Columns ``rule``, one per rule-base input (``x<state index>``, the label's name), ``location`` (the LMOM
        location (23) of the last step), ``theta_c``, ``theta_a``, ``omega_i<j>`` for each ``j`` and
        ``strength`` (``A^j`` at the last step).

    Raises
    ------
    IndexError
        If ``i`` is not a subsystem index.

    Examples
    --------
    >>> import numpy as np, neurofuzzy as nf
    >>> c = nf.paper.pendulum_controller(0)
    >>> table = rule_table(c, 0)
    >>> len(table), table.columns[:3]
    (25, ('rule', 'x0', 'x1'))
    >>> table[12]["x0"], table[12]["x1"]
    ('ZE', 'ZE')
    """
    subsystems = int(controller.design.subsystems)
    if not 0 <= i < subsystems:
        raise IndexError(f"`i` = {i} must be a subsystem index in [0, {subsystems})")
    base = _rule_base(controller, i)
    names = antecedent_names(base)
    inputs = [f"x{index}" for index in base.input_indices]
    theta = controller.parameters
    theta_c = np.asarray(theta.theta_c)[i]
    theta_a = np.asarray(theta.theta_a)[i]
    omega = np.asarray(theta.omega)[i]
    locations = np.asarray(controller.implication_locations(i))
    strengths = np.asarray(controller.strengths(i))
    credits = [f"omega_{i}{j}" for j in range(subsystems)]
    columns = ("rule", *inputs, "location", "theta_c", "theta_a", *credits, "strength")
    records = []
    for j in range(base.rules):
        labels = base.rule_labels(j)
        record: dict[str, Value] = {"rule": j}
        record.update({name: names[k][label] for k, (name, label) in enumerate(zip(inputs, labels))})
        record.update(
            location=float(locations[j]), theta_c=float(theta_c[j]), theta_a=float(theta_a[j]),
        )
        record.update({name: float(omega[jj][j]) for jj, name in enumerate(credits)})
        record["strength"] = float(strengths[j])
        records.append(record)
    return RuleTable(i, columns, tuple(records))
