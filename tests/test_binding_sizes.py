"""Fixed and runtime sizes: a controller of a listed shape runs at fixed (``Const``) sizes, any other at runtime
(``Dyn``) sizes, and both step bit for bit alike, through saturation, held steps, pickling and the native loop."""

from __future__ import annotations

import copy
import pickle
from typing import Any

import numpy as np
import pytest

import neurofuzzy as nf
from neurofuzzy import _core, paper


def grid_design(n: int, p: int, inputs: int, labels: int, **changes: Any) -> nf.Design:
    """A design of ``n`` subsystems of order ``p``, each rule base a grid of ``inputs`` inputs with ``labels``
    Gaussian labels each, reading the first state variables."""
    centres = np.linspace(-1.0, 1.0, labels)
    sets = [nf.Membership.gaussian(float(c), 0.6) for c in centres]
    base = nf.GridRuleBase(list(range(inputs)), [sets] * inputs)
    alpha = [[6.0, 11.0, 6.0][:p] if p == 3 else ([2.0, 3.0] if p == 2 else [4.0]) for _ in range(n)]
    kwargs: dict[str, Any] = dict(
        gain_centres=50.0,
        gain_spreads=10.0,
        gain_credits=5.0,
        bound_centres=3.0,
        bound_spreads=1.0,
        bound_credits=0.5,
        deadzone=0.01,
        rho=2.0,
        adapt_spreads=True,
    )
    kwargs.update(changes)
    return nf.Design([base] * n, alpha, **kwargs)


def outcome(c: nf.Controller, result: nf.StepResult) -> list[np.ndarray]:
    """Everything a step reports and the controller reads after it."""
    p = c.parameters
    flags = [result.in_deadzone, result.adapted, result.projected, result.supervisor_raised, result.coupling_scale,
             result.supervised, result.lyapunov, result.saturated, result.measured]
    return [
        result.u, result.sigma, np.array(flags, dtype=np.float64), np.array(list(c.counters().values())),
        p.theta_c, p.theta_a, p.omega, c.parameter_norms(),
        *(c.strengths(i) for i in range(c.subsystems)),
        *(c.implication_locations(i) for i in range(c.subsystems)),
    ]


def assert_bits(a: list[np.ndarray], b: list[np.ndarray]) -> None:
    """The same values to the bit (NaN where NaN)."""
    assert len(a) == len(b)
    for x, y in zip(a, b):
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        assert x.shape == y.shape and np.array_equal(x.view(np.uint64), y.view(np.uint64))


def drive(
    fixed: nf.Controller, runtime: nf.Controller, rng: np.random.Generator, steps: int, dt: float = 1e-2
) -> dict[str, int]:
    """Steps both on the same large, random inputs (so the parameters reach the box and the projection acts), with
    limits and held dropouts among them, and checks every outcome; returns the fixed one's counters."""
    n, p = fixed.subsystems, fixed.order
    limits = np.full(n, 0.5)
    missing = np.full(n * p, np.nan)
    options: list[dict[str, Any]] = [
        {},
        {"input_limits": limits},
        {"input_limits": limits, "saturation": "pause_all"},
        {"input_limits": limits, "saturation": "regressor"},
    ]
    for k in range(steps):
        x = rng.uniform(-2.0, 2.0, size=n * p)
        ref = rng.uniform(-0.5, 0.5, size=(n, p + 1))
        kwargs = options[k % len(options)]
        if k % 13 == 5:
            x, kwargs = missing, {"on_missing": "last" if k % 2 else "zero"}
        assert_bits(outcome(fixed, fixed.step(x, ref, dt, **kwargs)),
                    outcome(runtime, runtime.step(x, ref, dt, **kwargs)))
        if k % 17 == 0:
            assert_bits([fixed.evaluate(x if k % 13 != 5 else ref[:, :p].ravel(), ref)],
                        [runtime.evaluate(x if k % 13 != 5 else ref[:, :p].ravel(), ref)])
    counters: dict[str, int] = fixed.counters()
    assert counters == runtime.counters()
    return counters


SHAPES = [tuple(shape) for shape in _core._FIXED_SHAPES]


def test_the_paper_shapes_are_listed() -> None:
    assert (1, 2, 2, 10, 25) in SHAPES and (2, 2, 4, 16, 256) in SHAPES
    assert paper.pendulum_controller()._fixed_sizes and paper.robot_controller()._fixed_sizes


