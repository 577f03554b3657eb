"""Property tests of the binding (Hypothesis): finite in, finite out; every rejected call names its argument and
changes nothing; designs round-trip as plain data; and a stateful test that mixes steps, parameter writes,
freezing and pickling, valid and invalid, against a twin controller."""

from __future__ import annotations

import copy
import math
import pickle
from typing import Any

import numpy as np
import pytest

import neurofuzzy as nf

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule  # noqa: E402

# Measurements and references: mostly of a physical size, but any finite float may come (a huge one must be an error
# naming the quantity that overflowed, or a finite step).
MEASUREMENT = 1e300
FINITE = st.floats(allow_nan=False, allow_infinity=False)
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])
SHAPES = [nf.Shape.type_i(1.5), nf.Shape.type_ii(2.0), nf.Shape.type_iii(2.0), nf.Shape.type_iv(2.0, -3.0, 0.0)]
LABELS = [
    nf.Membership.gaussian(-0.5, 0.7),
    nf.Membership.lr(0.5, 0.4, 0.9, nf.Shape.type_iii(2.0)),
    nf.Membership.sigmoid_falling(-1.0, 5.0),
    nf.Membership.sigmoid_rising(1.0, 5.0),
    nf.Membership.lr(0.0, 0.6, 0.6, nf.Shape.type_i(1.0)),
]
# Arguments of the wrong type for a float.
NOT_NUMBERS = st.sampled_from(["0.5", True, False, None, b"1", [1.0, "a"], {"a": 1}, object()])

SETTINGS = settings(deadline=None, max_examples=60, suppress_health_check=[HealthCheck.too_slow], database=None)


@SETTINGS
@given(shape=st.sampled_from(SHAPES), x=FINITE)
def test_shapes_map_finite_to_finite(shape: nf.Shape, x: float) -> None:
    value = shape.eval(x)
    assert 0.0 <= value <= 1.0
    level = min(1.0, abs(x) / 1e300)  # any level in [0, 1] (and the clamp beyond it)
    inverse = shape.inverse(level if level > 0 else abs(x))
    assert inverse >= 0.0  # inf only at level 0 for TYPE II and III, as documented
    assert math.isfinite(shape.spread_regressor(level))


@SETTINGS
@given(label=st.sampled_from(LABELS), s=st.lists(FINITE, min_size=1, max_size=8))
def test_degrees_are_in_the_unit_interval(label: nf.Membership, s: list[float]) -> None:
    degrees = label.degree(s)
    assert np.all((degrees >= 0.0) & (degrees <= 1.0))
    assert label.degree(s[0]) == degrees[0]


@SETTINGS
@given(label=st.sampled_from(LABELS), bad=NON_FINITE, at=st.integers(0, 3))
def test_non_finite_degrees_are_refused(label: nf.Membership, bad: float, at: int) -> None:
    s = [0.0] * 4
    s[at] = bad
    with pytest.raises(nf.NonFiniteError, match="`s`"):
        label.degree(s)


@SETTINGS
@given(value=NOT_NUMBERS, argument=st.sampled_from(["centre", "width"]))
def test_wrong_types_name_the_argument(value: Any, argument: str) -> None:
    kwargs: dict[str, Any] = {"centre": 0.0, "width": 1.0, argument: value}
    with pytest.raises(TypeError, match=f"`{argument}` must be a real number"):
        nf.Membership.gaussian(**kwargs)


@st.composite
def designs(draw: st.DrawFn) -> nf.Design:
    """Small valid designs: real stable poles (so every alpha is Hurwitz), 1-2 subsystems of order 1-2."""
    n = draw(st.integers(1, 2))
    p = draw(st.integers(1, 2))
    alpha = []
    for _ in range(n):
        poles = [-draw(st.floats(0.5, 20.0)) for _ in range(p)]
        alpha.append(list(np.poly(poles)[1:][::-1]))
    inputs = draw(st.lists(st.integers(0, n * p - 1), min_size=1, max_size=2, unique=True))
    labels = [draw(st.lists(st.sampled_from(LABELS), min_size=1, max_size=3)) for _ in inputs]
    symmetric = n > 1 and draw(st.booleans())
    credits = draw(st.floats(0.1, 10.0))
    q = draw(st.floats(0.5, 20.0))
    gamma = max(nf.gamma_star(nf.companion(a), nf.input_vector(p), q * np.eye(p)) for a in alpha)
    return nf.Design(
        nf.GridRuleBase(inputs, labels),
        alpha,
        q=q,
        rho=gamma * draw(st.floats(1.2, 5.0)),
        gain_centres=draw(st.floats(0.1, 100.0)),
        gain_spreads=draw(st.floats(0.1, 100.0)),
        gain_credits=credits,
        bound_centres=draw(st.floats(0.5, 50.0)),
        bound_spreads=draw(st.floats(0.5, 10.0)),
        bound_credits=draw(st.floats(0.5, 5.0)),
        deadzone=draw(st.floats(0.0, 0.1)),
        delta=draw(st.floats(0.01, 0.5)),
        projection=draw(st.sampled_from(["componentwise", "radial"])),
        symmetric=symmetric,
        adapt_spreads=draw(st.booleans()),
    )


