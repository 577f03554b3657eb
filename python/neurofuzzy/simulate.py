"""The closed loop of Fig. 7: the controller steps at the control period ``dt``, the plant integrates by RK4 with
the control held over the period (zero-order hold), with optional faults between them.

.. code-block:: text

    for k = 0 .. N-1,  t_k = k dt:
        x~_k = measure(x_k)                        noise, quantisation, dropouts (Faults); the last one present
        r_k  = reference(t_k)                      (n, p+1): y_id and its derivatives
        u_k  = controller.step(x~_k, r_k, dt).u    adapts by (34) unless in the deadzone (36)
        u_k' = actuate(u_k)                        delay, saturation, rate limit (Faults)
        x_{k+1} = RK4(plant, t_k, x_k, u_k', dt)   the loaded plant after a payload step

With a built-in plant (:class:`~neurofuzzy.plants.InvertedPendulum`, :class:`~neurofuzzy.plants.TwoLinkRobot`)
tracking its own reference and a native :class:`~neurofuzzy.Controller`, the whole loop runs in Rust with the GIL
released (``nfpaper::closed_loop::run_with``); any other plant or controller runs the same loop from Python, with
the faults applied by the same Rust code (:class:`~neurofuzzy.FaultInjector`) and what the controller is told
of them (``saturation_aware``, ``hold_missing``) passed as the options of its step. Both give a
:class:`SimulationResult`, and both compute its summary with the same Rust statistics
(``nfpaper::summary::Statistics``). Every per-step quantity is recorded at the state *before* the step.

A step that leaves the plant's ranges or whose controller fails stops the run: :func:`simulate` raises that
error with the step's index and time in a note and the partial result as the error's ``result`` attribute;
:func:`run_case` returns the summary with ``diverged`` set instead.
"""

from __future__ import annotations

import importlib
import inspect
import math
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Optional, Union, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from neurofuzzy._core import Controller, FaultInjector, Faults, run_native, summarise
from neurofuzzy.errors import NonFiniteError
from neurofuzzy.plants import InvertedPendulum, Plant, TwoLinkRobot, stepper

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["CaseResult", "Faults", "SimulationResult", "SUMMARY_KEYS", "run_case", "simulate"]

#: The keys of :meth:`SimulationResult.summary`.
SUMMARY_KEYS = (
    "rms_error",
    "max_error",
    "rms_error_last_5s",
    "max_error_last_5s",
    "peak_u",
    "time_saturated",
    "deadzone_fraction",
    "supervisor_interventions",
    "projections",
    "steps",
    "diverged",
    "diverged_at",
    "wall_time_s",
)

# A run that has taken this long (s) without finishing gets a progress bar.
_PROGRESS_AFTER_S = 2.0
# Steps between looks at the clock and between updates of the bar.
_PROGRESS_EVERY = 1024
# The tail of the summary, s.
_WINDOW = 5.0

# What a neurofuzzy Controller's step reports besides u.
_REPORTED = ("sigma", "in_deadzone", "supervised", "lyapunov", "projected")

Array = NDArray[np.float64]


