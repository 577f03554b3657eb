"""The Controller binding: one step against numpy, the Lyapunov identity of docs/design.md section 4, bad input,
pickling."""

from __future__ import annotations

import copy
import pickle
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

import neurofuzzy as nf


# Label (centre, left spread, right spread) of each input; TYPE III with b = 2.
LABELS = [(-1.0, 0.8, 1.1), (0.0, 0.7, 0.6), (1.2, 0.9, 0.9)]


def type_iii(s: float, centre: float, left: float, right: float) -> float:
    """The TYPE III (b = 2) LR degree (12), (14)."""
    z = (centre - s) / left if s <= centre else (s - centre) / right
    return 1.0 / (1.0 + z * z)


def rule_base(inputs: list[int], shift: float = 0.0) -> nf.GridRuleBase:
    shape = nf.Shape.type_iii(2.0)
    labels = [nf.LrSet(c + shift, left, right, shape) for c, left, right in LABELS]
    return nf.GridRuleBase(inputs, [labels] * len(inputs))


def strengths(x: np.ndarray, inputs: list[int], shift: float = 0.0) -> np.ndarray:
    """Firing strengths by product of degrees, the first input's label varying fastest."""
    a = np.ones(1)
    for k in inputs:
        mu = np.array([type_iii(x[k], c + shift, left, right) for c, left, right in LABELS])
        a = np.kron(mu, a)
    return a


@dataclass
class Case:
    """A controller and what the numpy transcription needs to reproduce it."""

    controller: nf.Controller
    inputs: list[list[int]]
    shifts: list[float]
    alpha: np.ndarray
    gains: dict[str, np.ndarray]
    symmetric: bool
    q: np.ndarray
    rho: float

    @property
    def n(self) -> int:
        return int(self.alpha.shape[0])

    @property
    def p(self) -> int:
        return int(self.alpha.shape[1])


def make_case(rng: np.random.Generator, n: int, p: int, symmetric: bool, deadzone: float = 0.0) -> Case:
    """A controller with random parameters well inside the box, so no projection acts."""
    if n == 1:
        inputs, shifts = [[0, 1]], [0.0]
    elif symmetric:
        inputs, shifts = [[0, p], [0, p]], [0.0, 0.0]
    else:
        inputs, shifts = [[0, p], [1, p + 1]], [0.0, 0.3]
    alpha = np.array([[6.0, 11.0, 6.0][:p] if p == 3 else [2.0, 3.0] for _ in range(n)])
    alpha[:, 0] += rng.uniform(0.0, 0.5, size=n)  # still Hurwitz: a larger constant term keeps stable poles
    m = 9
    gains = {
        "centres": rng.uniform(0.5, 2.0, size=n),
        "spreads": rng.uniform(0.5, 2.0, size=n),
        "credits": rng.uniform(0.5, 2.0, size=(n, n)),
    }
    if symmetric:
        gains["credits"] = (gains["credits"] + gains["credits"].T) / 2
    omega = 0.1 * rng.normal(size=(n, n, m))
    if symmetric:
        omega = (omega + omega.transpose(1, 0, 2)) / 2
    q = np.diag(rng.uniform(1.0, 10.0, size=p))
    rho = 2.0
    design = nf.Design(
        [rule_base(k, s) for k, s in zip(inputs, shifts)],
        alpha,
        q=q,
        rho=rho,
        gain_centres=gains["centres"],
        gain_spreads=gains["spreads"],
        gain_credits=gains["credits"],
        bound_centres=100.0,
        bound_spreads=100.0,
        bound_credits=100.0,
        deadzone=deadzone,
        delta=1e-3,
        symmetric=symmetric,
        adapt_spreads=True,
    )
    controller = nf.Controller(design, nf.Parameters(rng.normal(size=(n, m)), rng.normal(size=(n, m)), omega))
    return Case(controller, inputs, shifts, alpha, gains, symmetric, q, rho)


def blocks(parameters: nf.Parameters) -> dict[str, np.ndarray]:
    """The learned blocks by name."""
    return {"theta_c": parameters.theta_c, "theta_a": parameters.theta_a, "omega": parameters.omega}


def numpy_step(case: Case, params: dict[str, np.ndarray], x: np.ndarray, ref: np.ndarray, dt: float) -> dict[str, Any]:
    """docs/design.md sections 3-4 in numpy: u, sigma, V and the updated parameters."""
    n, p = case.n, case.p
    riccati = case.controller.design.riccati
    xs = x.reshape(n, p)
    e = xs - ref[:, :p]
    a = [strengths(x, case.inputs[i], case.shifts[i]) for i in range(n)]
    s = [np.sqrt(ai * (1.0 - ai)) for ai in a]
    tc, ta, om = params["theta_c"], params["theta_a"], params["omega"]
    f_hat = np.array([tc[i] @ a[i] - ta[i] @ s[i] for i in range(n)])
    g_hat = np.array([[om[i, j] @ a[i] + (i == j) for j in range(n)] for i in range(n)])
    r = ref[:, p] - np.einsum("ij,ij->i", case.alpha, e)
    u = np.linalg.solve(g_hat, f_hat + r)
    pe = np.einsum("ijk,ik->ij", riccati, e)
    sigma = pe[:, -1]
    lyapunov = 0.5 * float(np.einsum("ij,ij->", e, pe))
    tc2, ta2, om2 = tc.copy(), ta.copy(), om.copy()
    g = case.gains
    for i in range(n):
        tc2[i] += dt * g["centres"][i] * (-a[i]) * sigma[i]
        ta2[i] += dt * g["spreads"][i] * s[i] * sigma[i]
    raw = np.array([[g["credits"][i, j] * a[i] * u[j] * sigma[i] for j in range(n)] for i in range(n)])
    if case.symmetric:
        raw = (raw + raw.transpose(1, 0, 2)) / 2
    om2 += dt * raw
    return {"u": u, "sigma": sigma, "lyapunov": lyapunov, "theta_c": tc2, "theta_a": ta2, "omega": om2, "a": a, "s": s, "e": e}


