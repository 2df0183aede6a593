"""Session fixtures of the radiosity tests."""

import pytest
from rad_scenes import box_polygons, meshed, scene


@pytest.fixture(scope="session")
def closed_box():
    d = scene(box_polygons())
    return meshed(d, 0.26, 2)
