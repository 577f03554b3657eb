"""Robustness campaigns: many closed-loop runs of the paper's plants under noise, saturation, payload and dropout.

A campaign is a list of :class:`Case` values, every combination of the levels given (a grid) or random samples of
them, each a 20 s closed loop of :func:`~neurofuzzy.simulate` with the faults of :class:`~neurofuzzy.Faults`.
The built-in plants run in the native loop with the GIL released, so the default thread pool runs cases in
parallel; any ``concurrent.futures.Executor`` works (processes, or a ``dask.distributed`` client or its
``get_executor()`` for a cluster). Every random quantity of a case (the initial centres, the noise, the dropout
intervals) is drawn from the case's own seeds, so the table is the same on one thread, on processes and on a
cluster.

.. code-block:: text

    noise        measurement noise std on every state component, as a fraction of its operating range
                 (the peak-to-peak of the reference's y_d^(k) over one period)
    saturation   |u_i| <= saturation * (peak |u_i| of the unsaturated adaptive run of seed 0); None: no limit
    payload      factor on the load mass (robot m2, pendulum pole mass), stepped at payload_time
    dropout      seconds of missing measurements, in one interval placed by the case's seed in [2, 18] s
    controller   "adaptive", "frozen" (the same initial controller, adaptation off) or "exact" (f and G known)
"""

from __future__ import annotations

import concurrent.futures
import csv
import importlib
import importlib.util
import itertools
import json
import math
import os
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Optional, Union

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "Case",
    "CampaignTable",
    "grid",
    "sample",
    "run_case",
    "campaign",
    "ExactModelController",
    "PLANTS",
    "CONTROLLERS",
]

PLANTS = ("pendulum", "robot")
CONTROLLERS = ("adaptive", "frozen", "exact")
#: The summary statistics every row carries (besides the case's parameters and the wall time).
STATISTICS = (
    "rms_error",
    "max_error",
    "rms_error_last_5s",
    "max_error_last_5s",
    "peak_u",
    "time_saturated",
    "supervisor_interventions",
    "projections",
    "diverged",
    "diverged_at",
)

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Case:
    """One closed-loop run of a campaign.

    Attributes
    ----------
    plant : str
        ``"pendulum"`` or ``"robot"``.
    controller : str
        ``"adaptive"``, ``"frozen"`` or ``"exact"``.
    seed : int
        The seed of the controller's initial centres (§7).
    noise : float
        Measurement noise std as a fraction of each state component's operating range.
    saturation : float or None
        The actuator limit as a fraction of the unsaturated peak ``|u_i|``; ``None`` for none.
    saturation_aware : bool
        Whether the controller is told the actuator's limits (it limits its own control, uses the limited input in
        the regressor and pauses the update of a saturated channel).
    hold_missing : bool
        Whether the controller is told of a missing measurement (it holds its control and does not adapt)
        rather than stepping on the last one.
    payload : float
        The factor on the load mass.
    payload_time : float
        When the payload changes, s (0: from the start).
    dropout : float
        Seconds of missing measurements.
    duration : float
        Simulated time, s.
    fault_seed : int
        The seed of the noise and of the dropout's placement.
    """

    plant: str
    controller: str = "adaptive"
    seed: int = 0
    noise: float = 0.0
    saturation: Optional[float] = None
    saturation_aware: bool = False
    hold_missing: bool = False
    payload: float = 1.0
    payload_time: float = 0.0
    dropout: float = 0.0
    duration: float = 20.0
    fault_seed: int = 0

    def __post_init__(self) -> None:
        if self.plant not in PLANTS:
            raise ValueError(f"`plant` = {self.plant!r} must be one of {PLANTS}")
        if self.controller not in CONTROLLERS:
            raise ValueError(f"`controller` = {self.controller!r} must be one of {CONTROLLERS}")
        for name in ("noise", "payload_time", "dropout"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"`{name}` = {value!r} must be finite and >= 0")
        if not (math.isfinite(self.payload) and self.payload > 0):
            raise ValueError(f"`payload` = {self.payload!r} must be finite and > 0")
        if self.saturation is not None and not (math.isfinite(self.saturation) and self.saturation > 0):
            raise ValueError(f"`saturation` = {self.saturation!r} must be None or finite and > 0")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ValueError(f"`duration` = {self.duration!r} must be finite and > 0")
        if self.dropout > 0 and self.dropout > self.duration - 4.0:
            raise ValueError(f"`dropout` = {self.dropout!r} s must leave 4 s of the {self.duration} s run")


