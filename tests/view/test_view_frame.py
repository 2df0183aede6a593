"""``GET /frame.png`` gives the pixels ``scanray render`` gives with the same options."""

from __future__ import annotations

import aiohttp
import numpy as np
import pytest
from viewclient import SIZE, connect, decode, run

from scanray.cli import main


async def _png(server, query: str) -> bytes:
    async with aiohttp.ClientSession() as s:
        async with s.get(f"http://127.0.0.1:{server.port}/frame.png?token={server.token}&"
                         f"{query}") as r:
            assert r.status == 200, await r.text()
            assert r.headers["Content-Type"] == "image/png"
            return await r.read()


async def _scene_camera(server) -> None:
    async with aiohttp.ClientSession() as s:
        c = await connect(s, server)
        await c.text("hello")
        await c.send({"type": "camera", "camera": None})
        await c.send({"type": "camera_toml"})  # answered after the camera message
        await c.text("camera_toml")


@pytest.mark.parametrize("query,argv", [
    ("renderer=raster", ["--renderer", "raster"]),
    ("spp=4&max_depth=2", ["--spp", "4", "--max-depth", "2"]),
    ("renderer=raster&shadows=false&width=40&height=30",
     ["--renderer", "raster", "--no-shadows", "--width", "40", "--height", "30"]),
])
def test_frame_png_equals_scanray_render(server, tmp_path, query, argv):
    run(_scene_camera(server))  # before any motion: the scene's camera
    out = tmp_path / "r.png"
    assert main(["render", "--width", str(SIZE["width"]), "--height", str(SIZE["height"]),
                 *argv, "-o", str(out), "--quiet"]) == 0
    got = decode(run(_png(server, query)))
    assert np.array_equal(got, decode(out.read_bytes()))
