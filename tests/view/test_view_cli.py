"""``scanray view`` from the command line (the URL line, Ctrl-C -> 130), the watched scene
file (a bad edit shows the CLI's one-line error and keeps the last good scene), and
``scanray.view`` for notebooks."""

from __future__ import annotations

import asyncio
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import aiohttp
from viewclient import Client, decode, final, run

import scanray
from scanray.cli import main
from scanray.scene.load import load_scene
from scanray.view.server import ViewServer

SCENE = """
[camera]
position = [0.0, 1.0, -4.0]
look_at = [0.0, 0.5, 0.0]
width = 32
height = 24

[[lights]]
kind = "directional"
direction = [0.0, -1.0, 0.5]

[materials.m]
color = [COLOUR]

[[objects]]
kind = "sphere"
center = [0.0, 0.5, 0.0]
radius = 0.5
material = "m"
"""


def _terminal_sigint() -> None:
    """In the child before exec: SIGINT as a terminal's Ctrl-C finds it (default action, not
    blocked), whatever the test runner's process inherited or set; Python installs its
    KeyboardInterrupt handler only over the default action."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def test_cli_prints_the_url_and_stops_on_ctrl_c():
    # the child runs the scanray this process imported (an installed copy in CI), so it
    # finds the kernels this process compiled instead of compiling a second copy of them
    src = str(Path(scanray.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.Popen([sys.executable, "-m", "scanray", "view", "--no-browser", "--width",
                          "32", "--height", "24"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = p.stdout.readline()
        m = re.fullmatch(r"scanray view: (http://127\.0\.0\.1:(\d+)/\?token=(\S+))\n", line)
        assert m, line

        async def get():
            async with aiohttp.ClientSession() as s:
                async with s.get(f"http://127.0.0.1:{m[2]}/frame.png?token={m[3]}") as r:
                    return r.status, await r.read()

        status, body = run(get())
        assert status == 200 and decode(body).shape == (24, 32, 3)
        p.send_signal(signal.SIGINT)
        try:
            rc = p.wait(timeout=120)
        except subprocess.TimeoutExpired:
            p.kill()
            raise AssertionError(f"no exit after Ctrl-C: {p.communicate()[1][-2000:]}") from None
        err = p.stderr.read()
    finally:
        p.kill()
    assert rc == 130 and "Traceback" not in err


def test_cli_bad_scene_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENE.replace("[COLOUR]", "[1.0, 2.0]"))
    assert main(["view", str(bad), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.toml" in err and "color" in err


def test_watched_scene_reloads_and_keeps_the_last_good_one(tmp_path, capsys):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE.replace("COLOUR", "0.9, 0.2, 0.2"))
    srv = ViewServer(lambda: load_scene(path), {}, watch=path).start_in_thread()
    bad_text = SCENE.replace("[COLOUR]", "\"red\"")
    (tmp_path / "bad.toml").write_text(bad_text)
    assert main(["render", str(tmp_path / "bad.toml"), "-o", str(tmp_path / "x.png")]) == 2
    cli_error = capsys.readouterr().err.strip().replace("bad.toml", "scene.toml")

    async def go():
        async with aiohttp.ClientSession() as s:
            c = Client(await s.ws_connect(f"http://127.0.0.1:{srv.port}/ws?token={srv.token}"))
            await c.until(final)
            good = c  # the red sphere
            await asyncio.sleep(0.5)  # the watcher is running
            path.write_text(bad_text)
            err = await c.text("error", timeout=30)
            still = srv.renderer.scene.materials["m"].color
            path.write_text(SCENE.replace("COLOUR", "0.2, 0.2, 0.9"))
            await c.text("scene", timeout=30)
            frame = (await c.until(final))[-1]
            return good, err, still, frame

    try:
        _, err, still, frame = run(go())
    finally:
        srv.stop_thread()
    assert err["message"] == cli_error
    assert still == (0.9, 0.2, 0.2)  # the last good scene stayed
    img = decode(frame[2])
    assert img[12, 16, 2] > img[12, 16, 0]  # the blue sphere now


def test_notebook_view():
    import scanray

    h = scanray.view(None, display=False, width=32, height=24)
    try:
        assert "<iframe" in h._repr_html_() and h.url in h._repr_html_()

        async def get():
            async with aiohttp.ClientSession() as s:
                async with s.get(h.url) as r:
                    return r.status

        assert run(get()) == 200
    finally:
        h.stop()


def test_view_without_its_extra_names_the_extra(monkeypatch, capsys):
    # a plain `pip install scanray` has no aiohttp: one line naming the extra, exit 2
    import importlib.util

    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "aiohttp" else find_spec(name, *a))
    assert main(["view", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert "aiohttp" in err and "pip install 'scanray[view]'" in err
    assert "Traceback" not in err
