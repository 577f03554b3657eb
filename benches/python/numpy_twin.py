"""The adaptive controller's step in vectorised numpy: the comparison of the Python benchmark
(``benches/python/pybench.py``) and an independent oracle for ``Controller.step`` (``tests/test_bench.py``).

It is what a careful user without this library would write from docs/design.md sections 3-4: the label degrees
and their tensor product, f-hat and G-hat (25), (27), (30), the supervisor's eigenvalue floor by
:func:`numpy.linalg.eigh`, ``u = solve(G-hat, f-hat + r)`` (32), sigma (34), the deadzone (36), the component-wise
projected Euler update and the symmetric averaging of (39). It is not part of the installed package.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from neurofuzzy import Controller, Parameters

__all__ = ["NumpyStep", "NumpyController", "twin", "numpy_pendulum", "numpy_robot"]

Array = NDArray[np.float64]


@dataclass
class NumpyStep:
    """What :meth:`NumpyController.step` reports."""

    u: Array
    sigma: Array
    in_deadzone: bool
    adapted: bool
    projected: int
    supervised: bool
    lyapunov: float


def _type_iii_degrees(centres: Array, spreads: Array) -> Callable[[Array], Array]:
    """Degrees ``1 / (1 + ((s - c)/a)^2)`` (TYPE III, b = 2, symmetric) of every label of every input."""

    def degrees(s: Array) -> Array:
        z = (s[:, np.newaxis] - centres) / spreads
        return 1.0 / (1.0 + z * z)

    return degrees


def _robot_degrees(s: Array) -> Array:
    """NB (falling sigmoid), NS, PS (Gaussians), PB (rising sigmoid) of section 7.2 on every input."""
    s = s[:, np.newaxis]
    z = s - np.array([[-0.6, 0.6]])
    return np.concatenate(
        (1.0 / (1.0 + np.exp(5.0 * (s + 1.0))), np.exp(-(z * z)), 1.0 / (1.0 + np.exp(-5.0 * (s - 1.0)))), axis=1
    )


def _project(theta: Array, rate: Array, bound: float, layer: float, dt: float) -> tuple[Array, NDArray[np.bool_]]:
    """The component-wise projected Euler step of docs/design.md section 4: an outward rate beyond the bound is scaled
    by ``1 - min(1, (|theta| - M)/eps*)``, then the result is clamped to ``M + eps*``."""
    excess = np.abs(theta) - bound
    outward = (excess > 0.0) & (theta * rate > 0.0)
    rate = np.where(outward, rate * (1.0 - np.minimum(excess / layer, 1.0)), rate)
    step = theta + dt * rate
    limit = bound + layer
    return np.clip(step, -limit, limit), outward | (np.abs(step) > limit)


@dataclass
class NumpyController:
    """The adaptive controller's step (docs/design.md sections 3-4) in vectorised numpy, for one shared rule base.

    It is the comparison of the benchmark: what a careful user without this library would write, with the same
    arithmetic as ``nfcore``'s step so that both give the same ``u`` and parameters to rounding. The supervisor is
    the symmetric-positive-definite one, the projection the component-wise one.

    ``degrees(x) -> (k, labels)`` gives the label degrees of the ``k`` inputs; the firing strengths are their
    tensor product, the first input's label varying fastest, as :class:`~neurofuzzy.GridRuleBase` orders rules.
    """

    degrees: Callable[[Array], Array]
    alpha: Array
    riccati: Array
    gain_centres: Array
    gain_spreads: Array
    gain_credits: Array
    bound_centres: float
    bound_spreads: float
    bound_credits: float
    boundary_layer: float
    deadzone: float
    delta: float
    symmetric: bool
    adapt_spreads: bool
    theta_c: Array
    theta_a: Array
    omega: Array
    frozen: bool = False
    _upper: NDArray[np.bool_] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        n = self.alpha.shape[0]
        # The symmetric variant counts a projected pair (i, j), (j, i) once, as nfcore does.
        self._upper = np.triu(np.ones((n, n), dtype=bool)) if self.symmetric else np.ones((n, n), dtype=bool)

    def parameters(self) -> dict[str, Array]:
        """Copies of ``theta_c`` ``(n, m)``, ``theta_a`` ``(n, m)`` and ``omega`` ``(n, n, m)``."""
        return {"theta_c": self.theta_c.copy(), "theta_a": self.theta_a.copy(), "omega": self.omega.copy()}

    def set_parameters(self, theta_c: Array, theta_a: Array, omega: Array) -> None:
        """Replaces the parameters (copies)."""
        self.theta_c, self.theta_a, self.omega = theta_c.copy(), theta_a.copy(), omega.copy()

    def strengths(self, x: Array) -> Array:
        """Layer 2: the firing strengths ``a`` ``(m,)``, the product of one label degree per input."""
        mu = self.degrees(x)
        a: Array = mu[0]
        for row in mu[1:]:
            a = np.multiply.outer(row, a).ravel()
        return a

    def _law(self, x: Array, reference: Array) -> tuple[Array, Array, Array, Optional[Array], bool]:
        """Layers 1-4: e, a, s, f-hat, G-hat, the supervisor and u (32). Returns (u, e, a, s, supervised)."""
        n, p = self.alpha.shape
        e = x.reshape(n, p) - reference[:, :p]
        a = self.strengths(x)
        f_hat = self.theta_c @ a
        s = None
        if self.adapt_spreads or self.theta_a.any():
            s = np.sqrt(a * (1.0 - a))
            f_hat = f_hat - self.theta_a @ s
        g_hat = self.omega @ a + np.eye(n)
        r = reference[:, p] - np.sum(self.alpha * e, axis=1)
        # The supervisor: the symmetric part's eigenvalues at or above delta.
        supervised = False
        if n == 1:
            if g_hat[0, 0] < self.delta:
                g_hat[0, 0] = self.delta
                supervised = True
        else:
            lam, vectors = np.linalg.eigh(0.5 * (g_hat + g_hat.T))
            if lam[0] < self.delta:
                g_hat = (vectors * np.maximum(lam, self.delta)) @ vectors.T
                supervised = True
        u = np.linalg.solve(g_hat, f_hat + r)
        return u, e, a, s, supervised

    def evaluate(self, x: Array, reference: Array) -> Array:
        """The control ``u`` of (32) with the current parameters, no adaptation."""
        return self._law(x, reference)[0]

    def step(self, x: Array, reference: Array, dt: float) -> NumpyStep:
        """One control step and one forward-Euler step of the adaptation law (34)-(39)."""
        u, e, a, s, supervised = self._law(x, reference)
        pe = np.einsum("ijk,ik->ij", self.riccati, e)
        sigma = pe[:, -1]
        lyapunov = 0.5 * float(np.sum(e * pe))
        in_deadzone = bool(sigma @ sigma <= self.deadzone * self.deadzone)
        adapted = not in_deadzone and not self.frozen
        projected = 0
        if adapted:
            column = sigma[:, np.newaxis]
            self.theta_c, hit = _project(
                self.theta_c, -self.gain_centres[:, np.newaxis] * a * column, self.bound_centres,
                self.boundary_layer, dt,
            )
            projected += int(hit.sum())
            if self.adapt_spreads and s is not None:
                self.theta_a, hit = _project(
                    self.theta_a, self.gain_spreads[:, np.newaxis] * s * column, self.bound_spreads,
                    self.boundary_layer, dt,
                )
                projected += int(hit.sum())
            # The rate of omega_ij is gamma_ij a u_j sigma_i; (39) averages the pair (i, j), (j, i).
            rate = self.gain_credits[:, :, np.newaxis] * a * u[np.newaxis, :, np.newaxis] * sigma[:, np.newaxis, np.newaxis]
            if self.symmetric:
                rate = (rate + rate.transpose(1, 0, 2)) * 0.5
            self.omega, hit = _project(self.omega, rate, self.bound_credits, self.boundary_layer, dt)
            projected += int(hit[self._upper].sum())
        return NumpyStep(u, sigma, in_deadzone, adapted, projected, supervised, lyapunov)


def blocks(parameters: Parameters) -> dict[str, Array]:
    """The learned blocks of ``parameters`` by name, as the twin takes them."""
    return {"theta_c": parameters.theta_c, "theta_a": parameters.theta_a, "omega": parameters.omega}


def twin(controller: Controller, degrees: Callable[[Array], Array]) -> NumpyController:
    """The numpy twin of ``controller``: its design's values and its current parameters, the labels' degrees given.

    Only the values are read from the design; every equation of the step is the twin's own.

    Parameters
    ----------
    controller : Controller
        The controller to mirror (the SPD supervisor and the component-wise projection, one shared rule base).
    degrees : callable
        ``degrees(x) -> (inputs, labels)``: the label degrees of every input, typed in numpy.
    """
    design = controller.design
    assert design.supervisor["kind"] == "spd" and design.projection == "componentwise"
    gains, bounds = design.gains, design.bounds
    return NumpyController(
        degrees=degrees,
        alpha=np.asarray(design.alpha),
        riccati=np.asarray(design.riccati),
        gain_centres=np.asarray(gains["centres"]),
        gain_spreads=np.asarray(gains["spreads"]),
        gain_credits=np.asarray(gains["credits"]),
        bound_centres=float(bounds["centres"]),
        bound_spreads=float(bounds["spreads"]),
        bound_credits=float(bounds["credits"]),
        boundary_layer=float(bounds["boundary_layer"]),
        deadzone=float(design.deadzone),
        delta=float(design.supervisor["delta"]),
        symmetric=bool(design.symmetric),
        adapt_spreads=bool(design.adapt_spreads),
        frozen=controller.frozen,
        **blocks(controller.parameters),
    )


def numpy_pendulum(controller: Controller) -> NumpyController:
    """The numpy twin of :func:`neurofuzzy.paper.pendulum_controller`: five TYPE III (b = 2) labels per state.

    Parameters
    ----------
    controller : Controller
        The pendulum's controller.
    """
    spread = math.pi / 12
    centres = np.array([[-2.0, -1.0, 0.0, 1.0, 2.0]]) * spread
    return twin(controller, _type_iii_degrees(centres, np.full((1, 5), spread)))


def numpy_robot(controller: Controller) -> NumpyController:
    """The numpy twin of :func:`neurofuzzy.paper.robot_controller`: NB, NS, PS, PB on each state.

    Parameters
    ----------
    controller : Controller
        The robot's controller.
    """
    return twin(controller, _robot_degrees)
