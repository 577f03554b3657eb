"""The two experiments of section 7, built by the Rust crate ``nfpaper`` through the bindings.

The setups (plants, rule bases, designs, the seeded initial parameters, the least-squares credits of the robot)
exist once, in ``crates/nfpaper``, whose module documentation tabulates every value with its source; the choices
where the paper is silent or infeasible are in ``docs/paper-notes.md``. This module only calls them, so a Python
run and a Rust run of a seed are equal bit for bit (:func:`rust_run` is the Rust run).

Inverted pendulum (section 7.1, Fig. 10): ``n = 1``, ``p = 2``, 25 rules. Two-link robot (section 7.2, Fig. 12):
``n = 2``, ``p = 2``, 256 rules, symmetric ``G``-hat, two runs with different deadzones.

Examples
--------
>>> from neurofuzzy import paper
>>> paper.pendulum_controller(seed=0).rules, paper.robot_controller(seed=0).rules
(25, 256)
"""

from __future__ import annotations

from typing import Any, Optional

from neurofuzzy._core import (
    Controller,
    GridRuleBase,
    paper_controller,
    paper_experiment,
    paper_robot_credits,
    paper_rule_base,
    paper_settings,
)
from neurofuzzy.plants import InvertedPendulum, TwoLinkRobot
from neurofuzzy.simulate import Faults, SimulationResult, simulate

__all__ = [
    "SETTINGS",
    "PENDULUM_ALPHA",
    "PENDULUM_DEADZONE",
    "ROBOT_ALPHA",
    "ROBOT_DEADZONES",
    "Q",
    "RHO",
    "DT",
    "DURATION",
    "WINDOW",
    "pendulum_plant",
    "pendulum_rule_base",
    "pendulum_controller",
    "robot_plant",
    "nominal_robot",
    "robot_rule_base",
    "robot_initial_credits",
    "robot_controller",
    "rust_run",
    "run_pendulum",
    "run_robot",
]

#: Every setting of both experiments, as nfpaper defines them (``paper_settings`` of the native module).
SETTINGS: dict[str, Any] = paper_settings()
#: alpha of (24) for the pendulum.
PENDULUM_ALPHA: tuple[float, ...] = tuple(SETTINGS["pendulum"]["alpha"])
#: The pendulum's deadzone d_0.
PENDULUM_DEADZONE: float = SETTINGS["pendulum"]["deadzone"]
#: alpha_i of (24) for both joints of the robot.
ROBOT_ALPHA: tuple[float, ...] = tuple(SETTINGS["robot"]["alpha"])
#: The deadzones of Fig. 12's two runs.
ROBOT_DEADZONES: tuple[float, ...] = tuple(SETTINGS["robot"]["deadzones"])
#: The weight Q = q I of (35), both plants.
Q: float = SETTINGS["pendulum"]["q"]
#: The attenuation level rho, both plants.
RHO: float = SETTINGS["pendulum"]["rho"]
#: The control period, s.
DT: float = SETTINGS["pendulum"]["dt"]
#: The run length, s.
DURATION: float = SETTINGS["pendulum"]["duration"]
#: The tail of the statistics, s.
WINDOW: float = SETTINGS["window"]


def pendulum_plant() -> InvertedPendulum:
    """The pendulum (57) of section 7.1 (its default parameters are the paper's)."""
    return InvertedPendulum()


def pendulum_rule_base() -> GridRuleBase:
    """The pendulum's 25-rule base over ``(theta, theta')``."""
    return paper_rule_base("pendulum")


def pendulum_controller(seed: int = 0, deadzone: float = PENDULUM_DEADZONE, frozen: bool = False) -> Controller:
    """The pendulum's controller of section 7.1 for ``seed``.

    Parameters
    ----------
    seed : int
        Seed of the random initial centres.
    deadzone : float
        The deadzone ``d_0`` of (36).
    frozen : bool
        Whether adaptation is switched off (the initial fuzzy controller is then used as is).
    """
    return paper_controller("pendulum", seed, deadzone, frozen)


def robot_plant() -> TwoLinkRobot:
    """The robot (58)-(59) of section 7.2, friction and disturbance as printed (its defaults are the paper's)."""
    return TwoLinkRobot()


