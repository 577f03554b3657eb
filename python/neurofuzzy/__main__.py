"""``python -m neurofuzzy``: the reproduction of section 7, and a one-inference demo.

.. code-block:: text

    python -m neurofuzzy                                   one fuzzy inference (the demo)
    python -m neurofuzzy inference                         the same
    python -m neurofuzzy reproduce {pendulum,robot,all} --out DIR [--seed N ...] [--duration S]
    python -m neurofuzzy bench [--quick] [--out FILE.json]
    python -m neurofuzzy design SPEC.toml [--out DESIGN.toml]   the design assistant's report (and design file)

``reproduce`` runs the experiments of :mod:`neurofuzzy.paper` (adaptive and with adaptation frozen), writes the
figures as PNG files and the statistics of every run to ``DIR/summary.json``; the figures need the ``plot`` extra
(``pip install 'neurofuzzy[plot]'``). ``bench`` times the controller and fuzzy inference from Python against numpy
and other fuzzy-logic libraries; the benchmark is not part of the installed package, so it runs
``benches/python/pybench.py`` of the checkout it is started in (docs/benchmarks-python.md).

The demo's antecedents are those of docs/design.md section 5: five TYPE III (b = 2) labels per state, centres
{-pi/6, -pi/12, 0, pi/12, pi/6} and spread pi/12, on the angle x1 and the angular velocity x2 (25 rules). The
consequents are illustrative singletons, and the output is the centre-average defuzzification (10).
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Optional

import numpy as np

from neurofuzzy import GridRuleBase, Membership, Shape, __version__

NAMES = ("NB", "NS", "ZE", "PS", "PB")

#: The tail of the ``..._last_5s`` statistics in a run's summary, s.
TAIL_S = 5.0

#: The legend label of the runs with adaptation frozen.
FROZEN = "adaptation frozen"

#: The benchmark, relative to the root of a checkout.
BENCHMARK = Path("benches") / "python" / "pybench.py"


def pendulum_rule_base() -> GridRuleBase:
    """The pendulum's 5 x 5 grid over (x1, x2), docs/design.md section 5."""
    shape = Shape.type_iii(2.0)
    spread = math.pi / 12
    labels = [Membership.lr(k * spread, spread, spread, shape) for k in range(-2, 3)]
    return GridRuleBase([0, 1], [labels, labels])


def inference() -> None:
    """Print the firing strengths of the strongest rules and the defuzzified output at one state."""
    base = pendulum_rule_base()
    state = np.array([-math.pi / 60, 0.1])
    strengths = base.firing_strengths(state)
    # Illustrative consequents: a PD-like table, u = -(10 l1 + 2 l2) for labels l in {-2, ..., 2}.
    centres = np.array([-(10.0 * (l1 - 2) + 2.0 * (l2 - 2)) for l1, l2 in map(base.rule_labels, range(base.rules))])
    output = float(strengths @ centres / strengths.sum())

    print(f"neurofuzzy {__version__}: one fuzzy inference")
    print(f"rule base: {base!r}")
    print(f"state (x1, x2) = ({state[0]:+.4f}, {state[1]:+.4f})")
    print("strongest rules:")
    for rule in np.argsort(strengths)[::-1][:5]:
        l1, l2 = base.rule_labels(int(rule))
        print(f"  rule {rule:2d}: IF x1 is {NAMES[l1]} AND x2 is {NAMES[l2]}: A = {strengths[rule]:.4f}")
    print(f"sum of firing strengths = {strengths.sum():.4f}")
    print(f"centre-average output (10): u = {output:+.4f}")


def _save(figure: Any, path: Path, written: list[Path]) -> None:
    fig, _ = figure
    fig.savefig(path, dpi=110)
    written.append(path)