Levels = Union[Sequence[Any], Any]


def _levels(value: Levels) -> list[Any]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        return [value]
    return list(value)


def grid(plant: str, **levels: Levels) -> list[Case]:
    """Every combination of the given levels, one :class:`Case` each, in a fixed order.

    Parameters
    ----------
    plant : str
        ``"pendulum"`` or ``"robot"``.
    **levels
        For any :class:`Case` field, one value or a sequence of values (e.g. ``seed=range(10)``,
        ``noise=[0, 0.01]``, ``controller=CONTROLLERS``).

    Returns
    -------
    list of Case
        The product of the levels; each case's ``fault_seed`` is its index.

    Examples
    --------
    >>> cases = grid("robot", seed=range(2), saturation=[None, 0.6])
    >>> len(cases), cases[3].seed, cases[3].saturation, cases[3].fault_seed
    (4, 1, 0.6, 3)
    """
    names = [name for name in levels]
    unknown = set(names) - {f.name for f in fields(Case)} - {"plant"}
    if unknown:
        raise ValueError(f"unknown case fields {sorted(unknown)}; allowed: {[f.name for f in fields(Case)]}")
    combos = itertools.product(*(_levels(levels[name]) for name in names))
    return [
        Case(plant, **{**dict(zip(names, combo)), "fault_seed": index}) for index, combo in enumerate(combos)
    ]


def sample(plant: str, runs: int, seed: int = 0, **levels: Levels) -> list[Case]:
    """``runs`` random cases: each field drawn uniformly from its levels (a sequence), or from a range.

    Parameters
    ----------
    plant : str
        ``"pendulum"`` or ``"robot"``.
    runs : int
        The number of cases.
    seed : int
        The seed of the draw (the same seed gives the same cases).
    **levels
        For any :class:`Case` field: a value, a sequence to pick from, or ``("uniform", lo, hi)`` for a
        continuous draw.

    Returns
    -------
    list of Case
        Each with ``seed`` drawn from ``range(1000)`` unless given, and ``fault_seed`` its index.
    """
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise ValueError(f"`runs` = {runs!r} must be a positive integer")
    rng = np.random.default_rng(seed)
    levels = {"seed": range(1000), **levels}
    cases = []
    for index in range(runs):
        values: dict[str, Any] = {}
        for name, level in levels.items():
            if isinstance(level, tuple) and len(level) == 3 and level[0] == "uniform":
                values[name] = float(rng.uniform(level[1], level[2]))
            else:
                options = _levels(level)
                values[name] = options[int(rng.integers(len(options)))]
        values["seed"] = int(values["seed"])
        cases.append(Case(plant, **values, fault_seed=index))
    return cases


# --- One run ---------------------------------------------------------------------------------------------------


def _plant(case: Case) -> Any:
    """The case's plant, carrying its payload from the start unless the payload steps later."""
    from neurofuzzy import paper

    plant = paper.pendulum_plant() if case.plant == "pendulum" else paper.robot_plant()
    if case.payload != 1.0 and case.payload_time == 0:
        plant = plant.with_payload(case.payload)
    return plant


@lru_cache(maxsize=None)
def operating_range(plant: str) -> tuple[float, ...]:
    """The peak-to-peak of each state component of the plant's reference over one period.

    Parameters
    ----------
    plant : str
        ``"pendulum"`` or ``"robot"``.

    Returns
    -------
    tuple of float
        One per state component ``(y_1, y_1', ..., y_n^(p-1))``.
    """
    from neurofuzzy import paper

    model = paper.pendulum_plant() if plant == "pendulum" else paper.robot_plant()
    period = 2 * math.pi if plant == "pendulum" else 8.0
    samples = np.stack([np.asarray(model.reference(t))[:, :-1].ravel() for t in np.linspace(0, period, 801)])
    return tuple(float(v) for v in samples.max(axis=0) - samples.min(axis=0))