@dataclass
class SimulationResult:
    """The recorded closed loop of :func:`simulate`; ``N`` steps, ``n`` outputs, relative degree ``p``.

    Unpacks as ``t, y = result``; :meth:`plot` draws it and :meth:`summary` gives its statistics. A run that
    stopped early holds the steps it took (``len(result) < planned_steps``).
    """

    #: Times ``t_k = k dt``, shape ``(N,)``.
    t: Array
    #: True plant states before each step, shape ``(N, n*p)``.
    x: Array
    #: The measurements the controller was given (NaN while missing), shape ``(N, n*p)``.
    x_measured: Array
    #: Outputs ``y_i = x[i*p]``, shape ``(N, n)``.
    y: Array
    #: Desired outputs ``y_id``, shape ``(N, n)``.
    y_d: Array
    #: True tracking errors ``y - y_d``, shape ``(N, n)``.
    e: Array
    #: Commanded controls, shape ``(N, n)``.
    u: Array
    #: Controls the plant received over each period (after delay, saturation and rate limit), shape ``(N, n)``.
    u_applied: Array
    #: ``sigma_i = b^T P_i e_i`` of (34), shape ``(N, n)``.
    sigma: Array
    #: Whether adaptation held still (deadzone (36)), shape ``(N,)``.
    in_deadzone: NDArray[np.bool_]
    #: Whether the actuator limited the control, shape ``(N,)``.
    saturated: NDArray[np.bool_]
    #: Parameter components the projection acted on, shape ``(N,)``.
    projected: NDArray[np.int64]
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
    #: The steps the run was to take.
    planned_steps: int
    #: The time of the step that stopped the run early, or None.
    diverged_at: Optional[float] = None
    #: Whether the loop ran natively (in Rust).
    native: bool = False

    def __iter__(self) -> Iterator[Array]:
        """``t, y = result``."""
        return iter((self.t, self.y))

    def __len__(self) -> int:
        return len(self.t)

    @property
    def t_end(self) -> float:
        """The simulated time the run was to cover, ``planned_steps * dt``, s."""
        return self.planned_steps * self.dt

    def summary(self, window: float = _WINDOW) -> dict[str, Any]:
        """The statistics of the run, as JSON-ready numbers (lists have one entry per output).

        ``rms_error``, ``max_error``: RMS and largest ``|y_i - y_id|`` of the true error over the steps taken;
        ``rms_error_last_5s``, ``max_error_last_5s``: the same over the last ``window`` seconds of the planned run
        (NaN if no step fell in it); ``peak_u``: largest commanded ``|u_i|``; ``time_saturated``: seconds in which
        the actuator limited the control; ``deadzone_fraction``: fraction of steps inside the deadzone;
        ``supervisor_interventions``: steps in which the supervisor changed G-hat; ``projections``: parameter
        components the projection acted on; ``steps``: steps taken; ``diverged``, ``diverged_at``: whether the
        run stopped early and when; ``wall_time_s``: wall-clock time of the loop. Computed by the same Rust code
        as the native loop's summary.

        Parameters
        ----------
        window : float
            Length of the tail, s.
        """
        return summarise(
            self.t,
            self.e,
            self.u,
            dt=self.dt,
            steps=self.planned_steps,
            window=window,
            in_deadzone=self.in_deadzone,
            supervised=np.diff(self.supervisor, prepend=0).astype(bool),
            saturated=self.saturated,
            projected=self.projected,
            diverged_at=self.diverged_at,
            wall_time_s=self.wall_time_s,
        )

    def plot(self, title: Optional[str] = None) -> tuple[Figure, NDArray[Any]]:
        """Outputs against references, errors, controls, parameter norms and deadzone activity.

        Parameters
        ----------
        title : str, optional
            The figure's title.
        """
        from neurofuzzy.plot import simulation

        return simulation(self, title=title)


@dataclass(frozen=True)
class CaseResult:
    """One run of :func:`run_case`: its summary, the error that stopped it (if one did) and, when asked for, the
    recorded run."""

    #: The keys of :data:`SUMMARY_KEYS`.
    summary: dict[str, Any]
    #: The message of the error that stopped the run early, or None.
    error: Optional[str] = None
    #: The recorded run, with ``trajectories=True``.
    result: Optional[SimulationResult] = None


def _progress_bar(total: int, initial: int) -> Any:
    """A tqdm bar, or None when tqdm is not installed."""
    try:
        tqdm = importlib.import_module("tqdm")
    except ImportError:
        return None
    return tqdm.tqdm(total=total, initial=initial, unit="step", unit_scale=True, desc="simulate", leave=False)


def _builtin(plant: Any) -> bool:
    return isinstance(plant, (InvertedPendulum, TwoLinkRobot))


def _own_reference(plant: Any, reference: Any) -> bool:
    """Whether ``reference`` is the built-in plant's own (None or its bound ``reference`` method)."""
    if reference is None:
        return True
    return getattr(reference, "__self__", None) is plant and getattr(reference, "__name__", "") == "reference"