@pytest.mark.parametrize("shape", SHAPES, ids=[f"n{s[0]}p{s[1]}k{s[2]}l{s[3]}m{s[4]}" for s in SHAPES])
def test_every_listed_shape_runs_at_fixed_sizes_as_at_runtime_sizes(shape: tuple[int, ...]) -> None:
    n, p, k, labels, m = shape
    design = grid_design(n, p, k, labels // k)
    assert design.rules == m
    fixed, runtime = nf.Controller(design), nf.Controller._runtime_sized(design)
    assert fixed._fixed_sizes and not runtime._fixed_sizes
    counters = drive(fixed, runtime, np.random.default_rng(sum(shape)), 40)
    assert counters["adaptations"] > 0 and counters["saturated"] > 0 and counters["missing"] > 0


@pytest.mark.parametrize(
    ("n", "p", "inputs", "labels"),
    [(3, 2, 2, 3), (1, 2, 2, 4), (2, 2, 3, 3), (1, 1, 1, 2), (1, 2, 1, 5)],
    ids=["three-subsystems", "four-labels", "three-inputs", "two-labels", "one-input-of-two"],
)
def test_a_shape_not_listed_runs_at_runtime_sizes(n: int, p: int, inputs: int, labels: int) -> None:
    design = grid_design(n, p, inputs, labels)
    c = nf.Controller(design)
    assert not c._fixed_sizes
    drive(c, nf.Controller._runtime_sized(design), np.random.default_rng(7), 30)


def test_rule_bases_of_different_inputs_run_at_runtime_sizes() -> None:
    """The listed shape of the first rule base is not enough: every rule base must have its inputs and labels."""
    sets = [nf.Membership.gaussian(float(c), 0.6) for c in (-1.0, 0.0, 1.0)]
    nine = [sets] * 2
    first = nf.GridRuleBase([0, 1], nine)
    # 9 rules from one input with 9 labels.
    second = nf.GridRuleBase([2], [[nf.Membership.gaussian(float(c), 0.3) for c in np.linspace(-1, 1, 9)]])
    design = nf.Design([first, second], [[2.0, 3.0], [2.0, 3.0]], rho=2.0, gain_centres=5.0, gain_spreads=1.0,
                       gain_credits=1.0, bound_centres=3.0, bound_spreads=1.0, bound_credits=0.5, deadzone=0.0)
    c = nf.Controller(design)
    assert not c._fixed_sizes
    drive(c, nf.Controller._runtime_sized(design), np.random.default_rng(3), 30)


@pytest.mark.parametrize("plant", ["pendulum", "robot"])
def test_the_paper_controllers_at_fixed_sizes_step_as_at_runtime_sizes(plant: str) -> None:
    make = paper.pendulum_controller if plant == "pendulum" else paper.robot_controller
    fixed = make(seed=3)
    runtime = nf.Controller._runtime_sized(fixed.design, fixed.parameters)
    assert fixed._fixed_sizes and not runtime._fixed_sizes
    # Long periods: large updates, which reach the box.
    counters = drive(fixed, runtime, np.random.default_rng(11), 120, dt=2.0)
    assert counters["projections"] > 0 and counters["supervisor_interventions"] > 0


CLONES = {
    "pickle": lambda c: pickle.loads(pickle.dumps(c)),
    "deepcopy": copy.deepcopy,
}


@pytest.mark.parametrize("clone", CLONES)
def test_copies_of_both_sizes_resume_bit_exactly(clone: str) -> None:
    """A copy of either controller (which comes back at the fixed sizes of its shape) steps as the original."""
    design = grid_design(2, 2, 2, 3, symmetric=True)
    fixed, runtime = nf.Controller(design), nf.Controller._runtime_sized(design)
    rng = np.random.default_rng(5)
    drive(fixed, runtime, rng, 30)
    fixed_twin, runtime_twin = CLONES[clone](fixed), CLONES[clone](runtime)
    assert fixed_twin._fixed_sizes and runtime_twin._fixed_sizes
    state = np.random.default_rng(6)
    drive(fixed, fixed_twin, state, 30)
    state = np.random.default_rng(6)
    drive(runtime, runtime_twin, state, 30)
    assert_bits([fixed.parameters.omega], [runtime.parameters.omega])


@pytest.mark.parametrize("in_place", [True, False])
def test_the_native_loop_runs_both_sizes_alike(in_place: bool) -> None:
    fixed = paper.pendulum_controller(seed=2)
    runtime = nf.Controller._runtime_sized(fixed.design, fixed.parameters)
    # Noise, limits the controller is told of and a dropout it holds through: every branch of the loop's tracker.
    faults = nf.Faults(noise_std=0.01, u_max=20.0, dropouts=[(0.2, 0.25)], saturation_aware=True, hold_missing=True)
    plant = paper.pendulum_plant()
    runs = [_core.run_native(plant, c, t_end=0.5, dt=1e-3, faults=faults, seed=4, in_place=in_place)
            for c in (fixed, runtime)]
    for key in ("x", "u", "sigma", "lyapunov", "parameter_norms", "x_final"):
        assert_bits([runs[0][key]], [runs[1][key]])
    assert_bits([fixed.parameters.theta_c], [runtime.parameters.theta_c])
    assert (fixed.counters()["steps"] == 500) == in_place
    assert fixed.counters() == runtime.counters() and fixed._fixed_sizes


def test_a_result_reads_the_same_arrays_and_a_fortran_reference_in_c_order() -> None:
    c = paper.robot_controller()
    plant = paper.robot_plant()
    ref = np.asarray(plant.reference(0.0), dtype=np.float64)
    x = np.asarray(plant.initial_state(), dtype=np.float64)
    result = c.step(x, ref, 1e-3)
    assert result.u is result.u and result.sigma is result.sigma
    assert result.u.shape == (2,) and result.u.dtype == np.float64
    twin = paper.robot_controller()
    assert_bits([twin.step(x.reshape(2, 2).copy(order="F"), np.asfortranarray(ref), 1e-3).u], [result.u])