@lru_cache(maxsize=None)
def unsaturated_peak(plant: str) -> tuple[float, ...]:
    """Peak ``|u_i|`` of the adaptive run of seed 0 without faults, the scale of ``Case.saturation``.

    Parameters
    ----------
    plant : str
        ``"pendulum"`` or ``"robot"``.

    Returns
    -------
    tuple of float
        One per input.
    """
    _, result = _summary(Case(plant), None, trajectories=True)
    return tuple(float(v) for v in np.max(np.abs(result.u), axis=0))


class ExactModelController:
    """The decoupling law with the plant's own f and G: ``u = G(x)^-1 (y_d^(p) - alpha . e - f(x))``.

    The baseline a model-based design would reach with a perfect model (and no disturbance model); it uses the
    same ``alpha`` as the adaptive controller of the case. Told the limits or a missing measurement (the options
    of :meth:`~neurofuzzy.Controller.step`), it limits its control or holds it, as the adaptive one does.

    Parameters
    ----------
    plant : InvertedPendulum or TwoLinkRobot
        The plant whose ``drift`` and ``gain`` it uses.
    alpha : array_like
        Shape ``(n, p)``: the error dynamics (24).
    """

    def __init__(self, plant: Any, alpha: Any) -> None:
        self.plant = plant
        self.alpha = np.asarray(alpha, dtype=np.float64)
        self._u = np.zeros(self.alpha.shape[0])

    def step(
        self,
        x: Any,
        reference: Any,
        dt: float,
        *,
        input_limits: Any = None,
        saturation: Optional[str] = None,
        on_missing: Optional[str] = None,
    ) -> Any:
        """The control at state ``x`` (``dt`` is unused: nothing adapts).

        Parameters
        ----------
        x : array_like
            The state.
        reference : array_like
            Shape ``(n, p+1)``.
        dt : float
            The control period.
        input_limits : array_like, optional
            Shape ``(n,)``: the control is limited to ``|u_i| <= input_limits[i]``.
        saturation : str, optional
            Unused: with nothing adapting there is no update to pause.
        on_missing : {"last", "zero"}, optional
            With it a measurement with a NaN entry is missing: the last control (``"last"``) or 0 (``"zero"``)
            is held.

        Returns
        -------
        object
            With ``u``.
        """
        x = np.asarray(x, dtype=np.float64)
        if on_missing is not None and np.isnan(x).any():
            u = self._u if on_missing == "last" else np.zeros_like(self._u)
        else:
            reference = np.asarray(reference, dtype=np.float64)
            n, p = self.alpha.shape
            e = x.reshape(n, p) - reference[:, :p]
            r = reference[:, p] - np.sum(self.alpha * e, axis=1)
            u = np.linalg.solve(np.asarray(self.plant.gain(x)).reshape(n, n), r - np.asarray(self.plant.drift(x)))
        if input_limits is not None:
            limits = np.asarray(input_limits, dtype=np.float64)
            u = np.clip(u, -limits, limits)
        self._u = u
        return _Control(u)


@dataclass(frozen=True)
class _Control:
    u: Array


def _controller(case: Case, plant: Any) -> Any:
    from neurofuzzy import paper

    if case.plant == "pendulum":
        controller = paper.pendulum_controller(case.seed, frozen=case.controller == "frozen")
    else:
        controller = paper.robot_controller(seed=case.seed, frozen=case.controller == "frozen")
    if case.controller == "exact":
        return ExactModelController(plant, controller.design.alpha)
    return controller


def _faults(case: Case, u_max: Optional[Sequence[float]]) -> Any:
    from neurofuzzy import Faults

    rng = np.random.default_rng([case.fault_seed, 0x5EED])
    dropouts = []
    if case.dropout > 0:
        start = float(rng.uniform(2.0, case.duration - 2.0 - case.dropout))
        dropouts.append((start, start + case.dropout))
    noise = [case.noise * r for r in operating_range(case.plant)] if case.noise > 0 else None
    payload = (case.payload_time, case.payload) if case.payload != 1.0 and case.payload_time > 0 else None
    return Faults(
        noise_std=noise,
        u_max=None if u_max is None else list(u_max),
        dropouts=dropouts or None,
        payload=payload,
        saturation_aware=case.saturation_aware and u_max is not None,
        hold_missing=case.hold_missing,
    )


