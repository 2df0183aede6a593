"""Shared fixtures: small renders made once per session (every kernel compiles once)."""

import pytest

import scanray

SMALL = {"width": 96, "height": 72}


@pytest.fixture(scope="session")
def default_render():
    """The default scene at 96x72 with depth and id AOVs (brute force: the baseline)."""
    return scanray.render(accel="none", aov="depth,id,normal,albedo", **SMALL)
