"""``granular-slip campaign --scheduler ADDRESS`` runs a campaign on a dask.distributed cluster and
records the same rows as local processes (the wall times aside)."""
import pytest
from _chute_configs import SMALL

from granular_slip import campaign
from granular_slip.campaign import PRESETS, Preset, read_rows, run_campaign
from granular_slip.cli import main

distributed = pytest.importorskip("dask.distributed", reason="needs the campaign extra: dask.distributed")

#: Two small chutes of 73 grains, 0.05 s of deposit and 0.02 s of flow.
TINY = Preset(
    description="two small chutes for the tests",
    base={**SMALL, "run": {**SMALL["run"], "duration": 0.02, "averaging_window": 0.01, "settle_duration": 0.05}},
    variations=({"base": {"friction": 0.7}}, {"base": {"friction": 0.9}}),
)
#: Columns that time the run on its machine rather than describe it.
WALL_TIME_COLUMNS = ("wall_seconds", "wall_seconds_per_simulated_second")


@pytest.fixture
def cluster():
    """A cluster of one worker thread in this process, torn down after the test."""
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as local_cluster:
        yield local_cluster


def test_a_campaign_on_a_cluster_records_the_rows_of_a_local_campaign(monkeypatch, tmp_path, cluster, capsys):
    monkeypatch.setitem(PRESETS, "tiny", TINY)
    local, remote = tmp_path / "local", tmp_path / "cluster"
    assert sorted(run_campaign("tiny", root=local, jobs=1, progress=False)) == sorted(campaign.preset_configs("tiny"))
    argv = ["campaign", "tiny", "--scheduler", cluster.scheduler_address, "--data", str(remote), "--no-progress"]
    assert main(argv) == 0
    assert capsys.readouterr().out.startswith("campaign tiny: 2 runs completed")

    def rows(root):
        return [{k: v for k, v in row.items() if k not in WALL_TIME_COLUMNS}
                for row in read_rows(root / "processed" / "tiny" / "runs.csv")]

    assert len(rows(remote)) == 2
    assert rows(remote) == rows(local)
    assert run_campaign("tiny", root=remote, scheduler=cluster.scheduler_address, progress=False) == []