def sample(rng: np.random.Generator, n: int, p: int) -> tuple[np.ndarray, np.ndarray]:
    """A state of shape (n*p,) and a reference of shape (n, p+1)."""
    return rng.uniform(-1.0, 1.0, size=n * p), rng.uniform(-0.5, 0.5, size=(n, p + 1))

CASES = [(1, 2, False), (1, 3, False), (2, 2, False), (2, 2, True)]
IDS = ["n1p2", "n1p3", "n2-general", "n2-symmetric"]


@pytest.mark.parametrize(("n", "p", "symmetric"), CASES, ids=IDS)
def test_one_step_equals_numpy(rng: np.random.Generator, n: int, p: int, symmetric: bool) -> None:
    case = make_case(rng, n, p, symmetric)
    c = case.controller
    before = blocks(c.parameters)
    x, ref = sample(rng, n, p)
    dt = 1e-2
    expected = numpy_step(case, before, x, ref, dt)
    result = c.step(x, ref, dt)
    assert result.adapted and not result.in_deadzone and result.projected == 0 and not result.supervised
    np.testing.assert_allclose(result.u, expected["u"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(result.sigma, expected["sigma"], rtol=1e-12, atol=1e-12)
    assert result.lyapunov == pytest.approx(expected["lyapunov"], rel=1e-12)
    after = blocks(c.parameters)
    for key in ("theta_c", "theta_a", "omega"):
        np.testing.assert_allclose(after[key], expected[key], rtol=1e-12, atol=1e-12, err_msg=key)
    for i in range(n):
        np.testing.assert_allclose(c.strengths(i), expected["a"][i], rtol=1e-12, atol=1e-15)
    if symmetric:
        assert np.array_equal(after["omega"], after["omega"].transpose(1, 0, 2))
    # The (n, p) layout of x is the same state.
    again = make_case(np.random.default_rng(1), n, p, symmetric).controller
    again.set_parameters(nf.Parameters(**before))
    assert np.array_equal(again.evaluate(x.reshape(n, p), ref), again.evaluate(x, ref))


@pytest.mark.parametrize(("n", "p", "symmetric"), CASES, ids=IDS)
def test_lyapunov_derivative_of_the_ideal_case(rng: np.random.Generator, n: int, p: int, symmetric: bool) -> None:
    """On a plant the fuzzy system represents exactly (f = -f^(theta*), G = G^(theta*)), the law (34) gives
    dV/dt = -e^T Q e / 2 - sigma^2 / (2 rho^2) with V = e^T P e / 2 + theta~^T R theta~ / 2, (40)-(46)."""
    case = make_case(rng, n, p, symmetric)
    c = case.controller
    star = blocks(make_case(np.random.default_rng(7), n, p, symmetric).controller.parameters)  # theta*
    before = blocks(c.parameters)
    x, ref = sample(rng, n, p)
    dt = 1e-2
    result = c.step(x, ref, dt)
    assert result.adapted and result.projected == 0 and not result.supervised
    after = blocks(c.parameters)
    rate = {k: (after[k] - before[k]) / dt for k in before}  # forward Euler: exactly the rate of (34)

    reference_model = numpy_step(case, star, x, ref, dt)
    a, s, e = reference_model["a"], reference_model["s"], reference_model["e"]
    u = result.u
    riccati = c.design.riccati
    v_dot_error = 0.0
    v_dot_parameters = {+1: 0.0, -1: 0.0}
    g = case.gains
    for i in range(n):
        f = -(star["theta_c"][i] @ a[i] - star["theta_a"][i] @ s[i])
        y_p = f + sum((star["omega"][i, j] @ a[i] + (i == j)) * u[j] for j in range(n))
        e_dot = np.append(e[i][1:], y_p - ref[i, p])
        v_dot_error += float(e[i] @ riccati[i] @ e_dot)
        tilde = {k: before[k][i] - star[k][i] for k in before}
        for sign in (+1, -1):
            v_dot_parameters[sign] += sign * (
                tilde["theta_c"] @ rate["theta_c"][i] / g["centres"][i]
                + tilde["theta_a"] @ rate["theta_a"][i] / g["spreads"][i]
                + sum(tilde["omega"][j] @ rate["omega"][i, j] / g["credits"][i, j] for j in range(n))
            )
    sigma = result.sigma
    expected = sum(-0.5 * e[i] @ case.q @ e[i] - sigma[i] ** 2 / (2 * case.rho**2) for i in range(n))
    scale = abs(v_dot_error) + abs(v_dot_parameters[+1]) + abs(expected)
    # Relative to the size of the terms that cancel; (39)'s averaged credit updates keep the identity because
    # theta~ and R are symmetric in (i, j).
    assert abs(v_dot_error + v_dot_parameters[+1] - expected) <= 1e-9 * scale
    # The opposite sign of the law breaks the identity, so this test can fail.
    assert abs(v_dot_error + v_dot_parameters[-1] - expected) > 1e-3 * scale


def snapshot(c: nf.Controller) -> tuple[dict[str, np.ndarray], dict[str, int], bool]:
    return blocks(c.parameters), c.counters(), c.frozen


def assert_unchanged(c: nf.Controller, before: tuple[dict[str, np.ndarray], dict[str, int], bool]) -> None:
    params, counters, frozen = snapshot(c)
    for key, value in before[0].items():
        assert np.array_equal(params[key], value), key
    assert counters == before[1] and frozen == before[2]


BAD_STEPS: list[tuple[str, type[Exception], str, Callable[[np.ndarray, np.ndarray], tuple[Any, Any, Any]]]] = [
    ("nan-x", nf.NonFiniteError, "x", lambda x, r: (np.where(np.arange(x.size) == 1, np.nan, x), r, 1e-3)),
    ("inf-x", nf.NonFiniteError, "x", lambda x, r: (np.full_like(x, np.inf), r, 1e-3)),
    ("short-x", nf.DimensionError, "`x` has shape \\(3,\\), needs shape \\(4,\\) or \\(2, 2\\)", lambda x, r: (x[:3], r, 1e-3)),
    ("x-transposed", nf.DimensionError, "`x`", lambda x, r: (x.reshape(2, 2)[:, :1], r, 1e-3)),
    ("reference-shape", nf.DimensionError, "`reference` has shape \\(2, 2\\), needs shape \\(2, 3\\)", lambda x, r: (x, r[:, :2], 1e-3)),
    ("nan-reference", nf.NonFiniteError, "reference", lambda x, r: (x, r * np.nan, 1e-3)),
    ("zero-dt", nf.DesignError, "dt", lambda x, r: (x, r, 0.0)),
    ("negative-dt", nf.DesignError, "dt", lambda x, r: (x, r, -1e-3)),
    ("nan-dt", nf.NonFiniteError, "dt", lambda x, r: (x, r, float("nan"))),
    ("string-x", TypeError, "`x`", lambda x, r: ("0.1", r, 1e-3)),
    ("bool-dt", TypeError, "`dt` must be a real number \\(float or int\\), got bool", lambda x, r: (x, r, True)),
    ("string-dt", TypeError, "`dt` must be a real number", lambda x, r: (x, r, "0.001")),
    ("bool-x", TypeError, "`x` must be a float or an array of floats, got list", lambda x, r: ([True] * 4, r, 1e-3)),
    ("array-dt", TypeError, "`dt` must be a real number \\(float or int\\), got ndarray", lambda x, r: (x, r, np.ones(1) * 1e-3)),
    ("numpy-bool-dt", TypeError, "`dt` must be a real number", lambda x, r: (x, r, np.bool_(True))),
]


def test_numpy_scalars_are_numbers(rng: np.random.Generator) -> None:
    c = make_case(rng, 1, 2, symmetric=False).controller
    twin = copy.deepcopy(c)
    x, ref = sample(rng, 1, 2)
    expected = c.step(x, ref, 1e-3).u
    for dt in (np.float64(1e-3), np.float32(1e-3), np.array(1e-3)):
        again = copy.deepcopy(twin)
        assert np.allclose(again.step(x, ref, dt).u, expected, rtol=1e-6)
    assert nf.Shape.type_iii(np.int64(2)) == nf.Shape.type_iii(2.0)


@pytest.mark.parametrize(("label", "error", "match", "make"), BAD_STEPS, ids=[b[0] for b in BAD_STEPS])
def test_bad_step_input_raises_and_changes_nothing(
    rng: np.random.Generator,
    label: str,
    error: type[Exception],
    match: str,
    make: Callable[[np.ndarray, np.ndarray], tuple[Any, Any, Any]],
) -> None:
    c = make_case(rng, 2, 2, symmetric=True).controller
    x, ref = sample(rng, 2, 2)
    c.step(x, ref, 1e-3)
    before = snapshot(c)
    with pytest.raises(error, match=match):
        c.step(*make(x, ref))
    assert_unchanged(c, before)
    with pytest.raises(error):
        if label.endswith("dt"):
            raise error("dt")  # evaluate has no dt
        c.evaluate(*make(x, ref)[:2])
    assert_unchanged(c, before)


def test_bad_parameters_raise_and_change_nothing(rng: np.random.Generator) -> None:
    c = make_case(rng, 2, 2, symmetric=True).controller
    before = snapshot(c)
    theta = before[0]
    asymmetric = theta["omega"].copy()
    asymmetric[0, 1, 0] += 0.1
    cases: list[tuple[type[Exception], str, dict[str, Any]]] = [
        (nf.DimensionError, "`theta_c` has shape \\(2, 8\\), needs shape \\(2, 9\\)", {"theta_c": theta["theta_c"][:, :8]}),
        (nf.DimensionError, "`omega`", {"omega": theta["omega"][0]}),
        (nf.NonFiniteError, "theta_a", {"theta_a": theta["theta_a"] * np.inf}),
        (nf.NonFiniteError, "omega", {"theta_c": theta["theta_c"] + 1.0, "omega": theta["omega"] * np.nan}),
        (nf.DesignError, "theta_c", {"theta_c": theta["theta_c"] + 1e6}),
        (nf.DesignError, "symmetric", {"theta_c": theta["theta_c"] + 1.0, "omega": asymmetric}),
    ]
    for error, match, kwargs in cases:
        with pytest.raises(error, match=match):
            c.set_parameters(c.parameters.replace(**kwargs))
        assert_unchanged(c, before)
    # Parameters of another design's sizes, and what is not Parameters at all.
    with pytest.raises(nf.DimensionError, match="rules"):
        c.set_parameters(nf.Parameters(np.zeros((2, 4)), np.zeros((2, 4)), np.zeros((2, 2, 4))))
    with pytest.raises(TypeError, match="`parameters` must be a Parameters, got dict"):
        c.set_parameters(theta)  # type: ignore[arg-type]
    assert_unchanged(c, before)


def design_kwargs(**changes: Any) -> dict[str, Any]:
    kwargs: dict[str, Any] = dict(
        q=10.0,
        rho=0.5,
        gain_centres=1.0,
        gain_spreads=1.0,
        gain_credits=1.0,
        bound_centres=10.0,
        bound_spreads=6.0,
        bound_credits=2.0,
        deadzone=0.0,
    )
    kwargs.update(changes)
    return kwargs


@pytest.mark.parametrize(
    ("error", "match", "changes"),
    [
        (nf.DesignError, "gain on theta_c", {"gain_centres": -1.0}),
        (nf.DesignError, "gain on omega", {"gain_credits": np.array([[1.0, -1.0], [-1.0, 1.0]])}),
        (nf.DimensionError, "`gain_spreads` has shape \\(3,\\), needs shape \\(2,\\)", {"gain_spreads": np.ones(3)}),
        (nf.InfeasibleDesignError, "rho = 0.01", {"rho": 0.01}),
        (nf.DesignError, "symmetric credit gains", {"symmetric": True, "gain_credits": [[1.0, 2.0], [3.0, 1.0]]}),
        (nf.DesignError, "deadzone", {"deadzone": -0.1}),
        (nf.NonFiniteError, "bound on theta_c", {"bound_centres": float("nan")}),
        (nf.DesignError, '`supervisor` = "spd2"', {"supervisor": "spd2"}),
        (nf.DesignError, "`projection`", {"projection": "box"}),
        (nf.DesignError, "only with supervisor", {"delta_singular": 0.1}),
        (nf.DesignError, "delta_singular", {"supervisor": "general", "delta_diagonal": 0.1, "delta_singular": 0.2}),
        (nf.DimensionError, "`q`", {"q": np.eye(3)}),
        (nf.DesignError, "`q` must be symmetric positive definite", {"q": -1.0}),
        (nf.DesignError, "`q` must be symmetric positive definite", {"q": [[1.0, 2.0], [0.0, 1.0]]}),
        # A wrong gain is reported before the Riccati design is solved (and found infeasible) for it.
        (nf.DesignError, "gain on theta_c", {"gain_centres": -1.0, "rho": 0.01}),
        (nf.DimensionError, "`riccati`", {"riccati": np.eye(2)}),
        (nf.DesignError, "positive definite", {"riccati": np.array([-np.eye(2)] * 2)}),
    ],
)
def test_bad_designs_raise_their_exception(error: type[Exception], match: str, changes: dict[str, Any]) -> None:
    with pytest.raises(error, match=match):
        nf.Design(rule_base([0, 2]), [[100.0, 65.0]] * 2, **design_kwargs(**changes))


def test_asymmetric_credits_are_refused_by_the_symmetric_variant() -> None:
    d = nf.Design(rule_base([0, 2]), [[100.0, 65.0]] * 2, **design_kwargs(symmetric=True))
    omega = np.arange(36.0).reshape(2, 2, 9) / 100
    with pytest.raises(nf.DesignError, match="omega_ij = omega_ji"):
        nf.Controller(d, nf.Parameters(np.zeros((2, 9)), np.zeros((2, 9)), omega))


def test_shapes_of_alpha_and_rule_bases_are_checked() -> None:
    with pytest.raises(nf.DimensionError, match="`alpha` has shape \\(2,\\)"):
        nf.Design(rule_base([0, 2]), [100.0, 65.0], **design_kwargs())
    with pytest.raises(nf.DimensionError, match="`rule_bases` has shape \\(3,\\)"):
        nf.Design([rule_base([0, 2])] * 3, [[100.0, 65.0]] * 2, **design_kwargs())


def test_defaults_and_accessors(rng: np.random.Generator) -> None:
    d = nf.Design(rule_base([0, 2]), [[100.0, 65.0]] * 2, **design_kwargs())
    c = nf.Controller(d)
    assert (c.subsystems, c.order, c.rules) == (2, 2, 9) and c.design is d
    params = c.parameters
    assert params == nf.Parameters.initial(d)
    assert np.array_equal(params.theta_c, np.zeros((2, 9)))
    assert np.array_equal(params.omega[0, 0], np.full(9, nf.defaults.INITIAL_CREDIT))
    assert np.array_equal(params.omega[0, 1], np.zeros(9))
    assert d.adapt_spreads == nf.defaults.ADAPT_SPREADS and d.bounds["boundary_layer"] == nf.defaults.BOUNDARY_LAYER
    assert d.supervisor == {"kind": "spd", "delta": nf.defaults.DELTA}
    np.testing.assert_allclose(d.riccati[0], [[11.03, 0.0501], [0.0501, 0.0779]], rtol=2e-3)
    credit_norm = nf.defaults.INITIAL_CREDIT * 3.0  # |omega_ii| over 9 rules
    np.testing.assert_allclose(c.parameter_norms(), [[0.0, 0.0, credit_norm], [0.0, 0.0, credit_norm]])
    x, ref = sample(rng, 2, 2)
    cascade = c.cascade(x, ref)
    assert cascade["w"] is None and cascade["cascade_u"] is None  # C = 0 with the default credits
    np.testing.assert_allclose(cascade["u"], cascade["u0"], rtol=1e-14)
    c.set_parameters(params.replace(omega=params.omega + 0.05))
    cascade = c.cascade(x, ref)
    assert cascade["cascade_u"] is not None
    np.testing.assert_allclose(cascade["cascade_u"], cascade["u"], rtol=1e-10)  # (31) = (32)
    c.freeze()
    assert c.frozen
    result = c.step(x, ref, 1e-3)
    assert not result.adapted and c.counters()["steps"] == 1
    c.freeze(False)
    c.reset_counters()
    assert c.counters() == dict(
        steps=0, adaptations=0, deadzone=0, supervisor_interventions=0, projections=0, saturated=0, missing=0
    )
    with pytest.raises(IndexError):
        c.strengths(2)
    assert "StepResult(u=array(" in repr(result)


CLONES: dict[str, Callable[[Any], Any]] = {
    **{f"pickle{protocol}": lambda c, protocol=protocol: pickle.loads(pickle.dumps(c, protocol)) for protocol in range(6)},
    "deepcopy": copy.deepcopy,
}


@pytest.mark.parametrize("clone", CLONES)
def test_pickling_resumes_bit_exactly(rng: np.random.Generator, clone: str) -> None:
    c = make_case(rng, 2, 2, symmetric=True, deadzone=0.05).controller
    states = rng.uniform(-1.0, 1.0, size=(200, 4))
    refs = rng.uniform(-0.5, 0.5, size=(200, 2, 3))
    assert np.array_equal(CLONES[clone](c).strengths(0), np.zeros(9))  # before any step
    for k in range(100):
        c.step(states[k], refs[k], 1e-2)
    c.freeze(False)
    twin = CLONES[clone](c)
    assert twin.counters() == c.counters() and twin.counters()["steps"] == 100
    for i in range(2):
        # The firing strengths of the last step, and what (23) reads from them, survive the restore.
        assert np.array_equal(twin.strengths(i), c.strengths(i)) and np.any(c.strengths(i) > 0)
        assert np.array_equal(twin.implication_locations(i), c.implication_locations(i))
    for k in range(100, 200):
        a, b = c.step(states[k], refs[k], 1e-2), twin.step(states[k], refs[k], 1e-2)
        assert np.array_equal(a.u, b.u) and np.array_equal(a.sigma, b.sigma) and a.lyapunov == b.lyapunov
    assert twin.parameters == c.parameters
    assert twin.counters() == c.counters() and c.counters()["adaptations"] > 0
    c.freeze(True)
    assert pickle.loads(pickle.dumps(c)).frozen


def outcome(c: nf.Controller, result: nf.StepResult) -> tuple[Any, ...]:
    """A step's u, sigma and V with what the controller reads after it: counters, parameters, strengths."""
    p = c.parameters
    return (
        result.u, result.sigma, np.array(result.lyapunov), np.array(list(c.counters().values())),
        p.theta_c, p.theta_a, p.omega, *(c.strengths(i) for i in range(c.subsystems)),
    )


def assert_same(a: tuple[Any, ...], b: tuple[Any, ...]) -> None:
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))


