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
