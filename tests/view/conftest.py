"""A viewer on the built-in Whitted scene at 64x48, shared by the tests of this folder."""

from __future__ import annotations

import pytest
from viewclient import SIZE

from scanray.view.server import ViewServer


@pytest.fixture(scope="session")
def server():
    s = ViewServer(lambda: None, dict(SIZE)).start_in_thread()
    yield s
    s.stop_thread()


