"""Figures of closed-loop runs. Every function returns ``(fig, axes)`` and never calls ``plt.show()``.

The figures are built on :class:`matplotlib.figure.Figure` directly, without pyplot's global state, so they work
under any backend (and in headless runs); save them with ``fig.savefig(path)``. Legends sit beside the panels,
never over the data. matplotlib is an optional dependency: ``pip install 'neurofuzzy[plot]'``.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import TYPE_CHECKING, Any, Optional

import numpy as np
from numpy.typing import NDArray

try:
    from matplotlib.figure import Figure
except ImportError as error:  # pragma: no cover - exercised by tests/test_package.py in a subprocess
    raise ImportError(
        "neurofuzzy.plot needs matplotlib, which is an optional dependency: install the plot extra, "
        "pip install 'neurofuzzy[plot]'"
    ) from error

if TYPE_CHECKING:
    # For annotations only: simulate imports this module lazily (SimulationResult.plot), never the reverse.
    from matplotlib.axes import Axes as _Axes

    from neurofuzzy.simulate import SimulationResult

__all__ = ["simulation", "figure_10", "figure_12", "parameter_norms", "deadzone_activity"]

Axes = NDArray[Any]

# Names of the three parameter groups of subsystem i, for legends.
_GROUPS = ("$\\|\\theta_{{c,{i}}}\\|$", "$\\|\\theta_{{a,{i}}}\\|$", "$\\|\\omega_{{{i}\\cdot}}\\|$")


def _figure(rows: int, cols: int = 1, height: float = 2.2, width: float = 8.0) -> tuple[Figure, Axes]:
    fig = Figure(figsize=(width, height * rows + 0.6), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    return fig, axes


def _legend(ax: _Axes) -> None:
    """The legend of ``ax`` to the right of the panel, outside the data area, so that it never covers a line."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small")


def _rolling_mean(values: NDArray[Any], width: int) -> NDArray[np.float64]:
    """The mean of each window of ``width`` samples ending at each sample (shorter at the start)."""
    sums = np.cumsum(np.asarray(values, dtype=np.float64))
    shifted = np.concatenate([np.zeros(width), sums[:-width]]) if width < len(sums) else np.zeros(len(sums))
    counts = np.minimum(np.arange(1, len(sums) + 1), width)
    result: NDArray[np.float64] = (sums - shifted[: len(sums)]) / counts
    return result


def simulation(result: SimulationResult, title: Optional[str] = None) -> tuple[Figure, Axes]:
    """One run at a glance: outputs and references, errors, controls, parameter norms, and how often the deadzone
    held adaptation and the supervisor acted.

    Parameters
    ----------
    result : SimulationResult
        The run.
    title : str, optional
        The figure's title.
    """
    fig, grid = _figure(5)
    axes = grid[:, 0]
    t = result.t
    n = result.y.shape[1]
    for i in range(n):
        (line,) = axes[0].plot(t, result.y[:, i], label=f"$y_{i + 1}$")
        axes[0].plot(t, result.y_d[:, i], "--", color=line.get_color(), label=f"$y_{{{i + 1}d}}$")
        axes[1].plot(t, result.e[:, i], label=f"$e_{i + 1}$")
        axes[2].plot(t, result.u[:, i], label=f"$u_{i + 1}$")
        for g, name in enumerate(_GROUPS):
            axes[3].plot(t, result.parameter_norms[:, i, g], label=name.format(i=i + 1))
    # Both as fractions of steps on one scale: the supervisor's count becomes its per-step indicator.
    width = max(1, round(0.5 / result.dt))
    supervised = np.diff(np.asarray(result.supervisor), prepend=0) > 0
    axes[4].plot(t, _rolling_mean(result.in_deadzone, width), label="in deadzone")
    axes[4].plot(t, _rolling_mean(supervised, width), color="tab:red", label="supervisor acted")
    axes[4].set_ylim(-0.05, 1.05)
    labels = ("output", "error", "control", "norm", "fraction of steps\n(0.5 s mean)")
    for ax, label in zip(axes, labels):
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        _legend(ax)
    axes[-1].set_xlabel("t (s)")
    if title:
        fig.suptitle(title)
    return fig, grid


