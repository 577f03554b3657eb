"""Design files: a design, and a controller's learned parameters, as human-readable TOML.

A design file holds everything a :class:`Design` holds (:meth:`Design.to_dict`), with the solved Riccati matrices
``P_i`` written out so that no solver runs on load; a controller file adds the learned parameters and the running
state.
Floats are written in shortest round-trip form (``repr``), so a file read back rebuilds the design and the
parameters bit for bit, and a controller trained in simulation resumes exactly where it stopped.

.. code-block:: toml

    format = "neurofuzzy-design"
    version = 1
    subsystems = 1
    order = 2
    shape = { kind = "type_iii", b = 2.0 }
    alpha = [[10.0, 100.0]]                  # row i = alpha_i, alpha[i][0] on the position error
    riccati = [[[56.78, 0.5635], [0.5635, 0.0557]]]
    deadzone = 0.005
    projection = "componentwise"             # or "radial"
    symmetric = false
    adapt_spreads = true

    [gains]
    centres = [50.0]
    spreads = [100.0]
    credits = [[1.0]]

    [bounds]
    centres = 15.0
    spreads = 6.0
    credits = 2.0
    boundary_layer = 0.05

    [supervisor]
    kind = "spd"                             # or "general" with delta_diagonal, delta_singular
    delta = 0.1

    [[rule_base]]                            # one entry shared by every subsystem, or one per subsystem
    inputs = [0, 1]
    labels = [
      [ {kind = "lr", centre = -0.52, left = 0.26, right = 0.26, shape = {kind = "type_iii", b = 2.0}}, ... ],
      ...
    ]

    [parameters]                             # controller files only
    theta_c = [[...]]                        # (n, m)
    theta_a = [[...]]                        # (n, m)
    omega = [[[...]]]                        # (n, n, m), omega[i][j] = omega_ij

    [state]                                  # controller files only
    frozen = false
    counters = { steps = 0, adaptations = 0, deadzone = 0, supervisor_interventions = 0, projections = 0, ... }
    # ... = saturated = 0, missing = 0 (each may be absent, read as 0)

Label kinds: ``lr`` (``centre``, ``left``, ``right``, ``shape``), ``gaussian`` (``centre``, ``width``),
``sigmoid_falling`` and ``sigmoid_rising`` (``centre``, ``slope``). Shape kinds: ``type_i``, ``type_ii``,
``type_iii`` (each with ``b``) and ``type_iv`` (``a3``, ``a2``, ``a1``).

Reading checks the keys and the shapes of the arrays (an unknown key, a missing key or a value of the wrong type
is a :class:`~neurofuzzy.errors.DesignError` naming the key), then builds the design by :meth:`Design.from_dict`, the
native constructor, so every value is validated exactly as when a design is built in code.
"""

from __future__ import annotations

import importlib
import json
import math
import os
from collections.abc import Mapping, Sequence
from typing import Any, Callable, Optional, Union, cast

import numpy as np
from numpy.typing import NDArray

from neurofuzzy._core import Controller, Design, GridRuleBase, LrSet, Membership, Parameters, Shape
from neurofuzzy.errors import DesignError

__all__ = [
    "FORMAT",
    "VERSION",
    "COUNTERS",
    "rule_base_data",
    "design_data",
    "parameters_data",
    "design_from_data",
    "controller_data",
    "build",
    "dumps",
    "loads",
    "save_design",
    "load_design",
    "save_controller",
    "load_controller",
]

#: The value of the ``format`` key.
FORMAT = "neurofuzzy-design"
#: The version this module writes and reads.
VERSION = 1
#: The controller's running totals, as :meth:`Controller.counters` names them.
COUNTERS = ("steps", "adaptations", "deadzone", "supervisor_interventions", "projections", "saturated", "missing")

#: The counters a file written before they were counted lacks (read as 0).
_NEWER_COUNTERS = ("saturated", "missing")

PathLike = Union[str, "os.PathLike[str]"]
Data = dict[str, Any]
#: Keys of a controller file that are not the design's.
_NOT_DESIGN = ("format", "version", "parameters", "state")

# --- From the native objects to plain data ---------------------------------------------------------------------


