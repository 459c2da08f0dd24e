"""Sweeps on dask.distributed: the same rows as the serial path, run for run, and a task whose
worker is killed is run again, not lost."""

from __future__ import annotations

import os

import pytest

from engine.replication import experiment
from engine.replication.harness import DaskExecutor, SerialExecutor, run_experiment


@pytest.fixture(scope="module")
def cluster():
    with DaskExecutor(workers=2) as ex:
        yield ex


def test_dask_gives_the_serial_rows_run_for_run(cluster):
    module = experiment("e2")
    serial = run_experiment(module, [1], quick=True, executor=SerialExecutor())
    spread = run_experiment(module, [1], quick=True, executor=cluster)
    assert spread.rows == serial.rows  # in task order, whichever worker finished first
    assert spread.summary.data == serial.summary.data


def die_once(task: dict) -> dict:
    """Kills its worker process the first time (a marker file says it ran), then answers."""
    marker = task["marker"]
    if not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)  # the worker dies as if killed: no exception, no result
    return {"seed": task["seed"], "pid": os.getpid()}


def test_a_killed_workers_task_is_retried_not_lost(cluster, tmp_path):
    tasks = [{"seed": s, "marker": str(tmp_path / f"ran-{s}")} for s in (1, 2)]
    rows = cluster.map(die_once, tasks)
    assert [r["seed"] for r in rows] == [1, 2]
    assert all((tmp_path / f"ran-{s}").exists() for s in (1, 2))