@SETTINGS
@given(design=designs())
def test_designs_round_trip_as_plain_data(design: nf.Design) -> None:
    data = design.to_dict()
    again = nf.Design.from_dict(copy.deepcopy(data))
    assert again == design and again.to_dict() == data
    assert pickle.loads(pickle.dumps(design, 0)) == design


def state_of(c: nf.Controller) -> tuple[Any, ...]:
    """Everything observable about a controller, bit for bit."""
    p = c.parameters
    return (
        p.theta_c.tobytes(),
        p.theta_a.tobytes(),
        p.omega.tobytes(),
        tuple(sorted(c.counters().items())),
        c.frozen,
        tuple(c.strengths(i).tobytes() for i in range(c.subsystems)),
    )


def vector(n: int, bound: float = MEASUREMENT) -> st.SearchStrategy[list[float]]:
    entry = st.one_of(st.floats(-10.0, 10.0), st.floats(-bound, bound))
    return st.lists(entry, min_size=n, max_size=n)


class ControllerMachine(RuleBasedStateMachine):
    """A controller and its twin: the twin takes only the calls the controller accepted, so after a rejected call
    the two must be bit-identical, and after an accepted one they must have computed bit-identical results."""

    controller: nf.Controller
    twin: nf.Controller

    def __init__(self) -> None:
        super().__init__()
        self.ready = False

    @initialize(design=designs())
    def build(self, design: nf.Design) -> None:
        self.controller = nf.Controller(design)
        self.twin = nf.Controller(design)
        self.design = design
        self.ready = True

    @property
    def n(self) -> int:
        return self.design.subsystems

    @property
    def p(self) -> int:
        return self.design.order

    def attempt(self, call: str, *args: Any, **options: Any) -> Any:
        """Calls `call` on the controller; on success on the twin as well, with equal results; on failure the
        error must be one of the documented ones, naming something, and nothing may have changed."""
        before = state_of(self.controller)
        try:
            result = getattr(self.controller, call)(*args, **options)
        except (nf.NeuroFuzzyError, TypeError, IndexError) as error:
            if not isinstance(error, nf.SingularError):  # a property of the state, not of one argument
                assert "`" in str(error), f"{call}: {error} names no argument"
            assert state_of(self.controller) == before == state_of(self.twin)
            return None
        twin_result = getattr(self.twin, call)(*args, **options)
        if isinstance(result, nf.StepResult):
            assert result.u.tobytes() == twin_result.u.tobytes()
            assert result.sigma.tobytes() == twin_result.sigma.tobytes()
            assert np.float64(result.lyapunov).tobytes() == np.float64(twin_result.lyapunov).tobytes()
            assert np.all(np.isfinite(result.u)) and np.all(np.isfinite(result.sigma))
            assert math.isfinite(result.lyapunov) and result.lyapunov >= 0.0
            self.check_box()
        return result

    def check_box(self) -> None:
        if self.design.projection != "componentwise":
            return
        p, b = self.controller.parameters, self.design.bounds
        layer = b["boundary_layer"]
        assert np.abs(p.theta_c).max() <= b["centres"] + layer
        assert np.abs(p.theta_a).max() <= b["spreads"] + layer
        assert np.abs(p.omega).max() <= b["credits"] + layer

    @precondition(lambda self: self.ready)
    @rule(data=st.data(), dt=st.floats(1e-4, 0.05))
    def step(self, data: st.DataObject, dt: float) -> None:
        x = data.draw(vector(self.n * self.p))
        reference = np.array(data.draw(vector(self.n * (self.p + 1), 10.0))).reshape(self.n, self.p + 1)
        self.attempt("step", np.array(x), reference, dt)

    @precondition(lambda self: self.ready)
    @rule(data=st.data(), dt=st.floats(1e-4, 0.05), hold=st.sampled_from(["last", "zero"]), limited=st.booleans())
    def held_step(self, data: st.DataObject, dt: float, hold: str, limited: bool) -> None:
        """A dropout: the control is held (within limits, if any), so a restored controller must hold the same."""
        x = np.full(self.n * self.p, math.nan)
        reference = np.zeros((self.n, self.p + 1))
        limits = {"input_limits": np.array(data.draw(vector(self.n, 10.0))) ** 2 + 1e-3} if limited else {}
        self.attempt("step", x, reference, dt, **limits, on_missing=hold)

    @precondition(lambda self: self.ready)
    @rule(data=st.data(), dt=st.floats(1e-4, 0.05), saturation=st.sampled_from(["regressor", "pause_channel", "pause_all"]))
    def limited_step(self, data: st.DataObject, dt: float, saturation: str) -> None:
        x = data.draw(vector(self.n * self.p))
        reference = np.array(data.draw(vector(self.n * (self.p + 1), 10.0))).reshape(self.n, self.p + 1)
        limits = np.array(data.draw(vector(self.n, 10.0))) ** 2 + 1e-3
        self.attempt("step", np.array(x), reference, dt, input_limits=limits, saturation=saturation)

    @precondition(lambda self: self.ready)
    @rule(data=st.data(), kind=st.sampled_from(["nan-x", "short-x", "dt", "bool-dt", "inf-reference", "text"]))
    def bad_step(self, data: st.DataObject, kind: str) -> None:
        x = np.zeros(self.n * self.p)
        reference = np.zeros((self.n, self.p + 1))
        dt: Any = 1e-3
        if kind == "nan-x":
            x[data.draw(st.integers(0, x.size - 1))] = math.nan
        elif kind == "short-x":
            x = x[1:]
        elif kind == "dt":
            dt = data.draw(st.sampled_from([0.0, -1e-3, math.nan, math.inf]))
        elif kind == "bool-dt":
            dt = True
        elif kind == "inf-reference":
            reference[-1, -1] = math.inf
        else:
            x = "0.1"  # type: ignore[assignment]
        before = state_of(self.controller)
        assert self.attempt("step", x, reference, dt) is None
        assert state_of(self.controller) == before

    @precondition(lambda self: self.ready)
    @rule(data=st.data(), scale=st.sampled_from([0.5, 1.0, 2.0, 1e6]), asymmetric=st.booleans())
    def write_parameters(self, data: st.DataObject, scale: float, asymmetric: bool) -> None:
        """Parameters anywhere from well inside the box to far outside it, symmetric or not."""
        n, m, b = self.n, self.design.rules, self.design.bounds
        unit = st.floats(-1.0, 1.0)
        theta_c = np.array(data.draw(st.lists(unit, min_size=n * m, max_size=n * m))).reshape(n, m)
        omega = np.array(data.draw(st.lists(unit, min_size=n * n * m, max_size=n * n * m))).reshape(n, n, m)
        if not asymmetric:
            omega = (omega + omega.transpose(1, 0, 2)) / 2
        parameters = nf.Parameters(theta_c * b["centres"] * scale, np.zeros((n, m)), omega * b["credits"] * scale)
        self.attempt("set_parameters", parameters)

    @precondition(lambda self: self.ready)
    @rule(frozen=st.one_of(st.booleans(), st.sampled_from([0, 1, "yes", None])))
    def freeze(self, frozen: Any) -> None:
        self.attempt("freeze", frozen)

    @precondition(lambda self: self.ready)
    @rule(protocol=st.integers(0, pickle.HIGHEST_PROTOCOL), deep=st.booleans())
    def restore(self, protocol: int, deep: bool) -> None:
        """Pickling (or deep-copying) any reachable state and resuming from the copy changes nothing."""
        before = state_of(self.controller)
        self.controller = copy.deepcopy(self.controller) if deep else pickle.loads(pickle.dumps(self.controller, protocol))
        assert state_of(self.controller) == before

    @precondition(lambda self: self.ready)
    @rule(key=st.sampled_from(["counters", "frozen", "parameters", "x"]))
    def bad_restore(self, key: str) -> None:
        state = self.controller.__getstate__()
        state[key] = {"counters": {"steps": -1}, "frozen": 2, "parameters": None, "x": [0.0] * 99}[key]
        self.attempt("__setstate__", state)

    @invariant()
    def twins_agree(self) -> None:
        if self.ready:
            assert state_of(self.controller) == state_of(self.twin)


ControllerMachine.TestCase.settings = settings(
    deadline=None,
    max_examples=30,
    stateful_step_count=20,
    suppress_health_check=[HealthCheck.too_slow],
    database=None,
)
TestControllerMachine = ControllerMachine.TestCase
