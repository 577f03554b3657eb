"""The closed loop of Fig. 7 driven from Python: the controller steps at the control period ``dt``, the plant
integrates by RK4 with the control held over the period (zero-order hold).

.. code-block:: text

    for k = 0 .. N-1,  t_k = k dt:
        r_k = reference(t_k)                     (n, p+1): y_id and its derivatives
        u_k = controller.step(x_k, r_k, dt).u    adapts by (34) unless in the deadzone (36)
        x_{k+1} = RK4(plant, t_k, x_k, u_k, dt)

Every per-step quantity is recorded at the state *before* the step, as the Rust runner
(``nfpaper::closed_loop::run``) records it, so the statistics of :meth:`SimulationResult.summary` agree with a
Rust run of the same setup. The arrays are preallocated, and the loop hands the plant's state array straight back
to the Rust controller and plant, so a 20 s robot run at 1 kHz takes well under a second.
"""

from __future__ import annotations

import importlib
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Optional

import numpy as np
from numpy.typing import ArrayLike, NDArray

from neurofuzzy.plants import Plant, stepper

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["SimulationResult", "simulate", "SUMMARY_KEYS"]

#: The keys of :meth:`SimulationResult.summary`.
SUMMARY_KEYS = (
    "rms_error",
    "max_error",
    "rms_error_last_5s",
    "peak_u",
    "deadzone_fraction",
    "supervisor_interventions",
    "wall_time_s",
)

# A run that has taken this long (s) without finishing gets a progress bar.
_PROGRESS_AFTER_S = 2.0
# Steps between looks at the clock and between updates of the bar.
_PROGRESS_EVERY = 1024

# What a neurofuzzy Controller's step reports besides u.
_REPORTED = ("sigma", "in_deadzone", "supervised", "lyapunov")

Array = NDArray[np.float64]


@dataclass
class SimulationResult:
    """The recorded closed loop of :func:`simulate`; ``N`` steps, ``n`` outputs, relative degree ``p``.

    Unpacks as ``t, y = result``; :meth:`plot` draws it and :meth:`summary` gives its statistics.
    """

    #: Times ``t_k = k dt``, shape ``(N,)``.
    t: Array
    #: Plant states before each step, shape ``(N, n*p)``.
    x: Array
    #: Outputs ``y_i = x[i*p]``, shape ``(N, n)``.
    y: Array
    #: Desired outputs ``y_id``, shape ``(N, n)``.
    y_d: Array
    #: Tracking errors ``y - y_d``, shape ``(N, n)``.
    e: Array
    #: Controls held over each period, shape ``(N, n)``.
    u: Array
    #: ``sigma_i = b^T P_i e_i`` of (34), shape ``(N, n)``.
    sigma: Array
    #: Whether adaptation held still (deadzone (36)), shape ``(N,)``.
    in_deadzone: NDArray[np.bool_]
    #: Norms of ``(theta_c_i, theta_a_i, omega_i.)`` after each step, shape ``(N, n, 3)`` (NaN if the controller
    #: has no ``parameter_norms``).
    parameter_norms: Array
    #: Cumulative count of steps in which the supervisor changed G-hat, shape ``(N,)``.
    supervisor: NDArray[np.int64]
    #: The Lyapunov function of each step, shape ``(N,)`` (NaN if the controller reports none).
    lyapunov: Array
    #: The reference samples, shape ``(N, n, p+1)``.
    reference: Array
    #: The state after the last step, shape ``(n*p,)``.
    x_final: Array
    #: The control period, s.
    dt: float
    #: Wall-clock time of the loop, s.
    wall_time_s: float

    def __iter__(self) -> Iterator[Array]:
        """``t, y = result``."""
        return iter((self.t, self.y))

    def __len__(self) -> int:
        return len(self.t)

    @property
    def t_end(self) -> float:
        """The simulated time ``N dt``, s."""
        return len(self.t) * self.dt

    def summary(self, window: float = 5.0) -> dict[str, Any]:
        """The statistics of the run, as JSON-ready numbers (lists have one entry per output).

        ``rms_error``, ``max_error``: RMS and largest ``|y_i - y_id|`` over the run; ``rms_error_last_5s``: RMS over
        the last ``window`` seconds; ``peak_u``: largest ``|u_i|``; ``deadzone_fraction``: fraction of steps
        inside the deadzone; ``supervisor_interventions``: steps in which the supervisor changed G-hat;
        ``wall_time_s``: wall-clock time of the loop.

        Parameters
        ----------
        window : float
            Length of the tail for ``rms_error_last_5s``, s.
        """
        tail = self.t >= self.t_end - window
        e = self.e
        return {
            "rms_error": np.sqrt(np.mean(e**2, axis=0)).tolist(),
            "max_error": np.max(np.abs(e), axis=0).tolist(),
            "rms_error_last_5s": np.sqrt(np.mean(e[tail] ** 2, axis=0)).tolist(),
            "peak_u": np.max(np.abs(self.u), axis=0).tolist(),
            "deadzone_fraction": float(np.mean(self.in_deadzone)),
            "supervisor_interventions": int(self.supervisor[-1]) if len(self.supervisor) else 0,
            "wall_time_s": self.wall_time_s,
        }

    def plot(self, title: Optional[str] = None) -> tuple[Figure, NDArray[Any]]:
        """Outputs against references, errors, controls, parameter norms and deadzone activity.

        Parameters
        ----------
        title : str, optional
            The figure's title.
        """
        from neurofuzzy.plot import simulation

        return simulation(self, title=title)


