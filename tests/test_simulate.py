"""The closed-loop simulator: RK4 with zero-order hold, references, the result object and its figures."""

from __future__ import annotations

import doctest
import math
from types import ModuleType

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from numpy.typing import NDArray

from neurofuzzy import paper, plants, plot, reference
from neurofuzzy.paper import pendulum_controller
from neurofuzzy.plants import InvertedPendulum, Plant, TwoLinkRobot, rk4_step
from neurofuzzy.reference import Sinusoid, Sinusoids, pendulum_reference, robot_reference
from neurofuzzy.simulate import SUMMARY_KEYS, SimulationResult, simulate


class Oscillator:
    """y'' = -y + u, written by a user: no ``step``, so the simulator integrates it by RK4."""

    n_states, n_inputs, relative_degree = 2, 1, 2

    def derivative(self, t: float, x: NDArray[np.float64], u: NDArray[np.float64]) -> list[float]:
        return [x[1], -x[0] + u[0]]


class PythonPendulum:
    """The pendulum (57) typed in again in Python, with the docs/design.md section 5 constants."""

    n_states, n_inputs, relative_degree = 2, 1, 2

    def derivative(self, t: float, x: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
        g, mc, m, l = 9.8, 1.0, 0.1, 0.5
        s, c = math.sin(x[0]), math.cos(x[0])
        den = l * (4.0 / 3.0 - m * c * c / (mc + m))
        f = (g * s - m * l * x[1] ** 2 * c * s / (mc + m)) / den
        return np.array([x[1], f + c / (mc + m) / den * u[0] + 0.5 * math.sin(t)])


class Hold:
    """A controller that holds a constant input and reports nothing else."""

    def __init__(self, u: float) -> None:
        self.u = np.array([u])

    def step(self, x: NDArray[np.float64], reference: NDArray[np.float64], dt: float) -> Hold:
        return self


@pytest.mark.parametrize("module", [plants, reference, paper], ids=lambda m: m.__name__)
def test_docstring_examples_run(module: ModuleType) -> None:
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_the_protocol_admits_user_and_rust_plants() -> None:
    assert isinstance(Oscillator(), Plant)
    assert isinstance(InvertedPendulum(), Plant)
    assert isinstance(TwoLinkRobot(), Plant)


def test_rk4_is_fourth_order_on_the_oscillator() -> None:
    # y'' = -y from (1, 0): y = cos t. The global error of RK4 falls as dt^4: halving dt divides it by about 16.
    def error(dt: float) -> float:
        x = np.array([1.0, 0.0])
        for k in range(round(2.0 / dt)):
            x = rk4_step(Oscillator(), k * dt, x, [0.0], dt)
        return abs(x[0] - math.cos(2.0))

    ratio = error(0.1) / error(0.05)
    assert 14.0 < ratio < 18.0, ratio


def test_rk4_uses_the_plants_own_step() -> None:
    plant = InvertedPendulum()
    x = np.array([0.1, -0.2])
    assert np.array_equal(rk4_step(plant, 0.3, x, [1.5], 1e-3), plant.step(0.3, x, np.array([1.5]), 1e-3))
    # The same RK4 on the Python pendulum agrees with the Rust step to rounding.
    assert np.allclose(rk4_step(PythonPendulum(), 0.3, x, [1.5], 1e-3), plant.step(0.3, x, [1.5], 1e-3), atol=1e-14)


def test_sinusoid_derivatives_match_central_differences() -> None:
    ref = Sinusoids([[Sinusoid(0.7, -0.2, 1.3), Sinusoid(0.0, 0.4, 0.25)], [Sinusoid(-1.1, 0.5, 3.0)]], order=3)
    h = 1e-5
    for t in np.linspace(-2.0, 3.0, 11):
        numeric = (ref(t + h)[:, :-1] - ref(t - h)[:, :-1]) / (2 * h)
        # Central-difference error h^2/6 |y'''| <= 1e-10 * 27 * 1.5 / 6, rounding 1e-16 / h.
        assert np.allclose(numeric, ref(t)[:, 1:], atol=1e-7)


def test_python_references_equal_the_rust_plants_references() -> None:
    pairs = ((pendulum_reference(), InvertedPendulum().reference), (robot_reference(), TwoLinkRobot().reference))
    for python, rust in pairs:
        for t in np.linspace(0.0, 20.0, 41):
            assert np.allclose(python(t), rust(t), rtol=0, atol=1e-12)


def test_the_result_unpacks_and_has_one_row_per_step() -> None:
    result = simulate(Oscillator(), Hold(1.0), pendulum_reference(), t_end=0.5, dt=0.01, x0=[0.0, 0.0])
    t, y = result
    assert isinstance(result, SimulationResult) and result.t_end == pytest.approx(0.5)
    assert len(result) == 50 and t.shape == (50,) and y.shape == (50, 1)
    assert np.array_equal(t, np.arange(50) * 0.01)
    # y'' = -y + 1 from rest: y = 1 - cos t, recorded before each step.
    assert np.allclose(y[:, 0], 1.0 - np.cos(t), atol=1e-9)
    assert np.allclose(result.x_final, [1.0 - math.cos(0.5), math.sin(0.5)], atol=1e-9)
    assert np.array_equal(result.e, result.y - result.y_d)
    # A controller that reports only u leaves the rest unrecorded.
    assert np.isnan(result.sigma).all() and np.isnan(result.parameter_norms).all()
    assert result.summary()["supervisor_interventions"] == 0


def test_simulate_drives_the_controller_on_a_user_written_plant() -> None:
    # The paper's pendulum controller on the pendulum written in Python, integrated by RK4 in Python. The Python RK4
    # does the Rust one's operations in the same order, so the run follows the Rust pendulum's run to 1e-12 rad
    # (in practice bit for bit) and tracks as it does: tail RMS below 0.08 rad, as in tests/test_paper.py.
    x0 = [-math.pi / 60, 0.0]
    python = simulate(PythonPendulum(), pendulum_controller(seed=0), pendulum_reference(), 20.0, 1e-3, x0, False)
    rust = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=20.0, dt=1e-3, progress=False)
    assert np.allclose(python.y, rust.y, rtol=0, atol=1e-12)
    assert python.summary()["rms_error_last_5s"][0] < 0.08 < abs(python.e[0, 0])
    assert np.isfinite(python.parameter_norms).all() and np.isfinite(python.lyapunov).all()


