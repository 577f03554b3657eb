"""The two experiments of section 7, value for value as the Rust crate ``nfpaper`` sets them up.

Where the paper's value is missing or infeasible, the choice is that of docs/design.md ("design.md N" below), with its
reason in ``docs/paper-notes.md``. A Python run and a Rust run (``cargo run --release -p nfpaper --example
reproduce``) of the same seed start from the same parameters (same generator, same sampling) and drive the same
Rust controller and plant, so they agree to rounding.

Inverted pendulum (section 7.1, Fig. 10), ``n = 1``, ``p = 2``:

.. code-block:: text

    setting      value                                                        source
    plant        (57), g = 9.8, m_c = 1, m = 0.1, l = 0.5, v = 0.5 sin t      (57); masses missing: design.md 5
    x(0)         (-pi/60, 0)                                                  missing: design.md 5
    y_d          pi/15 sin t + pi/30 cos t                                    7.1
    rule base    5 TYPE III (b = 2) labels per state, centres                 Fig. 9 lost: design.md 5
                 {-pi/6, -pi/12, 0, pi/12, pi/6}, spread pi/12: 25 rules
    alpha        (10, 100)                                                    7.1
    Q, rho       10 I, 0.5                                                    printed rho = 0.02 < gamma* = 0.316
    R            blockdiag(0.02 I, 0.01 I, 1.0 I): gains 50, 100, 1           7.1
    bounds       |theta_c| <= 15, |theta_a| <= 6, |omega| <= 2, eps* = 0.05   7.1
    initial      c_u uniform in [-12, 12], a_L = a_R = 2 (a_LR = 0),          7.1; theta_c = omega c_u:
                 omega = 1, theta_c = omega c_u                               design.md 4
    d_0, delta   0.005, 0.1                                                   design.md 5
    dt, length   1 ms, 20 s                                                   missing: design.md 5

Two-link robot (section 7.2, Fig. 12), ``n = 2``, ``p = 2``:

.. code-block:: text

    setting      value                                                        source
    plant        (58)-(59): l = (2, 1.6), r = l/2, J = (5, 5), m = (0.5, 6.35) 7.2; Coriolis, gravity: design.md 5
    x(0)         q = (-1.5, -1.2), q' = 0                                     7.2
    y_d          (60)                                                         7.2
    rule base    NB, NS, PS, PB on each of (q1, q1', q2, q2'): 256 rules      7.2
    alpha_i      (100, 65)                                                    7.2
    Q_i, rho     10 I, 0.5                                                    printed rho = 0.01 < gamma* = 0.0489
    R_1, R_2     blockdiag(0.005 I, 3000 I, 2000 I), blockdiag(0.005 I, 2000 I, 3000 I)   7.2
    G-hat        symmetric (omega_12 = omega_21), a_LR fixed at 0             design.md 4-5
    bounds       |theta_c| <= 100, |omega| <= 2, eps* = 0.05                  7.2
    initial      c_u uniform in (-50, 50); omega by minimum-norm least        6.2, 7.2
                 squares against the nominal robot's M^-1 (J = (4.8, 5.1),
                 m = (0.48, 6.30)) at 32 points over one 8 s period of (60);
                 theta_c_i = omega_ii c_u,i
    d_0, delta   0.01 (and 0.5 for Fig. 12's second run), 0.02                Fig. 12's "rho = 0.01 vs 0.5": design.md 4
    dt, length   1 ms, 20 s                                                   missing: design.md 5
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from neurofuzzy._core import Controller, Design, GridRuleBase, Membership, Parameters, Shape, fit_credits
from neurofuzzy.plants import InvertedPendulum, TwoLinkRobot
from neurofuzzy.simulate import SimulationResult, simulate

__all__ = [
    "SplitMix64",
    "PENDULUM_ALPHA",
    "PENDULUM_DEADZONE",
    "ROBOT_ALPHA",
    "ROBOT_DEADZONES",
    "Q",
    "RHO",
    "DT",
    "DURATION",
    "FIT_POINTS",
    "PERIOD",
    "pendulum_plant",
    "pendulum_rule_base",
    "pendulum_initial_centres",
    "pendulum_controller",
    "robot_plant",
    "nominal_robot",
    "robot_labels",
    "robot_rule_base",
    "robot_fit_states",
    "robot_initial_credits",
    "robot_controller",
    "run_pendulum",
    "run_robot",
]

#: alpha of (24) for the pendulum: 10 on the position error, 100 on the velocity error.
PENDULUM_ALPHA = (10.0, 100.0)
#: The pendulum's deadzone d_0.
PENDULUM_DEADZONE = 0.005
#: alpha_i of (24) for both joints of the robot.
ROBOT_ALPHA = (100.0, 65.0)
#: The deadzones of Fig. 12's two runs.
ROBOT_DEADZONES = (0.01, 0.5)
#: Q = 10 I of (35), both plants.
Q = 10.0
#: The attenuation level rho, both plants: the printed 0.02 (pendulum) and 0.01 (robot) are infeasible.
RHO = 0.5
#: The control period, s.
DT = 1e-3
#: The run length, s.
DURATION = 20.0
#: Points of the least-squares initialisation of the robot's credits (section 6.2).
FIT_POINTS = 32
#: The period of (60), s: the fit's points lie uniformly over one period.
PERIOD = 8.0


class SplitMix64:
    """SplitMix64 (Steele, Lea and Flood, 2014): the generator of the random initial centres, as in Rust.

    Parameters
    ----------
    seed : int
        The seed, ``0 <= seed < 2**64``.

    Examples
    --------
    >>> hex(SplitMix64(0).next_u64())
    '0xe220a8397b1dcdaf'
    """

    _MASK = (1 << 64) - 1

    def __init__(self, seed: int) -> None:
        if not 0 <= seed <= self._MASK:
            raise ValueError(f"seed must be in [0, 2**64), got {seed}")
        self.state = int(seed)

    def next_u64(self) -> int:
        """The next 64 random bits."""
        self.state = (self.state + 0x9E3779B97F4A7C15) & self._MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & self._MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & self._MASK
        return z ^ (z >> 31)

    def uniform(self, lo: float, hi: float) -> float:
        """A uniform sample of ``[lo, hi)`` from the top 53 bits: ``lo + (hi - lo) * (next_u64() >> 11) / 2**53``.

        Parameters
        ----------
        lo, hi : float
            The interval.
        """
        unit = float(self.next_u64() >> 11) / float(1 << 53)
        return lo + (hi - lo) * unit


# --- Inverted pendulum (section 7.1) ---------------------------------------------------------------------------


def pendulum_plant() -> InvertedPendulum:
    """The pendulum (57) with the standard masses of docs/design.md section 5 and ``v = 0.5 sin t``."""
    return InvertedPendulum(g=9.8, cart_mass=1.0, pole_mass=0.1, half_length=0.5, disturbance_amplitude=0.5)


def pendulum_rule_base() -> GridRuleBase:
    """Five TYPE III (b = 2) labels per state with centres ``k pi/12``, ``k = -2..2``, spread ``pi/12``: 25 rules.

    Fig. 9, which gave the paper's membership functions, is lost; this is docs/design.md section 5's choice.
    """
    spread = math.pi / 12
    labels = [Membership.lr(k * spread, spread, spread, Shape.type_iii(2.0)) for k in (-2.0, -1.0, 0.0, 1.0, 2.0)]
    return GridRuleBase([0, 1], [labels, labels])


def pendulum_initial_centres(seed: int, rules: int = 25) -> NDArray[np.float64]:
    """The initial consequent centres ``c_u`` uniform in ``[-12, 12]``, drawn rule by rule from ``seed``.

    Parameters
    ----------
    seed : int
        The seed of :class:`SplitMix64`.
    rules : int
        The number of rules.
    """
    rng = SplitMix64(seed)
    return np.array([rng.uniform(-12.0, 12.0) for _ in range(rules)])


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
    base = pendulum_rule_base()
    m = base.rules
    omega = np.ones((1, 1, m))
    # theta_c is the product omega c_u (docs/design.md section 4): with omega = 1 it equals c_u.
    theta_c = omega[0, 0] * pendulum_initial_centres(seed, m)
    design = Design(
        base,
        np.array([PENDULUM_ALPHA]),
        q=Q,
        rho=RHO,
        shape=Shape.type_iii(2.0),
        gain_centres=1.0 / 0.02,
        gain_spreads=1.0 / 0.01,
        gain_credits=1.0,
        bound_centres=15.0,
        bound_spreads=6.0,
        bound_credits=2.0,
        boundary_layer=0.05,
        deadzone=deadzone,
        supervisor="spd",
        delta=0.1,
        projection="componentwise",
        symmetric=False,
        adapt_spreads=True,
    )
    controller = Controller(design, Parameters(theta_c[np.newaxis, :], np.zeros((1, m)), omega))
    controller.freeze(frozen)
    return controller


# --- Two-link robot (section 7.2) ------------------------------------------------------------------------------


def robot_plant() -> TwoLinkRobot:
    """The robot (58)-(59) of section 7.2, friction and disturbance as printed."""
    return TwoLinkRobot(l1=2.0, l2=1.6, j1=5.0, j2=5.0, m1=0.5, m2=6.35, g=9.8)


def nominal_robot() -> TwoLinkRobot:
    """The nominal robot of section 7.2 (``J = (4.8, 5.1)``, ``m = (0.48, 6.30)``): the fit's ``G0 = M^-1``."""
    return TwoLinkRobot.nominal()