def _progress_bar(total: int, initial: int) -> Any:
    """A tqdm bar, or None when tqdm is not installed."""
    try:
        tqdm = importlib.import_module("tqdm")
    except ImportError:
        return None
    return tqdm.tqdm(total=total, initial=initial, unit="step", unit_scale=True, desc="simulate", leave=False)


def simulate(
    plant: Plant,
    controller: Any,
    reference: Optional[Callable[[float], ArrayLike]] = None,
    t_end: float = 20.0,
    dt: float = 1e-3,
    x0: Optional[ArrayLike] = None,
    progress: Optional[bool] = None,
) -> SimulationResult:
    """Runs ``controller`` on ``plant`` for ``t_end`` seconds at the control period ``dt``.

    Parameters
    ----------
    plant : Plant
        The plant: a Rust plant (:class:`~neurofuzzy.plants.InvertedPendulum`,
        :class:`~neurofuzzy.plants.TwoLinkRobot`) or any object of the :class:`~neurofuzzy.plants.Plant` protocol;
        integrated by its own ``step`` if it has one, else by RK4 on its ``derivative``.
    controller : Controller
        Anything with ``step(x, reference, dt)`` returning an object with ``u`` (and, recorded when present,
        ``sigma``, ``in_deadzone``, ``supervised``, ``lyapunov``); ``parameter_norms()`` is recorded when present.
    reference : callable, optional
        ``reference(t) -> (n, p+1)``; default ``plant.reference``.
    t_end : float
        Simulated time, s; the run takes ``round(t_end / dt)`` steps.
    dt : float
        Control period and integration step, s.
    x0 : array_like, shape (n*p,), optional
        Initial state; default ``plant.initial_state()``.
    progress : bool, optional
        ``True`` shows a progress bar, ``False`` never; ``None`` shows one once the run has taken 2 s.

    Raises
    ------
    ValueError
        For a non-positive ``dt`` or ``t_end``, or sizes that do not agree; the controller's errors (e.g.
        :class:`~neurofuzzy.errors.NonFiniteError` when the plant diverges) pass through with the time noted.
    """
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt must be positive and finite, got {dt}")
    if not (t_end > 0 and math.isfinite(t_end)):
        raise ValueError(f"t_end must be positive and finite, got {t_end}")
    n, p = int(plant.n_inputs), int(plant.relative_degree)
    if int(plant.n_states) != n * p:
        raise ValueError(f"plant.n_states = {plant.n_states} must be n_inputs * relative_degree = {n * p}")
    if reference is None:
        reference = getattr(plant, "reference", None)
        if reference is None:
            raise ValueError("reference is required: the plant has no reference()")
    if x0 is None:
        initial = getattr(plant, "initial_state", None)
        if initial is None:
            raise ValueError("x0 is required: the plant has no initial_state()")
        x0 = initial()
    x = np.array(x0, dtype=np.float64)
    if x.shape != (n * p,):
        raise ValueError(f"x0 has shape {x.shape}, needs ({n * p},)")

    steps = max(1, round(t_end / dt))
    t = np.arange(steps, dtype=np.float64) * dt
    xs = np.empty((steps, n * p))
    refs = np.empty((steps, n, p + 1))
    us = np.empty((steps, n))
    sigmas = np.full((steps, n), np.nan)
    deadzone = np.zeros(steps, dtype=bool)
    supervised = np.zeros(steps, dtype=bool)
    lyapunov = np.full(steps, np.nan)
    norms = np.full((steps, n, 3), np.nan)

    advance = stepper(plant)
    control = controller.step
    parameter_norms: Any = getattr(controller, "parameter_norms", None)
    times = t.tolist()
    bar = _progress_bar(steps, 0) if progress else None
    start = time.perf_counter()
    k = 0
    try:
        fields: list[str] = []
        full = False
        for k in range(steps):
            tk = times[k]
            r = reference(tk)
            report = control(x, r, dt)
            if not k:
                # The first result decides which fields exist, so the loop itself does no getattr.
                fields = [name for name in _REPORTED if hasattr(report, name)]
                full = len(fields) == len(_REPORTED) and parameter_norms is not None
            u = report.u
            xs[k] = x
            refs[k] = r
            us[k] = u
            if full:
                sigmas[k] = report.sigma
                deadzone[k] = report.in_deadzone
                supervised[k] = report.supervised
                lyapunov[k] = report.lyapunov
                norms[k] = parameter_norms()
            else:
                _record_partial(report, fields, k, sigmas, deadzone, supervised, lyapunov)
                if parameter_norms is not None:
                    norms[k] = parameter_norms()
            x = advance(tk, x, u, dt)
            if not k % _PROGRESS_EVERY and k:
                if bar is None and progress is None and time.perf_counter() - start > _PROGRESS_AFTER_S:
                    bar = _progress_bar(steps, k)
                elif bar is not None:
                    bar.update(_PROGRESS_EVERY)
    except Exception as error:
        if hasattr(error, "add_note"):
            error.add_note(f"in simulate at t = {times[k]:.6g} s (step {k} of {steps})")
        raise
    finally:
        if bar is not None:
            bar.update(k + 1 - bar.n)
            bar.close()
    wall = time.perf_counter() - start

    y = xs[:, ::p].copy()
    y_d = refs[:, :, 0].copy()
    return SimulationResult(
        t=t,
        x=xs,
        y=y,
        y_d=y_d,
        e=y - y_d,
        u=us,
        sigma=sigmas,
        in_deadzone=deadzone,
        parameter_norms=norms,
        supervisor=np.cumsum(supervised, dtype=np.int64),
        lyapunov=lyapunov,
        reference=refs,
        x_final=np.asarray(x, dtype=np.float64),
        dt=float(dt),
        wall_time_s=wall,
    )


def _record_partial(
    report: Any,
    fields: list[str],
    k: int,
    sigmas: Array,
    deadzone: NDArray[np.bool_],
    supervised: NDArray[np.bool_],
    lyapunov: Array,
) -> None:
    """Records what a controller that is not a neurofuzzy Controller reports."""
    if "sigma" in fields:
        sigmas[k] = report.sigma
    if "in_deadzone" in fields:
        deadzone[k] = report.in_deadzone
    if "supervised" in fields:
        supervised[k] = report.supervised
    if "lyapunov" in fields:
        lyapunov[k] = report.lyapunov