def test_summary_has_every_key_and_agrees_with_the_arrays() -> None:
    result = simulate(InvertedPendulum(), pendulum_controller(seed=1), t_end=6.0, dt=1e-3, progress=False)
    summary = result.summary()
    assert tuple(summary) == SUMMARY_KEYS
    tail = result.t >= 1.0
    assert summary["rms_error_last_5s"][0] == pytest.approx(math.sqrt(np.mean(result.e[tail, 0] ** 2)))
    assert summary["max_error"][0] == pytest.approx(np.abs(result.e).max())
    assert summary["peak_u"][0] == pytest.approx(np.abs(result.u).max())
    assert summary["deadzone_fraction"] == pytest.approx(result.in_deadzone.mean())
    assert 0.0 < summary["deadzone_fraction"] < 1.0
    assert summary["wall_time_s"] > 0.0
    assert np.all(np.diff(result.supervisor) >= 0)


def test_the_result_plots_under_agg() -> None:
    result = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=0.5, dt=1e-3, progress=False)
    fig, axes = result.plot(title="pendulum")
    assert axes.shape == (5, 1)
    assert len(axes[0, 0].get_lines()) == 2  # y and y_d
    for figure in (
        plot.figure_10(result, result),
        plot.figure_12({"a": result, "b": result}),
        plot.parameter_norms({"a": result}),
        plot.deadzone_activity({"a": result, "b": result}),
    ):
        assert figure[0].axes


def test_progress_bar_only_when_asked_or_slow(capsys: pytest.CaptureFixture[str]) -> None:
    simulate(Oscillator(), Hold(0.0), pendulum_reference(), 0.1, 1e-3, x0=[0.0, 0.0], progress=False)
    assert capsys.readouterr().err == ""
    simulate(Oscillator(), Hold(0.0), pendulum_reference(), 0.1, 1e-3, x0=[0.0, 0.0])
    assert capsys.readouterr().err == ""  # a short run does not get one
    simulate(Oscillator(), Hold(0.0), pendulum_reference(), 3.0, 1e-3, x0=[0.0, 0.0], progress=True)
    assert "step" in capsys.readouterr().err


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="dt"):
        simulate(Oscillator(), Hold(0.0), pendulum_reference(), 1.0, 0.0, x0=[0.0, 0.0])
    with pytest.raises(ValueError, match="t_end"):
        simulate(Oscillator(), Hold(0.0), pendulum_reference(), -1.0, 1e-3, x0=[0.0, 0.0])
    with pytest.raises(ValueError, match="x0"):
        simulate(Oscillator(), Hold(0.0), pendulum_reference(), 1.0, 1e-3, x0=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="reference"):
        simulate(Oscillator(), Hold(0.0), None, 1.0, 1e-3, x0=[0.0, 0.0])


def test_controller_errors_pass_through_with_the_time() -> None:
    class Failing(Hold):
        def step(self, x: NDArray[np.float64], reference: NDArray[np.float64], dt: float) -> Hold:
            if reference[0, 0] > 0.2:
                raise ArithmeticError("diverged")
            return self

    with pytest.raises(ArithmeticError, match="diverged") as caught:
        simulate(Oscillator(), Failing(0.0), pendulum_reference(), 2.0, 1e-3, x0=[0.0, 0.0])
    if hasattr(caught.value, "__notes__"):
        assert "in simulate at t =" in caught.value.__notes__[0]

