"""Worked examples of the design assistant: the paper's two plants and two it lacks, from their textbook equations.

.. code-block:: text

    pendulum   the inverted pendulum (57) of section 7.1; the nominal model has 20 % wrong masses and length
    robot      the two-link robot (58)-(60) of section 7.2; the nominal model is the paper's nominal robot
    duffing    y'' = -c y' + y - y^3 + gamma cos(w t) + u           (Guckenheimer and Holmes, section 2.2;
               c = 0.3, gamma = 0.5, w = 1.2: the chaotic forced oscillator); only bounds are known
    arm        a single-link arm with a flexible joint (Spong 1987):
               I q1'' + M g L sin q1 + k (q1 - q2) = 0,   J q2'' - k (q1 - q2) = u,   y = q1,
               relative degree 4; in the coordinates (y, y', y'', y''') it is y'''' = f(x) + (k / (I J)) u

Each example is a :class:`~neurofuzzy.design_assistant.PlantSpec` written from what a control engineer would know
(ranges, bounds, a nominal model where there is one, which then also serves as the trial plant on which the
assistant measures which blocks adapt), a plant to run, a reference and a duration: no value of the design is
tuned by hand. :func:`run` designs and simulates one; ``python -m neurofuzzy.design_examples`` runs all
four and prints the table that ``docs/design-assistant.md`` and the README show.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
from numpy.typing import ArrayLike, NDArray

from neurofuzzy import paper
from neurofuzzy.design_assistant import DesignReport, PlantSpec, design_for
from neurofuzzy.plants import InvertedPendulum, TwoLinkRobot
from neurofuzzy.reference import Sinusoid, Sinusoids
from neurofuzzy.simulate import SimulationResult, simulate

__all__ = ["Duffing", "FlexibleJointArm", "Example", "EXAMPLES", "example", "run", "tail_errors", "main"]

Array = NDArray[np.float64]


class Duffing:
    """The forced Duffing oscillator ``y'' = -c y' + y - y^3 + gamma cos(w t) + u`` (one input, order 2).

    Parameters
    ----------
    damping : float
        ``c``.
    forcing : float
        ``gamma``: the forcing is the disturbance ``v = gamma cos(w t)``.
    frequency : float
        ``w``, rad/s.
    """

    states, subsystems, order = 2, 1, 2

    def __init__(self, damping: float = 0.3, forcing: float = 0.5, frequency: float = 1.2) -> None:
        self.damping, self.forcing, self.frequency = damping, forcing, frequency

    def drift(self, x: ArrayLike) -> Array:
        """``f(x) = -c y' + y - y^3``, shape ``(1,)``.

        Parameters
        ----------
        x : array_like
            The state ``(y, y')``.
        """
        y, v = np.asarray(x, dtype=np.float64)
        return np.array([-self.damping * v + y - y**3])

    def gain(self, x: ArrayLike) -> Array:
        """``G = 1``, shape ``(1, 1)``.

        Parameters
        ----------
        x : array_like
            The state ``(y, y')``.
        """
        return np.ones((1, 1))

    def derivative(self, t: float, x: Array, u: Array) -> Array:
        """``(y', y'')``.

        Parameters
        ----------
        t : float
            Time, s.
        x : numpy.ndarray
            The state.
        u : numpy.ndarray
            The input, shape ``(1,)``.
        """
        disturbance = self.forcing * math.cos(self.frequency * t)
        return np.array([x[1], self.drift(x)[0] + u[0] + disturbance])


class FlexibleJointArm:
    """A single link with a flexible joint (Spong 1987), in the coordinates ``x = (y, y', y'', y''')``, ``y = q1``.

    From ``I q1'' = -M g L sin q1 - k (q1 - q2)`` and ``J q2'' = k (q1 - q2) + u``, differentiating twice:

    .. code-block:: text

        y'''' = [M g L (sin y y'^2 - cos y y'') - k y'' - (k / J)(I y'' + M g L sin y)] / I + (k / (I J)) u

    Parameters
    ----------
    inertia : float
        The link's inertia ``I``, kg m^2.
    rotor : float
        The rotor's inertia ``J``, kg m^2.
    mgl : float
        ``M g L``, N m.
    stiffness : float
        The joint stiffness ``k``, N m / rad.
    """

    states, subsystems, order = 4, 1, 4

    def __init__(self, inertia: float = 1.0, rotor: float = 1.0, mgl: float = 10.0, stiffness: float = 100.0) -> None:
        self.inertia, self.rotor, self.mgl, self.stiffness = inertia, rotor, mgl, stiffness

    def drift(self, x: ArrayLike) -> Array:
        """``f(x)``, shape ``(1,)``.

        Parameters
        ----------
        x : array_like
            The state ``(y, y', y'', y''')``.
        """
        y, v, a, _ = np.asarray(x, dtype=np.float64)
        i, j, mgl, k = self.inertia, self.rotor, self.mgl, self.stiffness
        return np.array([(mgl * (math.sin(y) * v**2 - math.cos(y) * a) - k * a - (k / j) * (i * a + mgl * math.sin(y)))
                         / i])

    def gain(self, x: ArrayLike) -> Array:
        """``G = k / (I J)``, shape ``(1, 1)``.

        Parameters
        ----------
        x : array_like
            The state ``(y, y', y'', y''')``.
        """
        return np.full((1, 1), self.stiffness / (self.inertia * self.rotor))

    def derivative(self, t: float, x: Array, u: Array) -> Array:
        """``(y', y'', y''', y'''')``.

        Parameters
        ----------
        t : float
            Time, s.
        x : numpy.ndarray
            The state.
        u : numpy.ndarray
            The input, shape ``(1,)``.
        """
        return np.array([x[1], x[2], x[3], self.drift(x)[0] + self.gain(x)[0, 0] * u[0]])


@dataclass(frozen=True)
class Example:
    """A plant, what is known of it, a reference and a run length.

    Parameters
    ----------
    name : str
        The example's name.
    spec : PlantSpec
        What the assistant is told.
    plant : Plant
        The plant the design runs on.
    reference : callable
        ``t -> (n, p+1)``.
    x0 : numpy.ndarray
        The initial state.
    t_end : float
        The run length, s.
    paper : callable, optional
        The paper's own run of this plant, for comparison.
    """

    name: str
    spec: PlantSpec
    plant: Any
    reference: Callable[[float], Any]
    x0: Array
    t_end: float
    paper: Optional[Callable[[], SimulationResult]] = None


def _sinusoid_reference(amplitude: float, frequency: float, order: int) -> Sinusoids:
    return Sinusoids([[Sinusoid(amplitude, 0.0, frequency)]], order=order)


def _pendulum() -> Example:
    plant = paper.pendulum_plant()
    # What an engineer knows: the model's masses and length within 20 %, the disturbance bound 0.5.
    nominal = InvertedPendulum(g=9.8, cart_mass=1.2, pole_mass=0.08, half_length=0.6, disturbance_amplitude=0.0)
    spec = PlantSpec(
        subsystems=1, order=2, ranges=[[[-0.5, 0.5], [-1.0, 1.0]]], accuracy=0.005, bandwidth=10.0, noise=0.0,
        disturbance=0.5, nominal_model=nominal, reference_frequency=1.0, dt=paper.DT,
        trial_plant=nominal, trial_reference=plant.reference, trial_x0=plant.initial_state(),
    )
    return Example("pendulum", spec, plant, plant.reference, plant.initial_state(), paper.DURATION,
                   lambda: paper.run_pendulum(seed=0))


def _robot() -> Example:
    plant = paper.robot_plant()
    spec = PlantSpec(
        subsystems=2, order=2, ranges=[[[-2.0, 2.0], [-2.0, 2.0]], [[-2.0, 2.0], [-2.0, 2.0]]], accuracy=0.01,
        bandwidth=10.0, noise=0.0, disturbance=2.0, nominal_model=paper.nominal_robot(), reference_frequency=0.8,
        dt=paper.DT, trial_plant=paper.nominal_robot(), trial_reference=plant.reference,
        trial_x0=plant.initial_state(),
    )
    return Example("robot", spec, plant, plant.reference, plant.initial_state(), paper.DURATION,
                   lambda: paper.run_robot(seed=0))


def _duffing() -> Example:
    plant = Duffing()
    # Known: G = 1 within a factor 2 either way, |f| <= |y'| + |y| + |y|^3 <= 0.6 + 2 + 8 over the ranges.
    spec = PlantSpec(
        subsystems=1, order=2, ranges=[[[-2.0, 2.0], [-2.0, 2.0]]], accuracy=0.01, bandwidth=5.0, noise=0.0,
        disturbance=0.5, gain_eigenvalues=(0.5, 2.0), drift_bound=10.6, reference_frequency=1.0, dt=1e-3,
    )
    return Example("duffing", spec, plant, _sinusoid_reference(1.0, 1.0, 2), np.array([0.0, 0.0]), 30.0)


def _arm() -> Example:
    plant = FlexibleJointArm()
    # The nominal model is 10 % off in stiffness and M g L.
    nominal = FlexibleJointArm(mgl=9.0, stiffness=90.0)
    spec = PlantSpec(
        subsystems=1, order=4, ranges=[[[-1.0, 1.0], [-1.0, 1.0], [-2.0, 2.0], [-4.0, 4.0]]], accuracy=0.005,
        bandwidth=8.0, noise=0.0, disturbance=0.0, nominal_model=nominal, reference_frequency=1.0, dt=1e-3,
        inputs=[0, 1, 2], trial_plant=nominal, trial_reference=_sinusoid_reference(0.5, 1.0, 4), trial_x0=np.zeros(4),
    )
    return Example("arm", spec, plant, _sinusoid_reference(0.5, 1.0, 4), np.zeros(4), 20.0)


#: The worked examples by name.
EXAMPLES: dict[str, Callable[[], Example]] = {"pendulum": _pendulum, "robot": _robot, "duffing": _duffing,
                                              "arm": _arm}


def example(name: str) -> Example:
    """The worked example ``name`` (a key of :data:`EXAMPLES`).

    Parameters
    ----------
    name : str
        ``"pendulum"``, ``"robot"``, ``"duffing"`` or ``"arm"``.
    """
    if name not in EXAMPLES:
        raise KeyError(f"no example {name!r}; the examples are {sorted(EXAMPLES)}")
    return EXAMPLES[name]()


def run(name: str, t_end: Optional[float] = None) -> tuple[DesignReport, SimulationResult]:
    """Designs for example ``name`` and runs the design on its plant.

    Parameters
    ----------
    name : str
        A key of :data:`EXAMPLES`.
    t_end : float, optional
        The run length (default the example's).

    Returns
    -------
    (DesignReport, SimulationResult)
    """
    chosen = example(name)
    report = design_for(chosen.spec)
    result = simulate(chosen.plant, report.controller(), chosen.reference, chosen.t_end if t_end is None else t_end,
                      chosen.spec.dt, x0=chosen.x0, progress=False)
    return report, result


def tail_errors(result: SimulationResult, window: float = 5.0) -> tuple[Array, Array]:
    """The RMS and the largest ``|e_i|`` over the last ``window`` seconds of ``result``, per output.

    Parameters
    ----------
    result : SimulationResult
        A run.
    window : float
        The tail's length, s.
    """
    tail = np.abs(result.e[result.t >= result.t_end - window])
    return np.sqrt(np.mean(tail**2, axis=0)), tail.max(axis=0)


def main() -> int:
    """Prints, for every example, the errors over the last 5 s of the assistant's design and of the paper's."""
    print(f"{'plant':9s} {'rules':>5s} {'d_0':>9s} {'RMS e, last 5 s':>16s} {'max |e|, last 5 s':>18s} "
          f"{'peak |u|':>14s} {'paper RMS':>16s} {'paper max':>16s}")
    for name in EXAMPLES:
        report, result = run(name)
        rms, peak = tail_errors(result)
        line = (f"{name:9s} {report.quantities['rules']:5d} {report.data['deadzone']:9.3g} {_vector(rms):>16s} "
                f"{_vector(peak):>18s} {_vector(np.abs(result.u).max(axis=0)):>14s}")
        reference = example(name).paper
        if reference is not None:
            paper_rms, paper_peak = tail_errors(reference())
            line += f" {_vector(paper_rms):>16s} {_vector(paper_peak):>16s}"
        print(line, flush=True)
    return 0


def _vector(values: Any) -> str:
    return ", ".join(f"{v:.3g}" for v in np.atleast_1d(np.asarray(values, dtype=np.float64)))


if __name__ == "__main__":
    sys.exit(main())
