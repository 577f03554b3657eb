"""Campaigns: deterministic tables on threads, processes and a Dask cluster; cases, samples and the files."""

from __future__ import annotations

import concurrent.futures
import csv
import importlib
import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from neurofuzzy.campaign import (
    CONTROLLERS,
    Case,
    CampaignTable,
    campaign,
    grid,
    operating_range,
    run_case,
    sample,
    unsaturated_peak,
    write,
)

SHORT = 2.0


def small_cases() -> list[Case]:
    return grid("pendulum", seed=[0, 1], noise=[0.0, 0.05], controller=["adaptive", "frozen"], duration=SHORT)


@pytest.fixture(scope="module")
def serial() -> CampaignTable:
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        return campaign(small_cases(), pool, progress=False)


def test_a_grid_is_the_product_of_the_levels_in_a_fixed_order() -> None:
    cases = grid("robot", seed=range(3), saturation=[None, 0.6], controller=CONTROLLERS)
    assert len(cases) == 3 * 2 * 3
    assert [c.fault_seed for c in cases] == list(range(18))
    assert (cases[0].seed, cases[0].saturation, cases[0].controller) == (0, None, "adaptive")
    assert (cases[-1].seed, cases[-1].saturation, cases[-1].controller) == (2, 0.6, "exact")


def test_samples_are_reproducible_and_draw_from_the_levels() -> None:
    a = sample("robot", 50, seed=3, noise=[0.0, 0.01], payload=("uniform", 1.0, 3.0))
    assert a == sample("robot", 50, seed=3, noise=[0.0, 0.01], payload=("uniform", 1.0, 3.0))
    assert {c.noise for c in a} == {0.0, 0.01}
    assert all(1.0 <= c.payload <= 3.0 for c in a)
    assert a != sample("robot", 50, seed=4, noise=[0.0, 0.01], payload=("uniform", 1.0, 3.0))


@pytest.mark.parametrize(
    ("field", "value"), [("noise", -0.1), ("payload", 0.0), ("saturation", float("nan")), ("plant", "crane")]
)
def test_bad_cases_are_refused_by_name(field: str, value: object) -> None:
    kwargs = {"plant": "robot", field: value}
    with pytest.raises(ValueError, match=f"`{field}`"):
        Case(**kwargs)  # type: ignore[arg-type]


def test_threads_and_processes_give_the_serial_table(serial: CampaignTable) -> None:
    threads = campaign(small_cases(), workers=2, progress=False)
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        processes = campaign(small_cases(), pool, progress=False)
    assert threads.equal_rows(serial)
    assert processes.equal_rows(serial)


def test_a_dask_cluster_gives_the_serial_table(serial: CampaignTable) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            on_cluster = campaign(small_cases(), client, progress=False)
    assert on_cluster.equal_rows(serial)


def test_rows_carry_the_case_and_finite_statistics(serial: CampaignTable) -> None:
    for row, case in zip(serial.rows, small_cases()):
        assert row["seed"] == case.seed and row["noise"] == case.noise and row["controller"] == case.controller
        if not row["diverged"]:
            assert math.isfinite(row["rms_error_last_5s"]) and row["max_error"] >= row["rms_error"] > 0
    # Noise changes the run; the same case twice does not.
    noisy = [r for r in serial.rows if r["noise"] > 0 and r["controller"] == "adaptive"]
    clean = [r for r in serial.rows if r["noise"] == 0 and r["controller"] == "adaptive"]
    assert noisy[0]["rms_error"] != clean[0]["rms_error"]
    assert run_case(small_cases()[0])["rms_error"] == serial.rows[0]["rms_error"]


def test_the_files_hold_the_table(serial: CampaignTable, tmp_path: Path) -> None:
    write(serial, tmp_path)
    lines = (tmp_path / "campaign.csv").read_text().splitlines()
    assert len(lines) == 1 + len(serial)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["runs"] == len(serial)
    assert sum(group["runs"] for group in summary["groups"]) == len(serial)


