"""The rule table and the learned systems: records equal to the controller's own blocks and step."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import neurofuzzy as nf
from neurofuzzy import paper
from neurofuzzy.export import ExportError, controller_sugeno, fuzzy_system_sugeno
from neurofuzzy.plot_rules import learned_systems
from neurofuzzy.rules import rule_table



def trained_pendulum(steps: int = 300) -> nf.Controller:
    controller = paper.pendulum_controller(0)
    plant = nf.InvertedPendulum()
    x = plant.initial_state()
    for k in range(steps):
        t = k * 1e-3
        u = controller.step(x, plant.reference(t), 1e-3).u
        x = plant.step(t, x, u, 1e-3)
    return controller


def test_the_table_holds_the_controllers_blocks_and_strengths() -> None:
    controller = trained_pendulum()
    table = rule_table(controller, 0)
    theta = controller.parameters
    assert len(table) == controller.design.rules == 25
    np.testing.assert_array_equal([r["theta_c"] for r in table], theta.theta_c[0])
    np.testing.assert_array_equal([r["omega_00"] for r in table], theta.omega[0, 0])
    np.testing.assert_array_equal([r["strength"] for r in table], controller.strengths(0))
    assert sum(r["strength"] for r in table) > 0
    # Rule j = l_1 + L_1 l_2: the first input's label varies fastest, named from NB to PB.
    assert [table[j]["x0"] for j in range(5)] == ["NB", "NS", "ZE", "PS", "PB"]
    assert [table[5 * j]["x1"] for j in range(5)] == ["NB", "NS", "ZE", "PS", "PB"]


def test_the_table_converts_to_csv_markdown_and_pandas() -> None:
    table = rule_table(trained_pendulum(50), 0)
    rows = list(csv.DictReader(io.StringIO(table.to_csv())))
    assert [float(r["theta_c"]) for r in rows] == [r["theta_c"] for r in table]
    markdown = table.to_markdown().splitlines()
    assert len(markdown) == 2 + len(table) and markdown[0].startswith("| rule | x0 | x1 |")
    pd = pytest.importorskip("pandas")
    frame = table.to_pandas()
    assert isinstance(frame, pd.DataFrame) and frame.shape[0] == 25
    assert frame.loc[12, "x0"] == "ZE"


def test_a_bad_subsystem_is_refused() -> None:
    with pytest.raises(IndexError, match="`i` = 3"):
        rule_table(paper.pendulum_controller(0), 3)


def test_the_learned_systems_equal_the_controllers_decomposition() -> None:
    controller = trained_pendulum()
    states = np.random.default_rng(1).uniform(-0.4, 0.4, (20, 2))
    f, g = learned_systems(controller, 0, states)
    for state, fi, gi in zip(states, f, g):
        parts = controller.cascade(state, np.zeros((1, 3)))
        # D = G_ii (a healthy estimate, untouched by the supervisor) and u0 = D^-1 (f^ + r), r = -alpha . e.
        d = float(np.asarray(parts["d"]).ravel()[0])
        r = -float(np.dot(controller.design.alpha[0], state))
        np.testing.assert_allclose(gi[0], d, rtol=1e-12)
        np.testing.assert_allclose(fi, d * float(np.asarray(parts["u0"]).ravel()[0]) - r, rtol=1e-9, atol=1e-9)


def fixed_spreads_pendulum(steps: int = 300) -> nf.Controller:
    """The pendulum of §7 with its spreads fixed (theta_a = 0), trained for ``steps`` steps."""
    data = paper.pendulum_controller(0).design.to_dict()
    data["adapt_spreads"] = False
    design = nf.Design.from_dict(data)
    controller = nf.Controller(design, paper.pendulum_controller(0).parameters)
    plant = nf.InvertedPendulum()
    x = plant.initial_state()
    for k in range(steps):
        t = k * 1e-3
        u = controller.step(x, plant.reference(t), 1e-3).u
        x = plant.step(t, x, u, 1e-3)
    return controller


@pytest.mark.parametrize("fmt", ["fll", "fis"])
def test_the_learned_systems_evaluate_equal_in_a_third_party_engine(fmt: str, fuzzylite: Any) -> None:
    controller = fixed_spreads_pendulum()
    systems = controller_sugeno(controller, 0)
    base = controller.design.rule_bases[0]
    states = np.random.default_rng(2).uniform(-0.5, 0.5, (40, 2))
    # fuzzylite leaves out rules whose activation is at most 1e-6: over this range none is that weak.
    assert min(np.min(base.firing_strengths(s)) for s in states) > 1e-4
    f, g = learned_systems(controller, 0, states)
    for name, expected in (("f_hat", f), ("g_hat_00", g[:, 0] - 1.0)):
        text = systems[name].to_fll() if fmt == "fll" else systems[name].to_fis()
        got = fuzzylite(text, fmt, states)
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)


def test_adapted_spreads_are_refused_by_name() -> None:
    controller = paper.pendulum_controller(0)
    theta = controller.parameters
    controller.set_parameters(theta.replace(theta_a=np.full_like(theta.theta_a, 0.5)))
    with pytest.raises(ExportError, match="theta_a"):
        controller_sugeno(controller, 0)


def test_plots_draw(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from neurofuzzy.plot_rules import control_surface, membership_functions

    before = paper.pendulum_controller(0)
    after = trained_pendulum()
    figure, axes = membership_functions(after, 0, state=[0.1, -0.05])
    assert len(axes) == 2
    figure.savefig(tmp_path / "labels.png")
    figure, axes = control_surface(after, 0, (0, 1), before=before, points=11)
    assert len(axes) == 4
    figure.savefig(tmp_path / "surface.png")


def test_the_methods_call_the_same_code() -> None:
    controller = trained_pendulum(20)
    assert controller.rule_table(0).records == rule_table(controller, 0).records
    fixed = fixed_spreads_pendulum(20)
    assert fixed.sugeno(0)["f_hat"] == controller_sugeno(fixed, 0)["f_hat"]
    base = nf.GridRuleBase([0], [[nf.Membership.gaussian(-1.0, 1.0), nf.Membership.gaussian(1.0, 1.0)]])
    system = nf.FuzzySystem(base, [0.0, 1.0], [1.0, 1.0], [1.0, 1.0], nf.Shape.type_iii(2.0))
    assert system.to_fll() == fuzzy_system_sugeno(system).to_fll()
    assert system.to_fis() == fuzzy_system_sugeno(system).to_fis()
