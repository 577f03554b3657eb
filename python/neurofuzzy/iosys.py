"""The controller as a discrete-time python-control system, to interconnect with python-control plants.

:func:`controller_iosys` wraps a :class:`~neurofuzzy.Controller` as a ``control.NonlinearIOSystem`` with
sampling period ``dt``. Its state is the learned parameters ``theta = (theta_c, theta_a, omega)`` flattened
(see :func:`parameters_vector`), so that python-control owns the whole state of the loop and a run is a pure
function of its initial condition:

.. code-block:: text

    inputs   x[0] .. x[n p - 1]         the measured state (y_1, y_1', ..., y_n^(p-1))
             yd[i,k], k = 0 .. p        the reference y_id and its derivatives
    outputs  u[0] .. u[n - 1]           the control of (32) at theta_k
    update   theta_{k+1} = theta_k + dt R^-1 w sigma  (34), unless in the deadzone (36)

The output and the update are computed by a private copy of the controller (the one passed in is not changed),
so the control at step ``k`` and the parameters after it equal :meth:`Controller.step` on the same inputs.
python-control is an optional dependency (``pip install neurofuzzy[control]``).
"""

from __future__ import annotations

import copy
import importlib
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from neurofuzzy._core import Controller

__all__ = ["controller_iosys", "parameters_vector", "input_names"]

Array = NDArray[np.float64]


def _control() -> Any:
    try:
        return importlib.import_module("control")
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError(
            "the python-control bridge needs the python-control package: pip install 'neurofuzzy[control]'"
        ) from error


def _sizes(controller: Controller) -> tuple[int, int, int]:
    design: Any = controller.design
    return int(design.subsystems), int(design.order), int(design.rules)


def parameters_vector(controller: Controller) -> Array:
    """The controller's learned parameters as the state vector of :func:`controller_iosys`.

    Parameters
    ----------
    controller : Controller
        The controller.

    Returns
    -------
    numpy.ndarray
        ``theta_c`` (``n m``), ``theta_a`` (``n m``) and ``omega`` (``n n m``), each flattened in C order.
    """
    theta: Any = controller.parameters
    return np.concatenate([np.ravel(theta.theta_c), np.ravel(theta.theta_a), np.ravel(theta.omega)])


def _set_parameters(controller: Controller, state: Array, n: int, m: int) -> None:
    from neurofuzzy import Parameters

    block = n * m
    controller.set_parameters(
        Parameters(
            state[:block].reshape(n, m),
            state[block : 2 * block].reshape(n, m),
            state[2 * block :].reshape(n, n, m),
        )
    )


def input_names(subsystems: int, order: int) -> list[str]:
    """The input signal names of :func:`controller_iosys`.

    Parameters
    ----------
    subsystems : int
        ``n``.
    order : int
        ``p``.

    Returns
    -------
    list of str
        ``x[0]`` .. ``x[n p - 1]``, then ``yd[i,k]`` for each subsystem ``i`` and ``k = 0 .. p``.
    """
    return [f"x[{k}]" for k in range(subsystems * order)] + [
        f"yd[{i},{k}]" for i in range(subsystems) for k in range(order + 1)
    ]


def controller_iosys(controller: Controller, dt: float, *, name: str = "neurofuzzy") -> Any:
    """The adaptive controller as a discrete-time ``control.NonlinearIOSystem``.

    Parameters
    ----------
    controller : Controller
        The controller; a private copy is used, this one is left as it is.
    dt : float
        The control period, s: the system's sampling time and the step of the adaptation (34).
    name : str
        The system's name in interconnections.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs :func:`input_names`, outputs ``u[0]`` .. ``u[n-1]``, states ``theta[0]`` ..; start it from
        :func:`parameters_vector` of the controller.

    Raises
    ------
    ValueError
        If ``dt`` is not positive and finite.
    ImportError
        If python-control is not installed.

    Examples
    --------
    >>> import numpy as np, neurofuzzy as nf
    >>> from neurofuzzy.iosys import controller_iosys, parameters_vector
    >>> controller = nf.paper.pendulum_controller(0)
    >>> system = controller_iosys(controller, 1e-3)
    >>> system.ninputs, system.noutputs, system.nstates == parameters_vector(controller).size
    (5, 1, True)
    """
    if isinstance(dt, bool) or not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
        raise ValueError(f"`dt` = {dt!r} must be a positive finite number of seconds")
    control = _control()
    n, p, m = _sizes(controller)
    engine = copy.deepcopy(controller)
    states = n * p

    def split(inputs: Array) -> tuple[Array, Array]:
        return inputs[:states], inputs[states:].reshape(n, p + 1)

    def update(t: float, theta: Array, inputs: Array, params: Any) -> Array:
        _set_parameters(engine, np.asarray(theta, dtype=np.float64), n, m)
        x, reference = split(np.asarray(inputs, dtype=np.float64))
        engine.step(x, reference, float(dt))
        return parameters_vector(engine)

    def output(t: float, theta: Array, inputs: Array, params: Any) -> Array:
        _set_parameters(engine, np.asarray(theta, dtype=np.float64), n, m)
        x, reference = split(np.asarray(inputs, dtype=np.float64))
        return np.array(engine.evaluate(x, reference), dtype=np.float64)

    return control.nlsys(
        update,
        output,
        inputs=input_names(n, p),
        outputs=[f"u[{i}]" for i in range(n)],
        states=[f"theta[{k}]" for k in range(parameters_vector(controller).size)],
        dt=float(dt),
        name=name,
    )