def test_the_operating_range_is_the_reference_peak_to_peak() -> None:
    # The pendulum's y_d = pi/15 sin t + pi/30 cos t has amplitude sqrt(5) pi / 30 in y and in y'.
    expected = 2 * math.sqrt(5) * math.pi / 30
    np.testing.assert_allclose(operating_range("pendulum"), [expected, expected], rtol=1e-4)


def test_the_command_writes_the_table_summary_and_figures(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from neurofuzzy.__main__ import main

    status = main(["campaign", "pendulum", "--runs", "4", "--noise", "0", "0.05", "--duration", "2",
                   "--controller", "adaptive", "frozen", "--no-progress", "--out", str(tmp_path)])
    assert status == 0
    rows = (tmp_path / "campaign.csv").read_text().splitlines()
    assert len(rows) == 5 and rows[0].startswith("plant,controller,seed,noise")
    assert json.loads((tmp_path / "summary.json").read_text())["runs"] == 4
    assert all((tmp_path / f"campaign_{name}.png").is_file() for name in ("errors", "survival", "controllers"))


def test_the_saturation_aware_controller_stops_winding_up() -> None:
    # The robot with its torques at 60 % of the unlimited peak: told the limits, the update of a saturated channel
    # pauses, so fewer parameter components are driven against the box.
    unaware = run_case(Case("robot", saturation=0.6))
    aware = run_case(Case("robot", saturation=0.6, saturation_aware=True))
    assert unaware["time_saturated"] > 5.0 and unaware["projections"] > 1000
    assert aware["projections"] < unaware["projections"] / 10


def test_the_exact_model_baseline_is_told_the_limits_and_the_dropouts() -> None:
    # The baseline runs in the loop driven from Python, which passes it the step options as it does the adaptive
    # controller: told the limits it commands no more than them, told of a dropout it holds its control.
    bound = [0.6 * peak for peak in unsaturated_peak("robot")]
    aware = run_case(Case("robot", controller="exact", saturation=0.6, saturation_aware=True, duration=5.0))
    unaware = run_case(Case("robot", controller="exact", saturation=0.6, duration=5.0))
    assert not aware["diverged"] and aware["peak_u_1"] <= bound[0] and aware["peak_u_2"] <= bound[1]
    assert not unaware["diverged"] and unaware["peak_u"] > max(bound)
    held = run_case(Case("robot", controller="exact", dropout=0.5, hold_missing=True, duration=5.0))
    stale = run_case(Case("robot", controller="exact", dropout=0.5, duration=5.0))
    assert not held["diverged"] and not stale["diverged"] and held["peak_u"] < stale["peak_u"]


def test_a_written_table_reads_back_row_for_row(serial: CampaignTable, tmp_path: Path) -> None:
    from neurofuzzy.campaign import read

    serial.to_csv(tmp_path / "campaign.csv")
    assert read(tmp_path / "campaign.csv").equal_rows(serial)


# Seconds a separately started scheduler and its worker may take to come up, and a command to finish.
STARTUP_S = 60.0
COMMAND_S = 180.0


def require_distributed() -> Any:
    """The ``distributed`` module; without it the test is skipped, except under CI where it fails."""
    try:
        return importlib.import_module("distributed")
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("distributed is required in CI (the campaign extra)")
        pytest.skip("distributed is not installed (pip install neurofuzzy[campaign])")


class SeparateScheduler:
    """A Dask scheduler and one single-threaded worker, each a process of its own started from the command line
    (as on a cluster), the worker finding the scheduler through its scheduler file."""

    def __init__(self, directory: Path) -> None:
        self.distributed = require_distributed()
        self.file = directory / "scheduler.json"
        self.logs = directory / "dask-logs"
        self.logs.mkdir(parents=True)
        self.directory = directory
        self.processes: list[subprocess.Popen[bytes]] = []

    def launch(self) -> None:
        """Starts both without waiting: the worker waits for the scheduler file."""
        # The scheduler chooses a free port (--port 0) and writes its address into the file once it listens.
        self.start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                   str(self.file))
        self.start("worker", "--scheduler-file", str(self.file), "--nthreads", "1", "--no-nanny", "--no-dashboard",
                   "--death-timeout", str(int(STARTUP_S)), "--local-directory", str(self.directory / "worker"))

    def start(self, name: str, *args: str) -> None:
        with open(self.logs / f"{name}.log", "wb") as log:
            self.processes.append(subprocess.Popen([sys.executable, "-m", f"distributed.cli.dask_{name}", *args],
                                                   stdout=log, stderr=subprocess.STDOUT, cwd=self.directory))

    def fail(self, why: str) -> None:
        tails = "\n".join(f"--- {log.name}\n{log.read_text(errors='replace')[-2000:]}"
                          for log in sorted(self.logs.glob("*.log")))
        pytest.fail(f"{why}\n{tails}")

    def address(self) -> str:
        """The scheduler's address, once its worker has connected."""
        deadline = time.monotonic() + STARTUP_S
        address = None
        while address is None:
            for process in self.processes:
                if process.poll() is not None:
                    self.fail(f"{process.args[2]} exited with status {process.returncode}")
            try:
                address = str(json.loads(self.file.read_text())["address"])
            except (OSError, ValueError, KeyError):
                if time.monotonic() > deadline:
                    self.fail(f"no scheduler file after {STARTUP_S} s")
                time.sleep(0.1)
        try:
            with self.distributed.Client(address, timeout=STARTUP_S) as client:
                client.wait_for_workers(1, timeout=max(1.0, deadline - time.monotonic()))
        except OSError as error:  # TimeoutError included
            self.fail(f"no worker connected to {address} within {STARTUP_S} s: {error!r}")
        return address

    def stop(self) -> None:
        for process in reversed(self.processes):
            process.terminate()
        for process in self.processes:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