def reproduce(
    experiment: str,
    out: Path,
    seeds: Sequence[int],
    duration: float,
    progress: Optional[bool],
    figures: bool = True,
) -> dict[str, Any]:
    """Runs ``experiment`` for ``seeds``; figures of the first seed in ``out``.

    Parameters
    ----------
    experiment : str
        ``pendulum`` (Fig. 10), ``robot`` (Fig. 12) or ``all``.
    out : Path
        The output directory (created if missing).
    seeds : sequence of int
        The seeds of the initial centres, one run of each setup per seed.
    duration : float
        Simulated time of each run, s.
    progress : bool, optional
        Progress bars: as :func:`neurofuzzy.simulate`'s ``progress``.
    figures : bool
        Whether to draw the figures (the statistics are the same without them).

    Returns
    -------
    dict
        The summary written to ``out/summary.json``: one entry per run, keyed by the run's name.
    """
    from neurofuzzy import paper

    if figures:
        from neurofuzzy import plot
    out.mkdir(parents=True, exist_ok=True)
    summary: dict[str, Any] = {}
    written: list[Path] = []
    if duration <= TAIL_S:
        tail_label = "RMS (whole run)"
        print(
            f"note: a {duration:g} s run is not longer than the {TAIL_S:g} s tail, so the statistics of the last "
            f"5 s cover the whole run (tail_s = {duration:g} in summary.json)",
            flush=True,
        )
    else:
        tail_label = f"RMS last {TAIL_S:g} s"

    def record(name: str, plant: str, seed: int, deadzone: float, frozen: bool) -> Any:
        run = paper.run_pendulum if plant == "pendulum" else paper.run_robot
        result = run(deadzone=deadzone, seed=seed, frozen=frozen, t_end=duration, progress=progress)
        entry: dict[str, Any] = {"plant": plant, "seed": seed, "deadzone": deadzone, "frozen": frozen}
        entry["t_end"] = result.t_end
        entry.update(result.summary())
        entry["tail_s"] = min(TAIL_S, result.t_end)
        if frozen:
            # Adaptation never runs, so no deadzone holds it: |sigma| <= d_0 says nothing about this run.
            entry["deadzone_fraction"] = None
        summary[name] = entry
        tail = ", ".join(f"{v:.4f}" for v in entry["rms_error_last_5s"])
        held = "-" if frozen else f"{entry['deadzone_fraction']:.2f}"
        print(
            f"{name:26s} {tail_label} {tail} rad, max {max(entry['max_error']):.3f}, "
            f"peak u {max(entry['peak_u']):.1f}, in deadzone {held}, "
            f"supervisor {entry['supervisor_interventions']}, {entry['wall_time_s']:.2f} s",
            flush=True,
        )
        return result

    if experiment in ("pendulum", "all"):
        d0 = paper.PENDULUM_DEADZONE
        for index, seed in enumerate(seeds):
            adaptive = record(f"pendulum/adaptive/seed{seed}", "pendulum", seed, d0, False)
            frozen = record(f"pendulum/frozen/seed{seed}", "pendulum", seed, d0, True)
            if index == 0 and figures:
                runs = {f"adaptive, $d_0$ = {d0:g}": adaptive, FROZEN: frozen}
                _save(plot.figure_10(adaptive, frozen), out / "fig10_pendulum.png", written)
                norms = plot.parameter_norms(runs, title="Pendulum: parameter norms")
                _save(norms, out / "pendulum_norms.png", written)
                activity = plot.deadzone_activity(runs, frozen=[FROZEN], title="Pendulum: deadzone and supervisor")
                _save(activity, out / "pendulum_deadzone.png", written)

    if experiment in ("robot", "all"):
        small, large = paper.ROBOT_DEADZONES
        for index, seed in enumerate(seeds):
            runs = {
                f"$d_0$ = {d0:g}": record(f"robot/d0={d0:g}/seed{seed}", "robot", seed, d0, False) for d0 in (small, large)
            }
            runs[FROZEN] = record(f"robot/frozen/seed{seed}", "robot", seed, small, True)
            if index == 0 and figures:
                fig12 = {label: runs[label] for label in (f"$d_0$ = {small:g}", f"$d_0$ = {large:g}")}
                _save(plot.figure_12(fig12), out / "fig12_robot.png", written)
                joint2 = plot.figure_12(fig12, joint=1, title="Two-link robot, joint 2")
                _save(joint2, out / "robot_joint2.png", written)
                _save(plot.parameter_norms(runs, title="Robot: parameter norms"), out / "robot_norms.png", written)
                activity = plot.deadzone_activity(runs, frozen=[FROZEN], title="Robot: deadzone and supervisor")
                _save(activity, out / "robot_deadzone.png", written)

    path = out / "summary.json"
    path.write_text(json.dumps(summary, indent=2) + "\n")
    for file in [*written, path]:
        print(f"wrote {file}")
    return summary


