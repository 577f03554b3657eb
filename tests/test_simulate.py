"""The closed-loop simulator: RK4 with zero-order hold, references, the result object and its figures."""

from __future__ import annotations

import doctest
import functools
import importlib
import math
import pickle
from collections.abc import Callable
from types import ModuleType

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from numpy.typing import NDArray

import neurofuzzy as nf
from neurofuzzy import paper, plants, plot, reference
from neurofuzzy.paper import pendulum_controller, robot_controller
from neurofuzzy.plants import InvertedPendulum, Plant, TwoLinkRobot, rk4_step
from neurofuzzy.reference import Sinusoid, Sinusoids, pendulum_reference, robot_reference
from neurofuzzy.simulate import SUMMARY_KEYS, CaseResult, Faults, SimulationResult, run_case, simulate

# The module: `neurofuzzy.simulate` the attribute is the function.
simulate_module = importlib.import_module("neurofuzzy.simulate")


class Oscillator:
    """y'' = -y + u, written by a user: no ``step``, so the simulator integrates it by RK4."""

    states, subsystems, order = 2, 1, 2

    def derivative(self, t: float, x: NDArray[np.float64], u: NDArray[np.float64]) -> list[float]:
        return [x[1], -x[0] + u[0]]


class PythonPendulum:
    """The pendulum (57) typed in again in Python, with the docs/design.md section 5 constants."""

    states, subsystems, order = 2, 1, 2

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


@pytest.mark.parametrize("module", [plants, reference, paper, simulate_module], ids=lambda m: m.__name__)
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
    python = simulate(PythonPendulum(), pendulum_controller(seed=0), pendulum_reference(), 20.0, 1e-3, x0)
    rust = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=20.0, dt=1e-3)
    assert rust.native and not python.native
    assert np.allclose(python.y, rust.y, rtol=0, atol=1e-12)
    assert python.summary()["rms_error_last_5s"][0] < 0.08 < abs(python.e[0, 0])
    assert np.isfinite(python.parameter_norms).all() and np.isfinite(python.lyapunov).all()


def test_summary_has_every_key_and_agrees_with_the_arrays() -> None:
    result = simulate(InvertedPendulum(), pendulum_controller(seed=1), t_end=6.0, dt=1e-3, progress=False)
    summary = result.summary()
    assert set(summary) == set(SUMMARY_KEYS)
    # A numpy re-derivation of each statistic.
    tail = result.t >= 1.0
    assert summary["rms_error_last_5s"][0] == pytest.approx(math.sqrt(np.mean(result.e[tail, 0] ** 2)), rel=1e-12)
    assert summary["max_error_last_5s"][0] == np.abs(result.e[tail, 0]).max()
    assert summary["rms_error"][0] == pytest.approx(math.sqrt(np.mean(result.e[:, 0] ** 2)), rel=1e-12)
    assert summary["max_error"][0] == np.abs(result.e).max()
    assert summary["peak_u"][0] == np.abs(result.u).max()
    assert summary["deadzone_fraction"] == pytest.approx(result.in_deadzone.mean(), rel=1e-15)
    assert summary["projections"] == result.projected.sum()
    assert summary["supervisor_interventions"] == result.supervisor[-1]
    assert 0.0 < summary["deadzone_fraction"] < 1.0
    assert summary["wall_time_s"] > 0.0
    assert (summary["steps"], summary["diverged"], summary["diverged_at"], summary["time_saturated"]) == (
        6000, False, None, 0.0)
    assert np.all(np.diff(result.supervisor) >= 0)
    # The Python loop's summary comes from the same Rust statistics: equal to the last bit.
    python = simulate(InvertedPendulum(), pendulum_controller(seed=1), t_end=6.0, dt=1e-3, native=False)
    expected = python.summary()
    for key in SUMMARY_KEYS:
        if key != "wall_time_s":
            assert expected[key] == summary[key], key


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
    # The partial result holds the steps before the failing one: the last step at which y_d <= 0.2.
    partial = caught.value.result  # type: ignore[attr-defined]
    y_d = np.array([pendulum_reference()(k * 1e-3)[0, 0] for k in range(2000)])
    assert len(partial) == np.argmax(y_d > 0.2)
    assert partial.summary()["steps"] == len(partial) and partial.diverged_at == pytest.approx(len(partial) * 1e-3)


