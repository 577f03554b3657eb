"""The Python benchmark: the controller and fuzzy inference from Python, timed against numpy and three fuzzy-logic
libraries, in one run. It lives with the benches, not in the installed package; run it from a checkout:

.. code-block:: text

    .venv/bin/python -m neurofuzzy bench [--quick] [--out FILE.json]    (from the checkout's root)
    .venv/bin/python benches/python/pybench.py [--quick] [--out FILE.json]

What is measured (every time is a median over repeated batches of ``time.perf_counter_ns``, with the quartiles):

- ``Controller.step`` and ``Controller.evaluate`` called from Python for the pendulum (25 rules, ``n = 1``) and
  the robot (256 rules, ``n = 2``, symmetric credits), at a state outside the deadzone (the paper's initial state
  against ``y_d(0)``: the step adapts) and at a state inside it (``x = y_d``, so ``sigma = 0``: no adaptation);
- ``numpy_twin.NumpyController``, the same step written with vectorised numpy as a careful user without this
  library would write it (docs/design.md sections 3-4). It reproduces ``Controller.step`` to rounding
  (``tests/test_bench.py`` checks ``u`` and the parameters to 1e-9);
- a 25-rule system (two inputs, the pendulum's five TYPE III labels on each, singleton consequents) evaluated by
  :meth:`FuzzySystem.centre_average <neurofuzzy.FuzzySystem.centre_average>`,
  :meth:`GridRuleBase.firing_strengths <neurofuzzy.GridRuleBase.firing_strengths>`, numpy, scikit-fuzzy,
  simpful and pyfuzzylite (each optional: skipped with a note when it is not installed);
- the 20 s closed loops at 1 kHz of :func:`neurofuzzy.paper.run_robot` and :func:`neurofuzzy.paper.run_pendulum`.

It prints a table of medians and the ratios between the competitors, and writes both to ``--out`` as JSON.
``--quick`` runs every measurement with a few short batches only, to check that everything runs: it prints the
same table, but times from so few calls are not fit for comparison. The times depend on the machine and on what
else runs on it: no test asserts any of them.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import gc
import importlib
import importlib.metadata
import io
import itertools
import json
import math
import platform
import statistics
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from neurofuzzy import Controller, FuzzySystem, GridRuleBase, Shape, __version__, paper

# The numpy twin sits beside this file (on sys.path when this file runs as a script or is loaded by
# `python -m neurofuzzy bench`).
from numpy_twin import NumpyController, blocks, numpy_pendulum, numpy_robot

__all__ = [
    "Settings",
    "measure",
    "InferenceProblem",
    "inference_problem",
    "run",
    "format_report",
    "main",
]

Array = NDArray[np.float64]

#: The control period of both experiments, s.
DT = paper.DT


# --- Timing -----------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Settings:
    """How long to measure: ``repeats`` batches of ``number`` calls (``number`` is calibrated when 0)."""

    #: Batches per measurement (the median and quartiles are over these).
    repeats: int = 25
    #: Calls per batch of the controller steps; the same for ``Controller.step`` and numpy, so both walk the same
    #: parameter trajectory.
    step_number: int = 200
    #: Least wall time of one batch of the other calls, s (``number`` is doubled until a batch takes this long).
    batch_s: float = 0.02
    #: Simulated time of each closed loop, s.
    loop_t_end: float = paper.DURATION
    #: Closed loops per plant.
    loop_repeats: int = 3

    @classmethod
    def quick(cls) -> Settings:
        """A smoke run: everything once or a few times, in a few seconds."""
        return cls(repeats=3, step_number=10, batch_s=0.001, loop_t_end=0.05, loop_repeats=1)


def _statistics(per_call_s: list[float], number: int, what: str) -> dict[str, Any]:
    """Median, quartiles (and their distance, the IQR) and extremes of per-call times, s."""
    values = sorted(per_call_s)
    if len(values) >= 2:
        q1, _, q3 = statistics.quantiles(values, n=4, method="inclusive")
    else:
        q1 = q3 = values[0]
    return {
        "what": what,
        "median_s": statistics.median(values),
        "q1_s": q1,
        "q3_s": q3,
        "iqr_s": q3 - q1,
        "min_s": values[0],
        "max_s": values[-1],
        "repeats": len(values),
        "number": number,
    }


def measure(
    call: Callable[[], object],
    what: str,
    settings: Settings,
    number: int = 0,
    setup: Optional[Callable[[], object]] = None,
) -> dict[str, Any]:
    """Times ``call``: ``settings.repeats`` batches of ``number`` calls, each batch by ``time.perf_counter_ns``.

    ``number = 0`` calibrates it: doubled from 1 until one batch takes ``settings.batch_s``. ``setup`` runs
    before every batch, outside the timed region. The garbage collector is off while a batch runs (as in
    :mod:`timeit`). Returns the per-call statistics of :func:`_statistics`, in seconds.
    """
    if number <= 0:
        number = 1
        while True:
            if setup is not None:
                setup()
            start = time.perf_counter_ns()
            for _ in range(number):
                call()
            if (time.perf_counter_ns() - start) * 1e-9 >= settings.batch_s or number >= 1 << 20:
                break
            number *= 2
    per_call: list[float] = []
    enabled = gc.isenabled()
    try:
        for _ in range(settings.repeats):
            if setup is not None:
                setup()
            gc.disable()
            start = time.perf_counter_ns()
            for _ in range(number):
                call()
            elapsed = time.perf_counter_ns() - start
            if enabled:
                gc.enable()
            per_call.append(elapsed * 1e-9 / number)
    finally:
        if enabled:
            gc.enable()
    return _statistics(per_call, number, what)


# --- The 25-rule inference problem ------------------------------------------------------------------------------


@dataclass
class InferenceProblem:
    """Two inputs with the pendulum's five TYPE III (b = 2) labels each, 25 rules with singleton consequents."""

    #: Label centres ``k pi/12``, ``k = -2..2``.
    centres: Array
    #: The common spread ``pi/12``.
    spread: float
    #: Consequent of rule ``j = l1 + 5 l2``: ``-(10 (l1 - 2) + 2 (l2 - 2))``, 25 distinct values.
    consequents: Array
    #: The evaluation states ``(K, 2)``, uniform in ``[-pi/6, pi/6]^2``.
    states: Array

    @property
    def labels(self) -> list[tuple[int, int]]:
        """``(l1, l2)`` of each rule, the first input's label varying fastest."""
        return [(j % 5, j // 5) for j in range(25)]


def inference_problem(states: int = 64, seed: int = 0) -> InferenceProblem:
    """The 25-rule problem of the inference comparison, with ``states`` evaluation points from ``seed``."""
    spread = math.pi / 12
    consequents = np.array([-(10.0 * (j % 5 - 2) + 2.0 * (j // 5 - 2)) for j in range(25)])
    points = np.asarray(np.random.default_rng(seed).uniform(-2 * spread, 2 * spread, size=(states, 2)), np.float64)
    return InferenceProblem(np.arange(-2.0, 3.0) * spread, spread, consequents, points)


def _neurofuzzy_system(problem: InferenceProblem) -> tuple[FuzzySystem, GridRuleBase]:
    """FS-RCA with symmetric consequents (a_LR = 0) and unit credits: (10) is then the weighted average."""
    base = paper.pendulum_rule_base()
    ones = np.ones(base.rules)
    system = FuzzySystem(base, problem.consequents, ones, ones, Shape.type_iii(2.0))
    return system, base


def _numpy_inference(problem: InferenceProblem) -> Callable[[Array], float]:
    """The weighted average in numpy: label degrees, outer product, sum(a c) / sum(a)."""
    centres, spread, consequents = problem.centres, problem.spread, problem.consequents

    def infer(state: Array) -> float:
        z = (state[:, np.newaxis] - centres) / spread
        mu = 1.0 / (1.0 + z * z)
        a = np.multiply.outer(mu[1], mu[0]).ravel()
        return float(a @ consequents / a.sum())

    return infer


def _skfuzzy_inference(problem: InferenceProblem) -> tuple[Callable[[Array], float], str]:
    """scikit-fuzzy's control API (Mamdani only): generalized bell labels (``gbellmf`` with b = 1 is TYPE III,
    b = 2) sampled on a universe, product AND, min implication, max aggregation, centroid defuzzification over
    grid-point singletons."""
    fuzz = importlib.import_module("skfuzzy")
    ctrl = importlib.import_module("skfuzzy.control")
    span = 3 * problem.spread
    universe = np.linspace(-span, span, 1201)
    inputs = [ctrl.Antecedent(universe, name) for name in ("x1", "x2")]
    for variable in inputs:
        for k, c in enumerate(problem.centres):
            variable[f"L{k}"] = fuzz.gbellmf(universe, problem.spread, 1.0, c)
    # Consequents on a grid of step 0.5: the values are 2 apart, so each singleton spike stands alone.
    output_universe = np.arange(-30.0, 30.0 + 0.25, 0.5)
    output = ctrl.Consequent(output_universe, "u", defuzzify_method="centroid")
    for j, value in enumerate(problem.consequents):
        output[f"c{j}"] = np.where(np.isclose(output_universe, value), 1.0, 0.0)
    rules = [
        ctrl.Rule(inputs[0][f"L{l1}"] & inputs[1][f"L{l2}"], output[f"c{j}"], and_func=np.multiply)
        for j, (l1, l2) in enumerate(problem.labels)
    ]
    # cache=False: every state is new, as in a control loop (the cache would replay repeated states).
    simulation = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)

    def infer(state: Array) -> float:
        simulation.input["x1"] = float(state[0])
        simulation.input["x2"] = float(state[1])
        simulation.compute()
        return float(simulation.output["u"])

    what = (
        "scikit-fuzzy control (Mamdani): gbellmf(a=pi/12, b=1) labels on a 1201-point universe, product AND, "
        "min implication, max aggregation, centroid over grid-point singletons (weights A(2-A), not A)"
    )
    return infer, what


def _simpful_inference(problem: InferenceProblem) -> tuple[Callable[[Array], float], str]:
    """simpful's zero-order Sugeno: a custom TYPE III membership function, AND_PRODUCT, crisp consequents."""
    sf = importlib.import_module("simpful")

    class TypeIII(sf.MF_object):  # type: ignore[misc, name-defined]
        def __init__(self, centre: float, spread: float) -> None:
            self.centre, self.spread = centre, spread

        def _execute(self, x: float) -> float:
            z = (x - self.centre) / self.spread
            return 1.0 / (1.0 + z * z)

    system = sf.FuzzySystem(operators=["AND_PRODUCT"], show_banner=False, verbose=False)
    for name in ("x1", "x2"):
        sets = [sf.FuzzySet(function=TypeIII(c, problem.spread), term=f"L{k}") for k, c in enumerate(problem.centres)]
        system.add_linguistic_variable(name, sf.LinguisticVariable(sets, universe_of_discourse=[-1.0, 1.0]))
    for j, value in enumerate(problem.consequents):
        system.set_crisp_output_value(f"c{j}", float(value), verbose=False)
    rules = [f"IF (x1 IS L{l1}) AND (x2 IS L{l2}) THEN (u IS c{j})" for j, (l1, l2) in enumerate(problem.labels)]
    system.add_rules(rules, verbose=False)

    def infer(state: Array) -> float:
        system.set_variable("x1", float(state[0]), verbose=False)
        system.set_variable("x2", float(state[1]), verbose=False)
        return float(system.Sugeno_inference(["u"])["u"])

    what = "simpful Sugeno (zero order): custom TYPE III MF_object labels, AND_PRODUCT, crisp consequents"
    return infer, what


def _fuzzylite_inference(problem: InferenceProblem) -> tuple[Callable[[Array], float], str]:
    """pyfuzzylite's Takagi-Sugeno engine: Bell labels (slope 1 is TYPE III, b = 2), AlgebraicProduct conjunction,
    Constant consequents, WeightedAverage defuzzification."""
    fl = importlib.import_module("fuzzylite")
    span = 3 * problem.spread

    def variable(name: str) -> Any:
        terms = [fl.Bell(f"L{k}", float(c), problem.spread, 1.0) for k, c in enumerate(problem.centres)]
        return fl.InputVariable(name=name, minimum=-span, maximum=span, lock_range=False, terms=terms)

    inputs = [variable("x1"), variable("x2")]
    output = fl.OutputVariable(
        name="u",
        minimum=-30.0,
        maximum=30.0,
        lock_range=False,
        lock_previous=False,
        default_value=float("nan"),
        aggregation=None,
        defuzzifier=fl.WeightedAverage(),
        terms=[fl.Constant(f"c{j}", float(value)) for j, value in enumerate(problem.consequents)],
    )
    rules = [fl.Rule.create(f"if x1 is L{l1} and x2 is L{l2} then u is c{j}") for j, (l1, l2) in enumerate(problem.labels)]
    block = fl.RuleBlock(
        name="rules", conjunction=fl.AlgebraicProduct(), disjunction=None, implication=None, activation=fl.General(),
        rules=rules,
    )
    engine = fl.Engine(name="grid25", input_variables=inputs, output_variables=[output], rule_blocks=[block])
    x1, x2 = inputs

    def infer(state: Array) -> float:
        x1.value = float(state[0])
        x2.value = float(state[1])
        engine.process()
        # The engine keeps its values as arrays of shape (1,).
        return float(np.ravel(output.value)[0])

    what = "pyfuzzylite Takagi-Sugeno: Bell(width=pi/12, slope=1) labels, AlgebraicProduct AND, Constant, WeightedAverage"
    return infer, what


Builder = Callable[[InferenceProblem], tuple[Callable[[Array], float], str]]

#: The optional competitors: (key, importable module, distribution, builder, how to install it).
COMPETITORS: tuple[tuple[str, str, str, Builder, str], ...] = (
    ("skfuzzy", "skfuzzy", "scikit-fuzzy", _skfuzzy_inference, "pip install 'neurofuzzy[bench]'"),
    ("simpful", "simpful", "simpful", _simpful_inference, "pip install 'neurofuzzy[bench]'"),
    (
        "fuzzylite",
        "fuzzylite",
        "pyfuzzylite",
        _fuzzylite_inference,
        "pip install 'neurofuzzy[bench-fuzzylite]' in its own environment (pyfuzzylite needs numpy < 2)",
    ),
)


# --- The run ----------------------------------------------------------------------------------------------------


def _cycling(function: Callable[[Array], object], states: list[Array]) -> Callable[[], object]:
    """``function`` of the next state of an endless cycle over ``states``: a fresh input for every call."""
    following = itertools.cycle(states).__next__

    def call() -> object:
        return function(following())

    return call


def _machine() -> dict[str, Any]:
    """What the numbers depend on: interpreter, numpy and its BLAS, processor, versions."""
    import os

    info: dict[str, Any] = {
        "neurofuzzy": __version__,
        "python": sys.version.split()[0],
        "implementation": platform.python_implementation(),
        "numpy": np.__version__,
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": _processor(),
        "cpu_count": os.cpu_count(),
        "environment": {k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OMP_NUM_THREADS")},
    }
    try:
        threadpoolctl = importlib.import_module("threadpoolctl")
        info["blas"] = [
            {k: pool.get(k) for k in ("internal_api", "version", "architecture", "num_threads")}
            for pool in threadpoolctl.threadpool_info()
        ]
    except ImportError:
        info["blas"] = None
    return info


def _processor() -> str:
    """The model name from /proc/cpuinfo where there is one."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def _versions(distribution: str) -> Optional[str]:
    """The installed version of ``distribution``, or None."""
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def _steps(report: dict[str, Any], settings: Settings, say: Callable[[str], None]) -> None:
    """Controller.step / evaluate and the numpy twin, for both plants, outside and inside the deadzone."""
    setups: dict[str, tuple[Callable[[], Controller], Callable[[Controller], NumpyController], Any]] = {
        "pendulum": (paper.pendulum_controller, numpy_pendulum, paper.pendulum_plant()),
        "robot": (paper.robot_controller, numpy_robot, paper.robot_plant()),
    }
    results, checks = report["results"], report["checks"]
    for plant_name, (make, twin, plant) in setups.items():
        controller = make()
        initial = controller.parameters
        mirror = twin(controller)
        n, p = controller.subsystems, controller.order
        ref = np.asarray(plant.reference(0.0), dtype=np.float64)
        states = {
            # The paper's initial state against y_d(0): a large error, so the step adapts.
            "outside": np.asarray(plant.initial_state(), dtype=np.float64),
            # On the reference: e = 0, sigma = 0, inside the deadzone, no adaptation.
            "inside": np.ascontiguousarray(ref[:, :p]).ravel(),
        }
        for zone, x in states.items():
            probe = make()
            first = probe.step(x, ref, DT)
            checks[f"{plant_name}.{zone}.in_deadzone"] = bool(first.in_deadzone)
            checks[f"{plant_name}.{zone}.adapted"] = bool(first.adapted)
            twin_first = twin(make()).step(x, ref, DT)
            checks[f"{plant_name}.{zone}.numpy_max_abs_u_difference"] = float(np.max(np.abs(twin_first.u - first.u)))

            def reset(c: Any = controller, m: Any = mirror) -> None:
                c.set_parameters(initial)
                m.set_parameters(**blocks(initial))

            label = "adapts" if first.adapted else "in the deadzone, no adaptation"
            say(f"  {plant_name} step, {zone} the deadzone ({label})")
            results[f"{plant_name}.step.{zone}"] = measure(
                functools.partial(controller.step, x, ref, DT),
                f"Controller.step, {plant_name} (m = {controller.rules}, n = {n}), {zone} the deadzone ({label})",
                settings,
                settings.step_number,
                reset,
            )
            results[f"{plant_name}.numpy_step.{zone}"] = measure(
                functools.partial(mirror.step, x, ref, DT),
                f"numpy step, {plant_name}, {zone} the deadzone",
                settings,
                settings.step_number,
                reset,
            )
        x = states["outside"]
        controller.set_parameters(initial)
        mirror.set_parameters(**blocks(initial))
        say(f"  {plant_name} evaluate")
        results[f"{plant_name}.evaluate"] = measure(
            functools.partial(controller.evaluate, x, ref), f"Controller.evaluate, {plant_name} (inference only)", settings
        )
        results[f"{plant_name}.numpy_evaluate"] = measure(
            functools.partial(mirror.evaluate, x, ref), f"numpy evaluate, {plant_name} (inference only)", settings
        )


def _inference(report: dict[str, Any], settings: Settings, say: Callable[[str], None]) -> None:
    """The 25-rule system in neurofuzzy, numpy and each installed library, on the same states."""
    problem = inference_problem()
    system, base = _neurofuzzy_system(problem)
    results, checks, skipped = report["results"], report["checks"], report["skipped"]
    states = [np.ascontiguousarray(s) for s in problem.states]
    expected = np.array([system.centre_average(s) for s in states])
    say("  inference: neurofuzzy, numpy")
    results["inference.centre_average"] = measure(
        _cycling(system.centre_average, states),
        "FuzzySystem.centre_average, 25 rules",
        settings,
    )
    results["inference.firing_strengths"] = measure(
        _cycling(base.firing_strengths, states),
        "GridRuleBase.firing_strengths, 25 rules",
        settings,
    )
    infer = _numpy_inference(problem)
    checks["inference.numpy.max_abs_difference"] = float(np.max(np.abs([infer(s) - e for s, e in zip(states, expected)])))
    results["inference.numpy"] = measure(_cycling(infer, states), "numpy weighted average, 25 rules", settings)
    for key, module, distribution, build, install in COMPETITORS:
        with warnings.catch_warnings():
            # Third-party deprecation notices are not part of the measurement.
            warnings.simplefilter("ignore")
            try:
                importlib.import_module(module)
            except ImportError as error:
                skipped[key] = f"not installed ({error}); {install}"
                say(f"  inference: {key} skipped: not installed; {install}")
                continue
            say(f"  inference: {key} {_versions(distribution)}")
            # simpful announces the model type it detects.
            with contextlib.redirect_stdout(io.StringIO()):
                infer_other, what = build(problem)
                got = np.array([infer_other(s) for s in states])
            checks[f"inference.{key}.max_abs_difference"] = float(np.max(np.abs(got - expected)))
            results[f"inference.{key}"] = measure(_cycling(infer_other, states), what, settings)


def _loops(report: dict[str, Any], settings: Settings, say: Callable[[str], None]) -> None:
    """The closed loops of section 7 driven from Python: whole call and the loop alone."""
    results, checks = report["results"], report["checks"]
    for plant_name, run_loop in (("robot", paper.run_robot), ("pendulum", paper.run_pendulum)):
        say(f"  {plant_name} closed loop, {settings.loop_t_end:g} s at 1 kHz")
        total: list[float] = []
        loop: list[float] = []
        last: Any = None
        for _ in range(settings.loop_repeats):
            start = time.perf_counter_ns()
            last = run_loop(t_end=settings.loop_t_end, progress=False)
            total.append((time.perf_counter_ns() - start) * 1e-9)
            loop.append(last.wall_time_s)
        steps = len(last)
        what = f"paper.run_{plant_name}(t_end={settings.loop_t_end:g}): {steps} steps, controller + RK4 plant"
        results[f"{plant_name}.closed_loop"] = _statistics(total, 1, what + ", whole call (with set-up)")
        results[f"{plant_name}.closed_loop.loop_only"] = _statistics(loop, 1, what + ", the loop alone")
        results[f"{plant_name}.closed_loop.per_step"] = _statistics([t / steps for t in loop], steps, what + ", per step")
        checks[f"{plant_name}.closed_loop.steps"] = steps
        checks[f"{plant_name}.closed_loop.simulated_s"] = settings.loop_t_end


#: What a quick run's report says of its times.
QUICK_NOTE = "quick run: each measurement from a few short batches, to check that it runs; not times to compare"

#: The ratios reported: (name, numerator key, denominator key).
RATIOS = (
    ("pendulum numpy step / Controller.step, outside", "pendulum.numpy_step.outside", "pendulum.step.outside"),
    ("pendulum numpy step / Controller.step, inside", "pendulum.numpy_step.inside", "pendulum.step.inside"),
    ("robot numpy step / Controller.step, outside", "robot.numpy_step.outside", "robot.step.outside"),
    ("robot numpy step / Controller.step, inside", "robot.numpy_step.inside", "robot.step.inside"),
    ("pendulum numpy evaluate / Controller.evaluate", "pendulum.numpy_evaluate", "pendulum.evaluate"),
    ("robot numpy evaluate / Controller.evaluate", "robot.numpy_evaluate", "robot.evaluate"),
    ("numpy / FuzzySystem.centre_average", "inference.numpy", "inference.centre_average"),
    ("skfuzzy / FuzzySystem.centre_average", "inference.skfuzzy", "inference.centre_average"),
    ("simpful / FuzzySystem.centre_average", "inference.simpful", "inference.centre_average"),
    ("fuzzylite / FuzzySystem.centre_average", "inference.fuzzylite", "inference.centre_average"),
    ("centre_average / firing_strengths", "inference.centre_average", "inference.firing_strengths"),
)


def run(quick: bool = False, out: Optional[Path] = None, say: Callable[[str], None] = print) -> dict[str, Any]:
    """Measures everything; writes the report to ``out`` (JSON) when given and returns it.

    The report: ``meta`` (machine, versions, settings), ``results`` (name -> ``what``, ``median_s``, ``q1_s``,
    ``q3_s``, ``iqr_s``, ``min_s``, ``max_s``, ``repeats``, ``number``; per call), ``ratios`` (name ->
    ``numerator``, ``denominator``, ``ratio`` of the medians), ``checks`` (agreement of the competitors' outputs,
    deadzone states) and ``skipped`` (library -> why).
    """
    settings = Settings.quick() if quick else Settings()
    meta = _machine()
    meta["quick"] = quick
    meta["settings"] = settings.__dict__.copy()
    meta["libraries"] = {key: _versions(distribution) for key, _, distribution, _, _ in COMPETITORS}
    report: dict[str, Any] = {"meta": meta, "results": {}, "ratios": {}, "checks": {}, "skipped": {}}
    say(f"neurofuzzy {__version__} benchmark")
    if quick:
        say(QUICK_NOTE)
    _steps(report, settings, say)
    _inference(report, settings, say)
    _loops(report, settings, say)
    results = report["results"]
    for name, numerator, denominator in RATIOS:
        if numerator in results and denominator in results:
            value = results[numerator]["median_s"] / results[denominator]["median_s"]
            report["ratios"][name] = {"numerator": numerator, "denominator": denominator, "ratio": value}
    say("")
    say(format_report(report))
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(report, indent=2) + "\n")
        say(f"wrote {out}")
    return report


def _time(seconds: float) -> str:
    """A time with a unit that keeps three or four digits."""
    if seconds >= 1.0:
        return f"{seconds:.3f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.3f} ms"
    return f"{seconds * 1e6:.2f} us"


def format_report(report: dict[str, Any]) -> str:
    """The table of medians and IQRs and the table of ratios, as text."""
    lines = [QUICK_NOTE] if report["meta"].get("quick") else []
    lines.append(f"{'measurement':42s} {'median':>12s} {'IQR':>12s} {'batches x calls':>16s}")
    for name, r in report["results"].items():
        counts = f"{r['repeats']} x {r['number']}"
        lines.append(f"{name:42s} {_time(r['median_s']):>12s} {_time(r['iqr_s']):>12s} {counts:>16s}")
    lines.append("")
    lines.append(f"{'ratio of medians':50s} {'ratio':>10s}")
    for name, r in report["ratios"].items():
        lines.append(f"{name:50s} {r['ratio']:>10.1f}")
    for key, why in report["skipped"].items():
        lines.append(f"skipped {key}: {why}")
    return "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``pybench.py [--quick] [--out FILE.json]``, the options of ``python -m neurofuzzy bench``; returns the exit
    status."""
    from neurofuzzy.__main__ import bench_arguments

    parser = argparse.ArgumentParser(prog="pybench.py", description="The Python benchmark (docs/benchmarks-python.md).")
    bench_arguments(parser)
    args = parser.parse_args(argv)
    run(quick=args.quick, out=args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