def nominal_robot() -> TwoLinkRobot:
    """The nominal robot of section 7.2 whose ``M^-1`` is the least-squares fit's ``G0``."""
    return TwoLinkRobot.nominal()


def robot_rule_base() -> GridRuleBase:
    """The robot's 256-rule base over ``(q1, q1', q2, q2')``, shared by both joints."""
    return paper_rule_base("robot")


def robot_initial_credits() -> dict[str, Any]:
    """The least-squares credits of section 6.2: ``omega`` with ``G-hat(x_k) ~ G0(x_k)`` at the fit's points.

    Returns
    -------
    dict
        ``omega`` (shape ``(2, 2, 256)``), ``rms_residual``, ``max_residual``, ``clipped``.
    """
    return dict(paper_robot_credits())


def robot_controller(deadzone: float = ROBOT_DEADZONES[0], seed: int = 0, frozen: bool = False) -> Controller:
    """The robot's controller of section 7.2 for ``seed`` with deadzone ``deadzone``.

    Parameters
    ----------
    deadzone : float
        The deadzone ``d_0`` of (36): ``ROBOT_DEADZONES`` are Fig. 12's two runs.
    seed : int
        Seed of the random initial centres.
    frozen : bool
        Whether adaptation is switched off.
    """
    return paper_controller("robot", seed, deadzone, frozen)


def rust_run(plant: str, seed: int = 0, deadzone: Optional[float] = None, frozen: bool = False) -> dict[str, Any]:
    """The summary of the Rust run of an experiment (fixed-size controller, as the Rust example runs it).

    Parameters
    ----------
    plant : {"pendulum", "robot"}
        The experiment.
    seed : int
        Seed of the random initial centres.
    deadzone : float, optional
        The deadzone ``d_0``; default the experiment's.
    frozen : bool
        Whether adaptation is switched off.
    """
    return dict(paper_experiment(plant, seed, deadzone, frozen))


def run_pendulum(
    seed: int = 0,
    deadzone: float = PENDULUM_DEADZONE,
    frozen: bool = False,
    t_end: float = DURATION,
    progress: Optional[bool] = None,
    faults: Optional[Faults] = None,
    native: Optional[bool] = None,
) -> SimulationResult:
    """Fig. 10: the pendulum from its initial state tracking its reference for ``t_end`` seconds.

    Parameters
    ----------
    seed : int
        Seed of the random initial centres (and of the measurement noise of ``faults``).
    deadzone : float
        The deadzone ``d_0``.
    frozen : bool
        Whether adaptation is switched off.
    t_end : float
        Simulated time, s.
    progress : bool, optional
        As for :func:`~neurofuzzy.simulate.simulate`.
    faults : Faults, optional
        Faults in the loop.
    native : bool, optional
        As for :func:`~neurofuzzy.simulate.simulate`.
    """
    controller = pendulum_controller(seed=seed, deadzone=deadzone, frozen=frozen)
    plant = pendulum_plant()
    return simulate(plant, controller, None, t_end, DT, faults=faults, seed=seed, progress=progress, native=native)


def run_robot(
    deadzone: float = ROBOT_DEADZONES[0],
    seed: int = 0,
    frozen: bool = False,
    t_end: float = DURATION,
    progress: Optional[bool] = None,
    faults: Optional[Faults] = None,
    native: Optional[bool] = None,
) -> SimulationResult:
    """Fig. 12: the robot from its initial state tracking (60) for ``t_end`` seconds.

    Parameters
    ----------
    deadzone : float
        The deadzone ``d_0``.
    seed : int
        Seed of the random initial centres (and of the measurement noise of ``faults``).
    frozen : bool
        Whether adaptation is switched off.
    t_end : float
        Simulated time, s.
    progress : bool, optional
        As for :func:`~neurofuzzy.simulate.simulate`.
    faults : Faults, optional
        Faults in the loop.
    native : bool, optional
        As for :func:`~neurofuzzy.simulate.simulate`.
    """
    controller = robot_controller(deadzone=deadzone, seed=seed, frozen=frozen)
    plant = robot_plant()
    return simulate(plant, controller, None, t_end, DT, faults=faults, seed=seed, progress=progress, native=native)