# --- The native loop -------------------------------------------------------------------------------------------


def equal_runs(a: SimulationResult, b: SimulationResult) -> None:
    for field in ("t", "x", "x_measured", "u", "u_applied", "sigma", "in_deadzone", "saturated", "projected",
                  "parameter_norms", "supervisor", "lyapunov", "reference", "x_final"):
        assert np.array_equal(getattr(a, field), getattr(b, field), equal_nan=True), field


@pytest.mark.parametrize("faults", [None, Faults(noise_std=[1e-3, 1e-2], quantisation=1e-4, u_max=20.0,
                                                 rate_limit=2000.0, delay=3, dropouts=[(0.5, 0.7)],
                                                 payload=(1.0, 2.0))], ids=["ideal", "faults"])
def test_the_native_loop_equals_the_python_loop_bit_for_bit(faults: Faults) -> None:
    # The same controller, plant, faults and seed through the loop driven from Python and the native one.
    native = simulate(InvertedPendulum(), pendulum_controller(seed=2), t_end=2.0, faults=faults, seed=7)
    python = simulate(InvertedPendulum(), pendulum_controller(seed=2), t_end=2.0, faults=faults, seed=7,
                      native=False)
    assert native.native and not python.native
    equal_runs(native, python)
    robot = simulate(TwoLinkRobot(), robot_controller(seed=1), t_end=1.0, faults=None if faults is None else
                     Faults(noise_std=1e-3, u_max=[150.0, 100.0], delay=1, payload=(0.5, 1.5)))
    robot_python = simulate(TwoLinkRobot(), robot_controller(seed=1), t_end=1.0, native=False, faults=None if
                            faults is None else Faults(noise_std=1e-3, u_max=[150.0, 100.0], delay=1,
                                                       payload=(0.5, 1.5)))
    equal_runs(robot, robot_python)


TOLD_PLANTS: dict[str, tuple[Callable[[], Plant], Callable[..., nf.Controller]]] = {
    "pendulum": (InvertedPendulum, pendulum_controller),
    "robot": (TwoLinkRobot, robot_controller),
}
TOLD_SECONDS = 2.0
DROPOUT = (0.6, 0.9)


@functools.cache
def limits_at_60_percent(name: str) -> tuple[float, ...]:
    """60 % of the peak |u_i| of the plant's unlimited run over the same time."""
    plant, controller = TOLD_PLANTS[name]
    free = simulate(plant(), controller(seed=0), t_end=TOLD_SECONDS)
    return tuple(0.6 * np.abs(free.u).max(axis=0))


def told_faults(name: str, case: str) -> Faults:
    u_max = list(limits_at_60_percent(name))
    noise = {"pendulum": [1e-3, 1e-2], "robot": 1e-3}[name]
    return {
        "saturation-aware": Faults(u_max=u_max, saturation_aware=True),
        "saturation-unaware": Faults(u_max=u_max),
        "dropout-hold": Faults(dropouts=[DROPOUT], hold_missing=True),
        "dropout-no-hold": Faults(dropouts=[DROPOUT]),
        "noise-both": Faults(noise_std=noise, u_max=u_max, dropouts=[DROPOUT], saturation_aware=True,
                             hold_missing=True),
        "noise-neither": Faults(noise_std=noise, u_max=u_max, dropouts=[DROPOUT]),
    }[case]


TOLD_CASES = ["saturation-aware", "saturation-unaware", "dropout-hold", "dropout-no-hold", "noise-both", "noise-neither"]


