"""The experiments of section 7: their setups, that they track, and that they agree with the Rust runs."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

from neurofuzzy import paper
from neurofuzzy.simulate import SimulationResult

SEEDS = range(5)
WALL = "wall_time_s"


def same(summary: dict[str, object], rust: dict[str, object]) -> bool:
    """Whether two summaries are equal in every statistic, to the last bit (wall time aside)."""
    return {k: v for k, v in summary.items() if k != WALL} == {k: v for k, v in rust.items() if k != WALL}


@pytest.fixture(scope="module")
def pendulum_runs() -> dict[int, SimulationResult]:
    return {seed: paper.run_pendulum(seed=seed, progress=False) for seed in SEEDS}


@pytest.fixture(scope="module")
def pendulum_frozen() -> SimulationResult:
    return paper.run_pendulum(seed=0, frozen=True, progress=False)


@pytest.fixture(scope="module")
def robot_runs() -> dict[str, SimulationResult]:
    # The suite's only three 20 s robot runs through simulate (the Rust runs they are compared with take as long).
    small, large = paper.ROBOT_DEADZONES
    return {
        "small": paper.run_robot(deadzone=small, seed=0, progress=False),
        "large": paper.run_robot(deadzone=large, seed=0, progress=False),
        "frozen": paper.run_robot(deadzone=small, seed=0, frozen=True, progress=False),
    }


def tail(result: SimulationResult, joint: int = 0) -> float:
    return float(result.summary()["rms_error_last_5s"][joint])


def test_pendulum_controller_starts_from_the_seeded_centres() -> None:
    controller = paper.pendulum_controller(seed=3)
    params = controller.parameters
    centres = params.theta_c[0]  # theta_c = omega c_u with omega = 1
    assert centres.shape == (25,) and np.all(np.abs(centres) < paper.SETTINGS["pendulum"]["c_u"])
    assert len(set(centres.tolist())) == 25
    assert not np.array_equal(centres, paper.pendulum_controller(seed=4).parameters.theta_c[0])
    assert np.array_equal(params.omega, np.ones((1, 1, 25)))
    assert np.array_equal(params.theta_a, np.zeros((1, 25)))
    # rho = 0.5 with alpha = (10, 100), Q = 10 I: docs/design.md section 4 has P = [[56.78, 0.5635], [0.5635, 0.0557]].
    assert np.allclose(controller.design.riccati[0], [[56.78, 0.5635], [0.5635, 0.0557]], rtol=2e-3)
    assert not controller.frozen and paper.pendulum_controller(frozen=True).frozen


def test_robot_controller_starts_from_the_fitted_credits() -> None:
    controller = paper.robot_controller(seed=2)
    params = controller.parameters
    omega = params.omega
    assert omega.shape == (2, 2, 256)
    assert np.array_equal(omega[0, 1], omega[1, 0])  # the symmetric variant
    fit = paper.robot_initial_credits()
    assert np.array_equal(fit["omega"], omega)
    # theta_c_i = omega_ii c_u,i with c_u uniform in (-50, 50).
    c_u = params.theta_c / np.stack([omega[0, 0], omega[1, 1]])
    assert np.all(np.abs(c_u) < paper.SETTINGS["robot"]["c_u"]) and c_u.std() > 20
    # The minimum-norm fit interpolates the nominal M^-1 at the 32 points (32 equations, 256 unknowns): checked
    # here against an independent evaluation of G-hat_ij = omega_ij . a + delta_ij (27), (30) at those points.
    base = paper.robot_rule_base()
    nominal = paper.nominal_robot()
    reference = paper.robot_plant().reference
    for k in range(32):
        q = reference(8.0 * k / 32)
        x = q[:, :2].ravel()
        a = base.firing_strengths(x)
        g_hat = np.einsum("ijm,m->ij", omega, a) + np.eye(2)
        np.testing.assert_allclose(g_hat, nominal.gain(x), rtol=0, atol=1e-8)
    assert fit["max_residual"] < 1e-8
    assert np.allclose(controller.design.riccati[0], [[11.03, 0.0501], [0.0501, 0.0779]], rtol=2e-3)


def test_the_pendulum_tracks(pendulum_runs: dict[int, SimulationResult]) -> None:
    # From x(0) = (-pi/60, 0) against y_d(0) = pi/30 the error starts at 0.157 rad; over the last 5 s every seed
    # holds it below 0.08 rad RMS. It cannot reach the 0.027 rad of a controller that knows f and g exactly:
    # alpha = (10, 100) puts an error pole at -0.1 (docs/design.md section 4), the deadzone d_0 = 0.005 on sigma stops
    # adaptation short of zero, and the disturbance 0.5 sin t keeps exciting the error.
    for seed, result in pendulum_runs.items():
        assert abs(result.e[0, 0]) == pytest.approx(math.pi / 20)
        assert tail(result) < 0.08, seed
        assert np.isfinite(result.parameter_norms).all()


def test_the_frozen_pendulum_falls(
    pendulum_runs: dict[int, SimulationResult], pendulum_frozen: SimulationResult
) -> None:
    # The random initial centres alone do not hold the pole up: it falls (the angle leaves [-pi/2, pi/2]).
    assert tail(pendulum_frozen) > 1.0 > 10 * tail(pendulum_runs[0])
    assert np.abs(pendulum_frozen.y).max() > math.pi / 2
    assert pendulum_frozen.parameter_norms[0] == pytest.approx(pendulum_frozen.parameter_norms[-1])


def test_the_pendulum_equals_the_rust_run_bit_for_bit(
    pendulum_runs: dict[int, SimulationResult], pendulum_frozen: SimulationResult
) -> None:
    # One setup, built by nfpaper: the Python run (runtime sizes, through simulate) and the Rust run (fixed
    # sizes, as the Rust example runs it) give the same statistics to the last bit.
    for seed, result in pendulum_runs.items():
        assert same(result.summary(), paper.rust_run("pendulum", seed)), seed
    assert same(pendulum_frozen.summary(), paper.rust_run("pendulum", 0, frozen=True))
    # And the loop driven from Python gives the same trajectories as the native one.
    python = paper.run_pendulum(seed=1, t_end=5.0, native=False)
    native = paper.run_pendulum(seed=1, t_end=5.0)
    assert np.array_equal(python.x, native.x) and np.array_equal(python.parameter_norms, native.parameter_norms)


def test_the_robot_tracks_better_with_the_small_deadzone(robot_runs: dict[str, SimulationResult]) -> None:
    small, large = robot_runs["small"], robot_runs["large"]
    # Joint 1 starts 1.5 rad off. With d_0 = 0.01 adaptation runs and the tail error is a fraction of the
    # d_0 = 0.5 run's, whose error never leaves the deadzone (b^T P is about (0.05, 0.08), docs/design.md section 4).
    assert tail(small) < 0.1
    assert tail(small) < 0.5 * tail(large)
    assert large.in_deadzone.mean() > 0.99 > 0.6 > small.in_deadzone.mean()


def test_the_frozen_robot_tracks_worse(robot_runs: dict[str, SimulationResult]) -> None:
    frozen, small, large = robot_runs["frozen"], robot_runs["small"], robot_runs["large"]
    assert tail(frozen) > 2 * tail(small)
    # With d_0 = 0.5 adaptation never runs, so that run is the frozen controller (docs/design.md section 4).
    assert tail(frozen) == pytest.approx(tail(large), rel=1e-2)
    assert np.array_equal(frozen.parameter_norms[0], frozen.parameter_norms[-1])


def test_the_robot_equals_the_rust_run_bit_for_bit(robot_runs: dict[str, SimulationResult]) -> None:
    small, large = paper.ROBOT_DEADZONES
    assert same(robot_runs["small"].summary(), paper.rust_run("robot", 0, small))
    assert same(robot_runs["large"].summary(), paper.rust_run("robot", 0, large))
    assert same(robot_runs["frozen"].summary(), paper.rust_run("robot", 0, small, frozen=True))


def test_no_setup_is_written_twice() -> None:
    # The Python package holds no generator and no setting of section 7: they come from the Rust crates.
    import neurofuzzy

    root = pathlib.Path(neurofuzzy.__file__).parent
    for path in root.glob("*.py"):
        text = path.read_text()
        assert "next_u64" not in text and "uniform(-" not in text, path.name
    source = (root / "paper.py").read_text()
    for constant in ("100.0", "65.0", "0.005", "6.35", "1e-3", "20.0", "-12", "-50"):
        assert constant not in source, constant
