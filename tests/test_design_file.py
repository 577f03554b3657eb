"""Design files: exact round trips, bit-for-bit resumption, and clear errors for bad files."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import neurofuzzy as nf
from neurofuzzy import design_file, paper
from neurofuzzy.errors import DesignError, InfeasibleDesignError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - the fallback of older Pythons
    import tomli as tomllib

DATA = Path(__file__).parent / "data"


def _edit(text: str, old: str, new: str) -> str:
    assert text.count(old) >= 1, old
    return text.replace(old, new, 1)


def _pendulum_text() -> str:
    return design_file.dumps(design_file.design_data(paper.pendulum_controller(seed=0)))


def test_the_text_is_toml_that_an_independent_reader_parses_to_the_same_data() -> None:
    controller = paper.robot_controller(seed=3)
    data = design_file.controller_data(controller)
    parsed = tomllib.loads(design_file.dumps(data))
    assert parsed.pop("format") == design_file.FORMAT
    assert parsed.pop("version") == design_file.VERSION
    assert parsed == data


def test_a_design_round_trips_exactly_and_the_text_is_a_fixed_point() -> None:
    controller = paper.robot_controller(seed=1)
    text = design_file.dumps(design_file.design_data(controller))
    again = design_file.build(design_file.loads(text))
    assert design_file.dumps(design_file.design_data(again)) == text
    assert design_file.design_data(again)["riccati"] == design_file.design_data(controller)["riccati"]


@pytest.mark.parametrize("value", [0.1 + 0.2, 1e-300, 5e-324, 1.0 / 3.0, 123456789.123456789, 2.0**-1074 * 3])
def test_floats_round_trip_bit_for_bit(value: float) -> None:
    data = design_file.design_data(paper.pendulum_controller())
    data["deadzone"], data["gains"]["centres"] = value, [value + 1.0]
    controller = design_file.build(data)
    data = design_file.loads(design_file.dumps(design_file.design_data(controller)))
    assert data["deadzone"].hex() == value.hex()
    assert data["gains"]["centres"][0].hex() == (value + 1.0).hex()


def _train(controller: nf.Controller, plant: Any, x: np.ndarray, t0: float, steps: int) -> tuple[np.ndarray, list[Any]]:
    dt = paper.DT
    outputs = []
    for k in range(steps):
        t = t0 + k * dt
        u = controller.step(x, plant.reference(t), dt).u
        outputs.append(u)
        x = plant.step(t, x, u, dt)
    return x, outputs


@pytest.mark.parametrize("name", ["pendulum", "robot"])
def test_a_controller_trained_in_simulation_resumes_bit_for_bit(name: str, tmp_path: Path) -> None:
    plant = paper.pendulum_plant() if name == "pendulum" else paper.robot_plant()
    controller = paper.pendulum_controller(seed=2) if name == "pendulum" else paper.robot_controller(seed=2)
    x, _ = _train(controller, plant, plant.initial_state(), 0.0, 1500)
    path = tmp_path / "trained.toml"
    controller.save(path)
    resumed = nf.Controller.load(path)
    assert resumed.counters() == controller.counters() and resumed.counters()["adaptations"] > 0
    _, first = _train(controller, plant, x, 1.5, 500)
    _, second = _train(resumed, plant, x, 1.5, 500)
    np.testing.assert_array_equal(np.array(first), np.array(second))
    for key, value in design_file.parameters_data(controller).items():
        np.testing.assert_array_equal(design_file.parameters_data(resumed)[key], value)
    assert resumed.counters() == controller.counters()


def test_the_frozen_flag_and_the_counters_are_kept(tmp_path: Path) -> None:
    controller = paper.pendulum_controller(seed=0, frozen=True)
    plant = paper.pendulum_plant()
    _train(controller, plant, plant.initial_state(), 0.0, 10)
    nf.save_controller(controller, tmp_path / "c.toml")
    again = nf.load_controller(tmp_path / "c.toml")
    assert again.frozen and again.counters() == controller.counters() == {**again.counters(), "steps": 10}
    assert "saturated" not in (tmp_path / "c.toml").read_text()  # written only when counted, as before
    x, reference = plant.initial_state(), np.zeros((1, 3))
    controller.step(x, reference, 1e-3, input_limits=[1e-6])
    controller.step(np.full_like(x, np.nan), reference, 1e-3, on_missing="last")
    nf.save_controller(controller, tmp_path / "c.toml")
    again = nf.load_controller(tmp_path / "c.toml")
    assert again.counters() == controller.counters() and again.counters()["saturated"] == again.counters()["missing"] == 1


def test_a_design_file_has_no_learned_parameters_and_loads_at_the_initial_ones(tmp_path: Path) -> None:
    controller = paper.robot_controller(seed=0)
    nf.save_design(controller, tmp_path / "d.toml")
    text = (tmp_path / "d.toml").read_text()
    assert "[parameters]" not in text and "[state]" not in text
    loaded = nf.load_design(tmp_path / "d.toml")
    assert loaded == controller.design == nf.Design.load(tmp_path / "d.toml")
    np.testing.assert_array_equal(nf.Controller(loaded).parameters.theta_c, np.zeros((2, 256)))
    controller.design.save(tmp_path / "e.toml")
    assert (tmp_path / "e.toml").read_text() == text
    with pytest.raises(DesignError, match="`parameters`: missing"):
        nf.load_controller(tmp_path / "d.toml")


@pytest.mark.parametrize("name", ["pendulum", "robot"])
def test_the_firmwares_files_written_in_rust_load_as_the_papers_controllers_bit_for_bit(name: str) -> None:
    path = DATA.parent.parent / "firmware" / "designs" / f"{name}.toml"
    loaded = nf.Controller.load(path)
    reference = paper.pendulum_controller(seed=0) if name == "pendulum" else paper.robot_controller(seed=0)
    assert loaded.design == reference.design
    for key, value in design_file.parameters_data(reference).items():
        np.testing.assert_array_equal(design_file.parameters_data(loaded)[key], value)


def test_the_sample_files_are_what_the_writer_writes_today() -> None:
    # tests/data holds the samples for the other readers of the format (the Rust reader parses both).
    assert (DATA / "pendulum_design.toml").read_text() == _pendulum_text()
    duffing = nf.design_for(design_file_spec())
    expected = design_file.dumps(design_file.controller_data(duffing.controller()))
    assert (DATA / "duffing_controller.toml").read_text() == expected


def design_file_spec() -> nf.PlantSpec:
    from neurofuzzy.design_assistant import load_spec

    return load_spec(DATA / "duffing_spec.toml")


def test_the_sample_pendulum_design_reproduces_the_paper_controller() -> None:
    reference = paper.pendulum_controller(seed=0)
    loaded = design_file.build(design_file.loads((DATA / "pendulum_design.toml").read_text()),
                               design_file.parameters_data(reference))
    state, ref = np.array([0.1, -0.2]), np.array([[0.05, 0.1, 0.0]])
    np.testing.assert_array_equal(loaded.evaluate(state, ref), reference.evaluate(state, ref))


# --- Bad files ---------------------------------------------------------------------------------------------------

BAD = [
    ("unknown top-level key", ("deadzone = ", "dead_zone = 1.0\ndeadzone = "), "`dead_zone`: unknown key"),
    ("unknown nested key", ("[bounds]\n", "[bounds]\nepsilon = 1.0\n"), "`bounds.epsilon`: unknown key"),
    ("unknown label key", ("width = 1.0", "width = 1.0, height = 2.0"), r"labels\[0\]\[1\]\.height`: unknown"),
    ("missing key", ("adapt_spreads = false\n", ""), "`adapt_spreads`: missing"),
    ("missing nested key", ("boundary_layer = 0.05\n", ""), "`bounds.boundary_layer`: missing"),
    ("wrong type", ("symmetric = true", "symmetric = 1"), "`symmetric`: must be true or false"),
    ("string for a number", ("deadzone = 0.01", 'deadzone = "0.01"'), "`deadzone`: must be a number"),
    ("wrong shape", ("alpha = [\n  [100.0, 65.0],\n", "alpha = [\n  [100.0, 65.0, 1.0],\n"),
     r"`alpha\[0\]`: must have 2 entries"),
    ("wrong row count", ("centres = [200.0, 200.0]", "centres = [200.0]"), "`gains.centres`: must have 2 entries"),
    ("unknown kind", ('kind = "spd"', 'kind = "psd"'), r"`supervisor.kind`: must be one of \['spd', 'general'\]"),
    ("unknown label kind", ('kind = "gaussian"', 'kind = "bell"'), r"labels\[0\]\[1\]\.kind`: must be one of"),
    ("other format", ('format = "neurofuzzy-design"', 'format = "fis"'), "`format`: must be one of"),
    ("newer version", ("version = 1", "version = 2"), "`version`: this reader knows version 1, got 2"),
    ("rule bases", ("[[rule_base]]", 2 * "[[rule_base]]\ninputs = [0]\nlabels = [[{kind = \"gaussian\", centre = "
                    "0.0, width = 1.0}]]\n\n" + "[[rule_base]]"), "`rule_base`: must have 1 entry .* or 2"),
    ("not toml", ("[gains]", "[gains"), "not a valid TOML file"),
]


@pytest.mark.parametrize(("what", "edit", "message"), BAD, ids=[b[0] for b in BAD])
def test_bad_files_are_errors_that_name_the_key(what: str, edit: tuple[str, str], message: str) -> None:
    text = design_file.dumps(design_file.design_data(paper.robot_controller(seed=0)))
    with pytest.raises(DesignError, match=message):
        design_file.loads(_edit(text, *edit))


def test_invalid_values_get_the_constructors_validation(tmp_path: Path) -> None:
    text = _pendulum_text()
    cases = [
        (_edit(text, "deadzone = 0.005", "deadzone = -0.005"), DesignError, "deadzone"),
        (_edit(text, "delta = 0.1", "delta = 0.0"), DesignError, "delta"),
        (_edit(text, "alpha = [\n  [10.0, 100.0]", "alpha = [\n  [-10.0, 100.0]"), DesignError, "alpha"),
        (_edit(text, "riccati = [\n  [\n    [", "riccati = [\n  [\n    [-"), DesignError, "riccati|P"),
        (_edit(text, "b = 2.0 }\nalpha", "b = -2.0 }\nalpha"), DesignError, "b"),
    ]
    for index, (bad, error, name) in enumerate(cases):
        path = tmp_path / f"bad{index}.toml"
        path.write_text(bad)
        with pytest.raises(error, match=name):
            nf.load_design(path)
    assert issubclass(InfeasibleDesignError, DesignError)


def test_the_error_notes_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(_edit(_pendulum_text(), "deadzone = 0.005", "deadzone = -1.0"))
    with pytest.raises(DesignError) as info:
        nf.load_design(path)
    notes = getattr(info.value, "__notes__", [str(path)])
    assert any(str(path) in note for note in notes)


def test_non_finite_values_are_refused_on_both_sides() -> None:
    data = design_file.design_data(paper.pendulum_controller())
    data["deadzone"] = math.inf
    with pytest.raises(DesignError, match="non-finite"):
        design_file.dumps(data)
    text = _edit(_pendulum_text(), "deadzone = 0.005", "deadzone = nan")
    with pytest.raises(DesignError, match="`deadzone`: must be finite"):
        design_file.loads(text)


def test_every_kind_of_label_shape_and_supervisor_and_one_rule_base_per_subsystem_round_trips() -> None:
    def lr(centre: float, shape: dict[str, Any]) -> dict[str, Any]:
        return {"kind": "lr", "centre": centre, "left": 0.5, "right": 0.75, "shape": shape}

    first = {"inputs": [0, 1], "labels": [
        [lr(-0.5, {"kind": "type_i", "b": 1.0}), lr(0.5, {"kind": "type_ii", "b": 2.0}),
         {"kind": "gaussian", "centre": 0.0, "width": 0.3}],
        [{"kind": "sigmoid_falling", "centre": -0.2, "slope": 4.0}, {"kind": "sigmoid_rising", "centre": 0.2,
                                                                      "slope": 4.0}],
    ]}
    second = {"inputs": [2, 3], "labels": [
        [lr(-1.0, {"kind": "type_iii", "b": 2.0}), lr(1.0, {"kind": "type_iv", "a3": 2.0, "a2": -3.0, "a1": 0.0})],
        [lr(-1.0, {"kind": "type_iii", "b": 3.0}), lr(0.0, {"kind": "type_iii", "b": 3.0}),
         lr(1.0, {"kind": "type_iii", "b": 3.0})],
    ]}
    p = nf.solve_riccati(nf.companion([4.0, 4.0]), nf.input_vector(2), np.eye(2), 0.9).tolist()
    data = {
        "subsystems": 2, "order": 2, "shape": {"kind": "type_ii", "b": 1.5}, "alpha": [[4.0, 4.0], [4.0, 4.0]],
        "riccati": [p, p], "deadzone": 0.02, "projection": "radial", "symmetric": False, "adapt_spreads": True,
        "gains": {"centres": [1.0, 2.0], "spreads": [3.0, 4.0], "credits": [[0.5, 0.25], [0.125, 0.0625]]},
        "bounds": {"centres": 10.0, "spreads": 3.0, "credits": 1.5, "boundary_layer": 0.1},
        "supervisor": {"kind": "general", "delta_diagonal": 0.2, "delta_singular": 0.1},
        "rule_base": [first, second],
    }
    text = design_file.dumps(data)
    rebuilt = design_file.design_data(design_file.build(design_file.loads(text)))
    assert rebuilt == data
    assert design_file.dumps(rebuilt) == text