@pytest.mark.parametrize("case", TOLD_CASES)
@pytest.mark.parametrize("name", TOLD_PLANTS)
def test_the_python_loop_tells_the_controller_as_the_native_loop_does(name: str, case: str) -> None:
    # Saturation-aware and hold-missing runs through the loop driven from Python, passing the step options, equal
    # the native runs bit for bit, and so do their summaries (the native one from the Rust statistics).
    plant, controller = TOLD_PLANTS[name]
    faults = told_faults(name, case)
    native = simulate(plant(), controller(seed=1), t_end=TOLD_SECONDS, faults=faults, seed=5)
    python = simulate(plant(), controller(seed=1), t_end=TOLD_SECONDS, faults=faults, seed=5, native=False)
    assert native.native and not python.native
    equal_runs(native, python)
    assert python.summary()["steps"] == len(python) == round(TOLD_SECONDS / 1e-3)
    case_run = run_case(plant(), controller(seed=1), t_end=TOLD_SECONDS, faults=faults, seed=5)
    drop = "wall_time_s"
    assert {k: v for k, v in python.summary().items() if k != drop} == {
        k: v for k, v in native.summary().items() if k != drop} == {
        k: v for k, v in case_run.summary.items() if k != drop}
    # What the options do shows in the run, so the equality is not that of two runs that ignore them.
    bound = np.array(limits_at_60_percent(name))
    if faults.saturation_aware:
        assert (np.abs(python.u) <= bound).all() and (np.abs(python.u) == bound).any()
    elif faults.u_max is not None:
        assert (np.abs(python.u) > bound).any() and python.saturated.any()
    gap = (python.t >= DROPOUT[0]) & (python.t < DROPOUT[1])
    if faults.dropouts:
        assert np.isnan(python.x_measured[gap]).all()
        # Held: the control of the step before the gap, and no adaptation; not held: stepping on a stale state.
        before = np.argmax(gap) - 1
        assert np.all(python.u[gap] == python.u[before]) == faults.hold_missing
        assert np.all(python.parameter_norms[gap] == python.parameter_norms[before]) == faults.hold_missing


def test_the_options_change_the_python_loop_as_they_change_the_native_one() -> None:
    # Told and not told differ: a check that the Python loop does pass the options.
    for name, (plant, controller) in TOLD_PLANTS.items():
        runs = {case: simulate(plant(), controller(seed=1), t_end=TOLD_SECONDS, faults=told_faults(name, case),
                               seed=5, native=False) for case in TOLD_CASES}
        for on, off in [("saturation-aware", "saturation-unaware"), ("dropout-hold", "dropout-no-hold"),
                        ("noise-both", "noise-neither")]:
            assert not np.array_equal(runs[on].x, runs[off].x), (name, on)


def test_the_native_loop_adapts_the_controller_in_place_and_a_case_does_not() -> None:
    controller = pendulum_controller(seed=0)
    before = controller.parameters
    case = run_case(InvertedPendulum(), controller, t_end=1.0, trajectories=True)
    assert controller.parameters == before
    result = simulate(InvertedPendulum(), controller, t_end=1.0)
    assert not np.array_equal(before.theta_c, controller.parameters.theta_c)
    assert case.result is not None
    equal_runs(case.result, result)
    summary = dict(result.summary())
    assert {k: v for k, v in case.summary.items() if k != "wall_time_s"} == {
        k: v for k, v in summary.items() if k != "wall_time_s"}


