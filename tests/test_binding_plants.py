"""The plant bindings: energy conservation of the robot under RK4, the pendulum against (57) in numpy."""

from __future__ import annotations

import math
from typing import Any
import pickle

import numpy as np
import pytest

import neurofuzzy as nf


def test_robot_conserves_kinetic_energy_without_gravity_friction_and_disturbance() -> None:
    robot = nf.TwoLinkRobot(friction=False, disturbance=False, gravity=False)
    x = np.array([-1.5, 1.0, -1.2, -0.5])
    start = robot.kinetic_energy(x)
    worst = 0.0
    dt = 1e-3
    for k in range(5000):  # 5 s at 1 ms
        x = robot.step(k * dt, x, np.zeros(2), dt)
        worst = max(worst, abs(robot.kinetic_energy(x) - start))
    assert worst <= 1e-9 * start
    assert robot.potential_energy(x) == 0.0 and robot.energy(x) == robot.kinetic_energy(x)
    # The arm moved: the test is not trivially satisfied by a state that stands still.
    assert abs(x[0] + 1.5) > 1.0


def test_robot_with_gravity_conserves_total_energy_and_gravity_does_work() -> None:
    robot = nf.TwoLinkRobot(friction=False, disturbance=False)
    x = robot.initial_state()
    start = robot.energy(x)
    for k in range(2000):
        x = robot.step(k * 1e-3, x, np.zeros(2), 1e-3)
    assert abs(robot.energy(x) - start) <= 1e-9 * abs(start)
    assert robot.kinetic_energy(x) > 1.0