@pytest.fixture
def separate_scheduler(tmp_path: Path) -> Iterator[SeparateScheduler]:
    """A scheduler and its worker starting up; stopped after the test, whatever its outcome."""
    cluster = SeparateScheduler(tmp_path / "dask")
    try:
        cluster.launch()
        yield cluster
    finally:
        cluster.stop()


def run_campaign_command(out: Path, *where: str) -> list[dict[str, str]]:
    """``python -m neurofuzzy campaign pendulum`` as a process of its own; the rows of its campaign.csv."""
    command = [sys.executable, "-m", "neurofuzzy", "campaign", "pendulum", "--runs", "6", "--duration", "2", *where,
               "--no-progress", "--out", str(out)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=COMMAND_S, check=False, cwd=out.parent,
                          env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, f"{' '.join(command)}\n{done.stdout}\n{done.stderr}"
    with open(out / "campaign.csv", newline="") as table:
        return list(csv.DictReader(table))


def test_the_command_on_a_separately_started_scheduler_gives_the_local_table(
    separate_scheduler: SeparateScheduler, tmp_path: Path
) -> None:
    # The local run first, while the scheduler and its worker start.
    local = run_campaign_command(tmp_path / "local", "--workers", "1")
    address = separate_scheduler.address()
    on_scheduler = run_campaign_command(tmp_path / "scheduler", "--scheduler", address)
    assert json.loads((tmp_path / "scheduler" / "summary.json").read_text())["executor"] == address
    assert len(on_scheduler) == len(local) == 6
    assert list(on_scheduler[0]) == list(local[0])

    def without_wall_times(rows: list[dict[str, str]]) -> list[dict[str, str]]:
        return [{k: v for k, v in row.items() if not k.startswith("wall_time")} for row in rows]

    assert without_wall_times(on_scheduler) == without_wall_times(local)
    # Every run differs from the others, so equal tables are not equal by chance.
    assert len({tuple(row.values()) for row in without_wall_times(local)}) == 6
