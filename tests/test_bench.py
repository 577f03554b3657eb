"""The Python benchmark (``benches/python``): its numpy twin reproduces Controller.step (an independent oracle of
the step), and ``python -m neurofuzzy bench --quick`` reports every measurement. No assertion is made on any time
beyond its being positive."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import neurofuzzy as nf
from neurofuzzy import paper
from neurofuzzy.__main__ import find_benchmark, main

ROOT = Path(__file__).resolve().parents[1]
# The benchmark and its numpy twin are not in the installed package: they sit with the benches.
sys.path.insert(0, str(ROOT / "benches" / "python"))
import numpy_twin  # noqa: E402
import pybench  # noqa: E402

TOLERANCE = 1e-9

SETUPS: dict[str, tuple[Callable[[], nf.Controller], Callable[[nf.Controller], numpy_twin.NumpyController], Any]] = {
    "pendulum": (paper.pendulum_controller, numpy_twin.numpy_pendulum, paper.pendulum_plant()),
    "robot": (paper.robot_controller, numpy_twin.numpy_robot, paper.robot_plant()),
}


def assert_same_steps(controller: nf.Controller, twin: numpy_twin.NumpyController, plant: Any, steps: int) -> list[Any]:
    """Runs both on the closed loop (the plant driven by the Controller's u) and compares every step."""
    x = np.asarray(plant.initial_state(), dtype=np.float64)
    reports = []
    for k in range(steps):
        t = k * paper.DT
        ref = np.asarray(plant.reference(t), dtype=np.float64)
        ours = controller.step(x, ref, paper.DT)
        theirs = twin.step(x, ref, paper.DT)
        np.testing.assert_allclose(theirs.u, ours.u, rtol=TOLERANCE, atol=TOLERANCE, err_msg=f"u at step {k}")
        np.testing.assert_allclose(theirs.sigma, ours.sigma, rtol=TOLERANCE, atol=TOLERANCE)
        assert theirs.lyapunov == pytest.approx(ours.lyapunov, rel=TOLERANCE, abs=TOLERANCE)
        assert (theirs.in_deadzone, theirs.adapted) == (ours.in_deadzone, ours.adapted)
        assert (theirs.projected, theirs.supervised) == (ours.projected, ours.supervised)
        expected, got = controller.parameters, twin.parameters()
        for key in ("theta_c", "theta_a", "omega"):
            np.testing.assert_allclose(got[key], getattr(expected, key), rtol=TOLERANCE, atol=TOLERANCE, err_msg=f"{key}, {k}")
        reports.append(ours)
        x = plant.step(t, x, ours.u, paper.DT)
    return reports


@pytest.mark.parametrize("name", SETUPS)
def test_numpy_step_reproduces_the_controller(name: str) -> None:
    make, twin, plant = SETUPS[name]
    controller = make()
    reports = assert_same_steps(controller, twin(controller), plant, 8)
    assert all(r.adapted for r in reports)
    # The evaluation (no adaptation) agrees as well, and the twin's parameters really moved.
    x = np.asarray(plant.initial_state(), dtype=np.float64)
    ref = np.asarray(plant.reference(0.0), dtype=np.float64)
    np.testing.assert_allclose(twin(controller).evaluate(x, ref), controller.evaluate(x, ref), rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(controller.parameters.theta_c - make().parameters.theta_c)) > 1e-6


@pytest.mark.parametrize("name", SETUPS)
def test_numpy_step_reproduces_the_supervisor_and_projection(name: str) -> None:
    """Diagonal credits at -2 make G-hat's symmetric part indefinite (the supervisor raises it); centres at the
    bound, moving outward, are projected."""
    make, twin, plant = SETUPS[name]
    controller = make()
    params = controller.parameters
    omega = params.omega
    for i in range(controller.subsystems):
        omega[i, i] = -2.0
    x = np.asarray(plant.initial_state(), dtype=np.float64)
    ref = np.asarray(plant.reference(0.0), dtype=np.float64)
    probe = make()
    probe.set_parameters(params.replace(omega=omega))
    first = probe.step(x, ref, paper.DT)
    # theta_c at +-(M + eps*/2) on the side its rate pushes it: outward, inside the boundary layer.
    bound = 15.0 if name == "pendulum" else 100.0
    a = np.array([probe.strengths(i) for i in range(controller.subsystems)])
    outward = -np.sign(a * first.sigma[:, np.newaxis])
    theta_c = np.where(outward == 0, 0.0, outward * (bound + 0.025))
    controller.set_parameters(params.replace(theta_c=theta_c, omega=omega))
    reports = assert_same_steps(controller, twin(controller), plant, 5)
    assert reports[0].supervised and reports[0].projected > 0


def test_numpy_step_inside_the_deadzone_changes_nothing() -> None:
    make, twin, plant = SETUPS["robot"]
    controller = make()
    mirror = twin(controller)
    ref = np.asarray(plant.reference(0.0), dtype=np.float64)
    x = ref[:, :2].ravel()
    before = mirror.parameters()
    ours, theirs = controller.step(x, ref, paper.DT), mirror.step(x, ref, paper.DT)
    assert ours.in_deadzone and theirs.in_deadzone and not theirs.adapted
    np.testing.assert_allclose(theirs.u, ours.u, rtol=TOLERANCE, atol=TOLERANCE)
    for key, value in mirror.parameters().items():
        assert np.array_equal(value, before[key])


def test_measure_reports_positive_times_and_quartiles() -> None:
    settings = pybench.Settings(repeats=5, batch_s=1e-4)
    result = pybench.measure(lambda: math.sqrt(2.0), "sqrt", settings)
    assert result["repeats"] == 5 and result["number"] >= 1
    assert 0 < result["min_s"] <= result["q1_s"] <= result["median_s"] <= result["q3_s"] <= result["max_s"]
    assert result["iqr_s"] == pytest.approx(result["q3_s"] - result["q1_s"])


REQUIRED = [
    f"{plant}.{kind}.{zone}" for plant in ("pendulum", "robot") for kind in ("step", "numpy_step") for zone in ("outside", "inside")
] + [
    "pendulum.evaluate",
    "pendulum.numpy_evaluate",
    "robot.evaluate",
    "robot.numpy_evaluate",
    "inference.centre_average",
    "inference.firing_strengths",
    "inference.numpy",
    "robot.closed_loop",
    "robot.closed_loop.loop_only",
    "robot.closed_loop.per_step",
    "pendulum.closed_loop",
    "pendulum.closed_loop.loop_only",
    "pendulum.closed_loop.per_step",
]
FIELDS = {"what", "median_s", "q1_s", "q3_s", "iqr_s", "min_s", "max_s", "repeats", "number"}


def test_quick_bench_writes_every_measurement(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    # The command finds the benchmark from any folder of the checkout.
    monkeypatch.chdir(ROOT / "tests")
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--out", str(out)]) == 0
    report = json.loads(out.read_text())
    assert set(report) == {"meta", "results", "ratios", "checks", "skipped"}
    assert report["meta"]["quick"] is True
    results = report["results"]
    for key in REQUIRED:
        assert key in results, key
    for key in ("skfuzzy", "simpful", "fuzzylite"):
        # Each library is measured, or skipped with its reason.
        assert (f"inference.{key}" in results) != (key in report["skipped"]), key
    for key, entry in results.items():
        assert set(entry) == FIELDS, key
        assert entry["median_s"] > 0 and entry["min_s"] > 0 and entry["repeats"] >= 1, key
    for name, ratio in report["ratios"].items():
        assert ratio["numerator"] in results and ratio["denominator"] in results, name
        assert ratio["ratio"] > 0, name
    assert "robot numpy step / Controller.step, outside" in report["ratios"]
    checks = report["checks"]
    # Outside the deadzone the step adapts; inside it does not; the numpy twin gives the same u.
    for plant in ("pendulum", "robot"):
        assert checks[f"{plant}.outside.adapted"] and not checks[f"{plant}.outside.in_deadzone"]
        assert checks[f"{plant}.inside.in_deadzone"] and not checks[f"{plant}.inside.adapted"]
        for zone in ("outside", "inside"):
            assert checks[f"{plant}.{zone}.numpy_max_abs_u_difference"] < TOLERANCE
    assert checks["inference.numpy.max_abs_difference"] < 1e-12
    if "inference.simpful" in results:
        assert checks["inference.simpful.max_abs_difference"] < 1e-9
    printed = capsys.readouterr().out
    assert "ratio of medians" in printed and f"wrote {out}" in printed
    # A quick run says that its times are not for comparison, in the table too.
    assert pybench.QUICK_NOTE in printed and pybench.QUICK_NOTE in pybench.format_report(report)


def test_bench_outside_a_checkout_says_where_the_benchmark_is(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    assert find_benchmark() is None
    assert main(["bench", "--quick"]) == 2
    message = capsys.readouterr().err
    assert "benches/python/pybench.py" in message and "checkout" in message
    assert find_benchmark(ROOT / "crates") == ROOT / "benches" / "python" / "pybench.py"


def test_the_package_holds_no_benchmark() -> None:
    import importlib.util

    assert importlib.util.find_spec("neurofuzzy.bench") is None