@pytest.mark.parametrize("clone", CLONES)
@pytest.mark.parametrize("last", ["adapting", "limited", "held"])
def test_pickling_resumes_held_and_limited_steps_bit_exactly(rng: np.random.Generator, clone: str, last: str) -> None:
    """After an adapting step (which computes u before adapting), a step at its limits or a held dropout, the copy
    holds the original's control and reports its sigma and V, then steps as it does."""
    c = make_case(rng, 2, 2, symmetric=False).controller
    states = rng.uniform(-1.0, 1.0, size=(40, 4))
    refs = rng.uniform(-0.5, 0.5, size=(40, 2, 3))
    missing = np.full(4, np.nan)
    for k in range(10):
        c.step(states[k], refs[k], 1e-2)
    u = c.evaluate(states[10], refs[10])
    limits = np.abs(u) / 2
    if last == "adapting":
        assert c.step(states[10], refs[10], 1e-2).adapted
    elif last == "limited":
        assert c.step(states[10], refs[10], 1e-2, input_limits=limits).saturated == 2
    else:
        c.step(states[10], refs[10], 1e-2)
        assert not c.step(missing, refs[10], 1e-2, on_missing="last").measured
    c.cascade(states[39], refs[39])  # an inspection changes nothing a copy restores
    twin = CLONES[clone](c)
    assert twin.counters() == c.counters() and set(c.counters()) >= {"saturated", "missing"}
    assert c.counters()["saturated"] == (last == "limited") and c.counters()["missing"] == (last == "held")
    calls: list[tuple[Any, dict[str, Any]]] = [
        ((missing, refs[11], 1e-2), {"on_missing": "last"}),
        ((missing, refs[11], 1e-2), {"on_missing": "last", "input_limits": limits}),
        ((states[12], refs[12], 1e-2), {"on_missing": "last"}),
        ((states[13], refs[13], 1e-2), {"input_limits": limits, "saturation": "pause_all"}),
        ((missing, refs[14], 1e-2), {"on_missing": "last"}),
        ((states[15], refs[15], 1e-2), {"input_limits": limits}),
        ((missing, refs[16], 1e-2), {"on_missing": "zero"}),
        *[((states[k], refs[k], 1e-2), {}) for k in range(17, 40)],
    ]
    for args, options in calls:
        assert_same(outcome(c, c.step(*args, **options)), outcome(twin, twin.step(*args, **options)))
    assert c.counters()["saturated"] >= 2 and c.counters()["missing"] >= 4


