"""Tiles and frames on a dask.distributed LocalCluster (2 worker processes on 127.0.0.1): the
image equals the single-process render bit for bit, also when a worker is killed mid-render.

Workers load the kernels from Numba's on-disk cache; the local reference renders below run
first so that the cache is warm (a cold compile on each worker would cost tens of seconds).
"""

import os
import signal
import time

import numpy as np
import pytest

pytest.importorskip("distributed")

from scanray.animation.frames import render_animation
from scanray.animation.spec import parse
from scanray.cli import main
from scanray.errors import SceneError
from scanray.job import prepare
from scanray.scene.load import default_scene
from scanray.tiles.distributed import connect, distribute_tiles, parse_scheduler, tasks_for
from scanray.tiles.tiled import render_job

TIMEOUT_S = 300  # no test waits longer than this for a task (a cold worker compiles)
OPTS = {"width": 48, "height": 32, "tile_size": 8}


@pytest.fixture(scope="module")
def job():
    return prepare(None, aov="depth,id", **OPTS)


@pytest.fixture(scope="module")
def reference(job):
    """The single-process render (and a warm kernel cache for the workers)."""
    img, aov = job.new_buffers()
    cnt = job.run_tiles(job.tiles, img, aov)
    slow = prepare(None, width=64, height=48, spp=1024, tile_size=8)
    slow_img, slow_aov = slow.new_buffers()
    slow.run_tiles(slow.tiles, slow_img, slow_aov)
    return img, aov, cnt, slow, slow_img


@pytest.fixture(scope="module")
def cluster(reference):
    with connect("local:2") as cl:
        cl.client.wait_for_workers(2, timeout=TIMEOUT_S)
        yield cl


def test_parse_scheduler():
    assert parse_scheduler("local:3") == ("local", 3)
    assert parse_scheduler("tcp://10.0.0.5:8786") == ("address", "tcp://10.0.0.5:8786")
    for bad in ("local:0", "local:x", "10.0.0.5", "tcp://"):
        with pytest.raises(SceneError, match="--scheduler"):
            parse_scheduler(bad)
    assert tasks_for(1200, [1, 1], None) == 38
    assert tasks_for(10, [4], None) == 4
    assert tasks_for(10, [4], 3) == 3


def test_unreachable_scheduler_is_a_clear_error():
    t0 = time.monotonic()
    with pytest.raises(SceneError, match="cannot reach the Dask scheduler"):
        with connect("tcp://127.0.0.1:9", timeout=2):
            pass
    assert time.monotonic() - t0 < 30


def test_tiles_on_the_cluster_equal_the_local_render(cluster, job, reference):
    img, aov, cnt, _, _ = reference
    r = render_job(job, cluster=cluster, tiles_per_task=5, timeout=TIMEOUT_S)
    assert np.array_equal(r.image, img)
    assert np.array_equal(r.aovs["depth"], aov[:, :, 0], equal_nan=True)
    assert r.stats["rays_total"] == int(cnt[:, :4].sum())


def test_cli_tcp_scheduler_with_checkpoint(cluster, reference, tmp_path, capsys):
    img = reference[0]
    addr = cluster.client.scheduler.address
    ck = tmp_path / "ck"
    cmd = ["render", "--width", "48", "--height", "32", "--tile-size", "8", "--aov", "depth,id",
           "--scheduler", addr, "--checkpoint", str(ck), "--tiles-per-task", "4", "--quiet"]
    assert main([*cmd, "-o", str(tmp_path / "a.npy")]) == 0
    assert np.array_equal(np.load(tmp_path / "a.npy"), img)
    for p in sorted(ck.glob("tiles-*.npz"))[::2]:
        p.unlink()
    assert main([*cmd, "-o", str(tmp_path / "b.npy")]) == 0
    assert np.array_equal(np.load(tmp_path / "b.npy"), img)
    assert "error" not in capsys.readouterr().err


def test_frames_as_tasks_equal_local_frames(cluster, reference, tmp_path):
    sc = default_scene()
    sc.animation = {"frames": 3, "orbit": {"degrees": 45}}
    anim = parse(sc)
    got = {"local": {}, "cluster": {}}

    def saver(where):
        return lambda path, result: got[where].__setitem__(path.name, result.image)

    opts = dict(OPTS)
    render_animation(sc, opts, anim, [1, 2, 3], str(tmp_path / "f_##.png"), saver("local"))
    render_animation(sc, opts, anim, [1, 2, 3], str(tmp_path / "f_##.png"), saver("cluster"),
                     scheduler=cluster.client.scheduler.address, timeout=TIMEOUT_S)
    assert sorted(got["cluster"]) == ["f_01.png", "f_02.png", "f_03.png"]
    for name, im in got["local"].items():
        assert np.array_equal(got["cluster"][name], im)
    assert not np.array_equal(got["local"]["f_01.png"], got["local"]["f_03.png"])


def test_worker_killed_mid_render(cluster, reference):
    """SIGKILL a worker that is busy with a task after the first task came back: the
    scheduler reruns its tasks elsewhere and the image is still complete and identical."""
    _, _, _, slow, slow_img = reference
    client = cluster.client
    pids = client.run(os.getpid)
    killed = []

    def kill_a_busy_worker(idx, cnt):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            os.kill(pids[busy[0]], signal.SIGKILL)
            killed.append(pids[busy[0]])

    img, aov = slow.new_buffers()
    index = np.arange(len(slow.tiles))
    distribute_tiles(cluster, slow, index, img, aov, key="kill-test", on_done=kill_a_busy_worker,
                 tiles_per_task=4, timeout=TIMEOUT_S)
    assert killed, "no worker was busy to kill"
    assert np.array_equal(img, slow_img)
    deadline = time.monotonic() + 30
    while killed[0] in client.run(os.getpid).values():  # the nanny starts a new process
        assert time.monotonic() < deadline
        time.sleep(0.2)
