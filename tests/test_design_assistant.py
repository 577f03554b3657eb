"""The design assistant: each choice against its equation, the warnings, and closed loops on four plants."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import neurofuzzy as nf
from neurofuzzy import design_examples, design_file, paper
from neurofuzzy.design_assistant import load_spec
from neurofuzzy.errors import DesignError

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).parent.parent


def _spec(**changes: Any) -> nf.PlantSpec:
    base = nf.PlantSpec(subsystems=1, order=2, ranges=[[[-1.0, 1.0], [-2.0, 2.0]]], accuracy=0.01, bandwidth=5.0,
                        gain_eigenvalues=(1.0, 2.0), drift_bound=5.0)
    return dataclasses.replace(base, **changes)


@pytest.mark.parametrize("poles", [[-2.0, -3.0], [-1.0 + 2.0j, -1.0 - 2.0j], [-1.0, -4.0, -9.0, -0.5]])
def test_alpha_puts_the_error_poles_where_asked(poles: list[complex]) -> None:
    p = len(poles)
    ranges = [[[-1.0, 1.0]] * p]
    report = nf.design_for(_spec(order=p, ranges=ranges, bandwidth=None, poles=poles))
    alpha = np.array(report.data["alpha"][0])
    # The companion matrix of (24), rebuilt here: alpha[0] multiplies the position error.
    a = np.eye(p, k=1)
    a[-1, :] = -alpha
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(a)), np.sort_complex(np.array(poles)), atol=1e-9)


def test_a_bandwidth_gives_a_repeated_pole_and_the_paper_alpha_warns_of_its_slow_pole() -> None:
    assert nf.design_for(_spec(bandwidth=5.0)).data["alpha"] == [[25.0, 10.0]]
    report = nf.design_for(_spec(bandwidth=None, alpha=[10.0, 100.0], reference_frequency=1.0))
    slow = [w for w in report.warnings if "slower than the fastest" in w]
    assert slow and "-0.1" in slow[0]
    assert any("slower than the reference" in w for w in report.warnings)


def test_rho_has_margin_over_gamma_star_and_p_solves_the_riccati_equation_stabilisingly() -> None:
    report = nf.design_for(_spec(bandwidth=3.0))
    alpha = np.array(report.data["alpha"][0])
    a = np.array([[0.0, 1.0], [-alpha[0], -alpha[1]]])
    b = np.array([[0.0], [1.0]])
    q = 10.0 * np.eye(2)
    rho = report.quantities["rho"]
    assert rho == pytest.approx(2.0 * report.quantities["gamma_star"][0])
    # gamma* = sup_w |Q^1/2 (jwI - A)^-1 b|, by a frequency sweep.
    sweep = max(np.linalg.norm(np.sqrt(10.0) * np.linalg.solve(1j * w * np.eye(2) - a, b)) for w in
                np.linspace(0.0, 50.0, 20001))
    assert report.quantities["gamma_star"][0] == pytest.approx(sweep, rel=1e-6)
    p = np.array(report.data["riccati"][0])
    residual = a.T @ p + p @ a + p @ b @ b.T @ p / rho**2 + q
    assert np.abs(residual).max() < 1e-9 * np.abs(p).max()
    assert np.all(np.linalg.eigvals(a + b @ b.T @ p / rho**2).real < 0)


def test_the_labels_are_a_partition_of_unity_over_the_ranges(rng: np.random.Generator) -> None:
    report = nf.design_for(_spec(labels=[4, 6]))
    controller = report.controller()
    assert design_file.parameters_data(controller)["theta_c"].shape == (1, 24)
    for x in rng.uniform([-1.0, -2.0], [1.0, 2.0], size=(300, 2)):
        controller.evaluate(x, [[0.0, 0.0, 0.0]])
        assert abs(controller.strengths(0).sum() - 1.0) < 1e-12


def test_the_deadzone_is_above_the_noise_and_below_the_accuracy_goal() -> None:
    noise = [1e-4, 1e-3]
    report = nf.design_for(_spec(noise=noise))
    btp = report.quantities["btp"][0]
    sigma_noise = np.sqrt((btp[0] * noise[0]) ** 2 + (btp[1] * noise[1]) ** 2)
    d0 = report.data["deadzone"]
    assert 3.0 * sigma_noise <= d0 < abs(btp[0]) * 0.01
    assert report.quantities["deadzone_position"][0] == pytest.approx(d0 / abs(btp[0]))
    assert not [w for w in report.warnings if "deadzone" in w or "cannot be met" in w or "never start" in w]


def test_noise_that_hides_the_accuracy_goal_is_reported_with_the_reachable_accuracy() -> None:
    report = nf.design_for(_spec(noise=[0.01, 0.05]))
    warning = next(w for w in report.warnings if "cannot be met" in w)
    btp = report.quantities["btp"][0]
    floor = 3.0 * np.sqrt((btp[0] * 0.01) ** 2 + (btp[1] * 0.05) ** 2)
    assert report.data["deadzone"] == pytest.approx(floor)
    assert f"{floor / abs(btp[0]):.3g}" in warning


def test_the_papers_large_deadzone_on_the_robot_is_reported_as_adaptation_that_never_starts() -> None:
    spec = dataclasses.replace(design_examples.example("robot").spec, bandwidth=None, alpha=[100.0, 65.0],
                               deadzone=0.5)
    report = nf.design_for(spec)
    never = [w for w in report.warnings if "adaptation can never start" in w]
    assert never
    # |(b^T P)_1| e with e the whole 4 rad range stays below d_0 = 0.5.
    assert np.all(np.abs(report.quantities["btp"][:, 0]) * 4.0 < 0.5)


def test_the_residual_set_of_theorem_1_in_output_units() -> None:
    report = nf.design_for(_spec(disturbance=0.3))
    q = report.quantities
    attenuation = q["rho"] * (0.3 + 5.0 / 7.0) / np.sqrt(10.0)
    assert q["residual_position"][0] == pytest.approx(max(attenuation, q["deadzone_position"][0]))
    assert any("Theorem 1 guarantees only" in w for w in report.warnings)


def test_the_docstring_examples_run() -> None:
    import doctest

    from neurofuzzy import design_assistant

    assert doctest.testmod(design_assistant, optionflags=doctest.ELLIPSIS).failed == 0


def test_without_a_model_the_credits_put_g_hat_at_the_geometric_mean_of_the_bounds() -> None:
    controller = nf.design_for(_spec(gain_eigenvalues=(4.0, 9.0))).controller()
    cascade = controller.cascade([0.3, -0.4], [[0.0, 0.0, 0.0]])
    assert cascade["d"][0, 0] == pytest.approx(6.0, abs=1e-12)


def test_with_a_nominal_model_the_initial_controller_is_the_computed_input(rng: np.random.Generator) -> None:
    plant = design_examples.Duffing()
    spec = _spec(gain_eigenvalues=None, drift_bound=None, ranges=[[[-2.0, 2.0], [-2.0, 2.0]]],
                 nominal_model=plant, labels=7)
    report = nf.design_for(spec)
    controller = report.controller()
    fit_error = report.quantities["approximation"][0]
    # At most the linear interpolation error of y^3 between nodes h = 4/6 apart: h^2 / 8 max |6 y| = 0.67.
    assert 0.0 < fit_error < (4.0 / 6.0) ** 2 / 8.0 * 12.0
    for x in rng.uniform(-1.5, 1.5, size=(50, 2)):
        reference = np.array([[x[0], x[1], 0.7]])  # e = 0, so r = y_d'' = 0.7
        u = controller.evaluate(x, reference)[0]
        # f^ ~ -f0 to the least-squares fit's error and G^ = G0 = 1: u = G0^-1 (r - f0).
        assert u == pytest.approx(0.7 - plant.drift(x)[0], abs=1.2 * fit_error)


def test_a_trial_plant_decides_which_blocks_adapt_by_measurement() -> None:
    plant = design_examples.Duffing()
    reference = nf.Sinusoids([[nf.Sinusoid(1.0, 0.0, 1.0)]])
    spec = _spec(drift_bound=10.6, ranges=[[[-2.0, 2.0], [-2.0, 2.0]]], gain_eigenvalues=(0.5, 2.0), trial_plant=plant,
                 trial_reference=reference, trial_time=4.0, trial_x0=np.zeros(2))
    report = nf.design_for(spec)
    trial = report.quantities["trial"]
    assert len(trial) == 4 and all(np.isfinite(list(trial.values())))
    spreads, credits = min(trial, key=trial.get)
    assert report.data["adapt_spreads"] == spreads
    chosen = next(c for c in report.choices if c.name == "adapted blocks")
    assert f"omega(0) {credits}" in chosen.value and "measured on the trial plant" in chosen.reason
    # The chosen run is reproduced by the design the report returns.
    run = nf.simulate(plant, report.controller(), reference, 4.0, 1e-3, x0=np.zeros(2), progress=False)
    tail = run.e[run.t >= 2.0]
    assert float(np.sqrt(np.mean(tail**2))) == pytest.approx(trial[(spreads, credits)], rel=1e-12)
    with pytest.raises(DesignError, match="trial_reference"):
        nf.design_for(dataclasses.replace(spec, trial_reference=None))


def test_a_coupled_first_order_plant_with_a_non_symmetric_gain_gets_the_general_supervisor() -> None:
    gain = np.array([[1.5, 0.4], [-0.3, 1.0]])

    class Plant:
        states, subsystems, order = 2, 2, 1

        def derivative(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
            return np.array([-x[0] ** 3 + 0.5 * x[1], np.sin(x[0])]) + gain @ u

    reference = nf.Sinusoids([[nf.Sinusoid(0.5, 0.0, 1.0)], [nf.Sinusoid(0.0, 0.5, 0.7)]], order=1)
    for known in ({"gain_singular_values": (0.5, 3.0)}, {"nominal_gain": gain}):
        spec = nf.PlantSpec(subsystems=2, order=1, ranges=[[[-1.0, 1.0]], [[-1.0, 1.0]]], accuracy=0.01,
                            bandwidth=3.0, drift_bound=2.0, **known)  # type: ignore[arg-type]
        report = nf.design_for(spec)
        assert report.data["supervisor"]["kind"] == "general" and not report.data["symmetric"]
        singular = np.linalg.svd(gain, compute_uv=False).min() if "nominal_gain" in known else 0.5
        assert report.data["supervisor"]["delta_singular"] == pytest.approx(0.5 * singular)
        run = nf.simulate(Plant(), report.controller(), reference, 20.0, 1e-3, x0=np.zeros(2), progress=False)
        rms, _ = design_examples.tail_errors(run)
        assert np.all(rms < 0.06)


def test_the_gain_must_be_known_in_some_form() -> None:
    with pytest.raises(DesignError, match="gain_eigenvalues"):
        nf.design_for(_spec(gain_eigenvalues=None))
    with pytest.raises(DesignError, match="drift_bound"):
        nf.design_for(_spec(drift_bound=None))
    with pytest.raises(DesignError, match="exactly one of"):
        nf.design_for(_spec(poles=[-1.0, -2.0]))
    with pytest.raises(DesignError, match="ranges"):
        nf.design_for(_spec(ranges=[[[1.0, -1.0], [-2.0, 2.0]]]))
    with pytest.raises(DesignError, match="feed -u"):
        nf.design_for(_spec(gain_eigenvalues=None, nominal_gain=[[-1.0]]))
    with pytest.raises(DesignError, match="at most 20000"):
        nf.design_for(_spec(labels=[1000, 1000]))
    for bad in ({"dt": float("nan")}, {"dt": float("inf")}, {"accuracy": float("nan")}, {"noise": -1.0 * np.inf},
                {"gain_eigenvalues": (float("nan"), 1.0)}, {"adaptation_time": 0.0}, {"disturbance": -1.0}):
        with pytest.raises(DesignError):
            nf.design_for(_spec(**bad))


def test_the_cost_counts_rules_parameters_and_bytes() -> None:
    q = nf.design_for(_spec(labels=[3, 5])).quantities
    m, n, p = 15, 1, 2
    assert q["rules"] == m and q["parameters"] == n * (n + 2) * m
    assert q["state_bytes_f64"] == 2 * q["state_bytes_f32"] == 8 * (n * (n + 2) * m + 2 * n * m + n * p * (p + 1))


def test_the_report_gives_a_reason_for_every_value() -> None:
    report = nf.design_for(_spec())
    text = report.text()
    for name in ("alpha", "rho", "P", "labels", "bound theta_c", "bound omega", "supervisor", "gain theta_c",
                 "omega(0)", "deadzone d_0", "Theorem 1 residual set", "cost"):
        assert any(c.name.startswith(name) and c.reason for c in report.choices), name
        assert name in text


def test_spec_files_are_read_with_clear_errors(tmp_path: Path) -> None:
    spec = load_spec(DATA / "duffing_spec.toml")
    assert spec.gain_eigenvalues == (0.5, 2.0)
    bad = tmp_path / "bad.toml"
    bad.write_text((DATA / "duffing_spec.toml").read_text() + "bandwith = 3.0\n")
    with pytest.raises(DesignError, match="`bandwith`: unknown key"):
        load_spec(bad)


def test_a_spec_file_names_its_nominal_model_by_import_path() -> None:
    spec = load_spec(DATA / "robot_spec.toml")
    assert isinstance(spec.nominal_model, nf.TwoLinkRobot)
    from_file = nf.design_for(spec)
    in_code = nf.design_for(dataclasses.replace(design_examples.example("robot").spec, trial_plant=None))
    assert from_file.data == in_code.data
    for key, value in from_file.parameters.items():
        np.testing.assert_array_equal(value, in_code.parameters[key])
    bad = DATA / "robot_spec.toml"
    with pytest.raises(DesignError, match="package.module:attribute"):
        load_spec_text(bad.read_text().replace("neurofuzzy.paper:nominal_robot", "nominal_robot"))


def load_spec_text(text: str) -> nf.PlantSpec:
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "spec.toml"
        path.write_text(text)
        return load_spec(path)


def test_the_command_prints_the_report_and_writes_a_controller_file(tmp_path: Path) -> None:
    out = tmp_path / "design.toml"
    result = subprocess.run([sys.executable, "-m", "neurofuzzy", "design", str(DATA / "duffing_spec.toml"), "--out",
                             str(out)], capture_output=True, text=True, check=True)
    assert "deadzone d_0" in result.stdout and f"wrote {out}" in result.stdout
    controller = nf.Controller.load(out)
    assert design_file.parameters_data(controller)["theta_c"].shape == (1, 49)


def test_fixed_spreads_from_zero_credits_beat_adapted_spreads_from_unit_credits() -> None:
    # The measurement behind the adapted blocks: the README's example plant and controller, 30 s.
    class Plant:
        states, subsystems, order = 2, 1, 2

        def derivative(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
            return np.array([x[1], -3.0 * np.sin(x[0]) - 0.5 * x[1] + (1.5 + 0.5 * np.cos(x[0])) * u[0]])

    labels = [nf.Membership.lr(c, 0.4, 0.4, nf.Shape.type_iii(2.0)) for c in np.linspace(-0.8, 0.8, 5)]
    riccati = nf.solve_riccati(nf.companion([4.0, 4.0]), nf.input_vector(2), np.eye(2), 0.5)
    errors = []
    for credit, spreads in ((1.0, True), (0.0, False)):
        design = {
            "subsystems": 1, "order": 2, "shape": {"kind": "type_iii", "b": 2.0}, "alpha": [[4.0, 4.0]],
            "riccati": [riccati.tolist()], "deadzone": 0.001, "projection": "componentwise", "symmetric": False,
            "adapt_spreads": spreads, "gains": {"centres": [20.0], "spreads": [5.0], "credits": [[0.5]]},
            "bounds": {"centres": 15.0, "spreads": 6.0, "credits": 2.0, "boundary_layer": 0.05},
            "supervisor": {"kind": "spd", "delta": 0.1},
            "rule_base": [design_file.rule_base_data(nf.GridRuleBase([0, 1], [labels, labels]))],
        }
        initial = {"theta_c": np.zeros((1, 25)), "theta_a": np.zeros((1, 25)), "omega": np.full((1, 1, 25), credit)}
        controller = design_file.build(design, initial)
        reference = nf.Sinusoids([[nf.Sinusoid(0.5, 0.0, 1.0)]])
        result = nf.simulate(Plant(), controller, reference, 30.0, 1e-3, x0=np.array([0.2, 0.0]), progress=False)
        errors.append(result.summary()["rms_error_last_5s"][0])
    assert errors[1] * 5.0 < errors[0]


# --- The four plants -------------------------------------------------------------------------------------------

#: Tail errors (RMS over the last 5 s) the assistant's designs must reach, with margin over what they measure.
LIMITS = {"pendulum": 0.012, "robot": 0.05, "duffing": 0.01, "arm": 0.01}


@pytest.fixture(scope="module")
def runs() -> dict[str, tuple[nf.DesignReport, nf.SimulationResult]]:
    return {name: design_examples.run(name) for name in design_examples.EXAMPLES}


@pytest.mark.parametrize("name", sorted(LIMITS))
def test_every_example_tracks_without_hand_tuning(name: str, runs: Any) -> None:
    report, result = runs[name]
    rms, peak = design_examples.tail_errors(result)
    assert np.all(np.isfinite(result.x)) and np.all(rms < LIMITS[name])
    assert np.all(peak < 3.0 * LIMITS[name])
    assert not any("never start" in w or "cannot be met" in w for w in report.warnings)


@pytest.mark.parametrize("name", ["pendulum", "robot"])
def test_the_assistant_does_at_least_as_well_as_the_papers_settings(name: str, runs: Any) -> None:
    _, result = runs[name]
    rms, _ = design_examples.tail_errors(result)
    for seed in range(3):
        run = paper.run_pendulum if name == "pendulum" else paper.run_robot
        paper_rms, _ = design_examples.tail_errors(run(seed=seed))
        assert np.all(rms <= paper_rms)


@pytest.mark.parametrize(("document", "heading"), [("README.md", "## Designing for a plant of your own"),
                                                   ("docs/design-assistant.md", "## Four plants, no hand tuning")])
def test_the_tables_of_the_docs_are_what_the_examples_measure(document: str, heading: str, runs: Any) -> None:
    text = (ROOT / document).read_text()
    section = text[text.index(heading):]
    for name in design_examples.EXAMPLES:
        report, result = runs[name]
        rms, _ = design_examples.tail_errors(result)
        row = next(line for line in section.splitlines() if line.startswith(f"| {name} "))
        cells = [cell.strip() for cell in row.strip("|").split("|")]
        assert cells[1] == str(report.quantities["rules"])
        assert cells[2] == ", ".join(f"{v:.3g}" for v in rms)
        reference = design_examples.example(name).paper
        if reference is not None:
            paper_rms, _ = design_examples.tail_errors(reference())
            assert cells[3] == ", ".join(f"{v:.3g}" for v in paper_rms)
    trial = runs["robot"][0].quantities["trial"]
    if document.startswith("docs"):
        quoted = (f"{trial[(False, 'as above')]:.3f} with them, {trial[(True, 'as above')]:.2g} with\nadapted spreads, "
                  f"{trial[(False, '0 (G^ = I)')]:.2f} from Ĝ = I")
        assert quoted in text