def robot_labels() -> list[Membership]:
    """NB, NS, PS, PB of section 7.2 on one input: a falling sigmoid, two Gaussians, a rising sigmoid."""
    return [
        Membership.sigmoid_falling(-1.0, 5.0),
        Membership.gaussian(-0.6, 1.0),
        Membership.gaussian(0.6, 1.0),
        Membership.sigmoid_rising(1.0, 5.0),
    ]


def robot_rule_base() -> GridRuleBase:
    """The 256-rule base over ``(q1, q1', q2, q2')``, shared by both joints."""
    labels = robot_labels()
    return GridRuleBase([0, 1, 2, 3], [labels, labels, labels, labels])


def robot_fit_states() -> NDArray[np.float64]:
    """The ``(32, 4)`` desired states ``x_d(t_k)``, ``t_k = 8 k / 32``: the fit's points over one period of (60)."""
    reference = robot_plant().reference
    return np.array([reference(PERIOD * k / FIT_POINTS)[:, :2].ravel() for k in range(FIT_POINTS)])


def robot_initial_credits(design: Design) -> dict[str, Any]:
    """The least-squares credits of section 6.2 for ``design``: ``omega`` with ``G-hat(x_k) ~ G0(x_k)``.

    ``G0`` is the nominal robot's ``M^-1`` at the points of :func:`robot_fit_states`; with 32 points and 256 rules
    the fit is the minimum-norm solution.

    Parameters
    ----------
    design : Design
        The robot's design (its rule bases give the regressors).
    """
    states = robot_fit_states()
    nominal = nominal_robot()
    g0 = np.array([nominal.gain(x) for x in states])
    return dict(fit_credits(design, states, g0, method="minimum_norm", tolerance=1e-10))