def _shape_data(shape: Shape) -> Data:
    """A :class:`Shape` as ``{kind, b}`` (``{kind, a3, a2, a1}`` for TYPE IV)."""
    constructor, args = cast(tuple[Any, tuple[Any, ...]], shape.__reduce__())
    kind = str(getattr(constructor, "__name__"))
    if kind == "type_iv":
        return {"kind": kind, "a3": float(args[0]), "a2": float(args[1]), "a1": float(args[2])}
    return {"kind": kind, "b": float(args[0])}


def _label_data(label: Membership) -> Data:
    """A :class:`Membership` as a table of its kind and parameters."""
    constructor, args = cast(tuple[Any, tuple[Any, ...]], label.__reduce__())
    kind = str(getattr(constructor, "__name__"))
    if kind == "from_lr_set":
        lr = cast(LrSet, args[0])
        return {"kind": "lr", "centre": lr.centre, "left": lr.left, "right": lr.right, "shape": _shape_data(lr.shape)}
    if kind == "gaussian":
        return {"kind": kind, "centre": float(args[0]), "width": float(args[1])}
    return {"kind": kind, "centre": float(args[0]), "slope": float(args[1])}


def rule_base_data(base: GridRuleBase) -> Data:
    """A :class:`GridRuleBase` as the ``[[rule_base]]`` table: ``inputs`` and the ``labels`` of each input.

    Parameters
    ----------
    base : GridRuleBase
        The rule base.
    """
    return {
        "inputs": list(base.input_indices),
        "labels": [[_label_data(label) for label in base.labels(k)] for k in range(base.inputs)],
    }


def _list(value: Any) -> Any:
    """A NumPy array (or number) as nested lists of Python floats."""
    return np.asarray(value, dtype=np.float64).tolist()


def design_data(design: Union[Design, Controller]) -> Data:
    """A design (or a controller's design) as plain data in the file's schema (without ``format``, ``version``).

    Parameters
    ----------
    design : Design or Controller
        The design, or the controller whose design to describe.

    Returns
    -------
    dict
        Lists, floats, ints, bools and strings only: :meth:`Design.to_dict`.
    """
    native = design if isinstance(design, Design) else design.design
    return native.to_dict()


def controller_data(controller: Controller) -> Data:
    """The design, the learned parameters and the running state of ``controller`` as plain data.

    Parameters
    ----------
    controller : Controller
        The controller to describe.

    Returns
    -------
    dict
        :func:`design_data` with ``parameters`` (``theta_c``, ``theta_a``, ``omega``) and ``state``
        (``frozen``, ``counters``).
    """
    data = design_data(controller)
    data["parameters"] = {key: _list(value) for key, value in parameters_data(controller).items()}
    counters = dict(controller.counters())
    if not any(counters[name] for name in _NEWER_COUNTERS):
        # As the Rust writer: the counters of the step options only when they counted something, so that files of
        # controllers that never used them stay as they were.
        counters = {name: value for name, value in counters.items() if name not in _NEWER_COUNTERS}
    data["state"] = {"frozen": controller.frozen, "counters": counters}
    return data


# --- From plain data to the native objects ---------------------------------------------------------------------


def parameters_data(controller: Controller) -> dict[str, NDArray[np.float64]]:
    """The learned parameters of ``controller``: ``theta_c``, ``theta_a`` and ``omega`` as arrays.

    Parameters
    ----------
    controller : Controller
        The controller.
    """
    learned = controller.parameters
    return {"theta_c": learned.theta_c, "theta_a": learned.theta_a, "omega": learned.omega}


def design_from_data(data: Mapping[str, Any]) -> Design:
    """The :class:`Design` of ``data`` (the file's schema; ``format``, ``version``, ``parameters`` and ``state``
    are ignored), built and so validated by the native constructor.

    Parameters
    ----------
    data : mapping
        A design in the file's schema, as :func:`design_data` returns it or :func:`loads` reads it.
    """
    return Design.from_dict({key: value for key, value in data.items() if key not in _NOT_DESIGN})