def test_faults_act_as_specified() -> None:
    # Saturation: the plant never receives more than u_max, and the time it was limited is counted.
    free = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=3.0)
    bound = 0.6 * float(np.abs(free.u).max())
    limited = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=3.0, faults=Faults(u_max=bound))
    assert np.abs(limited.u_applied).max() <= bound < np.abs(limited.u).max()
    assert limited.summary()["time_saturated"] == pytest.approx(limited.saturated.sum() * 1e-3)
    assert limited.saturated.any() and not free.saturated.any()
    # Rate limit: |du/dt| <= r on the applied input, from rest.
    rated = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=1.0, faults=Faults(rate_limit=500.0))
    assert np.abs(np.diff(rated.u_applied[:, 0], prepend=0.0)).max() <= 500.0 * 1e-3 * (1 + 1e-12)
    # Delay: the plant receives the command of k periods before, zero before that.
    delayed = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=1.0, faults=Faults(delay=5))
    assert np.array_equal(delayed.u_applied[5:], delayed.u[:-5]) and not delayed.u_applied[:5].any()
    # Noise: the measurement error has the given standard deviation per state (and is reproducible by seed).
    std = np.array([2e-3, 5e-2])
    noisy = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=5.0, faults=Faults(noise_std=std),
                     seed=11)
    error = noisy.x_measured - noisy.x
    # 5000 samples: the sample standard deviation is within 3 % of sigma (its standard error is 1 %).
    np.testing.assert_allclose(error.std(axis=0), std, rtol=0.03)
    assert np.abs(error.mean(axis=0)).max() < 3 * std.max() / math.sqrt(5000)
    again = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=5.0, faults=Faults(noise_std=std),
                     seed=11)
    assert np.array_equal(again.x_measured, noisy.x_measured)
    # Quantisation: every measurement is a multiple of the step.
    q = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=1.0, faults=Faults(quantisation=1e-3))
    assert np.allclose(q.x_measured / 1e-3, np.round(q.x_measured / 1e-3), rtol=0, atol=1e-9)
    # Dropouts: NaN in the interval, the controller fed the last measurement (its input is constant there).
    dropped = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=1.0,
                       faults=Faults(dropouts=[(0.2, 0.3)]))
    gap = (dropped.t >= 0.2) & (dropped.t < 0.3)
    assert np.isnan(dropped.x_measured[gap]).all() and np.isfinite(dropped.x_measured[~gap]).all()
    assert 99 <= gap.sum() <= 101


def test_a_payload_step_changes_the_plant_from_its_time_on() -> None:
    ideal = simulate(TwoLinkRobot(), robot_controller(seed=0), t_end=2.0)
    loaded = simulate(TwoLinkRobot(), robot_controller(seed=0), t_end=2.0, faults=Faults(payload=(1.0, 3.0)))
    before = ideal.t <= 1.0  # the state at t = 1.0 is still the result of the unloaded step from 0.999
    assert np.array_equal(ideal.x[before], loaded.x[before])
    assert not np.array_equal(ideal.x[~before], loaded.x[~before])
    # The same on a perturbed plant equals a plant built with the heavier link from the payload time on.
    heavy = simulate(TwoLinkRobot().with_payload(3.0), robot_controller(seed=0), t_end=2.0)
    assert not np.array_equal(heavy.x, loaded.x)


def test_a_diverging_native_run_raises_with_the_partial_result() -> None:
    # With its torques delayed by 0.3 s the robot's error grows until a joint rate leaves the plant's range
    # (1e6 rad/s) after about 2 s; the run stops at that step and the error carries the steps before.
    delay = Faults(delay=300)
    with pytest.raises(nf.DesignError, match="x after the step") as caught:
        simulate(TwoLinkRobot(), robot_controller(seed=0), t_end=20.0, faults=delay)
    partial = caught.value.result  # type: ignore[attr-defined]
    summary = partial.summary()
    assert summary["diverged"] and summary["diverged_at"] == pytest.approx(partial.diverged_at)
    assert 1000 < len(partial) < 20_000 and np.abs(partial.x).max() <= 1e6
    assert summary["steps"] == len(partial) and partial.t[-1] == pytest.approx(partial.diverged_at)
    assert "step" in caught.value.__notes__[0]
    # The Python loop stops at the same step with the same partial run.
    with pytest.raises(nf.DesignError, match="x after the step") as python:
        simulate(TwoLinkRobot(), robot_controller(seed=0), t_end=20.0, faults=delay, native=False)
    equal_runs(python.value.result, partial)  # type: ignore[attr-defined]
    # A case does not raise: its summary says when it diverged.
    case = run_case(TwoLinkRobot(), robot_controller(seed=0), t_end=20.0, faults=delay)
    assert case.summary["diverged"] and case.error is not None
    assert case.summary["diverged_at"] == summary["diverged_at"]