def test_an_old_state_without_the_last_step_still_loads(rng: np.random.Generator) -> None:
    """A state saved before u, sigma, V and the counters saturated and missing were saved restores as it did: those
    counters as 0, the control as evaluated at the saved inputs."""
    c = make_case(rng, 2, 2, symmetric=True).controller
    x, ref = sample(rng, 2, 2)
    c.step(x, ref, 1e-2, input_limits=np.full(2, 1e-3))
    c.step(np.full(4, np.nan), ref, 1e-2, on_missing="last")
    state = c.__getstate__()
    old = {key: value for key, value in state.items() if key not in ("u", "sigma", "lyapunov")}
    old["counters"] = {key: value for key, value in state["counters"].items() if key not in ("saturated", "missing")}
    twin = copy.deepcopy(c)
    twin.__setstate__(old)
    assert twin.counters() == {**c.counters(), "saturated": 0, "missing": 0}
    assert twin.parameters == c.parameters and np.array_equal(twin.strengths(0), c.strengths(0))
    assert np.array_equal(twin.step(np.full(4, np.nan), ref, 1e-2, on_missing="last").u, c.evaluate(x, ref))
    assert np.array_equal(twin.step(x, ref, 1e-2).u, c.step(x, ref, 1e-2).u)


def test_general_supervisor_and_radial_projection_round_trip() -> None:
    c = nf.Controller(
        nf.Design(
            [rule_base([0, 2]), rule_base([1, 3], 0.3)],
            [[100.0, 65.0]] * 2,
            **design_kwargs(supervisor="general", delta_diagonal=0.2, delta_singular=0.1, projection="radial"),
        )
    )
    twin = pickle.loads(pickle.dumps(c))
    x, ref = np.array([0.3, 0.1, -0.2, 0.0]), np.zeros((2, 3))
    assert np.array_equal(twin.step(x, ref, 1e-3).u, c.step(x, ref, 1e-3).u)
    assert twin.design == c.design and twin.design.projection == "radial"
    assert twin.design.supervisor == {"kind": "general", "delta_diagonal": 0.2, "delta_singular": 0.1}


