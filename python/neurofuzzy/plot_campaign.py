"""Figures of a robustness campaign: error distributions per fault level, survival curves, controllers compared.

Each function takes a :class:`~neurofuzzy.campaign.CampaignTable` and returns the matplotlib figure and axes;
matplotlib is imported when a function is called (``pip install 'neurofuzzy[plot]'``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from neurofuzzy.campaign import CampaignTable

__all__ = ["error_distribution", "survival", "controllers_compared", "FACTORS"]

#: The fault factors a campaign varies, with their axis labels.
FACTORS = {
    "noise": "noise std / operating range",
    "saturation": "u_max / unsaturated peak |u|",
    "payload": "payload factor",
    "dropout": "dropout (s)",
}


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("campaign figures need matplotlib: pip install 'neurofuzzy[plot]'") from error
    return plt


def _legend_above(figure: Figure, ax: Axes, columns: int) -> None:
    """One legend for the figure, in a band above the panels, so that it covers no data."""
    handles, labels = ax.get_legend_handles_labels()
    figure.legend(handles, labels, loc="upper center", ncol=max(columns, 1), frameon=False, fontsize="small")
    figure.tight_layout(rect=(0.0, 0.0, 1.0, 0.9))


def _level(value: Any) -> float:
    """A level as a number for plotting: no saturation limit plots as 1 (the unsaturated peak)."""
    return 1.0 if value is None else float(value)


def _varied(table: CampaignTable, factors: Sequence[str]) -> list[str]:
    return [f for f in factors if len({row[f] for row in table.rows}) > 1]


def error_distribution(
    table: CampaignTable, factors: Sequence[str] = tuple(FACTORS), statistic: str = "rms_error_last_5s"
) -> tuple[Figure, list[Axes]]:
    """Box plots of a statistic over the bounded runs, per level of each varied factor and per controller.

    Parameters
    ----------
    table : CampaignTable
        The campaign.
    factors : sequence of str
        Candidate factors; those with a single level are left out.
    statistic : str
        The row statistic shown (log scale).

    Returns
    -------
    figure : matplotlib.figure.Figure
    axes : list of matplotlib.axes.Axes
        One per varied factor.
    """
    plt = _pyplot()
    varied = _varied(table, factors) or [factors[0]]
    controllers = sorted({row["controller"] for row in table.rows})
    figure, axes = plt.subplots(1, len(varied), figsize=(4.2 * len(varied), 3.6), squeeze=False)
    for ax, factor in zip(axes[0], varied):
        levels = sorted({_level(row[factor]) for row in table.rows})
        width = 0.8 / len(controllers)
        for c, name in enumerate(controllers):
            data = [
                [row[statistic] for row in table.rows
                 if row["controller"] == name and _level(row[factor]) == level and not row["diverged"]]
                for level in levels
            ]
            positions = np.arange(len(levels)) + (c - (len(controllers) - 1) / 2) * width
            kept = [(p, d) for p, d in zip(positions, data) if d]
            if kept:
                box = ax.boxplot([d for _, d in kept], positions=[p for p, _ in kept], widths=width * 0.9,
                                 patch_artist=True, manage_ticks=False)
                for patch in box["boxes"]:
                    patch.set_facecolor(f"C{c}")
                    patch.set_alpha(0.6)
            ax.plot([], [], color=f"C{c}", lw=6, alpha=0.6, label=name)
        ax.set_xticks(np.arange(len(levels)), [f"{level:g}" for level in levels])
        ax.set_xlabel(FACTORS.get(factor, factor))
        ax.set_yscale("log")
        ax.set_ylabel(statistic)
    _legend_above(figure, axes[0][0], len(controllers))
    return figure, list(axes[0])


def survival(table: CampaignTable, factors: Sequence[str] = tuple(FACTORS)) -> tuple[Figure, list[Axes]]:
    """The fraction of runs that stay bounded against each varied factor, per controller.

    Parameters
    ----------
    table : CampaignTable
        The campaign.
    factors : sequence of str
        Candidate factors; those with a single level are left out.

    Returns
    -------
    figure : matplotlib.figure.Figure
    axes : list of matplotlib.axes.Axes
        One per varied factor.
    """
    plt = _pyplot()
    varied = _varied(table, factors) or [factors[0]]
    controllers = sorted({row["controller"] for row in table.rows})
    figure, axes = plt.subplots(1, len(varied), figsize=(4.2 * len(varied), 3.4), squeeze=False, sharey=True)
    for ax, factor in zip(axes[0], varied):
        for c, name in enumerate(controllers):
            levels = sorted({_level(row[factor]) for row in table.rows if row["controller"] == name})
            fractions = []
            for level in levels:
                rows = [r for r in table.rows if r["controller"] == name and _level(r[factor]) == level]
                fractions.append(sum(not r["diverged"] for r in rows) / len(rows))
            ax.plot(levels, fractions, "o-", color=f"C{c}", label=name)
        ax.set_xlabel(FACTORS.get(factor, factor))
        ax.set_ylim(-0.05, 1.05)
    axes[0][0].set_ylabel("fraction of runs bounded")
    _legend_above(figure, axes[0][0], len(controllers))
    return figure, list(axes[0])


def controllers_compared(table: CampaignTable, statistic: str = "rms_error_last_5s") -> tuple[Figure, Axes]:
    """The empirical distribution of a statistic for each controller over all bounded runs.

    Parameters
    ----------
    table : CampaignTable
        The campaign.
    statistic : str
        The row statistic (log scale).

    Returns
    -------
    figure : matplotlib.figure.Figure
    axes : matplotlib.axes.Axes
    """
    plt = _pyplot()
    figure, ax = plt.subplots(figsize=(5.6, 3.6))
    for c, name in enumerate(sorted({row["controller"] for row in table.rows})):
        values = np.sort([r[statistic] for r in table.rows if r["controller"] == name and not r["diverged"]])
        total = sum(r["controller"] == name for r in table.rows)
        if values.size:
            ax.step(values, np.arange(1, values.size + 1) / total, where="post", color=f"C{c}", label=name)
    ax.set_xscale("log")
    ax.set_xlabel(statistic)
    ax.set_ylabel("fraction of runs at or below")
    ax.set_ylim(0, 1.02)
    _legend_above(figure, ax, 3)
    return figure, ax
