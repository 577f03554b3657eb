"""The experiments of section 7: their setups, that they track, and that they agree with the Rust runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from neurofuzzy import paper
from neurofuzzy.simulate import SimulationResult

# What `cargo run --release -p nfpaper --example reproduce` prints for these setups (tail = RMS of the position
# error over the last 5 s of 20 s; printed to 4 decimals, the frozen pendulum in full).
RUST_PENDULUM_TAIL = {0: 0.0486, 1: 0.0661, 2: 0.0739, 3: 0.0519, 4: 0.0596}
RUST_PENDULUM_FROZEN_TAIL_SEED0 = 4.927089299413771
RUST_ROBOT_SEED0 = {
    # d0: (tail joint 1, tail joint 2, supervisor interventions)
    0.01: (0.0695, 0.1026, 465),
    0.5: (0.4964, 0.1994, 0),
}
# Half a unit in the last printed place, and as much again for the different order of summation of the statistics.
PRINTED = 1e-4


@pytest.fixture(scope="module")
def pendulum_runs() -> dict[int, SimulationResult]:
    return {seed: paper.run_pendulum(seed=seed, progress=False) for seed in RUST_PENDULUM_TAIL}


@pytest.fixture(scope="module")
def pendulum_frozen() -> SimulationResult:
    return paper.run_pendulum(seed=0, frozen=True, progress=False)


@pytest.fixture(scope="module")
def robot_runs() -> dict[str, SimulationResult]:
    # The suite's only three 20 s robot runs.
    small, large = paper.ROBOT_DEADZONES
    return {
        "small": paper.run_robot(deadzone=small, seed=0, progress=False),
        "large": paper.run_robot(deadzone=large, seed=0, progress=False),
        "frozen": paper.run_robot(deadzone=small, seed=0, frozen=True, progress=False),
    }


def tail(result: SimulationResult, joint: int = 0) -> float:
    return float(result.summary()["rms_error_last_5s"][joint])


def test_splitmix64_is_the_reference_generator() -> None:
    # The first output for seed 0 of Vigna's splitmix64.c.
    rng = paper.SplitMix64(0)
    assert rng.next_u64() == 0xE220A8397B1DCDAF
    samples = [paper.SplitMix64(seed).uniform(-12.0, 12.0) for seed in range(2000)]
    assert all(-12.0 <= s < 12.0 for s in samples)
    # The mean of 2000 uniform samples of [-12, 12) has standard deviation 24 / sqrt(12 * 2000) = 0.155.
    assert abs(np.mean(samples)) < 0.6
    with pytest.raises(ValueError, match="seed"):
        paper.SplitMix64(-1)


def test_pendulum_controller_starts_from_the_seeded_centres() -> None:
    controller = paper.pendulum_controller(seed=3)
    params = controller.parameters
    rng = paper.SplitMix64(3)
    expected = np.array([rng.uniform(-12.0, 12.0) for _ in range(25)])
    assert np.array_equal(params.theta_c[0], expected)  # theta_c = omega c_u with omega = 1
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
    # theta_c_i = omega_ii c_u,i with c_u drawn joint by joint, rule by rule.
    rng = paper.SplitMix64(2)
    draws = np.array([[rng.uniform(-50.0, 50.0) for _ in range(256)] for _ in range(2)])
    assert np.allclose(params.theta_c, np.stack([omega[0, 0], omega[1, 1]]) * draws, rtol=0, atol=1e-12)
    # The minimum-norm fit interpolates the nominal M^-1 at the 32 points (32 equations, 256 unknowns).
    fit = paper.robot_initial_credits(controller.design)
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


def test_the_pendulum_agrees_with_the_rust_run(
    pendulum_runs: dict[int, SimulationResult], pendulum_frozen: SimulationResult
) -> None:
    # Same generator, same setup, same Rust controller and plant: the Python loop reproduces the Rust loop.
    for seed, expected in RUST_PENDULUM_TAIL.items():
        assert tail(pendulum_runs[seed]) == pytest.approx(expected, abs=PRINTED), seed
    assert tail(pendulum_frozen) == pytest.approx(RUST_PENDULUM_FROZEN_TAIL_SEED0, rel=1e-9)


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


def test_the_robot_agrees_with_the_rust_run(robot_runs: dict[str, SimulationResult]) -> None:
    for key, d0 in (("small", 0.01), ("large", 0.5)):
        joint1, joint2, supervisor = RUST_ROBOT_SEED0[d0]
        summary = robot_runs[key].summary()
        assert summary["rms_error_last_5s"] == pytest.approx([joint1, joint2], abs=PRINTED), key
        assert summary["supervisor_interventions"] == supervisor, key