def test_design_and_parameters_round_trip_as_plain_data(rng: np.random.Generator) -> None:
    case = make_case(rng, 2, 2, symmetric=False)
    d = case.controller.design
    data = d.to_dict()
    assert pickle.loads(pickle.dumps(data)) == data and len(data["rule_base"]) == 2
    again = nf.Design.from_dict(data)
    assert again == d and np.array_equal(again.riccati, d.riccati)
    assert nf.Design.from_dict(nf.Design(rule_base([0, 2]), [[100.0, 65.0]] * 2, **design_kwargs()).to_dict())
    theta = case.controller.parameters
    assert nf.Parameters.from_dict(theta.to_dict()) == theta
    for protocol in range(6):
        assert pickle.loads(pickle.dumps(d, protocol)) == d and pickle.loads(pickle.dumps(theta, protocol)) == theta
    assert copy.deepcopy(d) is d and copy.copy(theta) is theta  # immutable
    with pytest.raises(AttributeError):
        d.deadzone = 1.0  # type: ignore[misc]
    # Keys are checked by name, values as the constructor checks them.
    for key, error, match in [
        ("extra", nf.DesignError, "`extra` is not a key of the design"),
        ("gains", nf.DesignError, "`gains.spreads` is missing"),
        ("riccati", nf.DesignError, "positive definite"),
        ("alpha", nf.DesignError, "`alpha` of subsystem 0 is not Hurwitz"),
        ("order", nf.DimensionError, "to match `subsystems` and `order`"),
        ("shape", nf.DesignError, "`shape.kind`"),
    ]:
        broken = copy.deepcopy(data)
        if key == "extra":
            broken["extra"] = 1
        elif key == "gains":
            del broken["gains"]["spreads"]
        elif key == "riccati":
            broken["riccati"] = [[[-1.0, 0.0], [0.0, -1.0]]] * 2
        elif key == "alpha":
            broken["alpha"] = [[100.0, 1.0, 1.0]] * 2
            broken["order"] = 3
        elif key == "order":
            broken["order"] = 3
        else:
            broken["shape"] = {"kind": "type_v", "b": 2.0}
        with pytest.raises(error, match=match):
            nf.Design.from_dict(broken)


