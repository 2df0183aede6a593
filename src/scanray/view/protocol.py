"""The viewer's messages, checked at the door.

Client -> server: JSON text, one object a message, at most MAX_MESSAGE_BYTES:

    {"type": "move", "orbit": [dx, dy] | "pan": [dx, dy] | "dolly": f, "id": n}
    {"type": "rest"}                      the camera stopped: refine
    {"type": "resize", "width": w, "height": h}
    {"type": "options", "renderer": ..., "accel": ..., "max_depth": ..., "spp": ...,
     "shadows": ..., "hidden_surface": ..., "view": ...}   (any subset)
    {"type": "camera", "camera": {...}}   set the camera (a [camera] table; null: the scene's)
    {"type": "pick", "x": i, "y": j}      the ray tree of a pixel of the current frame
    {"type": "camera_toml"}               the camera as a [camera] block

Server -> client: JSON text (``stats``, ``tree``, ``error``, ``camera_toml``, ``scene``,
``hello``) and binary frames: MAGIC, a little-endian uint32 header length, the JSON header
(kind frame | tile, x, y, w, h, W, H, format, pass, seq, ack), then the encoded image.
"""

from __future__ import annotations

import argparse
import json
import math
import struct
from collections.abc import Mapping
from typing import Any

from scanray.errors import SceneError
from scanray.options import ACCELS
from scanray.raster.options import HIDDEN_SURFACE
from scanray.scene.load import MAX_DEPTH
from scanray.view.display import VIEWS

MAGIC = b"SRF1"
#: largest message a client may send (a camera table is ~200 bytes)
MAX_MESSAGE_BYTES = 16 * 1024
#: largest frame the viewer renders or /frame.png returns (4K UHD)
MAX_FRAME_PIXELS = 3840 * 2160
MIN_SIDE = 8
#: most samples a pixel the viewer refines to
MAX_VIEW_SPP = 256
#: how far one move message may turn (radians) or scale: a hostile client cannot fling
MAX_STEP = 10.0
#: renderer choices of the page: the pipelines and the two comparison views
VIEW_RENDERERS = ("raster", "raytrace", "split", "diff")


class ProtocolError(ValueError):
    """A message the server refuses (the reply says why; the connection stays)."""


def _num(m: dict, k: str, lo: float = -MAX_STEP, hi: float = MAX_STEP) -> float:
    v = m.get(k)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
            or not lo <= v <= hi:
        raise ProtocolError(f"{k}: expected a number in {lo}..{hi}, got {v!r}")
    return float(v)


def _int(m: dict, k: str, lo: int, hi: int) -> int:
    v = m.get(k)
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise ProtocolError(f"{k}: expected an integer in {lo}..{hi}, got {v!r}")
    return v


def _pair(m: dict, k: str) -> tuple[float, float]:
    v = m.get(k)
    if not isinstance(v, list) or len(v) != 2:
        raise ProtocolError(f"{k}: expected [dx, dy], got {v!r}")
    return _num({"x": v[0]}, "x"), _num({"x": v[1]}, "x")


def _choice(m: dict, k: str, choices) -> str:
    v = m[k]
    if v not in choices:
        raise ProtocolError(f"{k}: expected one of {', '.join(map(str, choices))}, got {v!r}")
    return v


def check_size(w: int, h: int, where: str = "size") -> None:
    if w * h > MAX_FRAME_PIXELS:
        raise ProtocolError(f"{where}: {w}x{h} exceeds the limit of {MAX_FRAME_PIXELS} pixels")