def test_robot_decomposition_and_nominal_model(rng: np.random.Generator) -> None:
    robot = nf.TwoLinkRobot()
    for _ in range(10):
        x, u, t = rng.normal(size=4), rng.normal(size=2), float(rng.uniform(0, 10))
        dx = robot.derivative(t, x, u)
        np.testing.assert_allclose(dx[[0, 2]], x[[1, 3]], rtol=0, atol=0)
        affine = robot.drift(x) + robot.gain(x) @ u + robot.disturbance(t, x)
        np.testing.assert_allclose(dx[[1, 3]], affine, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(robot.gain(x) @ robot.inertia(x[[0, 2]]), np.eye(2), atol=1e-13)
    nominal = nf.TwoLinkRobot.nominal()
    assert nominal.inertia([0.0, 0.0])[1, 1] == pytest.approx(6.30 * 0.8**2 + 5.1, rel=1e-14)
    ref = robot.reference(1.0)
    assert ref.shape == (2, 3)
    w = 0.5 * math.pi
    assert ref[0].tolist() == pytest.approx([math.pi / 12 * math.sin(w), math.pi / 12 * w * math.cos(w),
                                             -math.pi / 12 * w * w * math.sin(w)], rel=1e-14)
    assert repr(pickle.loads(pickle.dumps(robot))) == repr(robot)
    assert (robot.states, robot.subsystems, robot.order) == (4, 2, 2)


def pendulum_57(t: float, x: np.ndarray, u: float) -> np.ndarray:
    """(57) typed in from the paper with g = 9.8, m_c = 1, m = 0.1, l = 0.5 and v = 0.5 sin t."""
    g, mc, m, l = 9.8, 1.0, 0.1, 0.5
    x1, x2 = x
    den = l * (4.0 / 3.0 - m * math.cos(x1) ** 2 / (mc + m))
    f = (g * math.sin(x1) - m * l * x2**2 * math.cos(x1) * math.sin(x1) / (mc + m)) / den
    gain = (math.cos(x1) / (mc + m)) / den
    return np.array([x2, f + gain * u + 0.5 * math.sin(t)])


def test_pendulum_derivative_matches_equation_57(rng: np.random.Generator) -> None:
    pendulum = nf.InvertedPendulum()
    for _ in range(50):
        x, u, t = rng.uniform(-1.5, 1.5, size=2), float(rng.normal(scale=10)), float(rng.uniform(0, 20))
        np.testing.assert_allclose(pendulum.derivative(t, x, [u]), pendulum_57(t, x, u), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(pendulum.drift(x) + pendulum.gain(x)[0] * u + pendulum.disturbance(t, x),
                                   pendulum_57(t, x, u)[1:], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(pendulum.initial_state(), [-math.pi / 60, 0.0])
    t = 0.7
    expected = [math.pi / 15 * math.sin(t) + math.pi / 30 * math.cos(t),
                math.pi / 15 * math.cos(t) - math.pi / 30 * math.sin(t),
                -(math.pi / 15 * math.sin(t) + math.pi / 30 * math.cos(t))]
    np.testing.assert_allclose(pendulum.reference(t), [expected], rtol=1e-14)


def test_pendulum_rk4_step_is_fourth_order() -> None:
    pendulum = nf.InvertedPendulum()
    x0 = np.array([0.2, -0.3])

    def run(dt: float) -> np.ndarray:
        x = x0
        for k in range(round(0.5 / dt)):
            x = pendulum.step(k * dt, x, [1.0], dt)
        return x

    exact = run(1e-4)
    coarse, fine = np.abs(run(0.02) - exact).max(), np.abs(run(0.01) - exact).max()
    assert 12 < coarse / fine < 20  # 2^4 = 16


def test_plant_arguments_are_checked() -> None:
    pendulum = nf.InvertedPendulum()
    with pytest.raises(nf.DimensionError, match="`x` has shape \\(3,\\), needs shape \\(2,\\)"):
        pendulum.derivative(0.0, [0.0, 0.0, 0.0], [0.0])
    with pytest.raises(nf.DimensionError, match="`u`"):
        nf.TwoLinkRobot().step(0.0, np.zeros(4), [0.0], 1e-3)
    with pytest.raises(nf.DesignError, match="dt"):
        pendulum.step(0.0, [0.0, 0.0], [0.0], 0.0)
    with pytest.raises(nf.NonFiniteError):
        pendulum.step(float("nan"), [0.0, 0.0], [0.0], 1e-3)
    with pytest.raises(nf.DesignError, match="cart_mass"):
        nf.InvertedPendulum(cart_mass=0.0)
    with pytest.raises(nf.DesignError, match="m2"):
        nf.TwoLinkRobot(m2=-1.0)
    assert repr(pickle.loads(pickle.dumps(pendulum))) == repr(pendulum)


@pytest.mark.parametrize(
    ("call", "error", "name"),
    [
        (lambda: nf.InvertedPendulum().step(0.0, [math.nan, 0.0], [0.0], 1e-3), nf.NonFiniteError, "x"),
        (lambda: nf.InvertedPendulum().step(0.0, [0.0, math.inf], [0.0], 1e-3), nf.NonFiniteError, "x"),
        (lambda: nf.InvertedPendulum().step(0.0, [0.1, 0.0], [math.nan], 1e-3), nf.NonFiniteError, "u"),
        (lambda: nf.InvertedPendulum().step(0.0, [0.1, 0.0], [1e200], 1e-3), nf.DesignError, "u"),
        (lambda: nf.InvertedPendulum().derivative(0.0, [0.1, 0.0], [1e200]), nf.DesignError, "u"),
        (lambda: nf.TwoLinkRobot().derivative(0.0, [1e300, 0.0, 0.0, 0.0], [0.0, 0.0]), nf.DesignError, "x"),
        (lambda: nf.TwoLinkRobot().gain([0.0, 0.0, math.nan, 0.0]), nf.NonFiniteError, "x"),
        (lambda: nf.InvertedPendulum(half_length=5e-324), nf.DesignError, "half_length"),
        (lambda: nf.TwoLinkRobot(m2=1e308), nf.DesignError, "m2"),
        (lambda: nf.TwoLinkRobot(j1=math.inf), nf.NonFiniteError, "j1"),
        (lambda: nf.InvertedPendulum().with_payload(0.0), nf.DesignError, "payload"),
        (lambda: nf.TwoLinkRobot().perturbed(masses=1e6), nf.DesignError, "masses"),
        (lambda: nf.InvertedPendulum().perturbed(friction=2.0), nf.DesignError, "friction"),
    ],
)
def test_plants_are_finite_in_finite_out(call: Any, error: type[Exception], name: str) -> None:
    # Each of these used to return NaN or infinity silently; now each raises, naming the argument.
    with pytest.raises(error, match=f"`{name}`"):
        call()


def test_every_result_within_the_ranges_is_finite(rng: np.random.Generator) -> None:
    # States up to 1e6, inputs up to 1e9 in magnitude, extreme but valid parameters: finite results.
    plants = [
        nf.InvertedPendulum(g=1e3, cart_mass=1e-6, pole_mass=1e6, half_length=1e-6, disturbance_amplitude=1e6),
        nf.TwoLinkRobot(l1=1e6, l2=2e-6, j1=1e-6, j2=1e6, m1=1e-6, m2=1e6, g=1e3),
    ]
    for plant in plants:
        for _ in range(200):
            x = rng.choice([-1e6, 1e6, 0.0, 1.0], size=plant.states) * rng.uniform(0, 1, size=plant.states)
            u = rng.choice([-1e9, 1e9, 0.0], size=plant.subsystems)
            try:
                after = plant.step(float(rng.uniform(0, 1e6)), x, u, 1e-3)
            except (nf.DesignError, nf.NonFiniteError) as error:
                # A step may leave the range the next one accepts (or, at extreme robots, cancel in det M):
                # named, never a NaN or an infinity returned.
                assert "`x after the step`" in str(error)
            else:
                assert np.abs(after).max() <= 1e6


def test_perturbations_and_payloads_scale_the_parameters() -> None:
    robot = nf.TwoLinkRobot().perturbed(masses=2.0, inertias=0.5)
    base = nf.TwoLinkRobot()
    # M22 = m2 r2^2 + J2 at any angle.
    assert robot.inertia([0.0, 0.0])[1, 1] == pytest.approx(2 * 6.35 * 0.8**2 + 0.5 * 5.0, rel=1e-14)
    loaded = base.with_payload(3.0)
    assert loaded.inertia([0.0, 0.0])[1, 1] == pytest.approx(3 * 6.35 * 0.8**2 + 5.0, rel=1e-14)
    pendulum = nf.InvertedPendulum().with_payload(2.0)
    assert pendulum.pole_mass == pytest.approx(0.2) and pendulum.cart_mass == 1.0
    assert nf.InvertedPendulum().perturbed(lengths=2.0).half_length == 1.0
    assert repr(pickle.loads(pickle.dumps(loaded))) == repr(loaded)


def test_the_reference_terms_give_the_reference() -> None:
    for plant in (nf.InvertedPendulum(), nf.TwoLinkRobot()):
        terms = plant.reference_terms()
        for t in (0.0, 0.37, 5.2):
            y = [sum(a * math.sin(w * t) + b * math.cos(w * t) for a, b, w in output) for output in terms]
            np.testing.assert_allclose(plant.reference(t)[:, 0], y, rtol=0, atol=1e-15)