def _installed(module: str) -> bool:
    """Whether ``module`` imports."""
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True


def bench_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds the benchmark's options to ``parser`` (here and in ``benches/python/pybench.py``).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser of the ``bench`` command.
    """
    parser.add_argument(
        "--quick",
        action="store_true",
        help="every measurement with a few short batches (seconds, not minutes): checks that each part runs and "
        "prints the table, but its times are too few to compare",
    )
    parser.add_argument("--out", type=Path, help="write the report as JSON to this file")


def find_benchmark(start: Optional[Path] = None) -> Optional[Path]:
    """The benchmark ``benches/python/pybench.py`` of the checkout holding ``start``, or None outside a checkout.

    Parameters
    ----------
    start : Path, optional
        Where to look, then in its parents; default the current directory.
    """
    here = (start or Path.cwd()).resolve()
    for root in (here, *here.parents):
        if (root / BENCHMARK).is_file() and (root / "pyproject.toml").is_file():
            return root / BENCHMARK
    return None


def bench(quick: bool, out: Optional[Path]) -> int:
    """Runs the checkout's benchmark; returns the exit status (2, with the reason, outside a checkout).

    Parameters
    ----------
    quick : bool
        A few short batches per measurement (see ``--quick``).
    out : Path, optional
        Where to write the report as JSON.
    """
    path = find_benchmark()
    if path is None:
        print(
            f"error: the benchmark is not part of the installed package; it is {BENCHMARK} in a checkout of the "
            "neurofuzzy repository. Run this command from the checkout (its root or any folder below it), "
            "with the [bench] extra for the other fuzzy-logic libraries.",
            file=sys.stderr,
        )
        return 2
    # pybench imports its numpy twin from its own folder.
    sys.path.insert(0, str(path.parent))
    spec = importlib.util.spec_from_file_location("pybench", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["pybench"] = module
    spec.loader.exec_module(module)
    module.run(quick=quick, out=out)
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command line; returns the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments; default ``sys.argv[1:]``.
    """
    description = "The reproduction of section 7 of Tsai, Liu, Tseng and Lin, the design assistant, a benchmark and a "
    description += "one-inference demo."
    parser = argparse.ArgumentParser(prog="python -m neurofuzzy", description=description)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", help="one of these (default: inference)")
    commands.add_parser(
        "inference",
        help="one fuzzy inference with the pendulum's rule base (the default)",
        description="Prints the strongest rules and the centre-average output (10) of the pendulum's 25-rule base "
        "at one state.",
    )
    rep = commands.add_parser(
        "reproduce",
        help="run the experiments of section 7; figures and summary.json",
        description="Runs the experiments of section 7, adaptive and with adaptation frozen, for each seed; writes "
        "the figures of the first seed and the statistics of every run (DIR/summary.json).",
    )
    rep.add_argument(
        "experiment",
        choices=("pendulum", "robot", "all"),
        help="pendulum: Fig. 10 (section 7.1); robot: Fig. 12 (section 7.2); all: both",
    )
    rep.add_argument("--out", type=Path, required=True, help="output directory")
    rep.add_argument("--seed", type=int, nargs="+", default=[0], help="seeds of the initial centres (default 0)")
    rep.add_argument("--duration", type=float, default=20.0, help="simulated time per run, s (default 20)")
    rep.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    bench_arguments(
        commands.add_parser(
            "bench",
            help="time the controller and fuzzy inference against numpy and others (from a checkout)",
            description="Runs benches/python/pybench.py of the checkout it is started in (docs/benchmarks-python.md).",
        )
    )
    design = commands.add_parser("design", help="design a controller for the plant described in a spec file")
    design.add_argument("spec", type=Path, help="the plant spec (TOML, the fields of neurofuzzy.PlantSpec)")
    design.add_argument("--out", type=Path, help="write the design with its initial parameters to this file")
    camp = commands.add_parser(
        "campaign",
        help="many closed-loop runs under noise, saturation, payload and dropout; table, summary and figures",
        description="Runs --runs cases of a plant, each a 20 s closed loop with levels drawn from the given ones "
        "(and the controllers compared), in the native loop on threads, local processes or a Dask cluster; "
        "writes DIR/campaign.csv, DIR/summary.json and the figures.",
    )
    camp.add_argument("plant", choices=("pendulum", "robot"), help="the plant of section 7.1 or 7.2")
    camp.add_argument("--runs", type=int, required=True, help="the number of runs")
    camp.add_argument("--noise", type=float, nargs="+", default=[0.0],
                      help="noise levels: std as a fraction of each state's operating range (default 0)")
    camp.add_argument("--saturation", type=str, nargs="+", default=["none"],
                      help="actuator limits as fractions of the unsaturated peak |u|, or 'none' (default none)")
    camp.add_argument("--payload", type=float, nargs="+", default=[1.0],
                      help="payload factors on the load mass (default 1)")
    camp.add_argument("--payload-time", type=float, default=0.0, help="when the payload changes, s (default 0)")
    camp.add_argument("--dropout", type=float, nargs="+", default=[0.0],
                      help="seconds of missing measurements in one interval (default 0)")
    camp.add_argument("--controller", nargs="+", default=["adaptive", "frozen", "exact"],
                      choices=("adaptive", "frozen", "exact"), help="the controllers compared (default all three)")
    camp.add_argument("--saturation-aware", nargs="+", choices=("no", "yes"), default=["no"],
                      help="whether the controller is told the actuator's limits (default no; 'no yes' compares)")
    camp.add_argument("--hold-missing", nargs="+", choices=("no", "yes"), default=["no"],
                      help="whether the controller holds its control through a dropout (default no)")
    camp.add_argument("--duration", type=float, default=20.0, help="simulated time per run, s (default 20)")
    camp.add_argument("--seed", type=int, default=0, help="seed of the draw of the cases (default 0)")
    camp.add_argument("--workers", type=int, help="worker threads, or local Dask workers with --processes")
    camp.add_argument("--processes", action="store_true", help="run on local worker processes instead of threads")
    camp.add_argument("--scheduler", help="address of a running Dask scheduler (e.g. tcp://127.0.0.1:8786)")
    camp.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    camp.add_argument("--out", type=Path, required=True, help="output directory")
    args = parser.parse_args(argv)
    if args.command == "campaign":
        from neurofuzzy.campaign import run_command as run_campaign

        return run_campaign(args, parser)
    if args.command == "design":
        from neurofuzzy.design_assistant import run_command as run_design

        return run_design(args.spec, args.out)
    if args.command == "reproduce":
        if args.duration <= 0:
            parser.error(f"--duration must be positive, got {args.duration}")
        if any(seed < 0 for seed in args.seed):
            parser.error("--seed must be >= 0")
        try:
            importlib.import_module("neurofuzzy.plot")
        except ImportError as error:
            print(f"error: the figures of reproduce: {error}", file=sys.stderr)
            return 2
        if not args.no_progress and not _installed("tqdm"):
            print("note: tqdm is not installed, so long runs show no progress bar (pip install 'neurofuzzy[plot]')")
        reproduce(args.experiment, args.out, args.seed, args.duration, False if args.no_progress else None)
    elif args.command == "bench":
        return bench(args.quick, args.out)
    else:
        inference()
    return 0


if __name__ == "__main__":
    sys.exit(main())