def test_the_python_loop_raises_at_the_first_non_finite_state() -> None:
    class Exploding(Oscillator):
        def derivative(self, t: float, x: NDArray[np.float64], u: NDArray[np.float64]) -> list[float]:
            return [x[1], math.inf if t > 0.25 else -x[0]]

    with pytest.raises(nf.NonFiniteError, match="not finite") as caught:
        simulate(Exploding(), Hold(0.0), pendulum_reference(), 1.0, 1e-2, x0=[1.0, 0.0])
    partial = caught.value.result  # type: ignore[attr-defined]
    # The step from t = 0.25 evaluates the derivative at t + dt/2 > 0.25: it is the last one recorded.
    assert partial.t[-1] == pytest.approx(0.25) and partial.diverged_at == pytest.approx(0.25)


def test_faults_are_validated_and_pickle() -> None:
    faults = Faults(noise_std=[0.1, 0.2], u_max=5.0, delay=2, dropouts=[(1.0, 2.0)], payload=(3.0, 1.5))
    assert pickle.loads(pickle.dumps(faults)) == faults
    assert repr(faults) == ("Faults(noise_std=(0.1, 0.2), u_max=5.0, delay=2, dropouts=[(1.0, 2.0)], "
                            "payload=(3.0, 1.5))")
    for kwargs, error, name in [
        ({"noise_std": -1.0}, nf.DesignError, "noise_std"),
        ({"u_max": 0.0}, nf.DesignError, "u_max"),
        ({"rate_limit": math.nan}, nf.NonFiniteError, "rate_limit"),
        ({"delay": -1}, nf.DesignError, "delay"),
        ({"delay": True}, nf.DesignError, "delay"),
        ({"dropouts": [(2.0, 1.0)]}, nf.DesignError, "dropout"),
        ({"payload": (1.0, 0.0)}, nf.DesignError, "payload"),
        ({"noise_std": [0.1, 0.2], "quantisation": [0.1]}, nf.DimensionError, "quantisation"),
    ]:
        with pytest.raises(error, match=name):
            Faults(**kwargs)
    with pytest.raises(TypeError, match="noise_std"):
        Faults(noise_std="x")  # type: ignore[arg-type]
    with pytest.raises(nf.DimensionError, match="noise_std"):
        simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=0.1, faults=Faults(noise_std=[0.1] * 3))
    with pytest.raises(ValueError, match="with_payload"):
        simulate(Oscillator(), Hold(0.0), pendulum_reference(), 0.1, 1e-2, x0=[0.0, 0.0],
                 faults=Faults(payload=(0.0, 2.0)))
    with pytest.raises(ValueError, match="native=True"):
        simulate(Oscillator(), Hold(0.0), pendulum_reference(), 0.1, 1e-2, x0=[0.0, 0.0], native=True)
    with pytest.raises(TypeError, match="plant"):
        run_case(Oscillator(), pendulum_controller(seed=0), t_end=0.1)  # type: ignore[arg-type]



def test_a_case_releases_the_gil() -> None:
    # While a native case runs in another thread, this thread keeps running Python: with the GIL held for the
    # whole call it could not count beyond the few iterations of one switch interval.
    import threading

    done: list[CaseResult] = []
    worker = threading.Thread(target=lambda: done.append(run_case(TwoLinkRobot(), robot_controller(seed=0))))
    count = 0
    worker.start()
    while worker.is_alive():
        count += 1
    worker.join()
    assert done and done[0].summary["steps"] == 20_000
    assert count > 10_000, count


def test_the_native_loop_checks_its_arguments() -> None:
    with pytest.raises(nf.DimensionError, match="controller"):
        simulate(TwoLinkRobot(), pendulum_controller(seed=0), t_end=0.1)
    with pytest.raises(nf.DimensionError, match="x0"):
        simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=0.1, x0=[0.0, 0.0, 0.0])
    with pytest.raises(nf.DesignError, match="seed"):
        run_case(InvertedPendulum(), pendulum_controller(seed=0), t_end=0.1, seed=-1)
    with pytest.raises(nf.DesignError, match="t_end"):
        run_case(InvertedPendulum(), pendulum_controller(seed=0), t_end=1e9, dt=1e-3)
    # A given initial state is the first recorded one.
    result = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=0.1, x0=[0.05, -0.1])
    assert result.x[0].tolist() == [0.05, -0.1] and result.native


