"""Resumable renders: tiles saved atomically under a fingerprint, Ctrl-C and kill -9 mid-render,
and a rerun that completes to the image an uninterrupted render gives, bit for bit."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import scanray
from scanray import stats
from scanray.cli import main
from scanray.errors import SceneError
from scanray.job import prepare
from scanray.tiles.checkpoint import Checkpoint, job_fingerprint
from scanray.tiles.tiled import render_job

SMALL = {"width": 48, "height": 32, "tile_size": 8}
# slow enough (about a second on one thread) to be interrupted between batches of 4 tiles
SLOW = ["--width", "96", "--height", "72", "--spp", "512", "--tile-size", "8", "--threads", "1"]


@pytest.fixture(scope="module")
def job():
    return prepare(None, aov="depth,id", **SMALL)


@pytest.fixture(scope="module")
def reference(job):
    img, aov = job.new_buffers()
    cnt = job.run_tiles(job.tiles, img, aov)
    return img, aov, cnt


def test_save_and_load_partial(tmp_path, job, reference):
    img, aov, cnt = reference
    ck = Checkpoint.for_job(tmp_path / "ck", job)
    ck.save(np.array([0, 3, 5]), img, aov, cnt[[0, 3, 5]])
    ck.save(np.array([7]), img, aov, cnt[[7]])
    again = Checkpoint.for_job(tmp_path / "ck", job)
    i2, a2 = job.new_buffers()
    c2 = stats.new(len(job.tiles))
    assert again.load_into(i2, a2, c2) == 4
    assert list(np.flatnonzero(again.done)) == [0, 3, 5, 7]
    assert 0 not in again.missing() and 1 in again.missing()
    for t in (0, 3, 5, 7):
        x0, y0, x1, y1 = job.tiles[t]
        assert np.array_equal(i2[y0:y1, x0:x1], img[y0:y1, x0:x1])
        assert np.array_equal(a2[y0:y1, x0:x1], aov[y0:y1, x0:x1])
        assert np.array_equal(c2[t], cnt[t])
    x0, y0, x1, y1 = job.tiles[1]
    assert not i2[y0:y1, x0:x1].any()  # never saved, never pasted


def test_resume_gives_the_same_image(tmp_path, job, reference):
    img, aov, cnt = reference
    folder = tmp_path / "ck"
    first = render_job(job, checkpoint=folder)
    assert np.array_equal(first.image, img)
    files = sorted(folder.glob("tiles-*.npz"))
    assert len(files) >= 2
    files[0].unlink()  # as if the render had stopped before this batch
    second = render_job(job, checkpoint=folder)
    assert 0 < second.stats["tiles_resumed"] < len(job.tiles)
    assert np.array_equal(second.image, img)
    assert np.array_equal(second.aovs["depth"], first.aovs["depth"], equal_nan=True)
    assert second.stats["rays_total"] == int(cnt[:, :4].sum())


def test_changed_option_or_scene_refused(tmp_path, job):
    Checkpoint.for_job(tmp_path / "ck", job)
    other = prepare(None, aov="depth,id", spp=2, **SMALL)
    with pytest.raises(SceneError, match=r"ck: checkpoint belongs to another render \(spp"):
        Checkpoint.for_job(tmp_path / "ck", other)
    sc = scanray.load_scene(None)
    sc.lights[0].color = (0.5, 0.5, 0.5)
    moved = prepare(sc, aov="depth,id", **SMALL)
    with pytest.raises(SceneError, match="the scene changed"):
        Checkpoint.for_job(tmp_path / "ck", moved)


def test_foreign_folder_and_broken_files(tmp_path, job, reference):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    with pytest.raises(SceneError, match="not a scanray checkpoint"):
        Checkpoint.for_job(tmp_path / "mine", job)
    img, aov, cnt = reference
    ck = Checkpoint.for_job(tmp_path / "ck", job)
    ck.save(np.array([2]), img, aov, cnt[[2]])
    (tmp_path / "ck" / "tiles-000009-deadbeef.npz").write_bytes(b"truncated")
    (tmp_path / "ck" / ".tiles-000010-x.npz.abc.tmp").write_bytes(b"half written")
    again = Checkpoint.for_job(tmp_path / "ck", job)
    assert not list((tmp_path / "ck").glob(".*.tmp"))
    i2, a2 = job.new_buffers()
    assert again.load_into(i2, a2, stats.new(len(job.tiles))) == 1
    assert not (tmp_path / "ck" / "tiles-000009-deadbeef.npz").exists()
    manifest = json.loads((tmp_path / "ck" / "manifest.json").read_text())
    assert manifest["fingerprint"] == json.loads(json.dumps(job_fingerprint(job)))


def _cli(*args):
    return [sys.executable, "-m", "scanray", "render", *args]


def _terminal_sigint() -> None:
    """In the child before exec: SIGINT as a terminal's Ctrl-C finds it (default action, not
    blocked), whatever the test runner's process inherited or set; Python installs its
    KeyboardInterrupt handler only over the default action."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _interrupt(tmp_path, sig):
    """Start a slow checkpointed render, stop it with ``sig`` once tiles are on disk."""
    ck = tmp_path / "ck"
    out = tmp_path / "out.npy"
    p = subprocess.Popen(_cli(*SLOW, "--checkpoint", str(ck), "-o", str(out)),
                         stderr=subprocess.PIPE, text=True, preexec_fn=_terminal_sigint)
    try:
        deadline = time.monotonic() + 120
        while len(list(ck.glob("tiles-*.npz"))) < 2:
            assert p.poll() is None, "render ended before it could be interrupted"
            assert time.monotonic() < deadline, "no tiles appeared"
            time.sleep(0.01)
        p.send_signal(sig)
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    saved = len(list(ck.glob("tiles-*.npz")))
    assert not out.exists(), (f"the render finished after {sig!r}: rc {p.returncode}, this "
                              f"process's SIGINT {signal.getsignal(signal.SIGINT)!r}, blocked "
                              f"{signal.pthread_sigmask(signal.SIG_BLOCK, [])}, {err[-400:]}")
    return p.returncode, err, ck, out, saved


@pytest.fixture(scope="module")
def slow_reference():
    """The slow render uninterrupted, in this process (warms the kernel cache too)."""
    return scanray.render(None, width=96, height=72, spp=512, tile_size=8).image


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill-9"])
def test_interrupted_render_resumes_identically(tmp_path, sig, slow_reference):
    rc, err, ck, out, saved = _interrupt(tmp_path, sig)
    if sig == signal.SIGINT:
        assert rc == 130
        assert f"are saved in {ck}; run the same command again to resume" in err
    else:
        assert rc == -signal.SIGKILL
    assert saved >= 2
    r = subprocess.run(_cli(*SLOW, "--checkpoint", str(ck), "-o", str(out)),
                       stderr=subprocess.PIPE, text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    assert "resumed" in r.stderr
    assert np.array_equal(np.load(out), slow_reference)


def test_cli_refuses_a_changed_render(tmp_path, capsys):
    ck = str(tmp_path / "ck")
    base = ["render", "--width", "48", "--height", "32", "--quiet", "--checkpoint", ck]
    assert main([*base, "-o", str(tmp_path / "a.png")]) == 0
    assert main([*base, "--max-depth", "2", "-o", str(tmp_path / "b.png")]) == 2
    err = capsys.readouterr().err
    assert "checkpoint belongs to another render (max_depth None -> 2)" in err
    assert main([*base, "--renderer", "raster", "-o", str(tmp_path / "c.png")]) == 2
    assert "--checkpoint: works with the ray tracer only" in capsys.readouterr().err
