"""Sweeps from Python: the CLI's rows, locally and on a Dask cluster of two workers."""
import pytest

import logpsm
from conftest import SMALL_SWEEP, SMALL_TEXELS


def comparable(rows):
    """Rows without the timing columns (names ending in _s, docs/outputs.md)."""
    return [{k: v for k, v in row.items() if not k.endswith("_s")} for row in rows]


def cli_sweep(cli, out):
    cli("sweep", "--scene", "town", "--algo", SMALL_SWEEP["run.algorithms"], "--lights",
        SMALL_SWEEP["lights.count"], "--seed", SMALL_SWEEP["lights.seed"], "--image",
        SMALL_SWEEP["view.image"], "--texels", ",".join(map(str, SMALL_TEXELS)), "--no-images",
        "--out", out, "--quiet")
    return logpsm.read_runs(out)


def test_a_local_sweep_gives_the_cli_rows(cli, tmp_path):
    expected = cli_sweep(cli, tmp_path / "cli")
    rows = logpsm.sweep(SMALL_SWEEP, texels=SMALL_TEXELS, images=False, out=tmp_path / "py")
    assert len(rows) == 4 * 2 * 2
    assert comparable(rows) == comparable(expected)
    assert all(row["status"] == "ok" for row in rows)


def test_a_varied_key_multiplies_the_rows(tmp_path):
    rows = logpsm.sweep({**SMALL_SWEEP, "lights.count": 1}, texels=[4096],
                        vary={"exp.entries": [16, 256]}, images=False, dram=False,
                        hw_error=False, out=tmp_path / "vary")
    assert len(rows) == 2 * 2
    assert sorted({row["exp.entries"] for row in rows}) == ["16", "256"]


def test_a_bad_setting_raises_before_any_run(tmp_path):
    with pytest.raises(logpsm.InputError, match="--texels"):
        logpsm.sweep(SMALL_SWEEP, texels=[10], out=tmp_path / "bad")
    assert not (tmp_path / "bad").exists()


def test_a_dask_cluster_of_two_workers_gives_the_local_rows(tmp_path):
    distributed = pytest.importorskip("distributed")
    local = logpsm.sweep(SMALL_SWEEP, texels=SMALL_TEXELS, images=False, out=tmp_path / "local")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        with distributed.get_task_stream(client) as stream:
            rows = logpsm.sweep(SMALL_SWEEP, texels=SMALL_TEXELS, images=False,
                                out=tmp_path / "dask", client=client)
        # Four shards (twice the workers, as many as the sweep's four lights), one light's
        # group each, and both workers ran some of them.
        shards = [task for task in stream.data if "run_shard" in str(task["key"])]
        assert len(shards) == 4
        assert len({task["worker"] for task in shards}) == 2
    assert comparable(rows) == comparable(local)
