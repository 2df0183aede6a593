"""Shared fixtures: small renders made once per session (every kernel compiles once)."""

import numba
import pytest

import scanray

SMALL = {"width": 96, "height": 72}


@pytest.fixture(scope="session")
def default_render():
    """The default scene at 96x72 with depth and id AOVs (brute force: the baseline)."""
    return scanray.render(accel="none", aov="depth,id,normal,albedo", **SMALL)


@pytest.fixture
def empty_kernel_cache(tmp_path, monkeypatch):
    """Kernels first compiled in the test go to an empty on-disk cache, for tests that
    count what compiling does: with the user's cache, a second run would load them."""
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