def test_a_given_riccati_is_checked_against_35() -> None:
    kwargs = design_kwargs()
    solved = nf.Design(rule_base([0, 2]), [[100.0, 65.0]] * 2, **kwargs).riccati
    # The solution of (35) for the given q and rho is accepted, alone or with them.
    assert nf.Design(rule_base([0, 2]), [[100.0, 65.0]] * 2, **{**kwargs, "riccati": solved}).riccati.tolist() == solved.tolist()
    alone = {k: v for k, v in kwargs.items() if k not in ("q", "rho")}
    nf.Design(rule_base([0, 2]), [[100.0, 65.0]] * 2, riccati=solved, **alone)
    # Another positive definite P solves (35) for no Q and rho of these, and the residual says by how much.
    with pytest.raises(nf.DesignError, match="`riccati P of \\(35\\)` of subsystem 0 does not solve its equation"):
        nf.Design(rule_base([0, 2]), [[100.0, 65.0]] * 2, **{**kwargs, "riccati": solved * 1.01})
    # The identity: A^T P + P A = A^T + A is indefinite for the companion matrix, so no Q > 0 and rho exist.
    with pytest.raises(nf.DesignError, match="solves \\(35\\) for no Q > 0 and rho"):
        nf.Design(rule_base([0, 2]), [[100.0, 65.0]] * 2, riccati=np.array([np.eye(2)] * 2), **alone)
    # All coefficients positive, yet unstable for p = 3: poles 1.96 +- 4.06j (issue of p >= 3).
    with pytest.raises(nf.DesignError, match="has the root 1.96149569.* ± 4.05775646.*j"):
        nf.Design(nf.GridRuleBase([0], [[nf.Membership.gaussian(0.0, 1.0)]]), [[100.0, 1.0, 1.0]], riccati=np.eye(3)[None], **alone)


ARGUMENTS: list[tuple[str, type[Exception], str]] = [
    ("rho", TypeError, "`rho` must be a real number \\(float or int\\), got str"),
    ("deadzone", TypeError, "`deadzone` must be a real number \\(float or int\\), got bool"),
    ("symmetric", TypeError, "`symmetric` must be True or False, got int"),
    ("supervisor", TypeError, "`supervisor` must be one of"),
    ("shape", TypeError, "`shape` must be a Shape, got float"),
    ("rule_bases", TypeError, "`rule_bases\\[1\\]` must be a GridRuleBase, got str"),
    ("gain_centres", TypeError, "`gain_centres` must be a float or an array of floats, got str"),
    ("bound_spreads", nf.DesignError, "`bound_spreads` is too large for a float"),
]
BAD_VALUES: dict[str, Any] = {
    "rho": "x",
    "deadzone": True,
    "symmetric": 1,
    "supervisor": 3,
    "shape": 2.0,
    "rule_bases": "base",
    "gain_centres": "1.0",
    "bound_spreads": 10**400,
}


@pytest.mark.parametrize(("name", "error", "match"), ARGUMENTS, ids=[a[0] for a in ARGUMENTS])
def test_every_wrong_type_names_its_argument(name: str, error: type[Exception], match: str) -> None:
    kwargs: dict[str, Any] = dict(design_kwargs())
    bases: Any = rule_base([0, 2])
    if name == "rule_bases":
        bases = [rule_base([0, 2]), "base"]
    else:
        kwargs[name] = BAD_VALUES[name]
    with pytest.raises(error, match=match):
        nf.Design(bases, [[100.0, 65.0]] * 2, **kwargs)


def test_sizes_are_checked_before_allocating() -> None:
    with pytest.raises(nf.DimensionError, match="1 <= order <= 64"):
        nf.Design(rule_base([0]), np.ones((1, 10**5)), **design_kwargs())
    with pytest.raises(nf.DimensionError, match="1 <= subsystems <= 64"):
        nf.Design(rule_base([0]), np.ones((100, 2)), **design_kwargs())
    labels = [nf.Membership.gaussian(0.0, 1.0)] * 2
    with pytest.raises(nf.DesignError, match=r"number of rules .* allowed range \[1, 1048576\]"):
        nf.GridRuleBase(list(range(40)), [labels] * 40)
    # 64 subsystems of 4096 rules would hold 17 million parameters.
    big = nf.GridRuleBase(list(range(12)), [labels] * 12)
    with pytest.raises(nf.DesignError, match=r"`parameters m \(2n \+ n\^2\)` = .* allowed range \[1, 16777216\]"):
        nf.Design(big, np.tile([[2.0, 3.0]], (64, 1)), **design_kwargs())