def parse(data: str | bytes) -> dict[str, Any]:
    """The checked message in ``data``; raises ProtocolError saying what is wrong."""
    if len(data) > MAX_MESSAGE_BYTES:
        raise ProtocolError(f"message of {len(data)} bytes exceeds {MAX_MESSAGE_BYTES}")
    try:
        m = json.loads(data)
    except (ValueError, UnicodeDecodeError) as e:
        raise ProtocolError(f"not JSON: {e}") from None
    if not isinstance(m, dict) or not isinstance(m.get("type"), str):
        raise ProtocolError("expected an object with a \"type\"")
    t = m["type"]
    out: dict[str, Any] = {"type": t}
    if t == "move":
        if "id" in m:
            out["id"] = _int(m, "id", 0, 2**53)
        if "orbit" in m:
            out["orbit"] = _pair(m, "orbit")
        elif "pan" in m:
            out["pan"] = _pair(m, "pan")
        elif "dolly" in m:
            out["dolly"] = _num(m, "dolly", 1.0 / MAX_STEP, MAX_STEP)
        else:
            raise ProtocolError("move: expected orbit, pan or dolly")
    elif t == "resize":
        out["width"] = _int(m, "width", MIN_SIDE, 8192)
        out["height"] = _int(m, "height", MIN_SIDE, 8192)
        check_size(out["width"], out["height"], "resize")
    elif t == "options":
        allowed = {"renderer": VIEW_RENDERERS, "accel": ACCELS,
                   "hidden_surface": HIDDEN_SURFACE, "view": VIEWS}
        for k in m:
            if k == "type":
                continue
            if k in allowed:
                out[k] = _choice(m, k, allowed[k])
            elif k == "max_depth":
                out[k] = _int(m, k, 0, MAX_DEPTH)
            elif k == "spp":
                out[k] = _int(m, k, 1, MAX_VIEW_SPP)
            elif k == "shadows":
                if not isinstance(m[k], bool):
                    raise ProtocolError(f"shadows: expected true or false, got {m[k]!r}")
                out[k] = m[k]
            else:
                raise ProtocolError(f"options: unknown option {k!r}")
    elif t == "camera":
        cam = m.get("camera")
        if cam is not None and not isinstance(cam, dict):
            raise ProtocolError("camera: expected a [camera] table or null")
        if cam is not None:
            from scanray.scene.load import camera_from_dict

            try:
                camera_from_dict(cam, "camera message")
            except SceneError as e:
                raise ProtocolError(str(e)) from None
        out["camera"] = cam
    elif t == "pick":
        out["x"] = _int(m, "x", 0, 8191)
        out["y"] = _int(m, "y", 0, 8191)
    elif t not in ("rest", "camera_toml"):
        raise ProtocolError(f"unknown message type {t!r}")
    return out


def pack_frame(header: dict, payload: bytes) -> bytes:
    """A binary frame message: MAGIC, uint32 header length, JSON header, image bytes."""
    h = json.dumps(header, separators=(",", ":")).encode()
    return MAGIC + struct.pack("<I", len(h)) + h + payload


def unpack_frame(data: bytes) -> tuple[dict, bytes]:
    """(header, image bytes) of a binary frame message."""
    if data[:4] != MAGIC:
        raise ProtocolError("not a frame")
    (n,) = struct.unpack("<I", data[4:8])
    return json.loads(data[8:8 + n]), data[8 + n:]


class _QueryParser(argparse.ArgumentParser):
    def error(self, message: str):
        raise SceneError(message, "/frame.png")


def _render_parser() -> argparse.ArgumentParser:
    from scanray.commands.render import add_common_scene_arguments

    p = _QueryParser(prog="/frame.png", add_help=False)
    add_common_scene_arguments(p)
    p.add_argument("--aov", default=None)
    return p


#: query keys that change the scene itself, not a render option: refused
_SCENE_KEYS = {"scene", "floor", "auto_light", "smooth"}


def options_from_query(query: Mapping[str, str]) -> dict[str, Any]:
    """Render options from a /frame.png query (``renderer=raster&spp=4&shadows=false``),
    parsed by ``scanray render``'s own flags; ``token`` is ignored. Raises SceneError."""
    from scanray.commands.render import options_from_args

    p = _render_parser()
    by_dest = {a.dest: a for a in p._actions if a.option_strings}
    argv: list[str] = []
    for k, v in query.items():
        if k == "token":
            continue
        a = by_dest.get(k.replace("-", "_"))
        if a is None or a.dest in _SCENE_KEYS:
            raise SceneError("unknown render option", "/frame.png", k)
        if a.nargs == 0:  # flags: true / false
            if v.lower() not in ("true", "false", "1", "0", "yes", "no", "on", "off"):
                raise SceneError(f"expected true or false, got {v!r}", "/frame.png", k)
            on = v.lower() in ("true", "1", "yes", "on")
            if isinstance(a, argparse.BooleanOptionalAction):
                argv.append(a.option_strings[0] if on else a.option_strings[1])
            elif a.const is True and on or a.const is False and not on:
                argv.append(a.option_strings[0])
        else:
            argv += [a.option_strings[-1], *v.split(",")] if a.nargs else \
                [a.option_strings[-1], v]
    ns = p.parse_args(argv)
    opts = options_from_args(ns)
    if ns.aov:
        opts["aov"] = ns.aov
    return opts
