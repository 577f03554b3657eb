"""The python-control bridge: a run of the interconnected loop equals simulate on the same plant."""

from __future__ import annotations

import numpy as np
import pytest

import neurofuzzy as nf
from neurofuzzy import paper
from neurofuzzy.iosys import controller_iosys, input_names, parameters_vector

control = pytest.importorskip("control")


def plant_iosys(plant: nf.InvertedPendulum, dt: float) -> object:
    """The Rust pendulum as a discrete-time python-control system: its RK4 step with the input held over dt."""
    states = ["x[0]", "x[1]"]
    return control.nlsys(
        lambda t, x, u, params: plant.step(t, x, u, dt),
        lambda t, x, u, params: x,
        inputs=["u[0]"],
        outputs=states,
        states=states,
        dt=dt,
        name="pendulum",
    )


def test_the_interconnected_loop_equals_simulate() -> None:
    dt, steps = 1e-3, 400
    plant = nf.InvertedPendulum()
    controller = paper.pendulum_controller(0)
    expected = nf.simulate(plant, paper.pendulum_controller(0), t_end=steps * dt, dt=dt)

    loop = control.interconnect(
        [plant_iosys(plant, dt), controller_iosys(controller, dt)],
        inplist=[name for name in input_names(1, 2) if name.startswith("yd")],
        outlist=["x[0]", "x[1]", "u[0]"],
    )
    t = np.arange(steps) * dt
    reference = np.stack([plant.reference(tk).ravel() for tk in t], axis=1)
    x0 = np.concatenate([plant.initial_state(), parameters_vector(controller)])
    response = control.input_output_response(loop, t, reference, x0)

    np.testing.assert_allclose(response.outputs[:2].T, expected.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(response.outputs[2], expected.u[:, 0], rtol=0, atol=1e-9)


def test_the_wrapped_controller_is_not_changed() -> None:
    controller = paper.pendulum_controller(1)
    before = parameters_vector(controller)
    system = controller_iosys(controller, 1e-3)
    inputs = np.concatenate([[0.3, 0.0], [0.0, 0.0, 0.0]])
    after = system.updfcn(0.0, before, inputs, {})
    assert not np.array_equal(after, before)
    np.testing.assert_array_equal(parameters_vector(controller), before)


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), True])
def test_a_bad_period_is_refused_by_name(dt: float) -> None:
    with pytest.raises(ValueError, match="`dt`"):
        controller_iosys(paper.pendulum_controller(0), dt)
