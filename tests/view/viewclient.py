"""A small WebSocket client for the viewer's tests, and helpers."""

from __future__ import annotations

import asyncio
import json

import aiohttp
import numpy as np

from scanray.view.protocol import unpack_frame

SIZE = {"width": 64, "height": 48}


class Client:
    """One WebSocket connection: ``recv`` returns ('text', dict) or ('frame', header, bytes)."""

    def __init__(self, ws):
        self.ws = ws

    async def send(self, m: dict | str) -> None:
        await self.ws.send_str(m if isinstance(m, str) else json.dumps(m))

    async def recv(self, timeout: float = 120.0):
        m = await self.ws.receive(timeout=timeout)
        if m.type == aiohttp.WSMsgType.TEXT:
            return ("text", json.loads(m.data))
        if m.type == aiohttp.WSMsgType.BINARY:
            h, b = unpack_frame(m.data)
            return ("frame", h, b)
        raise ConnectionError(f"closed: {m.type} {m.data!r}")

    async def until(self, pred, timeout: float = 120.0) -> list:
        """Messages up to and including the first for which ``pred(msg)`` holds."""
        got = []
        while True:
            msg = await self.recv(timeout)
            got.append(msg)
            if pred(msg):
                return got

    async def text(self, kind: str, timeout: float = 120.0) -> dict:
        return (await self.until(lambda m: m[0] == "text" and m[1]["type"] == kind,
                                 timeout))[-1][1]


def final(m) -> bool:
    return m[0] == "frame" and m[1]["pass"] == "final"


def decode(png: bytes) -> np.ndarray:
    import io

    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def run(coro):
    return asyncio.run(coro)


def ws_url(server, token: str | None = None) -> str:
    return f"http://127.0.0.1:{server.port}/ws?token={token or server.token}"


async def connect(session: aiohttp.ClientSession, server, **kw) -> Client:
    ws = await session.ws_connect(ws_url(server), **kw)
    return Client(ws)