def robot_controller(deadzone: float = ROBOT_DEADZONES[0], seed: int = 0, frozen: bool = False) -> Controller:
    """The robot's controller of section 7.2 for ``seed`` with deadzone ``deadzone``.

    Parameters
    ----------
    deadzone : float
        The deadzone ``d_0`` of (36): 0.01 and 0.5 are Fig. 12's two runs.
    seed : int
        Seed of the random initial centres.
    frozen : bool
        Whether adaptation is switched off.
    """
    base = robot_rule_base()
    m = base.rules
    design = Design(
        base,
        np.array([ROBOT_ALPHA, ROBOT_ALPHA]),
        q=Q,
        rho=RHO,
        shape=Shape.type_iii(2.0),
        gain_centres=1.0 / 0.005,
        # a_LR is fixed at 0 (adapt_spreads=False); the gain is unused.
        gain_spreads=1.0,
        # R_1 = blockdiag(0.005 I, 3000 I, 2000 I), R_2 = blockdiag(0.005 I, 2000 I, 3000 I): row i is omega_i.'s.
        gain_credits=np.array([[1.0 / 3000.0, 1.0 / 2000.0], [1.0 / 2000.0, 1.0 / 3000.0]]),
        bound_centres=100.0,
        bound_spreads=6.0,
        bound_credits=2.0,
        boundary_layer=0.05,
        deadzone=deadzone,
        supervisor="spd",
        delta=0.02,
        projection="componentwise",
        # G = M^-1 is symmetric (docs/design.md section 4): omega_12 = omega_21 at all times.
        symmetric=True,
        adapt_spreads=False,
    )
    omega = np.asarray(robot_initial_credits(design)["omega"], dtype=np.float64)
    rng = SplitMix64(seed)
    theta_c = np.zeros((2, m))
    for i in range(2):
        for j in range(m):
            # theta_c_i = omega_ii c_u,i (docs/design.md section 4), drawn joint by joint, rule by rule, as in Rust.
            theta_c[i, j] = omega[i, i, j] * rng.uniform(-50.0, 50.0)
    controller = Controller(design, Parameters(theta_c, np.zeros((2, m)), omega))
    controller.freeze(frozen)
    return controller