def _check_times(t_end: float, dt: float) -> int:
    if isinstance(dt, bool) or not (isinstance(dt, (int, float)) and dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt must be a positive finite number, got {dt!r}")
    if isinstance(t_end, bool) or not (isinstance(t_end, (int, float)) and t_end > 0 and math.isfinite(t_end)):
        raise ValueError(f"t_end must be a positive finite number, got {t_end!r}")
    return max(1, round(t_end / dt))


def _from_native(run: dict[str, Any], dt: float, p: int) -> SimulationResult:
    """The SimulationResult of a native run's recording."""
    x, reference = run["x"], run["reference"]
    y = x[:, ::p].copy()
    y_d = reference[:, :, 0].copy()
    stop = run["stop"]
    return SimulationResult(
        t=run["t"],
        x=x,
        x_measured=run.get("x_measured", x),
        y=y,
        y_d=y_d,
        e=y - y_d,
        u=run["u"],
        u_applied=run.get("u_applied", run["u"]),
        sigma=run["sigma"],
        in_deadzone=run["in_deadzone"],
        saturated=run["saturated"],
        projected=run["projected"],
        parameter_norms=run["parameter_norms"],
        supervisor=np.cumsum(run["supervised"], dtype=np.int64),
        lyapunov=run["lyapunov"],
        reference=reference,
        x_final=run["x_final"],
        dt=float(dt),
        wall_time_s=float(run["summary"]["wall_time_s"]),
        planned_steps=int(run["steps"]),
        diverged_at=None if stop is None else float(stop[1]),
        native=True,
    )


def _raise_with(error: BaseException, k: int, t: float, steps: int, partial: SimulationResult) -> None:
    """Raises ``error`` with the step, its time and the partial result attached."""
    if hasattr(error, "add_note"):
        error.add_note(f"in simulate at t = {t:.6g} s (step {k} of {steps}); the partial result is error.result")
    error.result = partial  # type: ignore[attr-defined]
    raise error


def simulate(
    plant: Plant,
    controller: Any,
    reference: Optional[Callable[[float], ArrayLike]] = None,
    t_end: float = 20.0,
    dt: float = 1e-3,
    x0: Optional[ArrayLike] = None,
    *,
    faults: Optional[Faults] = None,
    seed: int = 0,
    progress: Optional[bool] = None,
    native: Optional[bool] = None,
    raise_on_divergence: bool = True,
) -> SimulationResult:
    """Runs ``controller`` on ``plant`` for ``t_end`` seconds at the control period ``dt``.

    Parameters
    ----------
    plant : Plant
        The plant: a built-in plant (:class:`~neurofuzzy.plants.InvertedPendulum`,
        :class:`~neurofuzzy.plants.TwoLinkRobot`) or any object of the :class:`~neurofuzzy.plants.Plant`
        protocol; integrated by its own ``step`` if it has one, else by RK4 on its ``derivative``.
    controller : Controller
        A :class:`~neurofuzzy.Controller`, or anything with ``step(x, reference, dt)`` returning an object with
        ``u`` (and, recorded when present, ``sigma``, ``in_deadzone``, ``supervised``, ``lyapunov``,
        ``projected``); ``parameter_norms()`` is recorded when present. It adapts in place. With
        ``faults.saturation_aware`` its ``step`` is also given ``input_limits=`` (the limits ``u_max``, shape
        ``(n,)``) and with ``faults.hold_missing`` a missing measurement (NaN) with ``on_missing="last"``, as
        :meth:`~neurofuzzy.Controller.step` takes them.
    reference : callable, optional
        ``reference(t) -> (n, p+1)``; default ``plant.reference``.
    t_end : float
        Simulated time, s; the run takes ``round(t_end / dt)`` steps.
    dt : float
        Control period and integration step, s.
    x0 : array_like, shape (n*p,), optional
        Initial state; default ``plant.initial_state()``.
    faults : Faults, optional
        Measurement noise, quantisation, dropouts, delay, saturation, rate limits and a payload step.
    seed : int
        Seed of the measurement noise.
    progress : bool, optional
        For the loop driven from Python: ``True`` shows a progress bar, ``False`` never; ``None`` shows one once
        the run has taken 2 s.
    native : bool, optional
        ``None`` runs the loop natively when it can (a built-in plant with its own reference and a native
        controller), ``False`` always from Python, ``True`` natively or raises.
    raise_on_divergence : bool
        ``False`` returns the partial result of a run stopped by a step's error (its summary says ``diverged``
        and when) instead of raising it.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        For a non-positive ``dt`` or ``t_end``, sizes that do not agree, or ``native=True`` where the loop cannot
        run natively.
    NeuroFuzzyError
        The error of the step that stopped the run (e.g. :class:`~neurofuzzy.errors.NonFiniteError` or a
        :class:`~neurofuzzy.errors.DesignError` naming a state out of range when the plant diverges), with the
        step and its time in a note and the partial :class:`SimulationResult` as its ``result``.
    """
    steps = _check_times(t_end, dt)
    n, p = int(plant.subsystems), int(plant.order)
    if int(plant.states) != n * p:
        raise ValueError(f"plant.states = {plant.states} must be plant.subsystems * plant.order = {n * p}")
    possible = _builtin(plant) and isinstance(controller, Controller) and _own_reference(plant, reference)
    if native and not possible:
        raise ValueError(
            "native=True needs a built-in plant (InvertedPendulum, TwoLinkRobot) tracking its own reference and "
            "a neurofuzzy Controller"
        )
    if possible and native is not False:
        builtin = cast(Union[InvertedPendulum, TwoLinkRobot], plant)
        run = run_native(builtin, controller, t_end=t_end, dt=dt, x0=x0, faults=faults, seed=seed, record=True)
        result = _from_native(run, dt, p)
        if run["stop"] is not None and raise_on_divergence:
            k, t, error = run["stop"]
            _raise_with(error, k, t, steps, result)
        return result
    try:
        return _python_loop(plant, controller, reference, steps, dt, x0, faults, seed, progress)
    except Exception as error:
        partial = getattr(error, "result", None)
        if raise_on_divergence or not isinstance(partial, SimulationResult):
            raise
        return partial


def _python_loop(
    plant: Plant,
    controller: Any,
    reference: Optional[Callable[[float], ArrayLike]],
    steps: int,
    dt: float,
    x0: Optional[ArrayLike],
    faults: Optional[Faults],
    seed: int,
    progress: Optional[bool],
) -> SimulationResult:
    """The loop of :func:`simulate` driven from Python."""
    n, p = int(plant.subsystems), int(plant.order)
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
    injector = FaultInjector(faults, n * p, n, dt, seed) if faults is not None else None
    # What the controller is told, as the native loop tells it: the limits on every step, and a missing
    # measurement as missing (NaN) with the hold of the last control.
    told: dict[str, Any] = {}
    if faults is not None and faults.saturation_aware:
        told["input_limits"] = np.array(np.broadcast_to(np.asarray(faults.u_max, dtype=np.float64), (n,)))
    told_missing = {**told, "on_missing": "last"} if faults is not None and faults.hold_missing else None
    _check_told(controller, told_missing if told_missing is not None else told)
    loaded: Optional[Any] = None
    payload_at = math.inf
    if injector is not None and injector.payload is not None:
        payload_at, factor = injector.payload
        with_payload = getattr(plant, "with_payload", None)
        if with_payload is None:
            raise ValueError("faults.payload needs a plant with a with_payload(factor) method")
        loaded = stepper(with_payload(factor))

    t = np.arange(steps, dtype=np.float64) * dt
    xs = np.empty((steps, n * p))
    refs = np.empty((steps, n, p + 1))
    us = np.empty((steps, n))
    # Without faults the measurement is the state and the applied input the commanded one: the same arrays.
    measured = np.empty((steps, n * p)) if injector is not None else xs
    applied_us = np.empty((steps, n)) if injector is not None else us
    sigmas = np.full((steps, n), np.nan)
    deadzone = np.zeros(steps, dtype=bool)
    supervised = np.zeros(steps, dtype=bool)
    saturated = np.zeros(steps, dtype=bool)
    projected = np.zeros(steps, dtype=np.int64)
    lyapunov = np.full(steps, np.nan)
    norms = np.full((steps, n, 3), np.nan)

    advance = stepper(plant)
    control = controller.step
    parameter_norms: Any = getattr(controller, "parameter_norms", None)
    times = t.tolist()
    bar = _progress_bar(steps, 0) if progress else None
    start = time.perf_counter()
    held = x
    k = 0
    done = 0
    try:
        fields: list[str] = []
        full = False
        for k in range(steps):
            tk = times[k]
            present = True
            if injector is not None:
                seen, present = injector.measure(tk, x)
                measured[k] = seen
                if present:
                    held = seen
            else:
                held = x
            r = reference(tk)
            if told_missing is not None and not present:
                report = control(seen, r, dt, **told_missing)
            else:
                report = control(held, r, dt, **told)
            if not k:
                # The first result decides which fields exist, so the loop itself does no getattr.
                fields = [name for name in _REPORTED if hasattr(report, name)]
                full = len(fields) == len(_REPORTED) and parameter_norms is not None
            u = report.u
            if injector is not None:
                applied, saturated[k] = injector.actuate(u)
            else:
                applied = u
            xs[k] = x
            refs[k] = r
            us[k] = u
            if injector is not None:
                applied_us[k] = applied
            if full:
                sigmas[k] = report.sigma
                deadzone[k] = report.in_deadzone
                supervised[k] = report.supervised
                lyapunov[k] = report.lyapunov
                projected[k] = report.projected
                norms[k] = parameter_norms()
            else:
                _record_partial(report, fields, k, sigmas, deadzone, supervised, lyapunov, projected)
                if parameter_norms is not None:
                    norms[k] = parameter_norms()
            done = k + 1
            x = np.asarray((loaded if loaded is not None and tk >= payload_at else advance)(tk, x, applied, dt))
            if not np.isfinite(x).all():
                raise NonFiniteError(f"the plant's state is not finite after the step at t = {tk:.6g} s")
            if not k % _PROGRESS_EVERY and k:
                if bar is None and progress is None and time.perf_counter() - start > _PROGRESS_AFTER_S:
                    bar = _progress_bar(steps, k)
                elif bar is not None:
                    bar.update(_PROGRESS_EVERY)
    except Exception as error:
        partial = _assemble(
            done, t, xs, measured, refs, us, applied_us, sigmas, deadzone, saturated, projected, norms, supervised,
            lyapunov, xs[done - 1] if done else x, dt, time.perf_counter() - start, steps, times[k],
        )
        _raise_with(error, k, times[k], steps, partial)
    finally:
        if bar is not None:
            bar.update(k + 1 - bar.n)
            bar.close()
    return _assemble(
        steps, t, xs, measured, refs, us, applied_us, sigmas, deadzone, saturated, projected, norms, supervised,
        lyapunov, x, dt, time.perf_counter() - start, steps, None,
    )


def _check_told(controller: Any, options: Mapping[str, Any]) -> None:
    """Refuses, before the loop, a controller whose ``step`` does not take the options the faults pass to it
    (its TypeError inside the loop would end the run as if it had diverged)."""
    if not options or isinstance(controller, Controller):
        return
    try:
        signature = inspect.signature(controller.step)
    except (TypeError, ValueError):
        return  # no signature to check: the call will tell
    try:
        signature.bind(None, None, 1.0, **options)
    except TypeError as error:
        raise ValueError(
            f"faults.saturation_aware and faults.hold_missing pass {', '.join(f'{k}=' for k in options)} to the "
            f"controller's step, which does not take them ({error})"
        ) from None


def _assemble(
    done: int,
    t: Array,
    xs: Array,
    measured: Array,
    refs: Array,
    us: Array,
    applied: Array,
    sigmas: Array,
    deadzone: NDArray[np.bool_],
    saturated: NDArray[np.bool_],
    projected: NDArray[np.int64],
    norms: Array,
    supervised: NDArray[np.bool_],
    lyapunov: Array,
    x_final: Any,
    dt: float,
    wall: float,
    steps: int,
    diverged_at: Optional[float],
) -> SimulationResult:
    """The SimulationResult of the first ``done`` recorded steps of the Python loop."""
    p = xs.shape[1] // us.shape[1]
    y = xs[:done, ::p].copy()
    y_d = refs[:done, :, 0].copy()
    return SimulationResult(
        t=t[:done],
        x=xs[:done],
        x_measured=measured[:done],
        y=y,
        y_d=y_d,
        e=y - y_d,
        u=us[:done],
        u_applied=applied[:done],
        sigma=sigmas[:done],
        in_deadzone=deadzone[:done],
        saturated=saturated[:done],
        projected=projected[:done],
        parameter_norms=norms[:done],
        supervisor=np.cumsum(supervised[:done], dtype=np.int64),
        lyapunov=lyapunov[:done],
        reference=refs[:done],
        x_final=np.asarray(x_final, dtype=np.float64),
        dt=float(dt),
        wall_time_s=wall,
        planned_steps=steps,
        diverged_at=diverged_at,
    )


def _record_partial(
    report: Any,
    fields: list[str],
    k: int,
    sigmas: Array,
    deadzone: NDArray[np.bool_],
    supervised: NDArray[np.bool_],
    lyapunov: Array,
    projected: NDArray[np.int64],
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
    if "projected" in fields:
        projected[k] = report.projected


def run_case(
    plant: Union[InvertedPendulum, TwoLinkRobot],
    controller: Controller,
    *,
    faults: Optional[Faults] = None,
    seed: int = 0,
    t_end: float = 20.0,
    dt: float = 1e-3,
    x0: Optional[ArrayLike] = None,
    perturbation: Optional[Mapping[str, float]] = None,
    trajectories: bool = False,
) -> CaseResult:
    """One case of a robustness campaign: a single native call with the GIL released, the controller unchanged.

    A copy of ``controller`` runs on ``plant``, perturbed by ``perturbation``, tracking the plant's own reference,
    with ``faults`` seeded by ``seed``. The arguments pickle, so cases run on threads (in parallel: the call
    releases the GIL), on processes or on a cluster alike.

    Parameters
    ----------
    plant : InvertedPendulum or TwoLinkRobot
        The built-in plant, perturbed or not.
    controller : Controller
        The controller to start from (e.g. ``Controller(design, parameters)``); it is not changed.
    faults : Faults, optional
        The faults of the run.
    seed : int
        Seed of the measurement noise.
    t_end : float
        Simulated time, s.
    dt : float
        Control period, s.
    x0 : array_like, optional
        Initial state; default the plant's.
    perturbation : mapping of str to float, optional
        Scaling factors of the plant's parameters, the keywords of ``plant.perturbed`` (``masses``, ``lengths``,
        ``inertias``, ``friction``).
    trajectories : bool
        Whether to record the run (:attr:`CaseResult.result`).

    Returns
    -------
    CaseResult
        The summary (``diverged`` set if the run stopped early, with :attr:`CaseResult.error` saying why).

    Raises
    ------
    TypeError
        If ``plant`` is not a built-in plant.
    ValueError
        For bad arguments (sizes, times, faults); a run that diverges does not raise.

    Examples
    --------
    >>> from neurofuzzy import Faults, paper
    >>> from neurofuzzy.simulate import run_case
    >>> case = run_case(paper.pendulum_plant(), paper.pendulum_controller(seed=0), t_end=1.0,
    ...                 faults=Faults(noise_std=[1e-3, 1e-2]), seed=4, perturbation={"masses": 1.2})
    >>> case.summary["steps"], case.summary["diverged"]
    (1000, False)
    """
    _check_times(t_end, dt)
    if not isinstance(controller, Controller):
        raise TypeError(f"controller must be a neurofuzzy Controller, got {type(controller).__name__}")
    if perturbation:
        if not _builtin(plant):
            raise TypeError(f"plant must be a built-in plant (InvertedPendulum or TwoLinkRobot), got {plant!r}")
        plant = plant.perturbed(**perturbation)
    run = run_native(
        plant, controller, t_end=t_end, dt=dt, x0=x0, faults=faults, seed=seed, record=trajectories, in_place=False
    )
    stop = run["stop"]
    result = _from_native(run, dt, int(plant.order)) if trajectories else None
    return CaseResult(summary=run["summary"], error=None if stop is None else str(stop[2]), result=result)