def _summary(case: Case, u_max: Optional[Sequence[float]], trajectories: bool = False) -> tuple[dict[str, Any], Any]:
    """The case's summary (and its recorded run when asked): the native case for the fuzzy controllers, the loop
    driven from Python for the exact-model baseline."""
    from neurofuzzy import paper
    from neurofuzzy.simulate import run_case as native_case
    from neurofuzzy.simulate import simulate

    plant = _plant(case)
    controller = _controller(case, plant)
    faults = _faults(case, u_max)
    if isinstance(controller, ExactModelController):
        result = simulate(
            plant, controller, plant.reference, case.duration, paper.DT, faults=faults, seed=case.fault_seed,
            progress=False, raise_on_divergence=False,
        )
        return result.summary(), result
    run = native_case(
        plant, controller, faults=faults, seed=case.fault_seed, t_end=case.duration, dt=paper.DT,
        trajectories=trajectories,
    )
    return run.summary, run.result


def run_case(case: Case) -> dict[str, Any]:
    """Run one case and return its row: the case's fields, the summary statistics and the wall time.

    Parameters
    ----------
    case : Case
        The run.

    Returns
    -------
    dict
        The fields of :class:`Case`, then :data:`STATISTICS` (for a plant with several outputs, the worst output
        under each name and every output as ``<name>_<i>``, ``i`` from 1), then ``wall_time_s``.
    """
    start = time.perf_counter()
    u_max = None
    if case.saturation is not None:
        u_max = [case.saturation * peak for peak in unsaturated_peak(case.plant)]
    summary, _ = _summary(case, u_max)
    row: dict[str, Any] = asdict(case)
    for name in STATISTICS:
        value = summary.get(name)
        if isinstance(value, (list, tuple)):
            # Per output: the worst one under the statistic's name, each one after it when there are several.
            row[name] = max(value)
            if len(value) > 1:
                row.update({f"{name}_{i + 1}": v for i, v in enumerate(value)})
        else:
            row[name] = value
    row["wall_time_s"] = time.perf_counter() - start
    return row


# --- Campaigns --------------------------------------------------------------------------------------------------


@dataclass
class CampaignTable:
    """The rows of a campaign, one per case, in case order.

    Attributes
    ----------
    rows : list of dict
        Each a :func:`run_case` row.
    wall_time_s : float
        The whole campaign's wall time.
    """

    rows: list[dict[str, Any]]
    wall_time_s: float = 0.0

    @property
    def columns(self) -> tuple[str, ...]:
        """The column names: the case's fields, the statistics (per output too for several), the wall time."""
        if not self.rows:
            return tuple(f.name for f in fields(Case)) + STATISTICS + ("wall_time_s",)
        return tuple(self.rows[0])

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, name: str) -> list[Any]:
        """The values of one column.

        Parameters
        ----------
        name : str
            The column.

        Returns
        -------
        list
            One value per row.
        """
        return [row[name] for row in self.rows]

    def to_pandas(self) -> Any:
        """The table as a ``pandas.DataFrame``.

        Returns
        -------
        pandas.DataFrame
            One row per run.
        """
        pd = importlib.import_module("pandas")
        return pd.DataFrame.from_records(self.rows, columns=list(self.columns))

    def to_csv(self, path: Union[str, Path]) -> None:
        """Write the table as CSV (floats in shortest round-trip form, ``None`` as an empty field).

        Parameters
        ----------
        path : str or pathlib.Path
            The file.
        """
        with open(path, "w", newline="") as stream:
            writer = csv.writer(stream)
            writer.writerow(self.columns)
            for row in self.rows:
                writer.writerow(["" if row[c] is None else repr(row[c]) if isinstance(row[c], float) else row[c]
                                 for c in self.columns])

    def to_parquet(self, path: Union[str, Path]) -> None:
        """Write the table as Parquet (needs pandas and pyarrow).

        Parameters
        ----------
        path : str or pathlib.Path
            The file.
        """
        self.to_pandas().to_parquet(path, index=False)

    def equal_rows(self, other: CampaignTable) -> bool:
        """Whether two tables hold the same results, row for row (wall times aside).

        Parameters
        ----------
        other : CampaignTable
            The other table.

        Returns
        -------
        bool
            ``True`` when every row is equal but for ``wall_time_s``.
        """
        def strip(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
            return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in rows]

        return strip(self.rows) == strip(other.rows)

    def summary(self, by: Sequence[str] = ("controller", "noise", "saturation", "payload", "dropout")) -> list[dict[str, Any]]:
        """Per group of the given fields: runs, survival (the fraction not diverged) and error quantiles.

        Parameters
        ----------
        by : sequence of str
            The case fields to group by.

        Returns
        -------
        list of dict
            One per group, sorted: the group's values, ``runs``, ``survival``, and the median and 90th percentile
            of ``rms_error_last_5s`` over the runs that stayed bounded.
        """
        groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
        for row in self.rows:
            groups.setdefault(tuple(row[k] for k in by), []).append(row)
        out = []
        for key in sorted(groups, key=lambda k: tuple((v is None, v) for v in k)):
            rows = groups[key]
            bounded = [r["rms_error_last_5s"] for r in rows if not r["diverged"]]
            out.append({
                **dict(zip(by, key)),
                "runs": len(rows),
                "survival": len(bounded) / len(rows),
                "median_rms_error_last_5s": float(np.median(bounded)) if bounded else None,
                "p90_rms_error_last_5s": float(np.percentile(bounded, 90)) if bounded else None,
            })
        return out