def test_a_radial_controller_driven_against_the_box_restores() -> None:
    """Large gains drive the radial projection (36)-(37) against the box; its steps are clamped to M + eps*, so the
    state stays in the box and must pickle, copy and resume."""
    labels = [nf.Membership.gaussian(c, 1.0) for c in (-1.0, 1.0)]
    d = nf.Design(
        nf.GridRuleBase([0, 1], [labels, labels]),
        [[10.0, 100.0]],
        gain_centres=1e4,
        gain_spreads=1e4,
        gain_credits=1e2,
        bound_centres=1.0,
        bound_spreads=1.0,
        bound_credits=1.0,
        deadzone=0.0,
        projection="radial",
        adapt_spreads=True,
    )
    c = nf.Controller(d)
    rng = np.random.default_rng(0)
    for _ in range(300):
        c.step(rng.uniform(-1.0, 1.0, 2), np.zeros((1, 3)), 1e-2)
    assert 1.0 < np.abs(c.parameters.theta_c).max() <= 1.05  # at the box, inside M + eps*
    for clone in CLONES.values():
        twin = clone(c)
        assert twin.parameters == c.parameters and np.array_equal(twin.strengths(0), c.strengths(0))
        x = rng.uniform(-1.0, 1.0, 2)
        assert np.array_equal(twin.step(x, np.zeros((1, 3)), 1e-2).u, c.step(x, np.zeros((1, 3)), 1e-2).u)


def test_setstate_is_all_or_nothing(rng: np.random.Generator) -> None:
    c = make_case(rng, 2, 2, symmetric=True).controller
    other = make_case(np.random.default_rng(5), 2, 2, symmetric=True).controller
    x, ref = sample(rng, 2, 2)
    other.step(x, ref, 1e-2)
    before = snapshot(c)
    good = other.__getstate__()
    for change, error in [
        ({"counters": {**good["counters"], "steps": -1}}, nf.DesignError),
        ({"counters": {**good["counters"], "steps": 1.5}}, TypeError),
        ({"frozen": "yes"}, TypeError),
        ({"x": [0.0, 0.0, 0.0]}, nf.DimensionError),
        ({"reference": [[np.nan] * 3] * 2}, nf.NonFiniteError),
        ({"extra": 1}, nf.DesignError),
        ({"counters": {**good["counters"], "extra": 1}}, nf.DesignError),
        ({"counters": {**good["counters"], "missing": -1}}, nf.DesignError),
        ({"u": [0.0]}, nf.DimensionError),
        ({"sigma": [0.0, np.inf]}, nf.NonFiniteError),
        ({"lyapunov": -1.0}, nf.DesignError),
        ({"lyapunov": np.nan}, nf.NonFiniteError),
        ({"lyapunov": "1"}, TypeError),
        ({"parameters": blocks(good["parameters"])}, TypeError),
    ]:
        with pytest.raises(error):
            c.__setstate__({**good, **change})
        assert_unchanged(c, before)
    partial = {key: value for key, value in good.items() if key != "sigma"}
    with pytest.raises(nf.DesignError, match="`state`"):
        c.__setstate__(partial)
    assert_unchanged(c, before)
    c.__setstate__(good)
    assert c.parameters == other.parameters and c.counters() == other.counters()
    assert np.array_equal(c.strengths(1), other.strengths(1))


def test_threads_share_one_controller_safely(rng: np.random.Generator) -> None:
    """Calls on one controller from several threads are serialised: the counters add up and no step is lost."""
    import threading

    c = make_case(rng, 2, 2, symmetric=True).controller
    states = rng.uniform(-1.0, 1.0, size=(4, 200, 4))
    refs = rng.uniform(-0.5, 0.5, size=(2, 3))
    errors: list[BaseException] = []

    def run(k: int) -> None:
        try:
            for x in states[k]:
                c.step(x, refs, 1e-3)
                c.parameters  # noqa: B018 (a read between steps)
        except BaseException as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and c.counters()["steps"] == 800


def test_step_into_writes_what_step_returns(rng: np.random.Generator) -> None:
    a = make_case(rng, 2, 2, symmetric=True).controller
    b = copy.deepcopy(a)
    out = np.full(2, np.nan)
    for _ in range(20):
        x, ref = sample(rng, 2, 2)
        b.step_into(out, x, ref, 1e-2)
        assert np.array_equal(out, a.step(x, ref, 1e-2).u)
    assert a.parameters == b.parameters and a.counters() == b.counters()
    before = snapshot(b)
    x, ref = sample(rng, 2, 2)
    for bad, error, match in [
        (np.empty(3), nf.DimensionError, "`out` has shape \\(3,\\), needs shape \\(2,\\)"),
        (np.empty(2, dtype=np.float32), TypeError, "`out` must be a 1-D float64 numpy array"),
        ([0.0, 0.0], TypeError, "`out` must be a 1-D float64 numpy array, got list"),
        (np.empty(4)[::2], TypeError, "`out` must be C-contiguous"),
    ]:
        with pytest.raises(error, match=match):
            b.step_into(bad, x, ref, 1e-2)
        assert_unchanged(b, before)
    readonly = np.zeros(2)
    readonly.flags.writeable = False
    with pytest.raises(TypeError, match="`out` must be a writeable float64 array"):
        b.step_into(readonly, x, ref, 1e-2)
    out[:] = 7.0
    with pytest.raises(nf.NonFiniteError):
        b.step_into(out, x * np.nan, ref, 1e-2)
    assert np.array_equal(out, [7.0, 7.0])  # untouched on error
    assert_unchanged(b, before)


