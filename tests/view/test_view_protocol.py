"""The viewer's WebSocket protocol, end to end with a Python client: frames arrive and equal
``scanray render``, motion cancels refinement, a click returns a tree summing to the pixel,
bad messages are refused and the server goes on."""

from __future__ import annotations

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

import aiohttp
import numpy as np
import pytest
from viewclient import SIZE, connect, decode, final, run

import scanray
from scanray.image.tonemap import to_8bit


async def _hello(client):
    """The greeting; then the frame size and the scene's camera (other tests move it)."""
    hello = await client.text("hello")
    await client.send({"type": "resize", **SIZE})
    await client.send({"type": "camera", "camera": None})
    return hello


def test_refined_frame_equals_render(server):
    async def go():
        async with aiohttp.ClientSession() as s:
            c = await connect(s, server)
            hello = await _hello(c)
            await c.send({"type": "options", "spp": 4})
            msgs = await c.until(final)
            return hello, msgs

    hello, msgs = run(go())
    assert {"position", "look_at", "up", "fov", "width", "height"} <= set(hello["camera"])
    passes = [m[1]["pass"] for m in msgs if m[0] == "frame"]
    seq = msgs[-1][1]["seq"]
    mine = [m[1]["pass"] for m in msgs if m[0] == "frame" and m[1]["seq"] == seq]
    # a coarse pass, bands at 1 spp, then at 4, then the lossless final frame
    assert mine[0] == "coarse" and "1 spp" in mine and "4 spp" in mine, passes
    assert mine.index("1 spp") < mine.index("4 spp")
    img = decode(msgs[-1][2])
    ref = to_8bit(scanray.render(spp=4, **SIZE).image)
    assert np.array_equal(img, ref)


def test_refinement_passes_add_up_to_render_and_frame_png(server):
    """Passes at 1, 4 and 16 spp trace samples 0, 1-3 and 4-15 of the one 16-sample pattern
    (no sample twice) and the final frame is scanray.render's and /frame.png's, exactly."""
    async def go():
        async with aiohttp.ClientSession() as s:
            c = await connect(s, server)
            await _hello(c)
            await c.send({"type": "options", "spp": 16})
            msgs = await c.until(final)
            async with s.get(f"http://127.0.0.1:{server.port}/frame.png?token={server.token}"
                             f"&spp=16") as r:
                png = await r.read()
            return msgs, png

    msgs, png = run(go())
    seq = msgs[-1][1]["seq"]
    stats = {m[1]["pass"]: m[1] for m in msgs if m[0] == "text" and m[1]["type"] == "stats"}
    n = SIZE["width"] * SIZE["height"]
    assert stats["1 spp"]["rays_primary"] == n
    assert stats["4 spp"]["rays_primary"] == 3 * n
    assert stats["16 spp (final)"]["rays_primary"] == 12 * n
    tiles = [m for m in msgs if m[0] == "frame" and m[1]["seq"] == seq and m[1]["kind"] == "tile"]
    assert {m[1]["pass"] for m in tiles} == {"1 spp", "4 spp", "16 spp"}
    img = decode(msgs[-1][2])
    ref = to_8bit(scanray.render(spp=16, **SIZE).image)
    assert np.array_equal(img, ref) and np.array_equal(decode(png), ref)


def test_motion_cancels_refinement(server):
    async def go():
        async with aiohttp.ClientSession() as s:
            c = await connect(s, server)
            await _hello(c)
            await c.send({"type": "options", "spp": 64})  # passes at 1, 4, 16, 64 spp
            first = await c.until(lambda m: m[0] == "frame" and m[1]["pass"] == "4 spp")
            old = first[-1][1]["seq"]
            await c.send({"type": "move", "orbit": [0.2, 0.0], "id": 7})
            moved = await c.until(lambda m: m[0] == "frame" and m[1]["pass"] == "raster")
            # nothing of the old refinement may follow the moving frame
            later = []
            try:
                while True:
                    later.append(await c.recv(timeout=3.0))
            except TimeoutError:
                pass
            return old, moved, later

    old, moved, later = run(go())
    h = moved[-1][1]
    assert h["seq"] > old and h["ack"] == 7 and h["moving"] and h["format"] == "jpeg"
    old_passes = {m[1]["pass"] for m in moved + later if m[0] == "frame" and m[1]["seq"] == old}
    assert "final" not in old_passes and "64 spp" not in old_passes


def test_moving_frames_come_in_order_and_end_at_the_last_move(server):
    """Moving frames are pipelined (one renders while the last is encoded and sent): they
    still arrive in order, each showing a later move, and the last shows the last move."""
    async def go():
        async with aiohttp.ClientSession() as s:
            c = await connect(s, server)
            await _hello(c)
            await c.send({"type": "options", "renderer": "raster", "view": "color"})
            await c.until(final)
            for i in range(1, 21):
                await c.send({"type": "move", "orbit": [0.01, 0.0], "id": i})
            got = await c.until(lambda m: m[0] == "frame" and m[1]["ack"] == 20)
            await c.send({"type": "rest"})
            got += await c.until(final)
            await c.send({"type": "camera", "camera": None})
            return got

    msgs = run(go())
    moving = [m[1] for m in msgs if m[0] == "frame" and m[1]["moving"]]
    acks = [h["ack"] for h in moving]
    assert acks == sorted(set(acks)) and acks[-1] == 20, acks
    assert all(h["format"] == "jpeg" and h["pass"] == "raster" for h in moving)
    # the refinement's final frame comes after the last moving frame
    assert msgs[-1][1]["pass"] == "final" and not msgs[-1][1]["moving"]