def build(data: Mapping[str, Any], parameters: Optional[Mapping[str, Any]] = None) -> Controller:
    """The controller of the design ``data``, built (and so validated) by the native constructors.

    Parameters
    ----------
    data : mapping
        A design in the file's schema, as :func:`design_data` returns it (already checked by :func:`loads`, or
        made in code).
    parameters : mapping, optional
        ``theta_c``, ``theta_a`` and ``omega``; default :meth:`Parameters.initial`.

    Returns
    -------
    Controller
    """
    design = design_from_data(data)
    if parameters is None:
        return Controller(design)
    arrays = [np.array(parameters[key], dtype=np.float64) for key in ("theta_c", "theta_a", "omega")]
    return Controller(design, Parameters(*arrays))


# --- The schema ------------------------------------------------------------------------------------------------

_Check = Callable[[Any, str], Any]


def _fail(key: str, message: str) -> DesignError:
    return DesignError(f"`{key}`: {message}")


def _real(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _fail(key, f"must be a number, got {type(value).__name__} {value!r}")
    if not math.isfinite(value):
        raise _fail(key, f"must be finite, got {value!r}")
    return float(value)


def _integer(value: Any, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise _fail(key, f"must be an integer, got {type(value).__name__} {value!r}")
    return value


def _boolean(value: Any, key: str) -> bool:
    if not isinstance(value, bool):
        raise _fail(key, f"must be true or false, got {type(value).__name__} {value!r}")
    return value


def _choice(*allowed: str) -> _Check:
    def check(value: Any, key: str) -> str:
        if value not in allowed:
            raise _fail(key, f"must be one of {list(allowed)}, got {value!r}")
        return str(value)

    return check


def _array(shape: Sequence[Optional[int]], item: _Check = _real) -> _Check:
    """A nested list of ``shape`` (``None``: any length, at least 1)."""

    def check(value: Any, key: str, depth: int = 0) -> Any:
        if depth == len(shape):
            return item(value, key)
        want = shape[depth]
        if not isinstance(value, list):
            raise _fail(key, f"must be a list (array shape {_shape_text(shape)}), got {type(value).__name__}")
        if (want is not None and len(value) != want) or (want is None and not value):
            raise _fail(key, f"must have {want if want is not None else 'at least 1'} entries, got {len(value)}")
        return [check(entry, f"{key}[{k}]", depth + 1) for k, entry in enumerate(value)]

    return check


def _shape_text(shape: Sequence[Optional[int]]) -> str:
    return "(" + ", ".join("k" if s is None else str(s) for s in shape) + ")"


def _table(fields: Mapping[str, _Check], optional: Sequence[str] = ()) -> _Check:
    """A table with exactly ``fields`` (those in ``optional`` may be absent)."""

    def check(value: Any, key: str) -> Data:
        if not isinstance(value, dict):
            raise _fail(key, f"must be a table, got {type(value).__name__}")
        unknown = sorted(set(value) - set(fields))
        if unknown:
            raise _fail(f"{key}.{unknown[0]}" if key else unknown[0], f"unknown key; allowed: {sorted(fields)}")
        out: Data = {}
        for name, field in fields.items():
            path = f"{key}.{name}" if key else name
            if name not in value:
                if name in optional:
                    continue
                raise _fail(path, "missing")
            out[name] = field(value[name], path)
        return out

    return check


def _tagged(variants: Mapping[str, Mapping[str, _Check]]) -> _Check:
    """A table whose ``kind`` selects its other fields."""

    def check(value: Any, key: str) -> Data:
        if not isinstance(value, dict):
            raise _fail(key, f"must be a table, got {type(value).__name__}")
        kind = _choice(*variants)(value.get("kind"), f"{key}.kind")
        table: Data = _table({"kind": _choice(kind), **variants[kind]})(value, key)
        return table

    return check


_SHAPE = _tagged(
    {
        "type_i": {"b": _real},
        "type_ii": {"b": _real},
        "type_iii": {"b": _real},
        "type_iv": {"a3": _real, "a2": _real, "a1": _real},
    }
)
_LABEL = _tagged(
    {
        "lr": {"centre": _real, "left": _real, "right": _real, "shape": _SHAPE},
        "gaussian": {"centre": _real, "width": _real},
        "sigmoid_falling": {"centre": _real, "slope": _real},
        "sigmoid_rising": {"centre": _real, "slope": _real},
    }
)


def _rule_base_list(value: Any, key: str) -> list[Data]:
    entries = _array([None], _table({"inputs": _array([None], _integer), "labels": _array([None, None], _LABEL)}))
    return cast(list[Data], entries(value, key))


def _check(document: Any, controller: bool) -> Data:
    """``document`` checked against the schema: keys, types and array shapes."""
    head = _table(
        {"format": _choice(FORMAT), "version": _integer, "subsystems": _integer, "order": _integer},
    )
    if not isinstance(document, dict):
        raise _fail("", "a design file is a TOML table")
    first = {key: document[key] for key in ("format", "version", "subsystems", "order") if key in document}
    head(first, "")
    for key in ("format", "version", "subsystems", "order"):
        if key not in document:
            raise _fail(key, "missing")
    if document["version"] != VERSION:
        raise _fail("version", f"this reader knows version {VERSION}, got {document['version']}")
    n, p = document["subsystems"], document["order"]
    for key, value in (("subsystems", n), ("order", p)):
        if value < 1:
            raise _fail(key, f"must be >= 1, got {value}")
    fields: dict[str, _Check] = {
        "format": _choice(FORMAT),
        "version": _integer,
        "subsystems": _integer,
        "order": _integer,
        "shape": _SHAPE,
        "alpha": _array([n, p]),
        "riccati": _array([n, p, p]),
        "deadzone": _real,
        "projection": _choice("componentwise", "radial"),
        "symmetric": _boolean,
        "adapt_spreads": _boolean,
        "gains": _table({"centres": _array([n]), "spreads": _array([n]), "credits": _array([n, n])}),
        "bounds": _table({"centres": _real, "spreads": _real, "credits": _real, "boundary_layer": _real}),
        "supervisor": _tagged(
            {"spd": {"delta": _real}, "general": {"delta_diagonal": _real, "delta_singular": _real}}
        ),
        "rule_base": _rule_base_list,
    }
    if controller:
        fields["parameters"] = _table({"theta_c": _array([n, None]), "theta_a": _array([n, None]),
                                       "omega": _array([n, n, None])})
        fields["state"] = _table(
            {"frozen": _boolean, "counters": _table({name: _integer for name in COUNTERS}, _NEWER_COUNTERS)}
        )
    data: Data = _table(fields)(document, "")
    bases = len(data["rule_base"])
    if bases not in (1, n):
        raise _fail("rule_base", f"must have 1 entry (shared) or {n} (one per subsystem), got {bases}")
    return data


# --- TOML text -------------------------------------------------------------------------------------------------


def _value(value: Any) -> str:
    """One TOML value: floats in shortest round-trip form, inline tables, nested arrays on one line."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise DesignError(f"cannot write the non-finite value {value!r}")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{key} = {_value(item)}" for key, item in value.items()) + " }"
    if isinstance(value, list):
        return "[" + ", ".join(_value(item) for item in value) + "]"
    raise DesignError(f"cannot write a {type(value).__name__} to a design file")


def _block(value: list[Any], indent: str = "") -> str:
    """A nested array with one innermost row (or inline table) per line: readable and diffable."""
    if not value or not isinstance(value[0], (list, dict)):
        return _value(value)
    rows = ",\n".join(
        f"{indent}  {_block(item, indent + '  ') if isinstance(item, list) else _value(item)}" for item in value
    )
    return f"[\n{rows},\n{indent}]"


def _assign(key: str, value: Any) -> str:
    return f"{key} = {_block(value) if isinstance(value, list) else _value(value)}\n"


def dumps(data: Mapping[str, Any]) -> str:
    """The TOML text of a design (or controller) in plain data.

    Parameters
    ----------
    data : mapping
        As :func:`design_data` or :func:`controller_data` return it.

    Returns
    -------
    str
    """
    out = [_assign("format", FORMAT), _assign("version", VERSION)]
    for key in ("subsystems", "order", "shape", "alpha", "riccati", "deadzone", "projection", "symmetric",
                "adapt_spreads"):
        out.append(_assign(key, data[key]))
    for table in ("gains", "bounds", "supervisor"):
        out.append(f"\n[{table}]\n")
        out.extend(_assign(key, value) for key, value in data[table].items())
    for base in data["rule_base"]:
        out.append("\n[[rule_base]]\n")
        out.append(_assign("inputs", base["inputs"]))
        out.append(f"labels = {_block(base['labels'])}\n")
    for table in ("parameters", "state"):
        if table in data:
            out.append(f"\n[{table}]\n")
            out.extend(_assign(key, value) for key, value in data[table].items())
    return "".join(out)


def _toml_loads(text: str) -> Any:
    """``tomllib.loads`` (Python 3.11+) or ``tomli.loads``."""
    module = importlib.import_module("tomllib" if _has_tomllib() else "tomli")
    return module.loads(text)


def _has_tomllib() -> bool:
    import sys

    return sys.version_info >= (3, 11)


def loads(text: str, *, controller: bool = False) -> Data:
    """A design (or controller) file's text, checked, as plain data.

    Parameters
    ----------
    text : str
        The TOML text.
    controller : bool
        Whether the text is a controller file (with ``parameters`` and ``state``).

    Returns
    -------
    dict

    Raises
    ------
    DesignError
        If the text is not TOML, or a key is unknown or missing, or a value has the wrong type or shape: the
        message names the key.
    """
    try:
        document = _toml_loads(text)
    except ValueError as error:  # tomllib.TOMLDecodeError subclasses ValueError
        raise DesignError(f"not a valid TOML file: {error}") from error
    data: Data = _check(document, controller)
    return data


def _read(path: PathLike) -> str:
    with open(path, encoding="utf-8") as file:
        return file.read()


def _write(path: PathLike, text: str) -> None:
    with open(path, "w", encoding="utf-8") as file:
        file.write(text)


def _noted(path: PathLike, action: Callable[[], Any]) -> Any:
    try:
        return action()
    except ValueError as error:
        if hasattr(error, "add_note"):
            error.add_note(f"in the design file {os.fspath(path)}")
        raise


def _restore(controller: Controller, counters: Mapping[str, int], frozen: bool) -> None:
    """Sets the running totals and the frozen flag of a controller just built at its saved parameters."""
    controller.__setstate__({"parameters": controller.parameters, "counters": dict(counters), "frozen": frozen,
                             "x": None, "reference": None})


def save_design(design: Union[Design, Controller], path: PathLike) -> None:
    """Writes a design (or a controller's design, without its learned parameters) to ``path``.

    Parameters
    ----------
    design : Design or Controller
        The design to write.
    path : str or os.PathLike
        The file to write (replaced if it exists).
    """
    _write(path, dumps(design_data(design)))


def load_design(path: PathLike) -> Design:
    """The design in ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        A design file (a controller file's learned parameters are an unknown key here: use
        :func:`load_controller`).

    Returns
    -------
    Design

    Raises
    ------
    DesignError, InfeasibleDesignError, DimensionError, NonFiniteError
        As :func:`loads` and the native constructor raise them.
    """
    return cast(Design, _noted(path, lambda: design_from_data(loads(_read(path)))))


def save_controller(controller: Controller, path: PathLike) -> None:
    """Writes ``controller`` whole (design, learned parameters, counters, frozen) to ``path``.

    Parameters
    ----------
    controller : Controller
        The controller to write.
    path : str or os.PathLike
        The file to write (replaced if it exists).
    """
    _write(path, dumps(controller_data(controller)))


def load_controller(path: PathLike) -> Controller:
    """The controller saved in ``path`` by :func:`save_controller`, bit for bit.

    Parameters
    ----------
    path : str or os.PathLike
        A controller file.

    Returns
    -------
    Controller

    Raises
    ------
    DesignError, InfeasibleDesignError, DimensionError, NonFiniteError
        As :func:`loads`, the native constructor and :meth:`Controller.set_parameters` raise them.
    """

    def load() -> Controller:
        data = loads(_read(path), controller=True)
        controller = build(data, data["parameters"])
        state = data["state"]
        _restore(controller, state["counters"], state["frozen"])
        return controller

    return cast(Controller, _noted(path, load))
