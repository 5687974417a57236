"""The cluster path: the same runs on a local Dask cluster give the same evaluation."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from disasm.cli import app

from .test_evaluate import without_times

distributed = pytest.importorskip(
    "distributed", reason="Dask distributed is not installed (pip install 'disasm[cluster]')"
)
runner = CliRunner()
ARGS = ("evaluate", "c2", "--mode", "vanish", "--geometry", "--analyzer", "qs,lp", "--json")


@pytest.mark.slow
def test_a_local_dask_cluster_gives_the_local_result(tmp_path):
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        remote = runner.invoke(
            app, [*ARGS, "--cluster", cluster.scheduler_address, "--out", str(tmp_path / "c")]
        )
    assert remote.exit_code == 0, remote.output
    assert f"cluster {cluster.scheduler_address}" in remote.stderr
    local = runner.invoke(app, [*ARGS, "--workers", "2", "--out", str(tmp_path / "l")])
    assert local.exit_code == 0, local.output
    assert without_times(json.loads(remote.stdout)) == without_times(json.loads(local.stdout))
    assert len(list((tmp_path / "c").glob("trials/c2/*/run.mcap"))) == 15


def test_an_unreachable_scheduler_is_one_line_and_exit_3(tmp_path):
    result = runner.invoke(
        app, [*ARGS, "--cluster", "tcp://127.0.0.1:9", "--out", str(tmp_path / "x")]
    )
    assert result.exit_code == 3
    assert result.stderr.splitlines()[-1].startswith(
        "--cluster tcp://127.0.0.1:9: cannot reach the scheduler"
    )


def _square_once_dying(item: tuple[int, str]) -> int:
    """Squares; but the first worker to meet item 3 dies on it, as a lost machine would."""
    import os
    from pathlib import Path

    value, marker = item
    if value == 3 and not Path(marker).exists():
        Path(marker).write_text("died once")
        os._exit(1)
    return value * value


@pytest.mark.slow
def test_a_task_whose_worker_dies_is_simply_run_again(tmp_path):
    import cloudpickle

    from disasm.experiment.parallel import parallel_map

    from . import test_cluster

    cloudpickle.register_pickle_by_value(test_cluster)  # the workers cannot import tests/
    marker = str(tmp_path / "died")
    items = [(i, marker) for i in range(8)]
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        results = parallel_map(_square_once_dying, items, 1, cluster=cluster.scheduler_address)
    assert results == [i * i for i in range(8)]
    assert (tmp_path / "died").read_text() == "died once"  # a worker really was lost