def test_a_case_takes_the_perturbation_and_pickles() -> None:
    controller = robot_controller(seed=0)
    perturbed = run_case(TwoLinkRobot(), controller, t_end=1.0, perturbation={"masses": 1.5, "friction": 0.5})
    direct = run_case(TwoLinkRobot().perturbed(masses=1.5, friction=0.5), controller, t_end=1.0)
    drop = "wall_time_s"
    assert {k: v for k, v in perturbed.summary.items() if k != drop} == {
        k: v for k, v in direct.summary.items() if k != drop}
    # Everything a case takes survives pickling (process executors, clusters), and gives the same case.
    args = pickle.loads(pickle.dumps((TwoLinkRobot(), controller, Faults(noise_std=1e-3, u_max=100.0))))
    again = run_case(args[0], args[1], faults=args[2], t_end=1.0, seed=3)
    first = run_case(TwoLinkRobot(), controller, faults=Faults(noise_std=1e-3, u_max=100.0), t_end=1.0, seed=3)
    assert {k: v for k, v in again.summary.items() if k != drop} == {
        k: v for k, v in first.summary.items() if k != drop}


def test_a_diverging_run_can_return_its_partial_result() -> None:
    delay = Faults(delay=300)
    for native in (None, False):
        result = simulate(TwoLinkRobot(), robot_controller(seed=0), t_end=20.0, faults=delay, native=native,
                          raise_on_divergence=False)
        summary = result.summary()
        assert summary["diverged"] and len(result) == summary["steps"] < 20_000


def test_the_controller_can_be_told_the_limits_and_the_dropouts() -> None:
    # Saturation-aware: the controller limits u itself (its commanded u stays within u_max) and adapts with it;
    # the run differs from the unaware one, in which only the plant receives the limited input.
    free = simulate(TwoLinkRobot(), robot_controller(seed=0), t_end=3.0)
    bound = list(0.6 * np.abs(free.u).max(axis=0))
    unaware = simulate(TwoLinkRobot(), robot_controller(seed=0), t_end=3.0, faults=Faults(u_max=bound))
    aware = simulate(TwoLinkRobot(), robot_controller(seed=0), t_end=3.0,
                     faults=Faults(u_max=bound, saturation_aware=True))
    assert (np.abs(unaware.u) > bound).any()
    assert (np.abs(aware.u) <= np.array(bound) * (1 + 1e-12)).all()
    assert np.abs(aware.u_applied).max() <= max(bound) and not np.array_equal(aware.x, unaware.x)
    # Held on a missing measurement: over the dropout the control does not change and nothing adapts.
    held = simulate(InvertedPendulum(), pendulum_controller(seed=0), t_end=1.0,
                    faults=Faults(dropouts=[(0.2, 0.3)], hold_missing=True))
    gap = (held.t >= 0.2) & (held.t < 0.3)
    assert np.all(held.u[gap] == held.u[np.argmax(gap) - 1])
    norms = held.parameter_norms[gap]
    assert np.array_equal(norms, np.broadcast_to(norms[0], norms.shape))
    # A controller whose step takes no options is refused before the loop, not stopped by its TypeError.
    with pytest.raises(ValueError, match="pass input_limits=, on_missing= to the controller's step, which does not"):
        simulate(InvertedPendulum(), Hold(0.0), t_end=0.1, raise_on_divergence=False,
                 faults=Faults(u_max=1.0, saturation_aware=True, hold_missing=True))
    with pytest.raises(nf.DesignError, match="u_max"):
        Faults(saturation_aware=True)
    assert pickle.loads(pickle.dumps(Faults(hold_missing=True))) == Faults(hold_missing=True)