def _executor(executor: Any, workers: Optional[int]) -> tuple[Any, bool]:
    """A ``concurrent.futures``-style executor, and whether it was made here (and must be shut down)."""
    if executor is None:
        return concurrent.futures.ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1), True
    get_executor = getattr(executor, "get_executor", None)
    if callable(get_executor):  # a dask.distributed.Client
        return get_executor(), False
    if not hasattr(executor, "submit"):
        raise TypeError(f"`executor` must be a concurrent.futures.Executor or a dask Client, not {type(executor).__name__}")
    return executor, False


def campaign(
    cases: Sequence[Case],
    executor: Any = None,
    *,
    workers: Optional[int] = None,
    progress: bool = True,
) -> CampaignTable:
    """Run every case and collect the table.

    Parameters
    ----------
    cases : sequence of Case
        The runs (see :func:`grid` and :func:`sample`).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where the runs go; default a thread pool of ``workers`` threads (the native loop releases the GIL).
    workers : int, optional
        Threads of the default pool; default the number of CPUs.
    progress : bool
        Show a progress bar (needs tqdm; silently none without it).

    Returns
    -------
    CampaignTable
        One row per case, in the order of ``cases``, whatever order the runs finished in.

    Examples
    --------
    >>> table = campaign(grid("pendulum", seed=[0, 1], duration=1.0), progress=False)
    >>> len(table), table.rows[1]["seed"]
    (2, 1)
    """
    cases = list(cases)
    for case in cases:
        if not isinstance(case, Case):
            raise TypeError(f"`cases` must hold Case values, not {type(case).__name__}")
    # The saturation scale is measured once here, not once per worker.
    for plant in {c.plant for c in cases if c.saturation is not None}:
        unsaturated_peak(plant)
    pool, owned = _executor(executor, workers)
    start = time.perf_counter()
    rows: list[Optional[dict[str, Any]]] = [None] * len(cases)
    try:
        futures = {pool.submit(run_case, case): index for index, case in enumerate(cases)}
        bar = _bar(len(cases)) if progress else None
        for future in concurrent.futures.as_completed(futures):
            rows[futures[future]] = future.result()
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
    finally:
        if owned:
            pool.shutdown()
    return CampaignTable([row for row in rows if row is not None], time.perf_counter() - start)


def _bar(total: int) -> Any:
    try:
        tqdm = importlib.import_module("tqdm.auto").tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit="run", desc="campaign")