def figure_10(
    adaptive: SimulationResult, frozen: Optional[SimulationResult] = None, title: Optional[str] = None
) -> tuple[Figure, Axes]:
    """Fig. 10: the pendulum's angle ``y`` and the reference ``y_d`` over ``t``, and the tracking error.

    Parameters
    ----------
    adaptive : SimulationResult
        The adaptive run.
    frozen : SimulationResult, optional
        The same run with adaptation frozen, drawn in a third panel on its own scale (it falls over).
    title : str, optional
        The figure's title.
    """
    fig, grid = _figure(3 if frozen is not None else 2, height=2.6)
    axes = grid[:, 0]
    t = adaptive.t
    axes[0].plot(t, adaptive.y_d[:, 0], "k--", lw=1.2, label="$y_d$")
    axes[0].plot(t, adaptive.y[:, 0], color="tab:blue", label="$y = \\theta$ (adaptive)")
    axes[0].set_ylabel("angle (rad)")
    axes[1].plot(t, adaptive.e[:, 0], color="tab:blue", label="$e = y - y_d$ (adaptive)")
    axes[1].axhline(0.0, color="k", lw=0.6)
    axes[1].set_ylabel("error (rad)")
    if frozen is not None:
        axes[2].plot(frozen.t, frozen.y_d[:, 0], "k--", lw=1.2, label="$y_d$")
        axes[2].plot(frozen.t, frozen.y[:, 0], color="tab:red", label="$y$ (adaptation frozen)")
        axes[2].set_ylabel("angle (rad)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        _legend(ax)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title or "Fig. 10: inverted pendulum, output tracking")
    return fig, grid


def figure_12(
    results: Mapping[str, SimulationResult], joint: int = 0, title: Optional[str] = None
) -> tuple[Figure, Axes]:
    """Fig. 12: one joint's tracking error and torque over ``t``, one line per run (e.g. per deadzone).

    Parameters
    ----------
    results : mapping of str to SimulationResult
        The runs, by legend label.
    joint : int
        The joint, 0-based (Fig. 12 shows joint 1, ``joint = 0``).
    title : str, optional
        The figure's title.
    """
    fig, grid = _figure(2, height=2.8)
    axes = grid[:, 0]
    for label, result in results.items():
        axes[0].plot(result.t, result.e[:, joint], lw=1.0, label=label)
        axes[1].plot(result.t, result.u[:, joint], lw=1.0, label=label)
    axes[0].axhline(0.0, color="k", lw=0.6)
    axes[0].set_ylabel(f"$e_{joint + 1} = q_{joint + 1} - q_{{{joint + 1}d}}$ (rad)")
    axes[1].set_ylabel(f"$u_{joint + 1}$ (N·m)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        _legend(ax)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title or f"Fig. 12: two-link robot, joint {joint + 1}")
    return fig, grid


def parameter_norms(results: Mapping[str, SimulationResult], title: Optional[str] = None) -> tuple[Figure, Axes]:
    """The norms of ``theta_c_i``, ``theta_a_i`` and ``omega_i.`` over ``t``, one panel per run.

    Parameters
    ----------
    results : mapping of str to SimulationResult
        The runs, by panel title.
    title : str, optional
        The figure's title.
    """
    fig, grid = _figure(len(results), height=2.3)
    for ax, (label, result) in zip(grid[:, 0], results.items()):
        for i in range(result.parameter_norms.shape[1]):
            for g, name in enumerate(_GROUPS):
                ax.plot(result.t, result.parameter_norms[:, i, g], label=name.format(i=i + 1))
        ax.set_title(label, fontsize="medium")
        ax.set_ylabel("norm")
        ax.grid(True, alpha=0.3)
        _legend(ax)
    grid[-1, 0].set_xlabel("t (s)")
    fig.suptitle(title or "Parameter norms")
    return fig, grid


def deadzone_activity(
    results: Mapping[str, SimulationResult],
    window: float = 0.5,
    title: Optional[str] = None,
    frozen: Collection[str] = (),
) -> tuple[Figure, Axes]:
    """How often adaptation held still (deadzone (36)) and how often the supervisor acted, over ``t``.

    Parameters
    ----------
    results : mapping of str to SimulationResult
        The runs, by legend label.
    window : float
        Width of the moving average of the deadzone indicator, s.
    title : str, optional
        The figure's title.
    frozen : collection of str
        The labels of runs with adaptation frozen: no deadzone holds them, so they appear in the supervisor's
        panel only (their colour is kept, and skipped in the deadzone's panel).
    """
    fig, grid = _figure(2, height=2.6)
    axes = grid[:, 0]
    for label, result in results.items():
        (line,) = axes[1].plot(result.t, result.supervisor, lw=1.0, label=label)
        if label not in frozen:
            width = max(1, round(window / result.dt))
            axes[0].plot(result.t, _rolling_mean(result.in_deadzone, width), lw=1.0, color=line.get_color(), label=label)
    axes[0].set_ylabel(f"in deadzone\n({window:g} s mean)")
    axes[0].set_ylim(-0.05, 1.05)
    axes[1].set_ylabel("supervisor\ninterventions")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        _legend(ax)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title or "Deadzone and supervisor activity")
    return fig, grid