BAD_OPTIONS: list[tuple[str, type[Exception], str, dict[str, Any]]] = [
    ("limits-short", nf.DimensionError, "`input_limits` has shape \\(1,\\), needs shape \\(2,\\)", {"input_limits": [1.0]}),
    ("limits-2d", nf.DimensionError, "`input_limits` has shape \\(2, 1\\), needs shape \\(2,\\)",
     {"input_limits": np.ones((2, 1))}),
    ("limits-scalar", nf.DimensionError, "`input_limits` has shape \\(\\), needs shape \\(2,\\)", {"input_limits": 1.0}),
    ("limits-zero", nf.DesignError,
     "`input_limits` = 0.0 for subsystem 1 is not allowed: each limit must be > 0, inf for none",
     {"input_limits": [1.0, 0.0]}),
    ("limits-negative", nf.DesignError, "`input_limits` = -2.0 for subsystem 0 is not allowed",
     {"input_limits": np.array([-2.0, 1.0])}),
    ("limits-minus-inf", nf.DesignError, "`input_limits` = -inf for subsystem 0", {"input_limits": [-np.inf, 1.0]}),
    ("limits-nan", nf.NonFiniteError, "`input_limits` has NaN for subsystem 1 \\(each limit must be > 0, inf for none\\)",
     {"input_limits": [1.0, np.nan]}),
    ("limits-string", TypeError, "`input_limits` must be a float or an array of floats, got str", {"input_limits": "1"}),
    ("limits-bool", TypeError, "`input_limits` must be a float or an array of floats", {"input_limits": [True, True]}),
    ("saturation-unknown", nf.DesignError,
     '`saturation` = "pause" must be one of \\["regressor", "pause_channel", "pause_all"\\]',
     {"input_limits": [1.0, 1.0], "saturation": "pause"}),
    ("saturation-case", nf.DesignError, '`saturation` = "PauseChannel" must be one of', {"saturation": "PauseChannel"}),
    ("saturation-int", TypeError, '`saturation` must be one of \\["regressor", "pause_channel", "pause_all"\\], got int',
     {"saturation": 1}),
    ("on-missing-unknown", nf.DesignError, '`on_missing` = "hold" must be one of \\["last", "zero"\\]',
     {"on_missing": "hold"}),
    ("on-missing-bool", TypeError, '`on_missing` must be one of \\["last", "zero"\\], got bool', {"on_missing": True}),
]


@pytest.mark.parametrize(("label", "error", "match", "options"), BAD_OPTIONS, ids=[b[0] for b in BAD_OPTIONS])
def test_bad_step_options_raise_and_change_nothing(
    rng: np.random.Generator, label: str, error: type[Exception], match: str, options: dict[str, Any]
) -> None:
    c = make_case(rng, 2, 2, symmetric=True).controller
    x, ref = sample(rng, 2, 2)
    first = c.step(x, ref, 1e-3)
    before = snapshot(c)
    with pytest.raises(error, match=match):
        c.step(x, ref, 1e-3, **options)
    assert_unchanged(c, before)
    out = np.full(2, 7.0)
    with pytest.raises(error, match=match):
        c.step_into(out, x, ref, 1e-3, **options)
    assert_unchanged(c, before)
    assert np.array_equal(out, [7.0, 7.0])
    # Even a missing measurement, which would hold the control, is not taken with a bad option.
    with pytest.raises(error, match=match):
        c.step(np.full(4, np.nan), ref, 1e-3, **{"on_missing": "last", **options})
    assert_unchanged(c, before)
    # Nor did the control change: a missing step now holds that of the last good step.
    assert np.array_equal(c.step(np.full(4, np.nan), ref, 1e-3, on_missing="last").u, first.u)


def test_input_limits_limit_u_and_the_policy_says_what_adapts(rng: np.random.Generator) -> None:
    base = make_case(rng, 2, 2, symmetric=True).controller
    x, ref = sample(rng, 2, 2)
    free = copy.deepcopy(base).step(x, ref, 1e-3)
    assert free.saturated == 0 and free.measured
    # One input limited to half its free value, the other free (inf): the returned u is limited, the count is 1.
    limits = np.array([abs(free.u[0]) / 2, np.inf])
    runs = {}
    for policy in ("regressor", "pause_channel", "pause_all"):
        c = copy.deepcopy(base)
        runs[policy] = (c.step(x, ref, 1e-3, input_limits=limits, saturation=policy), c.parameters)
        assert runs[policy][0].saturated == 1 and c.counters()["steps"] == 1
        assert np.array_equal(runs[policy][0].u, [np.copysign(limits[0], free.u[0]), free.u[1]])
    # None is the core's default, "pause_channel"; "pause_all" changes nothing while an input is at its limit.
    c = copy.deepcopy(base)
    default = c.step(x, ref, 1e-3, input_limits=list(limits))
    assert np.array_equal(default.u, runs["pause_channel"][0].u) and c.parameters == runs["pause_channel"][1]
    assert runs["pause_all"][1] == base.parameters and not runs["pause_all"][0].adapted
    assert runs["regressor"][1] != runs["pause_channel"][1] != base.parameters
    # step_into gives what step gives, with the same options.
    twin, out = copy.deepcopy(base), np.empty(2)
    twin.step_into(out, x, ref, 1e-3, input_limits=limits, saturation="regressor")
    assert np.array_equal(out, runs["regressor"][0].u) and twin.parameters == runs["regressor"][1]


def test_a_missing_measurement_holds_the_control_and_keeps_the_state(rng: np.random.Generator) -> None:
    c = make_case(rng, 2, 2, symmetric=True).controller
    x, ref = sample(rng, 2, 2)
    u = c.step(x, ref, 1e-3).u
    strengths = c.strengths(0)
    before = snapshot(c)
    missing = x.copy()
    missing[1] = np.nan
    with pytest.raises(nf.NonFiniteError, match="`x`"):
        c.step(missing, ref, 1e-3)  # without on_missing a NaN is an error, as before
    held = c.step(missing, ref, 1e-3, on_missing="last")
    assert not held.measured and not held.adapted and held.saturated == 0
    assert np.array_equal(held.u, u) and np.array_equal(c.strengths(0), strengths)
    assert c.parameters == nf.Parameters(**before[0]) and c.counters()["steps"] == before[1]["steps"] + 1
    # The held control obeys this step's limits; "zero" holds u = 0.
    limited = c.step(missing, ref, 1e-3, on_missing="last", input_limits=np.abs(u) / 4)
    assert np.array_equal(limited.u, u / 4) and not limited.measured
    out = np.full(2, 7.0)
    c.step_into(out, missing, ref, 1e-3, on_missing="zero")
    assert np.array_equal(out, [0.0, 0.0])
    # A present measurement steps as without the option; the saved state holds the last measured inputs.
    twin = pickle.loads(pickle.dumps(c))
    assert np.array_equal(twin.strengths(0), strengths)
    assert np.array_equal(c.step(x, ref, 1e-3, on_missing="last").u, twin.step(x, ref, 1e-3).u)
    with pytest.raises(nf.DimensionError, match="`x`"):
        c.step(missing[:3], ref, 1e-3, on_missing="last")
    with pytest.raises(nf.NonFiniteError, match="`x`"):
        c.step(np.full(4, np.inf), ref, 1e-3, on_missing="last")  # infinity is not missing