def _parse(name: str, text: str) -> Any:
    """A CSV field of a campaign table back to its value."""
    if text == "":
        return None
    if name in ("plant", "controller"):
        return text
    if text in ("True", "False"):
        return text == "True"
    number = float(text)
    return int(number) if name in ("seed", "fault_seed", "supervisor_interventions", "projections") else number


def read(path: Union[str, Path]) -> CampaignTable:
    """A table written by :meth:`CampaignTable.to_csv` (``campaign.csv``), e.g. to draw its figures again.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.

    Returns
    -------
    CampaignTable
        The rows as written (the campaign's wall time is not in the file: 0).
    """
    with open(path, newline="") as stream:
        rows = [{name: _parse(name, value) for name, value in row.items()} for row in csv.DictReader(stream)]
    return CampaignTable(rows)


def write(table: CampaignTable, out: Union[str, Path], extra: Optional[Mapping[str, Any]] = None) -> None:
    """Write ``campaign.csv`` (and ``campaign.parquet`` with pyarrow) and ``summary.json`` into ``out``.

    Parameters
    ----------
    table : CampaignTable
        The results.
    out : str or pathlib.Path
        The folder (created).
    extra : mapping, optional
        More entries for ``summary.json`` (e.g. the command's arguments).
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    table.to_csv(folder / "campaign.csv")
    if importlib.util.find_spec("pyarrow") is not None:
        table.to_parquet(folder / "campaign.parquet")
    document = {"runs": len(table), "wall_time_s": table.wall_time_s, "groups": table.summary(), **(extra or {})}
    (folder / "summary.json").write_text(json.dumps(document, indent=2) + "\n")



def run_command(args: Any, parser: Any) -> int:
    """``python -m neurofuzzy campaign``: draws the cases, runs them where asked, writes the files and figures.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments of the ``campaign`` command.
    parser : argparse.ArgumentParser
        The parser, for argument errors.

    Returns
    -------
    int
        The exit status.
    """
    try:
        saturation = [None if level.lower() == "none" else float(level) for level in args.saturation]
        cases = sample(
            args.plant,
            args.runs,
            seed=args.seed,
            noise=args.noise,
            saturation=saturation,
            payload=args.payload,
            payload_time=args.payload_time,
            dropout=args.dropout,
            controller=args.controller,
            saturation_aware=[level == "yes" for level in args.saturation_aware],
            hold_missing=[level == "yes" for level in args.hold_missing],
            duration=args.duration,
        )
    except ValueError as error:
        parser.error(str(error))
    executor: Any = None
    owned: list[Any] = []
    if args.scheduler:
        executor = importlib.import_module("distributed").Client(args.scheduler)
        owned.append(executor)
    elif args.processes:
        executor = concurrent.futures.ProcessPoolExecutor(max_workers=args.workers)
        owned.append(executor)
    try:
        table = campaign(cases, executor, workers=args.workers, progress=not args.no_progress)
    finally:
        for resource in owned:
            (resource.close if hasattr(resource, "close") else resource.shutdown)()
    where = args.scheduler or ("processes" if args.processes else "threads")
    write(table, args.out, {"plant": args.plant, "executor": where, "workers": args.workers, "seed": args.seed})
    try:
        figures(table, args.out)
    except ImportError as error:
        print(f"note: no figures ({error})")
    print(f"{len(table)} runs in {table.wall_time_s:.1f} s on {where}; wrote {args.out}/campaign.csv and summary.json")
    for group in table.summary(by=("controller",)):
        print(f"  {group['controller']:>8}: survival {group['survival']:.3f}, median RMS error (last 5 s) "
              f"{group['median_rms_error_last_5s']}")
    return 0


def figures(table: CampaignTable, out: Union[str, Path]) -> list[Path]:
    """Writes the campaign's figures into ``out``: error distributions, survival, the controllers compared.

    Parameters
    ----------
    table : CampaignTable
        The results.
    out : str or pathlib.Path
        The folder.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    import matplotlib.pyplot as plt

    from neurofuzzy.plot_campaign import controllers_compared, error_distribution, survival

    folder = Path(out)
    written = []
    for name, draw in (("errors", error_distribution), ("survival", survival), ("controllers", controllers_compared)):
        figure = draw(table)[0]
        path = folder / f"campaign_{name}.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)
    return written