# --- Runs ------------------------------------------------------------------------------------------------------


def run_pendulum(
    seed: int = 0,
    deadzone: float = PENDULUM_DEADZONE,
    frozen: bool = False,
    t_end: float = DURATION,
    progress: Optional[bool] = None,
) -> SimulationResult:
    """Fig. 10: the pendulum from ``x(0) = (-pi/60, 0)`` tracking ``y_d`` for ``t_end`` seconds.

    Parameters
    ----------
    seed : int
        Seed of the random initial centres.
    deadzone : float
        The deadzone ``d_0``.
    frozen : bool
        Whether adaptation is switched off.
    t_end : float
        Simulated time, s.
    progress : bool, optional
        As for :func:`~neurofuzzy.simulate.simulate`.
    """
    plant = pendulum_plant()
    controller = pendulum_controller(seed=seed, deadzone=deadzone, frozen=frozen)
    return simulate(plant, controller, plant.reference, t_end, DT, x0=plant.initial_state(), progress=progress)


def run_robot(
    deadzone: float = ROBOT_DEADZONES[0],
    seed: int = 0,
    frozen: bool = False,
    t_end: float = DURATION,
    progress: Optional[bool] = None,
) -> SimulationResult:
    """Fig. 12: the robot from ``q(0) = (-1.5, -1.2)`` tracking (60) for ``t_end`` seconds.

    Parameters
    ----------
    deadzone : float
        The deadzone ``d_0``.
    seed : int
        Seed of the random initial centres.
    frozen : bool
        Whether adaptation is switched off.
    t_end : float
        Simulated time, s.
    progress : bool, optional
        As for :func:`~neurofuzzy.simulate.simulate`.
    """
    plant = robot_plant()
    controller = robot_controller(deadzone=deadzone, seed=seed, frozen=frozen)
    return simulate(plant, controller, plant.reference, t_end, DT, x0=plant.initial_state(), progress=progress)