def test_pick_tree_sums_to_the_pixel(server):
    x, y = 40, 30  # the glass sphere: reflected and transmitted branches

    async def go():
        async with aiohttp.ClientSession() as s:
            c = await connect(s, server)
            await _hello(c)
            await c.send({"type": "options", "spp": 1})
            await c.until(final)
            await c.send({"type": "pick", "x": x, "y": y})
            return await c.text("tree")

    t = run(go())
    pixel = scanray.render(spp=1, **SIZE).image[y, x]
    assert np.allclose(t["total"], pixel, rtol=1e-5, atol=1e-6)
    assert t["tree"]["kind"] == "primary" and t["rays"] >= 2
    kinds = {sg["kind"] for sg in t["segments"]}
    assert "primary" in kinds and len(t["segments"]) <= t["rays"]
    # the primary ray projects onto the pixel it went through
    p = next(sg for sg in t["segments"] if sg["kind"] == "primary")
    assert abs(p["a"][0] - (x + 0.5)) < 1 and abs(p["a"][1] - (y + 0.5)) < 1


@pytest.mark.parametrize("bad", [
    "not json", "[1, 2]", '{"type": "launch"}', '{"type": "move"}',
    '{"type": "move", "orbit": [1e308, "x"]}',
    '{"type": "resize", "width": 100000, "height": 100000}',
    '{"type": "resize", "width": 8000, "height": 8000}',
    '{"type": "options", "spp": 100000}', '{"type": "options", "renderer": "rm -rf"}',
    '{"type": "options", "file": "/etc/passwd"}', '{"type": "pick", "x": -1, "y": 0}',
    '{"type": "camera", "camera": {"position": [0, 1, 0], "look_at": [0, 1, 0]}}',
    '{"type": "rest", "pad": "' + "x" * 20000 + '"}',
])
def test_bad_message_gets_an_error_and_the_server_goes_on(server, bad):
    async def go():
        async with aiohttp.ClientSession() as s:
            c = await connect(s, server)
            other = await connect(s, server)
            await _hello(c)
            await other.text("hello")
            await c.send(bad)
            err = await c.text("error")
            await c.ws.send_bytes(b"\x00" * 10)
            err2 = await c.text("error")
            # the same connection and another client still work
            await c.send({"type": "camera_toml"})
            toml = await c.text("camera_toml")
            await other.send({"type": "camera_toml"})
            await other.text("camera_toml")
            return err, err2, toml

    err, err2, toml = run(go())
    assert err["message"].startswith("scanray") and "\n" not in err["message"]
    assert "binary" in err2["message"]
    assert toml["text"].startswith("[camera]")


def test_camera_toml_loads_back(server):
    async def go():
        async with aiohttp.ClientSession() as s:
            c = await connect(s, server)
            await _hello(c)
            await c.send({"type": "move", "orbit": [0.5, 0.1], "id": 1})
            await c.send({"type": "camera_toml"})
            t = await c.text("camera_toml")
            await c.send({"type": "camera", "camera": None})  # back to the scene's camera
            return t


    t = run(go())
    cam = tomllib.loads(t["text"])["camera"]
    from scanray.scene.load import camera_from_dict

    back = camera_from_dict(cam)
    assert back.width == SIZE["width"]
    assert not np.allclose(back.position, scanray.load_scene(None).camera.position)


@pytest.mark.parametrize("options,pass_", [
    ({"view": "normal"}, "normal"), ({"view": "depth"}, "depth"), ({"view": "id"}, "id"),
    ({"view": "albedo"}, "albedo"), ({"view": "tests"}, "tests"),
    ({"view": "tree_depth"}, "tree_depth"), ({"renderer": "split"}, "split"),
    ({"renderer": "diff"}, "diff"), ({"renderer": "raster"}, "final"),
    ({"renderer": "raster", "hidden_surface": "painter", "shadows": False}, "final"),
])
def test_views_and_renderers(server, options, pass_):
    async def go():
        async with aiohttp.ClientSession() as s:
            c = await connect(s, server)
            await _hello(c)
            await c.send({"type": "options", "view": "color", "renderer": "raytrace",
                          **options})
            return await c.until(lambda m: m[0] == "frame" and m[1]["pass"] == pass_)

    msgs = run(go())
    h, png = msgs[-1][1], msgs[-1][2]
    assert h["format"] == "png" and (h["W"], h["H"]) == (SIZE["width"], SIZE["height"])
    img = decode(png)
    assert img.shape == (SIZE["height"], SIZE["width"], 3) and img.std() > 0
    colour = to_8bit(scanray.render(spp=1, **SIZE).image)
    assert not np.array_equal(img, colour)
