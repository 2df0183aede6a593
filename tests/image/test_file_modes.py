"""Every file scanray writes gets 0666 masked by the umask, as any other tool's would, and
is still written atomically (temp file + rename)."""

import json
import os
import stat

import numpy as np
import pytest

from scanray.image.exr import write_exr
from scanray.image.io import atomic_write_bytes, file_mode, write_image


@pytest.fixture(params=[0o022, 0o077, 0o002])
def umask(request):
    old = os.umask(request.param)
    yield request.param
    os.umask(old)


def _mode(p) -> int:
    return stat.S_IMODE(os.stat(p).st_mode)


def test_file_mode_reads_the_umask_without_changing_it(umask):
    assert file_mode() == 0o666 & ~umask
    assert os.umask(umask) == umask  # still the one the fixture set


@pytest.mark.parametrize("suffix", [".png", ".pfm", ".npy", ".exr"])
def test_images_get_the_umask_mode(tmp_path, umask, suffix):
    out = tmp_path / f"img{suffix}"
    write_image(out, np.full((6, 8, 3), 0.5, np.float32))
    assert _mode(out) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temp file left behind


def test_exr_layers_and_bytes_writers(tmp_path, umask):
    write_exr(tmp_path / "a.exr", {"rgb": np.zeros((4, 4, 3)), "depth": np.ones((4, 4))})
    atomic_write_bytes(tmp_path / "sub" / "stats.json", json.dumps({"a": 1}).encode())
    for p in (tmp_path / "a.exr", tmp_path / "sub" / "stats.json"):
        assert _mode(p) == 0o666 & ~umask


def test_an_existing_file_is_replaced_not_rewritten(tmp_path, umask):
    out = tmp_path / "x.json"
    out.write_text("old")
    inode = os.stat(out).st_ino
    atomic_write_bytes(out, b"new")
    assert out.read_bytes() == b"new" and os.stat(out).st_ino != inode
    assert _mode(out) == 0o666 & ~umask


def test_cli_outputs_and_checkpoints(tmp_path, umask):
    from scanray.cli import main

    out, stats, ck = tmp_path / "r.png", tmp_path / "s.json", tmp_path / "ck"
    rc = main(["render", "--width", "8", "--height", "6", "--quiet", "-o", str(out),
               "--stats", str(stats), "--aov", "depth", "--checkpoint", str(ck)])
    assert rc == 0
    files = [out, stats, tmp_path / "r.depth.pfm", *ck.iterdir()]
    assert len(files) > 3
    for p in files:
        assert _mode(p) == 0o666 & ~umask, p
