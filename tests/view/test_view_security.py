"""The viewer's guards: the token on every endpoint and the WebSocket, the Host header, the
WebSocket's Origin, only the package's own files, the frame-size and client limits."""

from __future__ import annotations

import aiohttp
import pytest
from viewclient import connect, run, ws_url

from scanray.view import server as server_mod


async def _get(server, path: str, headers=None):
    async with aiohttp.ClientSession() as s:
        async with s.get(f"http://127.0.0.1:{server.port}{path}", headers=headers or {},
                         allow_redirects=False) as r:
            return r.status, await r.read()


def test_binds_loopback_by_default(server):
    assert server.host == "127.0.0.1"
    assert server.url.startswith("http://127.0.0.1:")


@pytest.mark.parametrize("path", ["/", "/static/app.js", "/frame.png", "/ws"])
def test_token_required(server, path):
    assert run(_get(server, path))[0] == 403
    assert run(_get(server, path + "?token=wrong"))[0] == 403


def test_page_with_token(server):
    status, body = run(_get(server, f"/?token={server.token}"))
    assert status == 200 and b'<canvas id="view"' in body and b'id="tree"' in body


@pytest.mark.parametrize("host", ["evil.example", f"evil.example:{0}", "127.0.0.1:1"])
def test_foreign_host_refused(server, host):
    status, body = run(_get(server, f"/?token={server.token}", {"Host": host}))
    assert status == 403 and b"Host" in body


def test_foreign_origin_refused(server):
    async def go(origin):
        async with aiohttp.ClientSession() as s:
            try:
                ws = await s.ws_connect(ws_url(server), origin=origin)
            except aiohttp.WSServerHandshakeError as e:
                return e.status
            await ws.close()
            return 101

    assert run(go("http://evil.example")) == 403
    assert run(go(f"http://localhost:{server.port}.evil.example")) == 403
    assert run(go(f"http://127.0.0.1:{server.port}")) == 101


def test_wrong_token_websocket_refused(server):
    async def go():
        async with aiohttp.ClientSession() as s:
            with pytest.raises(aiohttp.WSServerHandshakeError) as e:
                await s.ws_connect(ws_url(server, "nope"))
            return e.value.status

    assert run(go()) == 403


@pytest.mark.parametrize("path", ["/static/../server.py", "/static/%2e%2e%2fserver.py",
                                  "/static/index.html", "/static/session.py",
                                  "/static//etc/passwd", "/etc/passwd"])
def test_only_package_static_files(server, path):
    sep = "&" if "?" in path else "?"
    status, body = run(_get(server, f"{path}{sep}token={server.token}"))
    assert status in (403, 404)
    assert b"import" not in body


def test_frame_size_limit(server):
    status, body = run(_get(server, f"/frame.png?token={server.token}&width=100000&height=100000"))
    assert status == 400 and body.startswith(b"scanray: error:") and body.count(b"\n") == 1
    status, body = run(_get(server, f"/frame.png?token={server.token}&scene=/etc/passwd"))
    assert status == 400


def test_client_limit(server, monkeypatch):
    monkeypatch.setattr(server_mod, "MAX_CLIENTS", 2)

    async def go():
        async with aiohttp.ClientSession() as s:
            a = await connect(s, server)
            b = await connect(s, server)
            await a.text("hello")
            await b.text("hello")
            with pytest.raises(aiohttp.WSServerHandshakeError) as e:
                await s.ws_connect(ws_url(server))
            return e.value.status

    assert run(go()) == 503
