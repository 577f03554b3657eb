"""Pictures of the learned fuzzy systems: the labels of each input, the control surfaces, the parameters' evolution.

Each function returns the matplotlib figure and axes and never calls ``plt.show()``; matplotlib is imported
when a function is called (``pip install 'neurofuzzy[plot]'``).

.. code-block:: text

    f_i(x)  = theta_c_i . a_i(x) - theta_a_i . s_i(x)        (25), (27)
    G_ij(x) = omega_ij . a_i(x) + delta_ij                  (27), (30)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Optional

import numpy as np
from numpy.typing import ArrayLike, NDArray

from neurofuzzy.rules import _rule_base, antecedent_names

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from neurofuzzy._core import Controller
    from neurofuzzy.simulate import SimulationResult

__all__ = ["learned_systems", "membership_functions", "control_surface", "parameter_evolution"]

Array = NDArray[np.float64]


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("plots need matplotlib: pip install 'neurofuzzy[plot]'") from error
    return plt


def learned_systems(controller: Controller, i: int, states: ArrayLike) -> tuple[Array, Array]:
    """``f_i`` and the row ``G_i.`` of the estimate at each state, from the current parameters.

    Parameters
    ----------
    controller : Controller
        The controller.
    i : int
        The subsystem.
    states : array_like
        Shape ``(k, n p)``: full state vectors.

    Returns
    -------
    f : numpy.ndarray
        Shape ``(k,)``, (25).
    g : numpy.ndarray
        Shape ``(k, n)``: ``G_ij`` for every ``j``, (27), (30).
    """
    design: Any = controller.design
    base = _rule_base(controller, i)
    theta = controller.parameters
    x = np.atleast_2d(np.asarray(states, dtype=np.float64))
    strengths = np.stack([base.firing_strengths(s) for s in x])
    spread = np.asarray(design.shape.spread_regressor(strengths))
    f = strengths @ np.asarray(theta.theta_c)[i] - spread @ np.asarray(theta.theta_a)[i]
    g = strengths @ np.asarray(theta.omega)[i].T + np.eye(design.subsystems)[i]
    return f, g


def membership_functions(
    controller: Controller, i: int = 0, state: Optional[ArrayLike] = None, *, points: int = 401
) -> tuple[Figure, list[Axes]]:
    """The labels of every input of subsystem ``i``'s rule base, with the degrees at ``state`` marked.

    Parameters
    ----------
    controller : Controller
        The controller.
    i : int
        The subsystem.
    state : array_like, optional
        A full state vector; its value on each input and the labels' degrees there are marked.
    points : int
        Grid points per input.

    Returns
    -------
    figure : matplotlib.figure.Figure
    axes : list of matplotlib.axes.Axes
        One per input.
    """
    plt = _pyplot()
    base = _rule_base(controller, i)
    names = antecedent_names(base)
    figure, axes = plt.subplots(base.inputs, 1, figsize=(6.4, 1.9 * base.inputs + 0.6), squeeze=False)
    x = None if state is None else np.asarray(state, dtype=np.float64)
    for k, index in enumerate(base.input_indices):
        ax = axes[k][0]
        labels = base.labels(k)
        span = _span(labels)
        grid = np.linspace(span[0], span[1], points)
        for name, label in zip(names[k], labels):
            ax.plot(grid, label.degree(grid), label=name)
        if x is not None:
            value = float(x[index])
            ax.axvline(value, color="0.3", lw=0.8, ls="--")
            for label in labels:
                ax.plot([value], [float(label.degree(value))], "o", color="0.2", ms=3)
        ax.set_ylabel(f"x{index}")
        ax.set_ylim(-0.05, 1.1)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small", frameon=False)
    axes[-1][0].set_xlabel("input value")
    figure.suptitle(f"Labels of subsystem {i}" + ("" if x is None else " and the degrees at the state"))
    figure.tight_layout()
    return figure, [row[0] for row in axes]


def _span(labels: Sequence[Any]) -> tuple[float, float]:
    """A range that shows every label: from the lowest to the highest centre, widened by half the spacing."""
    from neurofuzzy.rules import _centre

    centres = sorted(_centre(label) for label in labels)
    width = (centres[-1] - centres[0]) or 1.0
    return centres[0] - 0.5 * width, centres[-1] + 0.5 * width


def control_surface(
    controller: Controller,
    i: int = 0,
    inputs: tuple[int, int] = (0, 1),
    state: Optional[ArrayLike] = None,
    *,
    before: Optional[Controller] = None,
    points: int = 41,
) -> tuple[Figure, list[Axes]]:
    """``f_i`` and the entries ``G_ij`` over two state components, the others fixed at ``state``.

    Parameters
    ----------
    controller : Controller
        The controller (after learning).
    i : int
        The subsystem.
    inputs : tuple of int
        The two state indices spanned.
    state : array_like, optional
        The values of the other state components (default zeros).
    before : Controller, optional
        The same design before learning: its surfaces are drawn in a first row, for comparison.
    points : int
        Grid points per axis.

    Returns
    -------
    figure : matplotlib.figure.Figure
    axes : list of matplotlib.axes.Axes
        ``1 + n`` per row (``f_i``, then ``G_i0`` .. ``G_i(n-1)``).
    """
    plt = _pyplot()
    design: Any = controller.design
    n, p = int(design.subsystems), int(design.order)
    base = np.zeros(n * p) if state is None else np.asarray(state, dtype=np.float64).copy()
    rule_base = _rule_base(controller, i)
    spans = {}
    for k, index in enumerate(rule_base.input_indices):
        spans[index] = _span(rule_base.labels(k))
    a, b = inputs
    ga = np.linspace(*spans.get(a, (-1.0, 1.0)), points)
    gb = np.linspace(*spans.get(b, (-1.0, 1.0)), points)
    mesh_a, mesh_b = np.meshgrid(ga, gb)
    states = np.tile(base, (mesh_a.size, 1))
    states[:, a] = mesh_a.ravel()
    states[:, b] = mesh_b.ravel()
    rows = [("before", before), ("learned", controller)] if before is not None else [("learned", controller)]
    figure = plt.figure(figsize=(3.2 * (n + 1), 3.0 * len(rows)))
    axes = []
    for r, (title, which) in enumerate(rows):
        f, g = learned_systems(which, i, states)
        for c, (name, values) in enumerate([(f"f_{i}", f)] + [(f"G_{i}{j}", g[:, j]) for j in range(n)]):
            ax = figure.add_subplot(len(rows), n + 1, r * (n + 1) + c + 1, projection="3d")
            ax.plot_surface(mesh_a, mesh_b, values.reshape(mesh_a.shape), cmap="viridis", linewidth=0)
            ax.set_title(f"{name} ({title})", fontsize="small")
            ax.set_xlabel(f"x{a}")
            ax.set_ylabel(f"x{b}")
            axes.append(ax)
    figure.tight_layout()
    return figure, axes


def parameter_evolution(result: SimulationResult) -> tuple[Figure, list[Axes]]:
    """The norms of the learned blocks ``|theta_c_i|``, ``|theta_a_i|``, ``|omega_i|`` over a run.

    Parameters
    ----------
    result : SimulationResult
        A run of :func:`~neurofuzzy.simulate` with a controller that reports ``parameter_norms``.

    Returns
    -------
    figure : matplotlib.figure.Figure
    axes : list of matplotlib.axes.Axes
        One per block.

    Raises
    ------
    ValueError
        If the run recorded no parameter norms.
    """
    norms = np.asarray(result.parameter_norms)
    if norms.size == 0 or np.all(np.isnan(norms)):
        raise ValueError("`result` has no parameter norms: the controller did not report them")
    plt = _pyplot()
    figure, axes = plt.subplots(3, 1, sharex=True, figsize=(6.4, 5.6))
    for block, (ax, name) in enumerate(zip(axes, ("theta_c", "theta_a", "omega"))):
        for i in range(norms.shape[1]):
            ax.plot(result.t, norms[:, i, block], label=f"subsystem {i}")
        ax.set_ylabel(f"|{name}|")
        ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("t (s)")
    figure.tight_layout()
    return figure, list(axes)
